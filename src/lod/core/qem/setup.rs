//! Prepares the working mesh for the collapse loop (paper III.F, steps 2–3).
//!
//! Stages:
//! 1. **Frame** ([`Frame`]): positions move into the unit cube (minimum corner at the origin,
//!    largest extent 1) in `f64`, which makes every threshold relative to the model's size.
//! 2. **Work mesh** (`work_mesh`): point triangles from the wedges; triangles that use a point
//!    twice are dropped (they have no area and no valid collapse).
//! 3. **Policies** (`apply_policies`): border flags from the border edges; a locked border or
//!    locked seams turn those points into [`VertexKind::Locked`] (the paper's `Δ(h) = inf`).
//! 4. **Quadrics** (`fill_quadrics`): each point sums the planes of its triangles weighted
//!    by √area (as meshoptimizer does: the error then scales linearly, which keeps small sharp
//!    features from being outvoted by large flat faces), scaled by its curvature weight
//!    (eq. 11, see [`super::curvature`]); border edges (with [`BoundaryMode::Planes`]), seam
//!    edges and, with a crease threshold, sharp manifold edges add edge planes weighted by
//!    their length; a point quadric of weight [`REGULARISER`] × weight keeps flat regions
//!    solvable without moving anything measurably.

use glam::{DVec3, Vec3};

use super::attributes::Wedges;
use super::collapse::Vert;
use super::curvature::{CurvatureSums, weights_from_sums};
use super::order::{spatial_order, triangle_order};
use super::quadric::{LocalQuadric, Quadric};
use super::topology::{Classification, EdgeSide, NO_TWIN, VertexKind, Welded};
use super::{BoundaryMode, MeshData, SeamMode, SimplifyOptions};

/// Relative weight of the point regulariser in each vertex quadric.
pub const REGULARISER: f64 = 1e-7;

/// Weight of seam edge planes relative to face planes.
pub const SEAM_WEIGHT: f64 = 1.0;

/// The affine map between model units and the unit frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Minimum corner of the bounding box.
    pub min: DVec3,
    /// Largest extent of the bounding box (1 when the box is a point).
    pub scale: f64,
    /// Length of the bounding-box diagonal.
    pub diagonal: f64,
}

impl Frame {
    /// The frame of a set of positions.
    ///
    /// ```
    /// use bevy_walkthrough::lod::qem::setup::Frame;
    /// use glam::Vec3;
    /// let f = Frame::of(&[Vec3::ZERO, Vec3::new(4.0, 3.0, 0.0)]);
    /// assert_eq!((f.scale, f.diagonal), (4.0, 5.0));
    /// assert_eq!(f.to_unit(Vec3::new(4.0, 3.0, 0.0)).x, 1.0);
    /// ```
    pub fn of(positions: &[Vec3]) -> Self {
        let (lo, hi) = positions.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(p.as_dvec3()), hi.max(p.as_dvec3())),
        );
        if positions.is_empty() {
            return Self {
                min: DVec3::ZERO,
                scale: 1.0,
                diagonal: 0.0,
            };
        }
        let extent = hi - lo;
        let scale = extent.max_element();
        Self {
            min: lo,
            scale: if scale > 0.0 { scale } else { 1.0 },
            diagonal: extent.length(),
        }
    }

    /// Model position to the unit frame.
    pub fn to_unit(&self, p: Vec3) -> DVec3 {
        (p.as_dvec3() - self.min) / self.scale
    }

    /// Unit frame position back to model units.
    pub fn to_model(&self, p: DVec3) -> DVec3 {
        p * self.scale + self.min
    }

    /// A length in the unit frame, in model units.
    pub fn unit_to_model(&self, d: f64) -> f64 {
        d * self.scale
    }

    /// A length given as a fraction of the diagonal, in the unit frame.
    pub fn relative_to_unit(&self, relative: f32) -> f64 {
        if relative.is_nan() {
            return f64::INFINITY;
        }
        f64::from(relative) * self.diagonal / self.scale
    }
}

/// A point while the quadrics are being built, in `f64`.
#[derive(Debug, Clone, Copy)]
pub(super) struct SetupVert {
    /// Accumulated quadric (global frame).
    pub(super) q: Quadric,
    /// Position (unit frame).
    pub(super) pos: DVec3,
    /// Total weight of the face planes, before curvature weighting.
    pub(super) area: f64,
    /// How it may take part in collapses.
    pub(super) kind: VertexKind,
    /// Whether it lies on a border.
    pub(super) border: bool,
}

impl SetupVert {
    /// The compact point the collapse loop works on (quadric around the point, in `f32`).
    pub(super) fn to_vert(self) -> Vert {
        Vert {
            q: LocalQuadric::around(&self.q, self.pos),
            pos: self.pos.as_vec3(),
            area: self.area as f32,
            kind: self.kind,
            border: self.border,
            moved: false,
        }
    }
}

/// The working data before the collapse loop takes over.
#[derive(Debug, Clone)]
pub(super) struct WorkSetup {
    /// Points.
    pub(super) verts: Vec<SetupVert>,
    /// Triangles as points (those that repeat a point are dropped).
    pub(super) tris: Vec<[u32; 3]>,
    /// Triangles as wedges.
    pub(super) wedges: Vec<[u32; 3]>,
    /// Material of each work triangle (0 when the input has none).
    pub(super) materials: Vec<u32>,
    /// True when the mesh has no attributes and no materials (wedges are points).
    pub(super) plain: bool,
    /// For each work point, the welded point (of [`Welded`]) it is.
    pub(super) points: Vec<u32>,
}

/// Builds the working mesh in the unit frame, without triangles that repeat a point, in
/// spatial order (see [`super::order`]).
pub(super) fn work_mesh(
    mesh: &MeshData,
    welded: &Welded,
    wedges: &Wedges,
    frame: &Frame,
) -> WorkSetup {
    let unit: Vec<DVec3> = welded
        .first_vertex
        .iter()
        .map(|&v| frame.to_unit(mesh.positions[v as usize]))
        .collect();
    let points = spatial_order(&unit);
    let mut rank = vec![0u32; points.len()];
    for (new, &old) in points.iter().enumerate() {
        rank[old as usize] = new as u32;
    }
    let verts = points
        .iter()
        .map(|&old| SetupVert {
            q: Quadric::default(),
            pos: unit[old as usize],
            area: 0.0,
            kind: VertexKind::Interior,
            border: false,
        })
        .collect();
    let plain = !mesh.has_attributes() && mesh.triangle_materials.is_empty();
    let mut tris = Vec::with_capacity(wedges.corners.len());
    let mut kept = Vec::with_capacity(wedges.corners.len());
    for (t, w) in wedges.corners.iter().enumerate() {
        let p = w.map(|x| rank[wedges.point[x as usize] as usize]);
        if p[0] != p[1] && p[1] != p[2] && p[2] != p[0] {
            tris.push(p);
            kept.push(t);
        }
    }
    let order = triangle_order(&tris, points.len());
    let tris = order.iter().map(|&i| tris[i as usize]).collect();
    let input_triangle = |i: u32| kept[i as usize];
    let (tri_wedges, materials) = if plain {
        (Vec::new(), Vec::new())
    } else {
        let t = || order.iter().map(|&i| input_triangle(i));
        (
            t().map(|i| wedges.corners[i]).collect(),
            t().map(|i| mesh.triangle_materials.get(i).copied().unwrap_or(0))
                .collect(),
        )
    };
    WorkSetup {
        verts,
        tris,
        wedges: tri_wedges,
        materials,
        plain,
        points,
    }
}

/// Copies the classification into the points and applies the border and seam policies.
pub(super) fn apply_policies(w: &mut WorkSetup, class: &Classification, options: &SimplifyOptions) {
    for (v, kind) in w.verts.iter_mut().zip(&class.kinds) {
        v.kind = *kind;
    }
    for e in &class.boundary_edges {
        let tri = w.tris[e.triangle as usize];
        let c = e.corner as usize;
        w.verts[tri[c] as usize].border = true;
        w.verts[tri[(c + 1) % 3] as usize].border = true;
    }
    for v in &mut w.verts {
        let lock = (v.kind == VertexKind::Seam && options.seams == SeamMode::Lock)
            || (v.border && options.boundary == BoundaryMode::Lock);
        if lock && v.kind != VertexKind::Complex {
            v.kind = VertexKind::Locked;
        }
    }
}

/// Fills every point's quadric (see the module docs).
pub(super) fn fill_quadrics(w: &mut WorkSetup, class: &Classification, options: &SimplifyOptions) {
    let strength = f64::from(options.curvature_strength);
    let mut sums = (strength > 0.0).then(|| CurvatureSums::new(w.verts.len()));
    for tri in &w.tris {
        let p = tri.map(|i| w.verts[i as usize].pos);
        let n = (p[1] - p[0]).cross(p[2] - p[0]);
        let double_area = n.length();
        if double_area > 0.0 && double_area.is_finite() {
            // √area weights: the error scales linearly with size, which keeps small, sharp
            // features (silhouettes) from being outvoted by large flat faces.
            let unit = n / double_area;
            let q = Quadric::from_plane(unit, -unit.dot(p[0]), (0.5 * double_area).sqrt());
            for &i in tri {
                w.verts[i as usize].q += q;
            }
        }
        if let Some(sums) = &mut sums {
            sums.add(*tri, p, double_area);
        }
    }
    for v in &mut w.verts {
        v.area = v.q.weight;
    }
    if let Some(sums) = &sums {
        let border: Vec<bool> = w.verts.iter().map(|v| v.border).collect();
        let weights = weights_from_sums(sums, &w.tris, &border, strength);
        for (v, cw) in w.verts.iter_mut().zip(&weights) {
            v.q = v.q.scaled(*cw);
        }
    }
    if options.boundary == BoundaryMode::Planes {
        let weight = f64::from(options.boundary_weight.max(0.0));
        add_edge_planes(w, &class.boundary_edges, weight);
    }
    add_edge_planes(w, &class.seam_edges, SEAM_WEIGHT);
    if let Some(threshold) = options.crease_threshold {
        let creases = crease_edges(w, &class.twins, f64::from(threshold));
        let weight = f64::from(options.boundary_weight.max(0.0));
        add_edge_planes(w, &creases, weight);
    }
    for v in &mut w.verts {
        let r = Quadric::from_point(v.pos, REGULARISER * v.q.weight);
        v.q += Quadric { weight: 0.0, ..r };
    }
}

/// Unit normal of a work triangle (zero when degenerate).
fn face_normal(w: &WorkSetup, t: usize) -> DVec3 {
    let [a, b, c] = w.tris[t].map(|i| w.verts[i as usize].pos);
    (b - a).cross(c - a).normalize_or_zero()
}

/// Adds a plane through each edge, perpendicular to its face, to both endpoints.
fn add_edge_planes(w: &mut WorkSetup, edges: &[EdgeSide], weight: f64) {
    if weight <= 0.0 {
        return;
    }
    for e in edges {
        let tri = w.tris[e.triangle as usize];
        let c = e.corner as usize;
        let (a, b) = (tri[c], tri[(c + 1) % 3]);
        let n = face_normal(w, e.triangle as usize);
        let (pa, pb) = (w.verts[a as usize].pos, w.verts[b as usize].pos);
        let q = Quadric::from_boundary_edge(pa, pb, n, weight);
        let q = Quadric { weight: 0.0, ..q };
        w.verts[a as usize].q += q;
        w.verts[b as usize].q += q;
    }
}

/// Both sides of every manifold edge whose face normals have a cosine below `threshold`
/// (the paper's `w = 0.9` boundary test, applied to creases).
fn crease_edges(w: &WorkSetup, twins: &[u32], threshold: f64) -> Vec<EdgeSide> {
    let mut out = Vec::new();
    for (h, &tw) in twins.iter().enumerate() {
        if tw == NO_TWIN || (tw as usize) < h {
            continue;
        }
        let (t, u) = (h >> 2, tw as usize >> 2);
        if face_normal(w, t).dot(face_normal(w, u)) < threshold {
            for x in [h, tw as usize] {
                out.push(EdgeSide {
                    triangle: (x >> 2) as u32,
                    corner: (x & 3) as u8,
                });
            }
        }
    }
    out
}
