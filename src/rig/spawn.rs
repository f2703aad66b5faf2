//! Spawning characters: the procedural [prototype] from a
//! [`PrototypeCharacter`] component, and a [`Rig`] for any spawned glTF skin from a
//! [`GltfRig`] component.
//!
//! A prototype character is laid out as
//!
//! ```text
//! character  PrototypeCharacter, Rig, AnimationPlayer, AnimationTransitions
//! ├── body   Mesh3d (JOINT_INDEX / JOINT_WEIGHT), SkinnedMesh, Pickable::IGNORE
//! └── Hips   Name, Transform, AnimationTargetId, AnimatedBy(character), RigJoint
//!     └── …  one entity per joint, the rest of the 38-joint CMU layout
//! ```
//!
//! The body ignores picking, since mesh picking does not follow skinning (bevy#23378); the
//! [bone proxies](super::picking) are picked instead. Changing the component's proportions
//! rebuilds the character with the same joint names, and its clips are retargeted again.

use crate::mesh::bevy_mesh;
use bevy::animation::{AnimatedBy, AnimationTargetId};
use bevy::asset::RenderAssetUsages;
use bevy::camera::visibility::DynamicSkinnedMeshBounds;
use bevy::mesh::skinning::{SkinnedMesh, SkinnedMeshInverseBindposes};
use bevy::picking::Pickable;
use bevy::prelude::*;
use bevy::world_serialization::WorldInstanceReady;

use super::character::{BoneMapSpec, Rig, RigJoint, name_path_targets, rest_in_model_space};
use super::humanoid::{analyse, facing_correction};
use super::prototype::{self, Proportions, Prototype};
use super::skeleton::{Joint, Skeleton};

/// A procedural humanoid: add it to an entity and the character is built there.
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_walkthrough::rig::{PrototypeCharacter, prototype::Proportions};
/// fn spawn(mut commands: Commands) {
///     commands.spawn(PrototypeCharacter {
///         proportions: Proportions { height: 1.9, leg_length: 1.1, ..default() },
///         ..default()
///     });
/// }
/// ```
#[derive(Component, Debug, Clone, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, Clone, PartialEq)]
#[require(Transform, Visibility)]
pub struct PrototypeCharacter {
    /// Height and body proportions.
    pub proportions: Proportions,
    /// Skin colour.
    pub color: Color,
}

impl Default for PrototypeCharacter {
    fn default() -> Self {
        Self {
            proportions: Proportions::default(),
            color: Color::srgb(0.86, 0.84, 0.76),
        }
    }
}

/// The entities a prototype character was built from (despawned on rebuild).
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(Component, Debug, Clone)]
pub struct PrototypeParts {
    /// The skinned body.
    pub body: Entity,
    /// The root joint entities.
    pub roots: Vec<Entity>,
}

/// The skinned body `Mesh` of a prototype.
pub fn prototype_mesh(proto: &Prototype) -> Mesh {
    let mut mesh = bevy_mesh(&proto.mesh, RenderAssetUsages::default());
    if let Err(e) = mesh.generate_skinned_mesh_bounds() {
        warn!("prototype mesh: no skinned bounds: {e}");
    }
    mesh
}

/// Spawns the joint entities of `skeleton` under `character`, parent first.
fn spawn_joints(commands: &mut Commands, character: Entity, skeleton: &Skeleton) -> Vec<Entity> {
    let targets = name_path_targets(skeleton);
    let mut joints = vec![Entity::PLACEHOLDER; skeleton.len()];
    for &j in skeleton.evaluation_order() {
        let joint = &skeleton.joints()[j];
        let parent = joint.parent.map_or(character, |p| joints[p]);
        joints[j] = commands
            .spawn((
                Name::new(joint.name.clone()),
                Transform {
                    translation: joint.rest.translation,
                    rotation: joint.rest.rotation,
                    scale: joint.rest.scale,
                },
                Visibility::default(),
                targets[j],
                AnimatedBy(character),
                RigJoint {
                    rig: character,
                    index: j,
                },
                ChildOf(parent),
            ))
            .id();
    }
    joints
}

/// Builds (or rebuilds) every prototype character whose component was added or changed.
pub fn build_prototypes(
    mut commands: Commands,
    characters: Query<
        (Entity, &PrototypeCharacter, Option<&PrototypeParts>),
        Changed<PrototypeCharacter>,
    >,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: Option<ResMut<Assets<StandardMaterial>>>,
    mut bindposes: ResMut<Assets<SkinnedMeshInverseBindposes>>,
) {
    for (character, settings, parts) in &characters {
        let proto = match prototype::build(&settings.proportions) {
            Ok(p) => p,
            Err(e) => {
                warn!("prototype character {character}: {e}");
                continue;
            }
        };
        if let Some(parts) = parts {
            for &e in parts.roots.iter().chain([&parts.body]) {
                commands.entity(e).despawn();
            }
        }
        let joints = spawn_joints(&mut commands, character, &proto.skeleton);
        let mut body = commands.spawn((
            Name::new("body"),
            Mesh3d(meshes.add(prototype_mesh(&proto))),
            SkinnedMesh {
                inverse_bindposes: bindposes.add(proto.inverse_bind.clone()),
                joints: joints.clone(),
            },
            DynamicSkinnedMeshBounds,
            Pickable::IGNORE,
            ChildOf(character),
        ));
        if let Some(materials) = materials.as_mut() {
            body.insert(MeshMaterial3d(materials.add(StandardMaterial {
                base_color: settings.color,
                perceptual_roughness: 0.7,
                ..default()
            })));
        }
        let body = body.id();
        let roots = proto.skeleton.roots().iter().map(|&r| joints[r]).collect();
        let targets = name_path_targets(&proto.skeleton);
        let rig = Rig::new(proto.skeleton, joints, targets, Vec::new(), character);
        commands.entity(character).insert((
            rig,
            PrototypeParts { body, roots },
            Name::new("prototype character"),
        ));
        commands
            .entity(character)
            .insert_if_new((AnimationPlayer::default(), AnimationTransitions::new()));
    }
}

/// Builds a [`Rig`] from the glTF skin spawned under this entity (with `WorldAssetRoot`), once
/// the scene instance is ready: the skinned mesh with the most joints is used.
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_walkthrough::rig::GltfRig;
/// fn spawn(mut commands: Commands, assets: Res<AssetServer>) {
///     commands.spawn((
///         WorldAssetRoot(assets.load(GltfAssetLabel::Scene(0).from_asset("models/Fox.glb"))),
///         GltfRig { meters_per_unit: 0.01, ..default() },
///     ));
/// }
/// ```
#[derive(Component, Debug, Clone, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, Clone, PartialEq)]
pub struct GltfRig {
    /// Metres per scene unit (for the plausibility check).
    pub meters_per_unit: f32,
    /// How library clips are mapped onto the skin's joints.
    pub bone_map: BoneMapSpec,
    /// Rotation from the scene's space into the rig's model space, in which the character
    /// should face +Z with +Y up (e.g. `Quat::from_rotation_y(-FRAC_PI_2)` for one facing +X).
    pub model_rotation: Quat,
    /// After `model_rotation`, turn a humanoid skeleton about +Y until its toes point along +Z
    /// ([`facing_correction`]); [`Rig::frame`] holds the rotation used. On by default.
    pub face_forward: bool,
}

impl Default for GltfRig {
    fn default() -> Self {
        Self {
            meters_per_unit: 1.0,
            bone_map: BoneMapSpec::Auto,
            model_rotation: Quat::IDENTITY,
            face_forward: true,
        }
    }
}

/// Queries [`rig_gltf_skins`] reads the spawned scene with.
type SceneParts<'w, 's> = (
    Query<'w, 's, &'static Children>,
    Query<'w, 's, &'static ChildOf>,
    Query<'w, 's, &'static SkinnedMesh>,
    Query<'w, 's, (&'static Transform, Option<&'static Name>)>,
    Query<
        'w,
        's,
        (
            Option<&'static AnimationTargetId>,
            Option<&'static AnimatedBy>,
        ),
    >,
);

/// Observer: builds the rig of a [`GltfRig`] whose scene instance became ready.
pub fn rig_gltf_skins(
    ready: On<WorldInstanceReady>,
    settings: Query<&GltfRig>,
    (children, parents, skins, transforms, animated): SceneParts,
    mut commands: Commands,
) {
    let root = ready.entity;
    let Ok(settings) = settings.get(root) else {
        return;
    };
    let skin = children
        .iter_descendants(root)
        .filter_map(|e| skins.get(e).ok().map(|s| (e, s)))
        .max_by_key(|(_, s)| s.joints.len());
    let Some((skin_entity, skin)) = skin else {
        warn!("GltfRig on {root}: the scene has no skinned mesh");
        return;
    };
    let joints = skin.joints.clone();
    let local = |e: Entity| transforms.get(e).map_or(Transform::IDENTITY, |(t, _)| *t);
    let name = |j: usize, e: Entity| {
        transforms
            .get(e)
            .ok()
            .and_then(|(_, n)| n.map(|n| n.as_str().to_owned()))
            .unwrap_or_else(|| format!("joint{j}"))
    };
    // Each joint's parent joint, and for roots the transform of the entities above them.
    let mut parents_and_spaces = Vec::with_capacity(joints.len());
    for &e in &joints {
        let mut parent = None;
        let mut space = Mat4::IDENTITY;
        let mut cur = parents.get(e).ok().map(ChildOf::parent);
        while let Some(p) = cur.filter(|&p| p != root) {
            if let Some(k) = joints.iter().position(|&x| x == p) {
                parent = Some(k);
                break;
            }
            space = local(p).to_matrix() * space;
            cur = parents.get(p).ok().map(ChildOf::parent);
        }
        parents_and_spaces.push((parent, space));
    }
    let build = |frame: Quat| {
        let frame = Mat4::from_quat(frame);
        let mut root_spaces = vec![Mat4::IDENTITY; joints.len()];
        let mut skeleton_joints = Vec::with_capacity(joints.len());
        for (j, (&e, &(parent, space))) in joints.iter().zip(&parents_and_spaces).enumerate() {
            let rest = match parent {
                Some(_) => rest_in_model_space(Mat4::IDENTITY, &local(e)),
                None => {
                    root_spaces[j] = frame * space;
                    rest_in_model_space(frame * space, &local(e))
                }
            };
            skeleton_joints.push(Joint::new(name(j, e), parent, rest));
        }
        Skeleton::new(skeleton_joints).map(|s| (s, root_spaces))
    };
    let mut frame = settings.model_rotation;
    let mut built = build(frame);
    if let (Ok((skeleton, _)), true) = (&built, settings.face_forward) {
        let turn = facing_correction(&analyse(skeleton));
        if turn != Quat::IDENTITY {
            frame = turn * frame;
            built = build(frame);
        }
    }
    let (skeleton, root_spaces) = match built {
        Ok(s) => s,
        Err(e) => {
            warn!("GltfRig on {root}: {e}");
            return;
        }
    };
    let computed = name_path_targets(&skeleton);
    let existing_player = joints
        .iter()
        .find_map(|&e| animated.get(e).ok().and_then(|(_, by)| by.map(|b| b.0)));
    let player = existing_player.unwrap_or(root);
    let mut targets = Vec::with_capacity(joints.len());
    for (j, &e) in joints.iter().enumerate() {
        let id = animated.get(e).ok().and_then(|(id, _)| id.copied());
        targets.push(id.unwrap_or(computed[j]));
        let mut entity = commands.entity(e);
        entity.insert(RigJoint {
            rig: root,
            index: j,
        });
        if id.is_none() {
            entity.insert(computed[j]);
        }
        entity.insert(AnimatedBy(player));
    }
    commands.entity(skin_entity).insert(Pickable::IGNORE);
    commands
        .entity(player)
        .insert_if_new((AnimationPlayer::default(), AnimationTransitions::new()));
    let mut rig = Rig::new(skeleton, joints, targets, root_spaces, player);
    rig.meters_per_unit = settings.meters_per_unit;
    rig.frame = frame;
    rig.bone_map = settings.bone_map.clone();
    commands.entity(root).insert(rig);
}
