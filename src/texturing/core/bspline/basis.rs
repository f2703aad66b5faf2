//! The cubic B-spline basis: the uniform functions of eq. 2, knot vectors, and the Cox–de Boor
//! recurrence with derivatives.

use super::EndCondition;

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

/// Knot vector of `n` control points: `n + 4` knots, domain `[knots[3], knots[n]] = [0, n - 3]`.
pub(super) fn build_knots(n: usize, end: EndCondition) -> Vec<f32> {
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
pub(super) fn basis_derivatives(knots: &[f32], i: usize, u: f32) -> [[f32; 4]; 3] {
    let ndu = basis_triangle(knots, i, f64::from(u));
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

/// The table `ndu` of A2.3 for span `i`: the basis functions of degrees 0 to 3 on and above
/// the diagonal, the knot differences that divide them below it.
fn basis_triangle(knots: &[f32], i: usize, u: f64) -> [[f64; 4]; 4] {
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
    ndu
}
