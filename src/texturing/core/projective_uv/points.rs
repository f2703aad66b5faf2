//! Feature-point checks shared by the fits, and the residuals every fit reports.

use glam::{DVec2, DVec3};

use super::{FeaturePoint, Fit, ProjectiveError};

pub(super) fn check_points(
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

pub(super) fn bounding_extent(points: &[FeaturePoint]) -> f64 {
    let (lo, hi) = points.iter().fold((DVec3::MAX, DVec3::MIN), |(a, b), f| {
        (a.min(f.position), b.max(f.position))
    });
    (hi - lo).length()
}

pub(super) fn with_residuals<H>(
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
