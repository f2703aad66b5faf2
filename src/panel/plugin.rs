//! The Bevy adapter of `panel`: [`PanelPlugin`], its [`PanelSystems`] and the window.

use bevy::prelude::*;
use bevy_egui::{EguiContext, EguiPlugin, EguiPrimaryContextPass, PrimaryEguiContext, egui};

use super::{
    PanelSections, PanelSettings, city, film, frame, help, lod, motion, pose, roam, scene, tiles,
};

/// System sets of [`PanelPlugin`].
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PanelSystems {
    /// The panel's keys (help, pose shortcuts), in [`Update`] before
    /// [`RigSystems::Prepare`](crate::rig::RigSystems::Prepare) reads the commands they send.
    Keys,
    /// The window, its sections and the help, in bevy_egui's [`EguiPrimaryContextPass`].
    Draw,
    /// Frame-time bookkeeping, in [`Last`].
    Measure,
}

/// The panel: bevy_egui (added if missing), the window, and each concern's sections (see the
/// module table).
#[derive(Debug, Default, Clone, Copy)]
pub struct PanelPlugin;

impl Plugin for PanelPlugin {
    fn build(&self, app: &mut App) {
        if !app.is_plugin_added::<EguiPlugin>() {
            app.add_plugins(EguiPlugin::default());
        }
        app.init_resource::<PanelSections>()
            .init_resource::<PanelSettings>()
            .register_type::<PanelSettings>()
            .register_type::<frame::FrameTimes>()
            .register_type::<help::HelpSettings>()
            .register_type::<motion::MotionPanelState>()
            .register_type::<pose::PosePanelState>()
            .register_type::<pose::PoseShortcuts>()
            .configure_sets(
                Update,
                PanelSystems::Keys.before(crate::rig::RigSystems::Prepare),
            )
            .add_systems(
                EguiPrimaryContextPass,
                show_panel.in_set(PanelSystems::Draw),
            );
        // Each concern's module registers its own sections and their state.
        scene::add_section(app);
        city::add_section(app);
        motion::add_section(app);
        pose::add_section(app);
        lod::add_section(app);
        tiles::add_section(app);
        roam::add_section(app);
        film::add_section(app);
        frame::add_section(app);
        help::add_section(app);
    }
}

/// Draws the window and runs every section inside it.
pub fn show_panel(world: &mut World) {
    let ctx = {
        let mut query = world.query_filtered::<&mut EguiContext, With<PrimaryEguiContext>>();
        let Ok(mut context) = query.single_mut(world) else {
            return;
        };
        context.get_mut().clone()
    };
    let settings = world.resource::<PanelSettings>().clone();
    if !settings.visible {
        return;
    }
    let sections = world.resource::<PanelSections>().0.clone();
    egui::Window::new(settings.title)
        .default_pos(egui::pos2(settings.position.x, settings.position.y))
        .default_width(settings.width)
        .vscroll(true)
        .show(&ctx, |ui| {
            for section in &sections {
                if !(section.shown)(world) {
                    continue;
                }
                egui::CollapsingHeader::new(&section.title)
                    .default_open(section.default_open)
                    .show(ui, |ui| {
                        if let Err(e) = world.run_system_with(section.system, ui) {
                            ui.label(format!("section failed: {e}"));
                        }
                    });
            }
        });
}
