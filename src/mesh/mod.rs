//! Shared geometry: the one indexed triangle mesh type ([`MeshData`], in the pure kernel) that
//! the LOD simplifier (paper III.F), the texturing builders (III.C), the scene loaders (III.B)
//! and the coming geographic and 3D Tiles modules use, and its one conversion to and from a
//! Bevy `Mesh` ([`mesh_data`], [`bevy_mesh`]; every `MeshData` is also a `MeshBuilder`).
//!
//! ```
//! use bevy::prelude::*;
//! use bevy_walkthrough::mesh::{MeshData, mesh_data};
//! let mut cube = mesh_data(&Cuboid::default().mesh().build()).unwrap();
//! cube.transform(Transform::from_xyz(0.0, 2.0, 0.0).compute_affine());
//! let (lo, hi) = cube.bounds().unwrap();
//! assert_eq!((lo.y, hi.y), (1.5, 2.5));
//! assert_eq!(cube.build().count_vertices(), 24);
//! ```

mod convert;
pub(crate) mod core;

pub use self::core::{MeshData, MeshError};
pub use convert::{MeshConvertError, bevy_mesh, mesh_data, mesh_positions};
