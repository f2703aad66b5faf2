//! Exports scenes as a 3D Tiles 1.1 tileset (paper III.B: "converted into 3D Tiles" and
//! shown in Cesium): cities from shapefiles, `.3ds` and glTF scenes, or a synthetic city.
//!
//! ```sh
//! cargo run --release --example export_tiles -- INPUT... --out DIR [--origin lon,lat,h]
//!     [--rules FILE] [--height-field NAME] [--default-height M] [--crs CRS]
//!     [--synthetic N] [--max-triangles N] [--max-bytes N] [--tolerance F]
//! ```
//!
//! INPUT is a `.shp` (a city: `--rules` a rule file, or `--height-field` / `--default-height`
//! as the simplest one; `--crs` for a file without `.prj`: `EPSG:n`, a PROJ string or WKT),
//! a `.3ds`, `.glb` or `.gltf` (local, or placed on the globe at `--origin`). `--synthetic N`
//! adds the synthetic city of `bench_city` (N footprints, written to `target/export_tiles/`).
//! Several inputs share one frame: the first city's, or `--origin`. Progress goes to stderr;
//! a JSON summary (tiles, depth, triangles, bytes per triangle, seconds, peak RSS) to stdout.
//! Check the result with `../shared/tools/tiles/tiles-validate DIR`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use bevy_walkthrough::gis::city::CityOptions;
use bevy_walkthrough::gis::crs::{Crs, Geodetic, LocalFrame};
use bevy_walkthrough::gis::read::Shapefile;
use bevy_walkthrough::gis::rules::{FieldRule, Rules};
use bevy_walkthrough::gis::synthetic;
use bevy_walkthrough::tiles::{self, ExportOptions, Progress, TileScene};
use serde_json::json;

/// The synthetic city's coordinate system (as `bench_city`'s).
const LOCAL_TM: &str =
    "+proj=tmerc +lat_0=40.7 +lon_0=-74.0 +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m";

#[derive(Default)]
struct Args {
    inputs: Vec<PathBuf>,
    out: Option<PathBuf>,
    origin: Option<Geodetic>,
    rules: Option<PathBuf>,
    height_field: Option<String>,
    default_height: Option<f64>,
    crs: Option<String>,
    synthetic: Option<usize>,
    options: ExportOptions,
}

fn main() {
    if let Err(e) = run() {
        eprintln!("export_tiles: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let args = parse(std::env::args().skip(1))?;
    let out = args.out.clone().ok_or("--out DIR is required")?;
    let start = Instant::now();
    let scene = read_scene(&args)?;
    let read_s = start.elapsed().as_secs_f64();
    eprintln!(
        "read {} items, {} features, {} triangles in {read_s:.2} s",
        scene.items.len(),
        scene.features.len(),
        scene.triangle_count()
    );
    let start = Instant::now();
    let mut last = Instant::now();
    let report = tiles::export(scene, &args.options, &out, &mut |p| match p {
        Progress::Tiled { tiles, depth } => {
            eprintln!("{tiles} tiles, {depth} levels below the root")
        }
        Progress::Tile { done, total } if last.elapsed().as_secs_f64() > 2.0 || done == total => {
            last = Instant::now();
            eprintln!(
                "tile {done}/{total} ({:.0} s)",
                start.elapsed().as_secs_f64()
            );
        }
        Progress::Tile { .. } => {}
    })
    .map_err(|e| e.to_string())?;
    let export_s = start.elapsed().as_secs_f64();
    let root = report.tiles.last().map_or(0.0, |t| t.geometric_error);
    let summary = json!({
        "tileset": report.tileset,
        "tiles": report.tiles.len(),
        "depth": report.tiles.iter().map(|t| t.depth).max(),
        "leaves": report.tiles.iter().filter(|t| t.leaf).count(),
        "triangles": report.triangles,
        "triangles_written": report.tiles.iter().map(|t| t.content.triangles).sum::<usize>(),
        "features": report.features,
        "pieces": report.pieces,
        "bytes": report.bytes,
        "bytes_per_triangle": report.bytes as f64 / report.triangles.max(1) as f64,
        "root_geometric_error": root,
        "bound_pieces": report.tiles.iter().map(|t| t.measured.pieces).sum::<usize>(),
        "read_s": read_s,
        "export_s": export_s,
        "peak_rss_mb": peak_rss_mb(),
    });
    println!("{summary}");
    Ok(())
}

fn parse(mut it: impl Iterator<Item = String>) -> Result<Args, String> {
    let mut a = Args::default();
    while let Some(arg) = it.next() {
        if !arg.starts_with("--") {
            a.inputs.push(arg.into());
            continue;
        }
        let value = it.next().ok_or(format!("{arg} needs a value"))?;
        let number = |v: &str| v.parse::<f64>().map_err(|e| format!("{arg} {v}: {e}"));
        let count = |v: &str| v.parse::<usize>().map_err(|e| format!("{arg} {v}: {e}"));
        let tiling = &mut a.options.tiling;
        match arg.as_str() {
            "--out" => a.out = Some(value.into()),
            "--origin" => {
                let v: Vec<f64> = value.split(',').map(number).collect::<Result<_, _>>()?;
                let [lon, lat, h] = v[..] else {
                    return Err(format!("--origin {value}: give lon,lat,height"));
                };
                a.origin = Some(Geodetic::new(lon, lat, h));
            }
            "--rules" => a.rules = Some(value.into()),
            "--height-field" => a.height_field = Some(value),
            "--default-height" => a.default_height = Some(number(&value)?),
            "--crs" => a.crs = Some(value),
            "--synthetic" => a.synthetic = Some(count(&value)?),
            "--max-triangles" => tiling.max_triangles = count(&value)?,
            "--max-bytes" => tiling.max_bytes = count(&value)?,
            "--tolerance" => a.options.hlod.tolerance = number(&value)? as f32,
            _ => return Err(format!("unknown argument {arg}")),
        }
    }
    if a.inputs.is_empty() && a.synthetic.is_none() {
        return Err(
            "usage: export_tiles INPUT... --out DIR [--origin lon,lat,h] [--rules FILE] \
             [--height-field NAME] [--default-height M] [--crs CRS] [--synthetic N] \
             [--max-triangles N] [--max-bytes N] [--tolerance F]"
                .into(),
        );
    }
    Ok(a)
}

/// Every input in one scene.
fn read_scene(args: &Args) -> Result<TileScene, String> {
    let mut scene: Option<TileScene> = None;
    let mut origin = args.origin;
    let mut inputs: Vec<(PathBuf, Option<Crs>, Rules)> = Vec::new();
    if let Some(n) = args.synthetic {
        let path = synthetic_city(n)?;
        let crs = Crs::from_proj(LOCAL_TM).map_err(|e| e.to_string())?;
        inputs.push((
            path,
            Some(crs),
            rules_from(Some(Path::new("assets/rules/synthetic.rules.ron")), args)?,
        ));
    }
    let crs = args
        .crs
        .as_deref()
        .map(Crs::parse)
        .transpose()
        .map_err(|e| e.to_string())?;
    for input in &args.inputs {
        inputs.push((
            input.clone(),
            crs.clone(),
            rules_from(args.rules.as_deref(), args)?,
        ));
    }
    for (path, crs, rules) in inputs {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        let name = path.display().to_string();
        let part = match ext.as_str() {
            "shp" => {
                let mut file = Shapefile::open(&path).map_err(|e| e.to_string())?;
                let options = CityOptions {
                    rules,
                    crs,
                    origin,
                    floor: true,
                };
                let (part, report) = TileScene::from_city(&mut file, &options, &|_| None)
                    .map_err(|e| e.to_string())?;
                eprintln!(
                    "{name}: {} buildings ({} skipped by rule, {} unreadable, {} rejected)",
                    report.built, report.skipped_by_rule, report.unreadable, report.extrude_failed
                );
                origin = origin.or(part.frame.map(|f| f.origin()));
                part
            }
            "3ds" => {
                let bytes = std::fs::read(&path).map_err(|e| format!("{name}: {e}"))?;
                tiles::scene_from_3ds(&bytes, &name).map_err(|e| format!("{name}: {e}"))?
            }
            "glb" | "gltf" => tiles::scene_from_gltf(&path).map_err(|e| e.to_string())?,
            _ => return Err(format!("{name}: not a .shp, .3ds, .glb or .gltf")),
        };
        match &mut scene {
            Some(s) => tiles::merge(s, part),
            None => scene = Some(part),
        }
    }
    let mut scene = scene.ok_or("no input")?;
    if scene.frame.is_none()
        && let Some(o) = origin
    {
        scene.frame = Some(LocalFrame::new(o).map_err(|e| e.to_string())?);
    }
    Ok(scene)
}

/// The rule file, or the defaults changed by `--height-field` and `--default-height`.
fn rules_from(file: Option<&Path>, args: &Args) -> Result<Rules, String> {
    let mut rules = match file {
        Some(path) => {
            let text =
                std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
            Rules::from_ron(&text).map_err(|e| format!("{}: {e}", path.display()))?
        }
        None => Rules::default(),
    };
    if let Some(field) = &args.height_field {
        rules.height = Some(FieldRule {
            field: field.clone(),
            unit: Default::default(),
        });
    }
    if let Some(h) = args.default_height {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("--default-height {h}: must be a positive number"));
        }
        rules.default_height = h;
    }
    Ok(rules)
}

/// `target/export_tiles/synthetic_N.shp`, written if missing.
fn synthetic_city(n: usize) -> Result<PathBuf, String> {
    let dir = Path::new("target/export_tiles");
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let path = dir.join(format!("synthetic_{n}.shp"));
    if !path.is_file() {
        synthetic::write_shapefile(&path, synthetic::footprints(n, 1))
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(path)
}

/// The process's peak resident memory (Linux), in MB.
fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}
