//! Garland–Heckbert error quadrics (paper III.F, step 2: the matrix `Q(h)` of eq. 11).
//!
//! A quadric stores the sum of weighted squared distances to a set of planes,
//! `E(p) = pᵀAp + 2b·p + c`, as the 10 numbers of the symmetric 3×3 matrix `A`, the vector `b`
//! and the constant `c`, plus the total `weight` of what was summed (triangle area, so that the
//! mean squared distance `E(p) / weight` is a length²). Stages of use:
//! 1. **Build**: [`Quadric::from_triangle`] (the face plane, weighted by area),
//!    [`Quadric::from_boundary_edge`] (a plane through a border edge, perpendicular to its face,
//!    so that borders keep their shape) and [`Quadric::from_point`] (a tiny regulariser that
//!    keeps flat regions solvable).
//! 2. **Merge**: quadrics add; a collapsed vertex carries the sum of both endpoints.
//! 3. **Place**: [`Quadric::optimal`] solves `A p = -b` (3×3, in `f64`) and reports `None` when
//!    the system is ill-conditioned, so the caller can fall back to endpoints or the midpoint.
//!
//! Quadrics are built and summed in `f64` ([`Quadric`]). The collapse loop keeps each point's
//! quadric in single precision *around the point itself* ([`LocalQuadric`]): in that frame the
//! terms are as small as the distances they measure, so `f32` loses nothing where a global
//! `f32` quadric would cancel its large terms down to noise, and a point's hot data fits in one
//! cache line.

use glam::{DVec3, Vec3};

/// A symmetric error quadric `E(p) = pᵀAp + 2b·p + c` with the weight it was built from.
///
/// ```
/// use bevy_walkthrough::lod::qem::quadric::Quadric;
/// use glam::DVec3;
/// // The plane z = 0 with weight 1: the error is the squared height.
/// let q = Quadric::from_plane(DVec3::Z, 0.0, 1.0);
/// assert!((q.error(DVec3::new(3.0, -2.0, 0.5)) - 0.25).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Quadric {
    /// `A[0][0]`.
    pub a00: f64,
    /// `A[0][1]` (= `A[1][0]`).
    pub a01: f64,
    /// `A[0][2]` (= `A[2][0]`).
    pub a02: f64,
    /// `A[1][1]`.
    pub a11: f64,
    /// `A[1][2]` (= `A[2][1]`).
    pub a12: f64,
    /// `A[2][2]`.
    pub a22: f64,
    /// The linear term `b`.
    pub b: DVec3,
    /// The constant term `c`.
    pub c: f64,
    /// Total weight (area) of the planes summed in.
    pub weight: f64,
}

impl Quadric {
    /// The squared distance to the plane `n·p + d = 0` (with `n` of unit length), times `w`.
    ///
    /// ```
    /// use bevy_walkthrough::lod::qem::quadric::Quadric;
    /// use glam::DVec3;
    /// let q = Quadric::from_plane(DVec3::X, -1.0, 2.0); // the plane x = 1, weight 2
    /// assert!((q.error(DVec3::new(4.0, 0.0, 0.0)) - 18.0).abs() < 1e-12);
    /// ```
    pub fn from_plane(n: DVec3, d: f64, w: f64) -> Self {
        let wn = n * w;
        Self {
            a00: n.x * wn.x,
            a01: n.x * wn.y,
            a02: n.x * wn.z,
            a11: n.y * wn.y,
            a12: n.y * wn.z,
            a22: n.z * wn.z,
            b: wn * d,
            c: d * d * w,
            weight: w,
        }
    }

    /// The squared distance to the point `x`, times `w` (a regulariser).
    ///
    /// ```
    /// use bevy_walkthrough::lod::qem::quadric::Quadric;
    /// use glam::DVec3;
    /// let q = Quadric::from_point(DVec3::ONE, 1.0);
    /// assert!((q.error(DVec3::new(1.0, 1.0, 3.0)) - 4.0).abs() < 1e-12);
    /// ```
    pub fn from_point(x: DVec3, w: f64) -> Self {
        Self {
            a00: w,
            a01: 0.0,
            a02: 0.0,
            a11: w,
            a12: 0.0,
            a22: w,
            b: -x * w,
            c: x.length_squared() * w,
            weight: w,
        }
    }

    /// The plane of a triangle, weighted by its area; zero for a degenerate triangle.
    ///
    /// ```
    /// use bevy_walkthrough::lod::qem::quadric::Quadric;
    /// use glam::DVec3;
    /// let q = Quadric::from_triangle(DVec3::ZERO, DVec3::X, DVec3::Y);
    /// assert!((q.weight - 0.5).abs() < 1e-12);
    /// assert!((q.error(DVec3::new(0.2, 0.2, 1.0)) - 0.5).abs() < 1e-12);
    /// ```
    pub fn from_triangle(p0: DVec3, p1: DVec3, p2: DVec3) -> Self {
        let n = (p1 - p0).cross(p2 - p0);
        let len = n.length();
        if len <= 0.0 || !len.is_finite() {
            return Self::default();
        }
        let n = n / len;
        Self::from_plane(n, -n.dot(p0), len * 0.5)
    }

    /// A plane through the edge `p0 → p1` perpendicular to its face (normal `face_normal`),
    /// weighted by `w · |p1 − p0|`, so that it scales like a face quadric weighted by √area.
    /// Used on borders (and seams, creases) so that they keep their shape.
    ///
    /// ```
    /// use bevy_walkthrough::lod::qem::quadric::Quadric;
    /// use glam::DVec3;
    /// // Border edge along x in the plane z = 0: moving off the border (in y) costs.
    /// let q = Quadric::from_boundary_edge(DVec3::ZERO, DVec3::X * 2.0, DVec3::Z, 1.0);
    /// assert!(q.error(DVec3::new(0.5, 0.0, 0.0)) < 1e-12);
    /// assert!((q.error(DVec3::new(0.5, 0.1, 0.0)) - 0.02).abs() < 1e-12);
    /// ```
    pub fn from_boundary_edge(p0: DVec3, p1: DVec3, face_normal: DVec3, w: f64) -> Self {
        let e = p1 - p0;
        let m = e.cross(face_normal);
        let len = m.length();
        if len <= 0.0 || !len.is_finite() {
            return Self::default();
        }
        let m = m / len;
        Self::from_plane(m, -m.dot(p0), w * e.length())
    }

    /// The same quadric with every term (and the weight) multiplied by `s`.
    pub fn scaled(&self, s: f64) -> Self {
        Self {
            a00: self.a00 * s,
            a01: self.a01 * s,
            a02: self.a02 * s,
            a11: self.a11 * s,
            a12: self.a12 * s,
            a22: self.a22 * s,
            b: self.b * s,
            c: self.c * s,
            weight: self.weight * s,
        }
    }

    /// The weighted sum of squared distances at `p` (never negative).
    pub fn error(&self, p: DVec3) -> f64 {
        let ax = self.a00 * p.x + self.a01 * p.y + self.a02 * p.z;
        let ay = self.a01 * p.x + self.a11 * p.y + self.a12 * p.z;
        let az = self.a02 * p.x + self.a12 * p.y + self.a22 * p.z;
        let e = p.x * ax + p.y * ay + p.z * az + 2.0 * self.b.dot(p) + self.c;
        e.max(0.0)
    }

    /// The position minimising the error, or `None` when `A` is too close to singular
    /// (a pivot under `1e-9` of its trace), as on a flat patch or a straight crease without
    /// regularisation.
    ///
    /// ```
    /// use bevy_walkthrough::lod::qem::quadric::Quadric;
    /// use glam::DVec3;
    /// // Three orthogonal planes meet in one point.
    /// let q = Quadric::from_plane(DVec3::X, -1.0, 1.0)
    ///     + Quadric::from_plane(DVec3::Y, -2.0, 1.0)
    ///     + Quadric::from_plane(DVec3::Z, -3.0, 1.0);
    /// let p = q.optimal().unwrap();
    /// assert!((p - DVec3::new(1.0, 2.0, 3.0)).length() < 1e-9);
    /// // One plane alone leaves a whole plane of optima: no unique answer.
    /// assert!(Quadric::from_plane(DVec3::Z, 0.0, 1.0).optimal().is_none());
    /// ```
    pub fn optimal(&self) -> Option<DVec3> {
        let trace = self.a00 + self.a11 + self.a22;
        let eps = 1e-9 * trace;
        if trace.is_nan() || trace <= 0.0 {
            return None;
        }
        // LDLᵀ of the symmetric matrix, then forward/back substitution of A p = -b.
        let d0 = self.a00;
        if d0 <= eps {
            return None;
        }
        let l10 = self.a01 / d0;
        let l20 = self.a02 / d0;
        let d1 = self.a11 - self.a01 * l10;
        if d1 <= eps {
            return None;
        }
        let l21 = (self.a12 - self.a02 * l10) / d1;
        let d2 = self.a22 - self.a02 * l20 - l21 * l21 * d1;
        if d2 <= eps {
            return None;
        }
        let x = -self.b;
        let y0 = x.x;
        let y1 = x.y - l10 * y0;
        let y2 = x.z - l20 * y0 - l21 * y1;
        let pz = y2 / d2;
        let py = y1 / d1 - l21 * pz;
        let px = y0 / d0 - l10 * py - l20 * pz;
        let p = DVec3::new(px, py, pz);
        p.is_finite().then_some(p)
    }
}

/// A quadric in single precision around a centre `o`: `E(o + d) = dᵀAd + 2b·d + c`, plus its
/// weight. Only offsets from the centre are ever evaluated, so every term stays small.
///
/// ```
/// use bevy_walkthrough::lod::qem::quadric::{LocalQuadric, Quadric};
/// use glam::{DVec3, Vec3};
/// // The plane z = 1 around the point (5, 5, 1), which lies on it.
/// let q = LocalQuadric::around(&Quadric::from_plane(DVec3::Z, -1.0, 1.0), DVec3::new(5.0, 5.0, 1.0));
/// assert!(q.error(Vec3::ZERO) < 1e-9);
/// assert!((q.error(Vec3::new(0.3, -2.0, 0.5)) - 0.25).abs() < 1e-6);
/// // Moved to another centre, it is the same quadric.
/// let moved = q.shifted(Vec3::new(1.0, 0.0, 0.5));
/// assert!((moved.error(Vec3::ZERO) - 0.25).abs() < 1e-6);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LocalQuadric {
    /// `A` as `[a00, a11, a22, a01, a02, a12]`.
    pub a: [f32; 6],
    /// The linear term at the centre.
    pub b: [f32; 3],
    /// The error at the centre.
    pub c: f32,
    /// Total weight.
    pub w: f32,
}

impl LocalQuadric {
    /// `q` expressed around `centre` (computed in `f64`, then rounded).
    pub fn around(q: &Quadric, centre: DVec3) -> Self {
        let o = centre;
        let b = DVec3::new(
            q.a00 * o.x + q.a01 * o.y + q.a02 * o.z + q.b.x,
            q.a01 * o.x + q.a11 * o.y + q.a12 * o.z + q.b.y,
            q.a02 * o.x + q.a12 * o.y + q.a22 * o.z + q.b.z,
        );
        Self {
            a: [q.a00, q.a11, q.a22, q.a01, q.a02, q.a12].map(|x| x as f32),
            b: [b.x, b.y, b.z].map(|x| x as f32),
            c: q.error(o) as f32,
            w: q.weight as f32,
        }
    }

    /// The error at offset `d` from the centre (never negative).
    #[inline]
    pub fn error(&self, d: Vec3) -> f32 {
        let [a00, a11, a22, a01, a02, a12] = self.a;
        let rx = a00 * d.x + 2.0 * (a01 * d.y + self.b[0]);
        let ry = a11 * d.y + 2.0 * (a12 * d.z + self.b[1]);
        let rz = a22 * d.z + 2.0 * (a02 * d.x + self.b[2]);
        (self.c + rx * d.x + ry * d.y + rz * d.z).max(0.0)
    }

    /// The same quadric around the centre moved by `s`.
    #[inline]
    pub fn shifted(&self, s: Vec3) -> Self {
        let [a00, a11, a22, a01, a02, a12] = self.a;
        let b = [
            a00 * s.x + a01 * s.y + a02 * s.z + self.b[0],
            a01 * s.x + a11 * s.y + a12 * s.z + self.b[1],
            a02 * s.x + a12 * s.y + a22 * s.z + self.b[2],
        ];
        Self {
            a: self.a,
            b,
            c: self.error(s),
            w: self.w,
        }
    }

    /// Adds a quadric with the same centre.
    #[inline]
    pub fn add(&mut self, o: &Self) {
        for i in 0..6 {
            self.a[i] += o.a[i];
        }
        for i in 0..3 {
            self.b[i] += o.b[i];
        }
        self.c += o.c;
        self.w += o.w;
    }

    /// The offset from the centre that minimises the error, or `None` when `A` is too close
    /// to singular (solved like [`Quadric::optimal`], in `f64`).
    pub fn optimal(&self) -> Option<Vec3> {
        let a = self.a.map(f64::from);
        let q = Quadric {
            a00: a[0],
            a11: a[1],
            a22: a[2],
            a01: a[3],
            a02: a[4],
            a12: a[5],
            b: DVec3::new(self.b[0].into(), self.b[1].into(), self.b[2].into()),
            c: self.c.into(),
            weight: self.w.into(),
        };
        q.optimal().map(|d| d.as_vec3())
    }
}

impl std::ops::Add for Quadric {
    type Output = Quadric;

    fn add(self, o: Quadric) -> Quadric {
        let mut s = self;
        s += o;
        s
    }
}

impl std::ops::AddAssign for Quadric {
    fn add_assign(&mut self, o: Quadric) {
        self.a00 += o.a00;
        self.a01 += o.a01;
        self.a02 += o.a02;
        self.a11 += o.a11;
        self.a12 += o.a12;
        self.a22 += o.a22;
        self.b += o.b;
        self.c += o.c;
        self.weight += o.weight;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_quadric_is_zero_on_its_plane_and_grows_off_it() {
        let (a, b, c) = (
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
        );
        let q = Quadric::from_triangle(a, b, c);
        assert!(q.error((a + b + c) / 3.0) < 1e-12);
        assert!(
            q.error(DVec3::new(5.0, -5.0, 1.0)) < 1e-12,
            "still on the plane"
        );
        let off = q.error(DVec3::ZERO);
        // distance of the origin to x+y+z=1 is 1/sqrt(3); area is sqrt(3)/2
        let want = (1.0 / 3.0) * (3f64.sqrt() / 2.0);
        assert!((off - want).abs() < 1e-12, "{off} vs {want}");
    }

    #[test]
    fn degenerate_triangle_gives_zero_quadric() {
        let q = Quadric::from_triangle(DVec3::ZERO, DVec3::X, DVec3::X * 2.0);
        assert_eq!(q, Quadric::default());
        assert!(q.optimal().is_none());
    }

    #[test]
    fn sum_of_tetrahedron_corner_planes_is_solved_at_the_corner() {
        let p = DVec3::new(0.3, -0.2, 0.9);
        let (x, y, z) = (p + DVec3::X, p + DVec3::Y, p + DVec3::Z);
        let q = Quadric::from_triangle(p, x, y)
            + Quadric::from_triangle(p, y, z)
            + Quadric::from_triangle(p, z, x);
        let o = q.optimal().expect("three independent planes");
        assert!((o - p).length() < 1e-9);
    }

    #[test]
    fn regulariser_makes_a_flat_patch_solvable_at_the_point() {
        let q = Quadric::from_plane(DVec3::Z, 0.0, 1.0)
            + Quadric::from_point(DVec3::new(2.0, 3.0, 0.0), 1e-3);
        let o = q.optimal().expect("regularised");
        assert!((o - DVec3::new(2.0, 3.0, 0.0)).length() < 1e-6);
    }

    #[test]
    fn local_quadrics_agree_with_global_ones_far_from_the_origin() {
        // A vertex far from the origin with planes through it: a global f32 quadric would
        // cancel its large terms; the local one keeps the small errors exact.
        let o = DVec3::new(0.71, 0.43, 0.97);
        let n = [
            DVec3::X,
            DVec3::new(0.0, 0.6, 0.8),
            DVec3::new(0.36, 0.48, 0.8),
        ];
        let mut q = Quadric::default();
        for m in n {
            q += Quadric::from_plane(m, -m.dot(o), 0.01);
        }
        let l = LocalQuadric::around(&q, o);
        for d in [DVec3::new(1e-4, 0.0, 0.0), DVec3::new(-2e-5, 3e-5, 1e-5)] {
            let want = q.error(o + d);
            let got = f64::from(l.error(d.as_vec3()));
            assert!((got - want).abs() <= 1e-6 * want, "{got} vs {want}");
        }
        let shifted = l.shifted(Vec3::new(1e-3, 0.0, 0.0));
        let want = q.error(o + DVec3::new(1e-3, 2e-4, 0.0));
        let got = f64::from(shifted.error(Vec3::new(0.0, 2e-4, 0.0)));
        assert!((got - want).abs() <= 1e-5 * want, "{got} vs {want}");
        let mut sum = l;
        sum.add(&l);
        assert!(
            (sum.error(Vec3::new(1e-3, 0.0, 0.0)) - 2.0 * l.error(Vec3::new(1e-3, 0.0, 0.0))).abs()
                < 1e-12
        );
    }

    #[test]
    fn scaling_the_geometry_scales_the_error_by_the_fourth_power() {
        let tri = [
            DVec3::ZERO,
            DVec3::new(1.0, 0.2, 0.0),
            DVec3::new(0.1, 1.0, 0.3),
        ];
        let q1 = Quadric::from_triangle(tri[0], tri[1], tri[2]);
        let q2 = Quadric::from_triangle(tri[0] * 3.0, tri[1] * 3.0, tri[2] * 3.0);
        let p = DVec3::new(0.4, 0.1, 0.7);
        assert!((q2.error(p * 3.0) - 81.0 * q1.error(p)).abs() < 1e-9);
    }
}
