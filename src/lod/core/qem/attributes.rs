//! Attribute vertices ("wedges"): what a triangle corner draws with, apart from its position
//! (paper III.F, step 1: the per-vertex data read with the mesh).
//!
//! Stages:
//! 1. **Wedges** ([`build_wedges`]): input vertices at the same point with bit-identical
//!    attributes are one wedge; the same vertex used by triangles of two materials is two
//!    wedges. A point with several wedges is a seam point (UV seam, hard normal, material
//!    border), which the collapse rules keep intact.
//! 2. **Blend** ([`WedgeAttributes::blend`]): when a collapse moves a vertex to a new position
//!    between the two endpoints, its attributes are interpolated along the edge: normals
//!    (renormalised), UV0 and colours linearly; joint indices and weights, which cannot be
//!    mixed per component, come from the nearer endpoint, so skinned meshes keep valid
//!    skinning.
//! 3. **Output** ([`compact_output`]): the wedges still used, in wedge order, become the output
//!    vertices.

use glam::{DVec3, Vec2, Vec3, Vec4};

use super::MeshData;
use super::topology::{IntMap, Welded};

/// Wedges of a mesh.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Wedges {
    /// For each wedge, the input vertex whose attributes it starts with.
    pub source: Vec<u32>,
    /// For each wedge, its point.
    pub point: Vec<u32>,
    /// For each input triangle, the wedge of each corner.
    pub corners: Vec<[u32; 3]>,
}

/// Longest attribute key: normal 3 + UV 2 + colour 4 + joints 4 + weights 4 + point 1.
const KEY_LEN: usize = 18;

/// Bit pattern of a vertex's attributes and its point, for exact deduplication.
fn attribute_key(mesh: &MeshData, v: usize, point: u32) -> [u32; KEY_LEN] {
    let mut key = [0u32; KEY_LEN];
    let mut n = 0;
    let mut put = |xs: &[u32]| {
        key[n..n + xs.len()].copy_from_slice(xs);
        n += xs.len();
    };
    if let Some(x) = mesh.normals.get(v) {
        put(&x.to_array().map(f32::to_bits));
    }
    if let Some(x) = mesh.uvs.get(v) {
        put(&x.to_array().map(f32::to_bits));
    }
    if let Some(x) = mesh.colors.get(v) {
        put(&x.to_array().map(f32::to_bits));
    }
    if let Some(x) = mesh.joint_indices.get(v) {
        put(&x.map(u32::from));
    }
    if let Some(x) = mesh.joint_weights.get(v) {
        put(&x.to_array().map(f32::to_bits));
    }
    put(&[point]);
    key
}

/// Groups corners into wedges: same point, same attribute bits, same material.
///
/// A mesh without attributes or materials has one wedge per point.
///
/// ```
/// use bevy_walkthrough::lod::qem::{attributes::build_wedges, topology::weld_positions, MeshData};
/// use glam::{Vec2, Vec3};
/// // Vertices 0 and 3 share a position but not a UV: two wedges at one point.
/// let mesh = MeshData {
///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::ZERO],
///     uvs: vec![Vec2::ZERO, Vec2::X, Vec2::Y, Vec2::ONE],
///     indices: vec![0, 1, 2, 3, 2, 1],
///     ..Default::default()
/// };
/// let w = build_wedges(&mesh, &weld_positions(&mesh.positions));
/// assert_eq!(w.source.len(), 4);
/// assert_eq!(w.point, vec![0, 1, 2, 0]);
/// ```
pub fn build_wedges(mesh: &MeshData, welded: &Welded) -> Wedges {
    let points = &welded.point_of_vertex;
    let tri_points = mesh
        .indices
        .chunks_exact(3)
        .map(|t| [0, 1, 2].map(|c| points[t[c] as usize]));
    if !mesh.has_attributes() && mesh.triangle_materials.is_empty() {
        return Wedges {
            source: welded.first_vertex.clone(),
            point: (0..welded.first_vertex.len() as u32).collect(),
            corners: tri_points.collect(),
        };
    }
    // Canonical vertex: the first vertex at its point with the same attribute bits.
    let mut by_key: IntMap<[u32; KEY_LEN], u32> = IntMap::default();
    let mut canonical = Vec::with_capacity(mesh.positions.len());
    let mut canonical_source = Vec::new();
    for (v, &p) in points.iter().enumerate() {
        let next = canonical_source.len() as u32;
        let id = *by_key.entry(attribute_key(mesh, v, p)).or_insert(next);
        if id == next {
            canonical_source.push(v as u32);
        }
        canonical.push(id);
    }
    let mut out = Wedges {
        source: Vec::new(),
        point: Vec::new(),
        corners: Vec::with_capacity(mesh.indices.len() / 3),
    };
    let mut by_material: IntMap<(u32, u32), u32> = IntMap::default();
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        let material = mesh.triangle_materials.get(t).copied().unwrap_or(0);
        let mut corner = [0u32; 3];
        for (c, &v) in tri.iter().enumerate() {
            let canon = canonical[v as usize];
            let next = out.source.len() as u32;
            let wedge = *by_material.entry((canon, material)).or_insert(next);
            if wedge == next {
                let src = canonical_source[canon as usize];
                out.source.push(src);
                out.point.push(points[src as usize]);
            }
            corner[c] = wedge;
        }
        out.corners.push(corner);
    }
    out
}

/// Attribute values per wedge, updated as collapses move vertices.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WedgeAttributes {
    /// Unit normals (empty when the mesh has none).
    pub normals: Vec<Vec3>,
    /// First UV set.
    pub uvs: Vec<Vec2>,
    /// Linear RGBA colours.
    pub colors: Vec<Vec4>,
    /// Joint indices of skinned meshes.
    pub joint_indices: Vec<[u16; 4]>,
    /// Joint weights of skinned meshes.
    pub joint_weights: Vec<Vec4>,
}

impl WedgeAttributes {
    /// Copies each wedge's attributes from its source vertex.
    pub fn new(mesh: &MeshData, wedges: &Wedges) -> Self {
        fn pick<T: Copy>(all: &[T], src: &[u32]) -> Vec<T> {
            if all.is_empty() {
                Vec::new()
            } else {
                src.iter().map(|&v| all[v as usize]).collect()
            }
        }
        Self {
            normals: pick(&mesh.normals, &wedges.source),
            uvs: pick(&mesh.uvs, &wedges.source),
            colors: pick(&mesh.colors, &wedges.source),
            joint_indices: pick(&mesh.joint_indices, &wedges.source),
            joint_weights: pick(&mesh.joint_weights, &wedges.source),
        }
    }

    /// Whether there is anything to blend.
    pub fn is_empty(&self) -> bool {
        self.normals.is_empty()
            && self.uvs.is_empty()
            && self.colors.is_empty()
            && self.joint_indices.is_empty()
    }

    /// Sets wedge `keep` to the attributes at parameter `t` (0 = `keep`, 1 = `other`) along
    /// the collapsed edge.
    ///
    /// ```
    /// use bevy_walkthrough::lod::qem::attributes::WedgeAttributes;
    /// use glam::{Vec2, Vec4};
    /// let mut a = WedgeAttributes {
    ///     uvs: vec![Vec2::ZERO, Vec2::ONE],
    ///     joint_indices: vec![[1, 0, 0, 0], [2, 0, 0, 0]],
    ///     joint_weights: vec![Vec4::X, Vec4::X],
    ///     ..Default::default()
    /// };
    /// a.blend(0, 1, 0.75);
    /// assert_eq!(a.uvs[0], Vec2::splat(0.75));
    /// assert_eq!(a.joint_indices[0], [2, 0, 0, 0]); // nearer to the other end
    /// ```
    pub fn blend(&mut self, keep: u32, other: u32, t: f32) {
        let (k, o) = (keep as usize, other as usize);
        if !self.normals.is_empty() {
            let n = self.normals[k].lerp(self.normals[o], t);
            self.normals[k] = n.try_normalize().unwrap_or(self.normals[k]);
        }
        if !self.uvs.is_empty() {
            self.uvs[k] = self.uvs[k].lerp(self.uvs[o], t);
        }
        if !self.colors.is_empty() {
            self.colors[k] = self.colors[k].lerp(self.colors[o], t);
        }
        if t > 0.5 {
            if !self.joint_indices.is_empty() {
                self.joint_indices[k] = self.joint_indices[o];
            }
            if !self.joint_weights.is_empty() {
                self.joint_weights[k] = self.joint_weights[o];
            }
        }
    }
}

/// Builds the output mesh from the live triangles.
///
/// `tris` are wedge triangles with their material; `positions[p]` is each point's final
/// position in model units. Returns the mesh and, for each output vertex, its source vertex.
pub fn compact_output(
    live: impl Iterator<Item = ([u32; 3], u32)>,
    wedges: &Wedges,
    attributes: &WedgeAttributes,
    positions: &[DVec3],
    with_materials: bool,
) -> (MeshData, Vec<u32>) {
    let live: Vec<([u32; 3], u32)> = live.collect();
    let mut new_index = vec![u32::MAX; wedges.source.len()];
    for (tri, _) in &live {
        for &w in tri {
            new_index[w as usize] = 0;
        }
    }
    let mut order = Vec::new();
    for (w, slot) in new_index.iter_mut().enumerate() {
        if *slot == 0 {
            *slot = order.len() as u32;
            order.push(w);
        }
    }
    fn gather<T: Copy>(all: &[T], order: &[usize]) -> Vec<T> {
        if all.is_empty() {
            Vec::new()
        } else {
            order.iter().map(|&w| all[w]).collect()
        }
    }
    let mesh = MeshData {
        positions: order
            .iter()
            .map(|&w| positions[wedges.point[w] as usize].as_vec3())
            .collect(),
        indices: live
            .iter()
            .flat_map(|(t, _)| t.map(|w| new_index[w as usize]))
            .collect(),
        normals: gather(&attributes.normals, &order),
        uvs: gather(&attributes.uvs, &order),
        // Tangents are not interpolated: a level has none (Bevy can regenerate them).
        tangents: Vec::new(),
        colors: gather(&attributes.colors, &order),
        joint_indices: gather(&attributes.joint_indices, &order),
        joint_weights: gather(&attributes.joint_weights, &order),
        triangle_materials: if with_materials {
            live.iter().map(|(_, m)| *m).collect()
        } else {
            Vec::new()
        },
    };
    let sources = order.iter().map(|&w| wedges.source[w]).collect();
    (mesh, sources)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_duplicates_are_one_wedge_and_materials_split_wedges() {
        let mesh = MeshData {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::ZERO, Vec3::NEG_X],
            normals: vec![Vec3::Z; 5],
            indices: vec![0, 1, 2, 3, 2, 4],
            triangle_materials: vec![0, 0],
            ..Default::default()
        };
        let welded = super::super::topology::weld_positions(&mesh.positions);
        let w = build_wedges(&mesh, &welded);
        assert_eq!(w.corners[0][0], w.corners[1][0], "same position and normal");
        let mut two = mesh.clone();
        two.triangle_materials = vec![0, 1];
        let w = build_wedges(&two, &welded);
        assert_ne!(w.corners[0][0], w.corners[1][0], "material border");
        assert_ne!(
            w.corners[0][2], w.corners[1][1],
            "shared vertex 2, two materials"
        );
    }

    #[test]
    fn blend_keeps_normals_unit_and_skinning_discrete() {
        let mut a = WedgeAttributes {
            normals: vec![Vec3::X, Vec3::Y],
            joint_indices: vec![[1, 2, 0, 0], [3, 4, 0, 0]],
            joint_weights: vec![Vec4::new(0.5, 0.5, 0.0, 0.0), Vec4::X],
            ..Default::default()
        };
        a.blend(0, 1, 0.25);
        assert!((a.normals[0].length() - 1.0).abs() < 1e-6);
        assert_eq!(a.joint_indices[0], [1, 2, 0, 0]);
        assert_eq!(a.joint_weights[0], Vec4::new(0.5, 0.5, 0.0, 0.0));
    }

    #[test]
    fn output_keeps_only_used_wedges_in_order() {
        let wedges = Wedges {
            source: vec![0, 1, 2, 3],
            point: vec![0, 1, 2, 3],
            corners: vec![],
        };
        let attrs = WedgeAttributes::default();
        let pos = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
        let (mesh, src) =
            compact_output([([3, 1, 0], 0)].into_iter(), &wedges, &attrs, &pos, false);
        assert_eq!(src, vec![0, 1, 3]);
        assert_eq!(mesh.indices, vec![2, 1, 0]);
        assert_eq!(mesh.positions[2], Vec3::Z);
    }
}
