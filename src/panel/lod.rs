//! The LOD section (paper III.F): how many meshes have generated levels, how many are still
//! being simplified, and triangles drawn now against full detail.

use bevy::prelude::*;
use bevy_egui::egui;

use super::PanelAppExt;
use crate::lod::{LodGroup, LodStats};

/// Registers the LOD section (shown while `LodPlugin` is added).
pub fn add_section(app: &mut App) {
    app.add_panel_section_for::<LodStats, _>("Level of detail", 30, lod_section);
}

/// Draws the LOD section.
pub fn lod_section(mut ui: InMut<egui::Ui>, stats: Res<LodStats>, groups: Query<&LodGroup>) {
    let total = stats.pending + stats.generated + stats.failed;
    ui.label(format!(
        "meshes with LODs {} of {total} ({} being simplified, {} failed)",
        stats.generated, stats.pending, stats.failed
    ));
    if total > 0 {
        let done = (stats.generated + stats.failed) as f32 / total as f32;
        ui.add(egui::ProgressBar::new(done).show_percentage());
    }
    let saved = if stats.full_triangles > 0 {
        100.0 * (1.0 - stats.drawn_triangles as f32 / stats.full_triangles as f32)
    } else {
        0.0
    };
    ui.label(format!(
        "triangles drawn {} of {} at full detail ({saved:.0}% saved)",
        stats.drawn_triangles, stats.full_triangles
    ));
    let levels = groups.iter().map(|g| g.levels.len()).max().unwrap_or(0);
    if levels > 0 {
        ui.label(format!("up to {levels} levels per mesh"));
    }
}
