//! The general 3×4 fit: the normalised direct linear transform.

use glam::{DVec2, DVec3};

use super::points::{check_points, with_residuals};
use super::svd::Svd;
use super::{FLAT, FeaturePoint, Fit, ProjectiveError, ProjectiveH};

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
