//! Runs the 3D Tiles traversal of `TilesPlugin` headless to a settled state for one camera
//! and prints the tiles it selects, shaped like `cesium-view --selected`'s `selected` list,
//! so the two can be compared tile by tile.
//!
//! ```sh
//! cargo run --release --example tiles_select -- DIR --camera-ecef X,Y,Z,DX,DY,DZ,UX,UY,UZ \
//!     --fovy-deg F --size WxH [--sse N]
//! cargo run --release --example tiles_select -- DIR --camera-from oracle.json
//! ```
//!
//! DIR is a folder with `tileset.json` (or a tileset JSON file). `--camera-from` takes the
//! camera and threshold of a `cesium-view --selected` report.

use std::path::PathBuf;

use bevy_walkthrough::tiles::stream::settle::{files_below, settle};
use bevy_walkthrough::tiles::stream::{StreamOptions, TileStream, ViewCamera};
use glam::DVec3;
use serde_json::json;

fn numbers(s: &str, n: usize, what: &str) -> Result<Vec<f64>, String> {
    let v: Result<Vec<f64>, _> = s.split([',', 'x']).map(str::parse::<f64>).collect();
    match v {
        Ok(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v),
        _ => Err(format!("{what}: expected {n} numbers, got {s:?}")),
    }
}

fn run() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let (mut input, mut pose, mut fovy, mut size, mut sse, mut from) =
        (None, None, None, None, None, None);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--camera-ecef" => pose = Some(numbers(&value()?, 9, "--camera-ecef")?),
            "--fovy-deg" => fovy = Some(numbers(&value()?, 1, "--fovy-deg")?[0]),
            "--size" => size = Some(numbers(&value()?, 2, "--size")?),
            "--sse" => sse = Some(numbers(&value()?, 1, "--sse")?[0]),
            "--camera-from" => from = Some(PathBuf::from(value()?)),
            s if s.starts_with("--") => return Err(format!("unknown option {s}")),
            s => input = Some(PathBuf::from(s)),
        }
    }
    let input = input
        .ok_or("usage: tiles_select DIR --camera-ecef ... --fovy-deg F --size WxH [--sse N]")?;
    let (dir, file) = match input.is_dir() {
        true => (input.clone(), "tileset.json".to_string()),
        false => (
            input.parent().map(PathBuf::from).unwrap_or_default(),
            input
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default(),
        ),
    };
    let mut options = StreamOptions::default();
    let camera = match from {
        Some(path) => {
            let text =
                std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            let report: serde_json::Value =
                serde_json::from_str(&text).map_err(|e| e.to_string())?;
            if let Some(s) = report
                .get("maximum_screen_space_error")
                .and_then(|v| v.as_f64())
            {
                options.maximum_screen_space_error = s;
            }
            ViewCamera::from_cesium_report(report.get("camera").unwrap_or(&json!(null)))
                .ok_or("the report has no camera pose (run cesium-view with --selected)")?
        }
        None => {
            let p = pose.ok_or("--camera-ecef is required")?;
            let size = size.unwrap_or(vec![800.0, 600.0]);
            let fovy = fovy.ok_or("--fovy-deg is required")?.to_radians();
            let v = |i: usize| DVec3::new(p[i], p[i + 1], p[i + 2]);
            ViewCamera::new(v(0), v(3), v(6), fovy, [size[0], size[1]])
        }
    };
    if let Some(s) = sse {
        options.maximum_screen_space_error = s;
    }
    let mut fetch = files_below(&dir);
    let root = fetch(&file)?;
    let (mut stream, problems) =
        TileStream::new(&root, &file, options).map_err(|e| e.to_string())?;
    let run = settle(&mut stream, &camera, &mut fetch, 10_000);
    let failures: Vec<_> = run
        .failures
        .iter()
        .map(|f| json!({"tile": f.tile, "uri": f.uri, "error": f.error}))
        .collect();
    let report = json!({
        "tileset": dir.join(&file),
        "camera": {
            "position_ecef": camera.position.to_array(), "direction": camera.direction.to_array(),
            "up": camera.up.to_array(), "fovy_rad": camera.fovy, "viewport": camera.viewport,
        },
        "maximum_screen_space_error": options.maximum_screen_space_error,
        "frames": run.frames, "settled": run.settled, "tiles_visited": run.visited,
        "tiles_selected": run.selected.len(), "tiles_total": stream.tree.tiles.len(),
        "selected": run.selected, "errors": failures, "problems": problems,
    });
    println!(
        "{}",
        serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?
    );
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("tiles_select: {e}");
        std::process::exit(2);
    }
}
