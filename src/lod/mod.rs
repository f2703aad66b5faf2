//! Mesh simplification and automatic runtime LOD (paper III.F): an improved quadric error
//! metric simplifier, LOD chains, distance metrics, and a Bevy plugin that gives any mesh
//! entity generated levels of detail.
//!
//! * [`qem`]: the pure simplifier (Garland–Heckbert quadrics weighted by discrete Gaussian
//!   curvature, eqs. 11–12; boundary and seam policies; a priority queue re-costed after each
//!   collapse). No Bevy types.
//! * [`chain`]: pure LOD chains, each level simplified from the previous one, with
//!   accumulated (and optionally measured) error and switch distances.
//! * [`metrics`]: pure symmetric Hausdorff, mean and RMS surface distance by area-weighted
//!   sampling with a fixed seed, plus boundary Hausdorff.
//! * [`convert`]: morph targets carried onto generated levels (meshes go through
//!   [`crate::mesh`]).
//! * [`LodPlugin`]: put [`AutoLod`] on a mesh entity (or a scene root) and its chain is built
//!   on the async compute pool and spawned as children switched by `VisibilityRange`.
//!
//! ```
//! use bevy_walkthrough::lod::qem::{simplify, MeshData, SimplifyOptions};
//! use glam::Vec3;
//! // A tetrahedron has no valid collapse: it keeps its 4 faces.
//! let mesh = MeshData {
//!     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
//!     indices: vec![0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3],
//!     ..Default::default()
//! };
//! assert_eq!(simplify(&mesh, &SimplifyOptions::to_triangles(2)).unwrap().triangles, 4);
//! ```

pub(crate) mod core;

pub use self::core::{chain, metrics, qem};

pub mod convert;
mod plugin;

pub use plugin::{
    AutoLod, LodFailed, LodGroup, LodMember, LodPlugin, LodStats, LodSystems, LodTask, LodView,
    NoAutoLod, visibility_ranges,
};
