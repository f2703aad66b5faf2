//! Headless Bevy apps for tests: assets from a directory, no window, no renderer.

use std::path::Path;
use std::time::Duration;

use bevy::animation::AnimationPlugin;
use bevy::asset::AssetPlugin;
use bevy::image::ImagePlugin;
use bevy::mesh::MeshPlugin;
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy::world_serialization::WorldSerializationPlugin;

/// An app with assets read from `dir`, the scene machinery and `ScenePlugin`, but no renderer.
pub fn headless(dir: &Path) -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        TransformPlugin,
        AssetPlugin {
            file_path: dir.to_string_lossy().into_owned(),
            ..default()
        },
        ImagePlugin::default(),
        MeshPlugin,
        AnimationPlugin,
        WorldSerializationPlugin,
        bevy_walkthrough::scene::ScenePlugin,
    ))
    .init_asset::<StandardMaterial>()
    .register_type::<MeshMaterial3d<StandardMaterial>>()
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f32(
        1.0 / 60.0,
    )));
    app.finish();
    app.cleanup();
    app
}

/// Updates until `done` holds, panicking after `max` frames.
pub fn run_until(app: &mut App, max: usize, mut done: impl FnMut(&mut World) -> bool) {
    for _ in 0..max {
        app.update();
        if done(app.world_mut()) {
            return;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    panic!("condition not reached in {max} frames");
}

/// A fresh directory under the target dir for one test.
pub fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create test dir");
    dir
}

/// Triggers the pointer events of a primary-button drag on `target` seen from `camera`, as
/// Bevy's picking would (a window-less 800 × 600 target).
pub fn drag(app: &mut App, target: Entity, camera: Entity, deltas: &[Vec2]) {
    use bevy::camera::NormalizedRenderTarget;
    use bevy::picking::backend::HitData;
    use bevy::picking::events::{Drag, DragEnd, DragStart, Pointer};
    use bevy::picking::pointer::{Location, PointerButton, PointerId};
    let location = Location {
        target: NormalizedRenderTarget::None {
            width: 800,
            height: 600,
        },
        position: Vec2::new(400.0, 300.0),
    };
    let hit = HitData::new(camera, 1.0, None, None);
    let world = app.world_mut();
    let start = DragStart {
        button: PointerButton::Primary,
        hit,
    };
    world.trigger(Pointer::new(
        PointerId::Mouse,
        location.clone(),
        start,
        target,
    ));
    let mut distance = Vec2::ZERO;
    for &delta in deltas {
        distance += delta;
        let drag = Drag {
            button: PointerButton::Primary,
            distance,
            delta,
        };
        world.trigger(Pointer::new(
            PointerId::Mouse,
            location.clone(),
            drag,
            target,
        ));
        world.flush();
    }
    let end = DragEnd {
        button: PointerButton::Primary,
        distance,
    };
    world.trigger(Pointer::new(PointerId::Mouse, location, end, target));
    world.flush();
}
