//! The motion library section: every clip with its length, a Play button per clip for the
//! current character (cross-faded), and a two-clip blend with a weight slider.

use std::time::Duration;

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy_egui::egui;

use super::PanelAppExt;

use super::pose::current_character;
use crate::rig::{BlendMotions, CharacterMotions, MotionLibrary, PlayMotion, PoseEditor, Rig};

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
    blend_rows(ui, &mut p, character);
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
