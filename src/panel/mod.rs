//! The walkthrough's egui panel: one window, one collapsible section per concern.
//!
//! A section is a system taking the section's `egui::Ui` as input
//! (`InMut<egui::Ui>`) plus any system parameters; concerns register theirs with
//! [`PanelAppExt::add_panel_section`] and the panel runs them in order inside its window, in
//! bevy_egui's [`EguiPrimaryContextPass`]. Sections read state and send messages (the rig
//! sections send [`PoseCommand`](crate::rig::PoseCommand) and
//! [`PlayMotion`](crate::rig::PlayMotion)) rather than mutating other concerns directly.
//!
//! Input: the panel takes the pointer only where egui wants it. bevy_egui's picking backend
//! reports the panel as a hit above every camera (`EguiPickingOrder`), so bone proxies and
//! other pickables under the panel get no events; cameras and shortcuts should ask
//! [`InputOwner`](crate::walk::InputOwner) (or use the run conditions
//! [`pointer_free`](crate::walk::pointer_free) / [`keyboard_free`](crate::walk::keyboard_free)).
//!
//! Built only with the `panel` feature (on by default), which brings in bevy_egui.
//!
//! | section | module | shows |
//! |---|---|---|
//! | Scene | [`scene`] | outline of the named scene roots and their meshes |
//! | Motion | [`motion`] | library clips, play, blend |
//! | Pose | [`pose`] | selected joint, Euler fields, undo/redo, save key, write BVH, plausibility |
//! | Level of detail | [`lod`] | meshes with levels, progress, triangles drawn vs full detail |
//! | Roaming | [`roam`] | planner time, nodes expanded, cells vs waypoints, region overlay |
//! | Frame time | [`frame`] | mean and worst frame of the last second |
//!
//! [`help`] draws the keys of the walkthrough in a corner (F1 hides it and the window).

pub mod frame;
pub mod help;
pub mod lod;
pub mod motion;
pub mod pose;
pub mod roam;
pub mod scene;

pub use frame::FrameTimes;
pub use help::{HelpSettings, help_lines};
pub use pose::PoseShortcuts;

use bevy::ecs::system::SystemId;
use bevy::prelude::*;
use bevy_egui::{EguiContext, EguiPlugin, EguiPrimaryContextPass, PrimaryEguiContext, egui};

/// One registered section.
#[derive(Debug, Clone)]
pub struct PanelSection {
    /// Header text.
    pub title: String,
    /// Sections are shown by increasing order.
    pub order: i32,
    /// Open on first show.
    pub default_open: bool,
    /// The system drawing the section.
    pub system: SystemId<InMut<'static, egui::Ui>>,
    /// Whether the section is shown in this world (sections of a concern whose plugin is
    /// not added hide themselves).
    pub shown: fn(&World) -> bool,
}

/// The registered sections.
#[derive(Resource, Debug, Default, Clone)]
pub struct PanelSections(pub Vec<PanelSection>);

/// Settings of the panel window.
#[derive(Resource, Debug, Clone)]
pub struct PanelSettings {
    /// Window title.
    pub title: String,
    /// Show the window.
    pub visible: bool,
    /// Where the window first appears (logical pixels from the top left).
    pub position: Vec2,
    /// Its initial width.
    pub width: f32,
}

impl Default for PanelSettings {
    fn default() -> Self {
        Self {
            title: "Walkthrough".into(),
            visible: true,
            position: Vec2::new(12.0, 12.0),
            width: 300.0,
        }
    }
}

/// Adding panel sections to an app.
pub trait PanelAppExt {
    /// Registers `system` as the panel section `title` (shown by increasing `order`).
    fn add_panel_section<M>(
        &mut self,
        title: impl Into<String>,
        order: i32,
        system: impl IntoSystem<InMut<'static, egui::Ui>, (), M> + 'static,
    ) -> &mut Self {
        self.add_panel_section_if(title, order, system, |_| true)
    }

    /// [`add_panel_section`](Self::add_panel_section) for a section shown only while
    /// resource `R` exists (the resource of the plugin the section reports on).
    fn add_panel_section_for<R: Resource, M>(
        &mut self,
        title: impl Into<String>,
        order: i32,
        system: impl IntoSystem<InMut<'static, egui::Ui>, (), M> + 'static,
    ) -> &mut Self {
        self.add_panel_section_if(title, order, system, World::contains_resource::<R>)
    }

    /// Registers a section shown while `shown` holds.
    fn add_panel_section_if<M>(
        &mut self,
        title: impl Into<String>,
        order: i32,
        system: impl IntoSystem<InMut<'static, egui::Ui>, (), M> + 'static,
        shown: fn(&World) -> bool,
    ) -> &mut Self;
}

impl PanelAppExt for App {
    fn add_panel_section_if<M>(
        &mut self,
        title: impl Into<String>,
        order: i32,
        system: impl IntoSystem<InMut<'static, egui::Ui>, (), M> + 'static,
        shown: fn(&World) -> bool,
    ) -> &mut Self {
        let id = self.world_mut().register_system(system);
        let mut sections = self
            .world_mut()
            .get_resource_or_insert_with(PanelSections::default);
        sections.0.push(PanelSection {
            title: title.into(),
            order,
            default_open: true,
            system: id,
            shown,
        });
        sections.0.sort_by_key(|s| s.order);
        self
    }
}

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
        motion::add_section(app);
        pose::add_section(app);
        lod::add_section(app);
        roam::add_section(app);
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
