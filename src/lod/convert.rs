//! Conversion between Bevy [`Mesh`] assets and the simplifier's [`MeshData`].
//!
//! Positions, normals, UV0, colours and skinning (joint indices and weights) travel both ways;
//! morph targets are carried onto a level from each vertex's source vertex
//! ([`carry_morph_targets`]); other attributes (tangents, UV1, custom ones) are dropped from
//! generated levels.

use bevy::asset::RenderAssetUsages;
use bevy::mesh::morph::MorphAttributes;
use bevy::mesh::{Indices, Mesh, MeshAccessError, PrimitiveTopology, VertexAttributeValues};

use super::qem::MeshData;
use glam::{Vec2, Vec3, Vec4};

/// Why a Bevy mesh cannot be read for simplification.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshConvertError {
    /// Only triangle lists can be simplified.
    #[error("the mesh topology is {0:?}, not a triangle list")]
    Topology(PrimitiveTopology),
    /// The mesh has no `Float32x3` positions.
    #[error("the mesh has no Float32x3 positions")]
    NoPositions,
    /// The mesh data lives only in the render world (`RenderAssetUsages::RENDER_WORLD`).
    #[error("the mesh data is not accessible in the main world: {0}")]
    Access(String),
}

impl From<MeshAccessError> for MeshConvertError {
    fn from(e: MeshAccessError) -> Self {
        Self::Access(e.to_string())
    }
}

/// Reads a Bevy triangle-list mesh into [`MeshData`].
///
/// ```
/// use bevy::prelude::*;
/// use bevy_walkthrough::lod::convert::mesh_data;
/// let data = mesh_data(&Cuboid::default().mesh().build()).unwrap();
/// assert_eq!(data.triangle_count(), 12);
/// assert_eq!(data.normals.len(), data.positions.len());
/// ```
pub fn mesh_data(mesh: &Mesh) -> Result<MeshData, MeshConvertError> {
    if mesh.primitive_topology() != PrimitiveTopology::TriangleList {
        return Err(MeshConvertError::Topology(mesh.primitive_topology()));
    }
    let positions: Vec<Vec3> = match mesh.try_attribute_option(Mesh::ATTRIBUTE_POSITION)? {
        Some(VertexAttributeValues::Float32x3(p)) => p.iter().copied().map(Vec3::from).collect(),
        _ => return Err(MeshConvertError::NoPositions),
    };
    let indices = match mesh.try_indices_option()? {
        Some(i) => i.iter().map(|i| i as u32).collect(),
        None => (0..positions.len() as u32).collect(),
    };
    let vec3s = |id| match mesh.try_attribute_option(id) {
        Ok(Some(VertexAttributeValues::Float32x3(v))) => {
            v.iter().copied().map(Vec3::from).collect()
        }
        _ => Vec::new(),
    };
    let vec4s = |id| match mesh.try_attribute_option(id) {
        Ok(Some(VertexAttributeValues::Float32x4(v))) => {
            v.iter().copied().map(Vec4::from).collect()
        }
        _ => Vec::new(),
    };
    Ok(MeshData {
        normals: vec3s(Mesh::ATTRIBUTE_NORMAL),
        uv0: match mesh.try_attribute_option(Mesh::ATTRIBUTE_UV_0) {
            Ok(Some(VertexAttributeValues::Float32x2(v))) => {
                v.iter().copied().map(Vec2::from).collect()
            }
            _ => Vec::new(),
        },
        colors: vec4s(Mesh::ATTRIBUTE_COLOR),
        joint_indices: match mesh.try_attribute_option(Mesh::ATTRIBUTE_JOINT_INDEX) {
            Ok(Some(VertexAttributeValues::Uint16x4(v))) => v.clone(),
            _ => Vec::new(),
        },
        joint_weights: vec4s(Mesh::ATTRIBUTE_JOINT_WEIGHT),
        positions,
        indices,
        triangle_materials: Vec::new(),
    })
}

/// Builds a Bevy triangle-list mesh from [`MeshData`] (32-bit indices).
///
/// ```
/// use bevy::asset::RenderAssetUsages;
/// use bevy::prelude::*;
/// use bevy_walkthrough::lod::convert::{bevy_mesh, mesh_data};
/// let cube = Cuboid::default().mesh().build();
/// let back = bevy_mesh(&mesh_data(&cube).unwrap(), RenderAssetUsages::default());
/// assert_eq!(back.count_vertices(), cube.count_vertices());
/// assert_eq!(back.indices().unwrap().len(), 36);
/// ```
pub fn bevy_mesh(data: &MeshData, usage: RenderAssetUsages) -> Mesh {
    let mut mesh = Mesh::new(PrimitiveTopology::TriangleList, usage)
        .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, to_arrays3(&data.positions))
        .with_inserted_indices(Indices::U32(data.indices.clone()));
    if !data.normals.is_empty() {
        mesh.insert_attribute(Mesh::ATTRIBUTE_NORMAL, to_arrays3(&data.normals));
    }
    if !data.uv0.is_empty() {
        let uv: Vec<[f32; 2]> = data.uv0.iter().map(|v| v.to_array()).collect();
        mesh.insert_attribute(Mesh::ATTRIBUTE_UV_0, uv);
    }
    if !data.colors.is_empty() {
        mesh.insert_attribute(Mesh::ATTRIBUTE_COLOR, to_arrays4(&data.colors));
    }
    if !data.joint_indices.is_empty() && data.joint_weights.len() == data.joint_indices.len() {
        mesh.insert_attribute(
            Mesh::ATTRIBUTE_JOINT_INDEX,
            VertexAttributeValues::Uint16x4(data.joint_indices.clone()),
        );
        mesh.insert_attribute(
            Mesh::ATTRIBUTE_JOINT_WEIGHT,
            to_arrays4(&data.joint_weights),
        );
    }
    mesh
}

/// Gives `level` the morph targets (and their names) of `source`, where level vertex `v`
/// descends from source vertex `source_vertex[v]` (as [`LodLevel::source_vertex`] lists them):
/// each target displaces a level vertex as it displaces its source vertex. Returns whether
/// `level` got targets: not when `source` has none, or when they or `source_vertex` do not
/// match its vertex count.
///
/// [`LodLevel::source_vertex`]: super::chain::LodLevel::source_vertex
///
/// ```
/// use bevy::mesh::morph::MorphAttributes;
/// use bevy::prelude::*;
/// use bevy_walkthrough::lod::convert::carry_morph_targets;
/// let mut source = Triangle3d::default().mesh().build();
/// let lift = |y: f32| MorphAttributes::new(Vec3::Y * y, Vec3::ZERO, Vec3::ZERO);
/// // One target that lifts vertex i by i metres.
/// source.set_morph_targets((0..3).map(|i| lift(i as f32)).collect());
/// let mut level = source.clone();
/// assert!(carry_morph_targets(&source, &mut level, &[2, 0, 0]));
/// assert_eq!(level.morph_targets().unwrap(), &vec![lift(2.0), lift(0.0), lift(0.0)]);
/// ```
pub fn carry_morph_targets(source: &Mesh, level: &mut Mesh, source_vertex: &[u32]) -> bool {
    let vertices = source.count_vertices();
    let Ok(targets) = source.try_morph_targets() else {
        return false;
    };
    if vertices == 0
        || targets.len() % vertices != 0
        || source_vertex.iter().any(|&v| v as usize >= vertices)
    {
        return false;
    }
    let carried: Vec<MorphAttributes> = targets
        .chunks_exact(vertices)
        .flat_map(|target| source_vertex.iter().map(|&v| target[v as usize]))
        .collect();
    if level.try_set_morph_targets(carried).is_err() {
        return false;
    }
    if let Ok(Some(names)) = source.try_morph_target_names() {
        // Cannot fail: the targets were just set on the same main-world mesh.
        let _ = level.try_set_morph_target_names(names.to_vec());
    }
    true
}

fn to_arrays3(v: &[Vec3]) -> Vec<[f32; 3]> {
    v.iter().map(|v| v.to_array()).collect()
}

fn to_arrays4(v: &[Vec4]) -> Vec<[f32; 4]> {
    v.iter().map(|v| v.to_array()).collect()
}
