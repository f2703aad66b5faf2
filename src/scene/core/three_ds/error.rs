//! Errors and warnings of the `.3ds` parser.
//!
//! A file the reference importers (assimp, lib3ds) refuse is an [`ThreeDsError`]; damage they
//! recover from (a chunk running past its parent, a face index out of range, an unknown
//! material) is a [`Warning`] kept on the parsed file, so nothing is dropped silently.

use core::fmt;

/// Why a `.3ds` file could not be parsed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ThreeDsError {
    /// The input holds no bytes.
    #[error("the file is empty")]
    Empty,
    /// The input is shorter than one chunk header plus a version chunk.
    #[error("the file is {len} bytes long, too short for a .3ds file (at least 16)")]
    TooShort {
        /// Length of the input.
        len: usize,
    },
    /// The first chunk is not a `.3ds` main chunk.
    #[error("not a .3ds file: the first chunk is 0x{found:04X}, expected 0x4D4D")]
    NotThreeDs {
        /// The id found at offset 0.
        found: u16,
    },
    /// A chunk header claims fewer than 6 bytes or more than the file holds.
    #[error("chunk 0x{chunk:04X} at byte {offset} claims {length} bytes but {available} remain")]
    BadChunkLength {
        /// Chunk id.
        chunk: u16,
        /// Offset of the chunk header in the file.
        offset: usize,
        /// Length the header claims (header included).
        length: u32,
        /// Bytes that remain from the header to the end of the file.
        available: usize,
    },
    /// A fixed field runs past the end of its chunk.
    #[error(
        "chunk 0x{chunk:04X} at byte {offset} is truncated: needs {needed} bytes, has {available}"
    )]
    Truncated {
        /// Chunk id.
        chunk: u16,
        /// Offset of the chunk header in the file.
        offset: usize,
        /// Bytes needed from the start of the chunk's data.
        needed: usize,
        /// Bytes the chunk's data holds.
        available: usize,
    },
    /// An array count is larger than the data that follows it.
    #[error(
        "chunk 0x{chunk:04X} at byte {offset} declares {count} elements of {element_size} bytes but only {available} bytes follow"
    )]
    CountTooLarge {
        /// Chunk id.
        chunk: u16,
        /// Offset of the chunk header in the file.
        offset: usize,
        /// The declared count.
        count: u64,
        /// Bytes per element.
        element_size: usize,
        /// Bytes left in the chunk.
        available: usize,
    },
    /// An object has more smoothing-group entries than faces (assimp rejects this too).
    #[error("object {object:?} has {entries} smoothing-group entries for {faces} faces")]
    SmoothingOverflow {
        /// Object name.
        object: String,
        /// Entries in the smoothing chunk.
        entries: usize,
        /// Faces of the object.
        faces: usize,
    },
    /// An object has faces but no vertices.
    #[error("object {object:?} has {faces} faces but no vertices")]
    FacesWithoutVertices {
        /// Object name.
        object: String,
        /// Faces of the object.
        faces: usize,
    },
}

/// Something the parser recovered from. Kept on the parsed file and logged by the loader.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Warning {
    /// Offset in the file of the chunk the warning is about.
    pub offset: usize,
    /// What happened and what the parser did about it.
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "byte {}: {}", self.offset, self.message)
    }
}
