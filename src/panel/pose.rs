//! The pose editor section: the selected joint's Euler angles as editable fields (in the
//! chosen order), the drag mapping, joint limits, undo/redo, saving the pose as a key of a
//! library clip, writing a clip to BVH, and the plausibility report of the current pose.

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy_egui::egui;

use super::PanelAppExt;

use crate::rig::check::describe_issue;
use crate::rig::editor::selected_euler;
use crate::rig::euler::EulerOrder;
use crate::rig::pose_edit::Eq10Form;
use crate::rig::{
    CharacterMotions, DragMapping, MotionLibrary, PoseCommand, PoseEditing, PoseEditor, PoseReport,
    Rig, SelectedJoint,
};

/// Registers the "Pose editor" section (order 30, shown while `RigPlugin` is added), its
/// state and its keys.
pub fn add_section(app: &mut App) {
    app.init_resource::<PosePanelState>()
        .init_resource::<PoseShortcuts>()
        .add_systems(
            Update,
            pose_shortcuts
                .run_if(resource_exists::<PoseEditor>)
                .run_if(resource_exists::<ButtonInput<KeyCode>>)
                .run_if(crate::walk::keyboard_free)
                .in_set(super::PanelSystems::Keys),
        )
        .add_panel_section_for::<PoseEditor, _>("Pose editor", 30, pose_section);
}

/// The pose editor's keys (undo and redo with Ctrl held).
#[derive(Resource, Debug, Clone, Reflect)]
#[reflect(Resource, Default, Debug, Clone)]
pub struct PoseShortcuts {
    /// Pauses the panel's character for editing, or resumes its clip.
    pub pause: KeyCode,
    /// With Ctrl: undoes the last edit.
    pub undo: KeyCode,
    /// With Ctrl: redoes the last undone edit.
    pub redo: KeyCode,
}

impl Default for PoseShortcuts {
    fn default() -> Self {
        Self {
            pause: KeyCode::Space,
            undo: KeyCode::KeyZ,
            redo: KeyCode::KeyY,
        }
    }
}

/// Sends the [`PoseCommand`] of a pressed [`PoseShortcuts`] key.
pub fn pose_shortcuts(
    keys: Res<ButtonInput<KeyCode>>,
    shortcuts: Res<PoseShortcuts>,
    editor: Res<PoseEditor>,
    rigs: Query<(Entity, &Rig)>,
    editing: Query<(), With<PoseEditing>>,
    mut commands: MessageWriter<PoseCommand>,
) {
    let ctrl = keys.any_pressed([KeyCode::ControlLeft, KeyCode::ControlRight]);
    if ctrl && keys.just_pressed(shortcuts.undo) {
        commands.write(PoseCommand::Undo);
    }
    if ctrl && keys.just_pressed(shortcuts.redo) {
        commands.write(PoseCommand::Redo);
    }
    if !ctrl
        && keys.just_pressed(shortcuts.pause)
        && let Some(character) = current_character(&editor, &rigs)
    {
        commands.write(if editing.contains(character) {
            PoseCommand::StopEditing { character }
        } else {
            PoseCommand::StartEditing { character }
        });
    }
}

/// What the section remembers between frames.
#[derive(Resource, Debug, Clone, Default, Reflect)]
#[reflect(Resource, Default, Debug, Clone)]
pub struct PosePanelState {
    /// Library clip a key is saved into.
    pub clip: String,
    /// Frame replaced by "Save key".
    pub frame: usize,
    /// Append a new frame instead.
    pub append: bool,
    /// Where "Write BVH" writes.
    pub path: String,
}

/// The character the panel works on: the selected one, else [`PoseEditor::focus`], else the
/// first rig.
pub fn current_character(editor: &PoseEditor, rigs: &Query<(Entity, &Rig)>) -> Option<Entity> {
    editor
        .selected
        .map(|s| s.character)
        .into_iter()
        .chain(editor.focus)
        .find(|&c| rigs.contains(c))
        .or_else(|| rigs.iter().map(|(e, _)| e).min())
}

/// The clip a character plays most strongly and its current frame.
pub fn playing_frame(
    motions: Option<&CharacterMotions>,
    player: Option<&AnimationPlayer>,
) -> Option<(String, usize)> {
    let (motions, player) = (motions?, player?);
    let (node, active) = player
        .playing_animations()
        .max_by(|a, b| a.1.weight().total_cmp(&b.1.weight()))?;
    let motion = motions.by_node(*node)?;
    let frame = (active.seek_time() / motion.frame_time.max(1e-6)).round() as usize;
    Some((
        motion.name.clone(),
        frame.min(motion.frames.saturating_sub(1)),
    ))
}

/// Everything the section reads.
#[derive(SystemParam)]
pub struct PoseSectionParams<'w, 's> {
    editor: ResMut<'w, PoseEditor>,
    state: ResMut<'w, PosePanelState>,
    library: Res<'w, MotionLibrary>,
    rigs: Query<'w, 's, (Entity, &'static Rig)>,
    editing: Query<'w, 's, (), With<PoseEditing>>,
    reports: Query<'w, 's, &'static PoseReport>,
    transforms: Query<'w, 's, &'static Transform>,
    players: Query<
        'w,
        's,
        (
            Option<&'static CharacterMotions>,
            Option<&'static AnimationPlayer>,
        ),
    >,
    commands: MessageWriter<'w, PoseCommand>,
}

/// The section system.
pub fn pose_section(InMut(ui): InMut<egui::Ui>, mut p: PoseSectionParams) {
    let Some(character) = current_character(&p.editor, &p.rigs) else {
        ui.label("No character.");
        return;
    };
    let Ok((_, rig)) = p.rigs.get(character) else {
        return;
    };
    let rig = rig.clone();
    editing_row(ui, &mut p, character, &rig);
    joint_row(ui, &mut p, character, &rig);
    angle_rows(ui, &mut p, &rig);
    mapping_rows(ui, &mut p.editor);
    ui.horizontal(|ui| {
        if ui
            .add_enabled(p.editor.history.can_undo(), egui::Button::new("Undo"))
            .clicked()
        {
            p.commands.write(PoseCommand::Undo);
        }
        if ui
            .add_enabled(p.editor.history.can_redo(), egui::Button::new("Redo"))
            .clicked()
        {
            p.commands.write(PoseCommand::Redo);
        }
    });
    ui.separator();
    key_rows(ui, &mut p, character);
    ui.separator();
    report_rows(ui, &p, character, &rig);
}

/// The character's state on a line of its own, then one button of fixed size that pauses or
/// resumes: nothing the user aims at moves while a clip plays.
fn editing_row(ui: &mut egui::Ui, p: &mut PoseSectionParams, character: Entity, rig: &Rig) {
    let editing = p.editing.contains(character);
    let status = if editing {
        "Editing (animation paused)".to_owned()
    } else {
        let (motions, player) = p.players.get(rig.player).unwrap_or((None, None));
        match playing_frame(motions, player) {
            Some((clip, frame)) => {
                let status = format!("Playing {clip} at frame {frame}");
                p.state.clip = clip;
                p.state.frame = frame;
                status
            }
            None => "Not playing".to_owned(),
        }
    };
    ui.label(status);
    let (text, command) = if editing {
        ("Resume", PoseCommand::StopEditing { character })
    } else {
        ("Pause and edit", PoseCommand::StartEditing { character })
    };
    let button = egui::Button::new(text).min_size(egui::vec2(120.0, 0.0));
    if ui.add(button).clicked() {
        p.commands.write(command);
    }
}

fn joint_row(ui: &mut egui::Ui, p: &mut PoseSectionParams, character: Entity, rig: &Rig) {
    let selected = p.editor.selected.filter(|s| s.character == character);
    let text = selected.map_or_else(
        || "(drag a bone)".to_owned(),
        |s| rig.joint_name(s.joint).to_owned(),
    );
    egui::ComboBox::from_label("Joint")
        .selected_text(text)
        .show_ui(ui, |ui| {
            for j in 0..rig.skeleton.len() {
                let chosen = selected.is_some_and(|s| s.joint == j);
                if ui.selectable_label(chosen, rig.joint_name(j)).clicked() {
                    p.commands.write(PoseCommand::Select(SelectedJoint {
                        character,
                        joint: j,
                    }));
                }
            }
        });
}

fn angle_rows(ui: &mut egui::Ui, p: &mut PoseSectionParams, rig: &Rig) {
    let order = p.editor.order;
    egui::ComboBox::from_label("Euler order")
        .selected_text(order.name())
        .show_ui(ui, |ui| {
            for o in EulerOrder::ALL {
                ui.selectable_value(&mut p.editor.order, o, o.name());
            }
        });
    let Some(selected) = p.editor.selected else {
        return;
    };
    let Some(mut angles) = selected_euler(&p.editor, rig, |e| p.transforms.get(e).ok().copied())
    else {
        return;
    };
    let before = angles;
    let axes = order.axes();
    ui.horizontal(|ui| {
        for (k, axis) in axes.iter().enumerate() {
            ui.label(["X", "Y", "Z"][*axis]);
            ui.add(
                egui::DragValue::new(&mut angles[k])
                    .speed(0.5)
                    .range(-180.0..=180.0)
                    .suffix("°"),
            );
        }
    });
    if angles != before {
        p.commands.write(PoseCommand::SetEuler {
            joint: selected,
            degrees: angles,
        });
    }
}

fn mapping_rows(ui: &mut egui::Ui, editor: &mut PoseEditor) {
    ui.horizontal(|ui| {
        ui.label("Drag:");
        ui.radio_value(&mut editor.mapping, DragMapping::Trackball, "pitch/yaw");
        ui.radio_value(&mut editor.mapping, DragMapping::Roll, "roll");
    });
    ui.horizontal(|ui| {
        ui.label("Eq. 10:");
        ui.radio_value(&mut editor.form, Eq10Form::Weighted, "weighted");
        ui.radio_value(&mut editor.form, Eq10Form::Ratio, "ratio (as printed)");
    });
    ui.checkbox(&mut editor.clamp_to_limits, "Clamp to joint limits");
}

fn key_rows(ui: &mut egui::Ui, p: &mut PoseSectionParams, character: Entity) {
    let names = p.library.names();
    if p.state.clip.is_empty()
        && let Some(first) = names.first()
    {
        p.state.clip = first.clone();
    }
    egui::ComboBox::from_label("Clip")
        .selected_text(p.state.clip.clone())
        .show_ui(ui, |ui| {
            for name in &names {
                ui.selectable_value(&mut p.state.clip, name.clone(), name);
            }
        });
    ui.horizontal(|ui| {
        ui.checkbox(&mut p.state.append, "append");
        ui.add_enabled(
            !p.state.append,
            egui::DragValue::new(&mut p.state.frame).prefix("frame "),
        );
        if ui.button("Save key").clicked() {
            p.commands.write(PoseCommand::SaveKey {
                character,
                clip: p.state.clip.clone(),
                frame: (!p.state.append).then_some(p.state.frame),
            });
        }
    });
    if p.state.path.is_empty() {
        p.state.path = "edited.bvh".into();
    }
    ui.horizontal(|ui| {
        ui.text_edit_singleline(&mut p.state.path);
        if ui.button("Write BVH").clicked() {
            p.commands.write(PoseCommand::WriteBvh {
                clip: p.state.clip.clone(),
                path: p.state.path.clone().into(),
            });
        }
    });
    if let Some(status) = &p.editor.status {
        ui.label(status);
    }
}

fn report_rows(ui: &mut egui::Ui, p: &PoseSectionParams, character: Entity, rig: &Rig) {
    let Ok(report) = p.reports.get(character) else {
        return;
    };
    let report = &report.0;
    let (text, color) = if report.is_plausible() {
        ("Pose plausible", egui::Color32::from_rgb(90, 200, 110))
    } else {
        ("Pose implausible", egui::Color32::from_rgb(235, 80, 80))
    };
    ui.colored_label(color, text);
    ui.label(format!(
        "Balance: {}  ·  feet on the ground: {}",
        if report.balanced { "yes" } else { "no" },
        report.contacts
    ));
    for joint in report.joints.iter().filter(|j| !j.issues.is_empty()) {
        for issue in &joint.issues {
            ui.colored_label(
                egui::Color32::from_rgb(235, 80, 80),
                format!("{}: {}", rig.joint_name(joint.joint), describe_issue(issue)),
            );
        }
    }
}
