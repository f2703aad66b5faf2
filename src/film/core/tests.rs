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

mod stereo {
    use glam::{Mat4, Vec3};

    use super::super::stereo::{Eye, Stereo};

    const W: f32 = 1280.0;

    /// Where a rig-space point lands in an eye's image, in pixels from the left edge.
    fn pixel_x(s: &Stereo, eye: Eye, p: Vec3) -> f32 {
        let view = Mat4::from_translation(-s.eye_offset(eye));
        let ndc = s.projection(eye).project_point3(view.transform_point3(p));
        (ndc.x + 1.0) / 2.0 * W
    }

    #[test]
    fn disparity_is_crossed_near_zero_at_convergence_uncrossed_beyond_and_as_the_formula() {
        let s = Stereo {
            interocular: 0.065,
            convergence: 4.0,
            fov_y: 0.75,
            aspect: 16.0 / 9.0,
            near: 0.05,
        };
        for (depth, x) in [
            (1.0, 0.3),
            (2.5, -0.4),
            (4.0, 0.7),
            (10.0, -2.0),
            (60.0, 5.0),
        ] {
            let p = Vec3::new(x, 0.2, -depth);
            let measured = pixel_x(&s, Eye::Right, p) - pixel_x(&s, Eye::Left, p);
            let formula = s.disparity(depth, W);
            assert!(
                (measured - formula).abs() < 1.0,
                "{depth} m: {measured} px vs {formula} px"
            );
            match depth {
                d if d < s.convergence => assert!(measured < -1.0, "crossed at {d} m: {measured}"),
                d if d > s.convergence => assert!(measured > 1.0, "uncrossed at {d} m: {measured}"),
                _ => assert!(
                    measured.abs() < 1.0,
                    "zero at the convergence plane: {measured}"
                ),
            }
        }
    }

    #[test]
    fn the_eyes_are_parallel_with_no_vertical_disparity_and_share_the_window() {
        let s = Stereo {
            interocular: 0.3,
            convergence: 2.0,
            fov_y: 1.0,
            aspect: 1.0,
            near: 0.1,
        };
        // No toe-in: both eyes' optical axes are -Z; vertical positions agree everywhere.
        for p in [Vec3::new(1.0, 0.7, -1.0), Vec3::new(-3.0, -2.0, -9.0)] {
            let y = |eye| {
                let view = Mat4::from_translation(-s.eye_offset(eye));
                s.projection(eye).project_point3(view.transform_point3(p)).y
            };
            assert!((y(Eye::Left) - y(Eye::Right)).abs() < 1e-6);
        }
        // The window's corners on the convergence plane are the same for both eyes.
        for eye in [Eye::Left, Eye::Right] {
            let c = s.frustum_corners(eye, -s.near, -s.convergence);
            let world: Vec<Vec3> = c[4..].iter().map(|v| *v + s.eye_offset(eye)).collect();
            let half = s.convergence * 0.5f32.tan();
            assert!(
                world[0].distance(Vec3::new(half, -half, -2.0)) < 1e-5,
                "{eye:?}: {:?}",
                world[0]
            );
            assert!(world[2].distance(Vec3::new(-half, half, -2.0)) < 1e-5);
        }
    }
}
