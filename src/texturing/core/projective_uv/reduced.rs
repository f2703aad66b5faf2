//! The reduced form of eq. 7 fitted by least squares, and eq. 8–9 from one feature point.

use glam::DVec2;

use super::super::projection::Plane;
use super::points::{bounding_extent, check_points, with_residuals};
use super::svd::Svd;
use super::{FLAT, FeaturePoint, Fit, ProjectiveError, ReducedH, axes};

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
