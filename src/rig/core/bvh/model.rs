//! The in-memory form of a BVH file: joints in declaration (depth-first) order, their channels,
//! and the motion as one flat `f32` array of `frame_count × channel_count` values.
//!
//! Channel values are stored exactly as the file gives them (degrees for rotations, file units
//! for positions), so a clip written back with [`write`](super::write::write()) parses to an
//! equal value.

use glam::Vec3;

use super::error::BvhError;

/// A coordinate axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// X.
    X,
    /// Y.
    Y,
    /// Z.
    Z,
}

impl Axis {
    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The unit vector along the axis.
    pub fn unit(self) -> Vec3 {
        Vec3::AXES[self.index()]
    }

    /// `'X'`, `'Y'` or `'Z'`.
    pub fn letter(self) -> char {
        ['X', 'Y', 'Z'][self.index()]
    }
}

/// One BVH channel: a translation or a rotation (degrees) about an axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// `Xposition`, `Yposition` or `Zposition`.
    Position(Axis),
    /// `Xrotation`, `Yrotation` or `Zrotation` (degrees).
    Rotation(Axis),
}

impl Channel {
    /// The name as BVH writes it, e.g. `"Zrotation"`.
    ///
    /// ```
    /// use bevy_walkthrough::rig::bvh::model::{Axis, Channel};
    /// assert_eq!(Channel::Rotation(Axis::Z).name(), "Zrotation");
    /// assert_eq!(Channel::from_name("xPOSITION"), Some(Channel::Position(Axis::X)));
    /// ```
    pub fn name(self) -> &'static str {
        const NAMES: [&str; 6] = [
            "Xposition",
            "Yposition",
            "Zposition",
            "Xrotation",
            "Yrotation",
            "Zrotation",
        ];
        match self {
            Channel::Position(a) => NAMES[a.index()],
            Channel::Rotation(a) => NAMES[3 + a.index()],
        }
    }

    /// Parses a channel name, ignoring ASCII case.
    pub fn from_name(name: &str) -> Option<Self> {
        let lower = name.to_ascii_lowercase();
        let (axis, kind) = lower.split_at_checked(1)?;
        let axis = match axis {
            "x" => Axis::X,
            "y" => Axis::Y,
            "z" => Axis::Z,
            _ => return None,
        };
        match kind {
            "position" => Some(Channel::Position(axis)),
            "rotation" => Some(Channel::Rotation(axis)),
            _ => None,
        }
    }
}

/// A joint (`ROOT` or `JOINT`) of the hierarchy.
#[derive(Debug, Clone, PartialEq)]
pub struct BvhJoint {
    /// The joint name.
    pub name: String,
    /// Parent joint index; `None` for a `ROOT`.
    pub parent: Option<usize>,
    /// `OFFSET`: the joint's position in its parent's frame at rest.
    pub offset: Vec3,
    /// `CHANNELS`, in the order their values appear in each frame.
    pub channels: Vec<Channel>,
    /// Offsets of this joint's `End Site` blocks (usually zero or one).
    pub end_sites: Vec<Vec3>,
}

/// A parsed BVH clip.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    /// Joints in declaration order (depth-first, parents first).
    pub joints: Vec<BvhJoint>,
    /// Seconds per frame (`Frame Time:`).
    pub frame_time: f32,
    /// Number of frames (rows actually read).
    pub frame_count: usize,
    /// All channel values, frame after frame.
    pub frames: Vec<f32>,
}

impl Bvh {
    /// Total channels per frame.
    ///
    /// ```
    /// let bvh = bevy_walkthrough::rig::bvh::parse(b"HIERARCHY ROOT a { OFFSET 0 0 0 \
    ///     CHANNELS 3 Zrotation Xrotation Yrotation } MOTION Frames: 1 Frame Time: 0.1 1 2 3").unwrap();
    /// assert_eq!(bvh.channel_count(), 3);
    /// assert_eq!(bvh.frame(0), Some(&[1.0, 2.0, 3.0][..]));
    /// ```
    pub fn channel_count(&self) -> usize {
        self.joints.iter().map(|j| j.channels.len()).sum()
    }

    /// For each joint, the index of its first channel within a frame.
    pub fn channel_offsets(&self) -> Vec<usize> {
        let mut next = 0;
        self.joints
            .iter()
            .map(|j| {
                let at = next;
                next += j.channels.len();
                at
            })
            .collect()
    }

    /// The values of frame `index`.
    pub fn frame(&self, index: usize) -> Option<&[f32]> {
        let n = self.channel_count();
        let start = index.checked_mul(n)?;
        if index >= self.frame_count {
            return None;
        }
        self.frames.get(start..start + n)
    }

    /// The values of frame `index`, mutably.
    pub fn frame_mut(&mut self, index: usize) -> Option<&mut [f32]> {
        let n = self.channel_count();
        let start = index.checked_mul(n)?;
        if index >= self.frame_count {
            return None;
        }
        self.frames.get_mut(start..start + n)
    }

    /// Number of `End Site` blocks.
    pub fn end_site_count(&self) -> usize {
        self.joints.iter().map(|j| j.end_sites.len()).sum()
    }

    /// Indices of the `ROOT` joints.
    pub fn roots(&self) -> Vec<usize> {
        (0..self.joints.len())
            .filter(|&j| self.joints[j].parent.is_none())
            .collect()
    }

    /// Index of the first joint called `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Clip length in seconds, `(frames - 1) · frame_time`.
    pub fn duration(&self) -> f32 {
        self.frame_count.saturating_sub(1) as f32 * self.frame_time
    }

    /// Checks what [`write`](super::write::write()) needs for an exact round trip: depth-first
    /// joint order, writable names, finite values, a positive frame time and a consistent frame
    /// array.
    ///
    /// ```
    /// let mut bvh = bevy_walkthrough::rig::bvh::parse(b"HIERARCHY ROOT a { OFFSET 0 0 0 } \
    ///     MOTION Frames: 0 Frame Time: 0.1").unwrap();
    /// assert!(bvh.validate().is_ok());
    /// bvh.joints[0].name = "two\nlines".into();
    /// assert!(bvh.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<(), BvhError> {
        let invalid = |msg: String| Err(BvhError::InvalidClip(msg));
        if !(self.frame_time.is_finite() && self.frame_time > 0.0) {
            return invalid(format!("frame time {} is not positive", self.frame_time));
        }
        let n = self.channel_count();
        if n == 0 && self.frame_count > 0 {
            return invalid("frames without channels".into());
        }
        if Some(self.frames.len()) != self.frame_count.checked_mul(n) {
            return invalid(format!(
                "{} values for {} frames of {n} channels",
                self.frames.len(),
                self.frame_count
            ));
        }
        if let Some(i) = self.frames.iter().position(|v| !v.is_finite()) {
            return invalid(format!("value {i} is not finite"));
        }
        if self.joints.is_empty() {
            return invalid("no joints".into());
        }
        check_depth_first(&self.joints)?;
        for j in &self.joints {
            if !writable_name(&j.name) {
                return invalid(format!("joint name {:?} cannot be written", j.name));
            }
            if !j.offset.is_finite() || j.end_sites.iter().any(|e| !e.is_finite()) {
                return invalid(format!("joint {:?} has a non-finite offset", j.name));
            }
        }
        Ok(())
    }
}

/// A name survives writing and re-parsing: non-empty, single spaces, no braces or controls.
fn writable_name(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with(' ')
        && !name.ends_with(' ')
        && !name.contains("  ")
        && name
            .chars()
            .all(|c| c == ' ' || !(c.is_whitespace() || c.is_control() || c == '{' || c == '}'))
}

/// Joints must be in depth-first order: each parent is on the current ancestor path.
fn check_depth_first(joints: &[BvhJoint]) -> Result<(), BvhError> {
    let mut path: Vec<usize> = Vec::new();
    for (i, j) in joints.iter().enumerate() {
        match j.parent {
            None => path.clear(),
            Some(p) => {
                while path.last().is_some_and(|&top| top != p) {
                    path.pop();
                }
                if path.is_empty() {
                    return Err(BvhError::InvalidClip(format!(
                        "joint {i} ({:?}) is not in depth-first order after its parent",
                        j.name
                    )));
                }
            }
        }
        path.push(i);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joint(name: &str, parent: Option<usize>, channels: usize) -> BvhJoint {
        BvhJoint {
            name: name.into(),
            parent,
            offset: Vec3::ZERO,
            channels: vec![Channel::Rotation(Axis::X); channels],
            end_sites: vec![],
        }
    }

    #[test]
    fn depth_first_order_is_checked() {
        let ok = [
            joint("a", None, 0),
            joint("b", Some(0), 0),
            joint("c", Some(1), 0),
            joint("d", Some(0), 0),
        ];
        assert!(check_depth_first(&ok).is_ok());
        let bad = [
            joint("a", None, 0),
            joint("b", Some(0), 0),
            joint("c", Some(0), 0),
            joint("d", Some(1), 0),
        ];
        assert!(check_depth_first(&bad).is_err());
    }

    #[test]
    fn frames_index_by_channel_count() {
        let bvh = Bvh {
            joints: vec![joint("a", None, 2), joint("b", Some(0), 1)],
            frame_time: 0.1,
            frame_count: 2,
            frames: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
        };
        assert_eq!(bvh.channel_offsets(), vec![0, 2]);
        assert_eq!(bvh.frame(1), Some(&[4.0, 5.0, 6.0][..]));
        assert_eq!(bvh.frame(2), None);
        assert!(bvh.validate().is_ok());
    }

    #[test]
    fn names_that_would_not_round_trip_are_rejected() {
        assert!(writable_name("Left Arm"));
        assert!(
            !writable_name("a  b")
                && !writable_name(" a")
                && !writable_name("a{")
                && !writable_name("")
        );
        assert!(!writable_name("tab\there"));
    }
}
