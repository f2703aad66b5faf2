//! Pure `.3ds` (3D Studio / 3ds Max) reader: chunk parser, plain model, scene building.
//!
//! This is paper III.B's "read 3ds Max models ... block by block, judged by the block ID",
//! done without Bevy so it can be tested, fuzzed and benchmarked on its own. The stages are:
//!
//! 1. [`parse`]: bytes → [`ThreeDsFile`], a plain model of what the chunks say (materials,
//!    objects, lights, cameras, keyframer). Bounds-checked everywhere; see [`chunk`].
//! 2. [`SceneGraph::build`]: model → object-space meshes with smoothing-group normals, a node
//!    hierarchy with transforms at a frame, and baked animation. See [`scene`] for the 3ds Max
//!    conventions followed and how they were checked.
//!
//! The Bevy side ([`crate::scene::loader`]) turns a [`SceneGraph`] into assets.
//!
//! ## Where the reference importers disagree
//! * Rotation keys: lib3ds (and assimp since 2021) accumulate them as relative rotations;
//!   older assimp treated each key as absolute (assimp#404). This crate accumulates, because
//!   doing so reproduces the stored mesh matrices of the corpus files at their saved frame.
//! * Pivots: both subtract the pivot from the object-space vertices; this crate does the same
//!   with a child transform, so the node's children do not move with the pivot.
//! * Missing tracks: assimp leaves a missing rotation/scale track as identity, misplacing
//!   objects whose mesh matrix says otherwise; here a root node's missing tracks default to
//!   its mesh matrix.

pub mod chunk;
pub mod error;
pub mod geometry;
pub mod ids;
mod keyframer;
pub mod model;
mod parse;
pub mod scene;
#[doc(hidden)]
pub mod test_file;
pub mod tracks;

#[cfg(test)]
mod robustness;

pub use error::{ThreeDsError, Warning};
pub use geometry::{ObjectMesh, Primitive};
pub use model::*;
pub use parse::parse;
pub use scene::{
    Animation, CameraMotion, CameraSample, Channel, NodeContent, SceneGraph, SceneNode, Trs,
    Z_UP_TO_Y_UP, camera_motions,
};
