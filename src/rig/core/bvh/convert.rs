//! BVH clip ⇄ [`Skeleton`] + per-frame [`Pose`]s.
//!
//! * Each BVH joint becomes a skeleton joint with rest translation `OFFSET · scale` and no
//!   rest rotation; each End Site becomes a leaf joint named `<parent>_End` (`_End2`, … for
//!   further ones), placed right after its parent.
//! * A frame's local transform of a joint is `T((OFFSET + position channels) · scale) · R`,
//!   where `R` composes the rotation channels in the order listed, as intrinsic rotations:
//!   `Zrotation Xrotation Yrotation` gives `R = Rz·Rx·Ry` (degrees converted to radians). This
//!   follows the BVH description the format's readers agree on (root translation = offset plus
//!   channel data); Blender and assimp *replace* the offset instead, which differs only for a
//!   non-zero root `OFFSET`.
//! * [`BvhRig::frame_values`] solves the channels back from a pose: three distinct rotation
//!   axes via the matching [`EulerOrder`], a single axis by its twist angle; other channel
//!   sets are reported as unsupported.

use glam::{Quat, Vec3};

use super::super::euler::EulerOrder;
use super::super::skeleton::{Joint, JointTransform, Pose, PoseClip, Skeleton};
use super::error::BvhError;
use super::model::{Axis, Bvh, Channel};

/// A skeleton built from a BVH hierarchy, with the index map between the two.
#[derive(Debug, Clone, PartialEq)]
pub struct BvhRig {
    /// The skeleton (BVH joints and End Sites).
    pub skeleton: Skeleton,
    /// For each BVH joint, its skeleton joint.
    pub joint_of: Vec<usize>,
    /// Factor from file units to skeleton units (e.g. 0.01 for centimetres to metres).
    pub scale: f32,
}

/// The skeleton name of a joint's `k`-th End Site (0-based): `Head_End`, `Head_End2`, …
///
/// ```
/// use bevy_walkthrough::rig::bvh::convert::end_site_name;
/// assert_eq!(end_site_name("Head", 0), "Head_End");
/// assert_eq!(end_site_name("Head", 1), "Head_End2");
/// ```
pub fn end_site_name(joint: &str, k: usize) -> String {
    if k == 0 {
        format!("{joint}_End")
    } else {
        format!("{joint}_End{}", k + 1)
    }
}

/// Builds the skeleton of a clip, scaling lengths by `scale`.
///
/// ```
/// use bevy_walkthrough::rig::bvh::{convert::to_rig, parse};
/// let bvh = parse(b"HIERARCHY ROOT Hips { OFFSET 0 90 0 CHANNELS 1 Yrotation \
///     End Site { OFFSET 0 10 0 } } MOTION Frames: 1 Frame Time: 0.1 90").unwrap();
/// let rig = to_rig(&bvh, 0.01).unwrap();
/// assert_eq!(rig.skeleton.joints()[1].name, "Hips_End");
/// let pose = rig.pose(&bvh, 0).unwrap();
/// assert!((pose.translations[0].y - 0.9).abs() < 1e-6);
/// ```
pub fn to_rig(bvh: &Bvh, scale: f32) -> Result<BvhRig, BvhError> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(BvhError::InvalidClip(format!(
            "scale {scale} is not positive"
        )));
    }
    let mut joints = Vec::new();
    let mut joint_of = Vec::with_capacity(bvh.joints.len());
    for (j, bj) in bvh.joints.iter().enumerate() {
        let parent = match bj.parent {
            Some(p) if p < j => Some(joint_of[p]),
            Some(p) => {
                return Err(BvhError::InvalidClip(format!(
                    "joint {j} has parent {p} after it"
                )));
            }
            None => None,
        };
        joint_of.push(joints.len());
        joints.push(Joint::new(
            bj.name.clone(),
            parent,
            JointTransform::from_translation(bj.offset * scale),
        ));
        let me = joints.len() - 1;
        for (k, &e) in bj.end_sites.iter().enumerate() {
            joints.push(Joint::new(
                end_site_name(&bj.name, k),
                Some(me),
                JointTransform::from_translation(e * scale),
            ));
        }
    }
    let skeleton = Skeleton::new(joints).map_err(|e| BvhError::InvalidClip(e.to_string()))?;
    Ok(BvhRig {
        skeleton,
        joint_of,
        scale,
    })
}

/// The translation and rotation that a joint's channel values describe.
///
/// ```
/// use bevy_walkthrough::rig::bvh::{convert::channel_transform, model::{Axis, Channel}};
/// use glam::{Quat, Vec3};
/// let channels = [Channel::Rotation(Axis::Z), Channel::Position(Axis::Y), Channel::Rotation(Axis::X)];
/// let (t, r) = channel_transform(&channels, &[90.0, 2.0, 90.0]);
/// assert_eq!(t, Vec3::new(0.0, 2.0, 0.0));
/// let expected = Quat::from_rotation_z(90f32.to_radians()) * Quat::from_rotation_x(90f32.to_radians());
/// assert!((r - expected).length() < 1e-6);
/// ```
pub fn channel_transform(channels: &[Channel], values: &[f32]) -> (Vec3, Quat) {
    let mut t = Vec3::ZERO;
    let mut r = Quat::IDENTITY;
    for (c, &v) in channels.iter().zip(values) {
        match c {
            Channel::Position(a) => t[a.index()] += v,
            Channel::Rotation(a) => r *= Quat::from_axis_angle(a.unit(), v.to_radians()),
        }
    }
    (t, r.normalize())
}

impl BvhRig {
    /// The pose of frame `frame`; `None` if the frame does not exist or the clip has another
    /// joint count than the one this rig was built from.
    pub fn pose(&self, bvh: &Bvh, frame: usize) -> Option<Pose> {
        if bvh.joints.len() != self.joint_of.len() {
            return None;
        }
        let values = bvh.frame(frame)?;
        let mut pose = self.skeleton.rest_pose();
        let mut at = 0;
        for (j, bj) in bvh.joints.iter().enumerate() {
            let vals = values.get(at..at + bj.channels.len())?;
            at += bj.channels.len();
            let (t, r) = channel_transform(&bj.channels, vals);
            let s = self.joint_of[j];
            pose.translations[s] = (bj.offset + t) * self.scale;
            pose.rotations[s] = r;
        }
        Some(pose)
    }

    /// Every frame as a pose.
    pub fn clip(&self, bvh: &Bvh) -> PoseClip {
        PoseClip {
            frame_time: bvh.frame_time,
            poses: (0..bvh.frame_count)
                .filter_map(|f| self.pose(bvh, f))
                .collect(),
        }
    }

    /// Channel values (one frame) that reproduce `pose`; angles are kept near `reference`
    /// (a frame of the same clip) where given.
    ///
    /// ```
    /// use bevy_walkthrough::rig::bvh::{convert::to_rig, parse};
    /// let bvh = parse(b"HIERARCHY ROOT a { OFFSET 1 0 0 CHANNELS 4 Xposition Zrotation \
    ///     Xrotation Yrotation } MOTION Frames: 1 Frame Time: 0.1 5 10 20 370").unwrap();
    /// let rig = to_rig(&bvh, 1.0).unwrap();
    /// let values = rig.frame_values(&bvh, &rig.pose(&bvh, 0).unwrap(), bvh.frame(0)).unwrap();
    /// for (a, b) in values.iter().zip(bvh.frame(0).unwrap()) {
    ///     assert!((a - b).abs() < 1e-3, "{a} vs {b}");
    /// }
    /// ```
    pub fn frame_values(
        &self,
        bvh: &Bvh,
        pose: &Pose,
        reference: Option<&[f32]>,
    ) -> Result<Vec<f32>, BvhError> {
        if bvh.joints.len() != self.joint_of.len() || pose.len() != self.skeleton.len() {
            return Err(BvhError::InvalidClip(
                "pose, rig and clip do not match".into(),
            ));
        }
        let mut out = Vec::with_capacity(bvh.channel_count());
        for (j, bj) in bvh.joints.iter().enumerate() {
            let s = self.joint_of[j];
            let local_t = pose.translations[s] / self.scale - bj.offset;
            let axes: Vec<Axis> = bj
                .channels
                .iter()
                .filter_map(|c| {
                    if let Channel::Rotation(a) = c {
                        Some(*a)
                    } else {
                        None
                    }
                })
                .collect();
            let start = out.len();
            let near = reference.and_then(|r| r.get(start..start + bj.channels.len()));
            let angles = solve_rotation(
                &bj.name,
                &axes,
                pose.rotations[s],
                rotation_reference(&bj.channels, near),
            )?;
            let (mut angle, mut used) = (angles.into_iter(), [false; 3]);
            for c in &bj.channels {
                out.push(match c {
                    Channel::Rotation(_) => angle.next().unwrap_or(0.0),
                    Channel::Position(a) if !used[a.index()] => {
                        used[a.index()] = true;
                        local_t[a.index()]
                    }
                    Channel::Position(_) => 0.0,
                });
            }
        }
        Ok(out)
    }
}

/// The rotation values (degrees) among a joint's reference channel values.
fn rotation_reference(channels: &[Channel], values: Option<&[f32]>) -> Option<Vec<f32>> {
    let values = values?;
    Some(
        channels
            .iter()
            .zip(values)
            .filter(|(c, _)| matches!(c, Channel::Rotation(_)))
            .map(|(_, &v)| v)
            .collect(),
    )
}

/// Degrees about `axes` (in order) whose composition is `q`.
fn solve_rotation(
    joint: &str,
    axes: &[Axis],
    q: Quat,
    reference: Option<Vec<f32>>,
) -> Result<Vec<f32>, BvhError> {
    match axes {
        [] => Ok(Vec::new()),
        [a] => {
            let along = q.xyz().dot(a.unit());
            let mut deg = (2.0 * along.atan2(q.w)).to_degrees();
            if let Some(r) = reference.as_ref().and_then(|r| r.first()) {
                deg += ((r - deg) / 360.0).round() * 360.0;
            }
            Ok(vec![deg])
        }
        [a, b, c] => {
            let unsupported = || BvhError::UnsupportedChannels {
                joint: joint.into(),
                channels: letters(axes),
            };
            let order =
                EulerOrder::from_axes([a.index(), b.index(), c.index()]).ok_or_else(unsupported)?;
            let angles = match reference.filter(|r| r.len() == 3) {
                Some(r) => order.to_euler_near(q, Vec3::new(r[0], r[1], r[2]).map(f32::to_radians)),
                None => order.to_euler(q),
            };
            Ok(angles.to_array().map(f32::to_degrees).to_vec())
        }
        _ => Err(BvhError::UnsupportedChannels {
            joint: joint.into(),
            channels: letters(axes),
        }),
    }
}

fn letters(axes: &[Axis]) -> String {
    axes.iter().map(|a| a.letter()).collect()
}

#[cfg(test)]
mod tests {
    use super::super::parse::parse;
    use super::*;

    const ARM: &[u8] = b"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition \
        Zrotation Xrotation Yrotation\n JOINT Arm\n {\n  OFFSET 2 0 0\n  CHANNELS 3 Zrotation Yrotation Xrotation\n\
          End Site\n  {\n   OFFSET 0 3 0\n  }\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n\
        0 0 0 0 0 0 0 0 0\n1 2 3 90 0 0 0 0 90\n";

    #[test]
    fn end_sites_become_leaf_joints_after_their_parent() {
        let rig = to_rig(&parse(ARM).unwrap(), 1.0).unwrap();
        let names: Vec<_> = rig
            .skeleton
            .joints()
            .iter()
            .map(|j| j.name.as_str())
            .collect();
        assert_eq!(names, ["Hips", "Arm", "Arm_End"]);
        assert_eq!(rig.joint_of, vec![0, 1]);
        assert_eq!(rig.skeleton.joints()[2].parent, Some(1));
    }

    #[test]
    fn channels_compose_in_listed_order() {
        let bvh = parse(ARM).unwrap();
        let rig = to_rig(&bvh, 1.0).unwrap();
        let p = rig.skeleton.model_positions(&rig.pose(&bvh, 1).unwrap());
        // Root at (1,2,3) turned 90° about Z: the arm offset +X points to +Y.
        assert!(
            (p[1] - Vec3::new(1.0, 4.0, 3.0)).length() < 1e-5,
            "{}",
            p[1]
        );
        // Arm turns 90° about its X, then the root's Z: end site +Y → +Z → stays +Z.
        assert!(
            (p[2] - Vec3::new(1.0, 4.0, 6.0)).length() < 1e-5,
            "{}",
            p[2]
        );
    }

    #[test]
    fn unsupported_channel_sets_are_reported() {
        let bvh = parse(
            b"HIERARCHY ROOT a { OFFSET 0 0 0 CHANNELS 2 Zrotation Zrotation } \
            MOTION Frames: 1 Frame Time: 1 10 20",
        )
        .unwrap();
        let rig = to_rig(&bvh, 1.0).unwrap();
        let pose = rig.pose(&bvh, 0).unwrap();
        assert!(pose.rotations[0].angle_between(Quat::from_rotation_z(30f32.to_radians())) < 1e-5);
        assert!(matches!(
            rig.frame_values(&bvh, &pose, None),
            Err(BvhError::UnsupportedChannels { .. })
        ));
    }

    #[test]
    fn single_axis_channels_solve_by_twist() {
        let bvh = parse(
            b"HIERARCHY ROOT a { OFFSET 0 0 0 CHANNELS 1 Yrotation } \
            MOTION Frames: 1 Frame Time: 1 -135",
        )
        .unwrap();
        let rig = to_rig(&bvh, 1.0).unwrap();
        let v = rig
            .frame_values(&bvh, &rig.pose(&bvh, 0).unwrap(), None)
            .unwrap();
        assert!((v[0] + 135.0).abs() < 1e-3);
    }
}
