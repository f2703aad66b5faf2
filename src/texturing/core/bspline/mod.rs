//! Cubic uniform B-spline contours (paper III.C, eq. 1–2).
//!
//! The paper draws the contour of a scene object as a cubic uniform B-spline: each piece is
//! `r_i(u) = Σ_{j=0..3} N_{j,3}(u) P_{i+j}` with the uniform cubic basis of eq. 2
//! ([`uniform_basis`]). This file evaluates such curves in 2D (`Vec2`, lathe contours) and 3D
//! (`Vec3`), with three end conditions:
//!
//! * [`EndCondition::Open`]: the plain uniform B-spline; the curve starts near, not at, the first
//!   control point. `n` points give `n - 3` pieces.
//! * [`EndCondition::Clamped`]: the knot vector repeats its end knots four times, so the curve
//!   starts at the first control point tangent to the first leg of the control polygon, and ends
//!   likewise. `n` points give `n - 3` pieces.
//! * [`EndCondition::Closed`]: the control polygon wraps around; `n` points give `n` pieces.
//!
//! Stages: [`BSpline::new`] checks the control points and builds the knot vector; evaluation
//! finds the knot span and runs the Cox–de Boor recurrence with derivatives (Piegl & Tiller,
//! *The NURBS Book*, A2.3) for position, first and second derivative; [`BSpline::curvature`]
//! is `|r' × r''| / |r'|³` (the `|r̈(s)|` of the paper's eq. 4); [`BSpline::arc_length`]
//! integrates the speed `|r'|` per knot span with adaptive Gauss–Legendre quadrature
//! ([`integrate`]). [`BSpline::interpolate`] solves for control points so that the curve
//! passes through given contour points, which is how a user's "few contour points" become a
//! spline.
//!
//! The parameter `u` runs over `[0, pieces]` for every end condition: piece `i` is `[i, i + 1]`.

mod basis;
mod interpolate;
mod length;
#[cfg(test)]
mod tests;

use core::ops::{Add, Sub};

use glam::{Vec2, Vec3};
use thiserror::Error;

use basis::{basis_derivatives, build_knots};

pub use basis::uniform_basis;
pub use length::integrate;

/// Why a B-spline could not be built.
/// ```
/// use bevy_walkthrough::texturing::bspline::{BSpline, BSplineError, EndCondition};
/// use glam::Vec2;
/// let e = BSpline::new(vec![Vec2::ONE; 4], EndCondition::Open).unwrap_err();
/// assert_eq!(e, BSplineError::ZeroLength { count: 4 });
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BSplineError {
    /// Not enough control (or data) points for the end condition.
    #[error("a cubic B-spline with {end:?} ends needs at least {needed} points, got {got}")]
    TooFewPoints {
        /// The requested end condition.
        end: EndCondition,
        /// The minimum count.
        needed: usize,
        /// The count given.
        got: usize,
    },
    /// A point has a NaN or infinite coordinate.
    #[error("point {index} has a non-finite coordinate")]
    NonFinite {
        /// Index of the offending point.
        index: usize,
    },
    /// All points coincide, so the contour has zero length.
    #[error("zero-length contour: all {count} points coincide")]
    ZeroLength {
        /// How many points were given.
        count: usize,
    },
}

/// How the curve behaves at its ends.
/// ```
/// use bevy_walkthrough::texturing::bspline::{BSpline, EndCondition};
/// use glam::Vec2;
/// let square = vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y];
/// assert_eq!(BSpline::new(square.clone(), EndCondition::Open).unwrap().pieces(), 1);
/// assert_eq!(BSpline::new(square, EndCondition::Closed).unwrap().pieces(), 4);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EndCondition {
    /// Uniform knots throughout: the curve does not reach the end control points.
    Open,
    /// End knots repeated four times: the curve starts and ends at the end control points.
    #[default]
    Clamped,
    /// The control polygon wraps around into a closed loop.
    Closed,
}

/// A point type a spline can be built from (`Vec2` or `Vec3`).
/// ```
/// use bevy_walkthrough::texturing::bspline::SplinePoint;
/// use glam::Vec3;
/// assert_eq!(Vec3::X.cross_norm(Vec3::Y), 1.0);
/// ```
pub trait SplinePoint:
    Copy + Default + PartialEq + core::fmt::Debug + Add<Output = Self> + Sub<Output = Self>
{
    /// `self * s`.
    fn scaled(self, s: f32) -> Self;
    /// Dot product.
    fn dot_with(self, other: Self) -> f32;
    /// Length of the cross product `|self × other|` (the 2D cross product's magnitude in 2D).
    fn cross_norm(self, other: Self) -> f32;
    /// Whether every coordinate is finite.
    fn all_finite(self) -> bool;
}

impl SplinePoint for Vec2 {
    fn scaled(self, s: f32) -> Self {
        self * s
    }
    fn dot_with(self, other: Self) -> f32 {
        self.dot(other)
    }
    fn cross_norm(self, other: Self) -> f32 {
        self.perp_dot(other).abs()
    }
    fn all_finite(self) -> bool {
        self.is_finite()
    }
}

impl SplinePoint for Vec3 {
    fn scaled(self, s: f32) -> Self {
        self * s
    }
    fn dot_with(self, other: Self) -> f32 {
        self.dot(other)
    }
    fn cross_norm(self, other: Self) -> f32 {
        self.cross(other).length()
    }
    fn all_finite(self) -> bool {
        self.is_finite()
    }
}

/// A cubic B-spline over uniform (or end-clamped uniform) knots.
/// ```
/// use bevy_walkthrough::texturing::bspline::{BSpline, EndCondition};
/// use glam::Vec3;
/// let pts = vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::new(1.0, 1.0, 1.0), Vec3::ONE * 2.0];
/// let s = BSpline::new(pts, EndCondition::Clamped).unwrap();
/// assert_eq!(s.domain(), (0.0, 2.0));
/// assert!(s.arc_length() > 0.0 && s.curvature(1.0) > 0.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct BSpline<P: SplinePoint> {
    /// Control points, with the closing points appended for a closed curve.
    points: Vec<P>,
    knots: Vec<f32>,
    end: EndCondition,
    pieces: usize,
}

impl<P: SplinePoint> BSpline<P> {
    /// Builds a spline from control points.
    ///
    /// Open and clamped curves need at least 4 points, closed ones at least 3.
    /// ```
    /// use bevy_walkthrough::texturing::bspline::{BSpline, EndCondition};
    /// use glam::Vec2;
    /// let pts = vec![Vec2::ZERO, Vec2::new(1.0, 1.0), Vec2::new(2.0, -1.0), Vec2::new(3.0, 0.0)];
    /// let s = BSpline::new(pts, EndCondition::Clamped).unwrap();
    /// assert_eq!(s.pieces(), 1);
    /// assert!(s.position(0.0).distance(Vec2::ZERO) < 1e-6);
    /// assert!(s.position(1.0).distance(Vec2::new(3.0, 0.0)) < 1e-6);
    /// ```
    pub fn new(points: Vec<P>, end: EndCondition) -> Result<Self, BSplineError> {
        let needed = if end == EndCondition::Closed { 3 } else { 4 };
        check_points(&points, end, needed)?;
        let mut points = points;
        if end == EndCondition::Closed {
            let head: Vec<P> = points[..3].to_vec();
            points.extend(head);
        }
        let pieces = points.len() - 3;
        let knots = build_knots(points.len(), end);
        Ok(Self {
            points,
            knots,
            end,
            pieces,
        })
    }

    /// Number of polynomial pieces; the parameter runs over `[0, pieces]`.
    pub fn pieces(&self) -> usize {
        self.pieces
    }

    /// The parameter domain `(0, pieces)`.
    pub fn domain(&self) -> (f32, f32) {
        (0.0, self.pieces as f32)
    }

    /// The end condition the spline was built with.
    pub fn end_condition(&self) -> EndCondition {
        self.end
    }

    /// The control points (for a closed curve, with its first three repeated at the end).
    pub fn control_points(&self) -> &[P] {
        &self.points
    }

    /// Position at `u` (clamped to the domain).
    pub fn position(&self, u: f32) -> P {
        self.derivatives(u)[0]
    }

    /// First derivative `dr/du` at `u`.
    pub fn derivative(&self, u: f32) -> P {
        self.derivatives(u)[1]
    }

    /// Second derivative `d²r/du²` at `u`.
    pub fn second_derivative(&self, u: f32) -> P {
        self.derivatives(u)[2]
    }

    /// Position, first and second derivative at `u` (clamped to the domain).
    /// ```
    /// use bevy_walkthrough::texturing::bspline::{BSpline, EndCondition};
    /// use glam::Vec2;
    /// // Collinear, evenly spaced control points give a straight line at constant speed.
    /// let pts = (0..6).map(|i| Vec2::new(i as f32, 0.0)).collect();
    /// let s = BSpline::new(pts, EndCondition::Open).unwrap();
    /// let [p, d, dd] = s.derivatives(1.5);
    /// assert!((p.x - 2.5).abs() < 1e-6 && (d.x - 1.0).abs() < 1e-6 && dd.length() < 1e-6);
    /// ```
    pub fn derivatives(&self, u: f32) -> [P; 3] {
        let (span, t) = self.locate(u);
        let basis = basis_derivatives(&self.knots, span, t);
        let mut out = [P::default(); 3];
        for (k, row) in basis.iter().enumerate() {
            for (j, n) in row.iter().enumerate() {
                out[k] = out[k] + self.points[span - 3 + j].scaled(*n);
            }
        }
        out
    }

    /// Unsigned curvature `|r' × r''| / |r'|³` at `u`; 0 where the derivative vanishes.
    /// ```
    /// use bevy_walkthrough::texturing::bspline::{BSpline, EndCondition};
    /// use glam::Vec2;
    /// // A closed spline on a regular 16-gon of radius 2 is nearly a circle of curvature ~1/2.
    /// let pts = (0..16)
    ///     .map(|i| {
    ///         let a = i as f32 / 16.0 * std::f32::consts::TAU;
    ///         Vec2::new(a.cos(), a.sin()) * 2.0
    ///     })
    ///     .collect();
    /// let s = BSpline::new(pts, EndCondition::Closed).unwrap();
    /// assert!((s.curvature(3.3) - 0.5).abs() < 0.02);
    /// ```
    pub fn curvature(&self, u: f32) -> f32 {
        let [_, d, dd] = self.derivatives(u);
        let speed2 = d.dot_with(d);
        if speed2 <= f32::MIN_POSITIVE {
            return 0.0;
        }
        d.cross_norm(dd) / (speed2 * speed2.sqrt())
    }

    /// Knot span index and clamped parameter for `u`.
    fn locate(&self, u: f32) -> (usize, f32) {
        let u = if u.is_nan() {
            0.0
        } else {
            u.clamp(0.0, self.pieces as f32)
        };
        let piece = (u.floor() as usize).min(self.pieces - 1);
        (piece + 3, u)
    }
}

fn check_points<P: SplinePoint>(
    points: &[P],
    end: EndCondition,
    needed: usize,
) -> Result<(), BSplineError> {
    if points.len() < needed {
        return Err(BSplineError::TooFewPoints {
            end,
            needed,
            got: points.len(),
        });
    }
    if let Some(index) = points.iter().position(|p| !p.all_finite()) {
        return Err(BSplineError::NonFinite { index });
    }
    if points.iter().all(|p| *p == points[0]) {
        return Err(BSplineError::ZeroLength {
            count: points.len(),
        });
    }
    Ok(())
}
