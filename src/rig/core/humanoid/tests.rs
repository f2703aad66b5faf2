//! One skeleton per naming convention (CMU, Mixamo, VRM, Blender, 3ds Max Biped, Unreal,
//! unnamed), built on the prototype's rest positions with each convention's hierarchy and
//! extra joints, each checked joint by joint against the canonical name it should get.

use glam::{Quat, Vec3};

use super::super::prototype::{self, JOINT_NAMES, Proportions};
use super::super::skeleton::{Joint, JointTransform, Skeleton};
use super::*;

/// A skeleton written as `(name, parent, model position)` rows, with the expected
/// canonical name of each joint.
#[derive(Default)]
struct Build {
    rows: Vec<(String, Option<usize>, Vec3)>,
    truth: Vec<(usize, &'static str)>,
}

impl Build {
    fn add(&mut self, name: &str, parent: Option<usize>, at: Vec3) -> usize {
        self.rows.push((name.to_owned(), parent, at));
        self.rows.len() - 1
    }

    /// Adds a joint that should read as `canonical`.
    fn body(
        &mut self,
        name: &str,
        parent: Option<usize>,
        at: Vec3,
        canonical: &'static str,
    ) -> usize {
        let j = self.add(name, parent, at);
        self.truth.push((j, canonical));
        j
    }

    fn skeleton(&self) -> Skeleton {
        let joints = self
            .rows
            .iter()
            .map(|(name, parent, at)| {
                let local = parent.map_or(*at, |p| *at - self.rows[p].2);
                Joint::new(
                    name.clone(),
                    *parent,
                    JointTransform::from_translation(local),
                )
            })
            .collect();
        Skeleton::new(joints).unwrap()
    }

    fn check(&self) -> Humanoid {
        let h = analyse(&self.skeleton());
        assert_eq!(h.structure, Ok(()), "not read as a humanoid");
        for &(j, want) in &self.truth {
            assert_eq!(
                h.joints[j].canonical,
                Some(want),
                "{} should be {want}",
                self.rows[j].0
            );
        }
        assert_eq!(h.core_missing(), Vec::<&str>::new());
        h
    }
}

/// Prototype rest position of a canonical joint.
fn p(canonical: &str) -> Vec3 {
    let s = prototype::skeleton(&Proportions::default());
    s.model_positions(&s.rest_pose())[s.find(canonical).unwrap()]
}

const H: f32 = 1.75;

/// Five fingers of three joints (plus an end when `ends`) hanging off `hand`, pointing along
/// `dir` (the arm's direction).
fn fingers(b: &mut Build, hand: usize, dir: Vec3, names: impl Fn(&str, usize) -> String) {
    let at = b.rows[hand].2;
    for (f, z) in ["Thumb", "Index", "Middle", "Ring", "Pinky"]
        .iter()
        .zip([0.03, 0.015, 0.0, -0.015, -0.03])
    {
        let mut parent = hand;
        let mut x = at + dir * 0.04 * H + Vec3::Z * z * H;
        for k in 1..=3 {
            parent = b.add(&names(f, k), Some(parent), x);
            x += dir * 0.02 * H;
        }
    }
}

/// Maps a left-side position to its side.
type Mirror = fn(Vec3) -> Vec3;

/// Left and right: `(side letter, mirror of a left position)`.
fn sides() -> [(&'static str, Mirror); 2] {
    [("L", |v| v), ("R", |v| Vec3::new(-v.x, v.y, v.z))]
}

fn full(letter: &str) -> &'static str {
    if letter == "L" { "Left" } else { "Right" }
}

fn canon(letter: &str, part: &str) -> &'static str {
    let name = format!("{}{part}", full(letter));
    JOINT_NAMES.iter().copied().find(|n| *n == name).unwrap()
}

#[test]
fn cmu_prototype_reads_as_its_own_names() {
    let proto = prototype::skeleton(&Proportions::default());
    let h = analyse(&proto);
    assert_eq!(h.structure, Ok(()));
    let want: Vec<_> = JOINT_NAMES.iter().map(|n| Some(*n)).collect();
    assert_eq!(h.canonical(), want);
    for c in CORE {
        let r = h.joints[proto.find(c).unwrap()];
        assert_eq!(
            (r.how, r.confidence),
            (Some(MatchKind::NameAndStructure), 1.0),
            "{c}"
        );
    }
    assert!(h.forward.dot(Vec3::Z) > 0.99, "{}", h.forward);
}

#[test]
fn unnamed_joints_map_by_structure() {
    let proto = prototype::skeleton(&Proportions::default());
    let mut joints = proto.joints().to_vec();
    for (i, j) in joints.iter_mut().enumerate() {
        j.name = format!("GltfNode{}", i + 2);
    }
    let h = analyse(&Skeleton::new(joints).unwrap());
    assert_eq!(h.structure, Ok(()));
    for (j, name) in JOINT_NAMES.iter().enumerate() {
        let structural = !name.contains("Finger") && !name.contains("Thumb");
        if structural {
            assert_eq!(h.joints[j].canonical, Some(*name), "joint {j}");
            assert_eq!(h.joints[j].how, Some(MatchKind::Structure));
        }
    }
    assert_eq!(h.core_mapped(), CORE.len());
}

#[test]
fn mixamo_with_fingers_maps() {
    let mut b = Build::default();
    let n = |s: &str| format!("mixamorig:{s}");
    let hips = b.body(&n("Hips"), None, p("Hips"), "Hips");
    let s0 = b.body(
        &n("Spine"),
        Some(hips),
        p("Hips") + Vec3::Y * 0.06 * H,
        "LowerBack",
    );
    let s1 = b.body(&n("Spine1"), Some(s0), p("Spine"), "Spine");
    let s2 = b.body(&n("Spine2"), Some(s1), p("Spine1"), "Spine1");
    let neck = b.body(&n("Neck"), Some(s2), p("Neck1"), "Neck");
    let head = b.body(&n("Head"), Some(neck), p("Head"), "Head");
    b.body(&n("HeadTop_End"), Some(head), p("Head_End"), "Head_End");
    for (l, m) in sides() {
        let side = full(l);
        let sh = b.body(
            &n(&format!("{side}Shoulder")),
            Some(s2),
            m(p("LeftArm") - Vec3::X * 0.12),
            canon(l, "Shoulder"),
        );
        let arm = b.body(
            &n(&format!("{side}Arm")),
            Some(sh),
            m(p("LeftArm")),
            canon(l, "Arm"),
        );
        let fore = b.body(
            &n(&format!("{side}ForeArm")),
            Some(arm),
            m(p("LeftForeArm")),
            canon(l, "ForeArm"),
        );
        let hand = b.body(
            &n(&format!("{side}Hand")),
            Some(fore),
            m(p("LeftHand")),
            canon(l, "Hand"),
        );
        fingers(&mut b, hand, m(Vec3::X), |f, k| {
            n(&format!("{side}Hand{f}{k}"))
        });
        let up = b.body(
            &n(&format!("{side}UpLeg")),
            Some(hips),
            m(p("LeftUpLeg")),
            canon(l, "UpLeg"),
        );
        let leg = b.body(
            &n(&format!("{side}Leg")),
            Some(up),
            m(p("LeftLeg")),
            canon(l, "Leg"),
        );
        let foot = b.body(
            &n(&format!("{side}Foot")),
            Some(leg),
            m(p("LeftFoot")),
            canon(l, "Foot"),
        );
        let toe = b.body(
            &n(&format!("{side}ToeBase")),
            Some(foot),
            m(p("LeftToeBase")),
            canon(l, "ToeBase"),
        );
        b.add(
            &n(&format!("{side}Toe_End")),
            Some(toe),
            m(p("LeftToeBase_End")),
        );
    }
    let h = b.check();
    let thumb = b
        .rows
        .iter()
        .position(|r| r.0 == "mixamorig:LeftHandThumb1")
        .unwrap();
    assert_eq!(
        h.joints[thumb].canonical,
        Some("LThumb"),
        "fingers keep their table name"
    );
}

/// The VRM bone set in an A-pose, with hair strands, eyes and bust bones as extras.
#[test]
fn vrm_in_a_pose_with_hair_maps() {
    let mut b = Build::default();
    let n = |s: &str| format!("J_Bip_{s}");
    let hips = b.body(&n("C_Hips"), None, p("Hips"), "Hips");
    let spine = b.body(
        &n("C_Spine"),
        Some(hips),
        p("Hips") + Vec3::Y * 0.05 * H,
        "LowerBack",
    );
    let chest = b.body(&n("C_Chest"), Some(spine), p("Spine"), "Spine");
    let upper = b.body(&n("C_UpperChest"), Some(chest), p("Spine1"), "Spine1");
    let neck = b.body(&n("C_Neck"), Some(upper), p("Neck1"), "Neck");
    let head = b.body(&n("C_Head"), Some(neck), p("Head"), "Head");
    for (l, m) in sides() {
        b.add(
            &format!("J_Adj_{l}_FaceEye"),
            Some(head),
            m(p("Head") + Vec3::new(0.02, 0.05, 0.05) * H),
        );
        let mut hair = head;
        for k in 1..=4 {
            let at = p("Head") + Vec3::new(0.05, 0.08 - 0.06 * k as f32, -0.05) * H;
            hair = b.add(&format!("J_Sec_Hair{l}_0{k}"), Some(hair), m(at));
        }
        let bust = b.add(
            &format!("J_Sec_{l}_Bust1"),
            Some(upper),
            m(p("Spine") + Vec3::new(0.05, 0.03, 0.06) * H),
        );
        b.add(
            &format!("J_Sec_{l}_Bust2"),
            Some(bust),
            m(p("Spine") + Vec3::new(0.05, 0.03, 0.1) * H),
        );
        // Arms 35° down from the T-pose about the shoulder.
        let shoulder = p("LeftArm");
        let down = |v: Vec3| shoulder + Quat::from_rotation_z(-35f32.to_radians()) * (v - shoulder);
        let sh = b.body(
            &n(&format!("{l}_Shoulder")),
            Some(upper),
            m(p("LeftArm") - Vec3::X * 0.1),
            canon(l, "Shoulder"),
        );
        let arm = b.body(
            &n(&format!("{l}_UpperArm")),
            Some(sh),
            m(shoulder),
            canon(l, "Arm"),
        );
        let fore = b.body(
            &n(&format!("{l}_LowerArm")),
            Some(arm),
            m(down(p("LeftForeArm"))),
            canon(l, "ForeArm"),
        );
        let hand = b.body(
            &n(&format!("{l}_Hand")),
            Some(fore),
            m(down(p("LeftHand"))),
            canon(l, "Hand"),
        );
        let dir = Quat::from_rotation_z(-35f32.to_radians()) * Vec3::X;
        fingers(&mut b, hand, m(dir), |f, k| n(&format!("{l}_{f}{k}")));
        let up = b.body(
            &n(&format!("{l}_UpperLeg")),
            Some(hips),
            m(p("LeftUpLeg")),
            canon(l, "UpLeg"),
        );
        let leg = b.body(
            &n(&format!("{l}_LowerLeg")),
            Some(up),
            m(p("LeftLeg")),
            canon(l, "Leg"),
        );
        let foot = b.body(
            &n(&format!("{l}_Foot")),
            Some(leg),
            m(p("LeftFoot")),
            canon(l, "Foot"),
        );
        b.body(
            &n(&format!("{l}_ToeBase")),
            Some(foot),
            m(p("LeftToeBase")),
            canon(l, "ToeBase"),
        );
    }
    b.check();
}

/// Blender's Rigify metarig: the pelvis bone is `spine`, the neck and head `spine.004`–`.006`.
#[test]
fn blender_metarig_maps() {
    let mut b = Build::default();
    let hips = b.body("spine", None, p("Hips"), "Hips");
    let s1 = b.body(
        "spine.001",
        Some(hips),
        p("Hips") + Vec3::Y * 0.06 * H,
        "LowerBack",
    );
    let s2 = b.body("spine.002", Some(s1), p("Spine"), "Spine");
    let s3 = b.body("spine.003", Some(s2), p("Spine1"), "Spine1");
    let s4 = b.body("spine.004", Some(s3), p("Neck1"), "Neck");
    let s5 = b.body(
        "spine.005",
        Some(s4),
        p("Neck1") + Vec3::Y * 0.02 * H,
        "Neck1",
    );
    b.body("spine.006", Some(s5), p("Head"), "Head");
    for (l, m) in sides() {
        b.add(
            &format!("breast.{l}"),
            Some(s2),
            m(p("Spine") + Vec3::new(0.05, 0.02, 0.05) * H),
        );
        let sh = b.body(
            &format!("shoulder.{l}"),
            Some(s3),
            m(p("Spine1") + Vec3::new(0.01, 0.0, 0.02) * H),
            canon(l, "Shoulder"),
        );
        let arm = b.body(
            &format!("upper_arm.{l}"),
            Some(sh),
            m(p("LeftArm")),
            canon(l, "Arm"),
        );
        let fore = b.body(
            &format!("forearm.{l}"),
            Some(arm),
            m(p("LeftForeArm")),
            canon(l, "ForeArm"),
        );
        let hand = b.body(
            &format!("hand.{l}"),
            Some(fore),
            m(p("LeftHand")),
            canon(l, "Hand"),
        );
        fingers(&mut b, hand, m(Vec3::X), |f, k| {
            format!("f_{}.0{k}.{l}", f.to_lowercase())
        });
        let up = b.body(
            &format!("thigh.{l}"),
            Some(hips),
            m(p("LeftUpLeg")),
            canon(l, "UpLeg"),
        );
        let leg = b.body(
            &format!("shin.{l}"),
            Some(up),
            m(p("LeftLeg")),
            canon(l, "Leg"),
        );
        let foot = b.body(
            &format!("foot.{l}"),
            Some(leg),
            m(p("LeftFoot")),
            canon(l, "Foot"),
        );
        b.body(
            &format!("toe.{l}"),
            Some(foot),
            m(p("LeftToeBase")),
            canon(l, "ToeBase"),
        );
        b.add(
            &format!("heel.02.{l}"),
            Some(foot),
            m(p("LeftFoot") + Vec3::new(0.0, -0.03, -0.03) * H),
        );
    }
    let h = b.check();
    let neck = b.rows.iter().position(|r| r.0 == "spine.004").unwrap();
    assert!(
        h.joints[neck].name_disagrees,
        "spine.004 says spine, is the neck"
    );
}

/// 3ds Max Biped: thighs hang from `Bip01 Spine`, clavicles from `Bip01 Neck`.
#[test]
fn max_biped_maps() {
    let mut b = Build::default();
    let n = |s: &str| format!("Bip01 {s}");
    let root = b.add("Bip01", None, p("Hips"));
    let pelvis = b.body(&n("Pelvis"), Some(root), p("Hips"), "Hips");
    let spine = b.body(
        &n("Spine"),
        Some(pelvis),
        p("Hips") + Vec3::Y * 0.02 * H,
        "LowerBack",
    );
    let s1 = b.body(&n("Spine1"), Some(spine), p("Spine"), "Spine");
    let s2 = b.body(&n("Spine2"), Some(s1), p("Spine1"), "Spine1");
    let neck = b.body(&n("Neck"), Some(s2), p("Neck1"), "Neck");
    let head = b.body(&n("Head"), Some(neck), p("Head"), "Head");
    b.body(&n("HeadNub"), Some(head), p("Head_End"), "Head_End");
    for (l, m) in sides() {
        let s = |part: &str| n(&format!("{l} {part}"));
        let cl = b.body(
            &s("Clavicle"),
            Some(neck),
            m(p("Neck1") + Vec3::new(0.02, -0.01, 0.0) * H),
            canon(l, "Shoulder"),
        );
        let arm = b.body(&s("UpperArm"), Some(cl), m(p("LeftArm")), canon(l, "Arm"));
        let fore = b.body(
            &s("Forearm"),
            Some(arm),
            m(p("LeftForeArm")),
            canon(l, "ForeArm"),
        );
        b.add(
            &s("ForeTwist"),
            Some(fore),
            m((p("LeftForeArm") + p("LeftHand")) / 2.0),
        );
        let hand = b.body(&s("Hand"), Some(fore), m(p("LeftHand")), canon(l, "Hand"));
        fingers(&mut b, hand, m(Vec3::X), |f, k| {
            s(&format!("Finger{}{k}", f.len()))
        });
        let up = b.body(
            &s("Thigh"),
            Some(spine),
            m(p("LeftUpLeg")),
            canon(l, "UpLeg"),
        );
        let leg = b.body(&s("Calf"), Some(up), m(p("LeftLeg")), canon(l, "Leg"));
        let foot = b.body(&s("Foot"), Some(leg), m(p("LeftFoot")), canon(l, "Foot"));
        let toe = b.body(
            &s("Toe0"),
            Some(foot),
            m(p("LeftToeBase")),
            canon(l, "ToeBase"),
        );
        b.add(&s("Toe0Nub"), Some(toe), m(p("LeftToeBase_End")));
    }
    b.check();
}

/// The Unreal (UE4) mannequin: a ground root, twist bones and IK helper chains.
#[test]
fn unreal_mannequin_with_twist_and_ik_bones_maps() {
    let mut b = Build::default();
    let root = b.add("root", None, Vec3::ZERO);
    let pelvis = b.body("pelvis", Some(root), p("Hips"), "Hips");
    let s1 = b.body(
        "spine_01",
        Some(pelvis),
        p("Hips") + Vec3::Y * 0.05 * H,
        "LowerBack",
    );
    let s2 = b.body("spine_02", Some(s1), p("Spine"), "Spine");
    let s3 = b.body("spine_03", Some(s2), p("Spine1"), "Spine1");
    let neck = b.body("neck_01", Some(s3), p("Neck1"), "Neck");
    b.body("head", Some(neck), p("Head"), "Head");
    let ik_feet = b.add("ik_foot_root", Some(root), Vec3::ZERO);
    let ik_hands = b.add("ik_hand_root", Some(root), Vec3::ZERO);
    let gun = b.add("ik_hand_gun", Some(ik_hands), p("RightHand"));
    for (l, m) in sides() {
        let s = |part: &str| format!("{part}_{}", l.to_lowercase());
        b.add(&s("ik_foot"), Some(ik_feet), m(p("LeftFoot")));
        b.add(&s("ik_hand"), Some(gun), m(p("LeftHand")));
        let cl = b.body(
            &s("clavicle"),
            Some(s3),
            m(p("Spine1") + Vec3::new(0.02, 0.02, 0.0) * H),
            canon(l, "Shoulder"),
        );
        let arm = b.body(&s("upperarm"), Some(cl), m(p("LeftArm")), canon(l, "Arm"));
        b.add(
            &s("upperarm_twist_01"),
            Some(arm),
            m((p("LeftArm") + p("LeftForeArm")) / 2.0),
        );
        let fore = b.body(
            &s("lowerarm"),
            Some(arm),
            m(p("LeftForeArm")),
            canon(l, "ForeArm"),
        );
        b.add(
            &s("lowerarm_twist_01"),
            Some(fore),
            m((p("LeftForeArm") + p("LeftHand")) / 2.0),
        );
        let hand = b.body(&s("hand"), Some(fore), m(p("LeftHand")), canon(l, "Hand"));
        fingers(&mut b, hand, m(Vec3::X), |f, k| {
            s(&format!("{}_0{k}", f.to_lowercase()))
        });
        let up = b.body(
            &s("thigh"),
            Some(pelvis),
            m(p("LeftUpLeg")),
            canon(l, "UpLeg"),
        );
        b.add(
            &s("thigh_twist_01"),
            Some(up),
            m((p("LeftUpLeg") + p("LeftLeg")) / 2.0),
        );
        let leg = b.body(&s("calf"), Some(up), m(p("LeftLeg")), canon(l, "Leg"));
        b.add(
            &s("calf_twist_01"),
            Some(leg),
            m((p("LeftLeg") + p("LeftFoot")) / 2.0),
        );
        let foot = b.body(&s("foot"), Some(leg), m(p("LeftFoot")), canon(l, "Foot"));
        b.body(
            &s("ball"),
            Some(foot),
            m(p("LeftToeBase")),
            canon(l, "ToeBase"),
        );
    }
    b.check();
}

#[test]
fn a_rig_facing_backwards_keeps_its_sides() {
    let proto = prototype::skeleton(&Proportions::default());
    let mut joints = proto.joints().to_vec();
    let turn = Quat::from_rotation_y(std::f32::consts::PI);
    for j in joints.iter_mut() {
        j.rest.translation = turn * j.rest.translation;
        j.name = "joint".into();
    }
    let h = analyse(&Skeleton::new(joints).unwrap());
    assert!(h.forward.dot(Vec3::NEG_Z) > 0.99, "{}", h.forward);
    let left = proto.find("LeftFoot").unwrap();
    assert_eq!(
        h.joints[left].canonical,
        Some("LeftFoot"),
        "the anatomical left"
    );
}

#[test]
fn non_humanoids_say_why() {
    let t = JointTransform::from_translation;
    let j = |name: &str, parent: Option<usize>, at: Vec3| Joint::new(name, parent, t(at));
    // A four-legged body: spine along +Z, legs hanging down at both ends, head forward.
    let mut b = Build::default();
    let hips = b.add("hips", None, Vec3::new(0.0, 1.0, 0.0));
    let chest = b.add("chest", Some(hips), Vec3::new(0.0, 1.0, 1.0));
    b.add("head", Some(chest), Vec3::new(0.0, 1.3, 1.4));
    for (at, name) in [(hips, "hind"), (chest, "front")] {
        for x in [-0.2f32, 0.2] {
            let base = b.rows[at].2 + Vec3::X * x;
            let a = b.add(&format!("{name}{x}"), Some(at), base);
            let k = b.add(&format!("{name}{x}knee"), Some(a), base - Vec3::Y * 0.5);
            b.add(&format!("{name}{x}paw"), Some(k), base - Vec3::Y * 0.95);
        }
    }
    let quadruped = analyse(&b.skeleton());
    assert!(
        matches!(quadruped.structure, Err(NotHumanoid::NotUpright { spine_deg, legs_deg, .. })
                if (89.0..91.0).contains(&spine_deg) && (80.0..100.0).contains(&legs_deg)),
        "{:?}",
        quadruped.structure
    );
    let bone = Skeleton::new(vec![
        j("Bone", None, Vec3::ZERO),
        j("Bone.001", Some(0), Vec3::Y),
    ])
    .unwrap();
    assert_eq!(analyse(&bone).structure, Err(NotHumanoid::Degenerate(2)));
    let snake = Skeleton::new(
        (0..8usize)
            .map(|i| j("s", i.checked_sub(1), Vec3::Z))
            .collect(),
    )
    .unwrap();
    assert_eq!(analyse(&snake).structure, Err(NotHumanoid::NoLimbs(8)));
}

#[test]
fn biovision_names_still_map_without_a_body() {
    // A leg alone is not a humanoid; its names still map through the convention table.
    let t = JointTransform::from_translation;
    let s = Skeleton::new(vec![
        Joint::new("Hips", None, t(Vec3::Y)),
        Joint::new("LeftHip", Some(0), t(Vec3::X * 0.1)),
        Joint::new("LeftKnee", Some(1), t(Vec3::NEG_Y * 0.4)),
    ])
    .unwrap();
    let h = analyse(&s);
    assert!(h.structure.is_err());
    assert_eq!(
        h.canonical(),
        vec![Some("Hips"), Some("LeftUpLeg"), Some("LeftLeg")]
    );
    assert_eq!(h.joints[2].how, Some(MatchKind::Name));
}

/// A short spine (the arms on the joint above the hips), no neck, and a tail: what is there
/// maps, the missing joints are reported.
#[test]
fn a_tailed_rig_without_neck_or_mid_spine_maps_what_it_has() {
    let mut b = Build::default();
    let hips = b.body("pelvis", None, p("Hips"), "Hips");
    let chest = b.body("chest", Some(hips), p("Spine1"), "Spine1");
    let head = b.body("head", Some(chest), p("Head"), "Head");
    b.body("head_end", Some(head), p("Head_End"), "Head_End");
    let mut tail = hips;
    for k in 1..=4 {
        let at = p("Hips") + Vec3::new(0.0, -0.04, -0.08) * H * k as f32;
        tail = b.add(&format!("tail{k}"), Some(tail), at);
    }
    for (l, m) in sides() {
        let s = |part: &str| format!("{part}_{l}");
        let arm = b.body(&s("arm"), Some(chest), m(p("LeftArm")), canon(l, "Arm"));
        let fore = b.body(
            &s("elbow"),
            Some(arm),
            m(p("LeftForeArm")),
            canon(l, "ForeArm"),
        );
        b.body(&s("wrist"), Some(fore), m(p("LeftHand")), canon(l, "Hand"));
        let up = b.body(
            &s("thigh"),
            Some(hips),
            m(p("LeftUpLeg")),
            canon(l, "UpLeg"),
        );
        let leg = b.body(&s("knee"), Some(up), m(p("LeftLeg")), canon(l, "Leg"));
        b.body(&s("ankle"), Some(leg), m(p("LeftFoot")), canon(l, "Foot"));
    }
    let h = analyse(&b.skeleton());
    assert_eq!(h.structure, Ok(()));
    for &(j, want) in &b.truth {
        assert_eq!(h.joints[j].canonical, Some(want), "{}", b.rows[j].0);
    }
    assert_eq!(h.core_missing(), ["Spine", "Neck"]);
    assert!(
        h.joints[tail].canonical.is_none(),
        "the tail stays unmapped"
    );
}

/// Random trees (a seeded generator: any parent before the child, random offsets, repeated
/// points, NaN-free) never panic, and oversized skeletons are refused before any search.
#[test]
fn arbitrary_skeletons_never_panic_and_huge_ones_are_refused() {
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    for case in 0..200 {
        let n = 1 + (next() % 300) as usize;
        let joints = (0..n)
            .map(|i| {
                let parent = (i > 0).then(|| (next() % i as u64) as usize);
                let mut r = |k: u64| ((next() >> k) % 2001) as f32 / 1000.0 - 1.0;
                let offset = if case % 5 == 0 {
                    Vec3::ZERO
                } else {
                    Vec3::new(r(1), r(2), r(3))
                };
                Joint::new(
                    format!("j{i}"),
                    parent,
                    JointTransform::from_translation(offset),
                )
            })
            .collect();
        let s = Skeleton::new(joints).unwrap();
        let h = analyse(&s);
        assert_eq!(h.joints.len(), n);
        assert!(h.joints.iter().all(|j| (0.0..=1.0).contains(&j.confidence)));
    }
    // A complete binary tree of 4095 joints: every joint a mirrored pair.
    let joints = (0..4095usize)
        .map(|i| {
            let parent = i.checked_sub(1).map(|p| p / 2);
            let side = if i % 2 == 1 { -1.0 } else { 1.0 };
            Joint::new(
                "n",
                parent,
                JointTransform::from_translation(Vec3::new(side * 0.3, -0.5, 0.0)),
            )
        })
        .collect();
    let tree = analyse(&Skeleton::new(joints).unwrap());
    assert_eq!(tree.joints.len(), 4095);
    let chain = (0..MAX + 1)
        .map(|i| {
            Joint::new(
                "c",
                i.checked_sub(1),
                JointTransform::from_translation(Vec3::Y),
            )
        })
        .collect();
    let long = analyse(&Skeleton::new(chain).unwrap());
    assert_eq!(long.structure, Err(NotHumanoid::TooMany(MAX + 1)));
}

const MAX: usize = super::structure::MAX_JOINTS;

#[test]
fn a_hundred_thousand_named_joints_are_read_by_name_without_a_search() {
    let joints = (0..100_000usize)
        .map(|i| {
            let name = if i % 2 == 0 { "LeftArm" } else { "Hips" };
            Joint::new(
                name,
                i.checked_sub(1),
                JointTransform::from_translation(Vec3::Y),
            )
        })
        .collect();
    let h = analyse(&Skeleton::new(joints).unwrap());
    assert_eq!(h.structure, Err(NotHumanoid::TooMany(100_000)));
    assert_eq!(
        (h.find("LeftArm"), h.find("Hips")),
        (Some(0), Some(1)),
        "first of each name"
    );
}
