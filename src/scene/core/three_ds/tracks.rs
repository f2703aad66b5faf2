//! Evaluates keyframer tracks at any frame (the motion half of paper III.B's "scale, rotate and
//! translate each model into the scene").
//!
//! * Position, scale, roll and field of view follow Kochanek–Bartels (TCB) Hermite splines,
//!   with tangents adjusted for uneven key spacing and 3D Studio's piecewise-quadratic easing
//!   between keys.
//! * Rotation keys are **relative**: each key rotates by its angle about its axis on top of the
//!   previous key. This is what 3ds Max writes (checked on the corpus: accumulating the keys
//!   of `RotatingCube.3DS` up to the file's current frame reproduces its mesh matrix to 3e-7;
//!   lib3ds and current assimp agree). The angle is stored with the opposite sign of the
//!   right-handed convention, so a key `(a, axis)` is `Quat::from_axis_angle(axis, -a)`,
//!   applied before the previous rotation. Between keys the rotation follows the key's own
//!   axis-angle delta with easing; this keeps keys of more than half a turn, which a
//!   quaternion spline would fold back, at the cost of ignoring tension, continuity and bias
//!   on rotation tracks.
//!
//! Before the first key a track holds the first value, after the last key the last value.

use glam::{Quat, Vec3};

use super::model::{AxisAngle, Key, Tcb, Track};

/// Values a TCB spline can interpolate.
pub trait SplineValue:
    Copy
    + core::ops::Add<Output = Self>
    + core::ops::Sub<Output = Self>
    + core::ops::Mul<f32, Output = Self>
{
}

impl SplineValue for f32 {}
impl SplineValue for Vec3 {}

/// Value of a position, scale, roll or FOV track at `frame`; `None` for an empty track.
///
/// ```
/// use bevy_walkthrough::scene::three_ds::{tracks::sample, Key, Tcb, Track};
/// let track = Track { flags: 0, keys: vec![
///     Key { frame: 0, tcb: Tcb::default(), value: 0.0f32 },
///     Key { frame: 10, tcb: Tcb::default(), value: 10.0 },
/// ] };
/// assert!((sample(&track, 5.0).unwrap() - 5.0).abs() < 1e-6);
/// assert_eq!(sample(&track, 20.0), Some(10.0));
/// ```
pub fn sample<T: SplineValue>(track: &Track<T>, frame: f32) -> Option<T> {
    let keys = &track.keys;
    let (i, u) = locate(keys, frame)?;
    if u <= 0.0 {
        return Some(keys[i].value);
    }
    let (k0, k1) = (&keys[i], &keys[i + 1]);
    let u = ease(u, k0.tcb.ease_from, k1.tcb.ease_to);
    let out0 = tangents(keys, i).1;
    let in1 = tangents(keys, i + 1).0;
    Some(hermite(k0.value, out0, k1.value, in1, u))
}

/// Absolute rotation of a rotation track at `frame`, accumulating the relative keys.
///
/// ```
/// use bevy_walkthrough::scene::three_ds::{tracks::sample_rotation, AxisAngle, Key, Tcb, Track};
/// use glam::{Quat, Vec3};
/// let quarter = AxisAngle { angle: std::f32::consts::FRAC_PI_2, axis: Vec3::Z };
/// let track = Track { flags: 0, keys: vec![
///     Key { frame: 0, tcb: Tcb::default(), value: AxisAngle { angle: 0.0, axis: Vec3::ZERO } },
///     Key { frame: 10, tcb: Tcb::default(), value: quarter },
///     Key { frame: 20, tcb: Tcb::default(), value: quarter },
/// ] };
/// let half = sample_rotation(&track, 20.0).unwrap();
/// assert!(half.angle_between(Quat::from_rotation_z(-std::f32::consts::PI)) < 1e-5);
/// ```
pub fn sample_rotation(track: &Track<AxisAngle>, frame: f32) -> Option<Quat> {
    RotationCurve::new(track).sample(frame)
}

/// A rotation track with its keys accumulated once, for sampling many frames.
#[derive(Debug, Clone)]
pub struct RotationCurve<'a> {
    track: &'a Track<AxisAngle>,
    absolute: Vec<Quat>,
}

impl<'a> RotationCurve<'a> {
    /// Accumulates the relative keys of `track`.
    pub fn new(track: &'a Track<AxisAngle>) -> Self {
        let mut q = Quat::IDENTITY;
        let absolute = track
            .keys
            .iter()
            .map(|key| {
                q = (key_rotation(key.value, 1.0) * q).normalize();
                q
            })
            .collect();
        Self { track, absolute }
    }

    /// Absolute rotation at `frame`; `None` for an empty track.
    pub fn sample(&self, frame: f32) -> Option<Quat> {
        let keys = &self.track.keys;
        let (i, u) = locate(keys, frame)?;
        if u <= 0.0 {
            return Some(self.absolute[i]);
        }
        let (k0, k1) = (&keys[i], &keys[i + 1]);
        let u = ease(u, k0.tcb.ease_from, k1.tcb.ease_to);
        Some((key_rotation(k1.value, u) * self.absolute[i]).normalize())
    }
}

/// The rotation of one key's delta, scaled by `fraction` of its angle.
fn key_rotation(value: AxisAngle, fraction: f32) -> Quat {
    let len = value.axis.length();
    if !len.is_finite() || len <= 1e-12 || !value.angle.is_finite() {
        return Quat::IDENTITY;
    }
    Quat::from_axis_angle(value.axis / len, -value.angle * fraction)
}

/// Index of the key at or before `frame` and the fraction of the way to the next key.
fn locate<T>(keys: &[Key<T>], frame: f32) -> Option<(usize, f32)> {
    let first = keys.first()?;
    if keys.len() == 1 || frame <= first.frame as f32 {
        return Some((0, 0.0));
    }
    let last = keys.len() - 1;
    if frame >= keys[last].frame as f32 {
        return Some((last, 0.0));
    }
    let next = keys.partition_point(|k| k.frame as f32 <= frame);
    let (k0, k1) = (&keys[next - 1], &keys[next]);
    let span = (k1.frame - k0.frame) as f32;
    Some((next - 1, (frame - k0.frame as f32) / span))
}

/// 3D Studio's ease curve: velocity ramps up over `from`, down over `to`, area one.
fn ease(u: f32, from: f32, to: f32) -> f32 {
    let (mut a, mut b) = (from.clamp(0.0, 1.0), to.clamp(0.0, 1.0));
    let sum = a + b;
    if sum <= 0.0 {
        return u;
    }
    if sum > 1.0 {
        a /= sum;
        b /= sum;
    }
    let k = 1.0 / (2.0 - a - b);
    if u < a {
        k / a * u * u
    } else if u <= 1.0 - b {
        k * (2.0 * u - a)
    } else {
        let r = 1.0 - u;
        1.0 - k / b * r * r
    }
}

/// Incoming and outgoing Kochanek–Bartels tangents of key `i`, per segment.
fn tangents<T: SplineValue>(keys: &[Key<T>], i: usize) -> (T, T) {
    let Tcb {
        tension: t,
        continuity: c,
        bias: b,
        ..
    } = keys[i].tcb;
    let p = keys[i].value;
    let last = keys.len() - 1;
    if i == 0 || i == last {
        // End keys: the chord to the neighbour, so two keys interpolate linearly.
        let chord = if i == 0 {
            keys[1].value - p
        } else {
            p - keys[i - 1].value
        };
        let tangent = chord * (1.0 - t);
        return (tangent, tangent);
    }
    let g1 = p - keys[i - 1].value;
    let g2 = keys[i + 1].value - p;
    let out = g1 * ((1.0 - t) * (1.0 + c) * (1.0 + b) * 0.5)
        + g2 * ((1.0 - t) * (1.0 - c) * (1.0 - b) * 0.5);
    let inc = g1 * ((1.0 - t) * (1.0 - c) * (1.0 + b) * 0.5)
        + g2 * ((1.0 - t) * (1.0 + c) * (1.0 - b) * 0.5);
    let n1 = (keys[i].frame - keys[i - 1].frame) as f32;
    let n2 = (keys[i + 1].frame - keys[i].frame) as f32;
    (inc * (2.0 * n1 / (n1 + n2)), out * (2.0 * n2 / (n1 + n2)))
}

fn hermite<T: SplineValue>(p0: T, m0: T, p1: T, m1: T, u: f32) -> T {
    let u2 = u * u;
    let u3 = u2 * u;
    p0 * (2.0 * u3 - 3.0 * u2 + 1.0)
        + m0 * (u3 - 2.0 * u2 + u)
        + p1 * (-2.0 * u3 + 3.0 * u2)
        + m1 * (u3 - u2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key<T>(frame: u32, value: T) -> Key<T> {
        Key {
            frame,
            tcb: Tcb::default(),
            value,
        }
    }

    #[test]
    fn spline_passes_through_keys_and_is_smooth() {
        let track = Track {
            flags: 0,
            keys: vec![key(0, 0.0f32), key(10, 5.0), key(30, -5.0), key(40, 0.0)],
        };
        for k in &track.keys {
            assert!((sample(&track, k.frame as f32).unwrap() - k.value).abs() < 1e-5);
        }
        // C1 across the interior key at frame 10 (uneven spacing handled): the slopes either
        // side agree.
        let h = 1e-2;
        let left = (sample(&track, 10.0).unwrap() - sample(&track, 10.0 - h).unwrap()) / h;
        let right = (sample(&track, 10.0 + h).unwrap() - sample(&track, 10.0).unwrap()) / h;
        assert!((left - right).abs() < 0.02, "{left} vs {right}");
    }

    #[test]
    fn ease_is_monotone_and_ends_fixed() {
        for (a, b) in [(0.0, 0.0), (0.5, 0.0), (0.3, 0.6), (1.0, 1.0)] {
            assert_eq!(ease(0.0, a, b), 0.0);
            assert!((ease(1.0, a, b) - 1.0).abs() < 1e-6);
            let mut prev = 0.0;
            for i in 1..=100 {
                let v = ease(i as f32 / 100.0, a, b);
                assert!(v >= prev - 1e-6);
                prev = v;
            }
        }
        assert!(ease(0.1, 0.5, 0.0) < 0.1, "easing out of a key starts slow");
    }

    #[test]
    fn rotation_keys_accumulate_and_keep_full_turns() {
        let three_quarters = AxisAngle {
            angle: 1.5 * core::f32::consts::PI,
            axis: Vec3::Z,
        };
        let track = Track {
            flags: 0,
            keys: vec![
                key(
                    0,
                    AxisAngle {
                        angle: 0.0,
                        axis: Vec3::Z,
                    },
                ),
                key(30, three_quarters),
            ],
        };
        // Halfway is 135 degrees the way the key turns, not the short way round.
        let mid = sample_rotation(&track, 15.0).unwrap();
        let expected = Quat::from_rotation_z(-0.75 * core::f32::consts::PI);
        assert!(mid.angle_between(expected) < 1e-5);
    }
}
