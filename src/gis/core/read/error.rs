//! Why a shapefile, or one of its records, could not be read.

use super::shape_type::ShapeType;

/// Why a shapefile or one record could not be read. Every variant names the file; record
/// errors name the record (0-based index, and the 1-based number the spec uses).
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The operating system could not open or read a file.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The `.shp` does not start with the shapefile file code.
    #[error(
        "{file}: not a shapefile: file code {code} (a shapefile starts with 9994); its header \
         declares {declared} bytes in a {bytes}-byte file"
    )]
    NotShapefile {
        /// The file.
        file: String,
        /// The code found.
        code: i32,
        /// The file length its header declares (not trusted).
        declared: i64,
        /// The real file length.
        bytes: u64,
    },
    /// The `.shp` header cannot be read.
    #[error("{file}: {reason}")]
    Header {
        /// The file.
        file: String,
        /// What is wrong.
        reason: String,
    },
    /// The file holds shapes the footprint reader does not read.
    #[error(
        "{file}: unsupported shape type {} for footprints (the reader takes Polygon, PolygonZ, \
         PolygonM and MultiPatch)",
        shape_type.name()
    )]
    UnsupportedShapeType {
        /// The file.
        file: String,
        /// Its shape type.
        shape_type: ShapeType,
    },
    /// One record cannot be read.
    #[error("{file}: record index {record} (number {}): {reason}", record + 1)]
    Record {
        /// The file.
        file: String,
        /// Record index, 0-based.
        record: usize,
        /// What is wrong.
        reason: String,
    },
    /// The `.dbf` cannot be read (its header), or one of its rows.
    #[error("{file}: {reason}")]
    Dbf {
        /// The `.dbf` file.
        file: String,
        /// What is wrong.
        reason: String,
    },
}

impl ReadError {
    /// The record the error is about, for record errors.
    pub fn record(&self) -> Option<usize> {
        match self {
            Self::Record { record, .. } => Some(*record),
            _ => None,
        }
    }
}
