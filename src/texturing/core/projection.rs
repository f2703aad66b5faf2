//! Planar projection UV mapping by patch direction (paper III.C, eq. 5).
//!
//! The paper projects each surface patch onto the coordinate plane (XY, YZ or ZX) that makes
//! the smallest angle with the patch's *general direction*: the average of its unit triangle
//! normals, `C = Σ n_i / PolyNum` (eq. 5), each normal from `(v1 - v2) × (v2 - v3)`.
//!
//! Stages:
//! 1. **Group** triangles into patches ([`group_patches`]): connected across shared edges
//!    (vertices welded by position, so split-vertex meshes connect), optionally only across
//!    edges whose faces turn by at most an angle (so a box splits into its six sides). Or bring
//!    your own per-triangle labels.
//! 2. **Direct** each patch: [`general_direction`] (eq. 5), then [`Facing::nearest`] picks the
//!    plane with the smallest angle and which side of it the patch faces.
//! 3. **Project** ([`project_patches`], [`box_mapping`]): vertices shared by patches facing
//!    differently are split; each vertex gets `uv = (right · p + offset.x, -(up · p) + offset.y)
//!    / texture_size`, where `right`/`up` are the image axes seen from the side the patch faces
//!    (never mirrored), `texture_size` and `offset` in world units, so textures keep their
//!    world scale whatever the object's size.
//!
//! Box mapping is the same projection with one patch per facing: each triangle goes to the
//! plane nearest its own normal.

use glam::{Vec2, Vec3};
use thiserror::Error;

/// Why a projection could not be made.
/// ```
/// use bevy_walkthrough::texturing::projection::{box_mapping, PlanarMapping, ProjectionError};
/// use glam::Vec3;
/// let e = box_mapping(&[Vec3::ZERO], &[0, 0], &PlanarMapping::default()).unwrap_err();
/// assert_eq!(e, ProjectionError::NotTriangles(2));
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ProjectionError {
    /// The index list is not a triangle list.
    #[error("index count {0} is not a multiple of 3")]
    NotTriangles(usize),
    /// An index points past the vertex array.
    #[error("index {index} is out of range for {vertices} vertices")]
    IndexOutOfRange {
        /// The offending index.
        index: u32,
        /// Number of vertices.
        vertices: usize,
    },
    /// A vertex position is NaN or infinite.
    #[error("vertex {0} is not finite")]
    NonFinite(usize),
    /// Patch labels do not match the triangles.
    #[error("{labels} patch labels for {triangles} triangles")]
    LabelCount {
        /// Labels given.
        labels: usize,
        /// Triangles in the mesh.
        triangles: usize,
    },
    /// A patch label is not below the triangle count.
    #[error("patch label {label} is not below the triangle count {triangles}")]
    LabelTooLarge {
        /// The offending label.
        label: u32,
        /// Triangles in the mesh.
        triangles: usize,
    },
    /// A patch's normals cancel out (a closed or degenerate patch), so it has no direction.
    #[error(
        "patch {0} has no general direction: its normals cancel (closed or degenerate); split it or use box_mapping"
    )]
    NoDirection(u32),
    /// Texture size or offset is unusable.
    #[error("texture_size must be positive and finite, offset finite")]
    BadMapping,
}

/// A coordinate plane to project onto.
/// ```
/// use bevy_walkthrough::texturing::projection::Plane;
/// assert_eq!(Plane::ZX.normal(), glam::Vec3::Y);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Plane {
    /// The XY plane (normal z).
    XY,
    /// The YZ plane (normal x).
    YZ,
    /// The ZX plane (normal y).
    ZX,
}

impl Plane {
    /// The plane's unit normal axis.
    pub fn normal(self) -> Vec3 {
        match self {
            Plane::XY => Vec3::Z,
            Plane::YZ => Vec3::X,
            Plane::ZX => Vec3::Y,
        }
    }
}

/// A plane and the side of it a patch faces.
/// ```
/// use bevy_walkthrough::texturing::projection::Facing;
/// use glam::Vec3;
/// // Seen from +x, the image's right is -z and its top +y.
/// assert_eq!(Facing::PosX.image_axes(), (Vec3::NEG_Z, Vec3::Y));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Facing {
    /// Faces +x (projected onto YZ).
    PosX,
    /// Faces -x.
    NegX,
    /// Faces +y (projected onto ZX).
    PosY,
    /// Faces -y.
    NegY,
    /// Faces +z (projected onto XY).
    PosZ,
    /// Faces -z.
    NegZ,
}

impl Facing {
    /// The facing whose plane makes the smallest angle with `direction`, i.e. whose axis is
    /// most aligned with it; `None` for a zero or non-finite direction. Ties go to z, then x.
    /// ```
    /// use bevy_walkthrough::texturing::projection::{Facing, Plane};
    /// use glam::Vec3;
    /// let f = Facing::nearest(Vec3::new(0.2, -0.9, 0.3)).unwrap();
    /// assert_eq!((f, f.plane()), (Facing::NegY, Plane::ZX));
    /// ```
    pub fn nearest(direction: Vec3) -> Option<Facing> {
        let a = direction.abs();
        if !direction.is_finite() || a.max_element() <= 1e-6 {
            return None;
        }
        Some(if a.z >= a.x && a.z >= a.y {
            if direction.z >= 0.0 {
                Facing::PosZ
            } else {
                Facing::NegZ
            }
        } else if a.x >= a.y {
            if direction.x >= 0.0 {
                Facing::PosX
            } else {
                Facing::NegX
            }
        } else if direction.y >= 0.0 {
            Facing::PosY
        } else {
            Facing::NegY
        })
    }

    /// The plane projected onto.
    pub fn plane(self) -> Plane {
        match self {
            Facing::PosX | Facing::NegX => Plane::YZ,
            Facing::PosY | Facing::NegY => Plane::ZX,
            Facing::PosZ | Facing::NegZ => Plane::XY,
        }
    }

    /// The image's right and up axes seen from the side this facing points to.
    pub fn image_axes(self) -> (Vec3, Vec3) {
        match self {
            Facing::PosZ => (Vec3::X, Vec3::Y),
            Facing::NegZ => (Vec3::NEG_X, Vec3::Y),
            Facing::PosX => (Vec3::NEG_Z, Vec3::Y),
            Facing::NegX => (Vec3::Z, Vec3::Y),
            Facing::PosY => (Vec3::X, Vec3::NEG_Z),
            Facing::NegY => (Vec3::X, Vec3::Z),
        }
    }
}

/// World-unit placement of a projected texture.
/// ```
/// use bevy_walkthrough::texturing::projection::{Facing, PlanarMapping};
/// use glam::{Vec2, Vec3};
/// // A 0.5 m tile, shifted by a quarter tile.
/// let m = PlanarMapping { texture_size: Vec2::splat(0.5), offset: Vec2::new(0.125, 0.0) };
/// assert_eq!(m.uv(Vec3::new(0.375, 0.0, 0.0), Facing::PosZ), Vec2::new(1.0, 0.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarMapping {
    /// World size of one texture repeat (width, height).
    pub texture_size: Vec2,
    /// World offset added before dividing by the size.
    pub offset: Vec2,
}

impl Default for PlanarMapping {
    fn default() -> Self {
        Self {
            texture_size: Vec2::ONE,
            offset: Vec2::ZERO,
        }
    }
}

impl PlanarMapping {
    /// The UV of `p` projected for `facing`.
    /// ```
    /// use bevy_walkthrough::texturing::projection::{Facing, PlanarMapping};
    /// use glam::{Vec2, Vec3};
    /// let m = PlanarMapping { texture_size: Vec2::splat(2.0), offset: Vec2::ZERO };
    /// assert_eq!(m.uv(Vec3::new(1.0, -4.0, 9.0), Facing::PosZ), Vec2::new(0.5, 2.0));
    /// ```
    pub fn uv(&self, p: Vec3, facing: Facing) -> Vec2 {
        let (right, up) = facing.image_axes();
        (Vec2::new(right.dot(p), -up.dot(p)) + self.offset) / self.texture_size
    }

    fn check(&self) -> Result<(), ProjectionError> {
        if self.texture_size.is_finite()
            && self.texture_size.min_element() > 0.0
            && self.offset.is_finite()
        {
            Ok(())
        } else {
            Err(ProjectionError::BadMapping)
        }
    }
}

/// How [`group_patches`] joins triangles.
/// ```
/// use bevy_walkthrough::texturing::projection::Grouping;
/// let sides = Grouping::Smooth { max_angle: 30f32.to_radians() };
/// assert_ne!(sides, Grouping::Connected);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Grouping {
    /// Every edge-connected set of triangles is one patch.
    Connected,
    /// Join across an edge only if the two faces' normals differ by at most `max_angle` radians.
    Smooth {
        /// Largest angle between neighbouring face normals within a patch.
        max_angle: f32,
    },
}

/// A mesh whose vertices were split where patches meet, with projected UVs.
/// ```
/// use bevy_walkthrough::texturing::projection::{box_mapping, PlanarMapping};
/// use glam::Vec3;
/// let out = box_mapping(&[Vec3::ZERO, Vec3::X, Vec3::Y], &[0, 1, 2], &PlanarMapping::default()).unwrap();
/// assert_eq!(out.source, vec![0, 1, 2]); // copy other attributes through `source`
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UvMesh {
    /// Positions (copied from the input).
    pub positions: Vec<Vec3>,
    /// The projected texture coordinates.
    pub uvs: Vec<Vec2>,
    /// Triangle list over the new vertices, same triangle order as the input.
    pub indices: Vec<u32>,
    /// For each new vertex, the input vertex it copies (to carry normals, colours, …).
    pub source: Vec<u32>,
    /// The facing chosen for each patch label (indexed by label).
    pub facings: Vec<Facing>,
}

/// The unit normal of triangle `(v1, v2, v3)`: `(v1 - v2) × (v2 - v3)`, zero if degenerate.
/// ```
/// use bevy_walkthrough::texturing::projection::triangle_normal;
/// use glam::Vec3;
/// assert_eq!(triangle_normal(Vec3::ZERO, Vec3::X, Vec3::Y), Vec3::Z);
/// ```
pub fn triangle_normal(v1: Vec3, v2: Vec3, v3: Vec3) -> Vec3 {
    (v1 - v2).cross(v2 - v3).normalize_or_zero()
}

/// The general direction of the triangles `triangles` (indices into the triangle list):
/// the mean of their unit normals (eq. 5). Not normalised; near zero if they cancel.
/// ```
/// use bevy_walkthrough::texturing::projection::general_direction;
/// use glam::Vec3;
/// let pos = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
/// let idx = [0, 1, 2, 0, 3, 1];
/// let c = general_direction(&pos, &idx, &[0, 1]);
/// assert!((c - Vec3::new(0.0, 0.5, 0.5)).length() < 1e-6);
/// ```
pub fn general_direction(positions: &[Vec3], indices: &[u32], triangles: &[usize]) -> Vec3 {
    if triangles.is_empty() {
        return Vec3::ZERO;
    }
    let sum: Vec3 = triangles
        .iter()
        .filter_map(|&t| indices.get(3 * t..3 * t + 3))
        .map(|tri| {
            let [a, b, c] = [0, 1, 2].map(|k| {
                positions
                    .get(tri[k] as usize)
                    .copied()
                    .unwrap_or(Vec3::ZERO)
            });
            triangle_normal(a, b, c)
        })
        .sum();
    sum / triangles.len() as f32
}

/// Labels every triangle with a patch number (0, 1, … in order of first triangle).
/// ```
/// use bevy_walkthrough::texturing::projection::{group_patches, Grouping};
/// use glam::Vec3;
/// // Two triangles sharing an edge, folded by 90°.
/// let pos = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
/// let idx = [0, 1, 2, 1, 0, 3];
/// assert_eq!(group_patches(&pos, &idx, Grouping::Connected).unwrap(), vec![0, 0]);
/// let split = Grouping::Smooth { max_angle: 0.5 };
/// assert_eq!(group_patches(&pos, &idx, split).unwrap(), vec![0, 1]);
/// ```
pub fn group_patches(
    positions: &[Vec3],
    indices: &[u32],
    grouping: Grouping,
) -> Result<Vec<u32>, ProjectionError> {
    check_mesh(positions, indices)?;
    let weld = weld_by_position(positions);
    let tris = indices.len() / 3;
    let normals: Vec<Vec3> = (0..tris)
        .map(|t| face_normal(positions, indices, t))
        .collect();
    let mut edges: Vec<(u32, u32, usize)> = Vec::with_capacity(indices.len());
    for t in 0..tris {
        for k in 0..3 {
            let (a, b) = (
                weld[indices[3 * t + k] as usize],
                weld[indices[3 * t + (k + 1) % 3] as usize],
            );
            if a != b {
                edges.push((a.min(b), a.max(b), t));
            }
        }
    }
    edges.sort_unstable();
    let mut sets = DisjointSets::new(tris);
    let cos_limit = match grouping {
        Grouping::Connected => None,
        Grouping::Smooth { max_angle } => Some(max_angle.cos()),
    };
    for run in edges.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
        for pair in run.windows(2) {
            let (s, t) = (pair[0].2, pair[1].2);
            if cos_limit.is_none_or(|c| normals[s].dot(normals[t]) >= c) {
                sets.union(s, t);
            }
        }
    }
    Ok(sets.labels())
}

/// Projects each patch (per-triangle `labels`, each below the triangle count) onto the plane
/// nearest its general direction.
/// ```
/// use bevy_walkthrough::texturing::projection::{project_patches, Facing, PlanarMapping};
/// use glam::{Vec2, Vec3};
/// let pos = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
/// let idx = [0, 1, 2, 0, 2, 3];
/// let out = project_patches(&pos, &idx, &[0, 0], &PlanarMapping::default()).unwrap();
/// assert_eq!(out.facings, vec![Facing::PosZ]);
/// assert_eq!(out.uvs[2], Vec2::new(1.0, -1.0));
/// ```
pub fn project_patches(
    positions: &[Vec3],
    indices: &[u32],
    labels: &[u32],
    mapping: &PlanarMapping,
) -> Result<UvMesh, ProjectionError> {
    check_mesh(positions, indices)?;
    mapping.check()?;
    let tris = indices.len() / 3;
    if labels.len() != tris {
        return Err(ProjectionError::LabelCount {
            labels: labels.len(),
            triangles: tris,
        });
    }
    if let Some(&label) = labels.iter().find(|l| **l as usize >= tris) {
        return Err(ProjectionError::LabelTooLarge {
            label,
            triangles: tris,
        });
    }
    let patches = labels.iter().map(|l| *l as usize + 1).max().unwrap_or(0);
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); patches];
    for (t, l) in labels.iter().enumerate() {
        members[*l as usize].push(t);
    }
    let facings = members
        .iter()
        .enumerate()
        .map(|(l, tris)| {
            if tris.is_empty() {
                return Ok(Facing::PosZ);
            }
            Facing::nearest(general_direction(positions, indices, tris))
                .ok_or(ProjectionError::NoDirection(l as u32))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(emit(positions, indices, labels, facings, mapping))
}

/// Box mapping: every triangle is projected onto the plane nearest its own normal.
/// ```
/// use bevy_walkthrough::texturing::projection::{box_mapping, PlanarMapping};
/// use glam::Vec3;
/// let pos = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
/// let idx = [0, 2, 1, 0, 1, 3]; // one face looking -z, one looking -y
/// let out = box_mapping(&pos, &idx, &PlanarMapping::default()).unwrap();
/// assert_eq!(out.positions.len(), 6); // vertices 0 and 1 split between the two sides
/// ```
pub fn box_mapping(
    positions: &[Vec3],
    indices: &[u32],
    mapping: &PlanarMapping,
) -> Result<UvMesh, ProjectionError> {
    check_mesh(positions, indices)?;
    mapping.check()?;
    let all = [
        Facing::PosX,
        Facing::NegX,
        Facing::PosY,
        Facing::NegY,
        Facing::PosZ,
        Facing::NegZ,
    ];
    let labels: Vec<u32> = (0..indices.len() / 3)
        .map(|t| {
            let f = Facing::nearest(face_normal(positions, indices, t)).unwrap_or(Facing::PosZ);
            all.iter().position(|a| *a == f).unwrap_or(0) as u32
        })
        .collect();
    Ok(emit(positions, indices, &labels, all.to_vec(), mapping))
}

/// Splits vertices per label and writes the projected UVs.
fn emit(
    positions: &[Vec3],
    indices: &[u32],
    labels: &[u32],
    facings: Vec<Facing>,
    mapping: &PlanarMapping,
) -> UvMesh {
    // (label, source vertex) -> new vertex, resolved by sorting (deterministic, no hashing).
    let mut keys: Vec<(u32, u32, usize)> = indices
        .iter()
        .enumerate()
        .map(|(corner, &v)| (labels[corner / 3], v, corner))
        .collect();
    keys.sort_unstable();
    let mut out = UvMesh {
        indices: vec![0; indices.len()],
        facings,
        ..Default::default()
    };
    for run in keys.chunk_by(|a, b| (a.0, a.1) == (b.0, b.1)) {
        let (label, source, _) = run[0];
        let id = out.positions.len() as u32;
        let p = positions[source as usize];
        out.positions.push(p);
        out.uvs.push(mapping.uv(p, out.facings[label as usize]));
        out.source.push(source);
        for (_, _, corner) in run {
            out.indices[*corner] = id;
        }
    }
    out
}

fn face_normal(positions: &[Vec3], indices: &[u32], t: usize) -> Vec3 {
    let [a, b, c] = [0, 1, 2].map(|k| positions[indices[3 * t + k] as usize]);
    triangle_normal(a, b, c)
}

fn check_mesh(positions: &[Vec3], indices: &[u32]) -> Result<(), ProjectionError> {
    if !indices.len().is_multiple_of(3) {
        return Err(ProjectionError::NotTriangles(indices.len()));
    }
    if let Some(&index) = indices.iter().find(|i| **i as usize >= positions.len()) {
        return Err(ProjectionError::IndexOutOfRange {
            index,
            vertices: positions.len(),
        });
    }
    if let Some(v) = positions.iter().position(|p| !p.is_finite()) {
        return Err(ProjectionError::NonFinite(v));
    }
    Ok(())
}

/// One id per distinct position (exact, with -0.0 = 0.0), numbered in sorted order.
fn weld_by_position(positions: &[Vec3]) -> Vec<u32> {
    let key = |p: Vec3| (p + Vec3::ZERO).to_array().map(|c| c.to_bits());
    let mut order: Vec<u32> = (0..positions.len() as u32).collect();
    order.sort_unstable_by_key(|&i| key(positions[i as usize]));
    let mut ids = vec![0u32; positions.len()];
    let mut next = 0u32;
    for (k, &i) in order.iter().enumerate() {
        if k > 0 && key(positions[order[k - 1] as usize]) != key(positions[i as usize]) {
            next += 1;
        }
        ids[i as usize] = next;
    }
    ids
}

/// Union–find over triangle indices.
struct DisjointSets {
    parent: Vec<usize>,
}

impl DisjointSets {
    fn new(n: usize) -> Self {
        Self {
            parent: (0..n).collect(),
        }
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        // The smaller root wins, so labels do not depend on union order.
        if ra != rb {
            let (lo, hi) = (ra.min(rb), ra.max(rb));
            self.parent[hi] = lo;
        }
    }

    /// Labels 0, 1, … in order of each set's first member.
    fn labels(&mut self) -> Vec<u32> {
        let n = self.parent.len();
        let mut label = vec![u32::MAX; n];
        let mut out = Vec::with_capacity(n);
        let mut next = 0;
        for x in 0..n {
            let r = self.find(x);
            if label[r] == u32::MAX {
                label[r] = next;
                next += 1;
            }
            out.push(label[r]);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An axis-aligned box with `size`, 24 vertices (4 per side), counter-clockwise outside.
    fn split_box(size: Vec3) -> (Vec<Vec3>, Vec<u32>) {
        let mut pos = Vec::new();
        let mut idx = Vec::new();
        for axis in 0..3 {
            for sign in [1.0f32, -1.0] {
                let n =
                    Vec3::from_array(core::array::from_fn(|k| if k == axis { sign } else { 0.0 }));
                let a = Vec3::from_array(core::array::from_fn(|k| {
                    if k == (axis + 1) % 3 { 1.0 } else { 0.0 }
                }));
                let b = n.cross(a);
                let base = pos.len() as u32;
                for (s, t) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                    pos.push((n + a * s + b * t) * size * 0.5);
                }
                idx.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
            }
        }
        (pos, idx)
    }

    /// The same box with its 8 corners shared by all sides.
    fn welded_box() -> (Vec<Vec3>, Vec<u32>) {
        let (pos, idx) = split_box(Vec3::ONE);
        let mut corners: Vec<Vec3> = Vec::new();
        let idx = idx
            .iter()
            .map(|&i| {
                let p = pos[i as usize];
                match corners.iter().position(|c| *c == p) {
                    Some(k) => k as u32,
                    None => {
                        corners.push(p);
                        corners.len() as u32 - 1
                    }
                }
            })
            .collect();
        (corners, idx)
    }

    /// Each side's two triangles must map to an unmirrored square of the side's world size.
    fn assert_undistorted_sides(out: &UvMesh, scale: f32) {
        for side in out.indices.chunks_exact(6) {
            for tri in side.chunks_exact(3) {
                let [a, b, c] = [0, 1, 2].map(|k| tri[k] as usize);
                let (p, q) = (
                    out.positions[b] - out.positions[a],
                    out.positions[c] - out.positions[a],
                );
                let (d1, d2) = (out.uvs[b] - out.uvs[a], out.uvs[c] - out.uvs[a]);
                // Lengths and angles are kept: the UV Gram matrix equals the world one.
                assert!((d1.length() * scale - p.length()).abs() < 1e-6);
                assert!((d2.length() * scale - q.length()).abs() < 1e-6);
                assert!((d1.dot(d2) * scale * scale - p.dot(q)).abs() < 1e-6);
                // Counter-clockwise in world, so clockwise in v-down image space: not mirrored.
                assert!(d1.perp_dot(d2) < 0.0);
            }
        }
    }

    #[test]
    fn box_mapping_of_an_axis_aligned_box_gives_undistorted_unit_squares() {
        let (pos, idx) = split_box(Vec3::ONE);
        let out = box_mapping(&pos, &idx, &PlanarMapping::default()).unwrap();
        assert_eq!(out.positions.len(), 24);
        assert_undistorted_sides(&out, 1.0);
        for side in out.indices.chunks_exact(6) {
            let uvs: Vec<Vec2> = side.iter().map(|&i| out.uvs[i as usize]).collect();
            let (min, max) = uvs
                .iter()
                .fold((Vec2::MAX, Vec2::MIN), |(a, b), u| (a.min(*u), b.max(*u)));
            assert!(
                (max - min - Vec2::ONE).length() < 1e-6,
                "a unit square: {min} {max}"
            );
        }
    }

    #[test]
    fn patches_of_a_welded_box_split_into_six_sides_with_their_own_planes() {
        let (pos, idx) = welded_box();
        assert_eq!(pos.len(), 8);
        let labels = group_patches(&pos, &idx, Grouping::Smooth { max_angle: 0.1 }).unwrap();
        assert_eq!(labels, vec![0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5]);
        let out = project_patches(&pos, &idx, &labels, &PlanarMapping::default()).unwrap();
        assert_eq!(out.positions.len(), 24, "each corner split three ways");
        let mut facings = out.facings.clone();
        facings.sort();
        facings.dedup();
        assert_eq!(facings.len(), 6);
        assert_undistorted_sides(&out, 1.0);
        for (v, s) in out.source.iter().enumerate() {
            assert_eq!(out.positions[v], pos[*s as usize]);
        }
        // As one connected patch the normals cancel: a clear error, not a bad mapping.
        let one = group_patches(&pos, &idx, Grouping::Connected).unwrap();
        assert!(one.iter().all(|l| *l == 0));
        let e = project_patches(&pos, &idx, &one, &PlanarMapping::default()).unwrap_err();
        assert_eq!(e, ProjectionError::NoDirection(0));
        assert!(e.to_string().contains("no general direction"));
    }

    #[test]
    fn texture_size_and_offset_are_in_world_units() {
        let (pos, idx) = split_box(Vec3::new(3.0, 2.0, 1.0));
        let m = PlanarMapping {
            texture_size: Vec2::splat(0.5),
            offset: Vec2::new(0.25, 0.0),
        };
        let out = box_mapping(&pos, &idx, &m).unwrap();
        assert_undistorted_sides(&out, 0.5);
        // The +z side spans 3 x 2 world units, so 6 x 4 repeats of a 0.5-unit texture.
        let side: Vec<Vec2> = out.indices[24..30]
            .iter()
            .map(|&i| out.uvs[i as usize])
            .collect();
        let (min, max) = side
            .iter()
            .fold((Vec2::MAX, Vec2::MIN), |(a, b), u| (a.min(*u), b.max(*u)));
        assert!((max - min - Vec2::new(6.0, 4.0)).length() < 1e-5);
        assert!((min - Vec2::new(-2.5, -2.0)).length() < 1e-5, "{min}");
    }

    #[test]
    fn a_curved_patch_goes_to_the_plane_of_its_mean_normal() {
        // A shallow dome (spherical cap) facing mostly -x, tilted a little toward +y.
        let mut pos = Vec::new();
        let mut idx = Vec::new();
        let n = 8u32;
        for i in 0..=n {
            for j in 0..=n {
                let (a, b) = (i as f32 / n as f32 - 0.5, j as f32 / n as f32 - 0.5);
                pos.push(Vec3::new(
                    -1.0 + 0.3 * (a * a + b * b),
                    a + 0.4 * (b + 0.5),
                    b,
                ));
            }
        }
        for i in 0..n {
            for j in 0..n {
                let v = i * (n + 1) + j;
                idx.extend([v, v + 1, v + n + 1, v + 1, v + n + 2, v + n + 1]);
            }
        }
        let tris: Vec<usize> = (0..idx.len() / 3).collect();
        let c = general_direction(&pos, &idx, &tris);
        assert_eq!(Facing::nearest(c), Some(Facing::NegX), "{c}");
        let out =
            project_patches(&pos, &idx, &vec![0; tris.len()], &PlanarMapping::default()).unwrap();
        assert_eq!(out.facings, vec![Facing::NegX]);
        for (uv, p) in out.uvs.iter().zip(&out.positions) {
            assert_eq!(*uv, Vec2::new(p.z, -p.y));
        }
    }

    #[test]
    fn bad_input_gives_clear_errors() {
        let (pos, idx) = split_box(Vec3::ONE);
        let m = PlanarMapping::default();
        assert_eq!(
            box_mapping(&pos, &idx[..5], &m),
            Err(ProjectionError::NotTriangles(5))
        );
        let bad = [0, 1, 99];
        assert!(matches!(
            box_mapping(&pos, &bad, &m),
            Err(ProjectionError::IndexOutOfRange { index: 99, .. })
        ));
        let e = project_patches(&pos, &idx, &[0; 3], &m).unwrap_err();
        assert_eq!(
            e,
            ProjectionError::LabelCount {
                labels: 3,
                triangles: 12
            }
        );
        let mut big = vec![0; 12];
        big[4] = u32::MAX;
        assert!(matches!(
            project_patches(&pos, &idx, &big, &m),
            Err(ProjectionError::LabelTooLarge { .. })
        ));
        let zero = PlanarMapping {
            texture_size: Vec2::new(1.0, 0.0),
            ..m
        };
        assert_eq!(
            box_mapping(&pos, &idx, &zero),
            Err(ProjectionError::BadMapping)
        );
        let mut nan = pos.clone();
        nan[3].x = f32::NAN;
        assert_eq!(
            group_patches(&nan, &idx, Grouping::Connected),
            Err(ProjectionError::NonFinite(3))
        );
        assert_eq!(Facing::nearest(Vec3::ZERO), None);
    }
}
