//! The rig model of paper III.D: a virtual skeleton, its skin and its controllers (pure).
//!
//! * [`Skeleton`]: joints with a name, an optional parent and a rest local transform
//!   (translation, rotation, scale). Joints may come in any order (glTF skins list them
//!   freely); construction checks the parents and computes a parent-first evaluation order,
//!   rejecting cycles.
//! * [`Pose`]: per-joint local translations and rotations (scale comes from the rest
//!   transform). [`PoseClip`] is a uniformly sampled sequence of poses.
//! * Forward kinematics: [`Skeleton::model_transforms`] composes local transforms
//!   parent-first, `model[j] = model[parent] · T(t) · R(r) · S(s)` (column vectors).
//! * [`Skin`]: inverse bind matrices and per-vertex joint indices/weights, with linear blend
//!   skinning of positions on the CPU (used by tests and picking proxies).
//! * [`Controller`]: a named handle that drives one joint or a chain of joints.

use glam::{Mat4, Quat, Vec3};
use thiserror::Error;

/// A joint's local transform relative to its parent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointTransform {
    /// Translation in the parent's space.
    pub translation: Vec3,
    /// Rotation applied after scale, before translation.
    pub rotation: Quat,
    /// Scale along the joint's own axes.
    pub scale: Vec3,
}

impl Default for JointTransform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl JointTransform {
    /// No translation, rotation or scale.
    pub const IDENTITY: Self = Self {
        translation: Vec3::ZERO,
        rotation: Quat::IDENTITY,
        scale: Vec3::ONE,
    };

    /// A pure translation.
    ///
    /// ```
    /// use bevy_walkthrough::rig::skeleton::JointTransform;
    /// use glam::Vec3;
    /// let t = JointTransform::from_translation(Vec3::Y);
    /// assert_eq!(t.to_mat4().transform_point3(Vec3::ZERO), Vec3::Y);
    /// ```
    pub fn from_translation(translation: Vec3) -> Self {
        Self {
            translation,
            ..Self::IDENTITY
        }
    }

    /// The matrix `T · R · S`.
    pub fn to_mat4(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }
}

/// One joint of a skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The joint's name (used for retargeting by name); need not be unique.
    pub name: String,
    /// Index of the parent joint, `None` for a root.
    pub parent: Option<usize>,
    /// The rest (bind) local transform.
    pub rest: JointTransform,
}

impl Joint {
    /// A joint with a name, a parent and a rest transform.
    ///
    /// ```
    /// use bevy_walkthrough::rig::skeleton::{Joint, JointTransform};
    /// let j = Joint::new("Hips", None, JointTransform::IDENTITY);
    /// assert_eq!(j.name, "Hips");
    /// ```
    pub fn new(name: impl Into<String>, parent: Option<usize>, rest: JointTransform) -> Self {
        Self {
            name: name.into(),
            parent,
            rest,
        }
    }
}

/// Why a skeleton, skin or clip is invalid.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SkeletonError {
    /// A parent index outside the joint list.
    #[error("joint {joint} names parent {parent}, but there are only {count} joints")]
    ParentOutOfRange {
        /// The joint.
        joint: usize,
        /// Its parent index.
        parent: usize,
        /// Number of joints.
        count: usize,
    },
    /// The parent links form a cycle.
    #[error("joint {joint} is its own ancestor")]
    Cycle {
        /// A joint on the cycle.
        joint: usize,
    },
    /// A skin refers to a joint that does not exist, or has a mismatched array.
    #[error("invalid skin: {0}")]
    InvalidSkin(String),
    /// A pose or frame index that does not fit the skeleton or clip.
    #[error("pose mismatch: {0}")]
    PoseMismatch(String),
}

/// A joint hierarchy with rest transforms.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    joints: Vec<Joint>,
    order: Vec<usize>,
}

impl Skeleton {
    /// Builds a skeleton, checking parents and computing a parent-first order.
    ///
    /// ```
    /// use bevy_walkthrough::rig::skeleton::{Joint, JointTransform, Skeleton};
    /// use glam::Vec3;
    /// // A child listed before its parent is fine.
    /// let s = Skeleton::new(vec![
    ///     Joint::new("tip", Some(1), JointTransform::from_translation(Vec3::X)),
    ///     Joint::new("base", None, JointTransform::IDENTITY),
    /// ]).unwrap();
    /// assert_eq!(s.evaluation_order(), &[1, 0]);
    /// assert!(Skeleton::new(vec![Joint::new("a", Some(0), JointTransform::IDENTITY)]).is_err());
    /// ```
    pub fn new(joints: Vec<Joint>) -> Result<Self, SkeletonError> {
        let count = joints.len();
        for (joint, j) in joints.iter().enumerate() {
            if let Some(parent) = j.parent.filter(|&p| p >= count) {
                return Err(SkeletonError::ParentOutOfRange {
                    joint,
                    parent,
                    count,
                });
            }
        }
        let order = parent_first_order(&joints)?;
        Ok(Self { joints, order })
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// True when there are no joints.
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// All joints, in their given order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Joint `index`, if it exists.
    pub fn joint(&self, index: usize) -> Option<&Joint> {
        self.joints.get(index)
    }

    /// Parent-first order in which forward kinematics visits the joints.
    pub fn evaluation_order(&self) -> &[usize] {
        &self.order
    }

    /// Index of the first joint called `name`.
    ///
    /// ```
    /// # use bevy_walkthrough::rig::skeleton::{Joint, JointTransform, Skeleton};
    /// let s = Skeleton::new(vec![Joint::new("Hips", None, JointTransform::IDENTITY)]).unwrap();
    /// assert_eq!(s.find("Hips"), Some(0));
    /// assert_eq!(s.find("Head"), None);
    /// ```
    pub fn find(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Parent of `joint`.
    pub fn parent(&self, joint: usize) -> Option<usize> {
        self.joints.get(joint).and_then(|j| j.parent)
    }

    /// Children of `joint`, in index order.
    pub fn children(&self, joint: usize) -> Vec<usize> {
        (0..self.len())
            .filter(|&c| self.joints[c].parent == Some(joint))
            .collect()
    }

    /// Joints without a parent, in index order.
    pub fn roots(&self) -> Vec<usize> {
        (0..self.len())
            .filter(|&j| self.joints[j].parent.is_none())
            .collect()
    }

    /// True when `ancestor` is `joint` or one of its ancestors.
    pub fn is_ancestor(&self, ancestor: usize, joint: usize) -> bool {
        let mut cur = Some(joint);
        while let Some(j) = cur {
            if j == ancestor {
                return true;
            }
            cur = self.parent(j);
        }
        false
    }

    /// The joints from `root` down to `tip` (both included), if `root` is an ancestor of `tip`.
    ///
    /// ```
    /// # use bevy_walkthrough::rig::skeleton::{Joint, JointTransform, Skeleton};
    /// let s = Skeleton::new(vec![
    ///     Joint::new("a", None, JointTransform::IDENTITY),
    ///     Joint::new("b", Some(0), JointTransform::IDENTITY),
    ///     Joint::new("c", Some(1), JointTransform::IDENTITY),
    /// ]).unwrap();
    /// assert_eq!(s.chain(0, 2), Some(vec![0, 1, 2]));
    /// assert_eq!(s.chain(2, 0), None);
    /// ```
    pub fn chain(&self, root: usize, tip: usize) -> Option<Vec<usize>> {
        if root >= self.len() || tip >= self.len() {
            return None;
        }
        let mut out = vec![tip];
        let mut cur = tip;
        while cur != root {
            cur = self.parent(cur)?;
            out.push(cur);
        }
        out.reverse();
        Some(out)
    }

    /// The rest pose.
    pub fn rest_pose(&self) -> Pose {
        Pose {
            translations: self.joints.iter().map(|j| j.rest.translation).collect(),
            rotations: self.joints.iter().map(|j| j.rest.rotation).collect(),
        }
    }

    /// Local transform of `joint` in `pose` (rest values where the pose is short).
    pub fn local_transform(&self, pose: &Pose, joint: usize) -> JointTransform {
        let rest = self.joints[joint].rest;
        JointTransform {
            translation: pose
                .translations
                .get(joint)
                .copied()
                .unwrap_or(rest.translation),
            rotation: pose.rotations.get(joint).copied().unwrap_or(rest.rotation),
            scale: rest.scale,
        }
    }

    /// Forward kinematics: the model-space matrix of every joint.
    ///
    /// ```
    /// use bevy_walkthrough::rig::skeleton::{Joint, JointTransform, Skeleton};
    /// use glam::{Quat, Vec3};
    /// let s = Skeleton::new(vec![
    ///     Joint::new("base", None, JointTransform::IDENTITY),
    ///     Joint::new("tip", Some(0), JointTransform::from_translation(Vec3::X)),
    /// ]).unwrap();
    /// let mut pose = s.rest_pose();
    /// pose.rotations[0] = Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
    /// let tip = s.model_transforms(&pose)[1].transform_point3(Vec3::ZERO);
    /// assert!((tip - Vec3::Y).length() < 1e-6);
    /// ```
    pub fn model_transforms(&self, pose: &Pose) -> Vec<Mat4> {
        let mut model = vec![Mat4::IDENTITY; self.len()];
        for &j in &self.order {
            let local = self.local_transform(pose, j).to_mat4();
            model[j] = match self.joints[j].parent {
                Some(p) => model[p] * local,
                None => local,
            };
        }
        model
    }

    /// Model-space joint positions of `pose`.
    pub fn model_positions(&self, pose: &Pose) -> Vec<Vec3> {
        self.model_transforms(pose)
            .iter()
            .map(|m| m.w_axis.truncate())
            .collect()
    }

    /// Model-space joint rotations of `pose`, composing rotations only (exact for uniform scale).
    pub fn model_rotations(&self, pose: &Pose) -> Vec<Quat> {
        let mut out = vec![Quat::IDENTITY; self.len()];
        for &j in &self.order {
            let local = self.local_transform(pose, j).rotation;
            out[j] = match self.joints[j].parent {
                Some(p) => (out[p] * local).normalize(),
                None => local,
            };
        }
        out
    }

    /// Length of each bone: the distance from the parent to the joint at rest (0 for roots).
    ///
    /// ```
    /// # use bevy_walkthrough::rig::skeleton::{Joint, JointTransform, Skeleton};
    /// # use glam::Vec3;
    /// let s = Skeleton::new(vec![
    ///     Joint::new("a", None, JointTransform::from_translation(Vec3::new(5.0, 0.0, 0.0))),
    ///     Joint::new("b", Some(0), JointTransform::from_translation(Vec3::new(0.0, 3.0, 4.0))),
    /// ]).unwrap();
    /// assert_eq!(s.bone_lengths(), vec![0.0, 5.0]);
    /// ```
    pub fn bone_lengths(&self) -> Vec<f32> {
        let rest = self.model_positions(&self.rest_pose());
        (0..self.len())
            .map(|j| self.parent(j).map_or(0.0, |p| rest[j].distance(rest[p])))
            .collect()
    }
}

/// Parent-first order (by depth, then index); errors on a cycle.
fn parent_first_order(joints: &[Joint]) -> Result<Vec<usize>, SkeletonError> {
    let n = joints.len();
    let mut depth: Vec<Option<usize>> = vec![None; n];
    for start in 0..n {
        let mut path = Vec::new();
        let mut cur = Some(start);
        let mut base = 0;
        while let Some(j) = cur {
            if let Some(d) = depth[j] {
                base = d + 1;
                break;
            }
            if path.len() == n {
                return Err(SkeletonError::Cycle { joint: start });
            }
            path.push(j);
            cur = joints[j].parent;
        }
        for (k, &j) in path.iter().rev().enumerate() {
            depth[j] = Some(base + k);
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&j| (depth[j].unwrap_or(0), j));
    Ok(order)
}

/// Per-joint local translations and rotations; scale comes from the skeleton's rest.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Pose {
    /// Local translation of each joint.
    pub translations: Vec<Vec3>,
    /// Local rotation of each joint.
    pub rotations: Vec<Quat>,
}

impl Pose {
    /// Number of joints the pose covers.
    pub fn len(&self) -> usize {
        self.rotations.len().min(self.translations.len())
    }

    /// True when the pose covers no joint.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Largest rotation difference (radians) between two poses over their common joints.
    ///
    /// ```
    /// use bevy_walkthrough::rig::skeleton::Pose;
    /// use glam::{Quat, Vec3};
    /// let a = Pose { translations: vec![Vec3::ZERO], rotations: vec![Quat::IDENTITY] };
    /// let b = Pose { translations: vec![Vec3::ZERO], rotations: vec![Quat::from_rotation_x(0.5)] };
    /// assert!((a.max_rotation_difference(&b) - 0.5).abs() < 1e-5);
    /// ```
    pub fn max_rotation_difference(&self, other: &Pose) -> f32 {
        self.rotations
            .iter()
            .zip(&other.rotations)
            .map(|(a, b)| a.angle_between(*b))
            .fold(0.0, f32::max)
    }
}

/// A uniformly sampled sequence of poses (what a BVH clip or a retargeted clip becomes).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PoseClip {
    /// Seconds between consecutive poses.
    pub frame_time: f32,
    /// One pose per frame.
    pub poses: Vec<Pose>,
}

impl PoseClip {
    /// Length in seconds: `(frames - 1) · frame_time`, or 0 for fewer than two frames.
    ///
    /// ```
    /// use bevy_walkthrough::rig::skeleton::{Pose, PoseClip};
    /// let clip = PoseClip { frame_time: 0.5, poses: vec![Pose::default(); 3] };
    /// assert_eq!(clip.duration(), 1.0);
    /// ```
    pub fn duration(&self) -> f32 {
        self.poses.len().saturating_sub(1) as f32 * self.frame_time
    }
}

/// Skinning data: inverse bind matrices and per-vertex influences.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Skin {
    /// For each joint, the inverse of its model-space bind matrix.
    pub inverse_bind: Vec<Mat4>,
    /// Up to four joint indices per vertex.
    pub joints: Vec<[u16; 4]>,
    /// Weights matching `joints`, summing to one.
    pub weights: Vec<[f32; 4]>,
}

impl Skin {
    /// A skin bound in the skeleton's rest pose.
    ///
    /// ```
    /// use bevy_walkthrough::rig::skeleton::{Joint, JointTransform, Skeleton, Skin};
    /// use glam::{Mat4, Vec3};
    /// let s = Skeleton::new(vec![Joint::new("a", None, JointTransform::from_translation(Vec3::Y))]).unwrap();
    /// let skin = Skin::bound_at_rest(&s, vec![[0; 4]], vec![[1.0, 0.0, 0.0, 0.0]]).unwrap();
    /// assert_eq!(skin.inverse_bind[0], Mat4::from_translation(-Vec3::Y));
    /// ```
    pub fn bound_at_rest(
        skeleton: &Skeleton,
        joints: Vec<[u16; 4]>,
        weights: Vec<[f32; 4]>,
    ) -> Result<Self, SkeletonError> {
        let inverse_bind = skeleton
            .model_transforms(&skeleton.rest_pose())
            .iter()
            .map(Mat4::inverse)
            .collect();
        let skin = Self {
            inverse_bind,
            joints,
            weights,
        };
        skin.validate(skeleton.len())?;
        Ok(skin)
    }

    /// Checks array lengths and joint indices against a skeleton of `joint_count` joints.
    pub fn validate(&self, joint_count: usize) -> Result<(), SkeletonError> {
        if self.inverse_bind.len() != joint_count {
            return Err(SkeletonError::InvalidSkin(format!(
                "{} inverse bind matrices for {joint_count} joints",
                self.inverse_bind.len()
            )));
        }
        if self.joints.len() != self.weights.len() {
            return Err(SkeletonError::InvalidSkin(format!(
                "{} joint index sets but {} weight sets",
                self.joints.len(),
                self.weights.len()
            )));
        }
        let bad = self.joints.iter().zip(&self.weights).position(|(j, w)| {
            j.iter()
                .zip(w)
                .any(|(&j, &w)| w != 0.0 && j as usize >= joint_count)
                || w.iter().any(|w| !w.is_finite())
        });
        match bad {
            Some(v) => Err(SkeletonError::InvalidSkin(format!(
                "vertex {v} has an invalid influence"
            ))),
            None => Ok(()),
        }
    }

    /// Skinning matrices `model[j] · inverse_bind[j]` for a pose's model transforms.
    pub fn joint_matrices(&self, model: &[Mat4]) -> Vec<Mat4> {
        model
            .iter()
            .zip(&self.inverse_bind)
            .map(|(m, ib)| *m * *ib)
            .collect()
    }

    /// Linear blend skinning of bind-pose positions (one per vertex).
    ///
    /// ```
    /// use bevy_walkthrough::rig::skeleton::{Joint, JointTransform, Skeleton, Skin};
    /// use glam::{Quat, Vec3};
    /// let s = Skeleton::new(vec![Joint::new("a", None, JointTransform::IDENTITY)]).unwrap();
    /// let skin = Skin::bound_at_rest(&s, vec![[0; 4]], vec![[1.0, 0.0, 0.0, 0.0]]).unwrap();
    /// let mut pose = s.rest_pose();
    /// pose.translations[0] = Vec3::Z;
    /// let m = skin.joint_matrices(&s.model_transforms(&pose));
    /// assert_eq!(skin.deform(&[Vec3::X], &m), vec![Vec3::new(1.0, 0.0, 1.0)]);
    /// ```
    pub fn deform(&self, positions: &[Vec3], joint_matrices: &[Mat4]) -> Vec<Vec3> {
        positions
            .iter()
            .zip(self.joints.iter().zip(&self.weights))
            .map(|(&p, (js, ws))| {
                js.iter()
                    .zip(ws)
                    .filter(|&(_, &w)| w != 0.0)
                    .filter_map(|(&j, &w)| {
                        joint_matrices
                            .get(j as usize)
                            .map(|m| m.transform_point3(p) * w)
                    })
                    .sum()
            })
            .collect()
    }
}

/// What a controller drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControllerTarget {
    /// One joint.
    Joint(usize),
    /// A chain from `root` down to `tip` (e.g. shoulder to hand), for IK or grouped edits.
    Chain {
        /// First joint of the chain.
        root: usize,
        /// Last joint of the chain.
        tip: usize,
    },
}

/// A named handle on a joint or a chain (paper III.D's "controller").
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Controller {
    /// Display name, e.g. `"left_arm"`.
    pub name: String,
    /// What it drives.
    pub target: ControllerTarget,
}

impl Controller {
    /// The joints this controller drives, root first; empty if it does not fit `skeleton`.
    ///
    /// ```
    /// use bevy_walkthrough::rig::skeleton::*;
    /// let s = Skeleton::new(vec![
    ///     Joint::new("a", None, JointTransform::IDENTITY),
    ///     Joint::new("b", Some(0), JointTransform::IDENTITY),
    /// ]).unwrap();
    /// let c = Controller { name: "arm".into(), target: ControllerTarget::Chain { root: 0, tip: 1 } };
    /// assert_eq!(c.joints(&s), vec![0, 1]);
    /// ```
    pub fn joints(&self, skeleton: &Skeleton) -> Vec<usize> {
        match self.target {
            ControllerTarget::Joint(j) if j < skeleton.len() => vec![j],
            ControllerTarget::Joint(_) => Vec::new(),
            ControllerTarget::Chain { root, tip } => skeleton.chain(root, tip).unwrap_or_default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain3() -> Skeleton {
        Skeleton::new(vec![
            Joint::new(
                "root",
                None,
                JointTransform::from_translation(Vec3::new(0.0, 1.0, 0.0)),
            ),
            Joint::new(
                "mid",
                Some(0),
                JointTransform::from_translation(Vec3::new(1.0, 0.0, 0.0)),
            ),
            Joint::new(
                "tip",
                Some(1),
                JointTransform::from_translation(Vec3::new(1.0, 0.0, 0.0)),
            ),
        ])
        .unwrap()
    }

    #[test]
    fn cycles_are_rejected() {
        let j = |p| Joint::new("x", Some(p), JointTransform::IDENTITY);
        assert_eq!(
            Skeleton::new(vec![j(1), j(0)]),
            Err(SkeletonError::Cycle { joint: 0 })
        );
        assert!(matches!(
            Skeleton::new(vec![j(5)]),
            Err(SkeletonError::ParentOutOfRange { .. })
        ));
    }

    #[test]
    fn order_is_parent_first_for_shuffled_joints() {
        let s = Skeleton::new(vec![
            Joint::new("c", Some(2), JointTransform::IDENTITY),
            Joint::new("a", None, JointTransform::IDENTITY),
            Joint::new("b", Some(1), JointTransform::IDENTITY),
        ])
        .unwrap();
        let order = s.evaluation_order();
        let pos = |j| order.iter().position(|&x| x == j).unwrap();
        assert!(pos(1) < pos(2) && pos(2) < pos(0));
    }

    #[test]
    fn forward_kinematics_composes_parent_rotations() {
        let s = chain3();
        let mut pose = s.rest_pose();
        pose.rotations[1] = Quat::from_rotation_y(-std::f32::consts::FRAC_PI_2);
        let p = s.model_positions(&pose);
        // mid at (1,1,0); its rotation turns the +X offset of tip into +Z.
        assert!((p[1] - Vec3::new(1.0, 1.0, 0.0)).length() < 1e-6);
        assert!(
            (p[2] - Vec3::new(1.0, 1.0, 1.0)).length() < 1e-6,
            "{:?}",
            p[2]
        );
        let r = s.model_rotations(&pose);
        assert!(r[2].angle_between(pose.rotations[1]) < 1e-6);
    }

    #[test]
    fn skinning_at_rest_is_identity() {
        let s = chain3();
        let skin = Skin::bound_at_rest(&s, vec![[1, 2, 0, 0]], vec![[0.5, 0.5, 0.0, 0.0]]).unwrap();
        let m = skin.joint_matrices(&s.model_transforms(&s.rest_pose()));
        let out = skin.deform(&[Vec3::new(1.5, 1.2, 0.3)], &m);
        assert!((out[0] - Vec3::new(1.5, 1.2, 0.3)).length() < 1e-5);
        assert!(Skin::bound_at_rest(&s, vec![[9, 0, 0, 0]], vec![[1.0, 0.0, 0.0, 0.0]]).is_err());
    }

    #[test]
    fn chains_and_controllers() {
        let s = chain3();
        assert_eq!(s.chain(1, 2), Some(vec![1, 2]));
        assert!(s.is_ancestor(0, 2) && !s.is_ancestor(2, 0));
        let c = Controller {
            name: "bad".into(),
            target: ControllerTarget::Joint(7),
        };
        assert!(c.joints(&s).is_empty());
        assert_eq!(s.bone_lengths(), vec![0.0, 1.0, 1.0]);
    }
}
