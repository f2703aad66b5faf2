//! The city section (paper III.B): the attributes of the building last clicked, and what the
//! rule file made of it (class, base and eave heights, where the height came from).

use bevy::prelude::*;
use bevy_egui::egui;

use super::PanelAppExt;
use crate::gis::{BuildingInfo, SelectedBuilding};

/// Registers the city section (shown while `GisPlugin` is added).
pub fn add_section(app: &mut App) {
    app.add_panel_section_for::<SelectedBuilding, _>("City", 15, city_section);
}

/// Draws the city section.
pub fn city_section(
    mut ui: InMut<egui::Ui>,
    selected: Res<SelectedBuilding>,
    buildings: Query<&BuildingInfo>,
) {
    let Some(info) = selected.0.and_then(|e| buildings.get(e).ok()) else {
        ui.label("click a building to see its attributes");
        return;
    };
    ui.label(format!(
        "record {} · class {} · {:.1}–{:.1} m ({})",
        info.record, info.class, info.heights.x, info.heights.y, info.height_source
    ));
    egui::Grid::new("building attributes")
        .striped(true)
        .show(&mut ui, |ui| {
            for (name, value) in &info.attributes {
                ui.label(name);
                ui.label(value.to_string());
                ui.end_row();
            }
        });
}
