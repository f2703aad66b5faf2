//! Walks through a streamed 3D Tiles tileset (paper III.B: the city converted to 3D Tiles,
//! here streamed back into Bevy with Cesium's tile selection): `TilesPlugin` with the
//! walkthrough camera orbiting the tileset (scroll zooms, right-drag turns, Tab walks). The
//! panel's 3D Tiles section shows tiles loaded, drawn and in flight.
//!
//! ```text
//! cargo run --release --example tiles -- [DIR]
//! cargo run --example tiles -- DIR --screenshot tiles.png [--frames N]
//! ```
//!
//! DIR holds a `tileset.json` (1.0 or 1.1: ours from `export_tiles`, or any other). Without
//! it, `assets/tiles/rock/` is streamed: the shipped rock (`assets/models/fels.3ds`) as
//! `export_tiles` writes it, placed at 11.97° E, 57.7° N.

use bevy::asset::io::AssetSourceBuilder;
use bevy::prelude::*;
use bevy_walkthrough::prelude::*;
use bevy_walkthrough::tiles::{TilesFrame, TilesetStream};
use bevy_walkthrough::walk::steer::{Look, Orbit};

#[path = "support/shot.rs"]
mod shot;
use shot::ShotOptions;

/// The tileset's asset path: DIR as the `tiles://` source, or the shipped rock.
fn tileset_path(app: &mut App, options: &ShotOptions) -> String {
    let Some(dir) = &options.input else {
        return "tiles/rock/tileset.json".into();
    };
    // Bevy resolves relative source paths against the executable; this one is the user's.
    let dir = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.clone());
    app.register_asset_source(
        "tiles",
        AssetSourceBuilder::platform_default(&dir.to_string_lossy(), None),
    );
    "tiles://tileset.json".into()
}

fn main() {
    let options = ShotOptions::or_exit(240, "tiles");
    let window = options.window("bevy_walkthrough: streamed 3D Tiles");
    let mut app = App::new();
    let path = tileset_path(&mut app, &options);
    app.add_plugins((
        DefaultPlugins.set(WindowPlugin {
            primary_window: Some(window),
            ..default()
        }),
        WalkthroughPlugins,
        PanelPlugin,
    ))
    .insert_resource(WalkSettings {
        orbit_distance: (0.5, 50_000.0),
        ..default()
    })
    .insert_resource(options.clone())
    .add_systems(Startup, move |mut commands: Commands| {
        commands.spawn(Tileset::new(path.clone()));
    })
    .add_systems(Startup, setup)
    .add_systems(Update, (frame_the_tileset, report_failures));
    if options.screenshot.is_some() {
        app.add_systems(Update, take_screenshot);
    }
    app.run();
}

fn setup(mut commands: Commands) {
    commands.spawn((
        Camera3d::default(),
        Projection::Perspective(PerspectiveProjection {
            far: 100_000.0,
            ..default()
        }),
        WalkCamera {
            view: View::Orbit,
            ..default()
        },
        ProceduralSky::default(),
    ));
    commands.spawn((
        DirectionalLight {
            illuminance: 9000.0,
            ..default()
        },
        Transform::from_xyz(300.0, 800.0, 500.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
}

/// Once the root tileset is read, orbits its root volume from two and a half radii.
fn frame_the_tileset(
    streams: Query<&TilesetStream>,
    frame: Option<Res<TilesFrame>>,
    mut cameras: Query<&mut WalkCamera>,
    mut done: Local<bool>,
) {
    let (Some(frame), false) = (frame, *done) else {
        return;
    };
    let Some(stream) = streams.iter().find_map(|s| s.stream()) else {
        return;
    };
    let sphere = stream.tree.tiles[0].volume.bounding_sphere();
    let focus = frame.frame.to_render(sphere.center).as_vec3();
    for mut camera in &mut cameras {
        camera.orbit = Orbit {
            focus,
            look: Look {
                yaw: 0.6,
                pitch: -0.5,
            },
            distance: (sphere.radius * 2.5) as f32,
        };
    }
    info!(
        "tileset: root radius {:.1} m; {} tiles known",
        sphere.radius,
        stream.tree.tiles.len()
    );
    *done = true;
}

fn report_failures(mut failed: MessageReader<TileFailed>) {
    for f in failed.read() {
        warn!("{} {}: {}", f.path, f.tile, f.error);
    }
}

/// `--screenshot`: once tiles are drawn and nothing is in flight, `--frames` frames later,
/// saves the window and exits.
fn take_screenshot(
    mut commands: Commands,
    options: Res<ShotOptions>,
    stats: Res<TilesStats>,
    mut frames: Local<u32>,
) {
    if stats.visible == 0 || stats.in_flight > 0 {
        return;
    }
    *frames += 1;
    if *frames == options.frames
        && let Some(path) = options.screenshot.clone()
    {
        info!("tiles: {stats:?}");
        shot::save_and_exit(&mut commands, path, true);
    }
}
