//! The walkthrough's egui panel: one window, one collapsible section per concern.
//!
//! A section is a system taking the section's `egui::Ui` as input
//! (`InMut<egui::Ui>`) plus any system parameters; concerns register theirs with
//! [`PanelAppExt::add_panel_section`] and the panel runs them in order inside its window, in
//! bevy_egui's [`EguiPrimaryContextPass`](bevy_egui::EguiPrimaryContextPass). Sections read state and send messages (the rig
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
//! | City | [`city`] | the clicked building's attributes, class and heights |
//! | Motion | [`motion`] | library clips, play, blend |
//! | Pose | [`pose`] | selected joint, Euler fields, undo/redo, save key, write BVH, plausibility |
//! | Level of detail | [`lod`] | meshes with levels, progress, triangles drawn vs full detail |
//! | Roaming | [`roam`] | planner time, nodes expanded, cells vs waypoints, region overlay |
//! | Frame time | [`frame`] | mean and worst frame of the last second |
//!
//! [`help`] draws the keys of the walkthrough in a corner (F1 hides it and the window).

pub mod city;
pub mod film;
pub mod frame;
pub mod help;
pub mod lod;
pub mod motion;
pub mod pose;
pub mod roam;
pub mod scene;
pub mod tiles;

mod plugin;

pub use frame::FrameTimes;
pub use help::{HelpSettings, help_lines};
pub use plugin::{PanelPlugin, PanelSystems, show_panel};
pub use pose::PoseShortcuts;

use bevy::ecs::system::SystemId;
use bevy::prelude::*;
use bevy_egui::egui;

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

/// The registered sections. Not reflected: each holds a `SystemId` and a function pointer
/// (runtime state, not reflectable).
#[derive(Resource, Debug, Default, Clone)]
pub struct PanelSections(pub Vec<PanelSection>);

/// Settings of the panel window.
#[derive(Resource, Debug, Clone, Reflect)]
#[reflect(Resource, Default, Debug, Clone)]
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
