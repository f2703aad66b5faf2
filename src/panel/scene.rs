//! The scene outline section (paper III.B: the scene is a hierarchy of placed models): every
//! named top-level entity and its named descendants, with how many meshes each subtree draws.

use bevy::prelude::*;
use bevy_egui::egui;

use super::PanelAppExt;

/// Registers the scene outline section.
pub fn add_section(app: &mut App) {
    app.add_panel_section("Scene", 10, scene_section);
}

/// Children listed per node before the rest is summarised.
const MAX_CHILDREN: usize = 40;

/// Draws the scene outline section.
pub fn scene_section(
    mut ui: InMut<egui::Ui>,
    roots: Query<Entity, (Without<ChildOf>, With<Children>)>,
    names: Query<&'static Name>,
    children: Query<&'static Children>,
    meshes: Query<(), With<Mesh3d>>,
) {
    let outline = Outline {
        names: &names,
        children: &children,
        meshes: &meshes,
    };
    let mut shown = 0;
    for root in &roots {
        if names.contains(root) {
            outline.show(&mut ui, root);
            shown += 1;
        }
    }
    if shown == 0 {
        ui.label("no named scene roots yet");
    }
}

/// What the outline reads.
struct Outline<'a, 'w, 's> {
    names: &'a Query<'w, 's, &'static Name>,
    children: &'a Query<'w, 's, &'static Children>,
    meshes: &'a Query<'w, 's, (), With<Mesh3d>>,
}

impl Outline<'_, '_, '_> {
    /// Meshes in the subtree of `entity`.
    fn mesh_count(&self, entity: Entity) -> usize {
        let own = usize::from(self.meshes.contains(entity));
        own + self
            .children
            .get(entity)
            .map(|c| c.iter().map(|child| self.mesh_count(child)).sum())
            .unwrap_or(0)
    }

    /// The named children of `entity`, or its unnamed ones' named children, flattened.
    fn named_children(&self, entity: Entity, out: &mut Vec<Entity>) {
        for child in self.children.get(entity).into_iter().flat_map(|c| c.iter()) {
            if self.names.contains(child) {
                out.push(child);
            } else {
                self.named_children(child, out);
            }
        }
    }

    fn show(&self, ui: &mut egui::Ui, entity: Entity) {
        let name = self.names.get(entity).map(Name::as_str).unwrap_or("?");
        let title = format!("{name} ({} meshes)", self.mesh_count(entity));
        let mut kids = Vec::new();
        self.named_children(entity, &mut kids);
        if kids.is_empty() {
            ui.label(title);
            return;
        }
        egui::CollapsingHeader::new(title)
            .id_salt(entity)
            .default_open(false)
            .show(ui, |ui| {
                for &kid in kids.iter().take(MAX_CHILDREN) {
                    self.show(ui, kid);
                }
                if kids.len() > MAX_CHILDREN {
                    ui.label(format!("… and {} more", kids.len() - MAX_CHILDREN));
                }
            });
    }
}
