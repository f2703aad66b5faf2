//! Errors and warnings of BVH parsing, writing and conversion.

use thiserror::Error;

/// Why a BVH file could not be read, written or converted.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BvhError {
    /// A token other than the one the grammar needs.
    #[error("line {line}: expected {expected}, found {found:?}")]
    Unexpected {
        /// 1-based line of the token.
        line: usize,
        /// What the grammar needed.
        expected: &'static str,
        /// The token (shortened).
        found: String,
    },
    /// The input ended early (a truncated file).
    #[error("unexpected end of file after line {line}: expected {expected}")]
    UnexpectedEof {
        /// Last line read.
        line: usize,
        /// What the grammar needed.
        expected: &'static str,
    },
    /// A token that should be a (finite) number.
    #[error("line {line}: {text:?} is not a finite number")]
    InvalidNumber {
        /// 1-based line.
        line: usize,
        /// The token (shortened).
        text: String,
    },
    /// A `CHANNELS` entry other than `[XYZ]position`/`[XYZ]rotation`.
    #[error("line {line}: unknown channel {name:?}")]
    UnknownChannel {
        /// 1-based line.
        line: usize,
        /// The channel token (shortened).
        name: String,
    },
    /// A joint without a name.
    #[error("line {line}: joint has no name")]
    MissingName {
        /// 1-based line.
        line: usize,
    },
    /// A joint or end site with no `OFFSET`, or with two.
    #[error("line {line}: {what} needs exactly one OFFSET")]
    Offset {
        /// 1-based line of the closing brace or second OFFSET.
        line: usize,
        /// `"joint \"X\""` or `"End Site"`.
        what: String,
    },
    /// `Frame Time` is zero, negative or not finite.
    #[error("line {line}: frame time {value} must be positive")]
    InvalidFrameTime {
        /// 1-based line.
        line: usize,
        /// The value read.
        value: f32,
    },
    /// The motion data stops in the middle of a frame.
    #[error("motion data ends inside frame {frame}: {got} of {expected} values")]
    TruncatedFrame {
        /// 0-based index of the incomplete frame.
        frame: usize,
        /// Values present.
        got: usize,
        /// Channels per frame.
        expected: usize,
    },
    /// A clip that cannot be written or converted (see [`super::model::Bvh::validate`]).
    #[error("invalid clip: {0}")]
    InvalidClip(String),
    /// A joint's rotation channels cannot be solved for from a rotation.
    #[error("joint {joint:?}: cannot express a rotation in channels {channels}")]
    UnsupportedChannels {
        /// The joint name.
        joint: String,
        /// Its rotation channel axes, e.g. `"ZZ"`.
        channels: String,
    },
}

/// Something odd but recoverable in a BVH file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BvhWarning {
    /// `Frames:` disagrees with the rows present; the rows present are used.
    FrameCountMismatch {
        /// The count the file declares.
        declared: u64,
        /// Rows actually read.
        read: usize,
    },
    /// Two joints share a name (retargeting by name will use the first).
    DuplicateJointName {
        /// The repeated name.
        name: String,
    },
}

impl std::fmt::Display for BvhWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::FrameCountMismatch { declared, read } => {
                write!(
                    f,
                    "file declares {declared} frames but has {read}; using {read}"
                )
            }
            Self::DuplicateJointName { name } => {
                write!(f, "joint name {name:?} is used more than once")
            }
        }
    }
}

/// A token shortened for an error message.
pub(super) fn shown(token: &[u8]) -> String {
    let text = String::from_utf8_lossy(&token[..token.len().min(40)]).into_owned();
    if token.len() > 40 {
        format!("{text}...")
    } else {
        text
    }
}
