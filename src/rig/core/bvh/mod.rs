//! BVH motion capture for the motion library (paper III.E): a tolerant parser, an exact
//! writer, and conversion to a [`Skeleton`](super::skeleton::Skeleton) with per-frame poses.
//!
//! `model` holds the data, `parse` reads it, `write` writes it back (round-trip exact),
//! `export` makes a clip from any skeleton's poses,
//! `convert` turns it into skeleton poses and back, `error` has the error and warning types.

pub mod convert;
pub mod error;
pub mod export;
pub mod model;
pub mod parse;
pub mod write;

pub use convert::{BvhRig, to_rig};
pub use error::{BvhError, BvhWarning};
pub use model::{Axis, Bvh, BvhJoint, Channel};
pub use parse::{parse, parse_with_warnings};
pub use write::write;
