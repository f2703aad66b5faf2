//! The 3D Tiles exporter on real inputs: a synthetic city and the shipped `.3ds` scene
//! (plain run), the nyc-buildings corpus city (corpus suite). Every test reads the written
//! tileset back and re-measures, for every tile, the distance from the full detail below
//! it (the leaves' files) to its content, more densely and with another seed than the
//! exporter did.

use std::path::Path;

use bevy_walkthrough::gis::city::CityOptions;
use bevy_walkthrough::gis::crs::{Crs, Geodetic};
use bevy_walkthrough::gis::read::Shapefile;
use bevy_walkthrough::gis::rules::Rules;
use bevy_walkthrough::gis::{Value, synthetic};
use bevy_walkthrough::lod::metrics::{Bvh, hausdorff_bound, one_sided, sample_surface};
use bevy_walkthrough::mesh::MeshData;
use bevy_walkthrough::tiles::content::read_glb;
use bevy_walkthrough::tiles::tileset::{Tile, Tileset};
use bevy_walkthrough::tiles::tiling::TilingOptions;
use bevy_walkthrough::tiles::{self, ExportOptions, TileScene, TilesError};
use serde_json::Value as Json;

use crate::app::temp_dir;

const LOCAL_TM: &str =
    "+proj=tmerc +lat_0=40.7 +lon_0=-74.0 +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m";

/// What [`check_tileset`] saw.
#[derive(Debug, Default)]
struct Seen {
    tiles: usize,
    depth: usize,
    inner: usize,
    /// Inner tiles whose error is their own measured distance (not raised to a child's).
    own_error: usize,
    leaf_triangles: usize,
}

/// One tile read back: its content and what is below it.
struct Read {
    mesh: MeshData,
    leaves: Vec<MeshData>,
}

/// Reads `dir/tileset.json` and checks every tile: leaves have error 0; an inner tile's
/// error is at least the re-measured one-sided Hausdorff distance from the leaves below to
/// its content and no more than 10 % above it, unless raised to a child's error; errors
/// never grow downwards; boxes hold their content and children; feature ids index the
/// tile's property table.
fn check_tileset(dir: &Path) -> Seen {
    let tileset: Tileset =
        serde_json::from_slice(&std::fs::read(dir.join("tileset.json")).unwrap()).unwrap();
    assert_eq!(tileset.asset.version, "1.1");
    assert!(tileset.geometric_error >= tileset.root.geometric_error);
    assert_eq!(tileset.root.refine.as_deref(), Some("REPLACE"));
    let mut seen = Seen::default();
    check_tile(dir, &tileset.root, 0, &mut seen);
    seen
}

fn check_tile(dir: &Path, tile: &Tile, depth: usize, seen: &mut Seen) -> Read {
    seen.tiles += 1;
    seen.depth = seen.depth.max(depth);
    let uri = &tile.content.as_ref().expect("every tile has content").uri;
    let (mesh, features) = read_glb(&std::fs::read(dir.join(uri)).unwrap()).unwrap();
    assert!(mesh.triangle_count() > 0, "{uri} is empty");
    assert!(
        mesh.triangle_materials
            .iter()
            .all(|&f| (f as usize) < features),
        "{uri}: a feature id past its {features} table rows"
    );
    for p in &mesh.positions {
        assert!(
            tile.bounding_volume.contains_y_up(*p),
            "{uri}: {p} outside its box"
        );
    }
    let children: Vec<Read> = tile
        .children
        .iter()
        .map(|c| check_tile(dir, c, depth + 1, seen))
        .collect();
    for (child, read) in tile.children.iter().zip(&children) {
        assert!(
            child.geometric_error <= tile.geometric_error,
            "{uri}: a child's error is larger"
        );
        for p in &read.mesh.positions {
            assert!(
                tile.bounding_volume.contains_y_up(*p),
                "{uri}: a child's vertex outside"
            );
        }
    }
    if children.is_empty() {
        assert_eq!(tile.geometric_error, 0.0, "{uri}: a leaf is full detail");
        seen.leaf_triangles += mesh.triangle_count();
        return Read {
            leaves: vec![mesh.clone()],
            mesh,
        };
    }
    seen.inner += 1;
    let leaves: Vec<MeshData> = children.into_iter().flat_map(|c| c.leaves).collect();
    // Re-measured from the files: Metro-style samples (10 per triangle and every vertex,
    // another seed) must not find a point farther than the error says; the branch-and-bound
    // distance, to 0.5 %, is within 10 % below the error unless a child's error raised it.
    let bvh = Bvh::new(&mesh.positions, &mesh.indices);
    let (mut sampled, mut bound) = (0.0f32, 0.0f32);
    for leaf in &leaves {
        let samples = sample_surface(
            &leaf.positions,
            &leaf.indices,
            10 * leaf.triangle_count(),
            0xbead,
        );
        sampled = sampled.max(one_sided(&samples, &bvh, 0).max);
        let b = hausdorff_bound(
            &leaf.positions,
            &leaf.indices,
            &bvh,
            0.005,
            1e-4,
            bound,
            usize::MAX,
        );
        bound = bound.max(b.lower);
    }
    let (sampled, bound, error) = (f64::from(sampled), f64::from(bound), tile.geometric_error);
    assert!(
        sampled <= error + 1e-3,
        "{uri}: a sample {sampled} m away > error {error}"
    );
    assert!(
        bound <= error + 1e-3,
        "{uri}: a point {bound} m away > error {error}"
    );
    let largest_child = tile
        .children
        .iter()
        .map(|c| c.geometric_error)
        .fold(0.0, f64::max);
    if error > largest_child {
        assert!(
            error <= 1.1 * bound + 1e-3,
            "{uri}: error {error} > 1.1 × {bound}"
        );
        seen.own_error += 1;
    }
    Read { mesh, leaves }
}

/// The property `id` of feature row `row` of a tile's property table, decoded.
fn property(glb: &[u8], id: &str, row: usize) -> Json {
    let gltf = gltf::Gltf::from_slice(glb).unwrap();
    let blob = gltf.blob.as_deref().unwrap();
    let metadata = gltf.document.extensions().unwrap()["EXT_structural_metadata"].clone();
    let table = &metadata["propertyTables"][0];
    let class = table["class"].as_str().unwrap();
    let kind = metadata["schema"]["classes"][class]["properties"][id]["type"].clone();
    let view = |key: &str| {
        let v = gltf
            .document
            .views()
            .nth(table["properties"][id][key].as_u64().unwrap() as usize)
            .unwrap();
        &blob[v.offset()..v.offset() + v.length()]
    };
    let word =
        |bytes: &[u8], i: usize| u32::from_le_bytes(bytes[4 * i..4 * i + 4].try_into().unwrap());
    match kind.as_str().unwrap() {
        "SCALAR" => {
            let b = &view("values")[8 * row..8 * row + 8];
            Json::from(f64::from_le_bytes(b.try_into().unwrap()))
        }
        "STRING" => {
            let offsets = view("stringOffsets");
            let (a, b) = (word(offsets, row) as usize, word(offsets, row + 1) as usize);
            Json::from(std::str::from_utf8(&view("values")[a..b]).unwrap())
        }
        k => panic!("unexpected property type {k}"),
    }
}

/// The default export with at most `max_triangles` per tile.
fn budget(max_triangles: usize) -> ExportOptions {
    ExportOptions {
        tiling: TilingOptions {
            max_triangles,
            ..TilingOptions::default()
        },
        ..ExportOptions::default()
    }
}

fn synthetic_scene(n: usize, name: &str) -> (TileScene, std::path::PathBuf) {
    let dir = temp_dir(name);
    let path = dir.join("city.shp");
    synthetic::write_shapefile(&path, synthetic::footprints(n, 3)).unwrap();
    let options = CityOptions {
        rules: Rules::from_ron(r#"(height: (field: "height", unit: Metre))"#).unwrap(),
        crs: Some(Crs::from_proj(LOCAL_TM).unwrap()),
        origin: Some(Geodetic::new(-74.0, 40.7, 0.0)),
        floor: true,
    };
    let mut file = Shapefile::open(&path).unwrap();
    let (scene, report) = TileScene::from_city(&mut file, &options, &|_| None).unwrap();
    assert_eq!(report.built, n);
    (scene, dir)
}

#[test]
fn a_synthetic_city_exports_with_measured_errors_and_its_attributes() {
    let n = 400;
    let (scene, dir) = synthetic_scene(n, "tiles_synthetic");
    let triangles = scene.triangle_count();
    let out = dir.join("tileset");
    let options = budget(1500);
    let report = tiles::export(scene, &options, &out, &mut |_| {}).unwrap();
    let seen = check_tileset(&out);
    assert!(seen.depth >= 2, "{seen:?}");
    assert_eq!(seen.tiles, report.tiles.len());
    assert_eq!(
        seen.leaf_triangles, triangles,
        "the leaves hold the full detail"
    );
    assert!(
        seen.own_error > 0,
        "some inner error is its own measurement: {seen:?}"
    );
    // The root is a real simplification, with an error of metres, not of the city's size.
    let root = report.tiles.last().unwrap();
    assert!(root.content.triangles < triangles / 2, "{root:?}");
    assert!(
        root.geometric_error > 0.1 && root.geometric_error < 100.0,
        "{root:?}"
    );
    // Attributes: in every leaf, each feature's `height` is its footprint's and its
    // `height_m` what the rule made of it (metres).
    let footprints: Vec<_> = synthetic::footprints(n, 3).collect();
    let mut checked = 0;
    for t in report.tiles.iter().filter(|t| t.leaf) {
        let glb = std::fs::read(out.join(format!("tiles/{}.glb", t.name))).unwrap();
        for row in 0..t.content.features {
            let record = property(&glb, "record", row).as_f64().unwrap() as usize;
            let height = footprints[record]
                .attributes
                .get("height")
                .and_then(Value::as_f64);
            assert_eq!(property(&glb, "height", row).as_f64(), height);
            let made = property(&glb, "height_m", row).as_f64().unwrap();
            assert!((made - height.unwrap()).abs() < 1e-9);
            assert_eq!(property(&glb, "class", row), "default");
            checked += 1;
        }
    }
    assert_eq!(checked, n, "every building is in exactly one leaf");
}

#[test]
fn the_shipped_3ds_scene_exports_local_and_placed() {
    let bytes = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/models/fels.3ds"
    ))
    .unwrap();
    let scene = tiles::scene_from_3ds(&bytes, "fels.3ds").unwrap();
    let triangles = scene.triangle_count();
    let dir = temp_dir("tiles_3ds");
    let options = budget(triangles / 6);
    let report = tiles::export(scene.clone(), &options, &dir.join("local"), &mut |_| {}).unwrap();
    assert!(report.pieces > 0, "the rock is cut to the budget");
    let seen = check_tileset(&dir.join("local"));
    assert_eq!(seen.leaf_triangles, triangles);
    assert!(seen.depth >= 1 && seen.inner >= 1, "{seen:?}");
    let tileset: Tileset =
        serde_json::from_slice(&std::fs::read(dir.join("local/tileset.json")).unwrap()).unwrap();
    assert_eq!(
        tileset.root.transform, None,
        "a local scene has no root transform"
    );

    let mut placed = scene;
    placed.frame = Some(
        bevy_walkthrough::gis::crs::LocalFrame::new(Geodetic::new(11.97, 57.7, 30.0)).unwrap(),
    );
    tiles::export(placed, &options, &dir.join("placed"), &mut |_| {}).unwrap();
    let tileset: Tileset =
        serde_json::from_slice(&std::fs::read(dir.join("placed/tileset.json")).unwrap()).unwrap();
    let m = tileset
        .root
        .transform
        .expect("a placed scene has its ENU → ECEF transform");
    let origin = glam::DVec3::new(m[12], m[13], m[14]);
    let back = Geodetic::from_ecef(origin).unwrap();
    assert!(
        (back.lon - 11.97).abs() < 1e-9
            && (back.lat - 57.7).abs() < 1e-9
            && (back.height - 30.0).abs() < 1e-6
    );
}

#[test]
fn the_shipped_gltf_fox_exports_each_node_as_a_feature() {
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/models/Fox.glb"
    ));
    let scene = tiles::scene_from_gltf(path).unwrap();
    assert!(!scene.features.is_empty() && scene.triangle_count() > 500);
    let triangles = scene.triangle_count();
    let dir = temp_dir("tiles_gltf");
    // (The broken file below goes elsewhere: CI validates every tileset folder the tests write.)
    let options = budget(200);
    tiles::export(scene, &options, &dir, &mut |_| {}).unwrap();
    let seen = check_tileset(&dir);
    assert_eq!(seen.leaf_triangles, triangles);
    assert!(seen.inner >= 1, "{seen:?}");
    let broken = temp_dir("tiles_gltf_broken").join("broken.glb");
    std::fs::write(&broken, b"glTF\x02\0\0\0garbage").unwrap();
    assert!(matches!(
        tiles::scene_from_gltf(&broken),
        Err(TilesError::Gltf(_))
    ));
}

#[test]
fn an_export_replaces_its_own_output_and_nothing_else() {
    let (scene, dir) = synthetic_scene(20, "tiles_folders");
    let out = dir.join("out");
    tiles::export(scene.clone(), &ExportOptions::default(), &out, &mut |_| {}).unwrap();
    tiles::export(scene.clone(), &ExportOptions::default(), &out, &mut |_| {})
        .expect("an earlier export of ours is replaced");
    let mine = dir.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "keep me").unwrap();
    let err = tiles::export(scene, &ExportOptions::default(), &mine, &mut |_| {}).unwrap_err();
    assert!(matches!(err, TilesError::NotOurs(_)), "{err}");
    assert_eq!(
        std::fs::read_to_string(mine.join("notes.txt")).unwrap(),
        "keep me"
    );
    let empty = TileScene::new("x");
    assert!(matches!(
        tiles::export(
            empty,
            &ExportOptions::default(),
            &dir.join("empty"),
            &mut |_| {}
        ),
        Err(TilesError::Empty)
    ));
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn every_corpus_gltf_reads_as_a_scene() {
    for path in crate::corpus::files("gltf", |p| {
        p.extension().is_some_and(|e| e == "glb" || e == "gltf")
    }) {
        let scene = tiles::scene_from_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(scene.triangle_count() > 0, "{}", path.display());
    }
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn other_corpus_scenes_export_with_measured_errors() {
    let mut file = Shapefile::open(crate::corpus::path("gis/gothenburg-by14/by_14.shp")).unwrap();
    let (city, _) = TileScene::from_city(&mut file, &CityOptions::default(), &|_| None).unwrap();
    let bytes = std::fs::read(crate::corpus::path("3ds/pyramob.3DS")).unwrap();
    let pyramob = tiles::scene_from_3ds(&bytes, "pyramob.3DS").unwrap();
    let man = tiles::scene_from_gltf(&crate::corpus::path("gltf/CesiumMan.glb")).unwrap();
    for (name, scene, max) in [
        ("gothenburg", city, 300),
        ("pyramob", pyramob, 2000),
        ("man", man, 300),
    ] {
        let triangles = scene.triangle_count();
        let out = temp_dir(&format!("tiles_corpus_{name}"));
        tiles::export(scene, &budget(max), &out, &mut |_| {}).unwrap();
        let seen = check_tileset(&out);
        assert_eq!(seen.leaf_triangles, triangles, "{name}");
        assert!(seen.depth >= 1, "{name}: {seen:?}");
    }
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn nyc_buildings_export_with_measured_errors() {
    let path = crate::corpus::path("gis/nyc-buildings/buildings.shp");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/rules/nyc.rules.ron"
    ))
    .unwrap();
    let options = CityOptions {
        rules: Rules::from_ron(&text).unwrap(),
        floor: true,
        ..CityOptions::default()
    };
    let mut file = Shapefile::open(&path).unwrap();
    let (scene, report) = TileScene::from_city(&mut file, &options, &|_| None).unwrap();
    let triangles = scene.triangle_count();
    let out = temp_dir("tiles_nyc");
    let export = budget(5000);
    tiles::export(scene, &export, &out, &mut |_| {}).unwrap();
    let seen = check_tileset(&out);
    assert_eq!(seen.leaf_triangles, triangles);
    assert!(seen.depth >= 2 && seen.own_error > 0, "{seen:?}");
    assert_eq!(report.built, 645);
}
