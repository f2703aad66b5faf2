//! The procedural landscape of the paper's Fig. 5 (III.C): terrain, a pond whose water
//! reflects the sky and shows its bed, trees, flowers, grass, a vase and pillars, all lathes
//! and heightfields with generated textures, spawned by one `Landscape` entity.
//!
//! ```text
//! cargo run --release --example landscape                                  # window, orbiting camera
//! cargo run --example landscape -- --screenshot docs/landscape.png [--frames N] [--seed S]
//! ```
//!
//! With `--screenshot FILE.png` the window is 960 × 540; after `N` frames (default 120: on
//! lavapipe fewer frames can still be black while pipelines compile) the primary window is
//! captured and saved, and the app exits (status 1 if the file could not be written or the
//! picture is uniform). On a machine without a GPU it runs on Mesa's lavapipe under a virtual
//! X server:
//! `xvfb-run -a -s "-screen 0 1280x720x24" cargo run --example landscape -- --screenshot x.png`.

use bevy::prelude::*;
use bevy_walkthrough::prelude::*;
use bevy_walkthrough::texturing::textures::sun_direction;

#[path = "support/shot.rs"]
mod shot;
use shot::ShotOptions;

/// Where the camera looks: across the pond towards the far hills.
const TARGET: Vec3 = Vec3::new(3.0, -0.2, -2.5);

fn main() {
    let options = ShotOptions::or_exit(120, "landscape");
    let shooting = options.screenshot.is_some();
    let window = options.window("bevy_walkthrough: procedural landscape (paper Fig. 5)");
    let mut app = App::new();
    app.add_plugins((
        DefaultPlugins.set(WindowPlugin {
            primary_window: Some(window),
            ..default()
        }),
        WalkthroughPlugins,
    ))
    .insert_resource(options)
    .add_systems(Startup, setup);
    if shooting {
        app.add_systems(Update, take_screenshot);
    } else {
        app.add_systems(Update, orbit);
    }
    app.run();
}

fn setup(mut commands: Commands, options: Res<ShotOptions>) {
    commands.spawn(Landscape {
        seed: options.seed,
        ..default()
    });
    commands.spawn((
        Camera3d::default(),
        ProceduralSky::default(),
        ProceduralSky::haze(),
        camera_at(0.0),
    ));
    info!("sun from {}", sun_direction());
}

/// The camera on a circle around the pond, `angle` radians from the default view.
fn camera_at(angle: f32) -> Transform {
    let offset = Quat::from_rotation_y(angle) * Vec3::new(-13.0, 2.6, 10.5);
    Transform::from_translation(TARGET + offset).looking_at(TARGET, Vec3::Y)
}

fn orbit(time: Res<Time>, mut cameras: Query<&mut Transform, With<Camera3d>>) {
    for mut t in &mut cameras {
        *t = camera_at(0.4 * (time.elapsed_secs() * 0.1).sin());
    }
}

/// Captures the window after the requested number of frames, then exits.
fn take_screenshot(mut commands: Commands, options: Res<ShotOptions>, mut frame: Local<u32>) {
    *frame += 1;
    if *frame == options.frames
        && let Some(path) = options.screenshot.clone()
    {
        shot::save_and_exit(&mut commands, path, true);
    }
}
