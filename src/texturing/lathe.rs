//! Lathe (surface of revolution) meshes from a contour (paper III.C, eq. 3–4).
//!
//! A contour `(x(u), y(u))` in the XY plane, `x ≥ 0` being the distance from the axis, is
//! revolved about the y axis: `x = x(u) sin v, y = y(u), z = x(u) cos v` (eq. 3), `v` running
//! over `[start_angle, start_angle + sweep]` in `segments` steps.
//!
//! Stages of [`lathe`]:
//! 1. **Check** the contour: finite, not of zero length, never crossing the axis.
//! 2. **Place rows** along the contour. [`Rows::Adaptive`] follows eq. 4: the step from each row
//!    is first estimated from the curvature `κ` there (an arc of curvature `κ` and chord `c`
//!    sags `κc²/8`, so `c = √(8ε/κ)` for a deviation `ε`), then grown or shortened until the
//!    largest step whose measured chord error ([`chord_error`]) stays within `max_deviation` is
//!    found. Rows are therefore dense where the contour bends and sparse where it is straight.
//!    [`Rows::Uniform`] places rows evenly in the parameter, for comparison.
//! 3. **Sample** each row: point, unit contour normal `(y', -x')`, and `v` by arc length.
//! 4. **Emit** the grid: smooth normals, tangents (xyz + handedness, Bevy's convention: the
//!    bitangent `w · (N × T)` points to decreasing `v`, the image's "up"), UVs with `u` around
//!    the axis and `v` by arc length (`v = 0` at the contour's end, `1` at its start, so a
//!    contour drawn bottom-up shows an upright image). Where the contour touches the axis
//!    (a pole) the row keeps one vertex per segment (for distinct `u`) and the degenerate
//!    triangles are dropped. Open ends off the axis get flat caps if asked.
//!
//! Faces are counter-clockwise seen from the side the contour normal `(y', -x')` points to:
//! the outside when the contour runs upward (increasing `y`) on the `x > 0` side.
//!
//! The meridian chord error is bounded by `max_deviation`; the error around the axis is set by
//! `segments` and reported as [`Lathe::around_error`] (see [`segments_for`]).

use glam::{Vec2, Vec3};
use thiserror::Error;

use super::bspline::{BSpline, integrate};
use super::mesh_data::MeshData;

/// Most rows a lathe may have.
pub const MAX_ROWS: usize = 1 << 16;
/// Most segments around the axis.
pub const MAX_SEGMENTS: u32 = 1 << 14;
/// Most vertices one lathe mesh may have.
pub const MAX_VERTICES: usize = 1 << 22;

/// Why a lathe could not be built.
/// ```
/// use bevy_walkthrough::texturing::bspline::BSpline;
/// use bevy_walkthrough::texturing::lathe::{lathe, LatheError, LatheSettings};
/// use glam::Vec2;
/// let crossing = BSpline::interpolate(&[Vec2::new(1.0, 0.0), Vec2::new(-1.0, 1.0)], None).unwrap();
/// let e = lathe(&crossing, &LatheSettings::default()).unwrap_err();
/// assert!(matches!(e, LatheError::CrossesAxis { .. }));
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LatheError {
    /// The contour has (numerically) zero length.
    #[error("zero-length contour: nothing to revolve")]
    ZeroLength,
    /// The contour lies on the axis, so the surface has no area.
    #[error("the contour lies on the rotation axis (largest radius {max_radius})")]
    OnAxis {
        /// Largest distance from the axis.
        max_radius: f32,
    },
    /// Part of the contour has `x < 0`: revolving it would fold the surface through itself.
    #[error("the contour crosses the rotation axis at u = {u} (x = {x}); keep x >= 0")]
    CrossesAxis {
        /// Parameter of the offending sample.
        u: f32,
        /// Its x coordinate.
        x: f32,
    },
    /// The contour evaluates to a non-finite point.
    #[error("the contour is not finite at u = {u}")]
    NonFinite {
        /// Parameter of the offending sample.
        u: f32,
    },
    /// A setting is out of range.
    #[error("invalid lathe setting: {0}")]
    Setting(&'static str),
    /// The tolerance asks for more rows than [`MAX_ROWS`] (or vertices than [`MAX_VERTICES`]).
    #[error("the mesh would need more than {limit} {what}; raise max_deviation or lower segments")]
    TooLarge {
        /// What overflowed ("rows" or "vertices").
        what: &'static str,
        /// The limit.
        limit: usize,
    },
}

/// A contour to revolve: a smooth curve in the XY plane with `x ≥ 0`.
///
/// Implemented for [`BSpline<Vec2>`]; implement it for analytic contours too.
/// An analytic contour, a half circle of radius 2:
/// ```
/// use bevy_walkthrough::texturing::lathe::{lathe, LatheSettings, Profile, Rows};
/// use glam::Vec2;
/// struct Half;
/// impl Profile for Half {
///     fn domain(&self) -> (f32, f32) { (-1.5707964, 1.5707964) }
///     fn point(&self, u: f32) -> Vec2 { Vec2::new(u.cos().max(0.0), u.sin()) * 2.0 }
///     fn derivative(&self, u: f32) -> Vec2 { Vec2::new(-u.sin(), u.cos()) * 2.0 }
///     fn curvature(&self, _: f32) -> f32 { 0.5 }
/// }
/// let s = LatheSettings { rows: Rows::Adaptive { max_deviation: 0.01 }, ..Default::default() };
/// let sphere = lathe(&Half, &s).unwrap();
/// assert!(sphere.mesh.positions.iter().all(|p| (p.length() - 2.0).abs() < 1e-4));
/// ```
pub trait Profile {
    /// The parameter domain `(start, end)`.
    fn domain(&self) -> (f32, f32);
    /// The point at `u`.
    fn point(&self, u: f32) -> Vec2;
    /// The derivative `d point / du` at `u`.
    fn derivative(&self, u: f32) -> Vec2;
    /// Curvature at `u` (unsigned).
    fn curvature(&self, u: f32) -> f32;
    /// How many smooth pieces the domain is made of; chord checks sample each at least 8 times.
    fn pieces(&self) -> usize {
        1
    }
    /// Arc length between `a` and `b` (`a <= b`); Gauss–Legendre on the speed by default.
    fn arc_length_between(&self, a: f32, b: f32) -> f32 {
        let speed = |u: f64| f64::from(self.derivative(u as f32).length());
        integrate(speed, f64::from(a), f64::from(b), 1e-7) as f32
    }
}

impl Profile for BSpline<Vec2> {
    fn domain(&self) -> (f32, f32) {
        BSpline::domain(self)
    }
    fn point(&self, u: f32) -> Vec2 {
        self.position(u)
    }
    fn derivative(&self, u: f32) -> Vec2 {
        BSpline::derivative(self, u)
    }
    fn curvature(&self, u: f32) -> f32 {
        BSpline::curvature(self, u)
    }
    fn pieces(&self) -> usize {
        BSpline::pieces(self)
    }
    fn arc_length_between(&self, a: f32, b: f32) -> f32 {
        BSpline::arc_length_between(self, a, b)
    }
}

/// How rows are placed along the contour.
/// ```
/// use bevy_walkthrough::texturing::bspline::BSpline;
/// use bevy_walkthrough::texturing::lathe::{lathe, LatheSettings, Rows};
/// use glam::Vec2;
/// let c = BSpline::interpolate(&[Vec2::new(0.5, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.5, 2.0)], None).unwrap();
/// let even = lathe(&c, &LatheSettings { rows: Rows::Uniform(20), ..Default::default() }).unwrap();
/// assert_eq!(even.rows.len(), 21);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rows {
    /// By curvature, so the meridian chord error stays within `max_deviation` (eq. 4).
    Adaptive {
        /// Largest distance between the contour and the mesh's meridian polyline.
        max_deviation: f32,
    },
    /// `n` intervals evenly spaced in the contour parameter.
    Uniform(u32),
}

/// Settings of [`lathe`].
/// ```
/// use bevy_walkthrough::texturing::lathe::{LatheSettings, Rows};
/// // Half a turn, 16 steps, rows within 1 mm, texture repeating every 0.5 m along the contour.
/// let s = LatheSettings {
///     segments: 16,
///     sweep: std::f32::consts::PI,
///     rows: Rows::Adaptive { max_deviation: 0.001 },
///     v_length: Some(0.5),
///     ..Default::default()
/// };
/// assert!(s.caps);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LatheSettings {
    /// Steps around the axis (at least 3 for a full turn, 1 otherwise).
    pub segments: u32,
    /// Angle where the sweep starts, radians (0 is the +z side).
    pub start_angle: f32,
    /// Swept angle, radians, in `(0, 2π]` or negative for the other way round.
    pub sweep: f32,
    /// Row placement.
    pub rows: Rows,
    /// Close open ends that are off the axis with flat discs.
    pub caps: bool,
    /// Texture repeats around the full sweep (`u` runs from 0 to this).
    pub u_repeats: f32,
    /// World length of one texture repeat along the contour; `None`: `v` spans 0..1.
    pub v_length: Option<f32>,
}

impl Default for LatheSettings {
    fn default() -> Self {
        Self {
            segments: 32,
            start_angle: 0.0,
            sweep: core::f32::consts::TAU,
            rows: Rows::Adaptive {
                max_deviation: 0.01,
            },
            caps: true,
            u_repeats: 1.0,
            v_length: None,
        }
    }
}

/// A built lathe mesh and how well it follows the true surface.
/// ```
/// use bevy_walkthrough::texturing::bspline::BSpline;
/// use bevy_walkthrough::texturing::lathe::{lathe, LatheSettings};
/// use glam::Vec2;
/// let c = BSpline::interpolate(&[Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0)], None).unwrap();
/// let out = lathe(&c, &LatheSettings { segments: 12, ..Default::default() }).unwrap();
/// assert_eq!(out.rows.len(), 2); // a straight contour needs no inner rows
/// assert!(out.around_error > 0.03 && out.profile_error < 1e-6);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Lathe {
    /// The mesh.
    pub mesh: MeshData,
    /// Contour parameter of each row, increasing.
    pub rows: Vec<f32>,
    /// Measured largest meridian chord error (distance from contour to the row polyline).
    pub profile_error: f32,
    /// Largest chord error around the axis, `r_max (1 - cos(Δφ / 2))`.
    pub around_error: f32,
}

/// Revolves `profile` about the y axis (eq. 3) into a mesh.
///
/// ```
/// use bevy_walkthrough::texturing::bspline::BSpline;
/// use bevy_walkthrough::texturing::lathe::{lathe, LatheSettings, Rows};
/// use glam::Vec2;
/// let contour = [Vec2::new(0.0, 0.0), Vec2::new(0.4, 0.1), Vec2::new(0.3, 0.6), Vec2::new(0.35, 1.0)];
/// let vase = BSpline::interpolate(&contour, None).unwrap();
/// let settings = LatheSettings { segments: 24, rows: Rows::Adaptive { max_deviation: 0.002 }, ..Default::default() };
/// let out = lathe(&vase, &settings).unwrap();
/// assert!(out.profile_error <= 0.002);
/// assert!(out.mesh.is_consistent() && out.mesh.triangle_count() > 0);
/// ```
pub fn lathe(profile: &impl Profile, settings: &LatheSettings) -> Result<Lathe, LatheError> {
    check_settings(settings)?;
    let extent = check_profile(profile)?;
    let rows = match settings.rows {
        Rows::Adaptive { max_deviation } => adaptive_rows(profile, max_deviation)?,
        Rows::Uniform(n) => uniform_rows(profile, n)?,
    };
    let vertices = rows.len().saturating_mul(settings.segments as usize + 1);
    if vertices > MAX_VERTICES {
        return Err(LatheError::TooLarge {
            what: "vertices",
            limit: MAX_VERTICES,
        });
    }
    let samples = sample_rows(profile, &rows, extent, settings);
    let mut mesh = MeshData::default();
    emit_surface(&samples, settings, &mut mesh);
    if settings.caps {
        for (sample, at_start) in [(&samples[0], true), (&samples[samples.len() - 1], false)] {
            if !sample.on_axis {
                emit_cap(sample, cap_normal(&samples, at_start), settings, &mut mesh);
            }
        }
    }
    let max_radius = samples.iter().map(|s| s.p.x).fold(0.0, f32::max);
    Ok(Lathe {
        profile_error: profile_error(profile, &rows),
        around_error: around_error(max_radius, settings.sweep, settings.segments),
        mesh,
        rows,
    })
}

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

fn segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 {
        ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * t)
}

fn check_settings(s: &LatheSettings) -> Result<(), LatheError> {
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
fn check_profile(profile: &impl Profile) -> Result<f32, LatheError> {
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

/// One row of the grid.
#[derive(Debug, Clone, Copy)]
struct RowSample {
    p: Vec2,
    /// Unit contour normal `(y', -x')`.
    n: Vec2,
    /// Unit contour tangent.
    t: Vec2,
    v: f32,
    on_axis: bool,
}

fn sample_rows(
    profile: &impl Profile,
    rows: &[f32],
    extent: f32,
    s: &LatheSettings,
) -> Vec<RowSample> {
    let mut arc = Vec::with_capacity(rows.len());
    let mut total = 0.0f32;
    arc.push(0.0);
    for w in rows.windows(2) {
        total += profile.arc_length_between(w[0], w[1]);
        arc.push(total);
    }
    let v_len = s.v_length.unwrap_or(total);
    rows.iter()
        .zip(&arc)
        .enumerate()
        .map(|(i, (&u, &len))| {
            let p = profile.point(u);
            let d = profile.derivative(u);
            // Where the derivative vanishes, the chord between neighbouring rows stands in.
            let t = if d.length() > 1e-7 * extent {
                d.normalize()
            } else {
                let (a, b) = (rows[i.saturating_sub(1)], rows[(i + 1).min(rows.len() - 1)]);
                (profile.point(b) - profile.point(a)).normalize_or(Vec2::Y)
            };
            let on_axis = p.x.abs() <= 1e-5 * extent;
            RowSample {
                p: Vec2::new(if on_axis { 0.0 } else { p.x.max(0.0) }, p.y),
                n: Vec2::new(t.y, -t.x),
                t,
                v: (total - len) / v_len,
                on_axis,
            }
        })
        .collect()
}

/// Bevy's tangent handedness: `w · (N × T)` points to decreasing `v` (`-dP/dv`).
fn handedness(n: Vec3, t: Vec3, dp_dv: Vec3) -> f32 {
    if n.cross(t).dot(-dp_dv) >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

fn emit_surface(rows: &[RowSample], s: &LatheSettings, mesh: &mut MeshData) {
    let seg = s.segments;
    let dir = s.sweep.signum();
    for row in rows {
        for j in 0..=seg {
            // Pole vertices sit at mid-segment so each triangle of the fan gets its own u.
            let frac = if row.on_axis {
                (j as f32 + 0.5).min(seg as f32)
            } else {
                j as f32
            } / seg as f32;
            let phi = s.start_angle + s.sweep * frac;
            let (sin, cos) = phi.sin_cos();
            let revolve = |v: Vec2| Vec3::new(v.x * sin, v.y, v.x * cos);
            let normal = revolve(row.n).normalize_or(Vec3::new(0.0, row.n.y.signum(), 0.0));
            let tangent = Vec3::new(cos, 0.0, -sin) * dir;
            let w = handedness(normal, tangent, -revolve(row.t));
            mesh.positions.push(revolve(row.p));
            mesh.normals.push(normal);
            mesh.uvs.push(Vec2::new(frac * s.u_repeats, row.v));
            mesh.tangents.push(tangent.extend(w));
        }
    }
    let cols = seg + 1;
    for (i, pair) in rows.windows(2).enumerate() {
        let r0 = i as u32 * cols;
        let r1 = r0 + cols;
        for j in 0..seg {
            let (a, b, c, d) = (r0 + j, r0 + j + 1, r1 + j, r1 + j + 1);
            let mut tris = Vec::with_capacity(2);
            if !pair[0].on_axis {
                tris.push([a, b, c]);
            }
            if !pair[1].on_axis {
                tris.push([b, d, c]);
            }
            for [x, y, z] in tris {
                if dir > 0.0 {
                    mesh.indices.extend([x, y, z])
                } else {
                    mesh.indices.extend([x, z, y])
                }
            }
        }
    }
}

/// The outward normal of the cap at the start or end of the contour.
fn cap_normal(rows: &[RowSample], at_start: bool) -> Vec3 {
    let row = if at_start {
        rows[0]
    } else {
        rows[rows.len() - 1]
    };
    let rise = rows[rows.len() - 1].p.y - rows[0].p.y;
    let along = if row.t.y.abs() > 1e-3 { row.t.y } else { rise };
    let up = if along != 0.0 { along.signum() } else { 1.0 };
    Vec3::Y * if at_start { -up } else { up }
}

fn emit_cap(row: &RowSample, normal: Vec3, s: &LatheSettings, mesh: &mut MeshData) {
    let base = mesh.positions.len() as u32;
    let r = row.p.x;
    // v = 0.5 + z/2r on top, 0.5 - z/2r below: the frame (T, w·N×T, N) is right-handed there.
    let vsign = normal.y.signum();
    let mut push = |p: Vec3| {
        let uv = Vec2::new(0.5 + p.x / (2.0 * r), 0.5 + vsign * p.z / (2.0 * r));
        let dp_dv = Vec3::Z * vsign;
        mesh.positions.push(p);
        mesh.normals.push(normal);
        mesh.uvs.push(uv);
        mesh.tangents
            .push(Vec3::X.extend(handedness(normal, Vec3::X, dp_dv)));
    };
    push(Vec3::new(0.0, row.p.y, 0.0));
    for j in 0..=s.segments {
        let phi = s.start_angle + s.sweep * j as f32 / s.segments as f32;
        push(Vec3::new(r * phi.sin(), row.p.y, r * phi.cos()));
    }
    for j in 0..s.segments {
        let (c, a, b) = (base, base + 1 + j, base + 2 + j);
        let facing = (mesh.positions[a as usize] - mesh.positions[c as usize])
            .cross(mesh.positions[b as usize] - mesh.positions[c as usize]);
        if facing.dot(normal) >= 0.0 {
            mesh.indices.extend([c, a, b]);
        } else {
            mesh.indices.extend([c, b, a]);
        }
    }
}

#[cfg(test)]
mod tests {
    use core::f32::consts::{FRAC_PI_2, PI, TAU};

    use glam::{Affine3A, Vec4};

    use super::*;

    /// An exact half circle of radius `r` from the south to the north pole.
    struct HalfCircle {
        r: f32,
    }

    impl Profile for HalfCircle {
        fn domain(&self) -> (f32, f32) {
            (-FRAC_PI_2, FRAC_PI_2)
        }
        fn point(&self, u: f32) -> Vec2 {
            Vec2::new(u.cos(), u.sin()) * self.r
        }
        fn derivative(&self, u: f32) -> Vec2 {
            Vec2::new(-u.sin(), u.cos()) * self.r
        }
        fn curvature(&self, _: f32) -> f32 {
            1.0 / self.r
        }
    }

    struct Constant;

    impl Profile for Constant {
        fn domain(&self) -> (f32, f32) {
            (0.0, 1.0)
        }
        fn point(&self, _: f32) -> Vec2 {
            Vec2::new(1.0, 2.0)
        }
        fn derivative(&self, _: f32) -> Vec2 {
            Vec2::ZERO
        }
        fn curvature(&self, _: f32) -> f32 {
            0.0
        }
    }

    /// A B-spline through unevenly spaced points of a unit half circle, as a user would draw it.
    fn drawn_circle() -> BSpline<Vec2> {
        let degrees = [
            -90.0f32, -80.0, -65.0, -40.0, -10.0, 15.0, 30.0, 40.0, 55.0, 75.0, 90.0,
        ];
        let data: Vec<Vec2> = degrees
            .iter()
            .map(|d| Vec2::new(d.to_radians().cos().max(0.0), d.to_radians().sin()))
            .collect();
        BSpline::interpolate(&data, Some((Vec2::X, -Vec2::X))).unwrap()
    }

    fn vase() -> BSpline<Vec2> {
        let pts = [
            (0.0, 0.0),
            (0.35, 0.02),
            (0.5, 0.3),
            (0.3, 0.8),
            (0.22, 1.0),
            (0.32, 1.12),
        ];
        let data: Vec<Vec2> = pts.iter().map(|(x, y)| Vec2::new(*x, *y)).collect();
        BSpline::interpolate(&data, Some((Vec2::X, Vec2::new(1.0, 0.3)))).unwrap()
    }

    fn settings(max_deviation: f32, segments: u32) -> LatheSettings {
        LatheSettings {
            segments,
            rows: Rows::Adaptive { max_deviation },
            ..Default::default()
        }
    }

    /// Largest distance from the sphere of radius `r` over a fine barycentric sampling of the mesh.
    fn sphere_deviation(mesh: &MeshData, r: f32) -> f32 {
        let mut worst = 0.0f32;
        for t in mesh.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
            for i in 0..=12 {
                for j in 0..=12 - i {
                    let (x, y) = (i as f32 / 12.0, j as f32 / 12.0);
                    let q = a + (b - a) * x + (c - a) * y;
                    worst = worst.max((q.length() - r).abs());
                }
            }
        }
        worst
    }

    /// Checks winding, normals, tangents and handedness of every triangle against its UVs.
    fn check_frames(mesh: &MeshData) {
        assert!(mesh.is_consistent());
        for t in mesh.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| t[k] as usize);
            let (e1, e2) = (
                mesh.positions[b] - mesh.positions[a],
                mesh.positions[c] - mesh.positions[a],
            );
            let face = e1.cross(e2);
            assert!(face.length() > 0.0, "degenerate triangle {t:?}");
            let (d1, d2) = (mesh.uvs[b] - mesh.uvs[a], mesh.uvs[c] - mesh.uvs[a]);
            let det = d1.perp_dot(d2);
            // dP/dv from the triangle's positions and UVs.
            let dp_dv = (e2 * d1.x - e1 * d2.x) / det;
            for v in [a, b, c] {
                let (n, tan) = (mesh.normals[v], mesh.tangents[v]);
                assert!(
                    face.dot(n) > 0.0,
                    "winding disagrees with the normal at {v}"
                );
                assert!(
                    (n.length() - 1.0).abs() < 1e-4 && (tan.truncate().length() - 1.0).abs() < 1e-4
                );
                assert!(n.dot(tan.truncate()).abs() < 1e-4);
                if det.abs() > 1e-9 && dp_dv.length() > 1e-6 {
                    let bitangent = n.cross(tan.truncate()) * tan.w;
                    assert!(bitangent.dot(-dp_dv) > 0.0, "handedness at {v}");
                }
            }
        }
    }

    #[test]
    fn lathe_of_a_circle_matches_the_sphere_within_the_tolerance() {
        let (r, tol) = (2.0, 2e-3);
        let segments = segments_for(r, TAU, tol);
        let out = lathe(&HalfCircle { r }, &settings(tol, segments)).unwrap();
        assert!(out.profile_error <= tol && out.around_error <= tol);
        for (p, n) in out.mesh.positions.iter().zip(&out.mesh.normals) {
            assert!((p.length() - r).abs() < 1e-5);
            assert!(n.distance(*p / r) < 1e-3);
        }
        let dev = sphere_deviation(&out.mesh, r);
        assert!(dev <= out.profile_error + out.around_error + 1e-5, "{dev}");
        assert!(dev > 0.5 * tol, "the bound should be nearly used: {dev}");
        check_frames(&out.mesh);
        // Two poles: each drops one triangle per segment.
        let quads = (out.rows.len() - 1) * segments as usize;
        assert_eq!(out.mesh.triangle_count(), 2 * quads - 2 * segments as usize);
    }

    #[test]
    fn adaptive_rows_need_fewer_vertices_than_uniform_rows_for_the_same_error() {
        for (name, profile) in [("drawn circle", drawn_circle()), ("vase", vase())] {
            for tol in [1e-2, 1e-3] {
                let adaptive = adaptive_rows(&profile, tol).unwrap();
                let uniform = uniform_rows_for(&profile, tol).unwrap() as usize + 1;
                assert!(profile_error(&profile, &adaptive) <= tol);
                assert!(
                    adaptive.len() < uniform,
                    "{name} {tol}: {} vs {uniform}",
                    adaptive.len()
                );
            }
        }
        // The drawn circle's mesh is still a sphere within tolerance plus the spline's own error.
        let profile = drawn_circle();
        let spline_error = (0..=4000)
            .map(|k| (profile.position(k as f32 / 4000.0 * 10.0).length() - 1.0).abs())
            .fold(0.0f32, f32::max);
        assert!(spline_error < 5e-3, "{spline_error}");
        let tol = 1e-3;
        let out = lathe(&profile, &settings(tol, segments_for(1.0, TAU, tol))).unwrap();
        let dev = sphere_deviation(&out.mesh, 1.0);
        assert!(dev <= tol + out.around_error + spline_error + 1e-5, "{dev}");
        check_frames(&out.mesh);
    }

    #[test]
    fn rows_are_denser_where_the_contour_bends() {
        let profile = vase();
        let rows = adaptive_rows(&profile, 1e-3).unwrap();
        let steps: Vec<(f32, f32)> = rows
            .windows(2)
            .map(|w| {
                (
                    profile.curvature(0.5 * (w[0] + w[1])),
                    profile.arc_length_between(w[0], w[1]),
                )
            })
            .collect();
        let (bent, flat) = steps.iter().fold((f32::MAX, 0.0f32), |(b, f), (k, len)| {
            if *k > 5.0 {
                (b.min(*len), f)
            } else if *k < 1.0 {
                (b, f.max(*len))
            } else {
                (b, f)
            }
        });
        assert!(bent < flat, "steps in bends {bent} vs flat parts {flat}");
    }

    #[test]
    fn open_cylinder_gets_outward_caps_and_a_closed_volume() {
        let line = BSpline::interpolate(&[Vec2::new(1.0, 0.0), Vec2::new(1.0, 2.0)], None).unwrap();
        let n = 24;
        let out = lathe(&line, &settings(1e-3, n)).unwrap();
        assert_eq!(out.rows.len(), 2);
        check_frames(&out.mesh);
        let volume: f32 = out
            .mesh
            .indices
            .chunks_exact(3)
            .map(|t| {
                let [a, b, c] = [0, 1, 2].map(|k| out.mesh.positions[t[k] as usize]);
                a.dot(b.cross(c)) / 6.0
            })
            .sum();
        let prism = 0.5 * n as f32 * (TAU / n as f32).sin() * 2.0;
        assert!((volume - prism).abs() < 1e-4, "{volume} vs {prism}");
        let caps = out.mesh.normals.iter().filter(|v| v.y.abs() > 0.99).count();
        assert_eq!(caps, 2 * (n as usize + 2));
        assert!(
            out.mesh.tangents.iter().all(|t| t.w == 1.0),
            "unmirrored everywhere"
        );
    }

    #[test]
    fn partial_and_reversed_sweeps_keep_outward_faces() {
        for sweep in [PI, -PI, -TAU] {
            let s = LatheSettings {
                sweep,
                start_angle: 0.3,
                ..settings(1e-3, 16)
            };
            let out = lathe(&vase(), &s).unwrap();
            check_frames(&out.mesh);
        }
    }

    #[test]
    fn uniform_rows_and_texture_scales() {
        let s = LatheSettings {
            rows: Rows::Uniform(10),
            u_repeats: 3.0,
            v_length: Some(0.25),
            caps: false,
            ..settings(1e-3, 8)
        };
        let line = BSpline::interpolate(&[Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0)], None).unwrap();
        let out = lathe(&line, &s).unwrap();
        assert_eq!(out.rows.len(), 11);
        let (umax, vmax) = out
            .mesh
            .uvs
            .iter()
            .fold((0.0f32, 0.0f32), |(u, v), t| (u.max(t.x), v.max(t.y)));
        assert!(
            (umax - 3.0).abs() < 1e-5 && (vmax - 4.0).abs() < 1e-4,
            "{umax} {vmax}"
        );
    }

    #[test]
    fn bad_contours_and_settings_give_clear_errors() {
        let s = settings(1e-3, 16);
        let e = lathe(&Constant, &s).unwrap_err();
        assert_eq!(e, LatheError::ZeroLength);
        assert!(e.to_string().contains("zero-length contour"));
        let crossing =
            BSpline::interpolate(&[Vec2::new(1.0, 0.0), Vec2::new(-1.0, 1.0)], None).unwrap();
        assert!(matches!(
            lathe(&crossing, &s),
            Err(LatheError::CrossesAxis { .. })
        ));
        let on_axis = BSpline::interpolate(&[Vec2::ZERO, Vec2::Y], None).unwrap();
        assert!(matches!(
            lathe(&on_axis, &s),
            Err(LatheError::OnAxis { .. })
        ));
        let p = vase();
        for bad in [
            LatheSettings {
                segments: 2,
                ..s.clone()
            },
            LatheSettings {
                sweep: 0.0,
                ..s.clone()
            },
            LatheSettings {
                sweep: f32::NAN,
                ..s.clone()
            },
            LatheSettings {
                v_length: Some(0.0),
                ..s.clone()
            },
            settings(0.0, 16),
            settings(f32::NAN, 16),
            LatheSettings {
                rows: Rows::Uniform(0),
                ..s.clone()
            },
        ] {
            assert!(
                matches!(lathe(&p, &bad), Err(LatheError::Setting(_))),
                "{bad:?}"
            );
        }
        let huge = LatheSettings {
            rows: Rows::Uniform(60_000),
            segments: 16_000,
            ..s.clone()
        };
        assert!(matches!(lathe(&p, &huge), Err(LatheError::TooLarge { .. })));
        assert!(matches!(
            adaptive_rows(&p, 1e-8),
            Err(LatheError::Setting(_))
        ));
    }

    #[test]
    fn transform_and_append_keep_meshes_consistent() {
        let mut a = lathe(&vase(), &settings(1e-2, 8)).unwrap().mesh;
        let mut b = a.clone();
        b.set_color(Vec4::new(1.0, 0.0, 0.0, 1.0));
        b.transform(Affine3A::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
        check_frames(&b);
        a.append(&b);
        assert!(a.is_consistent());
        assert_eq!(a.colors.len(), a.vertex_count());
        assert_eq!(a.colors[0], Vec4::ONE);
    }
}
