use glam::{Quat, Vec3};

use super::path::*;

fn key(time: f32, position: Vec3, target: Vec3) -> PathKey {
    PathKey {
        time,
        position,
        aim: Aim::LookAt { target, roll: 0.0 },
        fov_y: 0.8,
        tcb: Tcb::default(),
    }
}

fn orbit(timing: Timing) -> CameraPath {
    let keys = [0.0, 1.0, 3.0, 3.5, 6.0]
        .iter()
        .enumerate()
        .map(|(i, &t)| {
            let a = i as f32 * 1.3;
            key(
                t,
                Vec3::new(8.0 * a.cos(), 2.0 + i as f32, 8.0 * a.sin()),
                Vec3::Y,
            )
        })
        .collect();
    CameraPath::new(keys, timing).unwrap()
}

#[test]
fn the_path_passes_through_its_keys() {
    let path = orbit(Timing::Keys);
    for k in path.keys() {
        let pose = path.sample(k.time);
        assert!(pose.position.distance(k.position) < 1e-4);
        assert!((pose.fov_y - k.fov_y).abs() < 1e-6);
        let forward = pose.rotation * Vec3::NEG_Z;
        assert!(forward.dot((Vec3::Y - k.position).normalize()) > 0.9999);
    }
    // At constant speed the keys are passed too, only at other times.
    let even = orbit(Timing::ConstantSpeed);
    for k in even.keys() {
        let nearest = (0..=6000)
            .map(|i| even.sample(i as f32 * 0.001).position.distance(k.position))
            .fold(f32::MAX, f32::min);
        assert!(nearest < 0.01, "{nearest}");
    }
}

#[test]
fn constant_speed_covers_equal_lengths_in_equal_times() {
    let path = orbit(Timing::ConstantSpeed);
    let steps: Vec<f32> = (0..300)
        .map(|i| {
            let t = |j: f32| j * path.duration() / 300.0;
            path.sample(t(i as f32))
                .position
                .distance(path.sample(t(i as f32 + 1.0)).position)
        })
        .collect();
    let mean = steps.iter().sum::<f32>() / steps.len() as f32;
    let worst = steps
        .iter()
        .map(|s| (s / mean - 1.0).abs())
        .fold(0.0, f32::max);
    assert!(worst < 0.01, "speed varies by {:.2} %", worst * 100.0);
    assert!((mean * 300.0 - path.length()).abs() / path.length() < 1e-3);
    // With key timing the same keys give uneven speed (the segments last 1, 2, 0.5, 2.5 s).
    let keyed = orbit(Timing::Keys);
    let speed = |t: f32| {
        keyed
            .sample(t + 0.01)
            .position
            .distance(keyed.sample(t).position)
    };
    assert!(speed(3.2) > 2.0 * speed(1.5));
}

#[test]
fn zero_tcb_is_catmull_rom_and_tension_one_stops_at_the_key() {
    let ps = [
        Vec3::ZERO,
        Vec3::X,
        Vec3::new(2.0, 1.0, 0.0),
        Vec3::new(3.0, 1.0, 2.0),
    ];
    let keys: Vec<PathKey> = ps
        .iter()
        .enumerate()
        .map(|(i, &p)| key(i as f32, p, Vec3::Z * 9.0))
        .collect();
    let path = CameraPath::new(keys.clone(), Timing::Keys).unwrap();
    let u = 0.3f32;
    let cr = 0.5
        * ((2.0 * ps[1])
            + (-ps[0] + ps[2]) * u
            + (2.0 * ps[0] - 5.0 * ps[1] + 4.0 * ps[2] - ps[3]) * u * u
            + (-ps[0] + 3.0 * ps[1] - 3.0 * ps[2] + ps[3]) * u * u * u);
    assert!(path.sample(1.0 + u).position.distance(cr) < 1e-5);
    let mut tight = keys;
    tight[1].tcb.tension = 1.0;
    let tight = CameraPath::new(tight, Timing::Keys).unwrap();
    let speed = |p: &CameraPath| p.sample(1.001).position.distance(p.sample(1.0).position) / 0.001;
    assert!(
        speed(&tight) < 0.01 && speed(&path) > 0.5,
        "{} {}",
        speed(&tight),
        speed(&path)
    );
}

#[test]
fn rotation_keys_interpolate_smoothly_without_flips() {
    let keys: Vec<PathKey> = (0..5)
        .map(|i| PathKey {
            time: i as f32,
            position: Vec3::X * i as f32,
            // Every other key stored on the far hemisphere.
            aim: Aim::Rotation(
                Quat::from_rotation_y(0.6 * i as f32) * if i % 2 == 1 { -1.0 } else { 1.0 },
            ),
            fov_y: 0.7,
            tcb: Tcb::default(),
        })
        .collect();
    let path = CameraPath::new(keys.clone(), Timing::Keys).unwrap();
    for k in &keys {
        let Aim::Rotation(q) = k.aim else {
            unreachable!()
        };
        assert!(path.sample(k.time).rotation.angle_between(q) < 1e-4);
    }
    // Turning at 0.6 rad/s everywhere: no flip, and no jump in angular speed at the keys.
    let rate = |t: f32| {
        path.sample(t)
            .rotation
            .angle_between(path.sample(t + 0.01).rotation)
            / 0.01
    };
    for t in [0.5, 0.995, 1.0, 1.5, 2.0, 2.5, 3.0] {
        assert!((rate(t) - 0.6).abs() < 0.02, "{t}: {}", rate(t));
    }
}

#[test]
fn bad_keys_are_refused_with_the_key_named() {
    assert_eq!(CameraPath::new(vec![], Timing::Keys), Err(PathError::Empty));
    let a = key(1.0, Vec3::ZERO, Vec3::Z);
    let b = key(1.0, Vec3::X, Vec3::Z);
    assert_eq!(
        CameraPath::new(vec![a, b], Timing::Keys),
        Err(PathError::TimeOrder {
            index: 1,
            time: 1.0
        })
    );
    let mut wide = key(2.0, Vec3::X, Vec3::Z);
    wide.fov_y = 4.0;
    assert_eq!(
        CameraPath::new(vec![a, wide], Timing::Keys),
        Err(PathError::BadValue(1))
    );
    let mut nan = a;
    nan.position.x = f32::NAN;
    assert_eq!(
        CameraPath::new(vec![nan], Timing::Keys),
        Err(PathError::BadValue(0))
    );
}

#[test]
fn paths_round_trip_through_ron_and_bad_files_are_refused() {
    let path = orbit(Timing::ConstantSpeed);
    let text = ron::ser::to_string_pretty(&path, Default::default()).unwrap();
    let back: CameraPath = ron::from_str(&text).unwrap();
    assert_eq!(back, path);
    let swapped = text.replacen("time: 1.0", "time: 9.0", 1);
    let err = ron::from_str::<CameraPath>(&swapped)
        .unwrap_err()
        .to_string();
    assert!(err.contains("does not come after"), "{err}");
}

#[test]
fn a_single_key_is_a_still_camera() {
    let path =
        CameraPath::new(vec![key(0.0, Vec3::ONE, Vec3::ZERO)], Timing::ConstantSpeed).unwrap();
    assert_eq!((path.duration(), path.length()), (0.0, 0.0));
    assert!(path.sample(5.0).position.distance(Vec3::ONE) < 1e-6);
}
