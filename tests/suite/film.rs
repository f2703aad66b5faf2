//! The film adapter in a headless app: a camera follows a `.campath.ron` path loaded through
//! the AssetServer, a recorder turns a camera's motion into a path file that loads back, and
//! a bad file fails to load saying why.

use std::time::Duration;

use bevy::input::ButtonState;
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_walkthrough::film::{
    Aim, CameraPath, CameraPathAsset, FilmPlugin, FollowPath, PathKey, PathRecorded, PathRecorder,
    Timing,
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
    use bevy_walkthrough::film::stereo::{Eye, Stereo};
    use bevy_walkthrough::film::{OffAxisProjection, StereoEye, StereoRig};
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
    let eyes = |app: &mut App| {
        let mut q = app
            .world_mut()
            .query::<(&StereoEye, &Camera, &Projection, &Transform, &ChildOf)>();
        let mut out: Vec<_> = q
            .iter(app.world())
            .map(|(e, c, p, t, parent)| {
                let Projection::Custom(custom) = p else {
                    panic!("custom projection")
                };
                let off = *custom.get::<OffAxisProjection>().expect("off-axis");
                (e.right, c.is_active, off, t.translation, parent.parent())
            })
            .collect();
        out.sort_by_key(|e| e.0);
        out
    };
    let off = eyes(&mut app);
    assert_eq!(off.len(), 2);
    assert!(
        off.iter().all(|e| !e.1 && e.4 == rig),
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
    for (right, _, projection, at, _) in &on {
        let eye = if *right { Eye::Right } else { Eye::Left };
        assert_eq!(projection.eye, eye);
        assert!(
            (at.x - if *right { 0.05 } else { -0.05 }).abs() < 1e-6,
            "{at}"
        );
        let Projection::Perspective(p) = PerspectiveProjection::default().into() else {
            unreachable!()
        };
        let want = Stereo {
            interocular: 0.1,
            convergence: 3.0,
            fov_y: p.fov,
            aspect: projection.stereo.aspect,
            near: p.near,
        };
        assert_eq!(projection.stereo, want);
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
