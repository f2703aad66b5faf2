//! Discrete Gaussian curvature and the curvature weight of the vertex quadrics
//! (paper III.F, step 2, eqs. 11 and 12).
//!
//! Stages:
//! 1. **Angle deficit** ([`angle_deficits`]): at each vertex, `2π − Σθ` over the corner angles
//!    of its triangles (`π − Σθ` on a border, the discrete geodesic curvature). By the discrete
//!    Gauss–Bonnet theorem the deficits of a closed mesh sum to `2πχ` (`4π` for a sphere).
//! 2. **Local area** ([`local_areas`]): `S_Σ(h)`, one third of the area of the triangles
//!    around each vertex (the barycentric cell), so that cells tile the surface.
//! 3. **Curvature** `K_h = (2π − Σθ) / S_Σ(h)`, eq. 12 read with the parenthesis where the
//!    theory puts it (the paper's layout divides only the angle sum).
//! 4. **Weight** ([`curvature_weights`]). Eq. 11 scales the quadric by the product of the
//!    vertex's curvature `K_H` and that of its edge neighbourhood `K(L_h)`, which has units of
//!    1/length⁴ and changes when the model is scaled. We use a dimensionless form:
//!    `k_h = |K_h| / mean_v |K_v|` (so a uniformly curved sphere gets `k = 1` everywhere, at any
//!    scale or resolution), `k_L` = the mean of `k` over the triangle neighbours, and
//!    `w_h = 1 + s · min(√(k_h · k_L), 64)`, the geometric mean keeping the product's meaning
//!    (both the vertex and its neighbourhood must be curved) in the units of one curvature.
//!    `s` is `SimplifyOptions::curvature_strength`; `s = 0` gives plain QEM. The paper's
//!    `1/(sin α sin β sin γ)` factor is left out: it grows on sliver triangles, which would keep
//!    exactly the triangles a simplifier should remove, and it carries no curvature.
//!
//! A degenerate vertex (zero area) gets `K = 0`. Vertices used by no triangle get weight 1.

use std::f64::consts::PI;

use glam::DVec3;

/// Per-vertex sums of one pass over the triangles: corner angles and a third of the area of
/// each vertex's triangles. [`CurvatureSums::add`] takes the triangle's doubled area, which
/// the caller usually has already (it is the length of the face normal a quadric needs too),
/// and the angles reuse it: every corner's `|e₁ × e₂|` is that same doubled area.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CurvatureSums {
    /// Sum of the corner angles at each vertex.
    pub angles: Vec<f64>,
    /// One third of the area of the triangles around each vertex (`S_Σ(h) / 3`).
    pub areas: Vec<f64>,
    /// Whether a triangle uses the vertex.
    pub used: Vec<bool>,
}

impl CurvatureSums {
    /// Empty sums for `n` vertices.
    pub fn new(n: usize) -> Self {
        Self {
            angles: vec![0.0; n],
            areas: vec![0.0; n],
            used: vec![false; n],
        }
    }

    /// Sums over all of `tris`.
    pub fn of(positions: &[DVec3], tris: &[[u32; 3]]) -> Self {
        let mut s = Self::new(positions.len());
        for t in tris {
            let p = t.map(|i| positions[i as usize]);
            let double_area = (p[1] - p[0]).cross(p[2] - p[0]).length();
            s.add(*t, p, double_area);
        }
        s
    }

    /// Adds triangle `t` with corners `p` and doubled area `double_area`.
    #[inline]
    pub fn add(&mut self, t: [u32; 3], p: [DVec3; 3], double_area: f64) {
        let angles = triangle_angles(p, double_area);
        for (c, &v) in t.iter().enumerate() {
            let v = v as usize;
            self.angles[v] += angles[c];
            self.areas[v] += double_area / 6.0;
            self.used[v] = true;
        }
    }

    /// Angle deficits: `2π − Σθ`, or `π − Σθ` where `boundary[v]`; 0 for unused vertices.
    pub fn deficits(&self, boundary: &[bool]) -> Vec<f64> {
        self.angles
            .iter()
            .zip(&self.used)
            .zip(boundary)
            .map(|((s, u), b)| match (u, b) {
                (false, _) => 0.0,
                (true, false) => 2.0 * PI - s,
                (true, true) => PI - s,
            })
            .collect()
    }
}

/// Angle deficit at each vertex: `2π − Σθ`, or `π − Σθ` where `boundary[v]`.
///
/// Vertices no triangle uses get 0.
///
/// ```
/// use bevy_walkthrough::lod::qem::curvature::angle_deficits;
/// use glam::DVec3;
/// // A tetrahedron: each corner has three 60° angles, deficit π; the total is 4π.
/// let p = [
///     DVec3::new(1.0, 1.0, 1.0), DVec3::new(1.0, -1.0, -1.0),
///     DVec3::new(-1.0, 1.0, -1.0), DVec3::new(-1.0, -1.0, 1.0),
/// ];
/// let t = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]];
/// let d = angle_deficits(&p, &t, &[false; 4]);
/// assert!((d.iter().sum::<f64>() - 4.0 * std::f64::consts::PI).abs() < 1e-6);
/// ```
pub fn angle_deficits(positions: &[DVec3], tris: &[[u32; 3]], boundary: &[bool]) -> Vec<f64> {
    CurvatureSums::of(positions, tris).deficits(boundary)
}

/// The three corner angles of a triangle with doubled area `double_area`: corner `i` is
/// `atan2(2A, e₁·e₂)`. Two come from [`half_turn_atan2`]; the third is what is left of π (the
/// angles of a plane triangle add up to π), unless the triangle is degenerate, where each is
/// measured on its own (0 or π).
fn triangle_angles(p: [DVec3; 3], double_area: f64) -> [f64; 3] {
    let (e01, e02, e12) = (p[1] - p[0], p[2] - p[0], p[2] - p[1]);
    let a0 = half_turn_atan2(double_area, e01.dot(e02));
    let a1 = half_turn_atan2(double_area, -e01.dot(e12));
    if double_area <= 0.0 {
        return [a0, a1, half_turn_atan2(0.0, e02.dot(e12))];
    }
    [a0, a1, (PI - a0 - a1).max(0.0)]
}

/// The angle between `a` and `b` in radians (0 if either is zero).
#[cfg(test)]
fn corner_angle(a: DVec3, b: DVec3) -> f64 {
    let cross = a.cross(b).length();
    let dot = a.dot(b);
    if cross == 0.0 && dot == 0.0 {
        0.0
    } else {
        half_turn_atan2(cross, dot)
    }
}

/// `atan2(y, x)` for `y ≥ 0` (a result in `[0, π]`), to within 5·10⁻⁸: the ratio of the
/// smaller to the larger magnitude is in `[0, 1]`, where the minimax polynomial of Abramowitz
/// and Stegun (4.4.49) applies; the exact cases a regular grid produces (ratios 0 and 1) come
/// out exact. Several times cheaper than the library's `atan2`, which this module would
/// otherwise call for every corner of the mesh.
fn half_turn_atan2(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
    let ax = x.abs();
    let (small, large) = if y > ax { (ax, y) } else { (y, ax) };
    if large == 0.0 {
        return 0.0;
    }
    let t = small / large;
    let a = if t == 1.0 { FRAC_PI_4 } else { atan_unit(t) };
    let a = if y > ax { FRAC_PI_2 - a } else { a };
    if x < 0.0 { PI - a } else { a }
}

/// `atan t` for `0 ≤ t ≤ 1`, Abramowitz and Stegun 4.4.49 (error below 2·10⁻⁸), evaluated by
/// Estrin's scheme.
fn atan_unit(t: f64) -> f64 {
    const C: [f64; 8] = [
        0.999_999_332_9,
        -0.333_298_560_5,
        0.199_465_359_9,
        -0.139_085_335_1,
        0.096_420_044_1,
        -0.055_909_886_1,
        0.021_861_228_8,
        -0.004_054_058_0,
    ];
    let u = t * t;
    let u2 = u * u;
    let u4 = u2 * u2;
    let low = (C[0] + C[1] * u) + u2 * (C[2] + C[3] * u);
    let high = (C[4] + C[5] * u) + u2 * (C[6] + C[7] * u);
    t * (low + u4 * high)
}

/// One third of the area of the triangles around each vertex, `S_Σ(h) / 3`.
///
/// ```
/// use bevy_walkthrough::lod::qem::curvature::local_areas;
/// use glam::DVec3;
/// let a = local_areas(&[DVec3::ZERO, DVec3::X, DVec3::Y], &[[0, 1, 2]]);
/// assert!(a.iter().all(|x| (x - 0.5 / 3.0).abs() < 1e-12));
/// ```
pub fn local_areas(positions: &[DVec3], tris: &[[u32; 3]]) -> Vec<f64> {
    CurvatureSums::of(positions, tris).areas
}

/// Discrete Gaussian curvature `K = deficit / area` (eq. 12); 0 where the area is 0.
///
/// ```
/// use bevy_walkthrough::lod::qem::curvature::gaussian_curvature;
/// assert_eq!(gaussian_curvature(&[1.0, 2.0], &[0.5, 0.0]), vec![2.0, 0.0]);
/// ```
pub fn gaussian_curvature(deficits: &[f64], areas: &[f64]) -> Vec<f64> {
    deficits
        .iter()
        .zip(areas)
        .map(|(d, a)| if *a > 0.0 { d / a } else { 0.0 })
        .collect()
}

/// Upper bound of the dimensionless curvature term, so that one needle vertex cannot freeze
/// its neighbourhood.
pub const MAX_CURVATURE_TERM: f64 = 64.0;

/// Per-vertex quadric weights `w_h = 1 + s · min(√(k_h k_L), 64)` (see the module docs).
///
/// The result does not change when all positions are scaled by the same factor.
///
/// ```
/// use bevy_walkthrough::lod::qem::curvature::curvature_weights;
/// use glam::DVec3;
/// let p = [
///     DVec3::new(1.0, 1.0, 1.0), DVec3::new(1.0, -1.0, -1.0),
///     DVec3::new(-1.0, 1.0, -1.0), DVec3::new(-1.0, -1.0, 1.0),
/// ];
/// let t = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]];
/// // A regular tetrahedron is uniformly curved: every weight is 1 + s.
/// let w = curvature_weights(&p, &t, &[false; 4], 0.5);
/// assert!(w.iter().all(|x| (x - 1.5).abs() < 1e-6));
/// assert!(curvature_weights(&p, &t, &[false; 4], 0.0).iter().all(|x| *x == 1.0));
/// ```
pub fn curvature_weights(
    positions: &[DVec3],
    tris: &[[u32; 3]],
    boundary: &[bool],
    strength: f64,
) -> Vec<f64> {
    weights_from_sums(
        &CurvatureSums::of(positions, tris),
        tris,
        boundary,
        strength,
    )
}

/// [`curvature_weights`] from sums gathered by the caller.
pub fn weights_from_sums(
    sums: &CurvatureSums,
    tris: &[[u32; 3]],
    boundary: &[bool],
    strength: f64,
) -> Vec<f64> {
    if strength <= 0.0 || !strength.is_finite() {
        return vec![1.0; sums.areas.len()];
    }
    let k = relative_curvature(sums, boundary);
    let k_ring = ring_mean(&k, tris);
    k.iter()
        .zip(&k_ring)
        .map(|(kh, kl)| 1.0 + strength * (kh * kl).sqrt().min(MAX_CURVATURE_TERM))
        .collect()
}

/// `|K_v| / mean |K|` over the vertices that triangles use (all zeros on a flat mesh).
fn relative_curvature(sums: &CurvatureSums, boundary: &[bool]) -> Vec<f64> {
    let deficits = sums.deficits(boundary);
    let areas = &sums.areas;
    let mut k: Vec<f64> = gaussian_curvature(&deficits, areas)
        .into_iter()
        .map(f64::abs)
        .collect();
    let (sum, n) = k
        .iter()
        .zip(areas)
        .filter(|(_, a)| **a > 0.0)
        .fold((0.0, 0usize), |(s, n), (k, _)| (s + k, n + 1));
    let mean = if n > 0 { sum / n as f64 } else { 0.0 };
    if mean > 0.0 && mean.is_finite() {
        k.iter_mut().for_each(|x| *x /= mean);
    } else {
        k.iter_mut().for_each(|x| *x = 0.0);
    }
    k
}

/// For each vertex, the mean of `k` over the other corners of its triangles (`K(L_h)`).
fn ring_mean(k: &[f64], tris: &[[u32; 3]]) -> Vec<f64> {
    let mut sum = vec![0.0f64; k.len()];
    let mut count = vec![0u32; k.len()];
    for t in tris {
        for c in 0..3 {
            let v = t[c] as usize;
            sum[v] += k[t[(c + 1) % 3] as usize] + k[t[(c + 2) % 3] as usize];
            count[v] += 2;
        }
    }
    sum.iter()
        .zip(&count)
        .map(|(s, c)| if *c > 0 { s / f64::from(*c) } else { 0.0 })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An `n × n` grid in the plane z = 0, optionally bent by `height(x, y)`.
    fn grid(n: u32, height: impl Fn(f64, f64) -> f64) -> (Vec<DVec3>, Vec<[u32; 3]>, Vec<bool>) {
        let mut p = Vec::new();
        let mut border = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let (x, y) = (f64::from(i), f64::from(j));
                p.push(DVec3::new(x, y, height(x, y)));
                border.push(i == 0 || j == 0 || i == n - 1 || j == n - 1);
            }
        }
        let mut t = Vec::new();
        for j in 0..n - 1 {
            for i in 0..n - 1 {
                let a = j * n + i;
                t.push([a, a + 1, a + n + 1]);
                t.push([a, a + n + 1, a + n]);
            }
        }
        (p, t, border)
    }

    #[test]
    fn flat_grid_has_zero_deficit_inside_and_total_two_pi_with_borders() {
        let (p, t, b) = grid(6, |_, _| 0.0);
        let d = angle_deficits(&p, &t, &b);
        for (i, x) in d.iter().enumerate() {
            if !b[i] {
                assert!(x.abs() < 1e-12, "interior vertex {i} deficit {x}");
            }
        }
        // Gauss–Bonnet for a disc: sum of interior + geodesic (border) terms = 2π χ = 2π.
        assert!((d.iter().sum::<f64>() - 2.0 * PI).abs() < 1e-9);
        let w = curvature_weights(&p, &t, &b, 1.0);
        assert!(w.iter().enumerate().all(|(i, x)| b[i] || *x == 1.0));
    }

    #[test]
    fn a_bump_gets_more_weight_than_the_flat_surroundings() {
        let (p, t, b) = grid(9, |x, y| {
            let r2 = (x - 4.0).powi(2) + (y - 4.0).powi(2);
            2.0 * (-r2).exp()
        });
        let no_border = vec![false; p.len()];
        let w = curvature_weights(&p, &t, &no_border, 1.0);
        let centre = 4 * 9 + 4;
        let far = 9 + 1;
        assert!(
            w[far] < 1.01,
            "far from the bump the grid is flat: {}",
            w[far]
        );
        assert!(w[centre] > w[far] + 0.1, "{} vs {}", w[centre], w[far]);
        assert!(b[0] && !b[centre]);
    }

    #[test]
    fn weights_do_not_change_with_scale() {
        let (p, t, b) = grid(7, |x, y| (x * 0.7).sin() * (y * 0.5).cos());
        let w1 = curvature_weights(&p, &t, &b, 2.0);
        let scaled: Vec<DVec3> = p.iter().map(|v| *v * 37.5).collect();
        let w2 = curvature_weights(&scaled, &t, &b, 2.0);
        for (a, c) in w1.iter().zip(&w2) {
            assert!((a - c).abs() < 1e-9 * a.abs().max(1.0), "{a} vs {c}");
        }
    }

    #[test]
    fn fast_atan2_matches_the_library() {
        let mut worst = 0.0f64;
        for i in 0..2000 {
            for j in 0..40 {
                let phi = PI * f64::from(i) / 1999.0;
                let r = 10f64.powi(j - 20);
                let (y, x) = (r * phi.sin().abs(), r * phi.cos());
                worst = worst.max((half_turn_atan2(y, x) - y.atan2(x)).abs());
            }
        }
        assert!(worst < 5e-8, "{worst}");
        assert_eq!(half_turn_atan2(0.0, 0.0), 0.0);
        assert_eq!(half_turn_atan2(0.0, -1.0), PI);
    }

    #[test]
    fn triangle_angles_match_three_measurements() {
        let p = [
            DVec3::new(0.1, 0.2, 0.3),
            DVec3::new(2.0, -0.5, 0.7),
            DVec3::new(0.4, 1.9, -1.2),
        ];
        let a = triangle_angles(p, (p[1] - p[0]).cross(p[2] - p[0]).length());
        for c in 0..3 {
            let (u, v) = (p[(c + 1) % 3] - p[c], p[(c + 2) % 3] - p[c]);
            assert!((a[c] - corner_angle(u, v)).abs() < 1e-7, "corner {c}");
        }
        let flat = triangle_angles([DVec3::ZERO, DVec3::X, DVec3::X * 2.0], 0.0);
        assert_eq!(flat, [0.0, PI, 0.0]);
    }

    #[test]
    fn degenerate_triangles_do_not_produce_nan() {
        let p = vec![DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, DVec3::X];
        let t = vec![[0, 1, 2], [0, 1, 3]];
        let w = curvature_weights(&p, &t, &[false; 4], 1.0);
        assert!(w.iter().all(|x| x.is_finite()));
    }
}
