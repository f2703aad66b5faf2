//! Streaming 3D Tiles: the kernel's traversal against CesiumJS' own selections on the corpus
//! tilesets (corpus suite, oracles in `tests/fixtures/tiles_oracle/`), the invalid corpus,
//! REPLACE without holes while tiles trickle in, big coordinates, and `TilesPlugin` in a
//! headless app streaming the tileset the exporter wrote from the shipped `.3ds` scene.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use bevy::prelude::*;
use bevy_walkthrough::gis::crs::{Geodetic, LocalFrame};
use bevy_walkthrough::tiles::stream::frame::{RenderFrame, Y_UP_TO_Z_UP};
use bevy_walkthrough::tiles::stream::settle::{files_below, serve, settle};
use bevy_walkthrough::tiles::stream::tree::TileId;
use bevy_walkthrough::tiles::stream::{StreamOptions, TileStream, ViewCamera};
use bevy_walkthrough::tiles::{
    self, TilesCamera, TilesFrame, TilesPlugin, TilesStats, Tileset, TilesetStream,
};
use glam::DVec3;
use serde_json::Value;

use crate::app::{headless_with, run_until, temp_dir};

/// `assets/`: its `tiles/rock/` is the shipped rock as `export_tiles` writes it, placed on
/// the globe (a REPLACE tree of 9 tiles; checked by
/// [`the_shipped_tileset_is_what_the_exporter_writes`]).
fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets")
}

fn rock() -> PathBuf {
    assets().join("tiles/rock")
}

#[test]
fn the_shipped_tileset_is_what_the_exporter_writes() {
    let bytes = std::fs::read(assets().join("models/fels.3ds")).unwrap();
    let mut scene = tiles::scene_from_3ds(&bytes, "fels.3ds").unwrap();
    scene.frame = Some(LocalFrame::new(Geodetic::new(11.97, 57.7, 30.0)).unwrap());
    let mut options = tiles::ExportOptions::default();
    options.tiling.max_triangles = scene.triangle_count() / 8;
    let out = temp_dir("tiles_stream_rock").join("rock");
    tiles::export(scene, &options, &out, &mut |_| {}).unwrap();
    let files = |dir: &Path| -> Vec<(String, Vec<u8>)> {
        let mut all: Vec<_> = ["tileset.json".to_string()]
            .into_iter()
            .chain(
                std::fs::read_dir(dir.join("tiles"))
                    .unwrap()
                    .map(|e| format!("tiles/{}", e.unwrap().file_name().to_string_lossy())),
            )
            .map(|f| (f.clone(), std::fs::read(dir.join(&f)).unwrap()))
            .collect();
        all.sort();
        all
    };
    let stale = format!(
        "assets/tiles/rock is stale: replace it with {}",
        out.display()
    );
    assert!(files(&out) == files(&rock()), "{stale}");
}

/// A camera `distance` metres from the root volume's centre, looking at it from above.
fn camera_over(stream: &TileStream, distance: f64) -> ViewCamera {
    let centre = stream.tree.tiles[0].volume.center();
    let up = centre.normalize();
    let east = DVec3::Z.cross(up).normalize();
    let at = centre + (up * 0.8 + east * 0.6) * distance;
    ViewCamera::new(at, centre - at, up, 60f64.to_radians(), [800.0, 600.0])
}

fn open(
    dir: &Path,
    file: &str,
    sse: f64,
) -> (
    TileStream,
    impl FnMut(&str) -> Result<Vec<u8>, String> + use<>,
) {
    let mut fetch = files_below(dir);
    let options = StreamOptions {
        maximum_screen_space_error: sse,
        ..Default::default()
    };
    let (stream, _) = TileStream::new(&fetch(file).unwrap(), file, options).unwrap();
    (stream, fetch)
}

fn descendants_selected(stream: &TileStream, t: TileId, selected: &BTreeSet<TileId>) -> bool {
    stream.tree.tiles[t]
        .children
        .iter()
        .any(|&c| selected.contains(&c) || descendants_selected(stream, c, selected))
}

#[test]
fn replace_parents_stay_drawn_until_their_children_are_ready() {
    let dir = rock();
    let (mut stream, mut fetch) = open(&dir, "tileset.json", 2.0);
    let camera = camera_over(&stream, 25.0);
    let (mut queue, mut previous, mut replaced) = (Vec::new(), BTreeSet::new(), 0);
    for frame in 0..2000 {
        let update = stream.update(&camera);
        queue.extend(update.start);
        let selected: BTreeSet<TileId> = update.selected.iter().copied().collect();
        for &t in &selected {
            let mut at = stream.tree.tiles[t].parent;
            while let Some(p) = at {
                assert!(
                    !selected.contains(&p),
                    "frame {frame}: a tile and its ancestor are both drawn"
                );
                at = stream.tree.tiles[p].parent;
            }
        }
        for &t in previous.difference(&selected) {
            if descendants_selected(&stream, t, &selected) {
                replaced += 1;
                for &c in &stream.tree.tiles[t].children {
                    let tile = &stream.tree.tiles[c];
                    let covered =
                        selected.contains(&c) || descendants_selected(&stream, c, &selected);
                    assert!(
                        !tile.now.visible || covered,
                        "frame {frame}: {} left a hole at {}",
                        stream.tree.tiles[t].id,
                        tile.id
                    );
                }
            }
        }
        // One request comes back per frame, oldest first: the root, then its children.
        if !queue.is_empty() {
            let request = queue.remove(0);
            serve(&mut stream, &request, &mut fetch).unwrap();
        } else if selected == previous {
            break;
        }
        previous = selected;
    }
    assert!(replaced >= 1, "the camera makes the root refine");
    let (mut fresh, mut fetch) = open(&dir, "tileset.json", 2.0);
    let settled = settle(&mut fresh, &camera, &mut fetch, 1000);
    let ids: BTreeSet<String> = previous
        .iter()
        .map(|&t| stream.tree.tiles[t].id.clone())
        .collect();
    let want: BTreeSet<String> = settled.selected.iter().map(|s| s.tile.clone()).collect();
    assert_eq!(ids, want, "trickling in ends where loading at once does");
}

#[test]
fn big_coordinates_land_within_a_millimetre() {
    let place = LocalFrame::new(Geodetic::new(11.97, 57.7, 30.0)).unwrap();
    let model = place.enu_to_ecef() * Y_UP_TO_Z_UP;
    let vertex = DVec3::new(12.345, 6.789, -3.21);
    let ecef = model.transform_point3(vertex);
    assert!(ecef.length() > 6.3e6);
    let mut frame = RenderFrame::at(place.origin_ecef());
    frame.recenter(Vec3::new(1500.0, 40.0, -900.0)); // the camera walked off
    let exact = frame.to_render(ecef);
    let drawn = frame
        .render_matrix(model)
        .transform_point3(vertex.as_vec3());
    let error = (drawn.as_dvec3() - exact).length();
    assert!(error < 1e-3, "{error} m");
    // Without the floating origin (ECEF straight into f32) the same vertex is metres off.
    let naive = model
        .as_mat4()
        .transform_point3(vertex.as_vec3())
        .as_dvec3();
    let naive_error = (frame.to_render(naive) - exact).length();
    assert!(
        naive_error > 0.05,
        "{naive_error} m: the test would not notice"
    );
    eprintln!("render error {error:e} m with the floating origin, {naive_error} m without");
}

#[test]
fn the_plugin_streams_the_tiles_the_kernel_selects() {
    let mut app = headless_with(&assets(), TilesPlugin);
    let tileset = app
        .world_mut()
        .spawn(Tileset {
            maximum_screen_space_error: 2.0,
            ..Tileset::new("tiles/rock/tileset.json")
        })
        .id();
    let camera = app
        .world_mut()
        .spawn((
            Camera3d::default(),
            TilesCamera {
                viewport: Some(UVec2::new(800, 600)),
            },
        ))
        .id();
    run_until(&mut app, 600, |w| w.contains_resource::<TilesFrame>());
    app.world_mut()
        .entity_mut(camera)
        .insert(Transform::from_xyz(0.0, 20.0, 15.0).looking_at(Vec3::ZERO, Vec3::Y));
    let mut quiet = 0;
    run_until(&mut app, 3000, |w| {
        let s = *w.resource::<TilesStats>();
        quiet = if s.in_flight == 0 && s.visible > 0 {
            quiet + 1
        } else {
            0
        };
        quiet > 10
    });
    let world = app.world_mut();
    let frame = world.resource::<TilesFrame>().frame;
    let t = world
        .get::<GlobalTransform>(camera)
        .unwrap()
        .compute_transform();
    let view = ViewCamera::new(
        frame.to_ecef(t.translation.as_dvec3()),
        frame.direction_to_ecef(t.forward().as_vec3().as_dvec3()),
        frame.direction_to_ecef(t.up().as_vec3().as_dvec3()),
        std::f64::consts::FRAC_PI_4,
        [800.0, 600.0],
    );
    let streamed = world
        .get::<TilesetStream>(tileset)
        .unwrap()
        .stream()
        .unwrap();
    let drawn: BTreeSet<String> = world
        .get::<TilesetStream>(tileset)
        .unwrap()
        .selected()
        .iter()
        .map(|&t| streamed.tree.tiles[t].id.clone())
        .collect();
    let (mut kernel, mut fetch) = open(&rock(), "tileset.json", 2.0);
    let want: BTreeSet<String> = settle(&mut kernel, &view, &mut fetch, 1000)
        .selected
        .into_iter()
        .map(|s| s.tile)
        .collect();
    assert!(want.len() > 1, "the camera refines past the root: {want:?}");
    assert_eq!(drawn, want);
    let shown = world
        .query::<(&Visibility, &bevy::world_serialization::WorldAssetRoot)>()
        .iter(world)
        .filter(|(v, _)| **v != Visibility::Hidden)
        .count();
    assert_eq!(shown, want.len(), "one shown instance per selected tile");
}

/// The tileset folder of an oracle file `Name__view.json`: the crate's rules tileset, or a
/// corpus sample.
fn oracle_tileset(name: &str) -> PathBuf {
    if name == "rules" {
        return Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/tiles_rules/rules");
    }
    let tiles = crate::corpus::path("tiles");
    let direct = tiles.join(name);
    match direct.join("tileset.json").exists() {
        true => direct,
        false => tiles.join("BoundingBoxTests").join(name),
    }
}

/// Runs the traversal for every stored CesiumJS view (`tests/fixtures/tiles_oracle`) of the
/// tilesets `keep` accepts and checks the same tiles are selected, each with the same SSE
/// (or, for a leaf, whose SSE is 0, the same distance; a refining REPLACE tile's reported
/// distance is its nearest child's, which Cesium writes over it for load priority after its
/// SSE was computed). Returns the views per tileset.
fn compare_with_cesium(keep: impl Fn(&str) -> bool) -> std::collections::BTreeMap<String, usize> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/tiles_oracle");
    let mut views = std::collections::BTreeMap::new();
    let mut mismatches = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let name = stem.split("__").next().unwrap().to_string();
        if path.extension().is_none_or(|e| e != "json") || !keep(&name) {
            continue;
        }
        let oracle: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        *views.entry(name.clone()).or_default() += 1;
        let camera = ViewCamera::from_cesium_report(&oracle["camera"]).unwrap();
        let sse = oracle["maximum_screen_space_error"].as_f64().unwrap();
        let (mut stream, mut fetch) = open(&oracle_tileset(&name), "tileset.json", sse);
        let run = settle(&mut stream, &camera, &mut fetch, 10_000);
        assert!(
            run.settled && run.failures.is_empty(),
            "{stem}: {:?}",
            run.failures
        );
        let cesium = oracle["selected"].as_array().unwrap();
        let ours: BTreeSet<&str> = run.selected.iter().map(|s| s.tile.as_str()).collect();
        let theirs: BTreeSet<&str> = cesium.iter().map(|s| s["tile"].as_str().unwrap()).collect();
        if ours != theirs {
            mismatches.push(format!("{stem}: ours {ours:?}, Cesium's {theirs:?}"));
            continue;
        }
        for (mine, cesium) in run.selected.iter().zip(cesium) {
            let leaf = cesium["geometric_error"].as_f64() == Some(0.0);
            let (key, a) = match leaf {
                false => ("screen_space_error", mine.screen_space_error),
                true => ("distance_to_camera", mine.distance_to_camera),
            };
            let b = cesium[key].as_f64().unwrap();
            let close = (a - b).abs() <= 1e-6 * a.abs().max(b.abs()).max(1.0);
            assert!(close, "{stem} {}: {key} {a} vs Cesium's {b}", mine.tile);
        }
    }
    assert!(mismatches.is_empty(), "{}", mismatches.join("\n"));
    views
}

#[test]
fn the_stream_selects_what_cesium_selects_on_the_rules_tileset() {
    // Spheres, a scaled transform, an empty REPLACE tile, multiple contents, a content
    // volume behind the camera, a viewer request volume, ADD under REPLACE, a region and an
    // implicit octree with an external subtree buffer.
    let views = compare_with_cesium(|name| name == "rules");
    assert!(views["rules"] >= 8, "{views:?}");
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn the_stream_selects_what_cesium_selects_on_the_corpus() {
    let views = compare_with_cesium(|name| name != "rules");
    assert!(views.len() >= 11, "oracles for {views:?}");
    assert!(
        views.values().all(|&n| n >= 3),
        "three views or more per tileset: {views:?}"
    );
    let total: usize = views.values().sum();
    eprintln!(
        "{total} views of {} corpus tilesets select as CesiumJS does",
        views.len()
    );
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn every_invalid_corpus_tileset_gives_a_clear_error_and_no_panic() {
    let invalid = crate::corpus::path("tiles/invalid");
    let mut files: Vec<PathBuf> = crate::corpus::files("tiles/invalid", |p| {
        p.extension().is_some_and(|e| e == "json")
    })
    .into_iter()
    .filter(|p| p.parent() == Some(invalid.as_path()))
    .collect();
    files.push(invalid.join("TilesetOfTilesetsWithError/tileset.json"));
    assert!(files.len() >= 20, "{files:?}");
    for file in files {
        let dir = file.parent().unwrap();
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        let mut fetch = files_below(dir);
        let bytes = fetch(&name).unwrap();
        let options = StreamOptions {
            maximum_screen_space_error: 1e-9,
            ..Default::default()
        };
        let (mut stream, problems) = match TileStream::new(&bytes, &name, options) {
            Err(e) => {
                assert!(!e.to_string().is_empty());
                eprintln!("{name}: refused: {e}");
                continue;
            }
            Ok(s) => s,
        };
        let camera = camera_over(
            &stream,
            5.0 * stream.tree.tiles[0]
                .volume
                .bounding_sphere()
                .radius
                .max(1.0),
        );
        let run = settle(&mut stream, &camera, &mut fetch, 10_000);
        let errors: Vec<String> = problems
            .iter()
            .cloned()
            .chain(
                run.failures
                    .iter()
                    .map(|f| format!("{}: {}", f.uri, f.error)),
            )
            .collect();
        assert!(!errors.is_empty(), "{name}: loaded without an error");
        eprintln!("{name}: {}", errors.join("; "));
    }
}

#[test]
fn a_missing_root_is_a_failed_event_and_others_keep_streaming() {
    let mut app = headless_with(&assets(), TilesPlugin);
    app.world_mut().spawn(Tileset::new("nowhere/tileset.json"));
    let rock = app
        .world_mut()
        .spawn(Tileset::new("tiles/rock/tileset.json"))
        .id();
    app.world_mut().spawn((
        Camera3d::default(),
        TilesCamera {
            viewport: Some(UVec2::new(800, 600)),
        },
    ));
    let mut failures = Vec::new();
    run_until(&mut app, 600, |w| {
        let messages = w.resource::<Messages<tiles::TileFailed>>();
        failures.extend(messages.iter_current_update_messages().cloned());
        w.resource::<TilesStats>().visible > 0
    });
    assert!(
        failures
            .iter()
            .any(|f| f.path == "nowhere/tileset.json" && f.tile.is_empty()),
        "{failures:?}"
    );
    // A new path starts over: the rock's instances go, the new file's failure is reported.
    app.world_mut().get_mut::<Tileset>(rock).unwrap().path = "tiles/rock/gone.json".into();
    run_until(&mut app, 600, |w| {
        let messages = w.resource::<Messages<tiles::TileFailed>>();
        let gone = messages
            .iter_current_update_messages()
            .any(|f| f.path == "tiles/rock/gone.json");
        let instances = w
            .query::<&bevy::world_serialization::WorldAssetRoot>()
            .iter(w)
            .count();
        gone && instances == 0
    });
    assert_eq!(app.world().resource::<TilesStats>().visible, 0);
}
