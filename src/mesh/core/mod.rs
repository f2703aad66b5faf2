//! The indexed triangle mesh every kernel shares: [`MeshData`], its checks ([`MeshError`]),
//! bounds, appending and transforming. Plain Rust and glam, no Bevy (the architecture test
//! checks); `mesh::convert` turns it into a Bevy `Mesh` and back.

use glam::{Affine3A, Vec2, Vec3, Vec4};

/// An indexed triangle list with optional per-vertex attributes: what a Bevy `Mesh` is built
/// from and read into, what the QEM simplifier reduces and what the texturing builders make.
///
/// Every per-vertex attribute is either empty (absent) or has one entry per position;
/// `triangle_materials` is empty or has one entry per triangle. Indices are counter-clockwise.
/// `tangents` are `xyz` + handedness `w`, as Bevy's `Mesh::ATTRIBUTE_TANGENT` expects.
///
/// ```
/// use bevy_walkthrough::mesh::MeshData;
/// use glam::Vec3;
/// let tri = MeshData {
///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
///     indices: vec![0, 1, 2],
///     ..Default::default()
/// };
/// let mut two = tri.clone();
/// two.append(&tri);
/// assert_eq!((two.vertex_count(), two.triangle_count()), (6, 2));
/// assert_eq!(two.indices[3..], [3, 4, 5]);
/// assert_eq!(two.bounds(), Some((Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0))));
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MeshData {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Triangle list, three indices per triangle.
    pub indices: Vec<u32>,
    /// Unit vertex normals.
    pub normals: Vec<Vec3>,
    /// First UV set (image convention: `v` grows downward).
    pub uvs: Vec<Vec2>,
    /// Unit tangents with handedness in `w` (±1).
    pub tangents: Vec<Vec4>,
    /// Linear RGBA vertex colours.
    pub colors: Vec<Vec4>,
    /// Joint indices of a skinned mesh.
    pub joint_indices: Vec<[u16; 4]>,
    /// Joint weights of a skinned mesh.
    pub joint_weights: Vec<Vec4>,
    /// Material (or any group id) per triangle. The simplifier keeps borders between
    /// materials like UV seams.
    pub triangle_materials: Vec<u32>,
}

/// Why a [`MeshData`] is not a valid mesh.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// The index count is not a multiple of three.
    #[error("index count {0} is not a multiple of 3")]
    IndexCount(usize),
    /// An index points past the vertex array.
    #[error("index {index} at position {at} is out of range for {vertices} vertices")]
    IndexOutOfRange {
        /// Position in the index buffer.
        at: usize,
        /// The bad index.
        index: u32,
        /// Number of vertices.
        vertices: usize,
    },
    /// An attribute (or the per-triangle materials) has the wrong length.
    #[error("{attribute} has {len} entries but {expected} were expected")]
    AttributeLength {
        /// Which attribute.
        attribute: &'static str,
        /// Its length.
        len: usize,
        /// The expected length.
        expected: usize,
    },
    /// A position is NaN or infinite.
    #[error("vertex {0} has a non-finite position")]
    NonFinitePosition(usize),
    /// Too many vertices for 32-bit indices.
    #[error("{0} vertices is more than 32-bit indices can address")]
    TooManyVertices(usize),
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

    /// Whether any per-vertex attribute besides the position is present.
    pub fn has_attributes(&self) -> bool {
        self.attribute_lengths().iter().any(|(_, len)| *len != 0)
    }

    fn attribute_lengths(&self) -> [(&'static str, usize); 6] {
        [
            ("normals", self.normals.len()),
            ("uvs", self.uvs.len()),
            ("tangents", self.tangents.len()),
            ("colors", self.colors.len()),
            ("joint_indices", self.joint_indices.len()),
            ("joint_weights", self.joint_weights.len()),
        ]
    }

    /// Checks sizes, index range and finiteness.
    ///
    /// ```
    /// use bevy_walkthrough::mesh::{MeshData, MeshError};
    /// use glam::Vec3;
    /// let mesh = MeshData { positions: vec![Vec3::ZERO; 2], indices: vec![0, 1, 2], ..Default::default() };
    /// assert!(matches!(mesh.validate(), Err(MeshError::IndexOutOfRange { index: 2, .. })));
    /// assert_eq!(MeshData::default().validate(), Ok(()));
    /// ```
    pub fn validate(&self) -> Result<(), MeshError> {
        let n = self.positions.len();
        if n > u32::MAX as usize / 2 {
            return Err(MeshError::TooManyVertices(n));
        }
        if !self.indices.len().is_multiple_of(3) {
            return Err(MeshError::IndexCount(self.indices.len()));
        }
        if let Some((at, &index)) = self
            .indices
            .iter()
            .enumerate()
            .find(|(_, i)| **i as usize >= n)
        {
            return Err(MeshError::IndexOutOfRange {
                at,
                index,
                vertices: n,
            });
        }
        let tris = ("triangle_materials", self.triangle_materials.len());
        for (i, (attribute, len)) in self
            .attribute_lengths()
            .into_iter()
            .chain([tris])
            .enumerate()
        {
            let expected = if i < 6 { n } else { self.triangle_count() };
            if len != 0 && len != expected {
                return Err(MeshError::AttributeLength {
                    attribute,
                    len,
                    expected,
                });
            }
        }
        match self.positions.iter().position(|p| !p.is_finite()) {
            Some(v) => Err(MeshError::NonFinitePosition(v)),
            None => Ok(()),
        }
    }

    /// Whether the mesh is valid and has what a lit, textured, normal-mapped surface needs:
    /// normals, UVs and tangents.
    ///
    /// ```
    /// use bevy_walkthrough::mesh::MeshData;
    /// use glam::Vec3;
    /// let bare = MeshData { positions: vec![Vec3::ZERO], ..Default::default() };
    /// assert!(bare.validate().is_ok() && !bare.is_surface());
    /// ```
    pub fn is_surface(&self) -> bool {
        let n = self.positions.len();
        self.validate().is_ok()
            && self.normals.len() == n
            && self.uvs.len() == n
            && self.tangents.len() == n
    }

    /// The corners of every triangle whose three indices are in range.
    ///
    /// ```
    /// use bevy_walkthrough::mesh::MeshData;
    /// use glam::Vec3;
    /// let m = MeshData { positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y], indices: vec![0, 1, 2, 0, 1, 9], ..Default::default() };
    /// assert_eq!(m.triangles().collect::<Vec<_>>(), [[Vec3::ZERO, Vec3::X, Vec3::Y]]);
    /// ```
    pub fn triangles(&self) -> impl Iterator<Item = [Vec3; 3]> + '_ {
        let at = |i: u32| self.positions.get(i as usize).copied();
        self.indices
            .chunks_exact(3)
            .filter_map(move |t| Some([at(t[0])?, at(t[1])?, at(t[2])?]))
    }

    /// The smallest and largest corner of the positions, `None` without positions.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p))),
        )
    }

    /// Sets every vertex colour to `color`.
    pub fn set_color(&mut self, color: Vec4) {
        self.colors = vec![color; self.positions.len()];
    }

    /// Appends `other`, renumbering its indices. An attribute only one side has is filled on
    /// the other: colours with white, everything else with zeros.
    pub fn append(&mut self, other: &MeshData) {
        let (n, m) = (self.vertex_count(), other.vertex_count());
        extend(&mut self.normals, n, &other.normals, m, Vec3::ZERO);
        extend(&mut self.uvs, n, &other.uvs, m, Vec2::ZERO);
        extend(&mut self.tangents, n, &other.tangents, m, Vec4::ZERO);
        extend(&mut self.colors, n, &other.colors, m, Vec4::ONE);
        extend(&mut self.joint_indices, n, &other.joint_indices, m, [0; 4]);
        extend(
            &mut self.joint_weights,
            n,
            &other.joint_weights,
            m,
            Vec4::ZERO,
        );
        let (t, u) = (self.triangle_count(), other.triangle_count());
        extend(
            &mut self.triangle_materials,
            t,
            &other.triangle_materials,
            u,
            0,
        );
        self.positions.extend_from_slice(&other.positions);
        let base = n as u32;
        self.indices.extend(other.indices.iter().map(|i| i + base));
    }

    /// The triangles whose material (`triangle_materials`, 0 when absent) `keep` accepts,
    /// with only the vertices they use (in first-use order) and every attribute; triangles
    /// with an index out of range are left out.
    /// ```
    /// use bevy_walkthrough::mesh::MeshData;
    /// use glam::Vec3;
    /// let quad = MeshData {
    ///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::ONE],
    ///     indices: vec![0, 1, 2, 2, 1, 3],
    ///     triangle_materials: vec![0, 1],
    ///     ..Default::default()
    /// };
    /// let second = quad.filter_triangles(|m| m == 1);
    /// assert_eq!(second.positions, [Vec3::Y, Vec3::X, Vec3::ONE]);
    /// assert_eq!((second.indices, second.triangle_materials), (vec![0, 1, 2], vec![1]));
    /// ```
    pub fn filter_triangles(&self, keep: impl Fn(u32) -> bool) -> MeshData {
        let mut out = MeshData::default();
        let mut remap = vec![u32::MAX; self.vertex_count()];
        let material = |t: usize| self.triangle_materials.get(t).copied().unwrap_or(0);
        for (t, corners) in self.indices.chunks_exact(3).enumerate() {
            if !keep(material(t)) || corners.iter().any(|&i| i as usize >= remap.len()) {
                continue;
            }
            for &i in corners {
                let i = i as usize;
                if remap[i] == u32::MAX {
                    remap[i] = out.positions.len() as u32;
                    out.push_vertex_of(self, i);
                }
                out.indices.push(remap[i]);
            }
            if !self.triangle_materials.is_empty() {
                out.triangle_materials.push(material(t));
            }
        }
        out
    }

    /// Copies vertex `i` of `from`, with the attributes `from` has.
    fn push_vertex_of(&mut self, from: &MeshData, i: usize) {
        fn copy<T: Copy>(to: &mut Vec<T>, from: &[T], i: usize) {
            if let Some(v) = from.get(i) {
                to.push(*v);
            }
        }
        copy(&mut self.positions, &from.positions, i);
        copy(&mut self.normals, &from.normals, i);
        copy(&mut self.uvs, &from.uvs, i);
        copy(&mut self.tangents, &from.tangents, i);
        copy(&mut self.colors, &from.colors, i);
        copy(&mut self.joint_indices, &from.joint_indices, i);
        copy(&mut self.joint_weights, &from.joint_weights, i);
    }

    /// Transforms positions, normals (inverse transpose) and tangents by `m`; a mirroring
    /// transform also flips the winding and the tangent handedness.
    /// ```
    /// use bevy_walkthrough::mesh::MeshData;
    /// use glam::{Affine3A, Vec3};
    /// let mut m = MeshData {
    ///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y], normals: vec![Vec3::Z; 3],
    ///     indices: vec![0, 1, 2], ..Default::default()
    /// };
    /// m.transform(Affine3A::from_scale(Vec3::new(-2.0, 1.0, 1.0)));
    /// assert_eq!(m.positions[1], Vec3::new(-2.0, 0.0, 0.0));
    /// assert_eq!(m.indices, [0, 2, 1], "a mirror keeps the faces counter-clockwise");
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

/// Appends `src` (of an `m`-element mesh) to `dst` (of an `n`-element one), filling the side
/// that lacks the attribute with `fill`; stays empty when neither has it.
fn extend<T: Copy>(dst: &mut Vec<T>, n: usize, src: &[T], m: usize, fill: T) {
    if dst.is_empty() && src.is_empty() {
        return;
    }
    dst.resize(n, fill);
    if src.is_empty() {
        dst.extend(std::iter::repeat_n(fill, m));
    } else {
        dst.extend_from_slice(src);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn appending_fills_what_one_side_lacks() {
        let tri = |colors: Vec<Vec4>| MeshData {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            indices: vec![0, 1, 2],
            colors,
            ..Default::default()
        };
        let mut a = tri(vec![]);
        a.append(&tri(vec![Vec4::X; 3]));
        assert_eq!(a.colors[..3], [Vec4::ONE; 3]);
        assert_eq!(a.colors[3..], [Vec4::X; 3]);
        assert!(a.normals.is_empty(), "absent on both sides stays absent");
        assert_eq!(a.validate(), Ok(()));
    }

    #[test]
    fn validation_names_the_bad_attribute() {
        let mut m = MeshData {
            positions: vec![Vec3::ZERO; 3],
            indices: vec![0, 1, 2],
            uvs: vec![Vec2::ZERO; 2],
            ..Default::default()
        };
        assert_eq!(
            m.validate(),
            Err(MeshError::AttributeLength {
                attribute: "uvs",
                len: 2,
                expected: 3
            })
        );
        m.uvs.clear();
        m.triangle_materials = vec![0, 1];
        assert!(matches!(
            m.validate(),
            Err(MeshError::AttributeLength {
                attribute: "triangle_materials",
                expected: 1,
                ..
            })
        ));
        m.triangle_materials.clear();
        m.positions[1].x = f32::NAN;
        assert_eq!(m.validate(), Err(MeshError::NonFinitePosition(1)));
    }
}
