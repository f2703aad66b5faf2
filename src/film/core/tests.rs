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

mod frames {
    use super::super::frames::*;

    const RED: [u8; 4] = [200, 10, 10, 255];
    const BLUE: [u8; 4] = [10, 10, 200, 255];

    fn eyes(w: u32, h: u32) -> (Picture, Picture) {
        (Picture::filled(w, h, RED), Picture::filled(w, h, BLUE))
    }

    #[test]
    fn every_layout_has_its_size_and_puts_each_eye_in_its_place() {
        let (left, right) = eyes(6, 4);
        for (layout, name) in StereoLayout::ALL {
            assert_eq!(name.parse::<StereoLayout>(), Ok(layout));
            assert_eq!(layout.to_string(), name);
            let out = layout.compose(&left, &right).unwrap();
            assert_eq!(out.len(), layout.streams().len(), "{name}");
            let (w, h) = layout.output_size(6, 4);
            for p in &out {
                assert_eq!((p.width, p.height), (w, h), "{name}");
                assert_eq!(p.rgba.len(), (w * h * 4) as usize);
            }
            let p = &out[0];
            match layout {
                StereoLayout::SideBySide | StereoLayout::SideBySideHalf => {
                    assert_eq!((p.pixel(0, 0), p.pixel(w - 1, h - 1)), (RED, BLUE))
                }
                StereoLayout::TopBottom | StereoLayout::TopBottomHalf => {
                    assert_eq!((p.pixel(w - 1, 0), p.pixel(0, h - 1)), (RED, BLUE))
                }
                StereoLayout::Separate => {
                    assert_eq!((p.pixel(0, 0), out[1].pixel(0, 0)), (RED, BLUE))
                }
                StereoLayout::Anaglyph => {}
            }
        }
        assert_eq!(StereoLayout::SideBySide.output_size(6, 4), (12, 4));
        assert_eq!(StereoLayout::TopBottomHalf.output_size(6, 4), (6, 4));
        assert!(
            "sideways"
                .parse::<StereoLayout>()
                .unwrap_err()
                .contains("sbs-half")
        );
    }

    #[test]
    fn squeezing_averages_the_columns_it_covers() {
        // Alternate black and white columns squeeze to grey; an odd width keeps every column.
        let stripes = |w: u32| {
            let rgba = (0..w * 2)
                .flat_map(|i| if i % 2 == 0 { [0, 0, 0, 255] } else { [255; 4] })
                .collect();
            Picture::new(w, 2, rgba).unwrap()
        };
        let even = stripes(8);
        let out = &StereoLayout::SideBySideHalf.compose(&even, &even).unwrap()[0];
        assert_eq!((out.width, out.height), (8, 2));
        for x in 0..8 {
            let [r, g, b, a] = out.pixel(x, 1);
            assert!(
                (127..=128).contains(&r) && r == g && g == b && a == 255,
                "{x}: {r}"
            );
        }
        // Five columns into two: each takes 2.5, so both see the middle one by half.
        let odd = stripes(5).resized(2, 2);
        let expect = |white: f32| (white * 255.0 / 2.5).round() as u8;
        assert_eq!(odd.pixel(0, 0)[0], expect(1.0 + 0.5 * 0.0));
        assert_eq!(odd.pixel(1, 0)[0], expect(1.0 + 0.0));
        let half = StereoLayout::TopBottomHalf
            .compose(&stripes(5), &stripes(5))
            .unwrap();
        assert_eq!((half[0].width, half[0].height), (5, 2));
    }

    #[test]
    fn the_anaglyph_takes_red_from_the_left_and_cyan_from_the_right() {
        let white = Picture::filled(3, 2, [255; 4]);
        let black = Picture::filled(3, 2, [0, 0, 0, 255]);
        let a = &StereoLayout::Anaglyph.compose(&white, &black).unwrap()[0];
        assert_eq!(a.pixel(1, 1), [255, 0, 0, 255]);
        let b = &StereoLayout::Anaglyph.compose(&black, &white).unwrap()[0];
        assert_eq!(b.pixel(1, 1), [0, 255, 255, 255]);
        // Red from the left eye's luminance: a pure green left eye still reads in red.
        let green = Picture::filled(3, 2, [0, 255, 0, 255]);
        let c = &StereoLayout::Anaglyph.compose(&green, &black).unwrap()[0];
        assert_eq!(c.pixel(0, 0), [150, 0, 0, 255]);
    }

    #[test]
    fn mismatched_or_short_pictures_are_errors() {
        let (left, _) = eyes(6, 4);
        let small = Picture::filled(5, 4, BLUE);
        assert_eq!(
            StereoLayout::SideBySide.compose(&left, &small),
            Err(FrameError::EyesDiffer(6, 4, 5, 4))
        );
        let short = Picture {
            width: 6,
            height: 4,
            rgba: vec![0; 10],
        };
        assert!(StereoLayout::Anaglyph.compose(&left, &short).is_err());
        assert!(Picture::new(2, 2, vec![0; 15]).is_err());
    }

    #[test]
    fn a_shot_has_seconds_times_fps_frames() {
        assert_eq!(frame_count(6.0, 30), Ok(180));
        assert_eq!(frame_count(1.0 / 3.0, 30), Ok(10));
        assert_eq!(frame_count(0.34, 30), Ok(10));
        for (s, fps) in [
            (0.0, 30),
            (-1.0, 30),
            (f64::INFINITY, 30),
            (1e9, 60),
            (1.0, 0),
        ] {
            assert!(frame_count(s, fps).is_err(), "{s} s at {fps}");
        }
    }

    #[test]
    fn a_contact_sheet_tiles_shrunk_frames_in_rows() {
        let frames: Vec<_> = (0..6u8)
            .map(|i| Picture::filled(64, 36, [i * 40, 0, 0, 255]))
            .collect();
        let sheet = contact_sheet(&frames, 4, 32).unwrap();
        assert_eq!((sheet.width, sheet.height), (4 * 36 + 4, 2 * 22 + 4));
        // Frame 5 sits second in the second row.
        assert_eq!(sheet.pixel(4 + 36 + 10, 4 + 22 + 10), [200, 0, 0, 255]);
        assert!(contact_sheet(&[], 4, 32).is_none());
    }
}

#[test]
fn the_sub_view_of_a_symmetric_perspective_is_the_off_axis_frustum() {
    use super::stereo::{Eye, Stereo};
    // What Bevy's PerspectiveProjection::get_clip_from_view_for_sub takes from a sub-view.
    let sub_view_frustum =
        |s: &Stereo, (full, offset, size): (glam::UVec2, glam::Vec2, glam::UVec2)| {
            let (fw, fh) = (full.x as f32, full.y as f32);
            let top = s.near * (s.fov_y / 2.0).tan();
            let right = top * fw / fh;
            let (w, h) = (2.0 * right, 2.0 * top);
            let oy = fh - (offset.y + size.y as f32);
            (
                -right + w * offset.x / fw,
                -right + w * (offset.x + size.x as f32) / fw,
                -top + h * oy / fh,
                -top + h * (oy + size.y as f32) / fh,
            )
        };
    for (e, c, fov, (w, h)) in [
        (0.065, 3.0, 0.8, (1280, 720)),
        (0.3, 1.2, 1.2, (641, 480)),
        (0.065, 40.0, 0.5, (320, 180)),
    ] {
        let s = Stereo {
            interocular: e,
            convergence: c,
            fov_y: fov,
            aspect: w as f32 / h as f32,
            near: 0.1,
        };
        for eye in [Eye::Left, Eye::Right] {
            let (l, r, b, t) = s.frustum(eye);
            let (l2, r2, b2, t2) = sub_view_frustum(&s, s.sub_view(eye, w, h));
            // Within 1/20 pixel of the eye's image.
            let px = (r - l) / w as f32 / 20.0;
            for (a, b) in [(l, l2), (r, r2), (b, b2), (t, t2)] {
                assert!((a - b).abs() < px, "{eye:?} {e} {c}: {a} vs {b}");
            }
        }
    }
}
