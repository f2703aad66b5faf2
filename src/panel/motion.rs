//! The motion library section: every clip with its length, how many core joints it drives on
//! the current character (or why it cannot play), a Play button per clip (cross-faded), a
//! two-clip blend with a weight slider, and the character's joint map ([`BoneMapReport`]).

use std::time::Duration;

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy_egui::egui;

use super::PanelAppExt;

use super::pose::current_character;
use crate::rig::humanoid::CORE;
use crate::rig::{
    BlendMotions, BoneMapReport, CharacterMotions, MotionLibrary, PlayMotion, PoseEditor, Rig,
};

/// Registers the "Motion library" section (order 20) and its state.
pub fn add_section(app: &mut App) {
    app.init_resource::<MotionPanelState>()
        .add_panel_section_for::<MotionLibrary, _>("Motion library", 20, motion_section);
}

/// What the section remembers between frames.
#[derive(Resource, Debug, Clone, Reflect)]
#[reflect(Resource, Default, Debug, Clone)]
pub struct MotionPanelState {
    /// Cross-fade time of Play.
    pub transition: f32,
    /// First clip of the blend.
    pub blend_a: String,
    /// Second clip of the blend.
    pub blend_b: String,
    /// Weight of the second clip.
    pub weight: f32,
}

impl Default for MotionPanelState {
    fn default() -> Self {
        Self {
            transition: 0.3,
            blend_a: String::new(),
            blend_b: String::new(),
            weight: 0.5,
        }
    }
}

/// Everything the section reads.
#[derive(SystemParam)]
pub struct MotionSectionParams<'w, 's> {
    editor: Res<'w, PoseEditor>,
    state: ResMut<'w, MotionPanelState>,
    library: Res<'w, MotionLibrary>,
    rigs: Query<'w, 's, (Entity, &'static Rig)>,
    motions: Query<'w, 's, &'static CharacterMotions>,
    reports: Query<'w, 's, &'static BoneMapReport>,
    play: MessageWriter<'w, PlayMotion>,
    blend: MessageWriter<'w, BlendMotions>,
}

/// The section system.
pub fn motion_section(InMut(ui): InMut<egui::Ui>, mut p: MotionSectionParams) {
    if p.library.is_empty() {
        ui.label(if p.library.pending() > 0 {
            "Loading clips…"
        } else {
            "The library is empty."
        });
        return;
    }
    let character = current_character(&p.editor, &p.rigs);
    let prepared = character
        .and_then(|c| p.rigs.get(c).ok())
        .and_then(|(_, rig)| p.motions.get(rig.player).ok());
    let report = character.and_then(|c| p.reports.get(c).ok());
    ui.add(
        egui::Slider::new(&mut p.state.transition, 0.0..=2.0)
            .text("cross-fade (s)")
            .step_by(0.05),
    );
    egui::Grid::new("motion clips")
        .striped(true)
        .show(ui, |ui| {
            for (name, clip) in p.library.iter() {
                ui.label(name);
                ui.label(format!(
                    "{} frames, {:.1} s",
                    clip.frames(),
                    clip.duration()
                ));
                match report.and_then(|r| r.clip(name)) {
                    Some(m) if m.error.is_some() => {
                        ui.colored_label(egui::Color32::LIGHT_RED, "cannot play")
                            .on_hover_text(m.error.clone().unwrap_or_default());
                    }
                    Some(m) => {
                        ui.label(format!("{}/{} core", m.core_mapped, CORE.len()))
                            .on_hover_text(format!("not driven: {:?}", m.core_unmapped));
                    }
                    None => {
                        ui.label("");
                    }
                }
                let playable = prepared.is_some_and(|m| m.get(name).is_some());
                if ui
                    .add_enabled(playable, egui::Button::new("Play"))
                    .clicked()
                    && let Some(character) = character
                {
                    p.play.write(PlayMotion {
                        character,
                        clip: name.to_owned(),
                        transition: Duration::from_secs_f32(p.state.transition),
                        repeat: true,
                    });
                }
                ui.end_row();
            }
        });
    if let Some(report) = report {
        joint_map(ui, report);
    }
    blend_rows(ui, &mut p, character);
}

/// The character's joint map: its humanoid reading, then each library joint of the first
/// clip with its rig joint, how it was matched and how sure.
fn joint_map(ui: &mut egui::Ui, report: &BoneMapReport) {
    egui::CollapsingHeader::new(format!(
        "Joint map ({}/{} core joints found)",
        report.core_found,
        CORE.len()
    ))
    .show(ui, |ui| {
        if let Some(why) = &report.not_humanoid {
            ui.colored_label(
                egui::Color32::YELLOW,
                format!("Not read as a humanoid: {why}"),
            );
        }
        let Some(clip) = report.clips.first() else {
            return;
        };
        ui.label(format!("Clip {:?}:", clip.clip));
        egui::Grid::new("joint map").striped(true).show(ui, |ui| {
            for pair in &clip.pairs {
                ui.label(&pair.library_joint);
                ui.label(pair.rig_joint.as_deref().unwrap_or("—"));
                ui.label(pair.how.as_deref().unwrap_or(""));
                ui.label(if pair.rig_joint.is_some() {
                    format!("{:.0} %", pair.confidence * 100.0)
                } else {
                    String::new()
                });
                ui.end_row();
            }
        });
    });
}

fn blend_rows(ui: &mut egui::Ui, p: &mut MotionSectionParams, character: Option<Entity>) {
    let names = p.library.names();
    for (slot, label) in [(0, "Blend A"), (1, "Blend B")] {
        let value = if slot == 0 {
            &mut p.state.blend_a
        } else {
            &mut p.state.blend_b
        };
        if value.is_empty() {
            *value = names
                .get(slot.min(names.len() - 1))
                .cloned()
                .unwrap_or_default();
        }
        egui::ComboBox::from_label(label)
            .selected_text(value.clone())
            .show_ui(ui, |ui| {
                for name in &names {
                    ui.selectable_value(value, name.clone(), name);
                }
            });
    }
    ui.horizontal(|ui| {
        ui.add(egui::Slider::new(&mut p.state.weight, 0.0..=1.0).text("weight of B"));
        if ui.button("Blend").clicked()
            && let Some(character) = character
        {
            p.blend.write(BlendMotions {
                character,
                clips: vec![
                    (p.state.blend_a.clone(), 1.0 - p.state.weight),
                    (p.state.blend_b.clone(), p.state.weight),
                ],
            });
        }
    });
}
