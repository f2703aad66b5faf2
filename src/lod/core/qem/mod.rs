//! Improved QEM mesh simplifier (paper III.F), pure Rust over slices and glam.
//!
//! [`simplify`] reduces an indexed triangle mesh by greedy edge collapses ordered by
//! Garland–Heckbert quadric error, with the paper's improvements: vertex quadrics weighted by
//! discrete Gaussian curvature (eqs. 11–12, [`curvature`]), boundary handling ("if it is a
//! boundary, set Δ(h) = inf", or boundary-plane quadrics), and a priority queue re-costed after
//! each collapse. The pipeline, one named step each:
//!
//! 1. **Validate** the input ([`MeshData::validate`]): index range, attribute lengths, finite
//!    positions. Bad input is an error, never a panic.
//! 2. **Weld** vertices by position into points ([`topology::weld_positions`]) and group
//!    corners into attribute *wedges* ([`attributes::build_wedges`]); drop triangles that use a
//!    point twice.
//! 3. **Normalise** positions into the unit cube (`f64`), so thresholds and results do not
//!    depend on the model's scale.
//! 4. **Classify** points and edges ([`topology::classify`]): interior, border, seam,
//!    non-manifold; then apply the border and seam policies of [`SimplifyOptions`].
//! 5. **Quadrics** ([`setup`]): area-weighted face planes, scaled per vertex by the curvature
//!    weight, plus border, seam and (optionally) crease edge planes and a small regulariser.
//! 6. **Collapse** ([`collapse`]): a monotone radix queue ([`heap`]) with lazy invalidation,
//!    validity checks (link condition, flips, degenerate triangles, seams), the deviation from
//!    the input surface each point stands for ([`footprint`]), which re-queues collapses that
//!    would move the surface further than their quadric says, and re-costing of the kept
//!    point's edges; stop at the target triangle count or the error limit.
//! 7. **Output** ([`attributes::compact_output`]): live triangles over the wedges still used,
//!    attributes interpolated where vertices moved, positions back in model units.
//!
//! ```
//! use bevy_walkthrough::lod::qem::{simplify, MeshData, SimplifyOptions, StopReason};
//! use glam::Vec3;
//! // A 9×9 grid of a flat square: 128 triangles that can all but vanish in error terms.
//! let n = 9u32;
//! let positions = (0..n * n).map(|i| Vec3::new((i % n) as f32, (i / n) as f32, 0.0)).collect();
//! let mut indices = Vec::new();
//! for j in 0..n - 1 {
//!     for i in 0..n - 1 {
//!         let a = j * n + i;
//!         indices.extend([a, a + 1, a + n + 1, a, a + n + 1, a + n]);
//!     }
//! }
//! let mesh = MeshData { positions, indices, ..Default::default() };
//! let out = simplify(&mesh, &SimplifyOptions::to_triangles(8)).unwrap();
//! assert_eq!(out.triangles, 8);
//! assert_eq!(out.stop, StopReason::ReachedTarget);
//! assert!(out.relative_error < 1e-3, "a plane stays a plane");
//! ```

pub mod attributes;
pub mod collapse;
pub mod corners;
pub mod curvature;
pub mod footprint;
pub mod heap;
pub mod order;
pub mod quadric;
pub mod setup;
pub mod topology;
pub mod validate;

pub use crate::mesh::core::{MeshData, MeshError};

/// Where a collapsed edge's merged vertex goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Placement {
    /// The quadric's minimiser (3×3 solve), falling back to the best of endpoints and
    /// midpoint; attributes are interpolated. Compare with `meshopt::simplify_with_update`.
    #[default]
    Optimal,
    /// One of the endpoints: the output uses a subset of the input vertices, unchanged.
    /// Compare with `meshopt::simplify`.
    Endpoints,
}

/// How open borders are treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BoundaryMode {
    /// Border vertices never move or disappear (the paper's infinite cost): the border is kept
    /// exactly, so LOD pieces that meet along it never crack.
    Lock,
    /// Border vertices slide along the border, held there by edge-plane quadrics weighted by
    /// [`SimplifyOptions::boundary_weight`].
    #[default]
    Planes,
}

/// How attribute seams (UV, hard normals, material borders) are treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeamMode {
    /// Seam vertices never move or disappear.
    Lock,
    /// Seam vertices collapse only along the seam onto another seam vertex, keeping its
    /// position and attributes, so both sides of the seam stay matched.
    #[default]
    Slide,
}

/// Settings of [`simplify`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimplifyOptions {
    /// Stop once this many triangles or fewer are left (0: as far as the error limit and
    /// topology allow).
    pub target_triangles: usize,
    /// Stop before a collapse whose error exceeds this fraction of the bounding-box diagonal
    /// (`f32::INFINITY`: no limit).
    pub max_error: f32,
    /// Vertex placement.
    pub placement: Placement,
    /// Border policy.
    pub boundary: BoundaryMode,
    /// Weight of border edge planes relative to face planes (with [`BoundaryMode::Planes`]).
    pub boundary_weight: f32,
    /// Seam policy.
    pub seams: SeamMode,
    /// Curvature weighting strength `s` in `w = 1 + s·k` (0: plain QEM).
    pub curvature_strength: f32,
    /// The paper's boundary threshold `w` applied to creases: a manifold edge whose face
    /// normals have a cosine below this gets edge-plane quadrics like a border (`None`: off).
    pub crease_threshold: Option<f32>,
}

impl Default for SimplifyOptions {
    fn default() -> Self {
        Self {
            target_triangles: 0,
            max_error: f32::INFINITY,
            placement: Placement::Optimal,
            boundary: BoundaryMode::Planes,
            boundary_weight: 10.0,
            seams: SeamMode::Slide,
            curvature_strength: 1.0,
            crease_threshold: None,
        }
    }
}

impl SimplifyOptions {
    /// Default options aiming at `triangles` triangles, with no error limit.
    ///
    /// ```
    /// use bevy_walkthrough::lod::qem::SimplifyOptions;
    /// assert_eq!(SimplifyOptions::to_triangles(500).target_triangles, 500);
    /// ```
    pub fn to_triangles(triangles: usize) -> Self {
        Self {
            target_triangles: triangles,
            ..Self::default()
        }
    }

    /// Default options aiming at an error of `relative` times the bounding-box diagonal.
    ///
    /// ```
    /// use bevy_walkthrough::lod::qem::SimplifyOptions;
    /// let o = SimplifyOptions::to_error(0.01);
    /// assert_eq!((o.target_triangles, o.max_error), (0, 0.01));
    /// ```
    pub fn to_error(relative: f32) -> Self {
        Self {
            max_error: relative,
            ..Self::default()
        }
    }
}

/// Why [`simplify`] stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The target triangle count was reached (or, on a closed mesh, where every collapse
    /// removes two triangles, an odd target was missed by one).
    ReachedTarget,
    /// The next collapse would have exceeded the error limit.
    ErrorLimit,
    /// No valid collapse was left (topology, locks or flips).
    NoCollapse,
}

/// Result of [`simplify`].
#[derive(Debug, Clone, PartialEq)]
pub struct Simplified {
    /// The simplified mesh, with the input's attributes carried (and interpolated).
    pub mesh: MeshData,
    /// For each output vertex, the input vertex it descends from.
    pub source_vertex: Vec<u32>,
    /// Triangles left (`mesh.triangle_count()`).
    pub triangles: usize,
    /// Why it stopped.
    pub stop: StopReason,
    /// Largest collapse error, in model units: the deviation of each performed collapse from
    /// the input surface, measured at the footprint probes of [`footprint`] (input points and
    /// triangle centroids, new triangle centroids), or its quadric error where that is larger.
    /// Close to, but not, a full Hausdorff distance; see `lod::metrics` for that.
    pub error: f32,
    /// `error` divided by the bounding-box diagonal.
    pub relative_error: f32,
    /// Number of edge collapses performed.
    pub collapses: usize,
}

/// Simplifies `mesh` as `options` ask (see the module docs for the pipeline).
///
/// ```
/// use bevy_walkthrough::lod::qem::{simplify, MeshData, SimplifyOptions};
/// use glam::Vec3;
/// // A tetrahedron has no valid collapse: it stays at 4 faces whatever the target.
/// let mesh = MeshData {
///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
///     indices: vec![0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3],
///     ..Default::default()
/// };
/// let out = simplify(&mesh, &SimplifyOptions::to_triangles(0)).unwrap();
/// assert_eq!(out.triangles, 4);
/// ```
pub fn simplify(mesh: &MeshData, options: &SimplifyOptions) -> Result<Simplified, MeshError> {
    mesh.validate()?;
    let welded = topology::weld_positions(&mesh.positions);
    let wedges = attributes::build_wedges(mesh, &welded);
    let frame = setup::Frame::of(&mesh.positions);
    let mut work = setup::work_mesh(mesh, &welded, &wedges, &frame);
    let tri_wedges = if work.plain { &work.tris } else { &work.wedges };
    let class = topology::classify(&work.tris, tri_wedges, work.verts.len());
    setup::apply_policies(&mut work, &class, options);
    setup::fill_quadrics(&mut work, &class, options);
    let mut attrs = attributes::WedgeAttributes::new(mesh, &wedges);
    let goal = collapse::Goal {
        target_triangles: options.target_triangles,
        max_error: frame.relative_to_unit(options.max_error),
        placement: options.placement,
    };
    let n = work.verts.len();
    let mut m = collapse::WorkMesh {
        corners: corners::Corners::new(std::mem::take(&mut work.tris), n),
        verts: work.verts.iter().map(|v| v.to_vert()).collect(),
        wedges: std::mem::take(&mut work.wedges),
        plain: work.plain,
    };
    let outcome = collapse::Collapser::new(&mut m, &mut attrs, goal).run(&class.twins);
    drop(class);
    // Positions per welded point; points that never moved keep their input position.
    let mut positions = vec![glam::DVec3::ZERO; welded.first_vertex.len()];
    for (v, &point) in m.verts.iter().zip(&work.points) {
        positions[point as usize] = if v.moved {
            frame.to_model(v.pos.as_dvec3())
        } else {
            mesh.positions[welded.first_vertex[point as usize] as usize].as_dvec3()
        };
    }
    let (materials, points) = (&work.materials, &work.points);
    let live = m
        .corners
        .tris
        .iter()
        .enumerate()
        .filter(|(_, t)| t[0] != corners::DEAD)
        .map(|(i, t)| {
            if m.plain {
                (t.map(|p| points[p as usize]), 0)
            } else {
                (m.wedges[i], materials[i])
            }
        });
    let with_materials = !mesh.triangle_materials.is_empty();
    let (out, source_vertex) =
        attributes::compact_output(live, &wedges, &attrs, &positions, with_materials);
    let error = frame.unit_to_model(outcome.error);
    Ok(Simplified {
        triangles: out.triangle_count(),
        mesh: out,
        source_vertex,
        stop: outcome.stop,
        error: error as f32,
        relative_error: (error / frame.diagonal.max(f64::MIN_POSITIVE)) as f32,
        collapses: outcome.collapses,
    })
}

#[cfg(test)]
pub(crate) mod tests;
