//! The roaming section (paper III.G): what the hierarchical A* did for the last path — planner
//! time, nodes expanded, cells against waypoints after string pulling — the nav map's figures,
//! and the region overlay switch.

use bevy::prelude::*;
use bevy_egui::egui;

use super::PanelAppExt;
use crate::roam::{RoamDebugSettings, RoamStats};

/// Registers the roaming section (shown while `RoamPlugin` is added).
pub fn add_section(app: &mut App) {
    app.add_panel_section_for::<RoamStats, _>("Roaming", 40, roam_section);
}

/// Draws the roaming section.
pub fn roam_section(
    mut ui: InMut<egui::Ui>,
    stats: Res<RoamStats>,
    debug: Option<ResMut<RoamDebugSettings>>,
) {
    match &stats.last_plan {
        Some((entity, plan)) => {
            ui.label(format!(
                "last path ({entity}): {:.0} µs, {:?}",
                plan.micros, plan.mode
            ));
            ui.label(format!(
                "nodes expanded {}, cells {} → waypoints {}, length {:.1}",
                plan.expanded, plan.cells, plan.waypoints, plan.length
            ));
        }
        None => {
            ui.label("no path planned yet: click the ground");
        }
    }
    ui.label(format!(
        "plans {} ({} off-thread), not found {}, re-plans {}",
        stats.plans, stats.off_thread_plans, stats.not_found, stats.replans
    ));
    let map = &stats.map;
    ui.label(format!(
        "map {}×{} cells of {:.2}, blocked {}, regions {}, border nodes {}",
        map.width, map.height, map.cell_size, map.blocked, map.regions, map.nodes
    ));
    ui.label(format!(
        "builds {} ({:.1} ms), local rebuilds {} ({:.1} ms)",
        map.full_builds, map.last_build_ms, map.local_rebuilds, map.last_local_ms
    ));
    if let Some(error) = &map.error {
        ui.colored_label(egui::Color32::LIGHT_RED, error);
    }
    if let Some(mut debug) = debug {
        ui.checkbox(&mut debug.enabled, "region overlay");
        ui.add_enabled_ui(debug.enabled, |ui| {
            ui.checkbox(
                &mut debug.regions,
                "regions (green straight, blue split, orange A*)",
            );
            ui.checkbox(&mut debug.paths, "paths");
            ui.checkbox(&mut debug.blocked, "blocked cells");
        });
    }
}
