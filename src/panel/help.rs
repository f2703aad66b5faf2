//! The on-screen help: the keys and mouse gestures of the walkthrough, read from
//! [`WalkSettings`] and [`PoseShortcuts`] so rebinding a key changes the help too; only the
//! lines of the plugins in the app are shown.

use bevy::prelude::*;
use bevy_egui::{EguiContexts, egui};

use super::pose::PoseShortcuts;
use crate::rig::PoseEditor;
use crate::roam::RoamSettings;
use crate::walk::WalkSettings;

/// Registers the help overlay and its key.
pub fn add_section(app: &mut App) {
    app.init_resource::<HelpSettings>()
        .add_systems(
            Update,
            toggle_help
                .run_if(crate::walk::keyboard_free)
                .in_set(super::PanelSystems::Keys),
        )
        .add_systems(
            bevy_egui::EguiPrimaryContextPass,
            show_help
                .in_set(super::PanelSystems::Draw)
                .after(super::show_panel),
        );
}

/// Whether the help is shown, and the key that toggles it.
#[derive(Resource, Debug, Clone, Reflect)]
#[reflect(Resource, Default, Debug, Clone)]
pub struct HelpSettings {
    /// Show the help.
    pub visible: bool,
    /// Toggles the help (and the panel's window).
    pub toggle: KeyCode,
}

impl Default for HelpSettings {
    fn default() -> Self {
        Self {
            visible: true,
            toggle: KeyCode::F1,
        }
    }
}

/// The help's lines: (gesture, what it does), for the plugins present: walking keys from
/// `walk` (`WalkPlugin`), click-to-roam when `roam` (`RoamPlugin`), and reposing with its
/// shortcuts from `pose` (`RigPlugin`).
///
/// ```
/// use bevy_walkthrough::panel::{PoseShortcuts, help_lines};
/// use bevy_walkthrough::walk::WalkSettings;
/// let lines = help_lines(Some(&WalkSettings::default()), true, Some(&PoseShortcuts::default()));
/// assert_eq!(lines[0].0, "W A S D");
/// assert!(lines.iter().any(|(keys, _)| keys == "Space"));
/// // Without WalkPlugin and RoamPlugin only the pose lines and F1 remain.
/// let lines = help_lines(None, false, Some(&PoseShortcuts::default()));
/// assert_eq!(lines[0].0, "Left drag a bone");
/// assert_eq!(lines.last().unwrap().0, "F1");
/// ```
pub fn help_lines(
    walk: Option<&WalkSettings>,
    roam: bool,
    pose: Option<&PoseShortcuts>,
) -> Vec<(String, &'static str)> {
    let mut lines = Vec::new();
    if let Some(settings) = walk {
        let keys = [
            settings.forward,
            settings.left,
            settings.back,
            settings.right,
        ]
        .map(key_name)
        .join(" ");
        lines.extend([
            (keys, "walk (first person) / pan (orbit)"),
            (key_name(settings.sprint), "hold to walk faster"),
            (
                format!("{:?} drag", settings.look_button),
                "look around / orbit",
            ),
            ("Wheel".into(), "zoom (orbit view)"),
            (key_name(settings.toggle_view), "first-person ↔ orbit view"),
        ]);
    }
    if roam {
        lines.push((
            "Left click ground".into(),
            "roam there along the planned path",
        ));
    }
    if let Some(keys) = pose {
        lines.extend([
            ("Left drag a bone".into(), "repose the character"),
            (key_name(keys.pause), "pause and edit / resume the clip"),
            (
                format!("Ctrl+{}", key_name(keys.undo)),
                "undo the last edit",
            ),
            (format!("Ctrl+{}", key_name(keys.redo)), "redo"),
        ]);
    }
    lines.push(("F1".into(), "hide / show this help and the panel"));
    lines
}

/// A key as printed on it: `KeyW` is "W", `ShiftLeft` stays "ShiftLeft".
fn key_name(key: KeyCode) -> String {
    let name = format!("{key:?}");
    name.strip_prefix("Key").unwrap_or(&name).to_owned()
}

/// Toggles the help and the panel window with the help key.
pub fn toggle_help(
    keys: Res<ButtonInput<KeyCode>>,
    mut help: ResMut<HelpSettings>,
    mut panel: ResMut<super::PanelSettings>,
) {
    if keys.just_pressed(help.toggle) {
        help.visible = !help.visible;
        panel.visible = help.visible;
    }
}

/// Draws the help in the bottom-right corner.
pub fn show_help(
    mut contexts: EguiContexts,
    help: Res<HelpSettings>,
    walk: Option<Res<WalkSettings>>,
    roam: Option<Res<RoamSettings>>,
    pose: Option<Res<PoseShortcuts>>,
    editor: Option<Res<PoseEditor>>,
) -> Result {
    if !help.visible {
        return Ok(());
    }
    let ctx = contexts.ctx_mut()?;
    egui::Area::new(egui::Id::new("walkthrough_help"))
        .anchor(egui::Align2::RIGHT_BOTTOM, egui::vec2(-12.0, -12.0))
        .show(ctx, |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                egui::Grid::new("help_grid").show(ui, |ui| {
                    let pose = pose.as_deref().filter(|_| editor.is_some());
                    for (keys, what) in help_lines(walk.as_deref(), roam.is_some(), pose) {
                        ui.strong(keys);
                        ui.label(what);
                        ui.end_row();
                    }
                });
            });
        });
    Ok(())
}
