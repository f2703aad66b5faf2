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

mod check;
mod chord;
mod emit;
mod rows;
mod sample;
#[cfg(test)]
mod tests;

use glam::Vec2;
use thiserror::Error;

use super::bspline::{BSpline, integrate};
use crate::mesh::core::MeshData;
use check::{check_profile, check_settings};
use emit::{cap_normal, emit_cap, emit_surface};
use sample::sample_rows;

pub use chord::{around_error, chord_error, profile_error, segments_for};
pub use rows::{adaptive_rows, uniform_rows, uniform_rows_for};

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
/// assert!(out.mesh.is_surface() && out.mesh.triangle_count() > 0);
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
