//! The film adapter in a headless app: a camera follows a `.campath.ron` path loaded through
//! the AssetServer, a recorder turns a camera's motion into a path file that loads back, and
//! a bad file fails to load saying why.

use std::time::Duration;

use bevy::input::ButtonState;
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_walkthrough::film::{
    Aim, CameraPath, CameraPathAsset, FilmPlugin, FollowPath, FrameExact, MovieFinished,
    MoviePhase, MovieRecorder, PathKey, PathRecorded, PathRecorder, Timing,
};

use crate::app::{headless_with, key, run_until, temp_dir};

fn film_app(dir: &std::path::Path) -> App {
    let mut app = headless_with(dir, FilmPlugin);
    app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
        100,
    )));
    app
}

fn sweep() -> CameraPath {
    let key = |time: f32, x: f32, fov: f32| PathKey {
        time,
        position: Vec3::new(x, 1.7, 6.0),
        aim: Aim::LookAt {
            target: Vec3::new(0.0, 1.0, 0.0),
            roll: 0.0,
        },
        fov_y: fov,
        tcb: Default::default(),
    };
    CameraPath::new(
        vec![key(0.0, -4.0, 0.7), key(2.0, 0.0, 0.9), key(4.0, 4.0, 0.7)],
        Timing::Keys,
    )
    .unwrap()
}

#[test]
fn a_camera_follows_a_path_file_by_virtual_time() {
    let dir = temp_dir("film_follow");
    let path = sweep();
    let text = ron::ser::to_string_pretty(&path, Default::default()).unwrap();
    std::fs::write(dir.join("sweep.campath.ron"), text).unwrap();
    let mut app = film_app(&dir);
    let handle = app
        .world()
        .resource::<AssetServer>()
        .load("sweep.campath.ron");
    let camera = app
        .world_mut()
        .spawn((
            Camera3d::default(),
            Projection::default(),
            FollowPath::new(handle.clone()),
        ))
        .id();
    run_until(&mut app, 2000, |w| {
        w.resource::<Assets<CameraPathAsset>>()
            .get(&handle)
            .is_some()
    });
    let loaded = app
        .world()
        .resource::<Assets<CameraPathAsset>>()
        .get(&handle)
        .unwrap()
        .0
        .clone();
    assert_eq!(loaded, path);
    app.world_mut().get_mut::<FollowPath>(camera).unwrap().time = 0.0;
    for _ in 0..20 {
        app.update();
        let t = app.world().get::<FollowPath>(camera).unwrap().time;
        let want = path.sample(t);
        let transform = app.world().get::<Transform>(camera).unwrap();
        assert!(
            transform.translation.distance(want.position) < 1e-5,
            "at {t} s"
        );
        let forward = |q: Quat| q * Vec3::NEG_Z;
        assert!(forward(transform.rotation).distance(forward(want.rotation)) < 1e-5);
        let Projection::Perspective(p) = app.world().get::<Projection>(camera).unwrap() else {
            panic!("perspective");
        };
        assert!((p.fov - want.fov_y).abs() < 1e-6);
    }
    // 20 frames of 0.1 s: the middle key, exactly.
    let t = app.world().get::<FollowPath>(camera).unwrap().time;
    assert!((t - 2.0).abs() < 1e-4, "{t}");
    let at = app.world().get::<Transform>(camera).unwrap().translation;
    assert!(at.distance(Vec3::new(0.0, 1.7, 6.0)) < 1e-4, "{at}");
}

#[derive(Resource, Default)]
struct Recorded(Vec<PathRecorded>);

#[test]
fn a_recorded_camera_motion_saves_a_path_that_loads_back() {
    let dir = temp_dir("film_record");
    let mut app = film_app(&dir);
    app.init_resource::<Recorded>().add_systems(
        Last,
        |mut seen: MessageReader<PathRecorded>, mut out: ResMut<Recorded>| {
            out.0.extend(seen.read().cloned());
        },
    );
    let file = dir.join("take1.campath.ron");
    let camera = app
        .world_mut()
        .spawn((
            Camera3d::default(),
            Projection::default(),
            Transform::from_xyz(0.0, 2.0, 10.0),
            PathRecorder {
                interval: 0.5,
                file: Some(file.clone()),
                ..default()
            },
        ))
        .id();
    app.update();
    key(&mut app, KeyCode::F9, ButtonState::Pressed);
    app.update();
    key(&mut app, KeyCode::F9, ButtonState::Released);
    // 3 s of dolly and pan, 0.1 s a frame.
    for f in 1..=30 {
        let mut t = app.world_mut().get_mut::<Transform>(camera).unwrap();
        t.translation.x = 0.2 * f as f32;
        t.rotation = Quat::from_rotation_y(0.02 * f as f32);
        app.update();
    }
    key(&mut app, KeyCode::F9, ButtonState::Pressed);
    app.update();
    let recorded = &app.world().resource::<Recorded>().0;
    assert_eq!(recorded.len(), 1);
    let path = recorded[0].path.clone().unwrap();
    assert_eq!(recorded[0].saved, Some(Ok(file.clone())));
    assert_eq!(path.keys().len(), 8, "a key each 0.5 s, and at the stop");
    let end = path.sample(path.duration());
    assert!(
        end.position.distance(Vec3::new(6.0, 2.0, 10.0)) < 1e-4,
        "{}",
        end.position
    );
    // The file loads back as the same path.
    let handle = app
        .world()
        .resource::<AssetServer>()
        .load::<CameraPathAsset>("take1.campath.ron");
    run_until(&mut app, 2000, |w| {
        w.resource::<Assets<CameraPathAsset>>()
            .get(&handle)
            .is_some()
    });
    let loaded = &app
        .world()
        .resource::<Assets<CameraPathAsset>>()
        .get(&handle)
        .unwrap()
        .0;
    assert_eq!(loaded, &path);
}

#[test]
fn a_bad_path_file_fails_to_load_saying_why() {
    let dir = temp_dir("film_bad");
    std::fs::write(
        dir.join("bad.campath.ron"),
        "(keys: [(time: 1.0, position: (0, 0, 0), aim: LookAt(target: (0, 0, -1), roll: 0), fov_y: 0.8), \
         (time: 0.5, position: (1, 0, 0), aim: LookAt(target: (0, 0, -1), roll: 0), fov_y: 0.8)])",
    )
    .unwrap();
    let mut app = film_app(&dir);
    let handle = app
        .world()
        .resource::<AssetServer>()
        .load::<CameraPathAsset>("bad.campath.ron");
    let mut why = String::new();
    run_until(&mut app, 2000, |w| {
        match w.resource::<AssetServer>().load_state(&handle) {
            bevy::asset::LoadState::Failed(e) => {
                why = e.to_string();
                true
            }
            _ => false,
        }
    });
    assert!(why.contains("does not come after"), "{why}");
}

#[test]
fn f3_switches_a_stereo_rig_between_its_camera_and_two_off_axis_eyes() {
    use bevy_walkthrough::film::{StereoEye, StereoRig};
    let dir = temp_dir("film_stereo");
    let mut app = film_app(&dir);
    let rig = app
        .world_mut()
        .spawn((
            Camera3d::default(),
            Projection::default(),
            StereoRig {
                interocular: 0.1,
                convergence: 3.0,
                ..default()
            },
        ))
        .id();
    app.update();
    app.update();
    let eyes = |app: &mut App| {
        let mut q = app
            .world_mut()
            .query::<(&StereoEye, &Camera, &Projection, &Transform, &ChildOf)>();
        let mut out: Vec<_> = q
            .iter(app.world())
            .map(|(e, c, p, t, parent)| {
                let Projection::Perspective(p) = p else {
                    panic!("a perspective eye")
                };
                let sub = c.sub_camera_view.expect("sheared by a sub-view");
                (
                    e.right,
                    c.is_active,
                    (p.fov, p.near),
                    sub,
                    t.translation,
                    parent.parent(),
                )
            })
            .collect();
        out.sort_by_key(|e| e.0);
        out
    };
    let off = eyes(&mut app);
    assert_eq!(off.len(), 2);
    assert!(
        off.iter().all(|e| !e.1 && e.5 == rig),
        "eyes idle, children of the rig"
    );
    assert!(app.world().get::<Camera>(rig).unwrap().is_active);
    key(&mut app, KeyCode::F3, ButtonState::Pressed);
    app.update();
    key(&mut app, KeyCode::F3, ButtonState::Released);
    app.update();
    let on = eyes(&mut app);
    assert!(on.iter().all(|e| e.1), "both eyes render");
    assert!(
        !app.world().get::<Camera>(rig).unwrap().is_active,
        "the rig camera does not"
    );
    let p = PerspectiveProjection::default();
    for (right, _, lens, sub, at, _) in &on {
        assert_eq!(*lens, (p.fov, p.near), "the rig camera's lens");
        assert!(
            (at.x - if *right { 0.05 } else { -0.05 }).abs() < 1e-6,
            "{at}"
        );
        // Each eye is the inner part of a wider view: the left eye its right part.
        assert!(sub.full_size.x > sub.size.x && sub.full_size.y == sub.size.y);
        let inner = (sub.full_size.x - sub.size.x) as f32;
        let want = if *right { 0.0 } else { inner };
        assert!((sub.offset.x - want).abs() <= 0.5, "{sub:?}");
    }
    key(&mut app, KeyCode::F3, ButtonState::Pressed);
    app.update();
    assert!(eyes(&mut app).iter().all(|e| !e.1), "switched back");
    assert!(app.world().get::<Camera>(rig).unwrap().is_active);
}

#[test]
fn a_chase_recorder_follows_a_moving_subject_from_behind() {
    use bevy_walkthrough::film::Chase;
    let dir = temp_dir("film_chase");
    let mut app = film_app(&dir);
    app.init_resource::<Recorded>().add_systems(
        Last,
        |mut seen: MessageReader<PathRecorded>, mut out: ResMut<Recorded>| {
            out.0.extend(seen.read().cloned());
        },
    );
    let fox = app
        .world_mut()
        .spawn(Transform::from_xyz(0.0, 0.0, 0.0))
        .id();
    let recorder = PathRecorder {
        interval: 0.5,
        chase: Some(Chase {
            distance: 4.0,
            height: 2.0,
            look_height: 0.5,
            lag: 0.0,
            ..Chase::new(fox)
        }),
        ..default()
    };
    app.world_mut()
        .spawn((Camera3d::default(), Projection::default(), recorder));
    app.update();
    key(&mut app, KeyCode::F9, ButtonState::Pressed);
    app.update();
    key(&mut app, KeyCode::F9, ButtonState::Released);
    // The subject trots along +X at 1 m/s, then turns to +Z.
    for f in 1..=40 {
        let t = f as f32 * 0.1;
        let at = if t <= 2.0 {
            Vec3::new(t, 0.0, 0.0)
        } else {
            Vec3::new(2.0, 0.0, t - 2.0)
        };
        app.world_mut()
            .get_mut::<Transform>(fox)
            .unwrap()
            .translation = at;
        app.update();
    }
    key(&mut app, KeyCode::F9, ButtonState::Pressed);
    app.update();
    let path = app.world().resource::<Recorded>().0[0]
        .path
        .clone()
        .unwrap();
    let keys = path.keys();
    // Behind along +X while it runs that way, behind along +Z after the turn; always looking
    // at the point above it.
    let at_1s = keys.iter().find(|k| (k.time - 1.0).abs() < 0.05).unwrap();
    assert!(
        at_1s.position.distance(Vec3::new(1.0 - 4.0, 2.0, 0.0)) < 0.15,
        "{}",
        at_1s.position
    );
    let last = keys.last().unwrap();
    assert!(
        last.position.distance(Vec3::new(2.0, 2.0, 2.0 - 4.0)) < 0.15,
        "{}",
        last.position
    );
    for k in keys {
        let Aim::LookAt { target, .. } = k.aim else {
            panic!("look-at keys")
        };
        assert!((target.y - 0.5).abs() < 1e-6);
    }
}

/// The recorder's clock: a step of `ms` milliseconds manual time, if that is the strategy.
fn manual_step_ms(app: &App) -> Option<u128> {
    match app.world().resource::<TimeUpdateStrategy>() {
        TimeUpdateStrategy::ManualDuration(d) => Some(d.as_millis()),
        _ => None,
    }
}

#[test]
fn a_movie_recorder_takes_the_clock_renders_offscreen_and_gives_both_back() {
    let dir = temp_dir("film_movie_clock");
    let mut app = film_app(&dir);
    let recorder = MovieRecorder::new(dir.join("movie"), 2.0, 25, UVec2::new(64, 36)).unwrap();
    assert_eq!(recorder.frames, 50);
    let camera = app.world_mut().spawn((Camera3d::default(), recorder)).id();
    for _ in 0..3 {
        app.update();
    }
    // 1/25 s per frame whatever the wall clock; virtual time stands still while the scene
    // (no renderer here) settles; background work is to finish within its frame.
    assert_eq!(manual_step_ms(&app), Some(40));
    assert!(app.world().resource::<Time<Virtual>>().is_paused());
    assert!(app.world().contains_resource::<FrameExact>());
    let target = app
        .world()
        .get::<bevy::camera::RenderTarget>(camera)
        .unwrap();
    let bevy::camera::RenderTarget::Image(image) = target else {
        panic!("the camera renders to {target:?}");
    };
    let image = app
        .world()
        .resource::<Assets<Image>>()
        .get(&image.handle)
        .unwrap();
    assert_eq!(image.size(), UVec2::new(64, 36));
    let progress = &app.world().get::<MovieRecorder>(camera).unwrap().progress;
    assert_eq!((progress.phase, progress.total), (MoviePhase::Settling, 50));
    assert!(dir.join("movie").is_dir());

    // Taken away before the end: the app's own clock (100 ms steps) and target come back.
    app.world_mut().entity_mut(camera).remove::<MovieRecorder>();
    app.update();
    assert_eq!(manual_step_ms(&app), Some(100));
    assert!(!app.world().resource::<Time<Virtual>>().is_paused());
    assert!(!app.world().contains_resource::<FrameExact>());
    assert!(matches!(
        app.world().get::<bevy::camera::RenderTarget>(camera),
        Some(bevy::camera::RenderTarget::Window(_))
    ));
}

#[test]
fn a_recorder_that_cannot_record_says_why_and_leaves_the_clock_alone() {
    let dir = temp_dir("film_movie_bad");
    let mut app = film_app(&dir);
    assert!(MovieRecorder::new(dir.join("m"), 0.0, 30, UVec2::splat(8)).is_err());
    let mut zero_fps = MovieRecorder::new(dir.join("m"), 1.0, 30, UVec2::splat(8)).unwrap();
    zero_fps.fps = 0;
    let huge = MovieRecorder {
        size: UVec2::new(100_000, 10),
        fps: 30,
        ..zero_fps.clone()
    };
    std::fs::write(dir.join("file"), b"x").unwrap();
    let unwritable = MovieRecorder::new(dir.join("file/m"), 1.0, 30, UVec2::splat(8)).unwrap();
    for (recorder, why) in [(zero_fps, "fps"), (huge, "pixels"), (unwritable, "file")] {
        let camera = app.world_mut().spawn((Camera3d::default(), recorder)).id();
        app.update();
        let said: Vec<_> = app
            .world_mut()
            .resource_mut::<Messages<MovieFinished>>()
            .drain()
            .collect();
        assert_eq!(said.len(), 1);
        let error = said[0].result.as_ref().unwrap_err();
        assert!(error.contains(why), "{error}");
        let progress = &app.world().get::<MovieRecorder>(camera).unwrap().progress;
        assert_eq!(progress.phase, MoviePhase::Failed);
        assert_eq!(manual_step_ms(&app), Some(100));
        assert!(!app.world().contains_resource::<FrameExact>());
    }
}

#[test]
fn a_chase_camera_swings_round_behind_a_turning_subject() {
    use bevy_walkthrough::film::Chase;
    let dir = temp_dir("film_chase_live");
    let mut app = film_app(&dir);
    let fox = app.world_mut().spawn(Transform::default()).id();
    let camera = app
        .world_mut()
        .spawn((
            Camera3d::default(),
            Chase {
                distance: 4.0,
                height: 2.0,
                look_height: 0.5,
                lag: 0.5,
                ..Chase::new(fox)
            },
        ))
        .id();
    let step = |app: &mut App, at: &mut Vec3, velocity: Vec3| {
        *at += velocity * 0.1;
        app.world_mut()
            .get_mut::<Transform>(fox)
            .unwrap()
            .translation = *at;
        app.update();
        *app.world().get::<Transform>(camera).unwrap()
    };
    let mut at = Vec3::ZERO;
    // 3 s along +X: settled 4 m behind, 2 m up, looking at the point above the subject.
    let mut seen = Transform::default();
    for _ in 0..30 {
        seen = step(&mut app, &mut at, Vec3::X);
    }
    assert!(
        seen.translation
            .distance(at - 4.0 * Vec3::X + 2.0 * Vec3::Y)
            < 0.05,
        "{seen:?}"
    );
    let look = (at + 0.5 * Vec3::Y - seen.translation).normalize();
    assert!(seen.forward().dot(look) > 0.9999);
    // It turns to +Z: a moment later the camera is still swinging, then settles behind.
    let swinging = step(&mut app, &mut at, Vec3::Z);
    let behind_z =
        |t: &Transform, at: Vec3| t.translation.distance(at - 4.0 * Vec3::Z + 2.0 * Vec3::Y);
    assert!(behind_z(&swinging, at) > 1.0, "{swinging:?}");
    for _ in 0..30 {
        seen = step(&mut app, &mut at, Vec3::Z);
    }
    assert!(behind_z(&seen, at) < 0.05, "{seen:?}");
}

/// The shipped `.3ds` fixtures.
fn fixtures_3ds() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/3ds")
}

#[test]
fn a_3ds_target_camera_becomes_a_path_that_keeps_its_target_in_view() {
    use bevy_walkthrough::scene::three_ds::{self, NodeContent, SceneGraph, Z_UP_TO_Y_UP};
    use bevy_walkthrough::scene::{ScenePlugin, ThreeDs};
    let bytes = std::fs::read(fixtures_3ds().join("TargetCameraAnim.3ds")).unwrap();
    let file = three_ds::parse(&bytes).unwrap();
    let motions = three_ds::camera_motions(&file);
    assert_eq!(motions.len(), 1);
    let (first, last) = (motions[0].samples[0], *motions[0].samples.last().unwrap());
    assert!(
        first.position.distance(last.position) > 1.0,
        "the camera moves"
    );

    // Through the loader: the path in the scene's (Y-up) space, every frame at 30 fps.
    let mut app = headless_with(&fixtures_3ds(), (ScenePlugin, FilmPlugin));
    let handle: Handle<ThreeDs> = app
        .world()
        .resource::<AssetServer>()
        .load("TargetCameraAnim.3ds");
    run_until(&mut app, 200, |w| {
        w.resource::<Assets<ThreeDs>>().contains(&handle)
    });
    let asset = app
        .world()
        .resource::<Assets<ThreeDs>>()
        .get(&handle)
        .unwrap();
    let [(name, path)] = &asset.cameras[..] else {
        panic!("cameras: {:?}", asset.cameras.len());
    };
    assert_eq!(name, &motions[0].name);
    let frames = last.frame - first.frame;
    assert!(
        (path.duration() - frames / 30.0).abs() < 1e-4,
        "{}",
        path.duration()
    );
    // At every frame the path looks at the target node as the scene graph places it.
    let target = |frame: f32| {
        let graph = SceneGraph::build(&file, frame);
        let worlds = graph.world_matrices();
        let i = graph
            .nodes
            .iter()
            .position(|n| n.content == NodeContent::Target)
            .unwrap();
        Z_UP_TO_Y_UP * worlds[i].w_axis.truncate()
    };
    let mut checked = 0;
    for frame in (first.frame as u32..=last.frame as u32).step_by(7) {
        let t = (frame as f32 - first.frame) / 30.0;
        let pose = path.sample(t);
        let to_target = (target(frame as f32) - pose.position).normalize();
        let forward = pose.rotation * Vec3::NEG_Z;
        assert!(
            forward.dot(to_target) > 0.9999,
            "frame {frame}: {forward} vs {to_target}"
        );
        checked += 1;
    }
    assert!(checked >= 3, "{checked} frames");
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn every_corpus_3ds_camera_makes_a_finite_path_and_roll_tracks_roll() {
    use bevy_walkthrough::film::Timing;
    use bevy_walkthrough::scene::three_ds;
    let files = crate::corpus::files("3ds", |p| {
        p.extension().is_some_and(|e| e.eq_ignore_ascii_case("3ds"))
    });
    let mut cameras = 0;
    for file in &files {
        let Ok(parsed) = three_ds::parse(&std::fs::read(file).unwrap()) else {
            continue;
        };
        for motion in three_ds::camera_motions(&parsed) {
            cameras += 1;
            let keys = motion
                .samples
                .iter()
                .map(|s| PathKey {
                    time: s.frame / 30.0,
                    position: s.position,
                    aim: Aim::Rotation(s.rotation),
                    fov_y: s.horizontal_fov.clamp(0.01, 3.1),
                    tcb: Default::default(),
                })
                .collect();
            let path = CameraPath::new(keys, Timing::Keys)
                .unwrap_or_else(|e| panic!("{} {}: {e}", file.display(), motion.name));
            assert!(path.keys().len() <= three_ds::scene::MAX_CAMERA_SAMPLES);
            if file.ends_with("CameraRollAnim.3ds") {
                // The roll track turns the camera about its view axis.
                let (a, b) = (path.keys()[0], *path.keys().last().unwrap());
                let (Aim::Rotation(ra), Aim::Rotation(rb)) = (a.aim, b.aim) else {
                    unreachable!()
                };
                let up_turn = (ra * Vec3::Y).angle_between(rb * Vec3::Y).to_degrees();
                assert!(up_turn > 10.0, "{}: up turned {up_turn:.1}°", motion.name);
            }
        }
    }
    assert!(cameras >= 3, "{cameras} cameras in the corpus");
}

#[test]
fn recording_advances_exactly_one_frame_per_update_and_waits_while_busy() {
    let dir = temp_dir("film_movie_steps");
    let mut app = film_app(&dir);
    let recorder = MovieRecorder {
        settle_frames: 0,
        ..MovieRecorder::new(dir.join("movie"), 0.4, 25, UVec2::new(32, 18)).unwrap()
    };
    let camera = app.world_mut().spawn((Camera3d::default(), recorder)).id();
    let elapsed = |app: &App| app.world().resource::<Time<Virtual>>().elapsed().as_nanos();
    let phase = |app: &App| {
        app.world()
            .get::<MovieRecorder>(camera)
            .unwrap()
            .progress
            .phase
    };
    app.update();
    app.update();
    assert_eq!(phase(&app), MoviePhase::Recording);
    // The virtual time each of `n` updates advances, with the recorder held or not.
    let run = |app: &mut App, hold: bool, n: usize, steps: &mut Vec<u128>| {
        app.world_mut()
            .get_mut::<MovieRecorder>(camera)
            .unwrap()
            .hold = hold;
        for _ in 0..n {
            let before = elapsed(app);
            app.update();
            steps.push(elapsed(app) - before);
        }
    };
    let mut steps = Vec::new();
    run(&mut app, false, 3, &mut steps);
    // Held (the app's own content still arriving): the clock stands still after one step.
    run(&mut app, true, 4, &mut steps);
    run(&mut app, false, 8, &mut steps);
    // Frames 2–4 a step apart; frame 5 is stepped to, then waits (0) while held and is taken
    // when released; frames 6–9 a step apart; after frame 9 the clock stops. Every frame is
    // exactly 1/25 s of virtual time after the one before.
    let f = 40_000_000;
    assert_eq!(steps, [f, f, f, f, 0, 0, 0, 0, f, f, f, f, 0, 0, 0]);
    // 10 frames asked (0.4 s at 25 fps): all requested, the last ones being written, and the
    // camera rests (nothing left to show).
    assert_eq!(phase(&app), MoviePhase::Writing);
    assert!(!app.world().get::<Camera>(camera).unwrap().is_active);
}
