//! Every plugin alone and beside the others: each is added on its own to a headless app (what
//! `DefaultPlugins` gives a game, less the window and the renderer) holding content of every
//! concern, and runs frames; the panel's sections draw in an egui frame with and without the
//! plugins they report on. Also: the README's snippet is `examples/quickstart.rs`.

use std::path::Path;
use std::time::Duration;

use bevy::app::Plugins;
use bevy::picking::DefaultPickingPlugins;
use bevy::prelude::*;
use bevy_walkthrough::film::{
    Aim, CameraPath, CameraPathAsset, FollowPath, PathKey, PathRecorder, Timing,
};
use bevy_walkthrough::prelude::*;
use bevy_walkthrough::texturing::TexturingSettings;

use crate::app::headless_with;

/// A headless app with Bevy's non-window plugins, `plugins`, and one thing of every concern:
/// a `.3ds` scene with `AutoLod` on the ground, a prototype character, a roaming agent, a
/// walking camera and a small landscape.
fn app_with<M>(plugins: impl Plugins<M>) -> App {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let small_textures = |app: &mut App| {
        app.insert_resource(TexturingSettings {
            texture_size: 16,
            sky_size: 8,
            ..default()
        });
    };
    let window_less = WindowPlugin {
        primary_window: None,
        exit_condition: bevy::window::ExitCondition::DontExit,
        ..default()
    };
    let mut app = headless_with(
        &assets,
        (small_textures, window_less, DefaultPickingPlugins, plugins),
    );
    let world = app.world_mut();
    let server = world.resource::<AssetServer>().clone();
    world.spawn((
        WorldAssetRoot(server.load(ThreeDsAssetLabel::Scene(0).from_asset("models/fels.3ds"))),
        Placement::new(Fit::Height(1.0)).at(Vec3::new(3.0, 0.0, 0.0)),
        AutoLod::default(),
        RoamObstacle,
    ));
    let floor = world
        .resource_mut::<Assets<Mesh>>()
        .add(Plane3d::default().mesh().size(20.0, 20.0));
    world.spawn((Mesh3d(floor), RoamGround));
    world.spawn(PrototypeCharacter::default());
    world.spawn((
        Transform::from_xyz(-3.0, 0.0, 0.0),
        Roam::to(Vec3::new(-3.0, 0.0, 5.0)),
    ));
    world.spawn((
        Camera3d::default(),
        WalkCamera::default(),
        Transform::from_xyz(0.0, 1.7, 6.0),
    ));
    world.spawn(Landscape::default());
    // A camera path followed by an entity, and a recorder (idle) on another.
    let path = world
        .get_resource_mut::<Assets<CameraPathAsset>>()
        .map(|mut paths| paths.add(CameraPathAsset(film_path())))
        .unwrap_or_default();
    world.spawn((Transform::default(), FollowPath::new(path)));
    world.spawn((Transform::default(), PathRecorder::default()));
    world.spawn(bevy_walkthrough::tiles::Tileset::new(
        "tiles/rock/tileset.json",
    ));
    if let Some(mut library) = world.get_resource_mut::<MotionLibrary>() {
        library.load("jumps", server.load("mocap/cmu_01_01_jumps.bvh"));
    }
    app
}

fn run_frames(app: &mut App, frames: usize) {
    for _ in 0..frames {
        app.update();
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// A two-key dolly.
fn film_path() -> CameraPath {
    let key = |time: f32, x: f32| PathKey {
        time,
        position: Vec3::new(x, 1.7, 8.0),
        aim: Aim::LookAt {
            target: Vec3::ZERO,
            roll: 0.0,
        },
        fov_y: 0.8,
        tcb: Default::default(),
    };
    CameraPath::new(vec![key(0.0, -2.0), key(4.0, 2.0)], Timing::Keys).expect("two keys")
}

/// The plugins of the crate by name, each built fresh.
fn plugin(name: &str, app: &mut App) {
    match name {
        "scene" => app.add_plugins(ScenePlugin),
        "gis" => app.add_plugins(bevy_walkthrough::gis::GisPlugin),
        "rig" => app.add_plugins(RigPlugin::default()),
        "lod" => app.add_plugins(LodPlugin),
        "roam" => app.add_plugins(RoamPlugin),
        "texturing" => app.add_plugins(TexturingPlugin),
        "walk" => app.add_plugins(WalkPlugin),
        "tiles" => app.add_plugins(bevy_walkthrough::tiles::TilesPlugin),
        "film" => app.add_plugins(bevy_walkthrough::film::FilmPlugin),
        #[cfg(feature = "panel")]
        "panel" => app.add_plugins(PanelPlugin),
        other => panic!("no plugin {other}"),
    };
}

const PLUGINS: &[&str] = &[
    "scene",
    "gis",
    "rig",
    "lod",
    "roam",
    "texturing",
    "walk",
    "tiles",
    "film",
    #[cfg(feature = "panel")]
    "panel",
];

#[test]
fn every_plugin_runs_alone_and_with_the_others() {
    for &name in PLUGINS {
        let mut app = app_with(|app: &mut App| plugin(name, app));
        run_frames(&mut app, 40);
    }
    let mut all = app_with(|app: &mut App| {
        for &name in PLUGINS {
            plugin(name, app);
        }
    });
    run_frames(&mut all, 40);
    // What each plugin owns is there when it is added, and only then.
    let alone = app_with(RoamPlugin);
    assert!(alone.world().contains_resource::<RoamStats>());
    assert!(!alone.world().contains_resource::<MotionLibrary>());
}

#[test]
fn the_plugins_register_their_components_and_resources_for_reflection() {
    use bevy::ecs::reflect::{AppTypeRegistry, ReflectComponent, ReflectResource};
    use std::any::TypeId;
    // Test builds register every `Reflect` type on their own (the dev feature
    // `reflect_auto_register`): start the crate's plugins from a fresh registry so that only
    // their `register_type` calls (and what those register along) count.
    let app = app_with(|app: &mut App| {
        app.insert_resource(AppTypeRegistry::default());
        app.add_plugins(WalkthroughPlugins);
        #[cfg(feature = "panel")]
        app.add_plugins(PanelPlugin);
    });
    macro_rules! types {
        ($($t:ty),* $(,)?) => { vec![$((TypeId::of::<$t>(), stringify!($t))),*] };
    }
    use bevy_walkthrough::{gis, lod, rig, roam, scene, texturing, tiles, walk};
    let components = types![
        scene::ThreeDsCamera,
        scene::ThreeDsAutoplay,
        scene::Placement,
        scene::Placed,
        gis::CityRoot,
        gis::BuildingInfo,
        rig::Rig,
        rig::RigJoint,
        rig::BoneProxy,
        rig::PrototypeCharacter,
        rig::PrototypeParts,
        rig::GltfRig,
        rig::CharacterMotions,
        rig::AutoplayMotion,
        rig::PoseEditing,
        rig::PoseReport,
        lod::AutoLod,
        lod::NoAutoLod,
        lod::LodGroup,
        lod::LodMember,
        lod::LodFailed,
        roam::Roam,
        roam::RoamPath,
        roam::RoamGround,
        roam::RoamObstacle,
        roam::ClickToRoam,
        texturing::Landscape,
        texturing::LandscapePart,
        texturing::LandscapeGround,
        texturing::ProceduralSky,
        texturing::Ripples,
        texturing::Wind,
        walk::WalkCamera,
        tiles::Tileset,
        tiles::TilesCamera,
    ];
    #[allow(unused_mut)]
    let mut resources = types![
        gis::SelectedBuilding,
        rig::MotionLibrary,
        rig::PoseEditor,
        rig::PlausibilityConfig,
        rig::ProxyMaterials,
        lod::LodView,
        lod::LodStats,
        roam::RoamSettings,
        roam::RoamMap,
        roam::RoamStats,
        roam::RoamDebugSettings,
        texturing::TexturingSettings,
        texturing::LandscapeMaterials,
        walk::WalkSettings,
        tiles::TilesStats,
    ];
    #[cfg(feature = "panel")]
    {
        use bevy_walkthrough::panel;
        resources.extend(types![
            panel::PanelSettings,
            panel::FrameTimes,
            panel::HelpSettings,
            panel::PoseShortcuts,
            panel::pose::PosePanelState,
            panel::motion::MotionPanelState,
        ]);
    }
    let registry = app.world().resource::<AppTypeRegistry>().read();
    let mut missing = Vec::new();
    for (id, name) in components {
        if registry.get(id).is_none() {
            missing.push(format!("{name} is not registered"));
        } else if registry.get_type_data::<ReflectComponent>(id).is_none() {
            missing.push(format!("{name} has no ReflectComponent"));
        }
    }
    for (id, name) in resources {
        if registry.get(id).is_none() {
            missing.push(format!("{name} is not registered"));
        } else if registry.get_type_data::<ReflectResource>(id).is_none() {
            missing.push(format!("{name} has no ReflectResource"));
        }
    }
    assert!(missing.is_empty(), "{}", missing.join("\n"));
}

#[test]
fn the_rig_plugin_alone_rigs_the_prototype_and_plays_from_the_library() {
    let mut app = app_with(RigPlugin::default());
    let started = std::time::Instant::now();
    loop {
        run_frames(&mut app, 5);
        let world = app.world_mut();
        let prepared = world
            .query::<&bevy_walkthrough::rig::CharacterMotions>()
            .iter(world)
            .any(|m| m.get("jumps").is_some());
        if prepared {
            break;
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the clip never became playable"
        );
    }
}

#[cfg(feature = "panel")]
mod panel {
    use bevy::ecs::system::RunSystemOnce;
    use bevy::prelude::*;
    use bevy_egui::egui;
    use bevy_walkthrough::panel::PanelSections;

    use super::{PLUGINS, app_with, plugin, run_frames};

    /// Draws every section the panel shows in `app` into one egui frame; returns the titles.
    fn draw_sections(app: &mut App) -> Vec<String> {
        let sections = app.world().resource::<PanelSections>().0.clone();
        let ctx = egui::Context::default();
        let world = app.world_mut();
        let mut drawn = Vec::new();
        let mut output = ctx.run_ui(egui::RawInput::default(), |ui| {
            for section in &sections {
                if !(section.shown)(world) {
                    continue;
                }
                world
                    .run_system_with(section.system, ui)
                    .unwrap_or_else(|e| panic!("section {}: {e}", section.title));
                drawn.push(section.title.clone());
            }
        });
        output.textures_delta.clear(); // nothing renders them here
        drawn
    }

    #[test]
    fn the_panel_alone_and_beside_each_plugin_draws_only_sections_that_work() {
        let mut alone = app_with(bevy_walkthrough::panel::PanelPlugin);
        run_frames(&mut alone, 10);
        let drawn = draw_sections(&mut alone);
        assert_eq!(
            drawn,
            ["Scene", "Frame time"],
            "no plugin, no section of it"
        );
        // The help overlay's parameters are there without WalkPlugin (it runs in egui's
        // pass, which a window-less app never has: run it here).
        let help: Result<Result, _> = alone
            .world_mut()
            .run_system_once(bevy_walkthrough::panel::help::show_help);
        assert!(help.is_ok(), "{:?}", help.err());
        for &name in PLUGINS.iter().filter(|&&n| n != "panel") {
            let mut app = app_with(|app: &mut App| {
                plugin(name, app);
                plugin("panel", app);
            });
            run_frames(&mut app, 10);
            let drawn = draw_sections(&mut app);
            let wanted: &[&str] = match name {
                "rig" => &["Motion library", "Pose editor"],
                "lod" => &["Level of detail"],
                "roam" => &["Roaming"],
                _ => &[],
            };
            for title in wanted {
                assert!(drawn.iter().any(|d| d == title), "{name}: {drawn:?}");
            }
        }
    }
}

#[test]
fn the_readme_snippet_is_the_quickstart_example() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).expect("README.md");
    let example =
        std::fs::read_to_string(root.join("examples/quickstart.rs")).expect("quickstart.rs");
    let first_line = example.lines().next().expect("a first line");
    let start = readme
        .find(first_line)
        .expect("the README shows examples/quickstart.rs");
    let block = &readme[start..];
    let block = &block[..block.find("```").expect("the code block ends")];
    assert_eq!(
        block, example,
        "README snippet and examples/quickstart.rs differ"
    );
}

#[test]
fn the_crate_schedule_has_no_ambiguous_system_order() {
    use bevy::ecs::schedule::{LogLevel, ScheduleBuildSettings, ScheduleLabel};
    let mut app = app_with(|app: &mut App| {
        for &name in PLUGINS {
            plugin(name, app);
        }
    });
    // Every main schedule: two systems touching the same data, one of them the crate's, must
    // be ordered. Bevy's own pairs are Bevy's business, and so is the order against exclusive
    // systems of other crates (`apply_deferred`, egui's pass), which conflict on the world.
    let schedules = [
        First.intern(),
        PreUpdate.intern(),
        Update.intern(),
        PostUpdate.intern(),
        Last.intern(),
    ];
    let mut ambiguous = Vec::new();
    for label in schedules {
        app.world_mut()
            .try_schedule_scope(label, |world, schedule| {
                schedule.set_build_settings(ScheduleBuildSettings {
                    ambiguity_detection: LogLevel::Warn,
                    ..default()
                });
                schedule.initialize(world).expect("the schedule builds");
                let names: std::collections::HashMap<_, _> = schedule
                    .systems()
                    .expect("initialised")
                    .map(|(key, system)| (key, system.name().to_string()))
                    .collect();
                let name = |key| names.get(&key).cloned().unwrap_or_default();
                let components = world.components();
                for (a, b, on) in &schedule.graph().conflicting_systems().0 {
                    let (a, b) = (name(*a), name(*b));
                    let ours = |n: &str| n.starts_with("bevy_walkthrough::");
                    if (ours(&a) || ours(&b)) && !on.is_empty() {
                        let on: Vec<_> =
                            on.iter().filter_map(|c| components.get_name(*c)).collect();
                        ambiguous.push(format!("{label:?}: {a} / {b} on {on:?}"));
                    }
                }
            })
            .expect("the schedule exists");
    }
    assert!(ambiguous.is_empty(), "{}", ambiguous.join("\n"));
}
