//! The [`Rig`] component: a character's skeleton bound to the entities of its joints, and
//! conversions between the joints' `Transform`s and the pure [`Pose`].
//!
//! Model space is the space of the entity that carries the `Rig`, turned by [`Rig::frame`]
//! (so that a glTF character facing +X can face +Z, the convention retargeting and the limit
//! table assume). Root joints whose parent
//! entity is not that entity (a glTF skin under `Z_UP` or armature nodes) keep a *root space*:
//! the transform from their parent entity's space to model space. The rig's skeleton holds
//! those roots' rest transforms in model space, and a [`Pose`] read from the entities does
//! too, so forward kinematics, retargeting and the plausibility check all work in model space.

use bevy::animation::AnimationTargetId;
use bevy::prelude::*;

use super::retarget::canonical_names;
use super::skeleton::{JointTransform, Pose, Skeleton};

/// How a rig's joints are paired with the joints of a library clip's skeleton.
#[derive(Debug, Clone, Default, PartialEq, Eq, Reflect)]
#[reflect(Default, Debug, Clone, PartialEq)]
pub enum BoneMapSpec {
    /// By canonical names found from each skeleton's humanoid shape, names confirming
    /// ([`humanoid::analyse`](super::humanoid::analyse)); skeletons that are not humanoid by
    /// names (CMU, Mixamo and Biovision "Collar" conventions are detected).
    #[default]
    Auto,
    /// Explicit `(clip joint, rig joint)` name pairs, for rigs whose names follow none of them.
    Pairs(Vec<(String, String)>),
}

/// A character's rig, on the entity whose space is the rig's model space.
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(Component, Debug, Clone)]
pub struct Rig {
    /// The skeleton; roots' rest transforms are in model space.
    pub skeleton: Skeleton,
    /// The entity of each joint.
    pub joints: Vec<Entity>,
    /// The animation target of each joint (the curves of clips built for this rig use them).
    pub targets: Vec<AnimationTargetId>,
    /// For each joint, parent-entity space → model space; used for roots only.
    pub root_spaces: Vec<Mat4>,
    /// Rotation from the rig entity's space to model space (identity for prototypes).
    pub frame: Quat,
    /// The entity with the `AnimationPlayer` that animates the joints.
    pub player: Entity,
    /// Metres per model unit (for the plausibility check).
    pub meters_per_unit: f32,
    /// How library clips are mapped onto this rig.
    pub bone_map: BoneMapSpec,
    /// Canonical (CMU) name of each joint, when known.
    pub canonical: Vec<Option<&'static str>>,
}

/// Marks a joint entity of a [`Rig`].
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct RigJoint {
    /// The entity with the [`Rig`].
    pub rig: Entity,
    /// Index of the joint in the rig's skeleton.
    pub index: usize,
}

impl Rig {
    /// A rig for `skeleton` (roots already in model space) driven by `player`.
    pub fn new(
        skeleton: Skeleton,
        joints: Vec<Entity>,
        targets: Vec<AnimationTargetId>,
        root_spaces: Vec<Mat4>,
        player: Entity,
    ) -> Self {
        let canonical = canonical_names(&skeleton);
        Self {
            skeleton,
            joints,
            targets,
            root_spaces,
            frame: Quat::IDENTITY,
            player,
            meters_per_unit: 1.0,
            bone_map: BoneMapSpec::Auto,
            canonical,
        }
    }

    /// Index of the joint whose entity is `entity`.
    pub fn joint_of(&self, entity: Entity) -> Option<usize> {
        self.joints.iter().position(|&e| e == entity)
    }

    /// A display name for joint `j`.
    pub fn joint_name(&self, j: usize) -> &str {
        self.skeleton
            .joint(j)
            .map_or("?", |joint| joint.name.as_str())
    }

    /// The root space of joint `j` (identity for non-roots).
    fn root_space(&self, j: usize) -> Option<Mat4> {
        self.skeleton
            .parent(j)
            .is_none()
            .then(|| self.root_spaces.get(j).copied().unwrap_or(Mat4::IDENTITY))
    }

    /// Joint `j`'s local `Transform` as a model-space skeleton value (roots converted).
    pub fn to_model(&self, j: usize, local: &Transform) -> (Vec3, Quat) {
        match self.root_space(j) {
            Some(space) => {
                let (_, r, _) = space.to_scale_rotation_translation();
                (
                    space.transform_point3(local.translation),
                    (r * local.rotation).normalize(),
                )
            }
            None => (local.translation, local.rotation),
        }
    }

    /// A model-space skeleton value of joint `j` as its entity's local translation and rotation.
    pub fn to_local(&self, j: usize, translation: Vec3, rotation: Quat) -> (Vec3, Quat) {
        match self.root_space(j) {
            Some(space) => {
                let (_, r, _) = space.to_scale_rotation_translation();
                (
                    space.inverse().transform_point3(translation),
                    (r.inverse() * rotation).normalize(),
                )
            }
            None => (translation, rotation),
        }
    }

    /// The current pose, read from the joints' `Transform`s (rest values for missing ones).
    pub fn read_pose(&self, transform: impl Fn(Entity) -> Option<Transform>) -> Pose {
        let mut pose = self.skeleton.rest_pose();
        for (j, &entity) in self.joints.iter().enumerate() {
            if let Some(local) = transform(entity) {
                let (t, r) = self.to_model(j, &local);
                pose.translations[j] = t;
                pose.rotations[j] = r;
            }
        }
        pose
    }

    /// Writes joint `j` of `pose` into `transform` (translation and rotation; scale is kept).
    pub fn write_joint(&self, j: usize, pose: &Pose, transform: &mut Transform) {
        let JointTransform {
            translation,
            rotation,
            ..
        } = self.skeleton.local_transform(pose, j);
        let (t, r) = self.to_local(j, translation, rotation);
        transform.translation = t;
        transform.rotation = r;
    }

    /// The world transform of model space, read off the first root joint: its global
    /// transform (`root_global`) after the inverse of its model-space transform in `pose`.
    /// Whatever stands between the rig entity and the skeleton (a `Placement` fitting a glTF
    /// scene, an armature node scaling centimetres to metres) is included.
    pub fn model_to_world(&self, pose: &Pose, root_global: &GlobalTransform) -> Mat4 {
        let root = self.first_root();
        let model = Mat4::from_rotation_translation(
            pose.rotations.get(root).copied().unwrap_or(Quat::IDENTITY),
            pose.translations.get(root).copied().unwrap_or(Vec3::ZERO),
        );
        root_global.to_matrix() * model.inverse()
    }

    /// The global transform of the first root joint.
    pub fn root_global(&self, globals: &Query<&GlobalTransform>) -> Option<GlobalTransform> {
        globals
            .get(*self.joints.get(self.first_root())?)
            .ok()
            .copied()
    }

    /// The skeleton's first root joint (model space is read off it).
    fn first_root(&self) -> usize {
        self.skeleton.roots().first().copied().unwrap_or(0)
    }

    /// The size of the rest skeleton: the diagonal of its joints' bounding box (model units).
    pub fn size(&self) -> f32 {
        let rest = self.skeleton.model_positions(&self.skeleton.rest_pose());
        let (lo, hi) = rest.iter().fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        if rest.is_empty() {
            0.0
        } else {
            (hi - lo).length()
        }
    }
}

/// Animation targets named by the path of joint names from each root, the scheme the
/// prototype and BVH clips use.
pub fn name_path_targets(skeleton: &Skeleton) -> Vec<AnimationTargetId> {
    let mut paths: Vec<Vec<Name>> = vec![Vec::new(); skeleton.len()];
    for &j in skeleton.evaluation_order() {
        let mut path = skeleton
            .parent(j)
            .map_or_else(Vec::new, |p| paths[p].clone());
        path.push(Name::new(skeleton.joints()[j].name.clone()));
        paths[j] = path;
    }
    paths
        .iter()
        .map(|p| AnimationTargetId::from_names(p.iter()))
        .collect()
}

/// A root's rest transform moved into model space by its root space.
pub fn rest_in_model_space(space: Mat4, local: &Transform) -> JointTransform {
    let (s, r, t) = (space * local.to_matrix()).to_scale_rotation_translation();
    JointTransform {
        translation: t,
        rotation: r.normalize(),
        scale: s,
    }
}
