//! A prototype character playing a motion-capture clip from the motion library; pause it and
//! drag a bone with the mouse to repose it (paper III.E, eq. 10), with the joint's Euler angles
//! and the plausibility report in the egui panel.
//!
//! ```text
//! cargo run --release --example pose_editor
//! cargo run --release --example pose_editor -- --bvh ../shared/corpus/bvh/01_01.bvh
//! cargo run --release --example pose_editor -- --rig ../shared/corpus/gltf/CesiumMan.glb
//! cargo run --release --example pose_editor -- --stereo
//! cargo run --release --example pose_editor -- --demo --screenshot out.png [--frames N]
//! cargo run --release --example pose_editor -- --input-report DIR
//! ```
//!
//! Mouse: hover a limb to light it, left-drag it to turn its joint (the animation pauses and
//! stays paused), right-drag to orbit, wheel to zoom, WASD to pan (the walkthrough camera in
//! its orbit view; Tab walks instead). Keys (the panel's): Space pauses /
//! resumes, Ctrl+Z / Ctrl+Y undo / redo, F3 side-by-side stereo 3D. `--demo` scripts a drag of the left forearm through
//! window events (cursor and button messages into Bevy's input) and prints what it did as
//! JSON; `--screenshot` saves the window after `--frames` frames (default 200) and exits;
//! `--input-report DIR` prints what the real-input check of `.ci/run` needs (see
//! `support/input_report.rs`). `--rig FILE.glb` puts your own glTF character in place of the
//! prototype (`GltfRig::default()`): the clips are mapped onto it by its humanoid shape, and
//! the panel's "Joint map" shows how (or why it cannot play them). `--stereo` starts in the
//! side-by-side stereo view (F3 switches it).
//!
//! The clip shipped in `assets/mocap/` is the first 8 s of CMU subject 01 trial 01 at 30 fps
//! (see `assets/README.md`); a procedural "wave" clip is generated in code as a second clip
//! to blend with.

use std::f32::consts::PI;
use std::path::PathBuf;

use bevy::asset::io::AssetSourceBuilder;
use bevy::input::ButtonState;
use bevy::input::mouse::MouseButtonInput;
use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, save_to_disk};
use bevy::window::{CursorMoved, PrimaryWindow, WindowEvent};
use bevy::world_serialization::WorldAssetRoot;
use bevy_walkthrough::film::{FilmPlugin, StereoRig};
use bevy_walkthrough::panel::PanelPlugin;
use bevy_walkthrough::prelude::*;
use bevy_walkthrough::rig::bvh;
use bevy_walkthrough::rig::prototype::{self, Proportions};
use bevy_walkthrough::rig::skeleton::{PoseClip, Skeleton};
use bevy_walkthrough::rig::{BvhSource, CharacterMotions};
use bevy_walkthrough::walk::WalkSystems;
use bevy_walkthrough::walk::steer::{Look, Orbit};

#[path = "support/input_report.rs"]
mod input_report;
use input_report::{InputReport, Reported};

const SHIPPED: &str = "mocap/cmu_01_01_jumps.bvh";

#[derive(Resource, Debug, Clone, Default)]
struct Args {
    bvh: Option<PathBuf>,
    rig: Option<PathBuf>,
    stereo: bool,
    screenshot: Option<PathBuf>,
    frames: u32,
    demo: bool,
    input_report: Option<PathBuf>,
}

fn parse_args() -> Args {
    let mut args = Args {
        frames: 200,
        ..default()
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--bvh" => args.bvh = it.next().map(PathBuf::from),
            "--rig" => args.rig = it.next().map(PathBuf::from),
            "--stereo" => args.stereo = true,
            "--screenshot" => args.screenshot = it.next().map(PathBuf::from),
            "--frames" => args.frames = it.next().and_then(|n| n.parse().ok()).unwrap_or(200),
            "--demo" => args.demo = true,
            "--input-report" => args.input_report = it.next().map(PathBuf::from),
            _ => {
                eprintln!(
                    "usage: pose_editor [--bvh FILE] [--rig FILE.glb] [--stereo] [--demo] [--screenshot FILE.png [--frames N]] [--input-report DIR]"
                );
                std::process::exit(2);
            }
        }
    }
    args
}

fn main() {
    let args = parse_args();
    let report = args.input_report.clone().map(InputReport::new);
    let mut app = App::new();
    if let Some(dir) = args.rig.as_ref().and_then(|r| r.parent()) {
        // Bevy resolves relative source paths against the executable; this one is the user's.
        let dir = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
        app.register_asset_source(
            "rig",
            AssetSourceBuilder::platform_default(&dir.to_string_lossy(), None),
        );
    }
    app.add_plugins((
        DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window {
                title: "bevy_walkthrough: pose editor".into(),
                resolution: (1280, 720).into(),
                ..default()
            }),
            ..default()
        }),
        RigPlugin::default(),
        WalkPlugin,
        FilmPlugin,
        PanelPlugin,
    ))
    .insert_resource(args)
    .add_systems(Startup, (setup, load_clips))
    .add_systems(
        Update,
        (
            start_playing,
            follow_hero.before(WalkSystems::Steer),
            demo_script,
            screenshot_and_exit,
        ),
    );
    if let Some(report) = report {
        app.insert_resource(report)
            .add_plugins(input_report::plugin)
            .add_systems(Update, report_ready);
    }
    app.run();
}

#[derive(Resource)]
struct Hero(Entity);

#[derive(Component)]
struct MainCamera;

fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut editor: ResMut<PoseEditor>,
    args: Res<Args>,
    assets: Res<AssetServer>,
) {
    let file = args.rig.as_ref().and_then(|r| r.file_name());
    let hero = match file {
        Some(file) => {
            let path = format!("rig://{}", file.to_string_lossy());
            let scene = assets.load(GltfAssetLabel::Scene(0).from_asset(path));
            commands
                .spawn((WorldAssetRoot(scene), GltfRig::default()))
                .id()
        }
        None => commands
            .spawn((PrototypeCharacter::default(), Reported))
            .id(),
    };
    commands.insert_resource(Hero(hero));
    editor.focus = Some(hero);
    commands.spawn((
        Mesh3d(meshes.add(Plane3d::default().mesh().size(30.0, 30.0))),
        MeshMaterial3d(materials.add(StandardMaterial {
            base_color: Color::srgb(0.32, 0.36, 0.34),
            perceptual_roughness: 0.95,
            ..default()
        })),
    ));
    // The walkthrough camera in its orbit view: right-drag turns, the wheel zooms, WASD pans.
    let orbit = Orbit {
        focus: Vec3::new(0.0, 0.95, 0.0),
        look: Look {
            yaw: 0.5,
            pitch: -0.18,
        },
        distance: 4.2,
    };
    commands.spawn((
        Camera3d::default(),
        MainCamera,
        // F3: side-by-side stereo 3D, the character on the zero-disparity plane.
        StereoRig {
            convergence: 4.2,
            enabled: args.stereo,
            ..default()
        },
        WalkCamera {
            view: View::Orbit,
            orbit,
            ..default()
        },
    ));
    commands.spawn((
        DirectionalLight {
            illuminance: 9000.0,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(3.0, 7.0, 4.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.insert_resource(GlobalAmbientLight {
        brightness: 350.0,
        ..default()
    });
}

/// A procedural wave: the right arm rises and the forearm swings (2 s, 30 fps).
fn wave_clip() -> (Skeleton, PoseClip) {
    let s = prototype::skeleton(&Proportions::default());
    let (arm, fore, spine) = (
        s.find("RightArm").unwrap_or(0),
        s.find("RightForeArm").unwrap_or(0),
        s.find("Spine").unwrap_or(0),
    );
    let poses = (0..61)
        .map(|f| {
            let t = f as f32 / 60.0;
            let mut pose = s.rest_pose();
            pose.rotations[arm] = Quat::from_rotation_z(1.1 + 0.1 * (2.0 * PI * t).sin());
            pose.rotations[fore] = Quat::from_rotation_y(-0.9 - 0.6 * (4.0 * PI * t).sin());
            pose.rotations[spine] = Quat::from_rotation_z(0.05 * (2.0 * PI * t).sin());
            pose
        })
        .collect();
    (
        s,
        PoseClip {
            frame_time: 1.0 / 30.0,
            poses,
        },
    )
}

fn load_clips(args: Res<Args>, assets: Res<AssetServer>, mut library: ResMut<MotionLibrary>) {
    match &args.bvh {
        Some(path) => match std::fs::read(path)
            .map_err(|e| e.to_string())
            .and_then(|b| bvh::parse(&b).map_err(|e| e.to_string()))
            .and_then(|file| {
                bvh::to_rig(&file, 1.0)
                    .map(|rig| BvhSource { bvh: file, rig })
                    .map_err(|e| e.to_string())
            }) {
            Ok(source) => library.insert_bvh("mocap", &source, path.display().to_string()),
            Err(e) => eprintln!("{}: {e}", path.display()),
        },
        None => library.load("mocap", assets.load(SHIPPED)),
    }
    let (skeleton, poses) = wave_clip();
    library.insert("wave", skeleton, poses);
}

/// Plays the mocap clip once the character has it.
fn start_playing(
    hero: Res<Hero>,
    rigs: Query<&Rig>,
    motions: Query<&CharacterMotions>,
    mut play: MessageWriter<PlayMotion>,
    mut started: Local<bool>,
) {
    if *started {
        return;
    }
    let Some(prepared) = rigs
        .get(hero.0)
        .ok()
        .and_then(|r| motions.get(r.player).ok())
    else {
        return;
    };
    if prepared.get("mocap").is_some() {
        play.write(PlayMotion {
            character: hero.0,
            clip: "mocap".into(),
            transition: default(),
            repeat: true,
        });
        *started = true;
    }
}

/// The orbit camera's focus follows the character's hips (at a fixed height).
fn follow_hero(
    hero: Res<Hero>,
    rigs: Query<&Rig>,
    globals: Query<&GlobalTransform>,
    mut cameras: Query<&mut WalkCamera, With<MainCamera>>,
    time: Res<Time>,
) {
    let Some(hips) = rigs
        .get(hero.0)
        .ok()
        .and_then(|r| r.joints.first())
        .and_then(|&e| globals.get(e).ok())
    else {
        return;
    };
    let wanted = Vec3::new(hips.translation().x, 0.95, hips.translation().z);
    let k = 1.0 - (-3.0 * time.delta_secs()).exp();
    for mut camera in &mut cameras {
        camera.orbit.focus = camera.orbit.focus.lerp(wanted, k);
    }
}

/// `--input-report`: the scene is ready 60 frames after the clip started.
fn report_ready(
    hero: Res<Hero>,
    players: Query<&AnimationPlayer>,
    rigs: Query<&Rig>,
    mut report: ResMut<InputReport>,
    mut playing: Local<u32>,
) {
    let started = rigs
        .get(hero.0)
        .ok()
        .and_then(|r| players.get(r.player).ok())
        .is_some_and(|p| p.playing_animations().next().is_some());
    if started {
        *playing += 1;
    }
    report.ready |= *playing >= 60;
}

/// `--demo`: pauses, then drags the left forearm with real pointer input and reports.
#[allow(clippy::too_many_arguments)]
fn demo_script(
    args: Res<Args>,
    hero: Res<Hero>,
    rigs: Query<&Rig>,
    globals: Query<&GlobalTransform>,
    transforms: Query<&Transform>,
    cameras: Query<(&Camera, &GlobalTransform), With<MainCamera>>,
    window: Query<Entity, With<PrimaryWindow>>,
    editor: Res<PoseEditor>,
    reports: Query<&PoseReport>,
    mut window_events: MessageWriter<WindowEvent>,
    mut cursor: MessageWriter<CursorMoved>,
    mut buttons: MessageWriter<MouseButtonInput>,
    mut commands: MessageWriter<PoseCommand>,
    mut frame: Local<u32>,
    mut start: Local<Option<(Vec2, Quat)>>,
) {
    if !args.demo {
        return;
    }
    *frame += 1;
    let (Ok(rig), Ok(window)) = (rigs.get(hero.0), window.single()) else {
        return;
    };
    let Some(elbow) = rig.skeleton.find("LeftForeArm") else {
        return;
    };
    let hand = rig.skeleton.find("LeftHand").unwrap_or(elbow);
    let press_at = args.frames.saturating_sub(60).max(40);
    let mut move_to = |p: Vec2| {
        window_events.write(WindowEvent::CursorMoved(CursorMoved {
            window,
            position: p,
            delta: None,
        }));
        cursor.write(CursorMoved {
            window,
            position: p,
            delta: None,
        });
    };
    let f = *frame;
    if f == press_at - 10 {
        commands.write(PoseCommand::StartEditing { character: hero.0 });
    } else if f == press_at - 4 {
        let (Ok((camera, cam)), Ok(a), Ok(b)) = (
            cameras.single(),
            globals.get(rig.joints[elbow]),
            globals.get(rig.joints[hand]),
        ) else {
            return;
        };
        let mid = (a.translation() + b.translation()) * 0.5;
        if let Ok(p) = camera.world_to_viewport(cam, mid) {
            let before = transforms
                .get(rig.joints[elbow])
                .map_or(Quat::IDENTITY, |t| t.rotation);
            *start = Some((p, before));
            move_to(p);
        }
    } else if let Some((p, before)) = *start {
        let step = Vec2::new(-7.0, -9.0);
        if f == press_at {
            let event = MouseButtonInput {
                button: MouseButton::Left,
                state: ButtonState::Pressed,
                window,
            };
            window_events.write(WindowEvent::MouseButtonInput(event));
            buttons.write(event);
        } else if f > press_at && f <= press_at + 12 {
            move_to(p + step * (f - press_at) as f32);
        } else if f == press_at + 14 {
            let event = MouseButtonInput {
                button: MouseButton::Left,
                state: ButtonState::Released,
                window,
            };
            window_events.write(WindowEvent::MouseButtonInput(event));
            buttons.write(event);
        } else if f == press_at + 20 {
            report_demo(
                rig,
                elbow,
                before,
                &transforms,
                &editor,
                reports.get(hero.0).ok(),
            );
        }
    }
}

fn report_demo(
    rig: &Rig,
    elbow: usize,
    before: Quat,
    transforms: &Query<&Transform>,
    editor: &PoseEditor,
    report: Option<&PoseReport>,
) {
    let after = transforms
        .get(rig.joints[elbow])
        .map_or(before, |t| t.rotation);
    let euler = editor.order.to_euler(after).map(f32::to_degrees).to_array();
    let offending: Vec<String> = report
        .map(|r| {
            r.offending()
                .iter()
                .map(|&j| format!("{:?}", rig.joint_name(j)))
                .collect()
        })
        .unwrap_or_default();
    println!(
        "{{\"dragged\": {:?}, \"selected\": {:?}, \"turned_degrees\": {:.2}, \"euler_{}\": [{:.2}, {:.2}, {:.2}], \"plausible\": {}, \"offending\": [{}], \"undo\": {}}}",
        rig.joint_name(elbow),
        editor.selected.map(|s| rig.joint_name(s.joint)),
        before.angle_between(after).to_degrees(),
        editor.order.name(),
        euler[0],
        euler[1],
        euler[2],
        report.is_some_and(|r| r.0.is_plausible()),
        offending.join(", "),
        editor.history.can_undo(),
    );
}

/// `--screenshot`: saves the window after `--frames` frames, then exits.
fn screenshot_and_exit(
    args: Res<Args>,
    mut commands: Commands,
    mut frame: Local<u32>,
    mut exit: MessageWriter<AppExit>,
) {
    let Some(path) = &args.screenshot else {
        return;
    };
    *frame += 1;
    if *frame == args.frames {
        commands
            .spawn(Screenshot::primary_window())
            .observe(save_to_disk(path.clone()));
    }
    if *frame == args.frames + 15 {
        exit.write(AppExit::Success);
    }
}
