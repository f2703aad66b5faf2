//! A [`Skeleton`] and its [`PoseClip`] as a new BVH clip, for clips that did not come from a
//! BVH file (procedural or glTF clips), so that they too can be written back.
//!
//! Stages:
//! 1. **Hierarchy**: joints in depth-first order from each root (children by index). A leaf
//!    named as [`end_site_name`] names its parent's End Sites (`Head_End`, `Head_End2`, …)
//!    becomes that End Site; every other joint is a `JOINT` with three rotation channels in the
//!    chosen [`EulerOrder`], and roots also get `Xposition Yposition Zposition` first.
//!    `OFFSET` is the rest translation divided by the scale.
//! 2. **Motion**: each pose is mapped onto the BVH layout and solved channel by channel with
//!    [`BvhRig::frame_values`], every frame near the previous one, so angles stay continuous.
//!
//! What BVH cannot hold is dropped: rest rotations (a pose's rotations are absolute local
//! rotations, so forward kinematics is unchanged), rest scale, and the translation of
//! non-root joints away from rest.

use super::super::euler::EulerOrder;
use super::super::skeleton::{Pose, PoseClip, Skeleton};
use super::convert::{BvhRig, end_site_name, to_rig};
use super::error::BvhError;
use super::model::{Axis, Bvh, BvhJoint, Channel};

/// A clip of `skeleton` as BVH, with the rig that maps poses onto it.
///
/// `scale` is the factor from file units to skeleton units (as for [`to_rig`]): pass 0.01 to
/// write centimetres from a skeleton in metres.
///
/// ```
/// use bevy_walkthrough::rig::bvh::{export::from_poses, parse, write};
/// use bevy_walkthrough::rig::euler::EulerOrder;
/// use bevy_walkthrough::rig::skeleton::{Joint, JointTransform, PoseClip, Skeleton};
/// use glam::{Quat, Vec3};
/// let s = Skeleton::new(vec![
///     Joint::new("Hips", None, JointTransform::from_translation(Vec3::Y)),
///     Joint::new("Hips_End", Some(0), JointTransform::from_translation(Vec3::Y)),
/// ]).unwrap();
/// let mut pose = s.rest_pose();
/// pose.rotations[0] = Quat::from_rotation_y(0.5);
/// let clip = PoseClip { frame_time: 0.1, poses: vec![pose.clone()] };
/// let (bvh, rig) = from_poses(&s, &clip, 1.0, EulerOrder::ZXY).unwrap();
/// assert_eq!(bvh.joints.len(), 1); // Hips_End became an End Site
/// let back = rig.pose(&bvh, 0).unwrap();
/// assert!(back.rotations[0].angle_between(pose.rotations[0]) < 1e-5);
/// assert_eq!(parse(write(&bvh).unwrap().as_bytes()).unwrap(), bvh);
/// ```
pub fn from_poses(
    skeleton: &Skeleton,
    clip: &PoseClip,
    scale: f32,
    order: EulerOrder,
) -> Result<(Bvh, BvhRig), BvhError> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(BvhError::InvalidClip(format!(
            "scale {scale} is not positive"
        )));
    }
    let layout = Layout::of(skeleton);
    let mut bvh = Bvh {
        joints: layout.joints(skeleton, scale, order),
        frame_time: clip.frame_time,
        frame_count: 0,
        frames: Vec::new(),
    };
    let rig = to_rig(&bvh, scale)?;
    let source_of = layout.rig_sources(&rig);
    let mut previous: Option<Vec<f32>> = None;
    for pose in &clip.poses {
        let mapped = map_pose(skeleton, pose, &source_of);
        let values = rig.frame_values(&bvh, &mapped, previous.as_deref())?;
        bvh.frames.extend_from_slice(&values);
        bvh.frame_count += 1;
        previous = Some(values);
    }
    bvh.validate()?;
    Ok((bvh, rig))
}

/// Which skeleton joints become BVH joints (depth-first) and which become End Sites.
struct Layout {
    /// Skeleton joint of each BVH joint, in BVH order.
    joints: Vec<usize>,
    /// End Site leaves of each BVH joint (skeleton indices).
    end_sites: Vec<Vec<usize>>,
}

impl Layout {
    fn of(skeleton: &Skeleton) -> Self {
        let mut layout = Self {
            joints: Vec::new(),
            end_sites: Vec::new(),
        };
        let mut stack: Vec<usize> = skeleton.roots().into_iter().rev().collect();
        while let Some(j) = stack.pop() {
            let children = skeleton.children(j);
            let name = &skeleton.joints()[j].name;
            let (sites, joints): (Vec<usize>, Vec<usize>) = children.iter().partition(|&&c| {
                skeleton.children(c).is_empty()
                    && (0..children.len())
                        .any(|k| skeleton.joints()[c].name == end_site_name(name, k))
            });
            layout.joints.push(j);
            layout.end_sites.push(sites);
            stack.extend(joints.into_iter().rev());
        }
        layout
    }

    fn joints(&self, skeleton: &Skeleton, scale: f32, order: EulerOrder) -> Vec<BvhJoint> {
        let bvh_index = |s: usize| self.joints.iter().position(|&j| j == s);
        let rotations = order
            .axes()
            .map(|a| Channel::Rotation([Axis::X, Axis::Y, Axis::Z][a]));
        self.joints
            .iter()
            .zip(&self.end_sites)
            .map(|(&j, sites)| {
                let joint = &skeleton.joints()[j];
                let parent = joint.parent.and_then(bvh_index);
                let mut channels = Vec::with_capacity(6);
                if parent.is_none() {
                    channels.extend([Axis::X, Axis::Y, Axis::Z].map(Channel::Position));
                }
                channels.extend(rotations);
                BvhJoint {
                    name: joint.name.clone(),
                    parent,
                    offset: joint.rest.translation / scale,
                    channels,
                    end_sites: sites
                        .iter()
                        .map(|&s| skeleton.joints()[s].rest.translation / scale)
                        .collect(),
                }
            })
            .collect()
    }

    /// For each joint of the rig's skeleton, the source skeleton joint it stands for.
    fn rig_sources(&self, rig: &BvhRig) -> Vec<usize> {
        let mut out = vec![0; rig.skeleton.len()];
        for (b, &j) in self.joints.iter().enumerate() {
            let r = rig.joint_of[b];
            out[r] = j;
            for (k, &site) in self.end_sites[b].iter().enumerate() {
                out[r + 1 + k] = site;
            }
        }
        out
    }
}

/// `pose` of `skeleton` re-indexed for the rig (`source_of[rig joint] = skeleton joint`).
fn map_pose(skeleton: &Skeleton, pose: &Pose, source_of: &[usize]) -> Pose {
    let pick = |s: usize| skeleton.local_transform(pose, s);
    Pose {
        translations: source_of.iter().map(|&s| pick(s).translation).collect(),
        rotations: source_of.iter().map(|&s| pick(s).rotation).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::super::super::skeleton::{Joint, JointTransform};
    use super::*;
    use glam::{Quat, Vec3};

    fn branching() -> Skeleton {
        // Listed out of depth-first order on purpose.
        Skeleton::new(vec![
            Joint::new("root", None, JointTransform::from_translation(Vec3::Y)),
            Joint::new("left", Some(0), JointTransform::from_translation(Vec3::X)),
            Joint::new("right", Some(0), JointTransform::from_translation(-Vec3::X)),
            Joint::new(
                "left_End",
                Some(1),
                JointTransform::from_translation(Vec3::X),
            ),
            Joint::new(
                "tip",
                Some(2),
                JointTransform {
                    rotation: Quat::from_rotation_z(0.3),
                    ..JointTransform::from_translation(-Vec3::X)
                },
            ),
        ])
        .unwrap()
    }

    #[test]
    fn layout_is_depth_first_with_named_end_sites() {
        let (bvh, rig) = from_poses(
            &branching(),
            &PoseClip {
                frame_time: 0.5,
                poses: vec![],
            },
            0.5,
            EulerOrder::XYZ,
        )
        .unwrap();
        let names: Vec<&str> = bvh.joints.iter().map(|j| j.name.as_str()).collect();
        assert_eq!(names, ["root", "left", "right", "tip"]);
        assert_eq!(bvh.joints[1].end_sites, vec![Vec3::new(2.0, 0.0, 0.0)]);
        assert_eq!(bvh.joints[0].channels.len(), 6);
        assert_eq!(bvh.joints[3].channels.len(), 3);
        assert_eq!(rig.skeleton.len(), 5);
    }

    #[test]
    fn poses_survive_the_conversion_in_every_order() {
        let s = branching();
        let mut a = s.rest_pose();
        a.translations[0] = Vec3::new(0.3, 1.2, -0.4);
        a.rotations[0] = Quat::from_euler(glam::EulerRot::YXZ, 0.4, -0.2, 0.1);
        a.rotations[4] = Quat::from_rotation_x(2.8);
        let mut b = a.clone();
        b.rotations[2] = Quat::from_rotation_y(-3.0);
        let clip = PoseClip {
            frame_time: 1.0 / 30.0,
            poses: vec![a, b],
        };
        for order in EulerOrder::ALL {
            let (bvh, rig) = from_poses(&s, &clip, 0.01, order).unwrap();
            for (f, pose) in clip.poses.iter().enumerate() {
                let back = rig.pose(&bvh, f).unwrap();
                let (p, q) = (s.model_positions(pose), rig.skeleton.model_positions(&back));
                for name in ["root", "left_End", "tip"] {
                    let (i, k) = (s.find(name).unwrap(), rig.skeleton.find(name).unwrap());
                    assert!((p[i] - q[k]).length() < 1e-4, "{order:?} {name}");
                }
            }
        }
        assert!(from_poses(&s, &clip, 0.0, EulerOrder::XYZ).is_err());
    }
}
