//! The motion library on any humanoid rig: the structural mapping on real skeletons (the
//! shipped and corpus BVH files, the corpus glTF rigs), the `BoneMapReport`, and the report
//! of a clip that cannot play.

use std::f32::consts::FRAC_PI_2;
use std::path::Path;

use bevy::prelude::*;
use bevy::world_serialization::WorldAssetRoot;
use bevy_walkthrough::rig::bvh::{convert::to_rig, parse};
use bevy_walkthrough::rig::humanoid::{CORE, MatchKind, analyse};
use bevy_walkthrough::rig::retarget::{canonical_name, detect_convention};
use bevy_walkthrough::rig::skeleton::Skeleton;
use bevy_walkthrough::rig::{
    BoneMapReport, CharacterMotions, GltfRig, MotionLibrary, MotionUnplayable, PrototypeCharacter,
    Rig, gltf_skin,
};

use super::in_app::{foot_heights, joint_entity, play, rig_app, rotation_of};
use crate::app::run_until;

fn assets() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets")
}

fn bvh_skeleton(path: &Path) -> Skeleton {
    let bvh = parse(&std::fs::read(path).unwrap()).unwrap();
    to_rig(&bvh, 1.0).unwrap().skeleton
}

/// The spine slots, which a name table fills by count (Biovision `Ab`, `Chest`, `Chest2`)
/// and the structure by where the arms attach (the chest is `Spine1`).
const SPINE: [&str; 3] = ["LowerBack", "Spine", "Spine1"];

/// Every joint whose name the skeleton's convention table knows gets that name from the
/// structural reading too (spine slots: the same joints, in order), and every core joint is
/// found by structure.
fn structure_agrees_with_names(skeleton: &Skeleton, what: &str) {
    let h = analyse(skeleton);
    assert_eq!(h.structure, Ok(()), "{what}");
    let names: Vec<&str> = skeleton.joints().iter().map(|j| j.name.as_str()).collect();
    let convention = detect_convention(&names);
    let (mut by_table, mut by_shape) = (Vec::new(), Vec::new());
    for (j, name) in names.iter().enumerate() {
        match canonical_name(convention, name) {
            Some(want) if SPINE.contains(&want) => {
                by_table.push(j);
                by_shape.extend(
                    h.joints[j]
                        .canonical
                        .filter(|c| SPINE.contains(c))
                        .map(|_| j),
                );
            }
            Some(want) => assert_eq!(h.joints[j].canonical, Some(want), "{what}: {name}"),
            None => {}
        }
    }
    assert_eq!(by_table, by_shape, "{what}: the spine joints");
    for c in CORE.iter().filter(|c| !SPINE.contains(c)) {
        let j = h.find(c).unwrap_or_else(|| panic!("{what}: no {c}"));
        assert_eq!(
            h.joints[j].how,
            Some(MatchKind::NameAndStructure),
            "{what}: {c}"
        );
    }
}

#[test]
fn the_shipped_cmu_clip_reads_the_same_by_shape_and_by_name() {
    structure_agrees_with_names(
        &bvh_skeleton(&assets().join("mocap/cmu_01_01_jumps.bvh")),
        "cmu_01_01_jumps",
    );
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn corpus_bvh_files_read_the_same_by_shape_and_by_name() {
    let dir = crate::corpus::root().join("bvh");
    for file in ["01_01.bvh", "Boxing_Toes.bvh", "test_mocapbank.bvh"] {
        structure_agrees_with_names(&bvh_skeleton(&dir.join(file)), file);
    }
}

/// `(rig file, core joints the structure should find)` for the corpus glTF rigs.
#[test]
#[ignore = "needs ../shared/corpus"]
fn corpus_gltf_rigs_read_as_humanoids_or_say_why_not() {
    let dir = crate::corpus::root().join("gltf");
    let read = |f: &str| {
        let gltf = gltf::Gltf::from_slice(&std::fs::read(dir.join(f)).unwrap()).unwrap();
        analyse(&gltf_skin::skeleton(&gltf.document).unwrap())
    };
    let cesium = read("CesiumMan.glb");
    assert_eq!(cesium.core_missing(), Vec::<&str>::new());
    assert!(
        cesium.forward.dot(Vec3::X) > 0.9,
        "CesiumMan faces +X: {}",
        cesium.forward
    );
    for (file, why) in [
        ("Fox.glb", "does not stand"),
        ("RiggedSimple.glb", "too few"),
        ("SimpleSkin.gltf", "too few"),
    ] {
        let e = read(file).structure.unwrap_err().to_string();
        assert!(e.contains(why), "{file}: {e}");
    }
}

#[test]
fn a_rig_with_ik_feet_and_no_hand_joints_maps_what_it_can() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/rigs/RobotExpressive.glb");
    let gltf = gltf::Gltf::from_slice(&std::fs::read(path).unwrap()).unwrap();
    let skeleton = gltf_skin::skeleton(&gltf.document).unwrap();
    let robot = analyse(&skeleton);
    assert_eq!(robot.structure, Ok(()));
    assert_eq!(
        robot.core_missing(),
        ["LeftHand", "RightHand", "LeftFoot", "RightFoot"]
    );
    let name = |c: &str| skeleton.joints()[robot.find(c).unwrap()].name.as_str();
    let found: Vec<&str> = [
        "Hips",
        "Spine1",
        "Neck",
        "Head",
        "LeftArm",
        "LeftForeArm",
        "RightUpLeg",
        "RightLeg",
    ]
    .map(name)
    .to_vec();
    assert_eq!(
        found,
        [
            "Body",
            "Torso_1",
            "Neck",
            "Head",
            "UpperArmL",
            "LowerArmL",
            "UpperLegR",
            "LowerLegR"
        ]
    );
}

#[derive(Resource, Default)]
struct Unplayable(Vec<MotionUnplayable>);

fn collect(mut seen: MessageReader<MotionUnplayable>, mut out: ResMut<Unplayable>) {
    out.0.extend(seen.read().cloned());
}

#[test]
fn a_clip_that_cannot_play_is_reported_once_saying_why() {
    let mut app = rig_app(&assets());
    app.init_resource::<Unplayable>().add_systems(Last, collect);
    let server = app.world().resource::<AssetServer>().clone();
    app.world_mut()
        .resource_mut::<MotionLibrary>()
        .load("jumps", server.load("mocap/cmu_01_01_jumps.bvh"));
    let fox = app
        .world_mut()
        .spawn((
            WorldAssetRoot(server.load(GltfAssetLabel::Scene(0).from_asset("models/Fox.glb"))),
            GltfRig {
                meters_per_unit: 0.01,
                ..default()
            },
        ))
        .id();
    let human = app.world_mut().spawn(PrototypeCharacter::default()).id();
    run_until(&mut app, 20_000, |w| {
        [fox, human].iter().all(|&c| {
            w.get::<BoneMapReport>(c)
                .is_some_and(|r| r.clip("jumps").is_some())
        })
    });
    for _ in 0..30 {
        app.update();
    }
    // A second clip changes the library: the first is not reported again.
    let clip = app
        .world()
        .resource::<MotionLibrary>()
        .get("jumps")
        .unwrap()
        .clone();
    app.world_mut().resource_mut::<MotionLibrary>().insert(
        "jumps again",
        clip.skeleton.clone(),
        clip.poses.clone(),
    );
    for _ in 0..30 {
        app.update();
    }
    let report = app.world().get::<BoneMapReport>(fox).unwrap();
    let not_humanoid = report.not_humanoid.clone().unwrap();
    assert!(not_humanoid.contains("does not stand"), "{not_humanoid}");
    let entry = report.clip("jumps").unwrap();
    assert_eq!(entry.core_mapped, 0);
    let error = entry.error.clone().unwrap();
    assert!(error.contains("not read as a humanoid"), "{error}");
    let seen = &app.world().resource::<Unplayable>().0;
    let clips: Vec<&str> = seen.iter().map(|m| m.clip.as_str()).collect();
    assert_eq!(clips, ["jumps", "jumps again"], "once per clip");
    assert!(seen.iter().all(|m| m.character == fox && m.reason == error));
    let player = app.world().get::<Rig>(fox).unwrap().player;
    let prepared = app.world().get::<CharacterMotions>(player).unwrap();
    assert!(prepared.get("jumps").is_none());
    // The humanoid beside it plays both, every core joint driven, matched by name and shape.
    let report = app.world().get::<BoneMapReport>(human).unwrap();
    assert_eq!(
        (report.not_humanoid.as_deref(), report.core_found),
        (None, CORE.len())
    );
    let entry = report.clip("jumps").unwrap();
    assert_eq!(
        (entry.core_mapped, entry.error.as_deref()),
        (CORE.len(), None)
    );
    let hips = entry
        .pairs
        .iter()
        .find(|p| p.library_joint == "Hips")
        .unwrap();
    assert_eq!(
        (
            hips.rig_joint.as_deref(),
            hips.how.as_deref(),
            hips.confidence
        ),
        (Some("Hips"), Some("name+structure"), 1.0)
    );
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn a_cmu_clip_plays_on_cesium_man_with_the_default_rig_settings() {
    let mut app = rig_app(&crate::corpus::root());
    let server = app.world().resource::<AssetServer>().clone();
    app.world_mut()
        .resource_mut::<MotionLibrary>()
        .load("01_01", server.load("bvh/01_01.bvh"));
    let cesium = app
        .world_mut()
        .spawn((
            WorldAssetRoot(server.load(GltfAssetLabel::Scene(0).from_asset("gltf/CesiumMan.glb"))),
            GltfRig::default(),
        ))
        .id();
    run_until(&mut app, 20_000, |w| {
        w.get::<Rig>(cesium).is_some_and(|rig| {
            w.get::<CharacterMotions>(rig.player)
                .is_some_and(|m| m.get("01_01").is_some())
        })
    });
    let rig = app.world().get::<Rig>(cesium).unwrap();
    let turned = rig.frame.angle_between(Quat::from_rotation_y(-FRAC_PI_2));
    assert!(turned < 0.02, "turned to face +Z: {:?}", rig.frame);
    let entry = app
        .world()
        .get::<BoneMapReport>(cesium)
        .unwrap()
        .clip("01_01")
        .unwrap()
        .clone();
    assert_eq!(entry.core_mapped, CORE.len(), "{entry:?}");
    play(&mut app, cesium, "01_01");
    app.update();
    let (_, thigh) = joint_entity(&app, cesium, "GltfNode8");
    let first = rotation_of(&app, thigh);
    let mut turned = 0.0f32;
    for _ in 0..45 {
        app.update();
        turned = turned.max(first.angle_between(rotation_of(&app, thigh)));
    }
    assert!(turned > 2f32.to_radians(), "the thigh moves: {turned}");
    let (lo, hi) = foot_heights(&mut app, cesium, &["GltfNode6", "GltfNode10"], 240);
    println!("CesiumMan (auto) toes between {lo:.3} and {hi:.3} m over 4 s");
    assert!(
        lo > -0.03 && lo < 0.1 && hi < 0.5,
        "toes between {lo} and {hi} m"
    );
}
