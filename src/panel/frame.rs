//! The frame-time section: how long frames take, averaged over the last second, and the
//! slowest of them (paper IV judges the walkthrough by its fluency).

use std::collections::VecDeque;

use bevy::prelude::*;
use bevy_egui::egui;

use super::PanelAppExt;

/// Registers the frame-time section and its recorder.
pub fn add_section(app: &mut App) {
    app.init_resource::<FrameTimes>()
        .add_systems(Last, record_frame_time.in_set(super::PanelSystems::Measure))
        .add_panel_section("Frame time", 90, frame_section);
}

/// Frame durations of the last second.
#[derive(Resource, Debug, Default, Clone, Reflect)]
#[reflect(Resource, Default, Debug, Clone)]
pub struct FrameTimes {
    recent: VecDeque<f32>,
}

impl FrameTimes {
    /// Records a frame of `seconds`, keeping one second of them.
    pub fn record(&mut self, seconds: f32) {
        self.recent.push_back(seconds);
        let mut total: f32 = self.recent.iter().sum();
        while total > 1.0 && self.recent.len() > 1 {
            total -= self.recent.pop_front().unwrap_or(0.0);
        }
    }

    /// Mean and longest frame of the last second, in milliseconds.
    ///
    /// ```
    /// use bevy_walkthrough::panel::FrameTimes;
    /// let mut times = FrameTimes::default();
    /// for s in [0.010, 0.020, 0.030] { times.record(s); }
    /// let (mean, worst) = times.summary();
    /// assert!((mean - 20.0).abs() < 1e-3 && (worst - 30.0).abs() < 1e-3);
    /// ```
    pub fn summary(&self) -> (f32, f32) {
        if self.recent.is_empty() {
            return (0.0, 0.0);
        }
        let n = self.recent.len() as f32;
        let mean = self.recent.iter().sum::<f32>() / n;
        let worst = self.recent.iter().copied().fold(0.0, f32::max);
        (mean * 1e3, worst * 1e3)
    }
}

/// Records this frame's duration.
pub fn record_frame_time(time: Res<Time<Real>>, mut times: ResMut<FrameTimes>) {
    times.record(time.delta_secs());
}

/// Draws the frame-time section.
pub fn frame_section(mut ui: InMut<egui::Ui>, times: Res<FrameTimes>) {
    let (mean, worst) = times.summary();
    let fps = if mean > 0.0 { 1000.0 / mean } else { 0.0 };
    ui.label(format!(
        "{mean:.1} ms mean ({fps:.0} fps), {worst:.1} ms worst, last second"
    ));
}
