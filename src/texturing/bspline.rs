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

use core::ops::{Add, Sub};

use glam::{Vec2, Vec3};
use thiserror::Error;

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

/// The four uniform cubic B-spline basis functions `N_{j,3}(t)`, `t ∈ [0, 1]` (paper eq. 2).
///
/// They are non-negative and sum to one (partition of unity):
/// ```
/// use bevy_walkthrough::texturing::bspline::uniform_basis;
/// let n = uniform_basis(0.3);
/// assert!((n.iter().sum::<f32>() - 1.0).abs() < 1e-6);
/// assert_eq!(uniform_basis(0.0), [1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0, 0.0]);
/// ```
pub fn uniform_basis(t: f32) -> [f32; 4] {
    let s = 1.0 - t;
    let t2 = t * t;
    let t3 = t2 * t;
    [
        s * s * s / 6.0,
        (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0,
        (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0,
        t3 / 6.0,
    ]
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

    /// A spline through every point of `data` (at parameters `0, 1, 2, …`).
    ///
    /// With `tangents: None` the ends are natural (zero second derivative); with
    /// `Some((start, end))` the curve leaves the first point along `start` and arrives at the
    /// last along `end` (directions; their lengths are set to the adjacent chord's). The result
    /// is an open uniform B-spline with `data.len() - 1` pieces.
    /// ```
    /// use bevy_walkthrough::texturing::bspline::BSpline;
    /// use glam::Vec2;
    /// let data = [Vec2::new(1.0, 0.0), Vec2::new(1.5, 1.0), Vec2::new(1.0, 2.0)];
    /// let s = BSpline::interpolate(&data, None).unwrap();
    /// assert!(s.position(1.0).distance(data[1]) < 1e-5);
    /// assert!(s.position(2.0).distance(data[2]) < 1e-5);
    /// ```
    pub fn interpolate(data: &[P], tangents: Option<(P, P)>) -> Result<Self, BSplineError> {
        check_points(data, EndCondition::Open, 2)?;
        let m = data.len() - 1;
        let inner = match tangents {
            None => natural_controls(data),
            Some((t0, t1)) => {
                let t0 = unit_scaled(t0, chord(data[0], data[1]));
                let t1 = unit_scaled(t1, chord(data[m - 1], data[m]));
                tangent_controls(data, t0, t1)
            }
        };
        // Phantom end points fix the end conditions: P_-1 = 2 P_0 - P_1 (natural) or
        // P_-1 = P_1 - 2 T_0 (tangent), and likewise at the far end.
        let (first, last) = match tangents {
            None => (
                inner[0].scaled(2.0) - inner[1],
                inner[m].scaled(2.0) - inner[m - 1],
            ),
            Some((t0, t1)) => (
                inner[1] - unit_scaled(t0, chord(data[0], data[1])).scaled(2.0),
                inner[m - 1] + unit_scaled(t1, chord(data[m - 1], data[m])).scaled(2.0),
            ),
        };
        let mut points = Vec::with_capacity(m + 3);
        points.push(first);
        points.extend(inner);
        points.push(last);
        Self::new(points, EndCondition::Open)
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

    /// Length of the whole curve.
    /// ```
    /// use bevy_walkthrough::texturing::bspline::{BSpline, EndCondition};
    /// use glam::Vec2;
    /// let pts = vec![Vec2::ZERO, Vec2::new(1.0, 0.0), Vec2::new(2.0, 0.0), Vec2::new(3.0, 0.0)];
    /// let s = BSpline::new(pts, EndCondition::Clamped).unwrap();
    /// assert!((s.arc_length() - 3.0).abs() < 1e-4);
    /// ```
    pub fn arc_length(&self) -> f32 {
        self.arc_length_between(0.0, self.pieces as f32)
    }

    /// Length of the curve between parameters `a` and `b` (negative if `b < a`).
    pub fn arc_length_between(&self, a: f32, b: f32) -> f32 {
        if b < a {
            return -self.arc_length_between(b, a);
        }
        let (lo, hi) = self.domain();
        let (a, b) = (a.clamp(lo, hi), b.clamp(lo, hi));
        let mut total = 0.0f64;
        let mut start = a;
        while start < b {
            // Integrate one knot span (one polynomial piece) at a time: the speed is smooth there.
            let end = (start.floor() + 1.0).min(b);
            let speed = |u: f64| {
                let d = self.derivative(u as f32);
                f64::from(d.dot_with(d)).sqrt()
            };
            total += integrate(speed, f64::from(start), f64::from(end), 1e-7);
            start = end;
        }
        total as f32
    }

    /// The parameter at arc length `s` from the start (clamped to the curve).
    /// ```
    /// use bevy_walkthrough::texturing::bspline::{BSpline, EndCondition};
    /// use glam::Vec2;
    /// let pts = vec![Vec2::ZERO, Vec2::new(1.0, 0.0), Vec2::new(4.0, 0.0), Vec2::new(5.0, 0.0)];
    /// let s = BSpline::new(pts, EndCondition::Clamped).unwrap();
    /// let u = s.parameter_at_length(2.5);
    /// assert!((s.position(u).x - 2.5).abs() < 1e-4);
    /// ```
    pub fn parameter_at_length(&self, s: f32) -> f32 {
        let (lo, hi) = self.domain();
        let total = self.arc_length();
        if s <= 0.0 || total <= 0.0 {
            return lo;
        }
        if s >= total {
            return hi;
        }
        let (mut a, mut b) = (lo, hi);
        let mut u = lo + (hi - lo) * s / total;
        for _ in 0..60 {
            let f = self.arc_length_between(lo, u) - s;
            if f.abs() <= 1e-6 * total {
                break;
            }
            if f > 0.0 {
                b = u
            } else {
                a = u
            }
            let speed = self.derivative(u).dot_with(self.derivative(u)).sqrt();
            let newton = u - f / speed.max(1e-12);
            // Newton step when it stays inside the bracket, bisection otherwise.
            u = if newton > a && newton < b {
                newton
            } else {
                0.5 * (a + b)
            };
        }
        u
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

/// Adaptive Gauss–Legendre quadrature of `f` over `[a, b]` to absolute tolerance `tol`.
///
/// Each interval is integrated with the 5-point rule and split in two until the halves agree;
/// the recursion stops at depth 40.
/// ```
/// use bevy_walkthrough::texturing::bspline::integrate;
/// let v = integrate(|x| x.sin(), 0.0, std::f64::consts::PI, 1e-12);
/// assert!((v - 2.0).abs() < 1e-10);
/// ```
pub fn integrate(f: impl Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> f64 {
    let whole = gauss5(&f, a, b);
    refine(&f, a, b, whole, tol, 40)
}

fn refine(f: &impl Fn(f64) -> f64, a: f64, b: f64, whole: f64, tol: f64, depth: u32) -> f64 {
    let m = 0.5 * (a + b);
    let (left, right) = (gauss5(f, a, m), gauss5(f, m, b));
    if depth == 0 || (left + right - whole).abs() <= tol {
        return left + right;
    }
    refine(f, a, m, left, 0.5 * tol, depth - 1) + refine(f, m, b, right, 0.5 * tol, depth - 1)
}

fn gauss5(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    const X: [f64; 3] = [0.0, 0.538_469_310_105_683_1, 0.906_179_845_938_664];
    const W: [f64; 3] = [
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
    ];
    let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
    let mut sum = W[0] * f(c);
    for k in 1..3 {
        sum += W[k] * (f(c - h * X[k]) + f(c + h * X[k]));
    }
    sum * h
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

/// Knot vector of `n` control points: `n + 4` knots, domain `[knots[3], knots[n]] = [0, n - 3]`.
fn build_knots(n: usize, end: EndCondition) -> Vec<f32> {
    let pieces = (n - 3) as f32;
    (0..n + 4)
        .map(|k| {
            let t = k as f32 - 3.0;
            match end {
                EndCondition::Clamped => t.clamp(0.0, pieces),
                EndCondition::Open | EndCondition::Closed => t,
            }
        })
        .collect()
}

/// Values, first and second derivatives of the four non-zero basis functions of knot span `i`
/// (`knots[i] <= u < knots[i + 1]`), after Piegl & Tiller's algorithm A2.3 for degree 3.
fn basis_derivatives(knots: &[f32], i: usize, u: f32) -> [[f32; 4]; 3] {
    let u = f64::from(u);
    let k = |j: usize| f64::from(knots[j]);
    let mut ndu = [[0.0f64; 4]; 4];
    let (mut left, mut right) = ([0.0f64; 4], [0.0f64; 4]);
    ndu[0][0] = 1.0;
    for j in 1..=3 {
        left[j] = u - k(i + 1 - j);
        right[j] = k(i + j) - u;
        let mut saved = 0.0;
        for r in 0..j {
            ndu[j][r] = right[r + 1] + left[j - r];
            let temp = ndu[r][j - 1] / ndu[j][r];
            ndu[r][j] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[j][j] = saved;
    }
    let mut ders = [[0.0f64; 4]; 3];
    for j in 0..4 {
        ders[0][j] = ndu[j][3];
    }
    for r in 0..4 {
        let mut a = [[0.0f64; 4]; 2];
        let (mut s1, mut s2) = (0usize, 1usize);
        a[0][0] = 1.0;
        for kk in 1..=2usize {
            let mut d = 0.0;
            let rk = r as isize - kk as isize;
            let pk = 3 - kk;
            if r >= kk {
                a[s2][0] = a[s1][0] / ndu[pk + 1][rk as usize];
                d = a[s2][0] * ndu[rk as usize][pk];
            }
            let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
            let j2 = if (r as isize - 1) <= pk as isize {
                kk - 1
            } else {
                3 - r
            };
            for j in j1..=j2 {
                let idx = (rk + j as isize) as usize;
                a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][idx];
                d += a[s2][j] * ndu[idx][pk];
            }
            if r <= pk {
                a[s2][kk] = -a[s1][kk - 1] / ndu[pk + 1][r];
                d += a[s2][kk] * ndu[r][pk];
            }
            ders[kk][r] = d;
            core::mem::swap(&mut s1, &mut s2);
        }
    }
    let scale = [1.0, 3.0, 6.0];
    let mut out = [[0.0f32; 4]; 3];
    for (kk, row) in ders.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            out[kk][j] = (v * scale[kk]) as f32;
        }
    }
    out
}

fn chord<P: SplinePoint>(a: P, b: P) -> f32 {
    let d = b - a;
    d.dot_with(d).sqrt()
}

fn unit_scaled<P: SplinePoint>(v: P, len: f32) -> P {
    let n = v.dot_with(v).sqrt();
    if n > 0.0 { v.scaled(len / n) } else { v }
}

/// Control points `P_0..P_m` of the natural interpolating spline: `P_0 = D_0`, `P_m = D_m`,
/// `P_{i-1} + 4 P_i + P_{i+1} = 6 D_i` inside.
fn natural_controls<P: SplinePoint>(d: &[P]) -> Vec<P> {
    let m = d.len() - 1;
    let mut out = d.to_vec();
    if m < 2 {
        return out;
    }
    let mut rhs: Vec<P> = (1..m).map(|i| d[i].scaled(6.0)).collect();
    rhs[0] = rhs[0] - d[0];
    rhs[m - 2] = rhs[m - 2] - d[m];
    let n = rhs.len();
    let solved = solve_tridiagonal(&vec![1.0; n], &vec![4.0; n], &vec![1.0; n], rhs);
    out[1..m].copy_from_slice(&solved);
    out
}

/// Control points `P_0..P_m` of the interpolating spline with end derivatives `t0`, `t1`.
fn tangent_controls<P: SplinePoint>(d: &[P], t0: P, t1: P) -> Vec<P> {
    let m = d.len() - 1;
    let n = m + 1;
    let (mut sub, mut diag, mut sup) = (vec![1.0; n], vec![4.0; n], vec![1.0; n]);
    let mut rhs: Vec<P> = d.iter().map(|p| p.scaled(6.0)).collect();
    sup[0] = 2.0;
    rhs[0] = rhs[0] + t0.scaled(2.0);
    sub[m] = 2.0;
    rhs[m] = rhs[m] - t1.scaled(2.0);
    diag[0] = 4.0;
    diag[m] = 4.0;
    solve_tridiagonal(&sub, &diag, &sup, rhs)
}

/// Thomas algorithm; the systems here are diagonally dominant, so no pivoting is needed.
fn solve_tridiagonal<P: SplinePoint>(
    sub: &[f32],
    diag: &[f32],
    sup: &[f32],
    mut rhs: Vec<P>,
) -> Vec<P> {
    let n = rhs.len();
    let mut c = vec![0.0f32; n];
    let mut b = diag[0];
    c[0] = sup[0] / b;
    rhs[0] = rhs[0].scaled(1.0 / b);
    for i in 1..n {
        b = diag[i] - sub[i] * c[i - 1];
        c[i] = sup[i] / b;
        rhs[i] = (rhs[i] - rhs[i - 1].scaled(sub[i])).scaled(1.0 / b);
    }
    for i in (0..n - 1).rev() {
        rhs[i] = rhs[i] - rhs[i + 1].scaled(c[i]);
    }
    rhs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wavy(end: EndCondition) -> BSpline<Vec2> {
        let pts = (0..9)
            .map(|i| {
                let x = i as f32 * 0.7;
                Vec2::new(x, (x * 1.3).sin() * 2.0 + 0.1 * x * x)
            })
            .collect();
        BSpline::new(pts, end).unwrap()
    }

    #[test]
    fn basis_is_a_partition_of_unity_for_every_end_condition() {
        for end in [
            EndCondition::Open,
            EndCondition::Clamped,
            EndCondition::Closed,
        ] {
            let s = wavy(end);
            for k in 0..=200 {
                let u = k as f32 / 200.0 * s.pieces() as f32;
                let (span, u) = s.locate(u);
                let [n, d, dd] = basis_derivatives(&s.knots, span, u);
                assert!((n.iter().sum::<f32>() - 1.0).abs() < 1e-5, "{end:?} u={u}");
                assert!(n.iter().all(|v| *v >= -1e-6));
                assert!(d.iter().sum::<f32>().abs() < 1e-4);
                assert!(dd.iter().sum::<f32>().abs() < 1e-3);
            }
        }
    }

    #[test]
    fn open_knots_reduce_to_the_uniform_basis_of_eq_2() {
        let s = wavy(EndCondition::Open);
        for k in 0..=20 {
            let t = k as f32 / 20.0;
            let (span, u) = s.locate(2.0 + t.min(0.9999));
            let n = basis_derivatives(&s.knots, span, u)[0];
            let e = uniform_basis(t.min(0.9999));
            for j in 0..4 {
                assert!((n[j] - e[j]).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for end in [
            EndCondition::Open,
            EndCondition::Clamped,
            EndCondition::Closed,
        ] {
            let s = wavy(end);
            let h = 1e-3;
            for k in 1..40 {
                // Stay off the knots, where the second derivative jumps.
                let u = k as f32 / 40.0 * s.pieces() as f32 + 0.013;
                if u + h > s.pieces() as f32 || (u - u.round()).abs() < 2.0 * h {
                    continue;
                }
                let [_, d, dd] = s.derivatives(u);
                let fd = (s.position(u + h) - s.position(u - h)) / (2.0 * h);
                let fdd = (s.derivative(u + h) - s.derivative(u - h)) / (2.0 * h);
                assert!(
                    (d - fd).length() <= 2e-3 * (1.0 + d.length()),
                    "{end:?} {u} {d} {fd}"
                );
                assert!(
                    (dd - fdd).length() <= 2e-2 * (1.0 + dd.length()),
                    "{end:?} {u} {dd} {fdd}"
                );
            }
        }
    }

    #[test]
    fn clamped_ends_hit_the_end_control_points_and_closed_curves_close() {
        let c = wavy(EndCondition::Clamped);
        let pts = c.control_points();
        assert!(c.position(0.0).distance(pts[0]) < 1e-5);
        assert!(c.position(c.pieces() as f32).distance(pts[pts.len() - 1]) < 1e-4);
        let tangent = c.derivative(0.0).normalize();
        assert!(tangent.distance((pts[1] - pts[0]).normalize()) < 1e-5);
        let z = wavy(EndCondition::Closed);
        let [p0, d0, dd0] = z.derivatives(0.0);
        let [p1, d1, dd1] = z.derivatives(z.pieces() as f32);
        assert!(p0.distance(p1) < 1e-4 && d0.distance(d1) < 1e-3 && dd0.distance(dd1) < 1e-2);
    }

    #[test]
    fn arc_length_matches_a_fine_polyline_and_inverts() {
        let s = wavy(EndCondition::Clamped);
        let n = 20_000;
        let poly: f32 = (0..n)
            .map(|k| {
                let a = k as f32 / n as f32 * s.pieces() as f32;
                let b = (k + 1) as f32 / n as f32 * s.pieces() as f32;
                s.position(a).distance(s.position(b))
            })
            .sum();
        let len = s.arc_length();
        assert!((len - poly).abs() < 1e-3 * len, "{len} vs {poly}");
        for frac in [0.1, 0.37, 0.5, 0.93] {
            let u = s.parameter_at_length(frac * len);
            assert!((s.arc_length_between(0.0, u) - frac * len).abs() < 1e-4 * len);
        }
    }

    #[test]
    fn curvature_of_a_3d_helix_like_curve_is_positive_and_of_a_line_zero() {
        let line: Vec<Vec3> = (0..5).map(|i| Vec3::splat(i as f32)).collect();
        let l = BSpline::new(line, EndCondition::Open).unwrap();
        assert!(l.curvature(0.7) < 1e-4);
        let helix: Vec<Vec3> = (0..24)
            .map(|i| {
                let a = i as f32 * 0.5;
                Vec3::new(a.cos(), a.sin(), 0.1 * a)
            })
            .collect();
        let h = BSpline::new(helix, EndCondition::Open).unwrap();
        // The control polygon of a helix with 0.5 rad steps yields a curve of radius ~0.92.
        let k = h.curvature(10.0);
        assert!(k > 0.9 && k < 1.2, "{k}");
    }

    #[test]
    fn interpolation_passes_through_the_data_with_both_end_conditions() {
        let data: Vec<Vec2> = (0..7)
            .map(|i| {
                let a = i as f32 / 6.0 * std::f32::consts::PI - std::f32::consts::FRAC_PI_2;
                Vec2::new(a.cos(), a.sin())
            })
            .collect();
        let natural = BSpline::interpolate(&data, None).unwrap();
        let tangent = BSpline::interpolate(&data, Some((Vec2::X, -Vec2::X))).unwrap();
        for s in [&natural, &tangent] {
            for (i, d) in data.iter().enumerate() {
                assert!(s.position(i as f32).distance(*d) < 1e-5);
            }
        }
        assert!(natural.second_derivative(0.0).length() < 1e-4);
        assert!(tangent.derivative(0.0).normalize().distance(Vec2::X) < 1e-5);
        // With the right end tangents, the spline hugs the circle between the data points.
        let worst = (0..=600)
            .map(|k| (tangent.position(k as f32 / 100.0).length() - 1.0).abs())
            .fold(0.0f32, f32::max);
        assert!(worst < 2e-3, "{worst}");
    }

    #[test]
    fn bad_input_gives_clear_errors() {
        let same = vec![Vec2::ONE; 5];
        let e = BSpline::new(same.clone(), EndCondition::Clamped).unwrap_err();
        assert_eq!(e, BSplineError::ZeroLength { count: 5 });
        assert!(e.to_string().contains("zero-length contour"));
        assert!(matches!(
            BSpline::interpolate(&same, None),
            Err(BSplineError::ZeroLength { .. })
        ));
        let few = vec![Vec2::ZERO, Vec2::X, Vec2::Y];
        assert!(matches!(
            BSpline::new(few, EndCondition::Open),
            Err(BSplineError::TooFewPoints {
                needed: 4,
                got: 3,
                ..
            })
        ));
        let nan = vec![Vec2::ZERO, Vec2::X, Vec2::new(f32::NAN, 0.0), Vec2::Y];
        assert_eq!(
            BSpline::new(nan, EndCondition::Open),
            Err(BSplineError::NonFinite { index: 2 })
        );
        assert!(BSpline::interpolate(&[Vec2::X], None).is_err());
        // Evaluation never panics, even off the domain or at NaN.
        let s = wavy(EndCondition::Open);
        for u in [-5.0, f32::NAN, 1e9, f32::INFINITY] {
            assert!(s.position(u).is_finite());
        }
    }
}
