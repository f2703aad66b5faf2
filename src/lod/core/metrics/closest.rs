//! The closest point on a triangle (or a segment given as one), shared with the simplifier.

use glam::Vec3;

/// Closest point to `p` on the triangle `t` (Ericson, Real-Time Collision Detection 5.1.5);
/// degenerate triangles fall back to their edges. The one point-to-triangle routine of the
/// crate: the simplifier's footprint searches use it too ([`point_triangle_distance2`]).
///
/// ```
/// use bevy_walkthrough::lod::metrics::closest_on_triangle;
/// use glam::Vec3;
/// let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
/// assert_eq!(closest_on_triangle(Vec3::new(2.0, -1.0, 0.0), &t), Vec3::X);
/// // A segment given as a triangle with a repeated corner:
/// let s = [Vec3::ZERO, Vec3::X, Vec3::X];
/// assert_eq!(closest_on_triangle(Vec3::new(0.5, 1.0, 0.0), &s), Vec3::new(0.5, 0.0, 0.0));
/// ```
#[inline]
pub fn closest_on_triangle(p: Vec3, t: &[Vec3; 3]) -> Vec3 {
    let [a, b, c] = *t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    // The sum is |ab × ac|²: a (nearly) degenerate triangle has no inside to project onto.
    let sum = va + vb + vc;
    if sum <= 1e-12 * (ab.length_squared() * ac.length_squared()).max(f32::MIN_POSITIVE) {
        return [(a, b), (b, c), (c, a)]
            .into_iter()
            .map(|(s, e)| closest_on_segment(p, s, e))
            .min_by(|x, y| p.distance_squared(*x).total_cmp(&p.distance_squared(*y)))
            .unwrap_or(a);
    }
    a + ab * (vb / sum) + ac * (vc / sum)
}

/// Squared distance from `p` to the triangle `t` (see [`closest_on_triangle`]).
///
/// ```
/// use bevy_walkthrough::lod::metrics::point_triangle_distance2;
/// use glam::Vec3;
/// let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
/// assert!((point_triangle_distance2(Vec3::new(0.2, 0.2, 3.0), &t) - 9.0).abs() < 1e-5);
/// assert!((point_triangle_distance2(Vec3::new(-1.0, -1.0, 0.0), &t) - 2.0).abs() < 1e-6);
/// ```
#[inline]
pub fn point_triangle_distance2(p: Vec3, t: &[Vec3; 3]) -> f32 {
    p.distance_squared(closest_on_triangle(p, t))
}

fn closest_on_segment(p: Vec3, a: Vec3, b: Vec3) -> Vec3 {
    let d = b - a;
    let l2 = d.length_squared();
    if l2 <= 0.0 {
        return a;
    }
    a + d * ((p - a).dot(d) / l2).clamp(0.0, 1.0)
}
