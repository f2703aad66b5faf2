//! Camera steering maths for the walkthrough (paper III.G, IV: the viewer "roams" the
//! scene on foot or looks at it from outside). Pure: glam only, so every rule is testable
//! without an app.
//!
//! Stages, one per frame:
//! 1. [`Look::turn`]: mouse motion turns the head (yaw about +Y, pitch clamped short of the
//!    poles so the view never flips).
//! 2. [`wish_direction`]: held keys become a horizontal walking direction relative to the
//!    head's yaw (diagonals are not faster).
//! 3. [`slide`]: the step is taken if the destination is walkable; otherwise each axis is
//!    tried alone, so walking into a wall at an angle slides along it instead of sticking.
//! 4. [`Orbit`]: the outside view, a camera on a sphere around a focus point.

use glam::{Quat, Vec2, Vec3};

/// Pitch is kept this far (radians) from straight up or down.
pub const PITCH_MARGIN: f32 = 0.01;

/// Where a first-person head looks: yaw about +Y (0 looks down −Z) and pitch (positive up).
///
/// ```
/// use bevy_walkthrough::walk::steer::Look;
/// let mut look = Look::default();
/// look.turn(glam::Vec2::new(0.0, -10_000.0), 0.01); // far more than a half turn up
/// assert!(look.pitch < std::f32::consts::FRAC_PI_2);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Look {
    /// Radians about +Y; 0 looks down −Z, positive turns left.
    pub yaw: f32,
    /// Radians above the horizon.
    pub pitch: f32,
}

impl Look {
    /// The look that `rotation` has (its roll is dropped).
    ///
    /// ```
    /// use bevy_walkthrough::walk::steer::Look;
    /// use glam::Quat;
    /// let q = Quat::from_rotation_y(0.5) * Quat::from_rotation_x(-0.25);
    /// let look = Look::from_rotation(q);
    /// assert!((look.yaw - 0.5).abs() < 1e-5 && (look.pitch + 0.25).abs() < 1e-5);
    /// ```
    pub fn from_rotation(rotation: Quat) -> Self {
        let forward = rotation * Vec3::NEG_Z;
        Self {
            yaw: (-forward.x).atan2(-forward.z),
            pitch: forward.y.clamp(-1.0, 1.0).asin(),
        }
    }

    /// Turns by a mouse motion in pixels (right and down positive) at `radians_per_pixel`.
    pub fn turn(&mut self, motion: Vec2, radians_per_pixel: f32) {
        let limit = std::f32::consts::FRAC_PI_2 - PITCH_MARGIN;
        self.yaw = wrap_angle(self.yaw - motion.x * radians_per_pixel);
        self.pitch = (self.pitch - motion.y * radians_per_pixel).clamp(-limit, limit);
    }

    /// The head's rotation (yaw, then pitch; no roll).
    ///
    /// ```
    /// use bevy_walkthrough::walk::steer::Look;
    /// let look = Look { yaw: 1.0, pitch: 0.3 };
    /// assert!(Look::from_rotation(look.rotation()).yaw - 1.0 < 1e-5);
    /// ```
    pub fn rotation(&self) -> Quat {
        Quat::from_rotation_y(self.yaw) * Quat::from_rotation_x(self.pitch)
    }

    /// The horizontal unit vector the head faces.
    pub fn forward_flat(&self) -> Vec3 {
        Vec3::new(-self.yaw.sin(), 0.0, -self.yaw.cos())
    }
}

/// `angle` brought into (−π, π].
///
/// ```
/// use bevy_walkthrough::walk::steer::wrap_angle;
/// assert!((wrap_angle(3.0 * std::f32::consts::PI) - std::f32::consts::PI).abs() < 1e-5);
/// ```
pub fn wrap_angle(angle: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    let wrapped = (angle + PI).rem_euclid(TAU) - PI;
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

/// Held movement keys: `forward`/`right` are −1, 0 or 1 (both keys of a pair cancel).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MoveKeys {
    /// +1 forward (W), −1 back (S).
    pub forward: f32,
    /// +1 right (D), −1 left (A).
    pub right: f32,
}

/// The horizontal direction to walk for `keys` when the head has `look`: unit length, or
/// zero when no key is held.
///
/// ```
/// use bevy_walkthrough::walk::steer::{Look, MoveKeys, wish_direction};
/// let keys = MoveKeys { forward: 1.0, right: 1.0 };
/// let d = wish_direction(Look::default(), keys);
/// assert!((d.length() - 1.0).abs() < 1e-6 && d.x > 0.0 && d.z < 0.0 && d.y == 0.0);
/// ```
pub fn wish_direction(look: Look, keys: MoveKeys) -> Vec3 {
    let forward = look.forward_flat();
    let right = Vec3::new(-forward.z, 0.0, forward.x);
    (forward * keys.forward + right * keys.right).normalize_or_zero()
}

/// Moves from `from` by `step` (both horizontal, y ignored) where `walkable` allows it:
/// the whole step, else its x part alone, else its z part alone, else nowhere. The result is
/// always walkable when `from` is.
///
/// ```
/// use bevy_walkthrough::walk::steer::slide;
/// use glam::Vec3;
/// // A wall along x = 1: walking diagonally into it slides along +z.
/// let walkable = |p: Vec3| p.x < 1.0;
/// let to = slide(Vec3::new(0.9, 0.0, 0.0), Vec3::new(0.5, 0.0, 0.5), walkable);
/// assert_eq!(to, Vec3::new(0.9, 0.0, 0.5));
/// ```
pub fn slide(from: Vec3, step: Vec3, walkable: impl Fn(Vec3) -> bool) -> Vec3 {
    let candidates = [
        Vec3::new(step.x, 0.0, step.z),
        Vec3::new(step.x, 0.0, 0.0),
        Vec3::new(0.0, 0.0, step.z),
    ];
    candidates
        .into_iter()
        .filter(|s| *s != Vec3::ZERO)
        .map(|s| from + s)
        .find(|p| walkable(*p))
        .unwrap_or(from)
}

/// An outside view: the camera sits on a sphere of `distance` around `focus`, at `look`'s
/// yaw and pitch, looking at the focus.
///
/// ```
/// use bevy_walkthrough::walk::steer::{Look, Orbit};
/// use glam::Vec3;
/// let orbit = Orbit { focus: Vec3::ZERO, look: Look { yaw: 0.0, pitch: -0.5 }, distance: 10.0 };
/// let eye = orbit.eye();
/// assert!((eye.length() - 10.0).abs() < 1e-4 && eye.y > 0.0 && eye.z > 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orbit {
    /// The point looked at.
    pub focus: Vec3,
    /// The direction of view (pitch negative looks down on the focus).
    pub look: Look,
    /// Distance from the focus.
    pub distance: f32,
}

impl Default for Orbit {
    /// Twelve units from the origin, looking down at it from 29° above the horizon.
    fn default() -> Self {
        Self {
            focus: Vec3::ZERO,
            look: Look {
                yaw: 0.0,
                pitch: -0.5,
            },
            distance: 12.0,
        }
    }
}

impl Orbit {
    /// The orbit whose camera is at `eye` looking with `rotation`, focused `distance` ahead.
    pub fn from_eye(eye: Vec3, rotation: Quat, distance: f32) -> Self {
        Self {
            focus: eye + rotation * Vec3::NEG_Z * distance,
            look: Look::from_rotation(rotation),
            distance,
        }
    }

    /// The camera position.
    pub fn eye(&self) -> Vec3 {
        self.focus - self.look.rotation() * Vec3::NEG_Z * self.distance
    }

    /// Zooms by `steps` (positive closer): each step scales the distance by `factor` (< 1),
    /// kept within `[min, max]`.
    ///
    /// ```
    /// use bevy_walkthrough::walk::steer::{Look, Orbit};
    /// let mut o = Orbit { focus: glam::Vec3::ZERO, look: Look::default(), distance: 10.0 };
    /// o.zoom(2.0, 0.5, 1.0, 100.0);
    /// assert!((o.distance - 2.5).abs() < 1e-5);
    /// o.zoom(-100.0, 0.5, 1.0, 100.0);
    /// assert_eq!(o.distance, 100.0);
    /// ```
    pub fn zoom(&mut self, steps: f32, factor: f32, min: f32, max: f32) {
        self.distance = (self.distance * factor.powf(steps)).clamp(min, max);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn look_round_trips_through_rotation() {
        for yaw in [-3.0, -1.0, 0.0, 0.7, 3.1] {
            for pitch in [-1.5, -0.2, 0.0, 0.9] {
                let look = Look { yaw, pitch };
                let back = Look::from_rotation(look.rotation());
                assert!((back.yaw - yaw).abs() < 1e-4, "{yaw} {pitch} {back:?}");
                assert!((back.pitch - pitch).abs() < 1e-4, "{yaw} {pitch} {back:?}");
            }
        }
    }

    #[test]
    fn turning_right_turns_clockwise_seen_from_above() {
        let mut look = Look::default();
        look.turn(Vec2::new(100.0, 0.0), 0.005);
        let f = look.forward_flat();
        assert!(f.x > 0.0 && f.z < 0.0, "{f}");
        assert!(look.yaw.abs() <= std::f32::consts::PI);
    }

    #[test]
    fn yaw_stays_wrapped_after_many_turns() {
        let mut look = Look::default();
        for _ in 0..1000 {
            look.turn(Vec2::new(37.0, 0.0), 0.01);
        }
        assert!(look.yaw > -std::f32::consts::PI && look.yaw <= std::f32::consts::PI);
    }

    #[test]
    fn opposite_keys_cancel_and_back_is_opposite() {
        let look = Look {
            yaw: 0.4,
            pitch: 0.0,
        };
        let none = wish_direction(look, MoveKeys::default());
        assert_eq!(none, Vec3::ZERO);
        let back = wish_direction(
            look,
            MoveKeys {
                forward: -1.0,
                right: 0.0,
            },
        );
        assert!((back + look.forward_flat()).length() < 1e-6);
    }

    #[test]
    fn slide_stops_in_a_corner() {
        let walkable = |p: Vec3| p.x < 1.0 && p.z < 1.0;
        let from = Vec3::new(0.9, 2.0, 0.9);
        assert_eq!(slide(from, Vec3::new(0.5, 0.0, 0.5), walkable), from);
    }

    #[test]
    fn orbit_from_eye_keeps_the_eye() {
        let rotation = Look {
            yaw: 2.0,
            pitch: -0.6,
        }
        .rotation();
        let eye = Vec3::new(3.0, 4.0, -5.0);
        let orbit = Orbit::from_eye(eye, rotation, 7.0);
        assert!((orbit.eye() - eye).length() < 1e-4);
    }
}
