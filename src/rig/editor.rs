//! The pose editor's state and commands: which joint is selected, how drags map to rotations
//! (eq. 10), undo/redo, saving the pose as a key of a library clip and writing a clip back to
//! BVH. The mouse side lives in [`pointer`](super::pointer); the egui side in
//! `panel::pose`; both only read [`PoseEditor`] and send [`PoseCommand`]s.
//!
//! While a character is edited it carries [`PoseEditing`]: its `AnimationPlayer` is paused
//! and its joints lose `AnimatedBy`, because a paused animation is still applied every frame
//! and would overwrite the edit. [`PoseCommand::StopEditing`] (or playing a clip) resumes.

use std::path::PathBuf;

use bevy::animation::AnimatedBy;
use bevy::picking::pointer::PointerId;
use bevy::prelude::*;

use super::character::{BoneMapSpec, Rig};
use super::check::PlausibilityConfig;
use super::euler::EulerOrder;
use super::library::MotionLibrary;
use super::playback::bone_map;
use super::pose_edit::{
    DragSession, Edit, EditHistory, Eq10, Eq10Form, JointLimit, euler_degrees, set_euler_degrees,
};
use super::retarget::{RetargetOptions, Retargeter};
use super::skeleton::Pose;

/// Which preset of eq. (10) a drag uses (see [`Eq10`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Reflect)]
#[reflect(Default, Debug, Clone, PartialEq)]
pub enum DragMapping {
    /// Pitch from vertical drags, yaw from horizontal ones ([`Eq10::trackball`]).
    #[default]
    Trackball,
    /// Roll about the view axis from horizontal drags ([`Eq10::roll`]).
    Roll,
}

/// A selected joint of a character.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Debug, Clone, PartialEq)]
pub struct SelectedJoint {
    /// The entity with the [`Rig`].
    pub character: Entity,
    /// The joint index in the rig's skeleton.
    pub joint: usize,
}

/// A drag in progress.
#[derive(Debug, Clone, Copy, Reflect)]
#[reflect(Debug, Clone)]
pub struct ActiveDrag {
    /// The character.
    pub character: Entity,
    /// The camera the drag is seen through.
    pub camera: Entity,
    /// The pointer holding the drag.
    pub pointer: PointerId,
    /// The window (or viewport) size `O × G` in logical pixels.
    pub window: Vec2,
    /// Pointer motion since the drag was last applied (one delta per frame).
    pub pending: Vec2,
    /// The eq. (10) session.
    pub session: DragSession,
}

/// State of the pose editor.
#[derive(Resource, Debug, Reflect)]
#[reflect(Resource, Default, Debug)]
pub struct PoseEditor {
    /// Order of the Euler angles shown and typed.
    pub order: EulerOrder,
    /// How drags map to rotations.
    pub mapping: DragMapping,
    /// The paper's ratio form or the weighted reading of eq. (10).
    pub form: Eq10Form,
    /// Clamp edits to the joint limits of [`PlausibilityConfig::table`].
    pub clamp_to_limits: bool,
    /// Window size used when the pointer's target has none.
    pub window_fallback: Vec2,
    /// The character the panel and the shortcuts act on while no joint is selected (`None`:
    /// the first rig).
    pub focus: Option<Entity>,
    /// The selected joint.
    pub selected: Option<SelectedJoint>,
    /// The bone under the pointer (none while a drag is held).
    pub hovered: Option<SelectedJoint>,
    /// The drag in progress.
    pub drag: Option<ActiveDrag>,
    /// Undo/redo of the selected character's edits.
    pub history: EditHistory,
    /// The character the history belongs to.
    pub history_character: Option<Entity>,
    /// Result of the last save or write, for display.
    pub status: Option<String>,
}

impl Default for PoseEditor {
    fn default() -> Self {
        Self {
            order: EulerOrder::ZXY,
            mapping: DragMapping::Trackball,
            form: Eq10Form::Weighted,
            clamp_to_limits: true,
            window_fallback: Vec2::new(1280.0, 720.0),
            focus: None,
            selected: None,
            hovered: None,
            drag: None,
            history: EditHistory::default(),
            history_character: None,
            status: None,
        }
    }
}

impl PoseEditor {
    /// The eq. (10) parameters for a window of `size` pixels.
    pub fn eq10(&self, size: Vec2) -> Eq10 {
        let eq = match self.mapping {
            DragMapping::Trackball => Eq10::trackball(size),
            DragMapping::Roll => Eq10::roll(size),
        };
        Eq10 {
            form: self.form,
            ..eq
        }
    }

    /// Records an applied edit of `character`'s pose (a new character starts a new history).
    pub fn record(&mut self, character: Entity, edit: Edit) {
        if self.history_character != Some(character) {
            self.history = EditHistory::default();
            self.history_character = Some(character);
        }
        self.history.push(edit);
    }
}

/// Marks a character being edited: its player is paused and its joints are not animated.
#[derive(Component, Debug, Clone, Copy, Default, Reflect)]
#[reflect(Component, Default, Debug, Clone)]
pub struct PoseEditing;

/// A joint of a character was turned by the editor (drag, typed angles, undo or redo).
#[derive(EntityEvent, Debug, Clone, Copy)]
pub struct PoseEdited {
    /// The character.
    pub entity: Entity,
    /// The joint.
    pub joint: usize,
    /// Its local rotation before (model space for roots).
    pub before: Quat,
    /// And after.
    pub after: Quat,
}

/// Requests to the pose editor (sent by the panel, or by any system).
#[derive(Message, Debug, Clone, PartialEq)]
pub enum PoseCommand {
    /// Selects a joint.
    Select(SelectedJoint),
    /// Pauses the character's animation for editing.
    StartEditing {
        /// The character.
        character: Entity,
    },
    /// Gives the character back to its animation.
    StopEditing {
        /// The character.
        character: Entity,
    },
    /// Sets a joint's rotation from Euler angles (degrees, in [`PoseEditor::order`]).
    SetEuler {
        /// The joint.
        joint: SelectedJoint,
        /// The angles.
        degrees: Vec3,
    },
    /// Reverts the latest edit.
    Undo,
    /// Re-applies the latest undone edit.
    Redo,
    /// Saves the character's pose as frame `frame` of library clip `clip` (`None`: append).
    SaveKey {
        /// The character.
        character: Entity,
        /// Library clip.
        clip: String,
        /// Frame to replace, or `None` to append.
        frame: Option<usize>,
    },
    /// Writes library clip `clip` to a BVH file.
    WriteBvh {
        /// Library clip.
        clip: String,
        /// Where.
        path: PathBuf,
    },
}

/// Pauses `rig`'s player and detaches its joints from it (see the module docs).
pub fn start_editing(
    commands: &mut Commands,
    character: Entity,
    rig: &Rig,
    players: &mut Query<&mut AnimationPlayer>,
) {
    if let Ok(mut player) = players.get_mut(rig.player) {
        player.pause_all();
    }
    for &joint in &rig.joints {
        commands.entity(joint).remove::<AnimatedBy>();
    }
    commands.entity(character).insert(PoseEditing);
}

/// Undoes [`start_editing`].
pub fn stop_editing(
    commands: &mut Commands,
    character: Entity,
    rig: &Rig,
    players: &mut Query<&mut AnimationPlayer>,
) {
    if let Ok(mut player) = players.get_mut(rig.player) {
        player.resume_all();
    }
    for &joint in &rig.joints {
        commands.entity(joint).insert(AnimatedBy(rig.player));
    }
    commands.entity(character).remove::<PoseEditing>();
}

/// The joint limit the editor clamps joint `j` of `rig` with, if any.
pub fn joint_limit(
    editor: &PoseEditor,
    config: &PlausibilityConfig,
    rig: &Rig,
    j: usize,
) -> Option<JointLimit> {
    if !editor.clamp_to_limits {
        return None;
    }
    let name = rig.canonical.get(j).copied().flatten()?;
    config.table.rule(name).and_then(|r| r.limit)
}

/// Everything [`apply_pose_commands`] reads and writes.
#[derive(bevy::ecs::system::SystemParam)]
pub struct EditorParams<'w, 's> {
    commands: Commands<'w, 's>,
    editor: ResMut<'w, PoseEditor>,
    library: ResMut<'w, MotionLibrary>,
    config: Res<'w, PlausibilityConfig>,
    rigs: Query<'w, 's, (&'static Rig, Has<PoseEditing>)>,
    transforms: Query<'w, 's, &'static mut Transform>,
    players: Query<'w, 's, &'static mut AnimationPlayer>,
}

impl EditorParams<'_, '_> {
    fn pose(&self, rig: &Rig) -> Pose {
        rig.read_pose(|e| self.transforms.get(e).ok().copied())
    }

    /// Makes sure `character` is being edited; returns its rig.
    fn editing(&mut self, character: Entity) -> Option<Rig> {
        let (rig, editing) = self.rigs.get(character).ok()?;
        let rig = rig.clone();
        if !editing {
            start_editing(&mut self.commands, character, &rig, &mut self.players);
        }
        Some(rig)
    }

    /// Writes joint `j` of `pose` to its entity and announces the edit.
    fn apply(&mut self, character: Entity, rig: &Rig, pose: &Pose, edit: Edit) {
        if let Some(mut t) = rig
            .joints
            .get(edit.joint)
            .and_then(|&e| self.transforms.get_mut(e).ok())
        {
            rig.write_joint(edit.joint, pose, &mut t);
        }
        self.commands.trigger(PoseEdited {
            entity: character,
            joint: edit.joint,
            before: edit.before,
            after: edit.after,
        });
    }

    fn set_euler(&mut self, joint: SelectedJoint, degrees: Vec3) {
        let Some(rig) = self.editing(joint.character) else {
            return;
        };
        let mut pose = self.pose(&rig);
        let Some(mut edit) = set_euler_degrees(&mut pose, joint.joint, self.editor.order, degrees)
        else {
            return;
        };
        if let (Some(limit), Some(j)) = (
            joint_limit(&self.editor, &self.config, &rig, joint.joint),
            rig.skeleton.joint(joint.joint),
        ) {
            edit.after = limit.clamp(j.rest.rotation, edit.after);
            pose.rotations[joint.joint] = edit.after;
        }
        self.editor.record(joint.character, edit);
        self.apply(joint.character, &rig, &pose, edit);
    }

    fn undo_redo(&mut self, redo: bool) {
        let Some(character) = self.editor.history_character else {
            return;
        };
        let Some(rig) = self.editing(character) else {
            return;
        };
        let mut pose = self.pose(&rig);
        let edit = if redo {
            self.editor.history.redo(&mut pose)
        } else {
            self.editor.history.undo(&mut pose)
        };
        if let Some(edit) = edit {
            let shown = if redo {
                edit
            } else {
                Edit {
                    joint: edit.joint,
                    before: edit.after,
                    after: edit.before,
                }
            };
            self.apply(character, &rig, &pose, shown);
        }
    }

    fn save_key(&mut self, character: Entity, clip: &str, frame: Option<usize>) {
        let Ok((rig, _)) = self.rigs.get(character) else {
            return;
        };
        let pose = self.pose(rig);
        let Some(target) = self.library.get(clip) else {
            self.editor.status = Some(format!("no clip {clip:?}"));
            return;
        };
        let pose = if target.skeleton == rig.skeleton {
            pose
        } else {
            let reverse = match &rig.bone_map {
                BoneMapSpec::Auto => BoneMapSpec::Auto,
                BoneMapSpec::Pairs(p) => {
                    BoneMapSpec::Pairs(p.iter().map(|(a, b)| (b.clone(), a.clone())).collect())
                }
            };
            let map = bone_map(&reverse, &rig.skeleton, &target.skeleton);
            Retargeter::new(
                &rig.skeleton,
                &target.skeleton,
                map,
                RetargetOptions::default(),
            )
            .pose(&pose)
        };
        let frame = frame.unwrap_or(target.frames());
        self.editor.status = Some(match self.library.save_key(clip, frame, &pose) {
            Ok(()) => format!("saved the pose as frame {frame} of {clip:?}"),
            Err(e) => format!("could not save the key: {e}"),
        });
    }
}

/// Applies every [`PoseCommand`] sent this frame.
pub fn apply_pose_commands(mut commands: MessageReader<PoseCommand>, mut p: EditorParams) {
    for command in commands.read() {
        match command {
            PoseCommand::Select(joint) => p.editor.selected = Some(*joint),
            PoseCommand::StartEditing { character } => {
                p.editing(*character);
            }
            PoseCommand::StopEditing { character } => {
                if let Ok((rig, true)) = p.rigs.get(*character) {
                    let rig = rig.clone();
                    stop_editing(&mut p.commands, *character, &rig, &mut p.players);
                }
            }
            PoseCommand::SetEuler { joint, degrees } => p.set_euler(*joint, *degrees),
            PoseCommand::Undo => p.undo_redo(false),
            PoseCommand::Redo => p.undo_redo(true),
            PoseCommand::SaveKey {
                character,
                clip,
                frame,
            } => p.save_key(*character, clip, *frame),
            PoseCommand::WriteBvh { clip, path } => {
                p.editor.status = Some(match p.library.write_bvh(clip, path) {
                    Ok(()) => format!("wrote {clip:?} to {}", path.display()),
                    Err(e) => format!("could not write {}: {e}", path.display()),
                });
            }
        }
    }
}

/// The selected joint's Euler angles (degrees, in the editor's order), for display.
pub fn selected_euler(
    editor: &PoseEditor,
    rig: &Rig,
    transform: impl Fn(Entity) -> Option<Transform>,
) -> Option<Vec3> {
    let selected = editor.selected?;
    let pose = rig.read_pose(transform);
    euler_degrees(&pose, selected.joint, editor.order)
}
