//! The walkthrough layer in headless apps: every plugin together on the shipped assets, the
//! camera roaming to a clicked point, walking blocked by obstacles, and the orbit view.

use std::path::Path;
use std::time::{Duration, Instant};

use bevy::app::Plugins;
use bevy::camera::NormalizedRenderTarget;
use bevy::input::ButtonState;
use bevy::picking::backend::HitData;
use bevy::picking::events::{Click, Pointer, Press};
use bevy::picking::pointer::{Location, PointerButton, PointerId};
use bevy::prelude::*;
use bevy_walkthrough::prelude::*;
use bevy_walkthrough::rig::RigPlugin;
use bevy_walkthrough::texturing::TexturingSettings;
use bevy_walkthrough::walk::steer::Look;

use crate::app::{
    drag_at, headless_camera, headless_with, key, on_screen, ray_casts_ignore_visibility,
};

/// A headless app with `plugins` and the click messages Bevy's picking would send.
fn app_with<M>(assets: &Path, plugins: impl Plugins<M>) -> App {
    let clicks = |app: &mut App| {
        app.add_message::<Pointer<Click>>();
    };
    headless_with(assets, (clicks, plugins))
}

/// The roam and walk plugins only, on a 20 × 20 floor with a wall along z at x = 0.
fn corridor_app() -> (App, Entity) {
    let mut app = app_with(Path::new("assets"), (RoamPlugin, WalkPlugin));
    let world = app.world_mut();
    let floor = world
        .resource_mut::<Assets<Mesh>>()
        .add(Plane3d::default().mesh().size(20.0, 20.0));
    let wall = world
        .resource_mut::<Assets<Mesh>>()
        .add(Cuboid::new(0.5, 2.0, 12.0));
    let ground = world
        .spawn((Mesh3d(floor), Transform::default(), RoamGround))
        .id();
    world.spawn((
        Mesh3d(wall),
        Transform::from_xyz(0.0, 1.0, 0.0),
        RoamObstacle,
    ));
    (app, ground)
}

/// A first-person camera at `at` (eye height 1.7) looking along `forward`.
fn spawn_camera(app: &mut App, at: Vec3, forward: Vec3) -> Entity {
    app.world_mut()
        .spawn((
            Camera3d::default(),
            Transform::from_translation(at).looking_to(forward, Vec3::Y),
            WalkCamera::default(),
            Roam::idle().with_ground_offset(1.7).with_speed(4.0),
            ClickToRoam,
        ))
        .id()
}

/// Updates until the nav map has been built once (off the main thread).
fn wait_for_map(app: &mut App) {
    let started = Instant::now();
    while app.world().resource::<RoamMap>().layers().is_empty() {
        assert!(started.elapsed() < Duration::from_secs(60), "no nav map");
        app.update();
        std::thread::sleep(Duration::from_millis(1));
    }
}

fn translation(app: &App, entity: Entity) -> Vec3 {
    app.world().get::<Transform>(entity).unwrap().translation
}

#[test]
fn a_click_on_the_ground_sends_the_walk_camera_there_and_it_looks_where_it_walks() {
    let (mut app, ground) = corridor_app();
    let camera = spawn_camera(&mut app, Vec3::new(-5.0, 1.7, 0.0), Vec3::X);
    wait_for_map(&mut app);
    let target = Vec3::new(5.0, 0.0, 2.0);
    let hit = HitData::new(camera, 1.0, Some(target), Some(Vec3::Y));
    let location = Location {
        target: NormalizedRenderTarget::None {
            width: 800,
            height: 600,
        },
        position: Vec2::new(400.0, 300.0),
    };
    let click = Click {
        button: PointerButton::Primary,
        hit: hit.clone(),
        duration: Duration::from_millis(80),
        count: 1,
    };
    // A press here and a release 40 px away is a drag, not a click: nobody roams.
    let press = Press {
        button: PointerButton::Primary,
        hit,
        count: 1,
    };
    let moved = Location {
        position: location.position + Vec2::new(40.0, 0.0),
        ..location.clone()
    };
    let world = app.world_mut();
    world.write_message(Pointer::new(
        PointerId::Mouse,
        location.clone(),
        press.clone(),
        ground,
    ));
    world.write_message(Pointer::new(PointerId::Mouse, moved, click.clone(), ground));
    app.update();
    assert_eq!(app.world().get::<Roam>(camera).unwrap().target, None);
    // Pressed and released in place: a click.
    let world = app.world_mut();
    world.write_message(Pointer::new(
        PointerId::Mouse,
        location.clone(),
        press,
        ground,
    ));
    world.write_message(Pointer::new(PointerId::Mouse, location, click, ground));
    app.update();
    assert_eq!(
        app.world().get::<Roam>(camera).unwrap().target,
        Some(target)
    );
    let started = Instant::now();
    let mut max_abs_z = 0.0f32;
    let mut turned_towards_travel = 0;
    let mut last = translation(&app, camera);
    while translation(&app, camera).distance(target + Vec3::Y * 1.7) > 1e-3 {
        assert!(started.elapsed() < Duration::from_secs(60), "never arrived");
        app.update();
        let t = *app.world().get::<Transform>(camera).unwrap();
        let step = t.translation - last;
        if step.length() > 1e-4 {
            let heading = Vec3::new(step.x, 0.0, step.z).normalize();
            turned_towards_travel += usize::from(t.forward().dot(heading) > 0.9);
        }
        max_abs_z = max_abs_z.max(t.translation.z.abs());
        last = t.translation;
    }
    // Around the end of the 12 m wall, at eye height, mostly looking the way it walks (the
    // head eases round, so the first frames of each turn lag).
    assert!(
        max_abs_z > 6.0,
        "went through the wall? max |z| {max_abs_z}"
    );
    assert!(turned_towards_travel > 100, "{turned_towards_travel}");
    assert_eq!(
        app.world().get::<WalkCamera>(camera).unwrap().view,
        View::FirstPerson
    );
}

/// Holds `code` for `frames` updates, then releases it.
fn hold(app: &mut App, code: KeyCode, frames: usize) {
    key(app, code, ButtonState::Pressed);
    for _ in 0..frames {
        app.update();
    }
    key(app, code, ButtonState::Released);
    app.update();
}

#[test]
fn walking_keys_stop_at_obstacles_and_slide_along_them() {
    let (mut app, _) = corridor_app();
    // Facing the wall at 45°: W walks into it, and slides along it in +z.
    let forward = Vec3::new(1.0, 0.0, 1.0).normalize();
    let camera = spawn_camera(&mut app, Vec3::new(-3.0, 1.7, -3.0), forward);
    wait_for_map(&mut app);
    hold(&mut app, KeyCode::KeyW, 180); // 3 s at 3 m/s: far past the wall, were it not there
    let end = translation(&app, camera);
    let map = app.world().resource::<RoamMap>();
    let layer = map.layer_for(0.3).unwrap();
    assert!(layer.is_free_at(end), "ended in a blocked cell at {end}");
    assert!(end.x < -0.25, "crossed the wall: {end}");
    assert!(end.z > 0.0, "did not slide along the wall: {end}");
    assert!((end.y - 1.7).abs() < 1e-3, "eye height: {end}");
}

#[test]
fn walking_keys_take_over_from_a_roam_and_tab_swaps_to_the_orbit_view() {
    let (mut app, _) = corridor_app();
    let camera = spawn_camera(&mut app, Vec3::new(-5.0, 1.7, 0.0), Vec3::NEG_Z);
    wait_for_map(&mut app);
    app.world_mut().get_mut::<Roam>(camera).unwrap().target = Some(Vec3::new(5.0, 0.0, 0.0));
    hold(&mut app, KeyCode::KeyS, 10);
    assert_eq!(app.world().get::<Roam>(camera).unwrap().target, None);
    let eye = translation(&app, camera);
    hold(&mut app, KeyCode::Tab, 1);
    let walk = app.world().get::<WalkCamera>(camera).unwrap().clone();
    assert_eq!(walk.view, View::Orbit);
    // The orbit starts where the head was, looking at a point ahead of it.
    assert!(walk.orbit.eye().distance(eye) < 1e-3);
    let before = walk.orbit.focus;
    hold(&mut app, KeyCode::KeyD, 30);
    let walk = app.world().get::<WalkCamera>(camera).unwrap().clone();
    assert!(walk.orbit.focus.distance(before) > 1.0, "D pans the focus");
    let t = app.world().get::<Transform>(camera).unwrap();
    assert!(t.translation.distance(walk.orbit.eye()) < 1e-3);
    hold(&mut app, KeyCode::Tab, 1);
    assert_eq!(
        app.world().get::<WalkCamera>(camera).unwrap().view,
        View::FirstPerson
    );
    let look = Look::from_rotation(app.world().get::<Transform>(camera).unwrap().rotation);
    assert!(look.pitch.abs() < 1e-4, "back to the level head: {look:?}");
}

#[test]
fn every_plugin_runs_the_walkthrough_scene_for_300_frames_and_a_drag_reposes_a_bone() {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let plugins = WalkthroughPlugins.set(RigPlugin {
        mesh_picking: false,
    });
    let mut app = app_with(&assets, plugins);
    app.insert_resource(TexturingSettings {
        texture_size: 32,
        sky_size: 16,
        ..default()
    });
    // As the example does: the terrain is ground, trunks, stones and water block.
    app.add_observer(mark_landscape);
    let world = app.world_mut();
    let server = world.resource::<AssetServer>().clone();
    world.spawn((
        Name::new("Meadow"),
        Landscape::default(),
        AutoLod::default(),
    ));
    let rock = world
        .spawn((
            WorldAssetRoot(server.load(ThreeDsAssetLabel::Scene(0).from_asset("models/fels.3ds"))),
            Placement::new(Fit::Height(2.0)).at(Vec3::new(5.0, 0.0, 5.0)),
            AutoLod::default(),
        ))
        .id();
    let performer = world
        .spawn((
            PrototypeCharacter::default(),
            Transform::from_xyz(1.5, 0.0, 8.0),
        ))
        .id();
    world
        .resource_mut::<MotionLibrary>()
        .load("jumps", server.load("mocap/cmu_01_01_jumps.bvh"));
    // Looking at the performer, as the example's viewer does.
    let camera = spawn_camera(
        &mut app,
        Vec3::new(-3.0, 3.0, 15.0),
        Vec3::new(4.5, -1.8, -7.0),
    );
    headless_camera(&mut app, camera);
    ray_casts_ignore_visibility(&mut app);
    for _ in 0..300 {
        app.update();
        std::thread::sleep(Duration::from_millis(1));
    }
    // Map builds run off the main thread and restart while LOD levels appear under marked
    // meshes: give them up to a minute of wall time more.
    let started = Instant::now();
    while app.world().resource::<RoamStats>().map.blocked == 0 {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no nav map with obstacles"
        );
        app.update();
        std::thread::sleep(Duration::from_millis(5));
    }
    let world = app.world();
    assert!(
        world.get::<Placed>(rock).is_some(),
        "the .3ds rock was placed"
    );
    assert!(
        world.get::<Rig>(performer).is_some(),
        "the prototype was rigged"
    );
    assert!(world.resource::<MotionLibrary>().get("jumps").is_some());
    let roam = world.resource::<RoamStats>();
    assert!(roam.map.error.is_none(), "{:?}", roam.map.error);
    assert!(
        roam.map.full_builds >= 1 && roam.map.blocked > 0,
        "{:?}",
        roam.map
    );
    let lod = world.resource::<LodStats>();
    assert_eq!(lod.failed, 0);
    assert!(lod.generated + lod.pending > 0, "{lod:?}");

    // A drag pressed on the left forearm (a mesh ray cast where the press is, through
    // everything else in the meadow) reposes that joint.
    let rig = world.get::<Rig>(performer).unwrap().clone();
    let elbow = rig.skeleton.find("LeftForeArm").expect("prototype forearm");
    let hand = rig.skeleton.find("LeftHand").expect("prototype hand");
    let before = app
        .world()
        .get::<Transform>(rig.joints[elbow])
        .unwrap()
        .rotation;
    let at = |j: usize| {
        app.world()
            .get::<GlobalTransform>(rig.joints[j])
            .unwrap()
            .translation()
    };
    let forearm = on_screen(&app, camera, (at(elbow) + at(hand)) * 0.5);
    drag_at(
        &mut app,
        forearm,
        &[Vec2::new(60.0, -30.0), Vec2::new(40.0, 10.0)],
    );
    app.update();
    let after = app
        .world()
        .get::<Transform>(rig.joints[elbow])
        .unwrap()
        .rotation;
    assert!(
        after.angle_between(before) > 2f32.to_radians(),
        "{before:?} → {after:?}"
    );
    let editor = app.world().resource::<PoseEditor>();
    assert_eq!(
        editor.selected.map(|s| (s.character, s.joint)),
        Some((performer, elbow))
    );
}

fn mark_landscape(
    spawned: On<LandscapeSpawned>,
    mut commands: Commands,
    parts: Query<&LandscapePart>,
    children: Query<&Children>,
) {
    for child in children.iter_descendants(spawned.entity) {
        match parts.get(child) {
            Ok(LandscapePart::Terrain) => {
                commands.entity(child).insert(RoamGround);
            }
            Ok(LandscapePart::Trunk | LandscapePart::Stone | LandscapePart::Water) => {
                commands.entity(child).insert(RoamObstacle);
            }
            _ => {}
        }
    }
}
