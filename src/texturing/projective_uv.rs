//! Texture coordinates by a projection matrix fitted from feature points (paper III.C, eq. 6–9).
//!
//! The paper maps a grid point `X = (x, y, z, 1)` to homogeneous texture coordinates by a 3×4
//! matrix: `k (u, v, 1)ᵀ = H X` (eq. 6). Each feature point — a surface vertex whose texture
//! coordinate is known — gives two linear equations in the entries of `H`.
//!
//! Three fits, all in `f64`:
//! * [`fit_general`]: the full 3×4 `H` (11 degrees of freedom, at least 6 points in general
//!   position) by the normalised direct linear transform: both point sets are moved to their
//!   centroid and scaled (mean distance √3 in 3D, √2 in 2D), the homogeneous system `A h = 0` is
//!   solved by the right singular vector of the smallest singular value (a one-sided Jacobi SVD
//!   written here), and the normalisation is undone.
//! * [`fit_reduced`]: the paper's reduced form (eq. 7) for one patch projected onto a coordinate
//!   plane (picked per eq. 5 by [`super::projection::Facing::nearest`]):
//!   `u = (h1 p + h4) / (h3 d + 1)`, `v = (h2 q + h5) / (h3 d + 1)` with `(p, q)` the in-plane
//!   coordinates and `d` the depth along the plane's normal; linear least squares in h1..h5
//!   from at least 3 points. A patch whose feature points all lie at one depth cannot fix `h3`;
//!   it is then fitted with `h3 = 0` (exact for a flat patch parallel to the plane).
//! * [`from_single_feature`]: eq. 8–9 with a texture of known world size `m × n`: `h1 = 1/m`,
//!   `h2 = 1/n`, and the offsets `s, t` from one feature point. The paper's eq. 8 writes the
//!   third row as `(0, 0, 1, 1)`, which would divide by `z + 1` and make the result depend on
//!   where the origin is; we read it as the orthographic case `h3 = 0`, which is what eq. 7 gives
//!   for a projector at infinity.
//!
//! Every fit reports per-point residuals (texture-space distance). Too few points, non-finite
//! input, and collinear or coplanar configurations give a clear [`ProjectiveError`].

use glam::{DVec2, DVec3, Vec2, Vec3};
use thiserror::Error;

use super::projection::Plane;

/// Relative size below which a spread of points counts as zero.
const FLAT: f64 = 1e-6;

/// Why a projection could not be fitted or applied.
/// ```
/// use bevy_walkthrough::texturing::projective_uv::{fit_general, FeaturePoint, ProjectiveError};
/// use glam::{DVec2, DVec3};
/// let line: Vec<FeaturePoint> = (0..8)
///     .map(|i| FeaturePoint { position: DVec3::splat(i as f64), uv: DVec2::new(i as f64, 0.5) })
///     .collect();
/// assert_eq!(fit_general(&line).unwrap_err(), ProjectiveError::Collinear);
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ProjectiveError {
    /// Not enough feature points.
    #[error("{fit} needs at least {needed} feature points, got {got}")]
    TooFewPoints {
        /// Which fit.
        fit: &'static str,
        /// Minimum count.
        needed: usize,
        /// Count given.
        got: usize,
    },
    /// A feature point has a NaN or infinite coordinate.
    #[error("feature point {0} is not finite")]
    NonFinite(usize),
    /// The surface points lie on one line.
    #[error("the feature points are collinear: they cannot fix a projection")]
    Collinear,
    /// The surface points lie in one plane, so the 3×4 matrix is not unique.
    #[error(
        "the feature points are coplanar: the 3x4 matrix is not unique; use fit_reduced for a flat patch"
    )]
    Coplanar,
    /// The equations do not determine the matrix.
    #[error("degenerate feature points: {0}")]
    Degenerate(&'static str),
    /// A point maps to infinity (it lies on the projector's focal plane).
    #[error("point {0} lies on the projection's focal plane (w = 0)")]
    AtInfinity(usize),
    /// The texture size is zero or not finite.
    #[error("texture size must be non-zero and finite")]
    BadTextureSize,
}

/// A surface vertex and its known texture coordinate.
/// ```
/// use bevy_walkthrough::texturing::projective_uv::FeaturePoint;
/// use glam::{DVec2, DVec3};
/// let corner = FeaturePoint { position: DVec3::new(0.0, 1.2, 0.3), uv: DVec2::new(0.0, 1.0) };
/// assert_eq!(corner.uv.y, 1.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeaturePoint {
    /// Position on the surface.
    pub position: DVec3,
    /// Texture coordinate (any units: 0..1, pixels, centimetres, …).
    pub uv: DVec2,
}

/// A 3×4 projection: `k (u, v, 1)ᵀ = H (x, y, z, 1)ᵀ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProjectiveH {
    /// Rows of `H`.
    pub rows: [[f64; 4]; 3],
}

impl ProjectiveH {
    /// The texture coordinate of `p`; `None` where `w` is zero (or the result not finite).
    /// ```
    /// use bevy_walkthrough::texturing::projective_uv::ProjectiveH;
    /// use glam::{DVec2, DVec3};
    /// // A pinhole at the origin looking down +z with focal length 2.
    /// let h = ProjectiveH { rows: [[2.0, 0.0, 0.0, 0.0], [0.0, 2.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]] };
    /// assert_eq!(h.uv(DVec3::new(1.0, 3.0, 4.0)), Some(DVec2::new(0.5, 1.5)));
    /// assert_eq!(h.uv(DVec3::new(1.0, 3.0, 0.0)), None);
    /// ```
    pub fn uv(&self, p: DVec3) -> Option<DVec2> {
        let x = [p.x, p.y, p.z, 1.0];
        let r = self
            .rows
            .map(|row| row.iter().zip(&x).map(|(a, b)| a * b).sum::<f64>());
        let scale =
            self.rows[2].iter().map(|a| a.abs()).sum::<f64>() * (1.0 + p.abs().max_element());
        if r[2].is_nan() || r[2].abs() <= 1e-12 * scale {
            return None;
        }
        let uv = DVec2::new(r[0] / r[2], r[1] / r[2]);
        uv.is_finite().then_some(uv)
    }

    /// Texture coordinates of every vertex (for a mesh's `UV_0`).
    /// ```
    /// use bevy_walkthrough::texturing::projective_uv::ProjectiveH;
    /// use glam::{Vec2, Vec3};
    /// let h = ProjectiveH { rows: [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 2.0]] };
    /// assert_eq!(h.uvs(&[Vec3::new(2.0, 4.0, 9.0)]).unwrap(), vec![Vec2::new(1.0, 2.0)]);
    /// ```
    pub fn uvs(&self, positions: &[Vec3]) -> Result<Vec<Vec2>, ProjectiveError> {
        positions
            .iter()
            .enumerate()
            .map(|(i, p)| {
                self.uv(p.as_dvec3())
                    .map(|uv| uv.as_vec2())
                    .ok_or(ProjectiveError::AtInfinity(i))
            })
            .collect()
    }
}

/// The reduced projection of eq. 7 on a coordinate plane: `h = [h1, h2, h3, h4, h5]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReducedH {
    /// `h1..h5`.
    pub h: [f64; 5],
    /// The plane whose in-plane axes give `(p, q)` and whose normal gives the depth `d`:
    /// XY: `(x, y; z)`, YZ: `(z, y; x)`, ZX: `(x, z; y)`.
    pub plane: Plane,
}

impl ReducedH {
    /// The equivalent 3×4 matrix (eq. 7 for the XY plane, columns permuted for the others).
    /// ```
    /// use bevy_walkthrough::texturing::projective_uv::ReducedH;
    /// use bevy_walkthrough::texturing::projection::Plane;
    /// let r = ReducedH { h: [1.0, 2.0, 3.0, 4.0, 5.0], plane: Plane::XY };
    /// assert_eq!(r.to_general().rows, [[1.0, 0.0, 0.0, 4.0], [0.0, 2.0, 0.0, 5.0], [0.0, 0.0, 3.0, 1.0]]);
    /// ```
    pub fn to_general(&self) -> ProjectiveH {
        let [h1, h2, h3, h4, h5] = self.h;
        let (p, q, d) = axes(self.plane);
        let mut rows = [[0.0; 4]; 3];
        rows[0][p] = h1;
        rows[0][3] = h4;
        rows[1][q] = h2;
        rows[1][3] = h5;
        rows[2][d] = h3;
        rows[2][3] = 1.0;
        ProjectiveH { rows }
    }

    /// The texture coordinate of `p`; `None` where `h3 d + 1 = 0`.
    /// ```
    /// use bevy_walkthrough::texturing::projective_uv::ReducedH;
    /// use bevy_walkthrough::texturing::projection::Plane;
    /// use glam::{DVec2, DVec3};
    /// let r = ReducedH { h: [0.5, 0.5, 0.0, 0.0, 0.0], plane: Plane::XY };
    /// assert_eq!(r.uv(DVec3::new(2.0, 4.0, 7.0)), Some(DVec2::new(1.0, 2.0)));
    /// ```
    pub fn uv(&self, p: DVec3) -> Option<DVec2> {
        self.to_general().uv(p)
    }
}

/// A fitted projection and how well it reproduces its own feature points.
/// ```
/// use bevy_walkthrough::texturing::projective_uv::{fit_reduced, FeaturePoint};
/// use bevy_walkthrough::texturing::projection::Plane;
/// use glam::{DVec2, DVec3};
/// let pts = [(0.0, 0.0), (2.0, 1.0), (1.0, 3.0)]
///     .map(|(x, y)| FeaturePoint { position: DVec3::new(x, y, 0.0), uv: DVec2::new(x / 4.0, y / 4.0) });
/// let fit = fit_reduced(&pts, Plane::XY).unwrap();
/// assert_eq!(fit.residuals.len(), 3);
/// assert!(fit.max < 1e-12 && fit.rms <= fit.max);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Fit<H> {
    /// The fitted matrix.
    pub h: H,
    /// Texture-space distance between each feature point's given and computed coordinate.
    pub residuals: Vec<f64>,
    /// Root mean square of the residuals.
    pub rms: f64,
    /// Largest residual.
    pub max: f64,
}

/// Fits the general 3×4 `H` by the normalised DLT (at least 6 points, not coplanar).
/// ```
/// use bevy_walkthrough::texturing::projective_uv::{fit_general, FeaturePoint, ProjectiveH};
/// use glam::DVec3;
/// let truth = ProjectiveH { rows: [[3.0, 0.2, 0.1, 1.0], [0.1, 2.5, 0.3, 2.0], [0.01, 0.02, 0.05, 1.0]] };
/// let points: Vec<FeaturePoint> = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.2), (0.0, 1.0, 0.5), (1.0, 1.0, 0.0),
///     (0.5, 0.2, 1.0), (0.2, 0.8, 0.7), (0.9, 0.4, 0.4)]
///     .iter()
///     .map(|&(x, y, z)| {
///         let position = DVec3::new(x, y, z);
///         FeaturePoint { position, uv: truth.uv(position).unwrap() }
///     })
///     .collect();
/// let fit = fit_general(&points).unwrap();
/// assert!(fit.max < 1e-9);
/// ```
pub fn fit_general(points: &[FeaturePoint]) -> Result<Fit<ProjectiveH>, ProjectiveError> {
    check_points(points, "fit_general", 6)?;
    check_spread_3d(points)?;
    let (t3, s3) = normaliser_3d(points);
    let (t2, s2) = normaliser_2d(points);
    let mut a = Vec::with_capacity(points.len() * 24);
    for f in points {
        let x = (f.position - t3) * s3;
        let uv = (f.uv - t2) * s2;
        let xh = [x.x, x.y, x.z, 1.0];
        for (k, c) in [uv.x, uv.y].into_iter().enumerate() {
            let mut row = [0.0; 12];
            row[4 * k..4 * k + 4].copy_from_slice(&xh);
            for j in 0..4 {
                row[8 + j] = -c * xh[j];
            }
            a.extend_from_slice(&row);
        }
    }
    let svd = Svd::new(&a, 2 * points.len(), 12);
    if svd.values[10] <= 1e-9 * svd.values[0] {
        return Err(ProjectiveError::Degenerate(
            "the 3x4 matrix is not unique for these points",
        ));
    }
    let h = svd.column(11);
    let rows = denormalise(&h, t3, s3, t2, s2, points);
    let h = ProjectiveH { rows };
    Ok(with_residuals(h, points, |h, p| h.uv(p)))
}

/// Fits the reduced form of eq. 7 on `plane` (at least 3 points; 2 if they share one depth).
/// ```
/// use bevy_walkthrough::texturing::projective_uv::{fit_reduced, FeaturePoint, ReducedH};
/// use bevy_walkthrough::texturing::projection::Plane;
/// use glam::DVec3;
/// let truth = ReducedH { h: [0.5, -0.25, 0.02, 0.1, 0.9], plane: Plane::XY };
/// let points: Vec<FeaturePoint> = [(0.0, 0.0, 1.0), (2.0, 0.5, 0.0), (1.0, 3.0, 2.0), (3.0, 1.0, 0.5)]
///     .iter()
///     .map(|&(x, y, z)| {
///         let position = DVec3::new(x, y, z);
///         FeaturePoint { position, uv: truth.uv(position).unwrap() }
///     })
///     .collect();
/// let fit = fit_reduced(&points, Plane::XY).unwrap();
/// assert!(fit.max < 1e-9 && (fit.h.h[2] - 0.02).abs() < 1e-9);
/// ```
pub fn fit_reduced(
    points: &[FeaturePoint],
    plane: Plane,
) -> Result<Fit<ReducedH>, ProjectiveError> {
    check_points(points, "fit_reduced", 2)?;
    let (pi, qi, di) = axes(plane);
    let coords: Vec<[f64; 3]> = points
        .iter()
        .map(|f| {
            let c = f.position.to_array();
            [c[pi], c[qi], c[di]]
        })
        .collect();
    let extent = bounding_extent(points).max(f64::MIN_POSITIVE);
    let spread = |k: usize| {
        let (lo, hi) = coords
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), c| (a.min(c[k]), b.max(c[k])));
        hi - lo
    };
    if spread(0) <= FLAT * extent || spread(1) <= FLAT * extent {
        return Err(ProjectiveError::Degenerate(
            "the feature points do not spread along both axes of the projection plane",
        ));
    }
    let flat = spread(2) <= FLAT * extent;
    if !flat && points.len() < 3 {
        return Err(ProjectiveError::TooFewPoints {
            fit: "fit_reduced",
            needed: 3,
            got: points.len(),
        });
    }
    let h = solve_reduced(points, &coords, flat)?;
    let h = ReducedH { h, plane };
    Ok(with_residuals(h, points, |h, p| h.uv(p)))
}

/// Eq. 8–9: the reduced form for a texture of world size `m × n` placed by one feature point.
///
/// `u = (p + s) / m`, `v = (q + t) / n` with `s, t` chosen so that the feature point maps to its
/// coordinate; a negative size flips that axis.
/// ```
/// use bevy_walkthrough::texturing::projective_uv::{from_single_feature, FeaturePoint};
/// use bevy_walkthrough::texturing::projection::Plane;
/// use glam::{DVec2, DVec3};
/// let f = FeaturePoint { position: DVec3::new(2.0, 1.0, 5.0), uv: DVec2::new(0.5, 0.25) };
/// let h = from_single_feature(&f, DVec2::new(4.0, -2.0), Plane::XY).unwrap();
/// assert_eq!(h.uv(f.position), Some(f.uv));
/// assert_eq!(h.uv(DVec3::new(6.0, 0.0, -3.0)), Some(DVec2::new(1.5, 0.75)));
/// ```
pub fn from_single_feature(
    point: &FeaturePoint,
    texture_size: DVec2,
    plane: Plane,
) -> Result<ReducedH, ProjectiveError> {
    check_points(std::slice::from_ref(point), "from_single_feature", 1)?;
    if !(texture_size.is_finite() && texture_size.x != 0.0 && texture_size.y != 0.0) {
        return Err(ProjectiveError::BadTextureSize);
    }
    let (pi, qi, _) = axes(plane);
    let c = point.position.to_array();
    let (m, n) = (texture_size.x, texture_size.y);
    let h = [
        1.0 / m,
        1.0 / n,
        0.0,
        point.uv.x - c[pi] / m,
        point.uv.y - c[qi] / n,
    ];
    Ok(ReducedH { h, plane })
}

/// Indices of the in-plane `(p, q)` and depth `d` coordinates for `plane`.
fn axes(plane: Plane) -> (usize, usize, usize) {
    match plane {
        Plane::XY => (0, 1, 2),
        Plane::YZ => (2, 1, 0),
        Plane::ZX => (0, 2, 1),
    }
}

fn check_points(
    points: &[FeaturePoint],
    fit: &'static str,
    needed: usize,
) -> Result<(), ProjectiveError> {
    if points.len() < needed {
        return Err(ProjectiveError::TooFewPoints {
            fit,
            needed,
            got: points.len(),
        });
    }
    match points
        .iter()
        .position(|f| !(f.position.is_finite() && f.uv.is_finite()))
    {
        Some(i) => Err(ProjectiveError::NonFinite(i)),
        None => Ok(()),
    }
}

fn bounding_extent(points: &[FeaturePoint]) -> f64 {
    let (lo, hi) = points.iter().fold((DVec3::MAX, DVec3::MIN), |(a, b), f| {
        (a.min(f.position), b.max(f.position))
    });
    (hi - lo).length()
}

/// Collinear or coplanar surface points (relative to their spread) cannot fix a 3×4 matrix;
/// nor can texture coordinates that all lie on one line.
fn check_spread_3d(points: &[FeaturePoint]) -> Result<(), ProjectiveError> {
    let c = points.iter().map(|f| f.position).sum::<DVec3>() / points.len() as f64;
    let rows: Vec<f64> = points
        .iter()
        .flat_map(|f| (f.position - c).to_array())
        .collect();
    let s = Svd::new(&rows, points.len(), 3).values;
    if s[1] <= FLAT * s[0] {
        return Err(ProjectiveError::Collinear);
    }
    if s[2] <= FLAT * s[0] {
        return Err(ProjectiveError::Coplanar);
    }
    let c2 = points.iter().map(|f| f.uv).sum::<DVec2>() / points.len() as f64;
    let rows: Vec<f64> = points.iter().flat_map(|f| (f.uv - c2).to_array()).collect();
    let s = Svd::new(&rows, points.len(), 2).values;
    if s[1] <= FLAT * s[0] {
        return Err(ProjectiveError::Degenerate(
            "the texture coordinates are collinear",
        ));
    }
    Ok(())
}

/// Centroid and scale moving the surface points to mean distance √3 from the origin.
fn normaliser_3d(points: &[FeaturePoint]) -> (DVec3, f64) {
    let c = points.iter().map(|f| f.position).sum::<DVec3>() / points.len() as f64;
    let mean = points.iter().map(|f| f.position.distance(c)).sum::<f64>() / points.len() as f64;
    (c, 3f64.sqrt() / mean)
}

/// Centroid and scale moving the texture coordinates to mean distance √2 from the origin.
fn normaliser_2d(points: &[FeaturePoint]) -> (DVec2, f64) {
    let c = points.iter().map(|f| f.uv).sum::<DVec2>() / points.len() as f64;
    let mean = points.iter().map(|f| f.uv.distance(c)).sum::<f64>() / points.len() as f64;
    (c, 2f64.sqrt() / mean)
}

/// `H = T2⁻¹ Ĥ T3`, scaled to a unit last row with positive `w` at the feature points.
fn denormalise(
    h: &[f64],
    t3: DVec3,
    s3: f64,
    t2: DVec2,
    s2: f64,
    points: &[FeaturePoint],
) -> [[f64; 4]; 3] {
    let hat = |r: usize, c: usize| h[4 * r + c];
    // Ĥ T3: columns 0..3 scale by s3, column 3 gets -s3 (Ĥ[.., 0..3] · t3) + Ĥ[.., 3].
    let mut m = [[0.0; 4]; 3];
    for (r, row) in m.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().take(3).enumerate() {
            *v = hat(r, c) * s3;
        }
        row[3] = hat(r, 3) - s3 * (hat(r, 0) * t3.x + hat(r, 1) * t3.y + hat(r, 2) * t3.z);
    }
    // T2⁻¹ (...): rows 0, 1 become row / s2 + t2 * row 2.
    let last = m[2];
    for (r, t) in [(0usize, t2.x), (1, t2.y)] {
        for c in 0..4 {
            m[r][c] = m[r][c] / s2 + t * last[c];
        }
    }
    let norm = m[2][..3]
        .iter()
        .map(|v| v * v)
        .sum::<f64>()
        .sqrt()
        .max(m[2][3].abs());
    let w: f64 = points
        .iter()
        .map(|f| m[2][0] * f.position.x + m[2][1] * f.position.y + m[2][2] * f.position.z + m[2][3])
        .sum();
    let scale = if w < 0.0 { -1.0 / norm } else { 1.0 / norm };
    m.map(|row| row.map(|v| v * scale))
}

/// Least squares for h1..h5 (or h1, h2, h4, h5 with `h3 = 0` when the depth is constant).
fn solve_reduced(
    points: &[FeaturePoint],
    coords: &[[f64; 3]],
    flat: bool,
) -> Result<[f64; 5], ProjectiveError> {
    // Unknowns in order h1, h2, h3, h4, h5; h3's column is dropped for a flat patch.
    let cols: Vec<usize> = if flat {
        vec![0, 1, 3, 4]
    } else {
        vec![0, 1, 2, 3, 4]
    };
    let mut a = Vec::with_capacity(points.len() * 2 * cols.len());
    let mut b = Vec::with_capacity(points.len() * 2);
    for (f, c) in points.iter().zip(coords) {
        let [p, q, d] = *c;
        let ru = [p, 0.0, -f.uv.x * d, 1.0, 0.0];
        let rv = [0.0, q, -f.uv.y * d, 0.0, 1.0];
        for (row, rhs) in [(ru, f.uv.x), (rv, f.uv.y)] {
            a.extend(cols.iter().map(|&k| row[k]));
            b.push(rhs);
        }
    }
    let n = cols.len();
    // Equilibrate the columns so the rank test is scale free.
    let norms: Vec<f64> = (0..n)
        .map(|k| {
            (0..b.len())
                .map(|r| a[r * n + k].powi(2))
                .sum::<f64>()
                .sqrt()
                .max(f64::MIN_POSITIVE)
        })
        .collect();
    for r in 0..b.len() {
        for k in 0..n {
            a[r * n + k] /= norms[k];
        }
    }
    let (svd, x) = Svd::least_squares(&a, b.len(), n, &b);
    if svd.values[n - 1] <= 1e-10 * svd.values[0] {
        return Err(ProjectiveError::Degenerate(
            "the feature points do not determine h1..h5",
        ));
    }
    let mut h = [0.0; 5];
    for (k, &col) in cols.iter().enumerate() {
        h[col] = x[k] / norms[k];
    }
    Ok(h)
}

fn with_residuals<H>(
    h: H,
    points: &[FeaturePoint],
    uv: impl Fn(&H, DVec3) -> Option<DVec2>,
) -> Fit<H> {
    let residuals: Vec<f64> = points
        .iter()
        .map(|f| uv(&h, f.position).map_or(f64::INFINITY, |c| c.distance(f.uv)))
        .collect();
    let rms = (residuals.iter().map(|r| r * r).sum::<f64>() / residuals.len().max(1) as f64).sqrt();
    let max = residuals.iter().copied().fold(0.0, f64::max);
    Fit {
        h,
        residuals,
        rms,
        max,
    }
}

/// Singular value decomposition `A = U Σ Vᵀ` of a small `m × n` matrix (`m` padded up to `n`)
/// by one-sided Jacobi rotations; values sorted in decreasing order.
struct Svd {
    /// Singular values, decreasing.
    values: Vec<f64>,
    /// `A V` (columns `σ_k u_k`), `m × n` row-major, in the sorted order.
    av: Vec<f64>,
    /// `V`, `n × n` row-major, columns in the sorted order.
    v: Vec<f64>,
    m: usize,
    n: usize,
}

impl Svd {
    /// The SVD of `a`; a tall matrix is first reduced to its `n × n` triangle `R` (`A = Q R`,
    /// same singular values and `V`), so the rotations cost `O(n³)` whatever the point count.
    fn new(a: &[f64], rows: usize, n: usize) -> Self {
        if rows > n {
            let (r, _) = triangularise(a, rows, n, &[]);
            Self::jacobi(&r, n, n)
        } else {
            Self::jacobi(a, rows, n)
        }
    }

    /// Least squares `A x ≈ b` through `A = Q R`: the SVD of `R` and the solution.
    fn least_squares(a: &[f64], rows: usize, n: usize, b: &[f64]) -> (Self, Vec<f64>) {
        let (r, qtb) = triangularise(a, rows, n, b);
        let svd = Self::jacobi(&r, n, n);
        let x = svd.solve(&qtb);
        (svd, x)
    }

    fn jacobi(a: &[f64], rows: usize, n: usize) -> Self {
        let m = rows.max(n);
        let mut w = vec![0.0; m * n];
        w[..rows * n].copy_from_slice(&a[..rows * n]);
        let mut v: Vec<f64> = (0..n * n)
            .map(|k| if k / n == k % n { 1.0 } else { 0.0 })
            .collect();
        for _sweep in 0..80 {
            let mut rotated = false;
            for p in 0..n {
                for q in p + 1..n {
                    rotated |= rotate(&mut w, &mut v, m, n, p, q);
                }
            }
            if !rotated {
                break;
            }
        }
        let norms: Vec<f64> = (0..n)
            .map(|k| (0..m).map(|r| w[r * n + k].powi(2)).sum::<f64>().sqrt())
            .collect();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|x, y| norms[*y].total_cmp(&norms[*x]));
        let permute = |src: &[f64], rows: usize| {
            let mut out = vec![0.0; rows * n];
            for r in 0..rows {
                for (k, &o) in order.iter().enumerate() {
                    out[r * n + k] = src[r * n + o];
                }
            }
            out
        };
        Self {
            values: order.iter().map(|&k| norms[k]).collect(),
            av: permute(&w, m),
            v: permute(&v, n),
            m,
            n,
        }
    }

    /// Column `k` of `V`.
    fn column(&self, k: usize) -> Vec<f64> {
        (0..self.n).map(|r| self.v[r * self.n + k]).collect()
    }

    /// Least-squares solution of `A x = b`: `x = Σ_k ((A v_k) · b / σ_k²) v_k`.
    fn solve(&self, b: &[f64]) -> Vec<f64> {
        let mut x = vec![0.0; self.n];
        let cutoff = 1e-12 * self.values[0];
        for k in 0..self.n {
            let s = self.values[k];
            if s <= cutoff {
                continue;
            }
            let dot: f64 = (0..b.len().min(self.m))
                .map(|r| self.av[r * self.n + k] * b[r])
                .sum();
            let coef = dot / (s * s);
            for (r, xr) in x.iter_mut().enumerate() {
                *xr += coef * self.v[r * self.n + k];
            }
        }
        x
    }
}

/// Householder QR of the `rows × n` matrix `a` (`rows >= n`): the `n × n` upper triangle `R`
/// and the first `n` entries of `Qᵀ b` (empty if `b` is).
fn triangularise(a: &[f64], rows: usize, n: usize, b: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut w = a[..rows * n].to_vec();
    let mut rhs = b.to_vec();
    for k in 0..n.min(rows) {
        let norm = (k..rows).map(|r| w[r * n + k].powi(2)).sum::<f64>().sqrt();
        if norm == 0.0 {
            continue;
        }
        let alpha = if w[k * n + k] > 0.0 { -norm } else { norm };
        // v = x - alpha e1, stored in place of column k below the diagonal.
        let mut v: Vec<f64> = (k..rows).map(|r| w[r * n + k]).collect();
        v[0] -= alpha;
        let vv: f64 = v.iter().map(|x| x * x).sum();
        if vv == 0.0 {
            continue;
        }
        for c in k..n {
            let dot: f64 = v
                .iter()
                .enumerate()
                .map(|(i, vi)| vi * w[(k + i) * n + c])
                .sum();
            let f = 2.0 * dot / vv;
            for (i, vi) in v.iter().enumerate() {
                w[(k + i) * n + c] -= f * vi;
            }
        }
        if !rhs.is_empty() {
            let dot: f64 = v.iter().enumerate().map(|(i, vi)| vi * rhs[k + i]).sum();
            let f = 2.0 * dot / vv;
            for (i, vi) in v.iter().enumerate() {
                rhs[k + i] -= f * vi;
            }
        }
    }
    let mut r = vec![0.0; n * n];
    for row in 0..n.min(rows) {
        for c in row..n {
            r[row * n + c] = w[row * n + c];
        }
    }
    rhs.truncate(n);
    (r, rhs)
}

/// One Jacobi rotation orthogonalising columns `p` and `q`; false if they already are.
fn rotate(w: &mut [f64], v: &mut [f64], m: usize, n: usize, p: usize, q: usize) -> bool {
    let (mut alpha, mut beta, mut gamma) = (0.0, 0.0, 0.0);
    for r in 0..m {
        let (x, y) = (w[r * n + p], w[r * n + q]);
        alpha += x * x;
        beta += y * y;
        gamma += x * y;
    }
    if gamma == 0.0 || gamma.abs() <= 1e-15 * (alpha * beta).sqrt() {
        return false;
    }
    let zeta = (beta - alpha) / (2.0 * gamma);
    let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
    let t = if zeta == 0.0 { 1.0 } else { t };
    let c = 1.0 / (1.0 + t * t).sqrt();
    let s = c * t;
    for (mat, rows) in [(w, m), (v, n)] {
        for r in 0..rows {
            let (x, y) = (mat[r * n + p], mat[r * n + q]);
            mat[r * n + p] = c * x - s * y;
            mat[r * n + q] = s * x + c * y;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic generator of numbers in [-1, 1).
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// A projector: focal length, rotation about y then x, centre — as a 3×4 matrix.
    fn projector() -> ProjectiveH {
        let (f, cx, cy) = (40.0, 16.0, 12.0);
        let (ya, xa): (f64, f64) = (0.3, -0.2);
        let r = glam::DMat3::from_rotation_x(xa) * glam::DMat3::from_rotation_y(ya);
        let centre = DVec3::new(3.0, 20.0, 80.0);
        let t = -(r * centre);
        let k = glam::DMat3::from_cols(
            DVec3::new(f, 0.0, 0.0),
            DVec3::new(0.0, -f, 0.0),
            DVec3::new(cx, cy, 1.0),
        );
        // The camera looks down -z: flip z so w > 0 in front.
        let flip = glam::DMat3::from_diagonal(DVec3::new(1.0, 1.0, -1.0));
        let kr = k * flip * r;
        let kt = k * flip * t;
        let row = |i: usize| [kr.row(i).x, kr.row(i).y, kr.row(i).z, kt[i]];
        ProjectiveH {
            rows: [row(0), row(1), row(2)],
        }
    }

    /// Points on a bumpy surface (not coplanar) with their true texture coordinates.
    fn surface_points(n: usize, truth: &ProjectiveH, seed: u64) -> Vec<FeaturePoint> {
        let mut rng = Lcg(seed);
        (0..n)
            .map(|_| {
                let (a, y) = (rng.next() * 1.2, 20.0 + 15.0 * rng.next());
                let r = 12.0 + 3.0 * (y * 0.2).sin();
                let position = DVec3::new(r * a.sin(), y, r * a.cos());
                FeaturePoint {
                    position,
                    uv: truth.uv(position).unwrap(),
                }
            })
            .collect()
    }

    #[test]
    fn general_fit_from_exact_correspondences_reproduces_all_uvs() {
        let truth = projector();
        let features = surface_points(15, &truth, 7);
        let fit = fit_general(&features).unwrap();
        assert!(fit.max < 1e-9, "{}", fit.max);
        // Held-out points of the same surface, never seen by the fit.
        for check in surface_points(500, &truth, 99) {
            let uv = fit.h.uv(check.position).unwrap();
            assert!(
                (uv - check.uv).abs().max_element() < 1e-6,
                "{uv} vs {}",
                check.uv
            );
        }
        // Many points cost little: the rotations run on the 12 x 12 triangle of a QR.
        let many = fit_general(&surface_points(5000, &truth, 13)).unwrap();
        assert!(many.max < 1e-9);
        // The matrix itself equals the truth up to scale.
        let scale = fit.h.rows[2][3] / truth.rows[2][3];
        for r in 0..3 {
            for c in 0..4 {
                let want = truth.rows[r][c] * scale;
                assert!((fit.h.rows[r][c] - want).abs() < 1e-9 * (1.0 + want.abs()));
            }
        }
    }

    #[test]
    fn noise_shows_up_in_the_residuals() {
        let truth = projector();
        let mut rng = Lcg(3);
        let noisy: Vec<FeaturePoint> = surface_points(15, &truth, 7)
            .into_iter()
            .map(|f| FeaturePoint {
                uv: f.uv + DVec2::new(rng.next(), rng.next()) * 0.05,
                ..f
            })
            .collect();
        let fit = fit_general(&noisy).unwrap();
        assert_eq!(fit.residuals.len(), 15);
        assert!(fit.max > 1e-3 && fit.max < 0.1 && fit.rms <= fit.max);
    }

    #[test]
    fn reduced_fit_recovers_h1_to_h5_and_handles_flat_patches() {
        let truth = ReducedH {
            h: [0.031, -0.042, 0.004, 0.5, 0.25],
            plane: Plane::YZ,
        };
        let mut rng = Lcg(11);
        let pts: Vec<FeaturePoint> = (0..6)
            .map(|_| {
                let position = DVec3::new(2.0 * rng.next(), 10.0 * rng.next(), 10.0 * rng.next());
                FeaturePoint {
                    position,
                    uv: truth.uv(position).unwrap(),
                }
            })
            .collect();
        let fit = fit_reduced(&pts, Plane::YZ).unwrap();
        for k in 0..5 {
            assert!((fit.h.h[k] - truth.h[k]).abs() < 1e-9, "{:?}", fit.h.h);
        }
        // All at one depth: h3 cannot be fixed and is set to 0; the mapping is still exact.
        let flat_truth = ReducedH {
            h: [0.1, 0.2, 0.0, 0.3, 0.4],
            plane: Plane::XY,
        };
        let flat: Vec<FeaturePoint> = [(0.0, 0.0), (3.0, 1.0)]
            .iter()
            .map(|&(x, y)| {
                let position = DVec3::new(x, y, 5.0);
                FeaturePoint {
                    position,
                    uv: flat_truth.uv(position).unwrap(),
                }
            })
            .collect();
        let fit = fit_reduced(&flat, Plane::XY).unwrap();
        assert!(fit.max < 1e-12 && fit.h.h[2] == 0.0);
        assert!(
            (fit.h.uv(DVec3::new(7.0, -2.0, 5.0)).unwrap()
                - flat_truth.uv(DVec3::new(7.0, -2.0, 5.0)).unwrap())
            .length()
                < 1e-12
        );
    }

    #[test]
    fn single_feature_places_a_texture_of_known_world_size() {
        let f = FeaturePoint {
            position: DVec3::new(1.0, 2.0, 3.0),
            uv: DVec2::new(0.2, 0.7),
        };
        let h = from_single_feature(&f, DVec2::new(0.5, 2.0), Plane::ZX).unwrap();
        assert!((h.uv(f.position).unwrap() - f.uv).length() < 1e-12);
        // One texture width along x (the ZX plane's first axis) is one repeat of u.
        let moved = h.uv(f.position + DVec3::new(0.5, 7.0, 2.0)).unwrap();
        assert!((moved - (f.uv + DVec2::new(1.0, 1.0))).length() < 1e-12);
        assert_eq!(
            from_single_feature(&f, DVec2::new(0.0, 1.0), Plane::XY),
            Err(ProjectiveError::BadTextureSize)
        );
    }

    #[test]
    fn degenerate_feature_points_give_clear_errors() {
        let truth = projector();
        let on_line: Vec<FeaturePoint> = (0..8)
            .map(|i| {
                let position = DVec3::new(1.0, 2.0, 3.0) * i as f64 + DVec3::new(0.0, 20.0, 0.0);
                FeaturePoint {
                    position,
                    uv: truth.uv(position).unwrap(),
                }
            })
            .collect();
        let e = fit_general(&on_line).unwrap_err();
        assert_eq!(e, ProjectiveError::Collinear);
        assert!(e.to_string().contains("collinear"));
        let mut rng = Lcg(5);
        let on_plane: Vec<FeaturePoint> = (0..10)
            .map(|_| {
                let position = DVec3::new(10.0 * rng.next(), 20.0 + 10.0 * rng.next(), 4.0);
                FeaturePoint {
                    position,
                    uv: truth.uv(position).unwrap(),
                }
            })
            .collect();
        assert_eq!(
            fit_general(&on_plane).unwrap_err(),
            ProjectiveError::Coplanar
        );
        // The same flat points are fine for the reduced form, which is made for patches.
        assert!(fit_reduced(&on_plane, Plane::XY).is_ok());
        assert!(matches!(
            fit_general(&on_plane[..5]),
            Err(ProjectiveError::TooFewPoints {
                needed: 6,
                got: 5,
                ..
            })
        ));
        assert!(matches!(
            fit_reduced(&on_line[..1], Plane::XY),
            Err(ProjectiveError::TooFewPoints { .. })
        ));
        let mut nan = surface_points(8, &truth, 1);
        nan[4].uv.y = f64::NAN;
        assert_eq!(
            fit_general(&nan).unwrap_err(),
            ProjectiveError::NonFinite(4)
        );
        let mut same_uv = surface_points(8, &truth, 1);
        for (i, f) in same_uv.iter_mut().enumerate() {
            f.uv = DVec2::new(i as f64, 2.0 * i as f64);
        }
        assert!(matches!(
            fit_general(&same_uv),
            Err(ProjectiveError::Degenerate(_))
        ));
        // A row of points along one in-plane axis cannot fix the other axis' scale.
        let row: Vec<FeaturePoint> = (0..4)
            .map(|i| FeaturePoint {
                position: DVec3::new(i as f64, 1.0, i as f64 * 0.5),
                uv: DVec2::new(i as f64, 0.0),
            })
            .collect();
        assert!(matches!(
            fit_reduced(&row, Plane::XY),
            Err(ProjectiveError::Degenerate(_))
        ));
    }

    #[test]
    fn points_on_the_focal_plane_are_reported() {
        let h = ProjectiveH {
            rows: [
                [1.0, 0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, 1.0, 0.0],
            ],
        };
        assert_eq!(
            h.uvs(&[Vec3::new(1.0, 1.0, 2.0), Vec3::new(1.0, 1.0, 0.0)]),
            Err(ProjectiveError::AtInfinity(1))
        );
        assert_eq!(
            h.uvs(&[Vec3::new(2.0, 4.0, 2.0)]).unwrap(),
            vec![Vec2::new(1.0, 2.0)]
        );
    }

    #[test]
    fn jacobi_svd_factors_a_matrix() {
        let mut rng = Lcg(42);
        let (m, n) = (7, 4);
        let a: Vec<f64> = (0..m * n).map(|_| rng.next()).collect();
        let direct = Svd::jacobi(&a, m, n);
        let svd = Svd::new(&a, m, n); // through QR
        assert!(svd.values.windows(2).all(|w| w[0] >= w[1]));
        for i in 0..n {
            assert!((svd.values[i] - direct.values[i]).abs() < 1e-12);
            // |A v_i| = σ_i on the original matrix, and V is orthonormal.
            let av: Vec<f64> = (0..m)
                .map(|r| (0..n).map(|c| a[r * n + c] * svd.v[c * n + i]).sum())
                .collect();
            assert!((av.iter().map(|x| x * x).sum::<f64>().sqrt() - svd.values[i]).abs() < 1e-12);
            for j in 0..n {
                let vv: f64 = (0..n).map(|r| svd.v[r * n + i] * svd.v[r * n + j]).sum();
                let uu: f64 = (0..m)
                    .map(|r| direct.av[r * n + i] * direct.av[r * n + j])
                    .sum();
                let eye = if i == j { 1.0 } else { 0.0 };
                assert!((vv - eye).abs() < 1e-12);
                assert!((uu - eye * direct.values[i].powi(2)).abs() < 1e-12);
            }
        }
        // A V Vᵀ = A for the direct factorisation.
        for r in 0..m {
            for c in 0..n {
                let back: f64 = (0..n)
                    .map(|k| direct.av[r * n + k] * direct.v[c * n + k])
                    .sum();
                assert!((back - a[r * n + c]).abs() < 1e-12);
            }
        }
        // Least squares through QR matches the normal equations' answer.
        let b: Vec<f64> = (0..m).map(|_| rng.next()).collect();
        let (_, x) = Svd::least_squares(&a, m, n, &b);
        for c in 0..n {
            // Aᵀ (A x - b) = 0.
            let g: f64 = (0..m)
                .map(|r| a[r * n + c] * ((0..n).map(|k| a[r * n + k] * x[k]).sum::<f64>() - b[r]))
                .sum();
            assert!(g.abs() < 1e-12, "{g}");
        }
        let diag = [3.0, 0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 1.0];
        assert_eq!(Svd::new(&diag, 3, 3).values, vec![5.0, 3.0, 1.0]);
    }
}
