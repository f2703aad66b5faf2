//! Stage 1: the settings and the contour are checked before anything is built.

use glam::Vec2;

use super::{LatheError, LatheSettings, MAX_SEGMENTS, Profile};

pub(super) fn check_settings(s: &LatheSettings) -> Result<(), LatheError> {
    if !(s.sweep.is_finite() && s.sweep != 0.0 && s.sweep.abs() <= core::f32::consts::TAU + 1e-6) {
        return Err(LatheError::Setting(
            "sweep must be non-zero and at most 2π in size",
        ));
    }
    let full = (s.sweep.abs() - core::f32::consts::TAU).abs() < 1e-6;
    if s.segments == 0 || s.segments > MAX_SEGMENTS || (full && s.segments < 3) {
        return Err(LatheError::Setting(
            "segments must be in 1..=16384 (at least 3 for a full turn)",
        ));
    }
    if !s.start_angle.is_finite() || !s.u_repeats.is_finite() {
        return Err(LatheError::Setting(
            "start_angle and u_repeats must be finite",
        ));
    }
    if s.v_length.is_some_and(|l| !(l.is_finite() && l > 0.0)) {
        return Err(LatheError::Setting("v_length must be positive"));
    }
    Ok(())
}

/// Checks the contour on a dense sample; returns its bounding-box diagonal.
pub(super) fn check_profile(profile: &impl Profile) -> Result<f32, LatheError> {
    let (lo, hi) = profile.domain();
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return Err(LatheError::ZeroLength);
    }
    let n = (16 * profile.pieces()).clamp(64, 1 << 16);
    let samples: Vec<(f32, Vec2)> = (0..=n)
        .map(|k| {
            let u = lo + (hi - lo) * k as f32 / n as f32;
            (u, profile.point(u))
        })
        .collect();
    if let Some((u, _)) = samples.iter().find(|(_, p)| !p.is_finite()) {
        return Err(LatheError::NonFinite { u: *u });
    }
    let (min, max) = samples
        .iter()
        .fold((Vec2::MAX, Vec2::MIN), |(a, b), (_, p)| {
            (a.min(*p), b.max(*p))
        });
    let extent = (max - min).length();
    if extent.is_nan()
        || extent <= 0.0
        || profile.arc_length_between(lo, hi) <= 1e-7 * extent.max(1.0)
    {
        return Err(LatheError::ZeroLength);
    }
    if max.x <= 1e-6 * extent {
        return Err(LatheError::OnAxis { max_radius: max.x });
    }
    if let Some((u, p)) = samples.iter().find(|(_, p)| p.x < -1e-5 * extent) {
        return Err(LatheError::CrossesAxis { u: *u, x: p.x });
    }
    Ok(extent)
}
