//! A city from a shapefile (paper III.B): the building footprints of lower Manhattan
//! (`gis/nyc-buildings` of the test corpus) pulled up into models with facades by the rule
//! file `assets/rules/nyc.rules.ron`, on roamable ground (1 m nav cells), with generated LODs,
//! walked through with the walkthrough camera. The view starts over the whole district (scroll
//! zooms, right-drag turns); click a building for its attributes in the panel; Tab walks the
//! streets, where a click on the ground roams there.
//!
//! ```text
//! cargo run --release --example city
//! cargo run --example city -- --screenshot city.png [--frames N]
//! ```
//!
//! The corpus is found at `$WALKTHROUGH_CORPUS` or `../shared/corpus`; without it a synthetic
//! city of 2 000 footprints (`gis::synthetic`) is written to `target/city/` and shown instead.

use std::path::PathBuf;

use bevy::asset::LoadState;
use bevy::asset::io::AssetSourceBuilder;
use bevy::prelude::*;
use bevy_walkthrough::gis::{City, ShapefileLoaderSettings, synthetic};
use bevy_walkthrough::prelude::*;
use bevy_walkthrough::walk::steer::{Look, Orbit};

#[path = "support/shot.rs"]
mod shot;
use shot::ShotOptions;

/// A transverse Mercator true to scale at the synthetic city's origin.
const LOCAL_TM: &str =
    "+proj=tmerc +lat_0=40.7 +lon_0=-74.0 +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m";

/// The shapefile to show, its rule file, and the CRS it needs when it has no `.prj`.
#[derive(Resource, Debug, Clone)]
struct Source {
    dir: PathBuf,
    file: String,
    rules: &'static str,
    crs: Option<&'static str>,
}

fn source() -> Source {
    let corpus = std::env::var_os("WALKTHROUGH_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("../shared/corpus"));
    let nyc = corpus.join("gis/nyc-buildings");
    if nyc.join("buildings.shp").is_file() {
        return Source {
            dir: nyc,
            file: "buildings.shp".into(),
            rules: "rules/nyc.rules.ron",
            crs: None,
        };
    }
    let dir = PathBuf::from("target/city");
    std::fs::create_dir_all(&dir).expect("target/city");
    synthetic::write_shapefile(&dir.join("synthetic.shp"), synthetic::footprints(2000, 1))
        .expect("write the synthetic city");
    Source {
        dir,
        file: "synthetic.shp".into(),
        rules: "rules/synthetic.rules.ron",
        crs: Some(LOCAL_TM),
    }
}

fn main() {
    let options = ShotOptions::or_exit(90, "city");
    let window = options.window("bevy_walkthrough: city from a shapefile");
    let source = source();
    // Bevy resolves relative source paths against the executable; this one is the user's.
    let dir = std::fs::canonicalize(&source.dir).unwrap_or_else(|_| source.dir.clone());
    let mut app = App::new();
    // The shapefile's folder as the `city://` asset source (before the asset plugin).
    app.register_asset_source(
        "city",
        AssetSourceBuilder::platform_default(&dir.to_string_lossy(), None),
    )
    .add_plugins((
        DefaultPlugins.set(WindowPlugin {
            primary_window: Some(window),
            ..default()
        }),
        WalkthroughPlugins,
        PanelPlugin,
    ))
    .insert_resource(source)
    .insert_resource(options.clone())
    // Orbit out to the whole district.
    .insert_resource(WalkSettings {
        orbit_distance: (1.0, 5000.0),
        ..default()
    })
    // Metre cells: a district of a few square kilometres stays a few million cells.
    .insert_resource(RoamSettings {
        cell_size: 1.0,
        ..default()
    })
    .add_systems(Startup, setup)
    .add_systems(Update, spawn_city);
    if options.screenshot.is_some() {
        app.add_systems(Update, take_screenshot);
    }
    app.run();
}

#[derive(Resource)]
struct CityHandle(Handle<City>);

fn setup(mut commands: Commands, assets: Res<AssetServer>, source: Res<Source>) {
    let (rules, crs) = (source.rules.to_string(), source.crs.map(String::from));
    let city = assets
        .load_builder()
        .with_settings(move |s: &mut ShapefileLoaderSettings| {
            s.rules = Some(rules.clone());
            s.crs = crs.clone();
            s.ground = true;
        })
        .load(format!("city://{}", source.file));
    commands.insert_resource(CityHandle(city));
    // The whole district in view from above its south-east corner; scroll zooms in, Tab
    // walks the streets.
    let orbit = Orbit {
        focus: Vec3::ZERO,
        look: Look {
            yaw: 0.7,
            pitch: -0.45,
        },
        distance: 1500.0,
    };
    commands.spawn((
        Camera3d::default(),
        // A district is kilometres across: see past Bevy's default 1 km far plane.
        Projection::Perspective(PerspectiveProjection {
            far: 20_000.0,
            ..default()
        }),
        WalkCamera {
            view: View::Orbit,
            orbit,
            ..default()
        },
        Roam::idle().with_ground_offset(1.7).with_speed(6.0),
        ClickToRoam,
        ProceduralSky::default(),
    ));
    commands.spawn((
        // No shadow maps: cascades over kilometres are coarse.
        DirectionalLight {
            illuminance: 9000.0,
            ..default()
        },
        Transform::from_xyz(300.0, 800.0, 500.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
}

/// Spawns the city's scene once it is loaded (with generated LODs), and reports what was
/// built; a city that fails to load ends the run with its error.
fn spawn_city(
    mut commands: Commands,
    handle: Res<CityHandle>,
    assets: Res<AssetServer>,
    cities: Res<Assets<City>>,
    mut done: Local<bool>,
) {
    if *done {
        return;
    }
    if let Some(LoadState::Failed(e)) = assets.get_load_state(&handle.0) {
        error!("the city did not load: {e}");
        std::process::exit(1);
    }
    let Some(city) = cities.get(&handle.0) else {
        return;
    };
    *done = true;
    let r = &city.report;
    info!(
        "city: {} buildings, {} triangles; skipped {} by rule, {} unreadable, {} rejected; heights {:?} (field, storeys, default); frame origin {:?}",
        r.built,
        r.triangles,
        r.skipped_by_rule,
        r.unreadable,
        r.extrude_failed,
        r.heights,
        city.origin
    );
    commands.spawn((WorldAssetRoot(city.scene.clone()), AutoLod::default()));
}

/// `--screenshot`: once the city stands, `--frames` frames later, saves the window and exits.
fn take_screenshot(
    mut commands: Commands,
    options: Res<ShotOptions>,
    buildings: Query<(), With<BuildingInfo>>,
    mut frames: Local<u32>,
) {
    if buildings.is_empty() {
        return;
    }
    *frames += 1;
    if *frames == options.frames
        && let Some(path) = options.screenshot.clone()
    {
        shot::save_and_exit(&mut commands, path, true);
    }
}
