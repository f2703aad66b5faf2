//! Reading building footprints from ESRI shapefiles (paper III.B: the base map "exported as a
//! shape format file"), streaming, one record at a time.
//!
//! [`Shapefile::open`] takes `x.shp` and finds its sidecars beside it (`.shx`, `.dbf`, `.cpg`,
//! `.prj`, all optional; upper-case extensions too). It reads only the headers: the
//! [`ShapefileInfo`] facts (shape type, bounding box, z range, record count, `.dbf` fields,
//! `.prj` text, text encoding, warnings). [`Shapefile::footprints`] then yields one
//! [`Footprint`] per record, never holding more than one record in memory; a
//! [`ReadReport`] counts every ring repaired or skipped.
//!
//! ```
//! use bevy_walkthrough::gis::read::{Shapefile, Sources, test_file};
//! let (shp, _shx) = test_file::shp(5, &[test_file::Rec::Rings(vec![test_file::square(0.0, 0.0, 10.0)])]);
//! let mut file = Shapefile::from_sources(Sources::shp("square.shp", std::io::Cursor::new(shp)))?;
//! assert_eq!(file.info().records, 1);
//! let footprints: Vec<_> = file.footprints()?.collect::<Result<_, _>>()?;
//! assert_eq!(footprints[0].polygons.len(), 1);
//! assert_eq!(file.report().rings_outer, 1);
//! # Ok::<(), bevy_walkthrough::gis::read::ReadError>(())
//! ```
//!
//! The binary formats are read by the `shapefile` and `dbase` crates; this module checks what
//! they would trust first (declared lengths, counts, offsets, field layouts), so a damaged file
//! is an error naming the file and record, or a skip in the report — never a panic, a hang or
//! an allocation sized by an unchecked number from the file.

mod dbf;
mod dbf_source;
pub mod encoding;
mod error;
mod open;
mod reader;
mod record;
mod report;
mod rings;
mod shape_type;
mod shp;
pub mod test_file;
#[cfg(test)]
mod tests;
mod validate;

use std::fs::File;
use std::io::{BufReader, Read, Seek};
use std::path::Path;

pub use dbf::{DbfInfo, Field};
pub use encoding::{EncodingSource, TextEncoding};
pub use error::ReadError;
pub use reader::{Footprints, Rows};
pub use report::{MAX_LISTED, ReadReport, SkippedRecord};
pub use rings::{polygon_area, signed_area};
pub use shape_type::ShapeType;

#[cfg(doc)]
use crate::gis::core::Footprint;
use dbf::DbfTable;
use shp::RecordCursor;

/// The facts a shapefile's headers state, checked against the files.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapefileInfo {
    /// The `.shp` (path or given name).
    pub file: String,
    /// Shape type of the file.
    pub shape_type: ShapeType,
    /// Header bounding box `[min x, min y, max x, max y]`, file coordinates.
    pub bbox: [f64; 2 * 2],
    /// Header z range (zeros for types without z).
    pub z_range: [f64; 2],
    /// Header m range.
    pub m_range: [f64; 2],
    /// Length of the `.shp`.
    pub bytes: u64,
    /// Length the `.shp` header declares.
    pub declared_bytes: u64,
    /// Complete records: the `.shx` count when it fits the `.shp`, else a walk over the
    /// record headers.
    pub records: usize,
    /// What the `.shx` lists, when there is one.
    pub shx_records: Option<usize>,
    /// The `.dbf`, when there is one.
    pub dbf: Option<DbfInfo>,
    /// The `.prj` text (WKT), when there is one.
    pub prj: Option<String>,
    /// The `.cpg` text, when there is one.
    pub cpg: Option<String>,
    /// The `.dbf` text encoding (`encoding_rs` name: `UTF-8`, `windows-1252`, `GBK`, …).
    pub encoding: &'static str,
    /// What the reader noticed in the headers and recovered from.
    pub warnings: Vec<String>,
}

impl ShapefileInfo {
    /// The `.dbf` fields (empty without a `.dbf`).
    pub fn fields(&self) -> &[Field] {
        self.dbf.as_ref().map_or(&[], |d| d.fields.as_slice())
    }
}

/// The parts of a shapefile, from wherever they come (files, memory, an asset reader).
#[derive(Debug)]
pub struct Sources<R> {
    /// Name for messages (the `.shp` path); sidecar messages use its stem.
    pub name: String,
    /// The `.shp`.
    pub shp: R,
    /// The `.shx` index.
    pub shx: Option<R>,
    /// The `.dbf` attribute table.
    pub dbf: Option<R>,
    /// The `.cpg` text.
    pub cpg: Option<String>,
    /// The `.prj` text.
    pub prj: Option<String>,
}

impl<R> Sources<R> {
    /// Only a `.shp`.
    pub fn shp(name: impl Into<String>, shp: R) -> Self {
        Self {
            name: name.into(),
            shp,
            shx: None,
            dbf: None,
            cpg: None,
            prj: None,
        }
    }
}

/// An open shapefile: its facts, then its records as [`Footprint`]s (or its `.dbf` rows).
pub struct Shapefile<R: Read + Seek = BufReader<File>> {
    info: ShapefileInfo,
    cursor: RecordCursor<R>,
    dbf: Option<DbfTable<R>>,
    dbf_name: String,
    report: ReadReport,
    done: bool,
}

/// Longest `.prj` and `.cpg` texts read (a `.cpg` is a short label; more is not one).
const PRJ_LIMIT: u64 = 1 << 20;
const CPG_LIMIT: u64 = 1 << 16;

impl Shapefile<BufReader<File>> {
    /// Opens `path` (a `.shp`) with the sidecars found beside it.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, ReadError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let io = |file: &Path| {
            let file = file.display().to_string();
            move |source| ReadError::Io { file, source }
        };
        let shp = File::open(path).map_err(io(path))?;
        let open = |ext: &str| -> Result<Option<BufReader<File>>, ReadError> {
            sidecar(path, ext)
                .map(|p| File::open(&p).map(BufReader::new).map_err(io(&p)))
                .transpose()
        };
        let text = |ext: &str, limit: u64| -> Result<Option<String>, ReadError> {
            let Some(p) = sidecar(path, ext) else {
                return Ok(None);
            };
            let mut bytes = Vec::new();
            File::open(&p)
                .and_then(|f| f.take(limit).read_to_end(&mut bytes))
                .map_err(io(&p))?;
            Ok(Some(String::from_utf8_lossy(&bytes).into_owned()))
        };
        Shapefile::from_sources(Sources {
            name,
            shp: BufReader::new(shp),
            shx: open("shx")?,
            dbf: open("dbf")?,
            cpg: text("cpg", CPG_LIMIT)?,
            prj: text("prj", PRJ_LIMIT)?,
        })
    }
}

/// The sidecar of `shp` with extension `ext` (lower or upper case), if it exists.
fn sidecar(shp: &Path, ext: &str) -> Option<std::path::PathBuf> {
    [ext.to_ascii_lowercase(), ext.to_ascii_uppercase()]
        .into_iter()
        .map(|e| shp.with_extension(e))
        .find(|p| p.is_file())
}

impl<R: Read + Seek> Shapefile<R> {
    /// The header facts.
    pub fn info(&self) -> &ShapefileInfo {
        &self.info
    }

    /// What the reading so far repaired, skipped and counted.
    pub fn report(&self) -> &ReadReport {
        &self.report
    }

    /// The report, ending the read.
    pub fn into_report(self) -> ReadReport {
        self.report
    }
}
