//! Row placement along the contour (stage 2): adaptive by curvature (eq. 4) or uniform.

use super::check::check_profile;
use super::chord::{chord_error, profile_error};
use super::{LatheError, MAX_ROWS, Profile};

/// Rows placed by curvature so each interval's chord error is at most `max_deviation`.
/// ```
/// use bevy_walkthrough::texturing::bspline::BSpline;
/// use bevy_walkthrough::texturing::lathe::{adaptive_rows, chord_error};
/// use glam::Vec2;
/// // A straight contour needs only its two end rows.
/// let line = BSpline::interpolate(&[Vec2::new(1.0, 0.0), Vec2::new(1.0, 3.0)], None).unwrap();
/// assert_eq!(adaptive_rows(&line, 1e-3).unwrap().len(), 2);
/// ```
pub fn adaptive_rows(profile: &impl Profile, max_deviation: f32) -> Result<Vec<f32>, LatheError> {
    let extent = check_profile(profile)?;
    if !(max_deviation.is_finite() && max_deviation > 1e-6 * extent) {
        return Err(LatheError::Setting(
            "max_deviation must be finite and above 1e-6 of the contour's size",
        ));
    }
    let (lo, hi) = profile.domain();
    let mut rows = vec![lo];
    let mut u = lo;
    while u < hi {
        if rows.len() >= MAX_ROWS {
            return Err(LatheError::TooLarge {
                what: "rows",
                limit: MAX_ROWS,
            });
        }
        u = farthest_row(profile, u, max_deviation);
        rows.push(u);
    }
    Ok(rows)
}

/// `n` intervals evenly spaced in the parameter (`n + 1` rows).
/// ```
/// use bevy_walkthrough::texturing::bspline::BSpline;
/// use bevy_walkthrough::texturing::lathe::uniform_rows;
/// use glam::Vec2;
/// let c = BSpline::interpolate(&[Vec2::new(1.0, 0.0), Vec2::new(2.0, 1.0), Vec2::new(1.0, 2.0)], None).unwrap();
/// assert_eq!(uniform_rows(&c, 4).unwrap(), vec![0.0, 0.5, 1.0, 1.5, 2.0]);
/// ```
pub fn uniform_rows(profile: &impl Profile, n: u32) -> Result<Vec<f32>, LatheError> {
    if n == 0 || n as usize >= MAX_ROWS {
        return Err(LatheError::Setting("uniform rows must be in 1..65536"));
    }
    let (lo, hi) = profile.domain();
    Ok((0..=n)
        .map(|i| lo + (hi - lo) * i as f32 / n as f32)
        .collect())
}

/// The fewest uniform intervals whose chord error is within `max_deviation` (for comparing
/// against [`adaptive_rows`] at equal error). Found by doubling, then bisection.
/// ```
/// use bevy_walkthrough::texturing::bspline::BSpline;
/// use bevy_walkthrough::texturing::lathe::{adaptive_rows, uniform_rows, uniform_rows_for, profile_error};
/// use glam::Vec2;
/// let c = BSpline::interpolate(&[Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.3, 1.2), Vec2::new(0.3, 2.0)], None).unwrap();
/// let n = uniform_rows_for(&c, 1e-3).unwrap();
/// assert!(profile_error(&c, &uniform_rows(&c, n).unwrap()) <= 1e-3);
/// assert!(adaptive_rows(&c, 1e-3).unwrap().len() <= n as usize + 1);
/// ```
pub fn uniform_rows_for(profile: &impl Profile, max_deviation: f32) -> Result<u32, LatheError> {
    let fits =
        |n: u32| uniform_rows(profile, n).map(|r| profile_error(profile, &r) <= max_deviation);
    let mut hi = 1u32;
    while !fits(hi)? {
        if hi as usize >= MAX_ROWS / 2 {
            return Err(LatheError::TooLarge {
                what: "rows",
                limit: MAX_ROWS,
            });
        }
        hi *= 2;
    }
    let mut lo = hi / 2; // lo fails (or is 0), hi fits
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if fits(mid)? { hi = mid } else { lo = mid }
    }
    Ok(hi)
}

/// The next row after `a`: the curvature estimate of eq. 4, then the largest fitting step.
fn farthest_row(profile: &impl Profile, a: f32, tol: f32) -> f32 {
    let (lo, hi) = profile.domain();
    let min_step = (hi - lo) * 1e-6;
    let fits = |b: f32| chord_error(profile, a, b) <= tol;
    let kappa = profile.curvature(a);
    let speed = profile.derivative(a).length().max(f32::MIN_POSITIVE);
    let arc = if kappa > 0.0 {
        (8.0 * tol / kappa).sqrt()
    } else {
        f32::INFINITY
    };
    let mut step = (arc / speed).clamp(min_step, hi - a);
    let (mut good, mut bad);
    if fits(a + step) {
        good = a + step;
        loop {
            if good >= hi {
                return hi;
            }
            step *= 2.0;
            let b = (a + step).min(hi);
            if !fits(b) {
                bad = b;
                break;
            }
            good = b;
        }
    } else {
        bad = a + step;
        loop {
            step *= 0.5;
            if step <= min_step {
                return (a + min_step).min(hi);
            }
            if fits(a + step) {
                good = a + step;
                break;
            }
            bad = a + step;
        }
    }
    for _ in 0..14 {
        let mid = 0.5 * (good + bad);
        if fits(mid) { good = mid } else { bad = mid }
    }
    good
}
