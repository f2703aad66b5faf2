//! The one conversion between Bevy [`Mesh`] assets and [`MeshData`]: positions, indices,
//! normals, UV0, tangents, colours and skinning (joint indices and weights) travel both ways.
//! Other attributes (UV1, custom ones) and morph targets are not read; `lod` carries morph
//! targets onto its levels itself.

use bevy::asset::RenderAssetUsages;
use bevy::mesh::{
    Indices, Mesh, MeshAccessError, MeshBuilder, PrimitiveTopology, VertexAttributeValues,
};
use glam::{Vec2, Vec3, Vec4};

use super::MeshData;

/// Why a Bevy mesh cannot be read into [`MeshData`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshConvertError {
    /// Only triangle lists are read.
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

/// Reads a Bevy triangle-list mesh into [`MeshData`]. Positions are required; an attribute the
/// mesh lacks stays empty; a mesh without indices reads as `0, 1, 2, …`.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_walkthrough::mesh::mesh_data;
/// let data = mesh_data(&Cuboid::default().mesh().build()).unwrap();
/// assert_eq!((data.vertex_count(), data.triangle_count()), (24, 12));
/// assert_eq!(data.normals.len(), data.positions.len());
/// assert!(data.tangents.is_empty() && data.joint_weights.is_empty());
/// ```
pub fn mesh_data(mesh: &Mesh) -> Result<MeshData, MeshConvertError> {
    let attribute = |id| mesh.try_attribute_option(id);
    let MeshData {
        positions, indices, ..
    } = mesh_positions(mesh)?;
    // Bevy checks each standard attribute's format on insertion, so another format is absent.
    let vec4s = |id| match attribute(id) {
        Ok(Some(VertexAttributeValues::Float32x4(v))) => {
            v.iter().copied().map(Vec4::from).collect()
        }
        _ => Vec::new(),
    };
    Ok(MeshData {
        normals: match attribute(Mesh::ATTRIBUTE_NORMAL)? {
            Some(VertexAttributeValues::Float32x3(v)) => {
                v.iter().copied().map(Vec3::from).collect()
            }
            _ => Vec::new(),
        },
        uvs: match attribute(Mesh::ATTRIBUTE_UV_0)? {
            Some(VertexAttributeValues::Float32x2(v)) => {
                v.iter().copied().map(Vec2::from).collect()
            }
            _ => Vec::new(),
        },
        tangents: vec4s(Mesh::ATTRIBUTE_TANGENT),
        colors: vec4s(Mesh::ATTRIBUTE_COLOR),
        joint_indices: match attribute(Mesh::ATTRIBUTE_JOINT_INDEX)? {
            Some(VertexAttributeValues::Uint16x4(v)) => v.clone(),
            _ => Vec::new(),
        },
        joint_weights: vec4s(Mesh::ATTRIBUTE_JOINT_WEIGHT),
        positions,
        indices,
        triangle_materials: Vec::new(),
    })
}

/// Reads only the positions and indices of a Bevy triangle-list mesh (what a nav grid or a
/// projection needs); a mesh without indices reads as `0, 1, 2, …`.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_walkthrough::mesh::mesh_positions;
/// let plain = Mesh::from(Cuboid::default()).with_duplicated_vertices();
/// let data = mesh_positions(&plain).unwrap();
/// assert_eq!((data.vertex_count(), data.triangles().count()), (36, 12));
/// assert!(!data.has_attributes());
/// ```
pub fn mesh_positions(mesh: &Mesh) -> Result<MeshData, MeshConvertError> {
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
    Ok(MeshData {
        positions,
        indices,
        ..Default::default()
    })
}

/// Builds a Bevy triangle-list mesh (32-bit indices) with every attribute `data` has whose
/// length matches the positions (skinning only when both joint arrays do).
///
/// ```
/// use bevy::asset::RenderAssetUsages;
/// use bevy::prelude::*;
/// use bevy_walkthrough::mesh::{bevy_mesh, mesh_data};
/// let cube = Cuboid::default().mesh().build();
/// let back = bevy_mesh(&mesh_data(&cube).unwrap(), RenderAssetUsages::default());
/// assert_eq!(back.count_vertices(), cube.count_vertices());
/// assert_eq!(back.indices().unwrap().len(), 36);
/// assert_eq!(mesh_data(&back).unwrap(), mesh_data(&cube).unwrap());
/// ```
pub fn bevy_mesh(data: &MeshData, usage: RenderAssetUsages) -> Mesh {
    let n = data.positions.len();
    let mut mesh = Mesh::new(PrimitiveTopology::TriangleList, usage)
        .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, arrays(&data.positions))
        .with_inserted_indices(Indices::U32(data.indices.clone()));
    if data.normals.len() == n {
        mesh.insert_attribute(Mesh::ATTRIBUTE_NORMAL, arrays(&data.normals));
    }
    if data.uvs.len() == n {
        mesh.insert_attribute(Mesh::ATTRIBUTE_UV_0, arrays(&data.uvs));
    }
    if data.tangents.len() == n {
        mesh.insert_attribute(Mesh::ATTRIBUTE_TANGENT, arrays(&data.tangents));
    }
    if data.colors.len() == n {
        mesh.insert_attribute(Mesh::ATTRIBUTE_COLOR, arrays(&data.colors));
    }
    if data.joint_indices.len() == n && data.joint_weights.len() == n {
        mesh.insert_attribute(
            Mesh::ATTRIBUTE_JOINT_INDEX,
            VertexAttributeValues::Uint16x4(data.joint_indices.clone()),
        );
        mesh.insert_attribute(Mesh::ATTRIBUTE_JOINT_WEIGHT, arrays(&data.joint_weights));
    }
    mesh
}

/// Every [`MeshData`] is a `MeshBuilder`: `data.build()` is [`bevy_mesh`] with the default
/// asset usage (main and render world).
impl MeshBuilder for MeshData {
    fn build(&self) -> Mesh {
        bevy_mesh(self, RenderAssetUsages::default())
    }
}

fn arrays<T: Copy + Into<[f32; N]>, const N: usize>(v: &[T]) -> Vec<[f32; N]> {
    v.iter().map(|x| (*x).into()).collect()
}
