//! The walkthrough (paper III.A and IV): the procedural meadow of Fig. 5 with a textured
//! `.3ds` model, a rigged glTF fox roaming it and the prototype character playing motion
//! capture, every mesh with generated LODs, and you walking through it.
//!
//! ```text
//! cargo run --release --example walkthrough
//! cargo run --release --example walkthrough -- --screenshot shot.png [--frames N] [--seed S]
//! cargo run --release --example walkthrough -- --input-report DIR [--screenshot shot.png]
//! ```
//!
//! Keys are listed on screen (F1 hides them): WASD walk, right-drag looks, Tab swaps the
//! first-person and orbit views, a left click on the ground roams there along the planned
//! path (drawn), a left drag on a limb of the prototype reposes it.
//!
//! `--screenshot` waits until the scene is loaded, its LODs are built and `--frames` more
//! frames (default 60) have rendered, saves the window as PNG, checks that the picture is not
//! uniform (exit code 1 if it is) and exits. Under CI it runs in Xvfb with Mesa's lavapipe.
//! `--input-report DIR` prints what the real-input check of `.ci/run` needs once the scene is
//! ready (after the screenshot, which then no longer exits), see `support/input_report.rs`.

use bevy::prelude::*;
use bevy_walkthrough::prelude::*;

#[path = "support/input_report.rs"]
mod input_report;
#[path = "support/meadow.rs"]
mod meadow;
#[path = "support/shot.rs"]
mod shot;
use input_report::{InputReport, Reported};
use shot::ShotOptions;

fn main() {
    let options = ShotOptions::or_exit(60, "walkthrough");
    let window = options.window("bevy_walkthrough");
    let shooting = options.screenshot.is_some() || options.input_report.is_some();
    let report = options.input_report.clone().map(InputReport::new);
    let mut app = App::new();
    app.add_plugins((
        DefaultPlugins.set(WindowPlugin {
            primary_window: Some(window),
            ..default()
        }),
        WalkthroughPlugins,
        PanelPlugin,
    ))
    .add_plugins(meadow::plugin(options.seed))
    .insert_resource(options)
    .insert_resource(RoamDebugSettings {
        enabled: true,
        regions: false,
        ..default()
    })
    .add_systems(Startup, setup);
    if shooting {
        app.add_systems(Update, take_screenshot);
    }
    if let Some(report) = report {
        app.insert_resource(report)
            .add_plugins(input_report::plugin)
            .add_observer(report_prototype);
    }
    app.run();
}

fn setup(mut commands: Commands) {
    commands.spawn((
        Name::new("Viewer"),
        Camera3d::default(),
        Transform::from_xyz(-3.0, 3.0, 15.0).looking_at(Vec3::new(2.0, 0.5, 0.0), Vec3::Y),
        WalkCamera::default(),
        Roam::idle().with_ground_offset(1.7).with_speed(3.0),
        ClickToRoam,
        ProceduralSky::default(),
        ProceduralSky::haze(),
    ));
}

/// The input report follows the prototype.
fn report_prototype(add: On<Add, PrototypeCharacter>, mut commands: Commands) {
    commands.entity(add.entity).insert(Reported);
}

/// `--screenshot`: once everything is loaded and has LODs, `--frames` frames later, saves
/// the window and exits (with an error if the picture is uniform); with `--input-report`
/// the report is told the scene is ready instead of exiting.
#[allow(clippy::too_many_arguments)]
fn take_screenshot(
    mut commands: Commands,
    options: Res<ShotOptions>,
    stats: Res<LodStats>,
    rigs: Query<(), With<Rig>>,
    ready_scenes: Query<(), With<Placed>>,
    report: Option<ResMut<InputReport>>,
    mut frames_ready: Local<u32>,
) {
    let loaded = rigs.iter().count() >= 2 && ready_scenes.iter().count() >= 3;
    if !loaded || stats.pending > 0 || stats.generated == 0 {
        return;
    }
    *frames_ready += 1;
    if *frames_ready != options.frames {
        return;
    }
    if let Some(path) = options.screenshot.clone() {
        shot::save_and_exit(&mut commands, path, report.is_none());
    }
    if let Some(mut report) = report {
        report.ready = true;
    }
}
