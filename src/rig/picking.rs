//! Mouse pose editing (paper III.E, eq. 10): press a bone and drag it.
//!
//! Mesh picking ignores skinning (bevy#23378), so every bone of a [`Rig`] gets a proxy: a
//! capsule from the joint to its child, a child entity of the joint so it follows the
//! animated pose, drawn with a fully transparent material (invisible, yet visible to the
//! `MeshPickingPlugin`'s ray casts, which skip hidden entities) and turned red or yellow by
//! [`highlight_proxies`](super::check::highlight_proxies). A proxy edits its joint (the bone's
//! parent end): the bone swings about the joint.
//!
//! Observers: [`press_bone`] selects, [`start_bone_drag`] pauses the character for editing and
//! starts a [`DragSession`], [`drag_bone`] turns the joint by eq. (10) for the total drag
//! (camera axes, window `O × G`, joint limits), writes the joint's `Transform` and triggers
//! [`PoseEdited`], [`end_bone_drag`] records the edit for undo. Pointer events over the egui
//! panel never reach the proxies: bevy_egui's picking backend reports the panel as a hit
//! that blocks everything below it.

use bevy::camera::NormalizedRenderTarget;
use bevy::light::{NotShadowCaster, NotShadowReceiver};
use bevy::picking::pointer::Location;
use bevy::prelude::*;

use super::character::Rig;
use super::check::PlausibilityConfig;
use super::editor::{ActiveDrag, PoseEdited, PoseEditing, PoseEditor, SelectedJoint};
use super::editor::{joint_limit, start_editing};
use super::pose_edit::DragSession;

/// A pickable stand-in for one bone.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Component)]
pub struct BoneProxy {
    /// The entity with the [`Rig`].
    pub rig: Entity,
    /// The joint a drag turns (the bone's parent end).
    pub joint: usize,
    /// The joint at the bone's other end.
    pub child: usize,
}

/// The materials of bone proxies.
#[derive(Resource, Debug, Clone)]
pub struct ProxyMaterials {
    /// Fully transparent.
    pub hidden: Handle<StandardMaterial>,
    /// The selected bone.
    pub selected: Handle<StandardMaterial>,
    /// A bone whose joint fails the plausibility check.
    pub offending: Handle<StandardMaterial>,
}

impl FromWorld for ProxyMaterials {
    fn from_world(world: &mut World) -> Self {
        let mut materials = world.resource_mut::<Assets<StandardMaterial>>();
        let mut material = |color: Color| {
            materials.add(StandardMaterial {
                base_color: color,
                alpha_mode: AlphaMode::Blend,
                unlit: true,
                ..default()
            })
        };
        Self {
            hidden: material(Color::srgba(1.0, 1.0, 1.0, 0.0)),
            selected: material(Color::srgba(1.0, 0.85, 0.1, 0.35)),
            offending: material(Color::srgba(1.0, 0.1, 0.1, 0.45)),
        }
    }
}

/// The bones of a rig worth a proxy: `(joint, child, offset in the joint's space)`.
pub fn proxy_bones(rig: &Rig) -> Vec<(usize, usize, Vec3)> {
    let size = rig.size();
    (0..rig.skeleton.len())
        .filter_map(|c| {
            let p = rig.skeleton.parent(c)?;
            let offset = rig.skeleton.joints()[c].rest.translation;
            (offset.length() > 0.01 * size).then_some((p, c, offset))
        })
        .collect()
}

/// A capsule along `offset`, its radius a quarter of the bone's length within 1.2–4 % of the
/// rig's size, with the transform that lays it along the bone.
fn proxy_shape(offset: Vec3, size: f32) -> (Capsule3d, Transform) {
    let length = offset.length();
    let radius = (0.25 * length).clamp(0.012 * size, 0.04 * size);
    let capsule = Capsule3d::new(radius, (length - radius).max(0.0));
    let transform = Transform {
        translation: offset * 0.5,
        rotation: Quat::from_rotation_arc(Vec3::Y, offset / length),
        ..default()
    };
    (capsule, transform)
}

/// Spawns the proxies of every rig that was added or changed (old proxies are despawned).
pub fn spawn_bone_proxies(
    mut commands: Commands,
    rigs: Query<(Entity, &Rig), Changed<Rig>>,
    existing: Query<(Entity, &BoneProxy)>,
    mut meshes: ResMut<Assets<Mesh>>,
    materials: Option<Res<ProxyMaterials>>,
) {
    for (entity, rig) in &rigs {
        for (proxy, _) in existing.iter().filter(|(_, p)| p.rig == entity) {
            commands.entity(proxy).try_despawn();
        }
        let size = rig.size();
        for (joint, child, offset) in proxy_bones(rig) {
            let (capsule, transform) = proxy_shape(offset, size);
            let mut proxy = commands.spawn((
                Name::new(format!("proxy {}", rig.joint_name(joint))),
                BoneProxy {
                    rig: entity,
                    joint,
                    child,
                },
                Mesh3d(meshes.add(capsule)),
                transform,
                Visibility::Inherited,
                NotShadowCaster,
                NotShadowReceiver,
                ChildOf(rig.joints[joint]),
            ));
            if let Some(materials) = &materials {
                proxy.insert(MeshMaterial3d(materials.hidden.clone()));
            }
        }
    }
}

/// Observer: pressing a bone selects its joint.
pub fn press_bone(
    mut press: On<Pointer<Press>>,
    proxies: Query<&BoneProxy>,
    mut editor: ResMut<PoseEditor>,
) {
    let Ok(proxy) = proxies.get(press.entity) else {
        return;
    };
    press.propagate(false);
    if press.event.button == PointerButton::Primary {
        editor.selected = Some(SelectedJoint {
            character: proxy.rig,
            joint: proxy.joint,
        });
    }
}

/// The size `O × G` of the window (or viewport) a pointer is in, in logical pixels.
pub fn pointer_window_size(
    location: &Location,
    windows: &Query<&Window>,
    camera: Option<&Camera>,
) -> Option<Vec2> {
    match &location.target {
        NormalizedRenderTarget::None { width, height } => {
            Some(Vec2::new(*width as f32, *height as f32))
        }
        NormalizedRenderTarget::Window(w) => windows.get(w.entity()).ok().map(Window::size),
        _ => camera.and_then(Camera::logical_viewport_size),
    }
}

/// Observer: starting to drag a bone pauses its character and starts an eq. (10) session.
#[allow(clippy::too_many_arguments)]
pub fn start_bone_drag(
    mut start: On<Pointer<DragStart>>,
    proxies: Query<&BoneProxy>,
    rigs: Query<(&Rig, Has<PoseEditing>)>,
    transforms: Query<&Transform>,
    cameras: Query<&Camera>,
    windows: Query<&Window>,
    mut players: Query<&mut AnimationPlayer>,
    mut editor: ResMut<PoseEditor>,
    mut commands: Commands,
) {
    let Ok(proxy) = proxies.get(start.entity) else {
        return;
    };
    start.propagate(false);
    let Ok((rig, editing)) = rigs.get(proxy.rig) else {
        return;
    };
    if start.event.button != PointerButton::Primary {
        return;
    }
    if !editing {
        start_editing(&mut commands, proxy.rig, rig, &mut players);
    }
    let pose = rig.read_pose(|e| transforms.get(e).ok().copied());
    let camera = start.event.hit.camera;
    let window = pointer_window_size(&start.pointer_location, &windows, cameras.get(camera).ok())
        .unwrap_or(editor.window_fallback);
    editor.selected = Some(SelectedJoint {
        character: proxy.rig,
        joint: proxy.joint,
    });
    editor.drag = DragSession::begin(proxy.joint, &pose).map(|session| ActiveDrag {
        character: proxy.rig,
        camera,
        window,
        session,
    });
}

/// Observer: a drag delta turns the dragged joint by eq. (10).
#[allow(clippy::too_many_arguments)]
pub fn drag_bone(
    mut drag: On<Pointer<Drag>>,
    proxies: Query<&BoneProxy>,
    rigs: Query<(&Rig, &GlobalTransform)>,
    cameras: Query<&GlobalTransform, With<Camera>>,
    mut transforms: Query<&mut Transform>,
    config: Res<PlausibilityConfig>,
    mut editor: ResMut<PoseEditor>,
    mut commands: Commands,
) {
    if proxies.get(drag.entity).is_err() {
        return;
    }
    drag.propagate(false);
    let Some(mut active) = editor.drag else {
        return;
    };
    let Ok((rig, rig_global)) = rigs.get(active.character) else {
        return;
    };
    let camera_world = cameras
        .get(active.camera)
        .map_or(Quat::IDENTITY, |g| g.rotation());
    let camera = (rig.frame * rig_global.rotation().inverse() * camera_world).normalize();
    let mut pose = rig.read_pose(|e| transforms.get(e).ok().copied());
    let eq10 = editor.eq10(active.window);
    let limit = joint_limit(&editor, &config, rig, active.session.joint);
    let joint = active.session.joint;
    let before = pose.rotations[joint];
    let after = active.session.drag(
        drag.event.delta,
        &rig.skeleton,
        &mut pose,
        &eq10,
        camera,
        limit.as_ref(),
    );
    if let Some(mut t) = rig
        .joints
        .get(joint)
        .and_then(|&e| transforms.get_mut(e).ok())
    {
        rig.write_joint(joint, &pose, &mut t);
    }
    editor.drag = Some(active);
    commands.trigger(PoseEdited {
        entity: active.character,
        joint,
        before,
        after,
    });
}

/// Observer: the end of a drag records the edit for undo.
pub fn end_bone_drag(
    mut end: On<Pointer<DragEnd>>,
    proxies: Query<&BoneProxy>,
    rigs: Query<&Rig>,
    transforms: Query<&Transform>,
    mut editor: ResMut<PoseEditor>,
) {
    if proxies.get(end.entity).is_err() {
        return;
    }
    end.propagate(false);
    let Some(active) = editor.drag.take() else {
        return;
    };
    let Ok(rig) = rigs.get(active.character) else {
        return;
    };
    let pose = rig.read_pose(|e| transforms.get(e).ok().copied());
    let edit = active.session.finish(&pose);
    editor.record(active.character, edit);
}
