//! Camera paths (the film output of paper Fig. 1): keys of position, aim and field of view,
//! interpolated by Kochanek–Bartels (TCB) splines, optionally at constant speed.
//!
//! Steps of [`CameraPath::sample`]:
//! 1. **Time → spline parameter.** [`Timing::Keys`] passes each key at its own time (the
//!    segment's local parameter is linear in time); [`Timing::ConstantSpeed`] moves along the
//!    position spline at one speed for the whole duration, by inverting a table of arc length
//!    (64 chords per segment). Either way the path passes through every key position.
//! 2. **Positions, look-at targets, field of view and roll**: Hermite segments whose tangents
//!    are Kochanek–Bartels' (tension, continuity, bias per key; all zero is Catmull-Rom), with
//!    the usual correction for unevenly spaced keys (each side's tangent scaled by
//!    `2·Δt_side / (Δt_in + Δt_out)`). End keys use their one neighbour.
//! 3. **Orientation**: keys that give a look-at target aim the camera at the interpolated
//!    target (rolled about the view axis); keys that give a rotation are interpolated by squad
//!    (spherical cubic through the keys, no flips: each key is taken on the hemisphere of the
//!    previous one; end keys mirror their neighbour). A path mixing both turns look-at keys
//!    into rotations first.

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};

/// Kochanek–Bartels spline parameters of a key, each in −1..1 (all zero: Catmull-Rom).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Tcb {
    /// Tension: 1 tightens the curve at the key (zero tangent), −1 slackens it.
    pub tension: f32,
    /// Continuity: 0 keeps the tangent continuous; ±1 make a corner.
    pub continuity: f32,
    /// Bias: 1 follows the incoming segment (overshoot), −1 the outgoing one.
    pub bias: f32,
}

/// Where a key points the camera.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Aim {
    /// A world rotation (the camera looks along its −Z, up +Y).
    Rotation(Quat),
    /// Look at a point, rolled about the view axis by `roll` radians (positive: clockwise as
    /// seen by the camera, as in 3ds Max).
    LookAt {
        /// The point looked at.
        target: Vec3,
        /// Roll about the view axis, radians.
        roll: f32,
    },
}

/// One key of a camera path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PathKey {
    /// Seconds from the start of the path.
    pub time: f32,
    /// Camera position.
    pub position: Vec3,
    /// Where it looks.
    pub aim: Aim,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// Spline parameters at this key.
    #[serde(default)]
    pub tcb: Tcb,
}

/// How time maps onto the path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Timing {
    /// Each key is reached at its time.
    #[default]
    Keys,
    /// One speed along the positions for the whole duration (keys give shape only).
    ConstantSpeed,
}

/// The camera at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraPose {
    /// Position.
    pub position: Vec3,
    /// World rotation (looking along −Z).
    pub rotation: Quat,
    /// Vertical field of view, radians.
    pub fov_y: f32,
}

/// Why keys do not make a path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathError {
    /// No keys.
    #[error("a camera path needs at least one key")]
    Empty,
    /// Key times must increase strictly.
    #[error("key {index} at {time} s does not come after the key before it")]
    TimeOrder {
        /// The key.
        index: usize,
        /// Its time.
        time: f32,
    },
    /// A value is not finite, or a field of view outside (0, π).
    #[error("key {0} has a value that is not finite, or a field of view outside (0, π)")]
    BadValue(usize),
}

/// Chords per segment in the arc-length table.
const CHORDS: usize = 64;

/// A camera path: validated keys, their timing, and the arc-length table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PathFile", into = "PathFile")]
pub struct CameraPath {
    keys: Vec<PathKey>,
    timing: Timing,
    /// Cumulative arc length at each chord end, `CHORDS` per segment.
    arc: Vec<f32>,
}

/// The serialised form: keys and timing.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct PathFile {
    #[serde(default)]
    timing: Timing,
    keys: Vec<PathKey>,
}

impl TryFrom<PathFile> for CameraPath {
    type Error = PathError;
    fn try_from(file: PathFile) -> Result<Self, PathError> {
        CameraPath::new(file.keys, file.timing)
    }
}

impl From<CameraPath> for PathFile {
    fn from(path: CameraPath) -> Self {
        Self {
            timing: path.timing,
            keys: path.keys,
        }
    }
}

impl CameraPath {
    /// A path through `keys` (times strictly increasing).
    ///
    /// ```
    /// use bevy_walkthrough::film::path::{Aim, CameraPath, PathKey, Timing};
    /// use glam::Vec3;
    /// let key = |time, x| PathKey {
    ///     time, position: Vec3::new(x, 1.0, 5.0),
    ///     aim: Aim::LookAt { target: Vec3::ZERO, roll: 0.0 }, fov_y: 0.8, tcb: Default::default(),
    /// };
    /// let path = CameraPath::new(vec![key(0.0, -2.0), key(1.0, 0.0), key(3.0, 2.0)], Timing::Keys).unwrap();
    /// assert!(path.sample(1.0).position.distance(Vec3::new(0.0, 1.0, 5.0)) < 1e-5);
    /// assert_eq!(path.duration(), 3.0);
    /// ```
    pub fn new(keys: Vec<PathKey>, timing: Timing) -> Result<Self, PathError> {
        if keys.is_empty() {
            return Err(PathError::Empty);
        }
        for (i, k) in keys.iter().enumerate() {
            let aim_ok = match k.aim {
                Aim::Rotation(q) => q.is_finite() && q.length() > 1e-6,
                Aim::LookAt { target, roll } => target.is_finite() && roll.is_finite(),
            };
            let fov_ok = k.fov_y.is_finite() && k.fov_y > 0.0 && k.fov_y < std::f32::consts::PI;
            if !(k.time.is_finite() && k.position.is_finite() && aim_ok && fov_ok) {
                return Err(PathError::BadValue(i));
            }
            if i > 0 && k.time <= keys[i - 1].time {
                return Err(PathError::TimeOrder {
                    index: i,
                    time: k.time,
                });
            }
        }
        let mut path = Self {
            keys,
            timing,
            arc: Vec::new(),
        };
        path.arc = path.arc_table();
        Ok(path)
    }

    /// The path moved by `transform` (rotation and uniform scale; a path in a model's space
    /// placed where the model is): positions and targets transformed, rotations turned.
    ///
    /// ```
    /// use bevy_walkthrough::film::{Aim, CameraPath, PathKey, Tcb, Timing};
    /// use glam::{Affine3A, Quat, Vec3};
    /// let key = PathKey { time: 0.0, position: Vec3::X, aim: Aim::Rotation(Quat::IDENTITY), fov_y: 0.8, tcb: Tcb::default() };
    /// let path = CameraPath::new(vec![key], Timing::Keys).unwrap();
    /// let moved = path.transformed(Affine3A::from_translation(Vec3::Y)).unwrap();
    /// assert_eq!(moved.sample(0.0).position, Vec3::new(1.0, 1.0, 0.0));
    /// ```
    pub fn transformed(&self, transform: glam::Affine3A) -> Result<CameraPath, PathError> {
        let (_, turn, _) = transform.to_scale_rotation_translation();
        let keys = self
            .keys
            .iter()
            .map(|k| PathKey {
                position: transform.transform_point3(k.position),
                aim: match k.aim {
                    Aim::Rotation(r) => Aim::Rotation((turn * r).normalize()),
                    Aim::LookAt { target, roll } => Aim::LookAt {
                        target: transform.transform_point3(target),
                        roll,
                    },
                },
                ..*k
            })
            .collect();
        CameraPath::new(keys, self.timing)
    }

    /// The keys.
    pub fn keys(&self) -> &[PathKey] {
        &self.keys
    }

    /// The timing.
    pub fn timing(&self) -> Timing {
        self.timing
    }

    /// Seconds from the first key to the last (the first key's time is the start).
    pub fn duration(&self) -> f32 {
        self.end() - self.start()
    }

    fn start(&self) -> f32 {
        self.keys[0].time
    }

    fn end(&self) -> f32 {
        self.keys[self.keys.len() - 1].time
    }

    /// Length of the position curve.
    pub fn length(&self) -> f32 {
        self.arc.last().copied().unwrap_or(0.0)
    }

    /// The camera at `time` seconds (clamped to the path).
    pub fn sample(&self, time: f32) -> CameraPose {
        let (segment, u) = match self.timing {
            Timing::Keys => self.segment_at_time(time),
            Timing::ConstantSpeed => {
                let d = self.duration();
                let f = if d > 0.0 {
                    ((time - self.start()) / d).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                self.segment_at_length(f * self.length())
            }
        };
        self.pose(segment, u)
    }

    /// Segment index and local parameter of `time` under [`Timing::Keys`].
    fn segment_at_time(&self, time: f32) -> (usize, f32) {
        let n = self.keys.len();
        if n == 1 || time <= self.start() {
            return (0, 0.0);
        }
        if time >= self.end() {
            return (n - 2, 1.0);
        }
        let i = self.keys.partition_point(|k| k.time <= time) - 1;
        let (a, b) = (self.keys[i].time, self.keys[i + 1].time);
        (i, (time - a) / (b - a))
    }

    /// Segment index and local parameter at arc length `s`.
    fn segment_at_length(&self, s: f32) -> (usize, f32) {
        if self.keys.len() == 1 || self.arc.is_empty() {
            return (0, 0.0);
        }
        let c = self.arc.partition_point(|&a| a < s).min(self.arc.len() - 1);
        let before = if c == 0 { 0.0 } else { self.arc[c - 1] };
        let span = self.arc[c] - before;
        let within = if span > 0.0 {
            ((s - before) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let chord = c as f32 + within;
        let segment = (c / CHORDS).min(self.keys.len() - 2);
        (
            segment,
            (chord / CHORDS as f32 - segment as f32).clamp(0.0, 1.0),
        )
    }

    fn arc_table(&self) -> Vec<f32> {
        let mut out = Vec::with_capacity(self.keys.len().saturating_sub(1) * CHORDS);
        let mut total = 0.0;
        for s in 0..self.keys.len().saturating_sub(1) {
            let mut prev = self.keys[s].position;
            for c in 1..=CHORDS {
                let p = self.hermite(s, c as f32 / CHORDS as f32, |k| k.position);
                total += p.distance(prev);
                out.push(total);
                prev = p;
            }
        }
        out
    }

    /// The pose at local parameter `u` of segment `s`.
    fn pose(&self, s: usize, u: f32) -> CameraPose {
        if self.keys.len() == 1 {
            let k = &self.keys[0];
            return CameraPose {
                position: k.position,
                rotation: rotation_of(k),
                fov_y: k.fov_y,
            };
        }
        let position = self.hermite(s, u, |k| k.position);
        let fov_y = self
            .hermite(s, u, |k| Vec3::splat(k.fov_y))
            .x
            .clamp(1e-3, std::f32::consts::PI - 1e-3);
        let all_look_at = self
            .keys
            .iter()
            .all(|k| matches!(k.aim, Aim::LookAt { .. }));
        let rotation = if all_look_at {
            let target = self.hermite(s, u, |k| match k.aim {
                Aim::LookAt { target, .. } => target,
                Aim::Rotation(_) => Vec3::ZERO,
            });
            let roll = self
                .hermite(s, u, |k| match k.aim {
                    Aim::LookAt { roll, .. } => Vec3::splat(roll),
                    Aim::Rotation(_) => Vec3::ZERO,
                })
                .x;
            look_at(position, target, roll)
        } else {
            self.squad(s, u)
        };
        CameraPose {
            position,
            rotation,
            fov_y,
        }
    }

    /// Hermite interpolation of `value` on segment `s` with Kochanek–Bartels tangents.
    fn hermite(&self, s: usize, u: f32, value: impl Fn(&PathKey) -> Vec3) -> Vec3 {
        let (p1, p2) = (value(&self.keys[s]), value(&self.keys[s + 1]));
        let m1 = self.tangent(s, false, &value);
        let m2 = self.tangent(s + 1, true, &value);
        let (u2, u3) = (u * u, u * u * u);
        p1 * (2.0 * u3 - 3.0 * u2 + 1.0)
            + m1 * (u3 - 2.0 * u2 + u)
            + p2 * (-2.0 * u3 + 3.0 * u2)
            + m2 * (u3 - u2)
    }

    /// The tangent at key `i` for the segment leaving it (`incoming == false`) or arriving
    /// at it, in units of that segment's parameter.
    fn tangent(&self, i: usize, incoming: bool, value: &impl Fn(&PathKey) -> Vec3) -> Vec3 {
        let n = self.keys.len();
        let k = &self.keys[i];
        let p = value(k);
        let prev = (i > 0).then(|| &self.keys[i - 1]);
        let next = (i + 1 < n).then(|| &self.keys[i + 1]);
        let Tcb {
            tension: t,
            continuity: c,
            bias: b,
        } = k.tcb;
        let d_in = prev.map_or(Vec3::ZERO, |q| p - value(q));
        let d_out = next.map_or(Vec3::ZERO, |q| value(q) - p);
        // An end key takes its one neighbour's difference on both sides.
        let (d_in, d_out) = match (prev, next) {
            (None, Some(_)) => (d_out, d_out),
            (Some(_), None) => (d_in, d_in),
            _ => (d_in, d_out),
        };
        let (ca, cb) = if incoming {
            (1.0 - c, 1.0 + c)
        } else {
            (1.0 + c, 1.0 - c)
        };
        let m = d_in * (1.0 - t) * ca * (1.0 + b) / 2.0 + d_out * (1.0 - t) * cb * (1.0 - b) / 2.0;
        // Uneven key spacing: scale to the segment's duration.
        let (dt_in, dt_out) = (
            prev.map_or(0.0, |q| k.time - q.time),
            next.map_or(0.0, |q| q.time - k.time),
        );
        if prev.is_none() || next.is_none() || self.timing == Timing::ConstantSpeed {
            return m;
        }
        let side = if incoming { dt_in } else { dt_out };
        m * (2.0 * side / (dt_in + dt_out))
    }

    /// Squad between the rotations of keys `s` and `s + 1`.
    fn squad(&self, s: usize, u: f32) -> Quat {
        let q = self.aligned_rotations();
        // End keys mirror their one neighbour, which makes their control the key itself.
        let inner = |i: usize| {
            let qi = q[i];
            if i == 0 || i + 1 == q.len() {
                return qi;
            }
            let (prev, next) = (q[i - 1], q[i + 1]);
            let inv = qi.inverse();
            let l = log(inv * next) + log(inv * prev);
            (qi * exp(-l / 4.0)).normalize()
        };
        let (a, b) = (q[s], q[s + 1]);
        let (sa, sb) = (inner(s), inner(s + 1));
        a.slerp(b, u)
            .slerp(sa.slerp(sb, u), 2.0 * u * (1.0 - u))
            .normalize()
    }

    /// Each key's rotation, on the hemisphere of the one before.
    fn aligned_rotations(&self) -> Vec<Quat> {
        let mut out: Vec<Quat> = Vec::with_capacity(self.keys.len());
        for k in &self.keys {
            let mut q = rotation_of(k);
            if out.last().is_some_and(|p| p.dot(q) < 0.0) {
                q = -q;
            }
            out.push(q);
        }
        out
    }
}

/// A key's rotation (look-at keys aimed from their position).
fn rotation_of(k: &PathKey) -> Quat {
    match k.aim {
        Aim::Rotation(q) => q.normalize(),
        Aim::LookAt { target, roll } => look_at(k.position, target, roll),
    }
}

/// The rotation of a camera at `eye` looking at `target` (up +Y), rolled by `roll`.
pub fn look_at(eye: Vec3, target: Vec3, roll: f32) -> Quat {
    let forward = (target - eye).try_normalize().unwrap_or(Vec3::NEG_Z);
    let up = if forward.cross(Vec3::Y).length_squared() < 1e-8 {
        Vec3::Z
    } else {
        Vec3::Y
    };
    let right = forward.cross(up).normalize();
    let up = right.cross(forward);
    let base = Quat::from_mat3(&glam::Mat3::from_cols(right, up, -forward));
    (base * Quat::from_rotation_z(-roll)).normalize()
}

/// Logarithm of a unit quaternion, as a pure quaternion's vector part.
fn log(q: Quat) -> Vec3 {
    let v = Vec3::new(q.x, q.y, q.z);
    let s = v.length();
    if s < 1e-7 {
        return Vec3::ZERO;
    }
    v / s * s.atan2(q.w)
}

/// Exponential of a pure quaternion given by its vector part.
fn exp(v: Vec3) -> Quat {
    let a = v.length();
    if a < 1e-7 {
        return Quat::IDENTITY;
    }
    let s = a.sin() / a;
    Quat::from_xyzw(v.x * s, v.y * s, v.z * s, a.cos())
}
