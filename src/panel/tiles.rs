//! The 3D Tiles section (paper III.B, the city streamed back from its tileset): tiles known,
//! loaded, drawn and evaluated this frame, bytes held, requests in flight and failures.

use bevy::prelude::*;
use bevy_egui::egui;

use super::PanelAppExt;
use crate::tiles::TilesStats;

/// Registers the section (shown while `TilesPlugin` is added).
pub fn add_section(app: &mut App) {
    app.add_panel_section_for::<TilesStats, _>("3D Tiles", 35, tiles_section);
}

/// Draws the section.
pub fn tiles_section(mut ui: InMut<egui::Ui>, stats: Res<TilesStats>) {
    let s = *stats;
    ui.label(format!(
        "{} tilesets · {} tiles · {} loaded · {} drawn · {} visited",
        s.tilesets, s.tiles, s.loaded, s.visible, s.visited
    ));
    ui.label(format!(
        "{:.1} MiB held · {} in flight · {} failed",
        s.bytes as f64 / (1 << 20) as f64,
        s.in_flight,
        s.failed
    ));
}
