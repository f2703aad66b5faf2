//! Reposing with the pointer (paper III.E, eq. 10): hover a bone, press it, drag, release.
//!
//! The pointer stream is Bevy picking's [`PointerInput`] (mouse and touch, in the order the
//! OS sent them), read by one system, [`edit_with_pointer`]:
//!
//! 1. **Press** (primary button): the bone under the pointer *where the press happened* is
//!    found by a mesh ray cast against the scene ([`BoneRayCast`], with the picking backend's
//!    rules: `Pickable`, render layers, nearest blocking hit), not from the hover state of
//!    the frame. At 2–5 frames a second a press and the first moves of a drag often arrive in
//!    one frame, and the frame's hover is where the pointer ended up, not where it was
//!    pressed. A hit on a [`BoneProxy`] selects its joint, pauses the character
//!    ([`PoseEditing`]) and starts a [`DragSession`].
//! 2. **Move**: while a drag is held, every move of that pointer adds to one delta per frame,
//!    applied once by eq. (10) (camera axes, window `O × G`, joint limits), written to the
//!    joint's `Transform` and announced with [`PoseEdited`].
//! 3. **Release**: the rest of the motion is applied and the edit is recorded for undo. The
//!    character stays paused until the user resumes it ([`PoseCommand::StopEditing`] or
//!    playing a clip).
//!
//! When no drag is held, the bone under the pointer is [`PoseEditor::hovered`], drawn by
//! [`highlight_proxies`](super::check::highlight_proxies). A press the egui panel owns
//! ([`InputOwner`]) never reaches the bones; once a drag has started it keeps the pointer
//! until release, wherever the pointer goes.
//!
//! [`PoseCommand::StopEditing`]: super::editor::PoseCommand::StopEditing

use bevy::camera::visibility::RenderLayers;
use bevy::camera::{NormalizedRenderTarget, RenderTarget};
use bevy::ecs::system::SystemParam;
use bevy::picking::Pickable;
use bevy::picking::mesh_picking::MeshPickingSettings;
use bevy::picking::mesh_picking::ray_cast::{MeshRayCast, MeshRayCastSettings, RayCastVisibility};
use bevy::picking::pointer::{Location, PointerAction, PointerButton, PointerId, PointerInput};
use bevy::prelude::*;
use bevy::window::PrimaryWindow;

use super::character::Rig;
use super::check::PlausibilityConfig;
use super::editor::{ActiveDrag, PoseEdited, PoseEditing, PoseEditor, SelectedJoint};
use super::editor::{joint_limit, start_editing};
use super::picking::BoneProxy;
use super::pose_edit::DragSession;
use crate::walk::InputOwner;

/// A bone found under the pointer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoneHit {
    /// The camera the pointer looked through.
    pub camera: Entity,
    /// The proxy hit.
    pub proxy: Entity,
    /// Its bone.
    pub bone: BoneProxy,
}

/// Ray casts from a pointer location into the scene, with the rules of Bevy's mesh picking
/// backend: entities that are not hoverable (`Pickable::IGNORE`, like the skinned bodies)
/// are skipped, render layers must match the camera's, and the nearest hit that blocks
/// (no `Pickable`, or `should_block_lower`) ends the search. The topmost camera (highest
/// `order`) whose viewport holds the location decides.
#[derive(SystemParam)]
pub struct BoneRayCast<'w, 's> {
    ray_cast: MeshRayCast<'w, 's>,
    cameras: Query<
        'w,
        's,
        (
            Entity,
            &'static Camera,
            &'static RenderTarget,
            &'static GlobalTransform,
            Option<&'static RenderLayers>,
        ),
    >,
    primary_window: Query<'w, 's, Entity, With<PrimaryWindow>>,
    proxies: Query<'w, 's, &'static BoneProxy>,
    pickables: Query<'w, 's, &'static Pickable>,
    layers: Query<'w, 's, &'static RenderLayers>,
    settings: Option<Res<'w, MeshPickingSettings>>,
}

impl BoneRayCast<'_, '_> {
    /// The bone under `location`, if the nearest thing there is a bone proxy.
    pub fn bone_at(&mut self, location: &Location) -> Option<BoneHit> {
        let (camera, ray, layers) = self.ray_at(location)?;
        let proxy = self.first_hit(ray, &layers)?;
        let bone = *self.proxies.get(proxy).ok()?;
        Some(BoneHit {
            camera,
            proxy,
            bone,
        })
    }

    /// The ray through `location` of the topmost active camera whose viewport holds it, with
    /// the camera and its render layers.
    fn ray_at(&self, location: &Location) -> Option<(Entity, Ray3d, RenderLayers)> {
        let window = self.primary_window.single().ok();
        self.cameras
            .iter()
            .filter(|(_, camera, target, ..)| {
                camera.is_active
                    && target.normalize(window).as_ref() == Some(&location.target)
                    && camera
                        .logical_viewport_rect()
                        .is_some_and(|r| r.contains(location.position))
            })
            .max_by_key(|(_, camera, ..)| camera.order)
            .and_then(|(entity, camera, _, global, layers)| {
                let ray = camera.viewport_to_world(global, location.position).ok()?;
                Some((entity, ray, layers.cloned().unwrap_or_default()))
            })
    }

    /// The nearest entity on `ray` that picking would hover (skipping `Pickable::IGNORE`, on
    /// `layers`), if it blocks what is behind it.
    fn first_hit(&mut self, ray: Ray3d, layers: &RenderLayers) -> Option<Entity> {
        let visibility = self
            .settings
            .as_ref()
            .map_or(RayCastVisibility::VisibleInView, |s| s.ray_cast_visibility);
        let require_markers = self.settings.as_ref().is_some_and(|s| s.require_markers);
        let (pickables, entity_layers) = (&self.pickables, &self.layers);
        let filter = |e: Entity| {
            let pickable = pickables.get(e).ok();
            (!require_markers || pickable.is_some())
                && pickable.is_none_or(|p| p.is_hoverable)
                && layers.intersects(&entity_layers.get(e).cloned().unwrap_or_default())
        };
        let blocks = |e: Entity| pickables.get(e).map_or(true, |p| p.should_block_lower);
        let settings = MeshRayCastSettings {
            visibility,
            filter: &filter,
            early_exit_test: &blocks,
        };
        let hits = self.ray_cast.cast_ray(ray, &settings);
        // Nearest first: the first proxy, unless something that blocks lies in front of it.
        hits.iter()
            .map(|(e, _)| *e)
            .find(|&e| self.proxies.contains(e) || blocks(e))
    }
}

/// What [`edit_with_pointer`] reads and writes besides the pointer stream.
#[derive(SystemParam)]
pub struct PointerEditParams<'w, 's> {
    bones: BoneRayCast<'w, 's>,
    owner: InputOwner<'w>,
    rigs: Query<'w, 's, (&'static Rig, Has<PoseEditing>)>,
    globals: Query<'w, 's, &'static GlobalTransform>,
    cameras: Query<'w, 's, &'static Camera>,
    windows: Query<'w, 's, &'static Window>,
    transforms: Query<'w, 's, &'static mut Transform>,
    players: Query<'w, 's, &'static mut AnimationPlayer>,
    config: Res<'w, PlausibilityConfig>,
    editor: ResMut<'w, PoseEditor>,
    commands: Commands<'w, 's>,
}

/// Reads the pointer stream in order: presses start drags on the bone under the press,
/// moves accumulate into one delta per frame, releases end the drag (see the module docs).
pub fn edit_with_pointer(
    mut inputs: MessageReader<PointerInput>,
    mut p: PointerEditParams,
    mut last: Local<Option<Location>>,
) {
    for input in inputs.read() {
        let held = p.editor.drag.is_some_and(|d| d.pointer == input.pointer_id);
        match input.action {
            PointerAction::Press(PointerButton::Primary) if p.editor.drag.is_none() => {
                p.press(input.pointer_id, &input.location);
            }
            PointerAction::Move { delta } if held => {
                if let Some(drag) = p.editor.drag.as_mut() {
                    drag.pending += delta;
                }
            }
            PointerAction::Release(PointerButton::Primary) if held => p.release(),
            _ => {}
        }
        if input.pointer_id == PointerId::Mouse {
            *last = Some(input.location.clone());
        }
    }
    p.apply_pending();
    if p.editor.drag.is_none() {
        p.hover(last.as_ref());
    }
}

impl PointerEditParams<'_, '_> {
    /// A primary press at `location`: starts a drag if a bone is there.
    fn press(&mut self, pointer: PointerId, location: &Location) {
        if self.owner.panel_owns_pointer() {
            return;
        }
        let Some(hit) = self.bones.bone_at(location) else {
            return;
        };
        let character = hit.bone.rig;
        let Ok((rig, editing)) = self.rigs.get(character) else {
            return;
        };
        if !editing {
            start_editing(&mut self.commands, character, rig, &mut self.players);
        }
        let pose = rig.read_pose(|e| self.transforms.get(e).ok().copied());
        let window =
            pointer_window_size(location, &self.windows, self.cameras.get(hit.camera).ok())
                .unwrap_or(self.editor.window_fallback);
        let joint = hit.bone.joint;
        self.editor.selected = Some(SelectedJoint { character, joint });
        self.editor.hovered = None;
        self.editor.drag = DragSession::begin(joint, &pose).map(|session| ActiveDrag {
            character,
            camera: hit.camera,
            pointer,
            window,
            pending: Vec2::ZERO,
            session,
        });
    }

    /// Turns the dragged joint by the motion gathered since the last call (eq. 10).
    fn apply_pending(&mut self) {
        let Some(mut active) = self.editor.drag else {
            return;
        };
        if active.pending == Vec2::ZERO {
            return;
        }
        let delta = std::mem::take(&mut active.pending);
        let Ok((rig, _)) = self.rigs.get(active.character) else {
            self.editor.drag = None;
            return;
        };
        let mut pose = rig.read_pose(|e| self.transforms.get(e).ok().copied());
        // The camera's rotation in the skeleton's model space.
        let camera_world = self
            .globals
            .get(active.camera)
            .map_or(Quat::IDENTITY, |g| g.rotation());
        let model_world = rig
            .root_global(&self.globals)
            .map_or(Quat::IDENTITY, |root| {
                rig.model_to_world(&pose, &root)
                    .to_scale_rotation_translation()
                    .1
            });
        let camera = (model_world.inverse() * camera_world).normalize();
        let eq10 = self.editor.eq10(active.window);
        let joint = active.session.joint;
        let limit = joint_limit(&self.editor, &self.config, rig, joint);
        let before = pose.rotations[joint];
        let after = active.session.drag(
            delta,
            &rig.skeleton,
            &mut pose,
            &eq10,
            camera,
            limit.as_ref(),
        );
        if let Some(mut t) = rig
            .joints
            .get(joint)
            .and_then(|&e| self.transforms.get_mut(e).ok())
        {
            rig.write_joint(joint, &pose, &mut t);
        }
        self.editor.drag = Some(active);
        self.commands.trigger(PoseEdited {
            entity: active.character,
            joint,
            before,
            after,
        });
    }

    /// The end of a drag: the rest of its motion, then the edit into the undo history.
    fn release(&mut self) {
        self.apply_pending();
        let Some(active) = self.editor.drag.take() else {
            return;
        };
        let Ok((rig, _)) = self.rigs.get(active.character) else {
            return;
        };
        let pose = rig.read_pose(|e| self.transforms.get(e).ok().copied());
        let edit = active.session.finish(&pose);
        self.editor.record(active.character, edit);
    }

    /// The bone under the mouse, for highlighting (looked up again every frame while a rig
    /// exists, since bones move under a still pointer).
    fn hover(&mut self, location: Option<&Location>) {
        let over_panel = self.owner.panel_owns_pointer();
        let hovered = match location {
            Some(location) if !over_panel && !self.rigs.is_empty() => {
                self.bones.bone_at(location).map(|hit| SelectedJoint {
                    character: hit.bone.rig,
                    joint: hit.bone.joint,
                })
            }
            _ => None,
        };
        if self.editor.hovered != hovered {
            self.editor.hovered = hovered;
        }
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
