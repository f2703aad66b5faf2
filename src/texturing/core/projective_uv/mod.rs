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

mod general;
mod points;
mod reduced;
mod svd;
#[cfg(test)]
mod tests;

use glam::{DVec2, DVec3, Vec2, Vec3};
use thiserror::Error;

use super::projection::Plane;

pub use general::fit_general;
pub use reduced::{fit_reduced, from_single_feature};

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

/// Indices of the in-plane `(p, q)` and depth `d` coordinates for `plane`.
fn axes(plane: Plane) -> (usize, usize, usize) {
    match plane {
        Plane::XY => (0, 1, 2),
        Plane::YZ => (2, 1, 0),
        Plane::ZX => (0, 2, 1),
    }
}
