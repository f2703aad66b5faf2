//! Plain triangle-list mesh data shared by the texturing builders (paper III.C).
//!
//! [`MeshData`] is what the lathe, projection and content builders return and what the Bevy
//! adapters turn into a `Mesh`: positions, normals, UVs, tangents (xyz + handedness `w`, Bevy's
//! convention), optional vertex colours and a counter-clockwise triangle list. It can be
//! appended to another mesh and transformed (normals by the inverse transpose, mirroring
//! flips winding and handedness).

use glam::{Affine3A, Vec2, Vec3, Vec4};

/// Plain triangle-list mesh data (what a Bevy `Mesh` is built from).
///
/// `tangents` are `xyz` + handedness `w` as Bevy's `Mesh::ATTRIBUTE_TANGENT` expects;
/// `colors` is either empty or one linear RGBA per vertex. Indices are counter-clockwise.
/// ```
/// use bevy_walkthrough::texturing::mesh_data::MeshData;
/// use glam::{Vec2, Vec3, Vec4};
/// let tri = MeshData {
///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
///     normals: vec![Vec3::Z; 3],
///     uvs: vec![Vec2::ZERO, Vec2::X, Vec2::Y],
///     tangents: vec![Vec4::new(1.0, 0.0, 0.0, 1.0); 3],
///     colors: vec![],
///     indices: vec![0, 1, 2],
/// };
/// let mut two = tri.clone();
/// two.append(&tri);
/// assert_eq!((two.vertex_count(), two.triangle_count()), (6, 2));
/// assert_eq!(two.indices[3..], [3, 4, 5]);
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshData {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals.
    pub normals: Vec<Vec3>,
    /// Texture coordinates (image convention: `v` grows downward).
    pub uvs: Vec<Vec2>,
    /// Unit tangents with handedness in `w` (±1).
    pub tangents: Vec<Vec4>,
    /// Per-vertex linear RGBA colours, or empty.
    pub colors: Vec<Vec4>,
    /// Triangle list, three indices per triangle.
    pub indices: Vec<u32>,
}

impl MeshData {
    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Whether all attribute arrays match and every index is in range.
    /// ```
    /// use bevy_walkthrough::texturing::mesh_data::MeshData;
    /// assert!(MeshData::default().is_consistent());
    /// ```
    pub fn is_consistent(&self) -> bool {
        let n = self.positions.len();
        self.normals.len() == n
            && self.uvs.len() == n
            && self.tangents.len() == n
            && (self.colors.is_empty() || self.colors.len() == n)
            && self.indices.len().is_multiple_of(3)
            && self.indices.iter().all(|i| (*i as usize) < n)
    }

    /// Sets every vertex colour to `color`.
    pub fn set_color(&mut self, color: Vec4) {
        self.colors = vec![color; self.positions.len()];
    }

    /// Appends `other`, renumbering its indices; missing colours become white.
    pub fn append(&mut self, other: &MeshData) {
        let base = self.positions.len() as u32;
        if !other.colors.is_empty() && self.colors.is_empty() {
            self.colors = vec![Vec4::ONE; self.positions.len()];
        }
        if !self.colors.is_empty() {
            if other.colors.is_empty() {
                self.colors
                    .extend(std::iter::repeat_n(Vec4::ONE, other.vertex_count()));
            } else {
                self.colors.extend_from_slice(&other.colors);
            }
        }
        self.positions.extend_from_slice(&other.positions);
        self.normals.extend_from_slice(&other.normals);
        self.uvs.extend_from_slice(&other.uvs);
        self.tangents.extend_from_slice(&other.tangents);
        self.indices.extend(other.indices.iter().map(|i| i + base));
    }

    /// Transforms positions, normals (inverse transpose) and tangents by `m`; a mirroring
    /// transform also flips the winding and the tangent handedness.
    /// ```
    /// use bevy_walkthrough::texturing::mesh_data::MeshData;
    /// use glam::{Affine3A, Vec2, Vec3, Vec4};
    /// let mut m = MeshData {
    ///     positions: vec![Vec3::ZERO], normals: vec![Vec3::Y], uvs: vec![Vec2::ZERO],
    ///     tangents: vec![Vec4::new(1.0, 0.0, 0.0, 1.0)], colors: vec![], indices: vec![],
    /// };
    /// m.transform(Affine3A::from_translation(Vec3::X));
    /// assert_eq!(m.positions[0], Vec3::X);
    /// ```
    pub fn transform(&mut self, m: Affine3A) {
        let normal_matrix = m.matrix3.inverse().transpose();
        let mirrored = m.matrix3.determinant() < 0.0;
        for p in &mut self.positions {
            *p = m.transform_point3(*p);
        }
        for n in &mut self.normals {
            *n = (normal_matrix * *n).normalize_or(Vec3::Y);
        }
        for t in &mut self.tangents {
            let xyz = (m.matrix3 * t.truncate()).normalize_or(Vec3::X);
            let w = if mirrored { -t.w } else { t.w };
            *t = xyz.extend(w);
        }
        if mirrored {
            for tri in self.indices.chunks_exact_mut(3) {
                tri.swap(1, 2);
            }
        }
    }
}
