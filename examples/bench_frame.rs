//! Frame cost of the crate's systems (paper IV: the walkthrough must stay fluent): a headless
//! app with every plugin, 10 000 meshes with generated LODs and 1 000 roaming agents on a
//! 100 m field with obstacles, no rendering. Prints one JSON object: mean and p95 wall time
//! per frame of each plugin's system sets, of the whole frame, and the crate's fraction.
//!
//! ```text
//! cargo run --release --example bench_frame [-- --frames N --lod N --agents N]
//! cargo run --release --example bench_frame -- --city FILE.shp [--rules ASSET] [--crs CRS] [--cell M]
//! ```
//!
//! `--city` measures a city instead (paper III.B): the shapefile loaded by the `gis` asset
//! loader with the rule file `--rules` (an asset path, e.g. `rules/nyc.rules.ron`) and, for a
//! file without `.prj`, the coordinate system `--crs`; its scene spawned with `AutoLod`, the
//! `--agents` roaming its streets on a nav grid of `--cell` metres (default 1, the city
//! example's), `--lod` unused.
//!
//! The schedules run single-threaded and the timed sets are chained, each between two stamp
//! systems, so each set's time is its own. Agents get a new random target on arrival (fixed
//! seed), so planning and re-planning stay in the measured frames. Measurement starts once
//! every LOD chain is built and the nav map is ready.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use bevy::animation::AnimationPlugin;
use bevy::asset::io::AssetSourceBuilder;
use bevy::asset::{AssetPlugin, LoadState};
use bevy::ecs::schedule::{InternedSystemSet, ScheduleLabel, SingleThreadedExecutor};
use bevy::image::ImagePlugin;
use bevy::input::InputPlugin;
use bevy::mesh::MeshPlugin;
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy::world_serialization::WorldSerializationPlugin;
use bevy_walkthrough::gis::{BuildingInfo, City, GisSystems, ShapefileLoaderSettings};
use bevy_walkthrough::lod::LodSystems;
use bevy_walkthrough::lod::chain::ChainOptions;
use bevy_walkthrough::prelude::*;
use bevy_walkthrough::rig::{RigPlugin, RigSystems};
use bevy_walkthrough::roam::RoamSystems;
use bevy_walkthrough::scene::SceneSystems;
use bevy_walkthrough::texturing::TexturingSystems;
use bevy_walkthrough::walk::WalkSystems;

struct Options {
    frames: usize,
    lod: usize,
    agents: usize,
    city: Option<PathBuf>,
    rules: Option<String>,
    crs: Option<String>,
    cell: f32,
}

fn options() -> Result<Options, String> {
    let mut o = Options {
        frames: 300,
        lod: 10_000,
        agents: 1_000,
        city: None,
        rules: None,
        crs: None,
        cell: 1.0,
    };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let value = args.next().ok_or(format!("{arg} needs a value"))?;
        let number = || value.parse().map_err(|e| format!("{arg}: {e}"));
        match arg.as_str() {
            "--frames" => o.frames = number()?,
            "--lod" => o.lod = number()?,
            "--agents" => o.agents = number()?,
            "--city" => o.city = Some(PathBuf::from(value)),
            "--rules" => o.rules = Some(value),
            "--crs" => o.crs = Some(value),
            "--cell" => o.cell = value.parse().map_err(|e| format!("{arg}: {e}"))?,
            _ => return Err(format!("unknown argument {arg}")),
        }
    }
    Ok(o)
}

/// Per-set wall times of the current frame, and of every measured frame.
#[derive(Resource, Default)]
struct Timings {
    started: BTreeMap<&'static str, Instant>,
    this_frame: BTreeMap<&'static str, Duration>,
    measuring: bool,
    frames: BTreeMap<&'static str, Vec<f64>>,
}

/// Runs `sets` of `schedule` one after the other, each between two stamps, and accounts the
/// time between the stamps around a set under its name. Chained, nothing else can run inside
/// a window, so the windows never overlap and their sum never exceeds the frame.
fn time_chain(
    app: &mut App,
    schedule: impl ScheduleLabel + Clone,
    sets: &[(&'static str, InternedSystemSet)],
) {
    let stamp = |name: &'static str, closes: bool| {
        move |mut t: ResMut<Timings>| {
            let now = Instant::now();
            if closes {
                if let Some(start) = t.started.remove(name) {
                    *t.this_frame.entry(name).or_default() += now - start;
                }
            } else {
                t.started.insert(name, now);
            }
        }
    };
    for (i, &(name, set)) in sets.iter().enumerate() {
        app.add_systems(schedule.clone(), stamp(name, false).in_set(Stamp(i, 0)))
            .add_systems(schedule.clone(), stamp(name, true).in_set(Stamp(i, 1)))
            .configure_sets(schedule.clone(), (Stamp(i, 0), set, Stamp(i, 1)).chain());
        if i > 0 {
            app.configure_sets(schedule.clone(), Stamp(i - 1, 1).before(Stamp(i, 0)));
        }
    }
}

/// The stamps before (`0`) and after (`1`) the `n`-th timed set.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct Stamp(usize, u8);

fn main() {
    let options = match options() {
        Ok(o) => o,
        Err(e) => {
            eprintln!(
                "{e}\nusage: bench_frame [--frames N] [--lod N] [--agents N] [--city FILE.shp [--rules ASSET] [--crs CRS] [--cell M]]"
            );
            std::process::exit(2);
        }
    };
    let mut app = App::new();
    if let Some(city) = &options.city {
        // The shapefile's folder as the `city://` asset source (before the asset plugin).
        let dir = city.parent().and_then(|d| d.canonicalize().ok());
        let dir = dir.unwrap_or_else(|| PathBuf::from("."));
        app.register_asset_source(
            "city",
            AssetSourceBuilder::platform_default(&dir.to_string_lossy(), None),
        );
    }
    app.add_plugins((
        MinimalPlugins,
        TransformPlugin,
        InputPlugin,
        AssetPlugin::default(),
        ImagePlugin::default(),
        MeshPlugin,
        AnimationPlugin,
        WorldSerializationPlugin,
        WalkthroughPlugins.set(RigPlugin {
            mesh_picking: false,
        }),
    ))
    .init_asset::<StandardMaterial>()
    .init_resource::<Timings>()
    .insert_resource(Area(48.0))
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f32(
        1.0 / 60.0,
    )))
    .add_observer(walk_on);
    for schedule in [Update.intern(), PostUpdate.intern()] {
        app.edit_schedule(schedule, |s| {
            s.set_executor(SingleThreadedExecutor::new());
        });
    }
    // The crate's order in Update (docs: the *Systems sets of each plugin).
    let update = [
        ("scene", SceneSystems::Autoplay.intern()),
        ("rig", RigSystems::Prepare.intern()),
        ("rig", RigSystems::Pointer.intern()),
        ("roam", RoamSystems::Map.intern()),
        ("roam", RoamSystems::Input.intern()),
        ("roam", RoamSystems::Plan.intern()),
        ("roam", RoamSystems::Move.intern()),
        ("walk", WalkSystems::Steer.intern()),
        ("rig", RigSystems::Gizmos.intern()),
        ("texturing", TexturingSystems::Spawn.intern()),
        ("texturing", TexturingSystems::Animate.intern()),
        ("lod", LodSystems::Generate.intern()),
        ("gis", GisSystems::Select.intern()),
    ];
    time_chain(&mut app, Update, &update);
    let post_update = [
        ("scene", SceneSystems::Place.intern()),
        ("rig", RigSystems::Check.intern()),
    ];
    time_chain(&mut app, PostUpdate, &post_update);
    app.finish();
    app.cleanup();
    if options.city.is_some() {
        populate_city(&mut app, &options);
    } else {
        populate(&mut app, &options);
    }
    let setup = Instant::now();
    let mut told = 0;
    while !ready(&mut app, &options) {
        if setup.elapsed().as_secs() >= told + 30 {
            told = setup.elapsed().as_secs();
            let world = app.world();
            let lod = world.resource::<LodStats>();
            let layers = world.resource::<RoamMap>().layers().len();
            eprintln!(
                "setup {told} s: LOD chains {} built, {} pending; nav map layers {layers}",
                lod.generated, lod.pending
            );
        }
        if setup.elapsed() > Duration::from_secs(600) {
            eprintln!("LOD chains or the nav map not ready after 10 minutes");
            std::process::exit(1);
        }
        app.update();
        collect(app.world_mut()); // drops the set times of setup frames
    }
    let setup_s = setup.elapsed().as_secs_f64();
    app.world_mut().resource_mut::<Timings>().measuring = true;
    let mut frame_ms = Vec::with_capacity(options.frames);
    for _ in 0..options.frames {
        let start = Instant::now();
        app.update();
        frame_ms.push(start.elapsed().as_secs_f64() * 1e3);
        collect(app.world_mut());
    }
    let lod_entities = app
        .world_mut()
        .query_filtered::<(), With<AutoLod>>()
        .iter(app.world())
        .count();
    report(&app, &options, lod_entities, &frame_ms, setup_s);
}

/// A 100 m floor, 200 boxes on it, `lod` LOD meshes in a grid and `agents` roaming agents.
fn populate(app: &mut App, options: &Options) {
    let world = app.world_mut();
    let mut meshes = world.resource_mut::<Assets<Mesh>>();
    let floor = meshes.add(Plane3d::default().mesh().size(100.0, 100.0));
    let block = meshes.add(Cuboid::new(2.0, 2.0, 2.0));
    let rock = meshes.add(Sphere::new(0.4).mesh().uv(24, 12));
    let material = world
        .resource_mut::<Assets<StandardMaterial>>()
        .add(StandardMaterial::default());
    world.spawn((Mesh3d(floor), Transform::default(), RoamGround));
    let mut rng = Lcg(7);
    for _ in 0..200 {
        let at = Vec3::new(rng.range(-45.0, 45.0), 1.0, rng.range(-45.0, 45.0));
        world.spawn((
            Mesh3d(block.clone()),
            Transform::from_translation(at),
            RoamObstacle,
        ));
    }
    let lod = AutoLod {
        chain: ChainOptions {
            measure: None,
            ..default()
        },
        ..default()
    };
    let side = (options.lod as f32).sqrt().ceil() as usize;
    for i in 0..options.lod {
        let (x, z) = ((i % side) as f32, (i / side) as f32);
        let at = Vec3::new(x - side as f32 / 2.0, 3.0, z - side as f32 / 2.0);
        world.spawn((
            Mesh3d(rock.clone()),
            MeshMaterial3d(material.clone()),
            Transform::from_translation(at),
            lod.clone(),
        ));
    }
    for _ in 0..options.agents {
        let from = Vec3::new(rng.range(-48.0, 48.0), 0.0, rng.range(-48.0, 48.0));
        let to = Vec3::new(rng.range(-48.0, 48.0), 0.0, rng.range(-48.0, 48.0));
        world.spawn((
            Transform::from_translation(from),
            Roam::to(to).with_speed(1.5),
        ));
    }
    world.spawn((
        Camera3d::default(),
        Transform::from_xyz(0.0, 1.7, 50.0),
        WalkCamera::default(),
    ));
}

/// The city of `--city`, loading, and the camera; its agents come once it stands.
fn populate_city(app: &mut App, options: &Options) {
    let city = options.city.as_ref().expect("--city");
    let file = city
        .file_name()
        .map_or(String::new(), |f| f.to_string_lossy().into());
    let (rules, crs) = (options.rules.clone(), options.crs.clone());
    let handle: Handle<City> = app
        .world()
        .resource::<AssetServer>()
        .load_builder()
        .with_settings(move |s: &mut ShapefileLoaderSettings| {
            s.rules = rules.clone();
            s.crs = crs.clone();
            s.ground = true;
        })
        .load(format!("city://{file}"));
    let world = app.world_mut();
    world.insert_resource(RoamSettings {
        cell_size: options.cell,
        ..default()
    });
    world.insert_resource(CityHandle(handle));
    world.spawn((
        Camera3d::default(),
        Transform::from_xyz(0.0, 1.7, 0.0),
        WalkCamera::default(),
    ));
}

/// The `--city` being loaded.
#[derive(Resource)]
struct CityHandle(Handle<City>);

/// Half the side of the square the agents walk in, metres around the origin.
#[derive(Resource)]
struct Area(f32);

/// Every LOD chain built and the nav map in place; a `--city` is spawned, with its agents,
/// once it has loaded (a failed load ends the run).
fn ready(app: &mut App, options: &Options) -> bool {
    if let Some(handle) = app
        .world()
        .get_resource::<CityHandle>()
        .map(|h| h.0.clone())
    {
        let world = app.world_mut();
        if let Some(LoadState::Failed(e)) = world.resource::<AssetServer>().get_load_state(&handle)
        {
            eprintln!("the city did not load: {e}");
            std::process::exit(1);
        }
        let Some(city) = world.resource::<Assets<City>>().get(&handle) else {
            return false;
        };
        let (scene, report) = (city.scene.clone(), city.report.clone());
        eprintln!(
            "city: {} buildings, {} triangles",
            report.built, report.triangles
        );
        world.remove_resource::<CityHandle>();
        world.spawn((WorldAssetRoot(scene), AutoLod::default()));
        spawn_agents(world, options.agents);
        return false;
    }
    let world = app.world();
    let lod = world.resource::<LodStats>();
    lod.pending == 0 && lod.generated > 0 && !world.resource::<RoamMap>().layers().is_empty()
}

/// `n` agents on random ground of the city's nav map, each walking to another such place.
fn spawn_agents(world: &mut World, n: usize) {
    // The city's extent: 40 % of its span around the centre (inside its ground).
    let span = world
        .query_filtered::<&Transform, With<BuildingInfo>>()
        .iter(world)
        .fold(0.0f32, |m, t| {
            m.max(t.translation.x.abs()).max(t.translation.z.abs())
        });
    let half = (span * 0.8).max(10.0);
    world.insert_resource(Area(half));
    let mut rng = Lcg(5);
    for _ in 0..n {
        let from = Vec3::new(rng.range(-half, half), 0.0, rng.range(-half, half));
        let to = Vec3::new(rng.range(-half, half), 0.0, rng.range(-half, half));
        world.spawn((
            Transform::from_translation(from),
            Roam::to(to).with_speed(1.5),
        ));
    }
}

/// A new random target for an agent that arrived (or found no way).
fn walk_on(
    arrived: On<Arrived>,
    mut agents: Query<&mut Roam>,
    area: Res<Area>,
    mut rng: Local<Option<Lcg>>,
) {
    let rng = rng.get_or_insert(Lcg(11));
    let half = area.0;
    if let Ok(mut roam) = agents.get_mut(arrived.entity) {
        roam.target = Some(Vec3::new(
            rng.range(-half, half),
            0.0,
            rng.range(-half, half),
        ));
    }
}

/// Moves this frame's set times into the measured series.
fn collect(world: &mut World) {
    let mut t = world.resource_mut::<Timings>();
    let frame = std::mem::take(&mut t.this_frame);
    if !t.measuring {
        return;
    }
    for name in ["roam", "lod", "rig", "walk", "texturing", "scene", "gis"] {
        let ms = frame.get(name).map_or(0.0, |d| d.as_secs_f64() * 1e3);
        t.frames.entry(name).or_default().push(ms);
    }
}

/// Mean and 95th percentile.
fn summary(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (0.0, 0.0);
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let p95 = sorted[((sorted.len() as f64 * 0.95).ceil() as usize).clamp(1, sorted.len()) - 1];
    (values.iter().sum::<f64>() / values.len() as f64, p95)
}

fn report(app: &App, options: &Options, lod_entities: usize, frame_ms: &[f64], setup_s: f64) {
    let timings = app.world().resource::<Timings>();
    let n = frame_ms.len();
    let crate_ms: Vec<f64> = (0..n)
        .map(|i| timings.frames.values().map(|v| v[i]).sum())
        .collect();
    let sets: Vec<String> = timings
        .frames
        .iter()
        .map(|(name, v)| {
            let (mean, p95) = summary(v);
            format!("\"{name}\": {{\"mean_ms\": {mean:.4}, \"p95_ms\": {p95:.4}}}")
        })
        .collect();
    let (frame_mean, frame_p95) = summary(frame_ms);
    let (crate_mean, crate_p95) = summary(&crate_ms);
    let stats = app.world().resource::<RoamStats>();
    let lod = app.world().resource::<LodStats>();
    println!(
        "{{\"city\": {}, \"frames\": {n}, \"lod_entities\": {}, \"lod_generated\": {}, \"agents\": {}, \"plans\": {}, \"setup_s\": {setup_s:.1}, \"frame\": {{\"mean_ms\": {frame_mean:.4}, \"p95_ms\": {frame_p95:.4}}}, \"crate\": {{\"mean_ms\": {crate_mean:.4}, \"p95_ms\": {crate_p95:.4}}}, \"crate_fraction\": {:.3}, \"sets\": {{{}}}}}",
        options
            .city
            .as_ref()
            .map_or("null".to_string(), |c| format!(
                "{:?}",
                c.display().to_string()
            )),
        lod_entities,
        lod.generated,
        options.agents,
        stats.plans,
        if frame_mean > 0.0 {
            crate_mean / frame_mean
        } else {
            0.0
        },
        sets.join(", ")
    );
}

/// A small fixed-seed generator (the layout is the same on every run).
struct Lcg(u64);

impl Lcg {
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 40) as f32 / (1u64 << 24) as f32)
    }
}
