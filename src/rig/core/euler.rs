//! Euler angles in a selectable intrinsic order, both ways (paper III.E expresses pose edits
//! as Euler angles; BVH channels are intrinsic rotations in listed order).
//!
//! `XYZ` means `R = Rx(a)·Ry(b)·Rz(c)` for column vectors. Decomposition reads the rotation
//! matrix: the middle angle from the `(i, k)` element with the order's parity sign, the outer
//! two by `atan2`; at gimbal lock (middle angle ±90°) the last angle is set to 0 and the first
//! takes the whole remaining turn, so the rotation still round-trips exactly.
//! [`EulerOrder::to_euler_near`] picks, of the two solutions and their whole-turn shifts, the
//! one nearest a reference (continuity when writing keys back).

use glam::{Mat3, Quat, Vec3};

/// An intrinsic Euler order: `XYZ` means `R = Rx(a)·Ry(b)·Rz(c)` (column vectors), i.e. the
/// rotations apply in the listed order about the moving axes, as BVH channels do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[allow(clippy::upper_case_acronyms)]
pub enum EulerOrder {
    /// `Rx·Ry·Rz`.
    #[default]
    XYZ,
    /// `Rx·Rz·Ry`.
    XZY,
    /// `Ry·Rx·Rz`.
    YXZ,
    /// `Ry·Rz·Rx`.
    YZX,
    /// `Rz·Rx·Ry`.
    ZXY,
    /// `Rz·Ry·Rx`.
    ZYX,
}

impl EulerOrder {
    /// All six orders.
    pub const ALL: [EulerOrder; 6] = [
        Self::XYZ,
        Self::XZY,
        Self::YXZ,
        Self::YZX,
        Self::ZXY,
        Self::ZYX,
    ];

    /// Axis indices (0 = X) in application order.
    pub fn axes(self) -> [usize; 3] {
        match self {
            Self::XYZ => [0, 1, 2],
            Self::XZY => [0, 2, 1],
            Self::YXZ => [1, 0, 2],
            Self::YZX => [1, 2, 0],
            Self::ZXY => [2, 0, 1],
            Self::ZYX => [2, 1, 0],
        }
    }

    /// The order with these three distinct axes.
    ///
    /// ```
    /// use bevy_walkthrough::rig::euler::EulerOrder;
    /// assert_eq!(EulerOrder::from_axes([2, 0, 1]), Some(EulerOrder::ZXY));
    /// assert_eq!(EulerOrder::from_axes([2, 2, 1]), None);
    /// ```
    pub fn from_axes(axes: [usize; 3]) -> Option<Self> {
        Self::ALL.into_iter().find(|o| o.axes() == axes)
    }

    /// `"XYZ"` etc.
    pub fn name(self) -> &'static str {
        ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"]
            [Self::ALL.iter().position(|&o| o == self).unwrap_or(0)]
    }

    /// The rotation of three angles (radians, in this order's axis order).
    ///
    /// ```
    /// use bevy_walkthrough::rig::euler::EulerOrder;
    /// use glam::{Quat, Vec3};
    /// let q = EulerOrder::ZXY.to_quat(Vec3::new(0.3, -0.2, 1.1));
    /// let expected = Quat::from_rotation_z(0.3) * Quat::from_rotation_x(-0.2) * Quat::from_rotation_y(1.1);
    /// assert!(q.angle_between(expected) < 1e-6);
    /// ```
    pub fn to_quat(self, angles: Vec3) -> Quat {
        let [i, j, k] = self.axes();
        let r = |axis: usize, a: f32| Quat::from_axis_angle(Vec3::AXES[axis], a);
        (r(i, angles.x) * r(j, angles.y) * r(k, angles.z)).normalize()
    }

    /// Angles of a rotation: first and last in (−π, π], middle in [−π/2, π/2]. At gimbal
    /// lock (middle angle ±90°) the last angle is set to 0.
    ///
    /// ```
    /// use bevy_walkthrough::rig::euler::EulerOrder;
    /// use glam::Vec3;
    /// for order in EulerOrder::ALL {
    ///     let angles = Vec3::new(0.5, -1.2, 2.9);
    ///     assert!((order.to_euler(order.to_quat(angles)) - angles).abs().max_element() < 1e-4);
    /// }
    /// ```
    pub fn to_euler(self, q: Quat) -> Vec3 {
        let m = Mat3::from_quat(q.normalize());
        let r = |row: usize, col: usize| m.col(col)[row];
        let [i, j, k] = self.axes();
        let s = if matches!(self, Self::XYZ | Self::YZX | Self::ZXY) {
            1.0
        } else {
            -1.0
        };
        let cos_b = r(i, i).hypot(r(i, j));
        let b = (s * r(i, k)).atan2(cos_b);
        if cos_b > 1e-6 {
            let a = (-s * r(j, k)).atan2(r(k, k));
            let c = (-s * r(i, j)).atan2(r(i, i));
            Vec3::new(a, b, c)
        } else {
            Vec3::new((s * r(k, j)).atan2(r(j, j)), b, 0.0)
        }
    }

    /// Angles of `q` closest to `reference`: of the two Euler solutions, shifted by whole
    /// turns, the one with the smallest largest difference (keeps edited keys continuous).
    ///
    /// ```
    /// use bevy_walkthrough::rig::euler::EulerOrder;
    /// use glam::Vec3;
    /// let order = EulerOrder::ZYX;
    /// let reference = Vec3::new(6.0, 0.1, -0.2);
    /// let near = order.to_euler_near(order.to_quat(reference), reference);
    /// assert!((near - reference).abs().max_element() < 1e-4);
    /// ```
    pub fn to_euler_near(self, q: Quat, reference: Vec3) -> Vec3 {
        let first = self.to_euler(q);
        let pi = std::f32::consts::PI;
        let second = Vec3::new(first.x + pi, pi - first.y, first.z + pi);
        let wrap = |v: Vec3| {
            let turns = ((reference - v) / std::f32::consts::TAU).round();
            v + turns * std::f32::consts::TAU
        };
        let (a, b) = (wrap(first), wrap(second));
        let valid = self.to_quat(b).dot(q).abs() > 1.0 - 1e-5;
        if valid && (b - reference).abs().max_element() < (a - reference).abs().max_element() {
            b
        } else {
            a
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::FRAC_PI_2;

    /// Distance between rotations (as unit quaternions, sign-insensitive); well conditioned near 0.
    fn qdist(a: Quat, b: Quat) -> f32 {
        (a - b).length().min((a + b).length())
    }

    #[test]
    fn euler_matches_glam_in_every_order() {
        use glam::EulerRot;
        let glam_order = [
            EulerRot::XYZ,
            EulerRot::XZY,
            EulerRot::YXZ,
            EulerRot::YZX,
            EulerRot::ZXY,
            EulerRot::ZYX,
        ];
        for (order, rot) in EulerOrder::ALL.into_iter().zip(glam_order) {
            for i in 0..50 {
                let t = i as f32;
                let a = Vec3::new(
                    (t * 0.77).sin() * 3.1,
                    (t * 1.3).cos() * 1.5,
                    (t * 0.41).sin() * 3.1,
                );
                let q = order.to_quat(a);
                assert!(
                    qdist(q, Quat::from_euler(rot, a.x, a.y, a.z)) < 1e-6,
                    "{order:?}"
                );
                assert!(
                    qdist(order.to_quat(order.to_euler(q)), q) < 1e-6,
                    "{order:?} {a}"
                );
            }
        }
    }

    #[test]
    fn gimbal_lock_still_round_trips_the_rotation() {
        for order in EulerOrder::ALL {
            for b in [FRAC_PI_2, -FRAC_PI_2] {
                let q = order.to_quat(Vec3::new(0.4, b, -0.3));
                let e = order.to_euler(q);
                assert!((e.y.abs() - FRAC_PI_2).abs() < 1e-3);
                assert!(order.to_quat(e).angle_between(q) < 1e-3, "{order:?}");
            }
        }
    }
}
