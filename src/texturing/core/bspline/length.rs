//! Arc length: the speed `|r'|` integrated per knot span by adaptive Gauss–Legendre
//! quadrature, and its inverse.

use super::{BSpline, SplinePoint};

impl<P: SplinePoint> BSpline<P> {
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
