//! Lathe helpers: contour points to a B-spline, revolved into a mesh; parameter checks.

use glam::Vec2;

use super::super::bspline::BSpline;
use super::super::lathe::{LatheSettings, Rows, lathe};
use super::ContentError;
use crate::mesh::core::MeshData;

pub(in crate::texturing::core) fn contour(
    points: &[(f32, f32)],
    ends: Option<(Vec2, Vec2)>,
) -> Result<BSpline<Vec2>, ContentError> {
    let data: Vec<Vec2> = points.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
    Ok(BSpline::interpolate(&data, ends)?)
}

/// End tangents of a closed blob running from its south to its north pole.
pub(super) const POLE_TO_POLE: Option<(Vec2, Vec2)> = Some((Vec2::X, Vec2::NEG_X));

/// Revolves `points` (interpolated) with `segments` around and rows within `tol`.
pub(super) fn revolve(
    points: &[(f32, f32)],
    ends: Option<(Vec2, Vec2)>,
    segments: u32,
    tol: f32,
    caps: bool,
) -> Result<MeshData, ContentError> {
    let settings = LatheSettings {
        segments,
        rows: Rows::Adaptive { max_deviation: tol },
        caps,
        ..Default::default()
    };
    Ok(lathe(&contour(points, ends)?, &settings)?.mesh)
}

/// Inserts points on long legs of a polyline so no leg is much longer than the shortest one
/// (at most 64 legs' worth), for contours with very uneven spacing.
pub(super) fn evenly_spaced(points: &[(f32, f32)]) -> Vec<(f32, f32)> {
    let pts: Vec<Vec2> = points.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
    let legs: Vec<f32> = pts.windows(2).map(|w| w[0].distance(w[1])).collect();
    let total: f32 = legs.iter().sum();
    let shortest = legs
        .iter()
        .copied()
        .filter(|l| *l > 0.0)
        .fold(f32::MAX, f32::min);
    let spacing = shortest.max(total / 64.0);
    let mut out = vec![points[0]];
    for (w, len) in pts.windows(2).zip(&legs) {
        let n = (len / spacing).round().max(1.0) as usize;
        for k in 1..=n {
            let q = w[0].lerp(w[1], k as f32 / n as f32);
            out.push((q.x, q.y));
        }
    }
    out
}

pub(in crate::texturing::core) fn positive(
    v: f32,
    what: &'static str,
) -> Result<f32, ContentError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(ContentError::Setting(what))
    }
}
