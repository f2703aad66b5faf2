//! Corpus tests of the rig kernels: BVH parsing against the files' own text, forward
//! kinematics against independent matrix code, retargeting onto the prototype, eq. (10) and
//! Euler round trips, plausibility, and robustness to truncation and bit flips.

mod in_app;
mod mapping;

use bevy_walkthrough::rig::bvh::{self, Bvh, BvhError, BvhWarning};
use bevy_walkthrough::rig::plausibility::{
    Issue, LimitTable, PlausibilitySettings, check_clip, check_pose,
};
use bevy_walkthrough::rig::pose_edit::{Eq10, Eq10Form, EulerOrder, save_key_bvh};
use bevy_walkthrough::rig::prototype::{self, Proportions};
use bevy_walkthrough::rig::retarget::{BoneMap, RetargetOptions, Retargeter};
use glam::{Quat, Vec2, Vec3};

const FILES: [&str; 4] = [
    "01_01.bvh",
    "Boxing_Toes.bvh",
    "test_mocapbank.bvh",
    "test_simple.bvh",
];

fn read(name: &str) -> Vec<u8> {
    let path = crate::corpus::path(&format!("bvh/{name}"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn load(name: &str) -> Bvh {
    bvh::parse(&read(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// What the text itself says, read line by line without the crate's parser.
struct TextFacts {
    joints: usize,
    end_sites: usize,
    channel_lines: Vec<Vec<String>>,
    rows: usize,
}

fn text_facts(text: &str) -> TextFacts {
    let mut facts = TextFacts {
        joints: 0,
        end_sites: 0,
        channel_lines: Vec::new(),
        rows: 0,
    };
    let mut in_motion = false;
    for line in text.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.first().copied() {
            _ if in_motion && !words.is_empty() => facts.rows += 1,
            Some("ROOT" | "JOINT") => facts.joints += 1,
            Some("End") => facts.end_sites += 1,
            Some("CHANNELS") => facts
                .channel_lines
                .push(words[2..].iter().map(|w| w.to_string()).collect()),
            Some("Frame") if words.get(1) == Some(&"Time:") => in_motion = true,
            _ => {}
        }
    }
    facts
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn every_bvh_parses_with_its_joints_channels_and_rows() {
    // (file, joints, channels, frames actually present, root rotation order) as SOURCES.md states.
    let expected = [
        (
            "01_01.bvh",
            31,
            96,
            2752,
            ["Zrotation", "Yrotation", "Xrotation"],
        ),
        (
            "Boxing_Toes.bvh",
            21,
            66,
            3070,
            ["Zrotation", "Xrotation", "Yrotation"],
        ),
        (
            "test_mocapbank.bvh",
            19,
            60,
            455,
            ["Zrotation", "Xrotation", "Yrotation"],
        ),
        (
            "test_simple.bvh",
            2,
            9,
            2,
            ["Zrotation", "Xrotation", "Yrotation"],
        ),
    ];
    for (name, joints, channels, frames, root_rot) in expected {
        let bytes = read(name);
        let (bvh, warnings) = bvh::parse_with_warnings(&bytes).unwrap();
        let facts = text_facts(&String::from_utf8_lossy(&bytes));
        assert_eq!(
            (bvh.joints.len(), facts.joints),
            (joints, joints),
            "{name} joints"
        );
        assert_eq!(bvh.end_site_count(), facts.end_sites, "{name} end sites");
        assert_eq!(bvh.channel_count(), channels, "{name} channels");
        assert_eq!(
            (bvh.frame_count, facts.rows),
            (frames, frames),
            "{name} frames"
        );
        assert_eq!(bvh.frames.len(), frames * channels);
        let parsed: Vec<Vec<String>> = bvh
            .joints
            .iter()
            .filter(|j| !j.channels.is_empty())
            .map(|j| j.channels.iter().map(|c| c.name().to_string()).collect())
            .collect();
        assert_eq!(
            parsed, facts.channel_lines,
            "{name}: channel order of every joint"
        );
        let root = bvh.joints[0]
            .channels
            .iter()
            .map(|c| c.name())
            .collect::<Vec<_>>();
        assert_eq!(root[..3], ["Xposition", "Yposition", "Zposition"]);
        assert_eq!(root[3..], root_rot, "{name} root rotation order");
        let mismatch = warnings
            .iter()
            .any(|w| matches!(w, BvhWarning::FrameCountMismatch { .. }));
        assert_eq!(mismatch, name == "Boxing_Toes.bvh", "{name}: {warnings:?}");
    }
    let (_, warnings) = bvh::parse_with_warnings(&read("Boxing_Toes.bvh")).unwrap();
    assert!(warnings.contains(&BvhWarning::FrameCountMismatch {
        declared: 3069,
        read: 3070
    }));
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn writing_the_corpus_back_round_trips_exactly() {
    for name in FILES {
        let bvh = load(name);
        let text = bvh::write(&bvh).unwrap();
        let again = bvh::parse(text.as_bytes()).unwrap();
        assert_eq!(again, bvh, "{name}");
        assert!(
            again
                .frames
                .iter()
                .zip(&bvh.frames)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{name}"
        );
    }
}

/// A 4×4 matrix in f64, row-major, for the independent forward kinematics.
type M4 = [[f64; 4]; 4];

fn mul(a: &M4, b: &M4) -> M4 {
    let mut c = [[0.0; 4]; 4];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn translation(x: f64, y: f64, z: f64) -> M4 {
    [
        [1.0, 0.0, 0.0, x],
        [0.0, 1.0, 0.0, y],
        [0.0, 0.0, 1.0, z],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

fn rotation(axis: char, degrees: f64) -> M4 {
    let (s, c) = degrees.to_radians().sin_cos();
    match axis {
        'X' => [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, c, -s, 0.0],
            [0.0, s, c, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
        'Y' => [
            [c, 0.0, s, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [-s, 0.0, c, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
        _ => [
            [c, -s, 0.0, 0.0],
            [s, c, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
    }
}

fn origin(m: &M4) -> [f64; 3] {
    [m[0][3], m[1][3], m[2][3]]
}

fn close(a: [f64; 3], b: Vec3, tol: f64) -> bool {
    (0..3).all(|i| (a[i] - f64::from(b[i])).abs() <= tol)
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn forward_kinematics_of_test_simple_matches_a_hand_computation() {
    let bvh = load("test_simple.bvh");
    // The file's numbers: root OFFSET 0 0 0, CHANNELS X/Y/Z position then Z, X, Y rotation;
    // joint End OFFSET 0 0 15 with Z, X, Y rotation; End Site OFFSET 0 0 30; frame 1 is all 1s.
    assert_eq!(bvh.joints[0].offset, Vec3::ZERO);
    assert_eq!(bvh.joints[1].offset, Vec3::new(0.0, 0.0, 15.0));
    assert_eq!(bvh.joints[1].end_sites, vec![Vec3::new(0.0, 0.0, 30.0)]);
    assert_eq!(bvh.frame(1).unwrap(), &[1.0; 9]);
    let rot = |m: M4| {
        mul(
            &mul(&mul(&m, &rotation('Z', 1.0)), &rotation('X', 1.0)),
            &rotation('Y', 1.0),
        )
    };
    let root = rot(translation(1.0, 1.0, 1.0));
    let end = rot(mul(&root, &translation(0.0, 0.0, 15.0)));
    let site = mul(&end, &translation(0.0, 0.0, 30.0));
    let rig = bvh::to_rig(&bvh, 1.0).unwrap();
    let p = rig.skeleton.model_positions(&rig.pose(&bvh, 1).unwrap());
    assert!(
        close(origin(&root), p[0], 1e-5),
        "root {:?} vs {}",
        origin(&root),
        p[0]
    );
    assert!(
        close(origin(&end), p[1], 1e-4),
        "End {:?} vs {}",
        origin(&end),
        p[1]
    );
    assert!(
        close(origin(&site), p[2], 1e-4),
        "End Site {:?} vs {}",
        origin(&site),
        p[2]
    );
    // Frame 0 is the rest pose: End Site straight along +Z at 45.
    let p0 = rig.skeleton.model_positions(&rig.pose(&bvh, 0).unwrap());
    assert!(close([0.0, 0.0, 45.0], p0[2], 1e-6));
}

/// One joint as an independent line reader sees it.
struct TextJoint {
    parent: Option<usize>,
    offset: [f64; 3],
    channels: Vec<String>,
    end_sites: Vec<[f64; 3]>,
}

/// A second, line-based reader of the hierarchy and one frame's values.
fn read_independently(text: &str, frame: usize) -> (Vec<TextJoint>, Vec<f64>) {
    let mut joints: Vec<TextJoint> = Vec::new();
    let mut stack: Vec<Option<usize>> = Vec::new();
    let mut pending: Option<Option<usize>> = None;
    let mut in_end = false;
    let mut rows = Vec::new();
    let mut in_motion = false;
    let num = |w: &str| w.parse::<f64>().unwrap();
    for line in text.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        if in_motion {
            if !w.is_empty() {
                rows.push(w.iter().map(|v| num(v)).collect::<Vec<f64>>());
            }
            continue;
        }
        match w.first().copied() {
            Some("ROOT" | "JOINT") => pending = Some(stack.last().copied().flatten()),
            Some("End") => in_end = true,
            Some("{") => match pending.take() {
                Some(parent) => {
                    joints.push(TextJoint {
                        parent,
                        offset: [0.0; 3],
                        channels: vec![],
                        end_sites: vec![],
                    });
                    stack.push(Some(joints.len() - 1));
                }
                None => stack.push(None),
            },
            Some("}") => {
                stack.pop();
                in_end = false;
            }
            Some("OFFSET") => {
                let o = [num(w[1]), num(w[2]), num(w[3])];
                let current = joints.len() - 1;
                let owner = stack
                    .iter()
                    .rev()
                    .flatten()
                    .next()
                    .copied()
                    .unwrap_or(current);
                if in_end {
                    joints[owner].end_sites.push(o)
                } else {
                    joints[current].offset = o
                }
            }
            Some("CHANNELS") => {
                joints.last_mut().unwrap().channels = w[2..].iter().map(|s| s.to_string()).collect()
            }
            Some("Frame") => in_motion = true,
            _ => {}
        }
    }
    (joints, rows.swap_remove(frame))
}

/// Model matrices of every joint and End Site (in declaration order) for one frame.
fn independent_fk(joints: &[TextJoint], values: &[f64]) -> (Vec<M4>, Vec<[f64; 3]>) {
    let mut models: Vec<M4> = Vec::new();
    let mut sites = Vec::new();
    let mut at = 0;
    for j in joints {
        let (mut pos, mut rot) = ([0.0; 3], translation(0.0, 0.0, 0.0));
        for c in &j.channels {
            let axis = c.chars().next().unwrap();
            let i = "XYZ".find(axis).unwrap();
            if c.ends_with("position") {
                pos[i] += values[at]
            } else {
                rot = mul(&rot, &rotation(axis, values[at]))
            }
            at += 1;
        }
        let local = mul(
            &translation(
                j.offset[0] + pos[0],
                j.offset[1] + pos[1],
                j.offset[2] + pos[2],
            ),
            &rot,
        );
        let model = j.parent.map_or(local, |p| mul(&models[p], &local));
        for e in &j.end_sites {
            sites.push(origin(&mul(&model, &translation(e[0], e[1], e[2]))));
        }
        models.push(model);
    }
    (models, sites)
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn end_effectors_of_corpus_frames_match_an_independent_computation() {
    for (name, frames) in [
        ("01_01.bvh", [1, 700, 2751]),
        ("Boxing_Toes.bvh", [0, 1500, 3069]),
        ("test_mocapbank.bvh", [0, 200, 454]),
    ] {
        let text = String::from_utf8(read(name)).unwrap();
        let bvh = bvh::parse(text.as_bytes()).unwrap();
        let rig = bvh::to_rig(&bvh, 1.0).unwrap();
        let ends: Vec<usize> = rig
            .skeleton
            .joints()
            .iter()
            .enumerate()
            .filter(|(_, j)| j.name.contains("_End"))
            .map(|(i, _)| i)
            .collect();
        for f in frames {
            let (joints, values) = read_independently(&text, f);
            let (models, sites) = independent_fk(&joints, &values);
            let p = rig.skeleton.model_positions(&rig.pose(&bvh, f).unwrap());
            assert_eq!(sites.len(), ends.len());
            for (site, &e) in sites.iter().zip(&ends) {
                let scale = site.iter().map(|v| v.abs()).fold(1.0, f64::max);
                assert!(
                    close(*site, p[e], 2e-5 * scale),
                    "{name} frame {f} {}: {site:?} vs {}",
                    rig.skeleton.joints()[e].name,
                    p[e]
                );
            }
            for (j, m) in models.iter().enumerate() {
                assert!(
                    close(origin(m), p[rig.joint_of[j]], 2e-5 * 200.0),
                    "{name} frame {f} joint {j}"
                );
            }
        }
    }
}

/// Max |target ankle height − s · source ankle height| (m) over a clip.
fn ankle_height_error(name: &str, proportions: &Proportions) -> f32 {
    let bvh = load(name);
    let rig = bvh::to_rig(&bvh, 1.0).unwrap();
    let target = prototype::skeleton(proportions);
    let r = Retargeter::new(
        &rig.skeleton,
        &target,
        BoneMap::auto(&rig.skeleton, &target),
        RetargetOptions::default(),
    );
    let source_ankles = ["LeftFoot", "RightFoot", "LeftAnkle", "RightAnkle"]
        .iter()
        .filter_map(|n| rig.skeleton.find(n))
        .collect::<Vec<_>>();
    let target_ankles = [
        target.find("LeftFoot").unwrap(),
        target.find("RightFoot").unwrap(),
    ];
    let mut worst: f32 = 0.0;
    for f in 0..bvh.frame_count {
        let sp = rig.pose(&bvh, f).unwrap();
        let (ps, pt) = (
            rig.skeleton.model_positions(&sp),
            target.model_positions(&r.pose(&sp)),
        );
        for (s, t) in source_ankles.iter().zip(target_ankles) {
            worst = worst.max((pt[t].y - r.root_scale() * ps[*s].y).abs());
        }
    }
    worst
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn retargeting_onto_prototypes_keeps_ankle_heights() {
    let default = Proportions::default();
    let long_legs = Proportions {
        height: 1.6,
        leg_length: 1.15,
        arm_length: 0.9,
        shoulder_width: 1.2,
        ..default
    };
    // CMU and Boxing have thigh:shank ratios near the prototype's; test_mocapbank's is 48.8:38.5,
    // so bent knees put its ankles elsewhere and its tolerance is looser.
    for (name, tolerance) in [
        ("01_01.bvh", 0.03),
        ("Boxing_Toes.bvh", 0.05),
        ("test_mocapbank.bvh", 0.08),
    ] {
        for p in [default, long_legs] {
            let err = ankle_height_error(name, &p);
            println!(
                "{name} leg_length {}: max ankle height error {err:.4} m",
                p.leg_length
            );
            assert!(err < tolerance, "{name}: {err} m");
        }
    }
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn saving_corpus_poses_as_keys_reproduces_the_rotations() {
    for name in ["01_01.bvh", "Boxing_Toes.bvh"] {
        let mut bvh = load(name);
        let rig = bvh::to_rig(&bvh, 1.0).unwrap();
        for f in [1, 400, 1234] {
            let pose = rig.pose(&bvh, f).unwrap();
            save_key_bvh(&mut bvh, &rig, f, &pose).unwrap();
            let again = rig.pose(&bvh, f).unwrap();
            assert!(
                again.max_rotation_difference(&pose) < 1e-3,
                "{name} frame {f}"
            );
            let d = again
                .translations
                .iter()
                .zip(&pose.translations)
                .map(|(a, b)| a.distance(*b))
                .fold(0.0, f32::max);
            assert!(d < 1e-3, "{name} frame {f}: {d}");
        }
        let n = bvh.frame_count;
        let first = rig.pose(&bvh, 0).unwrap();
        save_key_bvh(&mut bvh, &rig, n, &first).unwrap();
        assert_eq!(bvh.frame_count, n + 1);
        assert_eq!(
            bvh::parse(bvh::write(&bvh).unwrap().as_bytes()).unwrap(),
            bvh,
            "{name} edited clip round trip"
        );
    }
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn eq10_and_euler_conversions_round_trip() {
    let window = Vec2::new(1280.0, 720.0);
    let eq = Eq10::trackball(window);
    let literal = Eq10 {
        form: Eq10Form::Ratio,
        influence: Vec3::new(0.3, 0.5, 0.7),
        gain: Vec3::ONE,
        window,
    };
    for i in -8..=8 {
        for j in -8..=8 {
            let drag = Vec2::new(i as f32 * 70.0, j as f32 * 40.0);
            let back = eq.drag_for_angles(eq.angles(drag)).unwrap();
            assert!((back - drag).length() < 1e-2, "{drag} -> {back}");
            // The literal ratio only fixes the drag's direction, and only through an angle
            // that is not clamped at ±90°.
            let angles = literal.angles(drag);
            match literal.drag_for_angles(angles) {
                Some(dir) => assert!(
                    (literal.angles(dir) - angles).abs().max_element() < 1e-3,
                    "{drag}"
                ),
                None => assert!(
                    angles.abs().min_element() > std::f32::consts::FRAC_PI_2 - 1e-3
                        || angles == Vec3::ZERO,
                    "{drag}: {angles}"
                ),
            }
        }
    }
    // Every corpus rotation (in its own channel order) survives rotation → Euler → rotation.
    for name in FILES {
        let bvh = load(name);
        let rig = bvh::to_rig(&bvh, 1.0).unwrap();
        for f in (0..bvh.frame_count).step_by(97) {
            for q in rig.pose(&bvh, f).unwrap().rotations {
                for order in EulerOrder::ALL {
                    let back = order.to_quat(order.to_euler(q));
                    assert!(
                        (back - q).length().min((back + q).length()) < 1e-5,
                        "{name} {order:?}"
                    );
                }
            }
        }
    }
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn plausibility_flags_a_hyperextended_knee_and_passes_rest_and_real_motion_ranges() {
    let target = prototype::skeleton(&Proportions::default());
    let (table, settings) = (LimitTable::humanoid(), PlausibilitySettings::default());
    assert!(check_pose(&target, &target.rest_pose(), &table, &settings).is_plausible());
    let knee = target.find("RightLeg").unwrap();
    let mut hyper = target.rest_pose();
    hyper.rotations[knee] = Quat::from_rotation_x(-25f32.to_radians());
    let report = check_pose(&target, &hyper, &table, &settings);
    let rom = |r: &bevy_walkthrough::rig::plausibility::JointReport| {
        r.issues
            .iter()
            .any(|i| matches!(i, Issue::RangeOfMotion { .. }))
    };
    assert!(rom(&report.joints[knee]) && !report.is_plausible());
    // A hyper-extended knee on a real retargeted frame is flagged too; the frame itself is not.
    let bvh = load("01_01.bvh");
    let rig = bvh::to_rig(&bvh, 1.0).unwrap();
    let r = Retargeter::new(
        &rig.skeleton,
        &target,
        BoneMap::auto(&rig.skeleton, &target),
        RetargetOptions::default(),
    );
    let clip = r.clip(&rig.clip(&bvh));
    let mut frame = clip.poses[200].clone();
    assert!(!rom(
        &check_pose(&target, &frame, &table, &settings).joints[knee]
    ));
    frame.rotations[knee] = Quat::from_rotation_x(-25f32.to_radians());
    assert!(rom(
        &check_pose(&target, &frame, &table, &settings).joints[knee]
    ));
    // The default ranges accept real mocap: no range-of-motion issue on the retargeted corpus.
    for name in ["01_01.bvh", "Boxing_Toes.bvh", "test_mocapbank.bvh"] {
        let bvh = load(name);
        let rig = bvh::to_rig(&bvh, 1.0).unwrap();
        let r = Retargeter::new(
            &rig.skeleton,
            &target,
            BoneMap::auto(&rig.skeleton, &target),
            RetargetOptions::default(),
        );
        let reports = check_clip(&target, &r.clip(&rig.clip(&bvh)), &table, &settings);
        let rom_frames = reports
            .iter()
            .filter(|rep| rep.joints.iter().any(rom))
            .count();
        let plausible = reports.iter().filter(|rep| rep.is_plausible()).count();
        println!(
            "{name}: {plausible}/{} frames plausible, {rom_frames} with a range-of-motion issue",
            reports.len()
        );
        assert!(
            rom_frames * 100 <= reports.len(),
            "{name}: {rom_frames} frames out of range"
        );
    }
}

/// Parses without panicking; a result must be a consistent clip.
fn parse_quietly(bytes: &[u8]) -> Result<Bvh, BvhError> {
    let result = bvh::parse(bytes);
    if let Ok(b) = &result {
        assert_eq!(b.frames.len(), b.frame_count * b.channel_count());
    }
    result
}

/// Bytes up to the start of the motion rows (plus a little), for dense sampling.
fn header_len(bytes: &[u8]) -> usize {
    let text = String::from_utf8_lossy(bytes);
    text.find("Frame Time")
        .map_or(bytes.len(), |i| (i + 400).min(bytes.len()))
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn truncated_corpus_files_never_panic() {
    for name in FILES {
        let bytes = read(name);
        let full = parse_quietly(&bytes).unwrap();
        let header = header_len(&bytes);
        let sparse = (bytes.len() - header) / 150 + 1;
        let cuts = (0..header).chain((header..bytes.len()).step_by(sparse.max(1)));
        for cut in cuts {
            match parse_quietly(&bytes[..cut]) {
                Ok(b) => assert!(b.frame_count <= full.frame_count, "{name} cut at {cut}"),
                Err(e) => assert!(!e.to_string().is_empty()),
            }
        }
        // Cutting inside the last row is a truncated frame, never a silent short frame.
        let last_row = bytes[..bytes.len() - 2]
            .iter()
            .rposition(|&b| b == b'\n')
            .unwrap()
            + 1;
        let mid = last_row + (bytes.len() - last_row) / 2;
        let cut_at_space = (mid..bytes.len())
            .find(|&i| bytes[i] == b' ' || bytes[i] == b'\t')
            .unwrap_or(mid);
        assert!(
            matches!(
                parse_quietly(&bytes[..cut_at_space]),
                Err(BvhError::TruncatedFrame { .. })
            ),
            "{name}"
        );
    }
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn bit_flipped_corpus_files_never_panic() {
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    for name in FILES {
        let bytes = read(name);
        let head = &bytes[..(header_len(&bytes) + 20_000).min(bytes.len())];
        let mut copy = head.to_vec();
        for _ in 0..3000 {
            let at = (next() % copy.len() as u64) as usize;
            let bit = 1u8 << (next() % 8);
            copy[at] ^= bit;
            let _ = parse_quietly(&copy);
            copy[at] ^= bit;
        }
        // Structural characters dropped in anywhere.
        for _ in 0..1000 {
            let at = (next() % copy.len() as u64) as usize;
            let old = copy[at];
            copy[at] = b"{}\n.-e#\0 9"[(next() % 10) as usize];
            let _ = parse_quietly(&copy);
            copy[at] = old;
        }
        let mut whole = bytes.clone();
        for _ in 0..20 {
            let at = (next() % whole.len() as u64) as usize;
            whole[at] ^= 1 << (next() % 8);
            let _ = parse_quietly(&whole);
        }
    }
}
