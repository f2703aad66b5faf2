//! Interpolation: control points solved for so that the curve passes through given points.

use super::{BSpline, BSplineError, EndCondition, SplinePoint, check_points};

impl<P: SplinePoint> BSpline<P> {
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
