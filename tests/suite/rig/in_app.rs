//! Headless-app tests of the rig adapter: BVH through the AssetServer onto the prototype,
//! dragging a bone proxy (eq. 10), limits, plausibility highlighting, saving keys and writing
//! BVH back, and (corpus) clips on glTF rigs.

use std::f32::consts::FRAC_PI_2;
use std::path::Path;
use std::time::Duration;

use bevy::gltf::Gltf;
use bevy::prelude::*;
use bevy::world_serialization::WorldAssetRoot;
use bevy_walkthrough::rig::bvh::{self, export::from_poses};
use bevy_walkthrough::rig::euler::EulerOrder;
use bevy_walkthrough::rig::pose_edit::Eq10;
use bevy_walkthrough::rig::prototype::{self, Proportions};
use bevy_walkthrough::rig::skeleton::{PoseClip, Skeleton};
use bevy_walkthrough::rig::{
    AutoplayMotion, BoneMapSpec, BoneProxy, BvhMotion, BvhSource, CharacterMotions, GltfRig,
    MotionLibrary, PlayMotion, PoseCommand, PoseEdited, PoseEditing, PoseEditor, PoseReport,
    PrototypeCharacter, ProxyMaterials, Rig, RigPlugin, RigSkeleton, SelectedJoint,
};

use bevy::picking::pointer::{PointerAction, PointerButton};

use crate::app::{
    drag_at, headless_camera, headless_with, on_screen, pointer_frames,
    ray_casts_ignore_visibility, run_until, temp_dir,
};

/// A headless app with assets from `dir`, the scene and rig plugins (no renderer; bone ray
/// casts see entities a renderer would mark visible).
pub(super) fn rig_app(dir: &Path) -> App {
    let mut app = headless_with(
        dir,
        (
            bevy_walkthrough::scene::ScenePlugin,
            RigPlugin {
                mesh_picking: false,
            },
        ),
    );
    ray_casts_ignore_visibility(&mut app);
    app
}

/// A camera at `eye` looking at `at`, usable for pointer input in the headless app.
fn camera_at(app: &mut App, eye: Vec3, at: Vec3) -> Entity {
    let camera = app
        .world_mut()
        .spawn((
            Camera3d::default(),
            Transform::from_translation(eye).looking_at(at, Vec3::Y),
        ))
        .id();
    headless_camera(app, camera);
    app.update();
    camera
}

/// The middle of the bone from joint `joint` to its first child, on screen.
fn bone_on_screen(app: &App, camera: Entity, character: Entity, joint: usize) -> Vec2 {
    let rig = app.world().get::<Rig>(character).unwrap();
    let child = (0..rig.skeleton.len())
        .find(|&c| rig.skeleton.parent(c) == Some(joint))
        .expect("a child joint");
    let at = |j: usize| {
        app.world()
            .get::<GlobalTransform>(rig.joints[j])
            .unwrap()
            .translation()
    };
    on_screen(app, camera, (at(joint) + at(child)) * 0.5)
}

const FRAMES: usize = 31;
const KNEE_DEGREES: f32 = 60.0;

/// The prototype bending its left knee from 0 to 60° over one second, as a CMU-named clip.
fn knee_clip() -> (Skeleton, PoseClip) {
    let s = prototype::skeleton(&Proportions::default());
    let knee = s.find("LeftLeg").unwrap();
    let arm = s.find("LeftArm").unwrap();
    let poses = (0..FRAMES)
        .map(|f| {
            let t = f as f32 / (FRAMES - 1) as f32;
            let mut pose = s.rest_pose();
            pose.rotations[knee] = Quat::from_rotation_x((KNEE_DEGREES * t).to_radians());
            pose.rotations[arm] = Quat::from_rotation_z(-(40.0 * t).to_radians());
            pose
        })
        .collect();
    (
        s,
        PoseClip {
            frame_time: 1.0 / (FRAMES - 1) as f32,
            poses,
        },
    )
}

/// Writes the knee clip as `knee.bvh` (centimetres) into `dir`.
fn write_knee_bvh(dir: &Path) -> bvh::Bvh {
    let (s, clip) = knee_clip();
    let (file, _) = from_poses(&s, &clip, 0.01, EulerOrder::ZXY).unwrap();
    std::fs::write(dir.join("knee.bvh"), bvh::write(&file).unwrap()).unwrap();
    file
}

/// Spawns a prototype and loads `knee.bvh` into the library; waits until it is prepared.
fn knee_scene(app: &mut App, proportions: Proportions, at: Transform) -> Entity {
    let handle: Handle<BvhMotion> = app.world().resource::<AssetServer>().load("knee.bvh");
    app.world_mut()
        .resource_mut::<MotionLibrary>()
        .load("knee", handle);
    let character = app
        .world_mut()
        .spawn((
            PrototypeCharacter {
                proportions,
                ..default()
            },
            at,
        ))
        .id();
    run_until(app, 2000, |w| {
        w.get::<Rig>(character)
            .and_then(|rig| w.get::<CharacterMotions>(rig.player))
            .is_some_and(|m| m.get("knee").is_some())
    });
    character
}

pub(super) fn joint_entity(app: &App, character: Entity, name: &str) -> (usize, Entity) {
    let rig = app.world().get::<Rig>(character).unwrap();
    let j = rig.skeleton.find(name).unwrap();
    (j, rig.joints[j])
}

pub(super) fn rotation_of(app: &App, entity: Entity) -> Quat {
    app.world().get::<Transform>(entity).unwrap().rotation
}

pub(super) fn play(app: &mut App, character: Entity, clip: &str) {
    app.world_mut().write_message(PlayMotion {
        character,
        clip: clip.into(),
        transition: Duration::ZERO,
        repeat: true,
    });
}

#[test]
fn autoplay_starts_a_clip_the_frame_it_is_ready_and_bone_proxies_opt_out_of_lod() {
    let dir = temp_dir("rig_autoplay");
    write_knee_bvh(&dir);
    let mut app = rig_app(&dir);
    let handle: Handle<BvhMotion> = app.world().resource::<AssetServer>().load("knee.bvh");
    let character = app
        .world_mut()
        .spawn((
            PrototypeCharacter::default(),
            AutoplayMotion::looped("knee"),
            bevy_walkthrough::lod::AutoLod::default(),
        ))
        .id();
    // The clip is not in the library yet: the character waits, the component stays.
    for _ in 0..5 {
        app.update();
    }
    assert!(app.world().get::<AutoplayMotion>(character).is_some());
    app.world_mut()
        .resource_mut::<MotionLibrary>()
        .load("knee", handle);
    run_until(&mut app, 2000, |w| {
        w.get::<AutoplayMotion>(character).is_none()
    });
    for _ in 0..10 {
        app.update();
    }
    let rig = app.world().get::<Rig>(character).unwrap().clone();
    let motions = app.world().get::<CharacterMotions>(rig.player).unwrap();
    let node = motions.get("knee").unwrap().node;
    let player = app.world().get::<AnimationPlayer>(rig.player).unwrap();
    let active = player.animation(node).expect("the clip plays");
    assert!(
        active.seek_time() > 0.05,
        "the clip advances: {}",
        active.seek_time()
    );
    // Proxies carry the opt-out, so a character's AutoLod never reaches them.
    let world = app.world_mut();
    let mut proxies = world.query_filtered::<Entity, With<BoneProxy>>();
    let proxies: Vec<Entity> = proxies.iter(world).collect();
    assert!(!proxies.is_empty());
    for proxy in proxies {
        assert!(
            world
                .get::<bevy_walkthrough::lod::NoAutoLod>(proxy)
                .is_some()
        );
    }
}

#[test]
fn a_bvh_file_loads_through_the_asset_server_and_plays_on_the_prototype() {
    let dir = temp_dir("rig_bvh_plays");
    let written = write_knee_bvh(&dir);
    let mut app = rig_app(&dir);
    let tall = Proportions {
        height: 1.9,
        leg_length: 1.15,
        ..default()
    };
    let character = knee_scene(&mut app, tall, Transform::default());
    {
        let world = app.world();
        let motions = world.resource::<Assets<BvhMotion>>();
        let (_, motion) = motions.iter().next().unwrap();
        assert_eq!((motion.frames, motion.warnings.len()), (FRAMES, 0));
        let skeleton = world.resource::<Assets<RigSkeleton>>();
        assert_eq!(skeleton.get(&motion.skeleton).unwrap().0.len(), 38);
        let source = world.resource::<Assets<BvhSource>>();
        assert_eq!(source.get(&motion.source).unwrap().bvh, written);
        assert!(
            world
                .resource::<Assets<AnimationClip>>()
                .get(&motion.clip)
                .is_some_and(|c| (c.duration() - 1.0).abs() < 1e-4)
        );
    }
    let (_, knee) = joint_entity(&app, character, "LeftLeg");
    assert!(rotation_of(&app, knee).angle_between(Quat::IDENTITY) < 1e-6);
    play(&mut app, character, "knee");
    for _ in 0..20 {
        app.update();
    }
    let rig = app.world().get::<Rig>(character).unwrap().clone();
    let motions = app.world().get::<CharacterMotions>(rig.player).unwrap();
    let node = motions.get("knee").unwrap().node;
    let player = app.world().get::<AnimationPlayer>(rig.player).unwrap();
    let seek = player.animation(node).unwrap().seek_time();
    assert!(seek > 0.1, "the clip advances: {seek}");
    // The layouts match, so retargeting keeps local rotations: the knee angle follows the clip.
    let angle = rotation_of(&app, knee)
        .angle_between(Quat::IDENTITY)
        .to_degrees();
    let expected = KNEE_DEGREES * seek;
    assert!(
        (angle - expected).abs() < 1.5,
        "knee {angle}° at {seek} s, expected {expected}°"
    );
}

/// Joint `joint`'s local rotation after eq. (10) (trackball, the 800 × 600 view) turns it in
/// the world for a drag `total` seen by `camera`, from `pose`, the character's model space
/// turned by `model` in the world.
fn eq10_turn(
    app: &App,
    camera: Entity,
    model: Quat,
    rig: &Rig,
    pose: &bevy_walkthrough::rig::skeleton::Pose,
    joint: usize,
    total: Vec2,
) -> Quat {
    let camera = app
        .world()
        .get::<GlobalTransform>(camera)
        .unwrap()
        .rotation();
    let camera_in_model = rig.frame * model.inverse() * camera;
    let parent = rig.skeleton.model_rotations(pose)[rig.skeleton.parent(joint).unwrap()];
    let world_turn = Eq10::trackball(Vec2::new(800.0, 600.0)).rotation(total, camera_in_model);
    (parent.inverse() * world_turn * parent * pose.rotations[joint]).normalize()
}

fn proxy_of(app: &mut App, character: Entity, joint: usize) -> Entity {
    let world = app.world_mut();
    let mut q = world.query::<(Entity, &BoneProxy)>();
    q.iter(world)
        .find(|(_, p)| p.rig == character && p.joint == joint)
        .map(|(e, _)| e)
        .expect("a proxy for the joint")
}

#[derive(Resource, Default)]
struct EditsSeen(Vec<PoseEdited>);

#[test]
fn dragging_a_bone_proxy_turns_its_joint_as_eq10_says() {
    let dir = temp_dir("rig_drag");
    write_knee_bvh(&dir);
    let mut app = rig_app(&dir);
    app.init_resource::<EditsSeen>()
        .add_observer(|e: On<PoseEdited>, mut seen: ResMut<EditsSeen>| seen.0.push(*e.event()));
    let at = Transform::from_xyz(1.0, 0.0, 2.0).with_rotation(Quat::from_rotation_y(0.6));
    let character = knee_scene(&mut app, Proportions::default(), at);
    let camera = camera_at(
        &mut app,
        Vec3::new(-1.0, 1.6, 5.0),
        Vec3::new(1.0, 1.0, 2.0),
    );
    play(&mut app, character, "knee");
    for _ in 0..10 {
        app.update();
    }
    app.world_mut().resource_mut::<PoseEditor>().clamp_to_limits = false;
    let (shoulder, shoulder_entity) = joint_entity(&app, character, "LeftArm");
    let rig = app.world().get::<Rig>(character).unwrap().clone();
    let start = rotation_of(&app, shoulder_entity);
    let pose = rig.read_pose(|e| app.world().get::<Transform>(e).copied());

    let deltas = [Vec2::new(120.0, -40.0), Vec2::new(90.0, 25.0)];
    // The clip was playing: the press itself pauses it, so the pose the press saw is kept.
    let press_at = bone_on_screen(&app, camera, character, shoulder);
    drag_at(&mut app, press_at, &deltas);

    let total: Vec2 = deltas.iter().sum();
    let model = at.rotation;
    let expected = eq10_turn(&app, camera, model, &rig, &pose, shoulder, total);
    let got = rotation_of(&app, shoulder_entity);
    assert!(
        got.angle_between(expected) < 1e-4,
        "joint {got:?}, eq. 10 says {expected:?}"
    );
    assert!(got.angle_between(start) > 5f32.to_radians());
    assert_eq!(app.world().resource::<EditsSeen>().0.len(), 2);
    assert_eq!(
        app.world().resource::<PoseEditor>().selected,
        Some(SelectedJoint {
            character,
            joint: shoulder
        })
    );
    // The animation is paused and detached: the edit survives further frames.
    for _ in 0..10 {
        app.update();
    }
    assert!(app.world().get::<PoseEditing>(character).is_some());
    assert!(rotation_of(&app, shoulder_entity).angle_between(expected) < 1e-5);
    // Undo and redo.
    app.world_mut().write_message(PoseCommand::Undo);
    app.update();
    assert!(rotation_of(&app, shoulder_entity).angle_between(start) < 1e-5);
    app.world_mut().write_message(PoseCommand::Redo);
    app.update();
    assert!(rotation_of(&app, shoulder_entity).angle_between(expected) < 1e-5);
    // Resuming gives the joint back to the clip.
    app.world_mut()
        .write_message(PoseCommand::StopEditing { character });
    for _ in 0..5 {
        app.update();
    }
    assert!(app.world().get::<PoseEditing>(character).is_none());
    assert!(rotation_of(&app, shoulder_entity).angle_between(expected) > 5f32.to_radians());
}

#[test]
fn at_a_few_frames_a_second_a_press_and_its_moves_in_one_frame_turn_the_pressed_bone() {
    let dir = temp_dir("rig_low_fps");
    write_knee_bvh(&dir);
    let mut app = rig_app(&dir);
    app.init_resource::<EditsSeen>()
        .add_observer(|e: On<PoseEdited>, mut seen: ResMut<EditsSeen>| seen.0.push(*e.event()));
    let character = knee_scene(&mut app, Proportions::default(), Transform::default());
    let camera = camera_at(&mut app, Vec3::new(0.0, 1.2, 4.0), Vec3::new(0.0, 1.0, 0.0));
    play(&mut app, character, "knee");
    for _ in 0..5 {
        app.update();
    }
    app.world_mut().resource_mut::<PoseEditor>().clamp_to_limits = false;
    let (elbow, elbow_entity) = joint_entity(&app, character, "LeftForeArm");
    let forearm = SelectedJoint {
        character,
        joint: elbow,
    };
    // Hovering the forearm highlights it.
    let over = bone_on_screen(&app, camera, character, elbow);
    pointer_frames(
        &mut app,
        over,
        &[&[PointerAction::Move { delta: Vec2::ZERO }]],
    );
    assert_eq!(app.world().resource::<PoseEditor>().hovered, Some(forearm));
    let hovered_material = app.world().resource::<ProxyMaterials>().hovered.clone();
    let world = app.world_mut();
    let mut proxies = world.query::<(&BoneProxy, &MeshMaterial3d<StandardMaterial>)>();
    let lit: Vec<usize> = proxies
        .iter(world)
        .filter(|(p, m)| p.rig == character && m.0 == hovered_material)
        .map(|(p, _)| p.joint)
        .collect();
    assert_eq!(lit, vec![elbow], "only the hovered bone is lit");

    // One slow frame brings the press and three moves (the pointer ends far from the arm),
    // the next two more moves, the last the release.
    let start = rotation_of(&app, elbow_entity);
    let rig = app.world().get::<Rig>(character).unwrap().clone();
    let pose = rig.read_pose(|e| app.world().get::<Transform>(e).copied());
    let mv = |x: f32, y: f32| PointerAction::Move {
        delta: Vec2::new(x, y),
    };
    let press = PointerAction::Press(PointerButton::Primary);
    let release = PointerAction::Release(PointerButton::Primary);
    pointer_frames(
        &mut app,
        over,
        &[
            &[press, mv(40.0, -10.0), mv(60.0, -20.0), mv(50.0, -30.0)],
            &[mv(30.0, -10.0), mv(20.0, 0.0)],
            &[release],
        ],
    );
    let editor = app.world().resource::<PoseEditor>();
    assert_eq!(editor.selected, Some(forearm), "the bone under the press");
    assert!(editor.drag.is_none() && editor.history.can_undo());
    assert_eq!(
        app.world().resource::<EditsSeen>().0.len(),
        2,
        "one edit per frame that moved"
    );
    let total = Vec2::new(200.0, -70.0);
    let expected = eq10_turn(&app, camera, Quat::IDENTITY, &rig, &pose, elbow, total);
    let got = rotation_of(&app, elbow_entity);
    assert!(
        got.angle_between(expected) < 1e-4,
        "joint {got:?}, eq. 10 for the whole drag says {expected:?}"
    );
    assert!(got.angle_between(start) > 10f32.to_radians());
    // The drag is one undo step.
    app.world_mut().write_message(PoseCommand::Undo);
    app.update();
    assert!(rotation_of(&app, elbow_entity).angle_between(start) < 1e-5);

    // A press beside the character selects nothing and pauses nothing.
    app.world_mut()
        .write_message(PoseCommand::StopEditing { character });
    app.update();
    app.world_mut().resource_mut::<PoseEditor>().selected = None;
    drag_at(&mut app, Vec2::new(20.0, 20.0), &[Vec2::new(50.0, 50.0)]);
    assert!(app.world().get::<PoseEditing>(character).is_none());
    assert_eq!(app.world().resource::<PoseEditor>().selected, None);
}

#[test]
fn a_placed_gltf_rigs_model_space_lands_on_its_joints() {
    use bevy_walkthrough::scene::{Fit, Placement};
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let mut app = rig_app(&assets);
    let server = app.world().resource::<AssetServer>().clone();
    // As in the walkthrough: the glTF scene (centimetres) fitted and turned by Placement
    // under a moving parent, so nothing between the rig entity and the skeleton is identity.
    app.world_mut().spawn((
        Transform::from_xyz(-8.0, 0.5, 6.0),
        Visibility::default(),
        children![(
            WorldAssetRoot(server.load(GltfAssetLabel::Scene(0).from_asset("models/Fox.glb"))),
            GltfRig {
                meters_per_unit: 0.01,
                ..default()
            },
            Placement::new(Fit::Height(0.75)).rotated(Quat::from_rotation_y(2.0)),
        )],
    ));
    run_until(&mut app, 5000, |w| {
        let mut rigs = w.query::<&Rig>();
        rigs.iter(w).next().is_some()
    });
    for _ in 0..3 {
        app.update();
    }
    let world = app.world_mut();
    let rig = world.query::<&Rig>().iter(world).next().unwrap().clone();
    let pose = rig.read_pose(|e| world.get::<Transform>(e).copied());
    let global = |j: usize| *world.get::<GlobalTransform>(rig.joints[j]).unwrap();
    let root = rig.skeleton.roots()[0];
    let to_world = rig.model_to_world(&pose, &global(root));
    let scale = to_world.transform_vector3(Vec3::X).length();
    assert!(
        (0.001..0.1).contains(&scale),
        "centimetres, fitted: {scale}"
    );
    for (j, p) in rig.skeleton.model_positions(&pose).iter().enumerate() {
        let got = to_world.transform_point3(*p);
        let want = global(j).translation();
        assert!(got.distance(want) < 1e-3, "joint {j}: {got} vs {want}");
    }
}

#[test]
fn drags_are_clamped_to_joint_limits() {
    let dir = temp_dir("rig_clamp");
    write_knee_bvh(&dir);
    let mut app = rig_app(&dir);
    let character = knee_scene(&mut app, Proportions::default(), Transform::default());
    // Facing the character (from +Z): screen right is its left (+X), the knee's axis.
    let camera = camera_at(&mut app, Vec3::new(0.0, 0.6, 4.0), Vec3::new(0.0, 0.6, 0.0));
    let (knee, knee_entity) = joint_entity(&app, character, "LeftLeg");
    // Dragging the shin up the screen pitches it about screen right by −30° (eq. 10,
    // trackball): a hyper-extension of the knee, far past its −10° limit.
    let shin = bone_on_screen(&app, camera, character, knee);
    drag_at(&mut app, shin, &[Vec2::new(0.0, -300.0)]);
    let got = rotation_of(&app, knee_entity);
    let config = app
        .world()
        .resource::<bevy_walkthrough::rig::PlausibilityConfig>();
    let limit = config.table.rule("LeftLeg").unwrap().limit.unwrap();
    assert!(limit.excess(Quat::IDENTITY, got).abs().max_element() < 1e-3);
    let angles = limit.order.to_euler(got).map(f32::to_degrees);
    assert!(
        (angles.x + 10.0).abs() < 0.1,
        "stopped at the limit: {angles}"
    );
}

#[test]
fn implausible_poses_are_reported_and_their_proxies_turn_red() {
    let dir = temp_dir("rig_report");
    write_knee_bvh(&dir);
    let mut app = rig_app(&dir);
    let character = knee_scene(&mut app, Proportions::default(), Transform::default());
    app.update();
    assert!(
        app.world()
            .get::<PoseReport>(character)
            .unwrap()
            .0
            .is_plausible()
    );
    let (knee, _) = joint_entity(&app, character, "LeftLeg");
    {
        let mut editor = app.world_mut().resource_mut::<PoseEditor>();
        editor.clamp_to_limits = false;
        editor.order = EulerOrder::XZY;
    }
    app.world_mut().write_message(PoseCommand::SetEuler {
        joint: SelectedJoint {
            character,
            joint: knee,
        },
        degrees: Vec3::new(-40.0, 0.0, 0.0),
    });
    app.update();
    app.update();
    let report = app.world().get::<PoseReport>(character).unwrap();
    assert_eq!(report.offending(), vec![knee]);
    let proxy = proxy_of(&mut app, character, knee);
    let red = app.world().resource::<ProxyMaterials>().offending.clone();
    assert_eq!(
        app.world()
            .get::<MeshMaterial3d<StandardMaterial>>(proxy)
            .unwrap()
            .0,
        red
    );
}

#[test]
fn saved_keys_and_written_bvh_files_round_trip() {
    let dir = temp_dir("rig_save_key");
    let original = write_knee_bvh(&dir);
    let mut app = rig_app(&dir);
    let character = knee_scene(&mut app, Proportions::default(), Transform::default());
    let (elbow, elbow_entity) = joint_entity(&app, character, "LeftForeArm");
    app.world_mut().resource_mut::<PoseEditor>().order = EulerOrder::ZXY;
    app.world_mut().write_message(PoseCommand::SetEuler {
        joint: SelectedJoint {
            character,
            joint: elbow,
        },
        degrees: Vec3::new(0.0, 0.0, -70.0),
    });
    app.update();
    let edited = rotation_of(&app, elbow_entity);
    assert!(edited.angle_between(Quat::from_rotation_y(-70f32.to_radians())) < 1e-4);
    app.world_mut().write_message(PoseCommand::SaveKey {
        character,
        clip: "knee".into(),
        frame: Some(3),
    });
    let out = dir.join("edited.bvh");
    app.world_mut().write_message(PoseCommand::WriteBvh {
        clip: "knee".into(),
        path: out.clone(),
    });
    app.update();
    app.update();
    let library = app.world().resource::<MotionLibrary>();
    let clip = library.get("knee").unwrap();
    let (file, rig) = clip.bvh.as_ref().unwrap();
    let j = rig.skeleton.find("LeftForeArm").unwrap();
    assert!(clip.poses.poses[3].rotations[j].angle_between(edited) < 1e-4);
    let written = bvh::parse(&std::fs::read(&out).unwrap()).unwrap();
    assert_eq!(
        &written, file,
        "the written file parses back to the library's clip"
    );
    let channels = original.channel_count();
    for f in 0..FRAMES {
        let same = written.frame(f) == original.frame(f);
        assert_eq!(same, f != 3, "frame {f} of {channels} channels");
    }
    // The character's copy of the clip was rebuilt from the new revision.
    let player = app.world().get::<Rig>(character).unwrap().player;
    let prepared = app.world().get::<CharacterMotions>(player).unwrap();
    assert_eq!(prepared.get("knee").unwrap().revision, clip.revision);
}

/// Source (CMU) → CesiumMan joint pairs, by the joints' rest positions: CesiumMan faces +X, so
/// its right side is +Z.
fn cesium_man_map() -> Vec<(String, String)> {
    [
        ("Hips", 2),
        ("RightUpLeg", 3),
        ("RightLeg", 4),
        ("RightFoot", 5),
        ("RightToeBase", 6),
        ("LeftUpLeg", 7),
        ("LeftLeg", 8),
        ("LeftFoot", 9),
        ("LeftToeBase", 10),
        ("LowerBack", 11),
        ("Spine1", 12),
        ("RightArm", 13),
        ("RightForeArm", 14),
        ("RightHand", 15),
        ("LeftArm", 16),
        ("LeftForeArm", 17),
        ("LeftHand", 18),
        ("Neck", 19),
        ("Head", 20),
    ]
    .iter()
    .map(|(a, n)| (a.to_string(), format!("GltfNode{n}")))
    .collect()
}

/// Lowest and highest model-space height of the named joints over `frames` updates.
pub(super) fn foot_heights(
    app: &mut App,
    character: Entity,
    names: &[&str],
    frames: usize,
) -> (f32, f32) {
    let (mut lo, mut hi) = (f32::MAX, f32::MIN);
    for _ in 0..frames {
        app.update();
        let rig = app.world().get::<Rig>(character).unwrap();
        let pose = rig.read_pose(|e| app.world().get::<Transform>(e).copied());
        let p = rig.skeleton.model_positions(&pose);
        for n in names {
            let y = p[rig.skeleton.find(n).unwrap()].y;
            (lo, hi) = (lo.min(y), hi.max(y));
        }
    }
    (lo, hi)
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn corpus_clips_play_on_the_prototype_and_on_gltf_rigs() {
    let mut app = rig_app(&crate::corpus::root());
    let server = app.world().resource::<AssetServer>().clone();
    app.world_mut()
        .resource_mut::<MotionLibrary>()
        .load("01_01", server.load("bvh/01_01.bvh"));
    let proto = app.world_mut().spawn(PrototypeCharacter::default()).id();
    let cesium = app
        .world_mut()
        .spawn((
            WorldAssetRoot(server.load(GltfAssetLabel::Scene(0).from_asset("gltf/CesiumMan.glb"))),
            GltfRig {
                bone_map: BoneMapSpec::Pairs(cesium_man_map()),
                model_rotation: Quat::from_rotation_y(-FRAC_PI_2),
                ..default()
            },
        ))
        .id();
    let fox_gltf: Handle<Gltf> = server.load("gltf/Fox.glb");
    let fox = app
        .world_mut()
        .spawn((
            WorldAssetRoot(server.load(GltfAssetLabel::Scene(0).from_asset("gltf/Fox.glb"))),
            GltfRig {
                meters_per_unit: 0.01,
                ..default()
            },
        ))
        .id();
    run_until(&mut app, 20_000, |w| {
        w.get::<Rig>(cesium).is_some()
            && w.get::<Rig>(fox).is_some()
            && w.resource::<Assets<Gltf>>().get(&fox_gltf).is_some()
            && w.resource::<MotionLibrary>().get("01_01").is_some()
    });
    // The Fox's own walk joins the library, sampled on its rig.
    let walk = {
        let w = app.world();
        let gltf = w.resource::<Assets<Gltf>>().get(&fox_gltf).unwrap();
        let handle = gltf.named_animations.get("Walk").unwrap().clone();
        w.resource::<Assets<AnimationClip>>()
            .get(&handle)
            .unwrap()
            .clone()
    };
    let fox_rig = app.world().get::<Rig>(fox).unwrap().clone();
    assert_eq!(fox_rig.skeleton.len(), 24);
    app.world_mut()
        .resource_mut::<MotionLibrary>()
        .insert_sampled("fox walk", &fox_rig, &walk, 30.0);
    run_until(&mut app, 200, |w| {
        [proto, cesium, fox].iter().all(|&c| {
            let player = w.get::<Rig>(c).unwrap().player;
            w.get::<CharacterMotions>(player)
                .is_some_and(|m| m.get(if c == fox { "fox walk" } else { "01_01" }).is_some())
        })
    });
    play(&mut app, proto, "01_01");
    play(&mut app, cesium, "01_01");
    play(&mut app, fox, "fox walk");
    app.update();
    let watch = |app: &App, c: Entity, name: &str| {
        let (_, e) = joint_entity(app, c, name);
        rotation_of(app, e)
    };
    let watched = [
        (proto, "LeftUpLeg"),
        (cesium, "GltfNode8"),
        (fox, "b_LeftLeg01_015"),
    ];
    let first: Vec<Quat> = watched.iter().map(|&(c, n)| watch(&app, c, n)).collect();
    let mut turned = [0.0f32; 3];
    for _ in 0..45 {
        app.update();
        for (k, &(c, n)) in watched.iter().enumerate() {
            turned[k] = turned[k].max(first[k].angle_between(watch(&app, c, n)));
        }
    }
    for (k, t) in turned.iter().enumerate() {
        println!(
            "character {k}: watched joint turned up to {:.1}° in 0.75 s",
            t.to_degrees()
        );
        assert!(*t > 2f32.to_radians(), "character {k} moves");
    }
    // Retargeted by leg length, the feet stay near the ground.
    let feet = ["LeftToeBase", "RightToeBase"];
    let (lo, hi) = foot_heights(&mut app, proto, &feet, 240);
    println!("prototype toes between {lo:.3} and {hi:.3} m over 4 s");
    assert!(
        lo > -0.03 && lo < 0.1 && hi < 0.6,
        "prototype toes between {lo} and {hi} m"
    );
    let cesium_feet = ["GltfNode6", "GltfNode10"];
    let (lo, hi) = foot_heights(&mut app, cesium, &cesium_feet, 240);
    println!("CesiumMan toes between {lo:.3} and {hi:.3} m over 4 s");
    assert!(
        lo > -0.03 && lo < 0.1 && hi < 0.5,
        "CesiumMan toes between {lo} and {hi} m"
    );
}
