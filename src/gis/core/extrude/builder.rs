//! The `f64` east-north-up mesh a building is built in, and its one conversion to
//! [`MeshData`]'s `f32` y-up axes.

use glam::{DVec2, DVec3, DVec4, Vec2, Vec4};

use super::Part;
use crate::gis::core::crs::enu_to_y_up;
use crate::mesh::core::MeshData;

/// How a face's texture runs: its unit normal and the derivatives of the position by `u` and
/// `v` (directions only matter).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Frame {
    /// Unit normal.
    pub normal: DVec3,
    /// `dP/du`.
    pub du: DVec3,
    /// `dP/dv`.
    pub dv: DVec3,
}

impl Frame {
    /// The tangent (`dP/du` made unit and normal to `normal`) with the crate's handedness:
    /// `w · (N × T)` points to decreasing `v`, as Bevy's normal mapping reads a map whose green
    /// channel points up the image (see `texturing::textures`).
    pub fn tangent(&self) -> DVec4 {
        let n = self.normal;
        let t = (self.du - n * n.dot(self.du)).normalize_or(n.any_orthonormal_vector());
        let w = if n.cross(t).dot(-self.dv) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        t.extend(w)
    }
}

/// A mesh being built, in `f64` east-north-up metres relative to the anchor.
#[derive(Debug, Clone, PartialEq, Default)]
pub(super) struct DMesh {
    positions: Vec<DVec3>,
    normals: Vec<DVec3>,
    uvs: Vec<DVec2>,
    tangents: Vec<DVec4>,
    indices: Vec<u32>,
    parts: Vec<u32>,
}

impl DMesh {
    /// An empty mesh with room for `vertices` and `triangles`.
    pub fn with_capacity(vertices: usize, triangles: usize) -> Self {
        DMesh {
            positions: Vec::with_capacity(vertices),
            normals: Vec::with_capacity(vertices),
            uvs: Vec::with_capacity(vertices),
            tangents: Vec::with_capacity(vertices),
            indices: Vec::with_capacity(3 * triangles),
            parts: Vec::with_capacity(triangles),
        }
    }

    /// Adds a vertex and returns its index.
    pub fn vertex(&mut self, position: DVec3, uv: DVec2, normal: DVec3, tangent: DVec4) -> u32 {
        self.positions.push(position);
        self.normals.push(normal);
        self.uvs.push(uv);
        self.tangents.push(tangent);
        (self.positions.len() - 1) as u32
    }

    /// Adds a counter-clockwise triangle of `part`.
    pub fn triangle(&mut self, corners: [u32; 3], part: Part) {
        self.indices.extend(corners);
        self.parts.push(part as u32);
    }

    /// The volume under the surface down to height `base` by the divergence theorem, measured
    /// from a point at `base` (so faces at `base`, a floor, add nothing).
    pub fn volume_above(&self, base: f64) -> f64 {
        let origin = DVec3::new(0.0, 0.0, base);
        let p = |i: u32| self.positions[i as usize] - origin;
        self.indices
            .chunks_exact(3)
            .map(|t| p(t[0]).dot(p(t[1]).cross(p(t[2]))))
            .sum::<f64>()
            / 6.0
    }

    /// The finished mesh in `f32` y-up axes.
    pub fn into_mesh_data(self) -> MeshData {
        let y_up4 = |t: DVec4| enu_to_y_up(t.truncate()).extend(t.w as f32);
        MeshData {
            positions: self.positions.into_iter().map(enu_to_y_up).collect(),
            normals: self.normals.into_iter().map(enu_to_y_up).collect(),
            uvs: self
                .uvs
                .into_iter()
                .map(|uv| uv.as_vec2())
                .collect::<Vec<Vec2>>(),
            tangents: self.tangents.into_iter().map(y_up4).collect::<Vec<Vec4>>(),
            indices: self.indices,
            triangle_materials: self.parts,
            ..Default::default()
        }
    }
}
