//! Chord errors: how far the mesh's meridian polyline and its rings stray from the surface.

use glam::Vec2;

use super::{MAX_SEGMENTS, Profile};

/// Largest distance between the contour on `[a, b]` and the chord from `point(a)` to
/// `point(b)`: dense samples, then a golden-section refinement around the worst one.
/// ```
/// use bevy_walkthrough::texturing::bspline::BSpline;
/// use bevy_walkthrough::texturing::lathe::chord_error;
/// use glam::Vec2;
/// // A parabola-like arch of height ~0.5 over its chord.
/// let c = BSpline::interpolate(&[Vec2::new(1.0, 0.0), Vec2::new(1.5, 1.0), Vec2::new(1.0, 2.0)], None).unwrap();
/// let e = chord_error(&c, 0.0, 2.0);
/// assert!((e - 0.5).abs() < 0.05, "{e}");
/// ```
pub fn chord_error(profile: &impl Profile, a: f32, b: f32) -> f32 {
    let (pa, pb) = (profile.point(a), profile.point(b));
    let dist = |u: f32| segment_distance(profile.point(u), pa, pb);
    let (lo, hi) = profile.domain();
    let share = ((b - a) / (hi - lo).max(f32::MIN_POSITIVE)).abs();
    let n = ((8.0 * profile.pieces() as f32 * share).ceil() as usize).clamp(16, 4096);
    let step = (b - a) / n as f32;
    let (mut best_k, mut best) = (0usize, 0.0f32);
    for k in 1..n {
        let d = dist(a + step * k as f32);
        if d > best {
            (best_k, best) = (k, d);
        }
    }
    if best_k == 0 {
        return best;
    }
    let (mut x0, mut x1) = (
        a + step * (best_k - 1) as f32,
        a + step * (best_k + 1) as f32,
    );
    const G: f32 = 0.618_034;
    for _ in 0..24 {
        let (m0, m1) = (x1 - G * (x1 - x0), x0 + G * (x1 - x0));
        if dist(m0) > dist(m1) {
            x1 = m1
        } else {
            x0 = m0
        }
    }
    best.max(dist(0.5 * (x0 + x1)))
}

/// Largest chord error over all row intervals.
/// ```
/// use bevy_walkthrough::texturing::bspline::BSpline;
/// use bevy_walkthrough::texturing::lathe::{chord_error, profile_error};
/// use glam::Vec2;
/// let c = BSpline::interpolate(&[Vec2::new(1.0, 0.0), Vec2::new(1.5, 1.0), Vec2::new(1.0, 2.0)], None).unwrap();
/// assert_eq!(profile_error(&c, &[0.0, 1.0, 2.0]), chord_error(&c, 0.0, 1.0).max(chord_error(&c, 1.0, 2.0)));
/// ```
pub fn profile_error(profile: &impl Profile, rows: &[f32]) -> f32 {
    rows.windows(2)
        .map(|w| chord_error(profile, w[0], w[1]))
        .fold(0.0, f32::max)
}

/// Chord error around the axis at radius `max_radius`: `r (1 - cos(|sweep| / (2 segments)))`.
/// ```
/// use bevy_walkthrough::texturing::lathe::around_error;
/// let e = around_error(1.0, std::f32::consts::TAU, 64);
/// assert!((e - (1.0 - (std::f32::consts::PI / 64.0).cos())).abs() < 1e-7);
/// ```
pub fn around_error(max_radius: f32, sweep: f32, segments: u32) -> f32 {
    max_radius * (1.0 - (sweep.abs() / (2.0 * segments.max(1) as f32)).cos())
}

/// The fewest segments whose [`around_error`] at `max_radius` is within `max_deviation`.
/// ```
/// use bevy_walkthrough::texturing::lathe::{around_error, segments_for};
/// let n = segments_for(1.0, std::f32::consts::TAU, 0.001);
/// assert!(around_error(1.0, std::f32::consts::TAU, n) <= 0.001);
/// assert!(around_error(1.0, std::f32::consts::TAU, n - 1) > 0.001);
/// ```
pub fn segments_for(max_radius: f32, sweep: f32, max_deviation: f32) -> u32 {
    if !(max_radius > 0.0 && max_deviation > 0.0) || max_deviation >= max_radius {
        return 3;
    }
    let half = (1.0 - max_deviation / max_radius).acos();
    let n = (sweep.abs() / (2.0 * half))
        .ceil()
        .clamp(1.0, MAX_SEGMENTS as f32) as u32;
    // Round-off may leave the ceiling one short.
    if around_error(max_radius, sweep, n) > max_deviation {
        n + 1
    } else {
        n
    }
    .max(3)
}

fn segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 {
        ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * t)
}
