//! The film section (paper Fig. 1, film output): each [`MovieRecorder`]'s phase and a
//! progress bar of the frames written, shown while one exists.

use bevy::prelude::*;
use bevy_egui::egui;

use super::PanelAppExt;
use crate::film::{MoviePhase, MovieRecorder};

/// Registers the film section.
pub fn add_section(app: &mut App) {
    app.add_panel_section_if("Film", 85, film_section, |world| {
        world
            .try_query::<&MovieRecorder>()
            .is_some_and(|mut q| q.iter(world).next().is_some())
    });
}

/// Draws the film section.
pub fn film_section(mut ui: InMut<egui::Ui>, recorders: Query<(&MovieRecorder, Option<&Name>)>) {
    for (recorder, name) in &recorders {
        let p = &recorder.progress;
        let phase = match p.phase {
            MoviePhase::Settling => "waiting for the scene to settle",
            MoviePhase::Recording => "recording",
            MoviePhase::Writing => "writing the last frames",
            MoviePhase::Done => "done",
            MoviePhase::Failed => "stopped (see the log; frames written are kept)",
        };
        ui.label(format!(
            "{} → {}: {phase}",
            name.map_or("camera", |n| n.as_str()),
            recorder.dir.display()
        ));
        let done = p.written as f32 / p.total.max(1) as f32;
        ui.add(egui::ProgressBar::new(done).text(format!(
            "{}/{} frames, {:.2} s/frame",
            p.written, p.total, p.seconds_per_frame
        )));
    }
}
