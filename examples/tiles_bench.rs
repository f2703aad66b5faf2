//! Benchmarks the 3D Tiles stream on a synthetic implicit quadtree (10 levels, 349,525
//! tiles, subtrees of 3 levels, one small GLB per tile served from memory): traversal time
//! per frame along a low flight over it, bytes held against a byte budget, and the time to a
//! complete view from a cold cache. No peer runs in-process (CesiumJS is JavaScript), so
//! these are absolute figures on this machine, not ratios.
//!
//! ```sh
//! cargo run --release --example tiles_bench [-- --frames 300 --budget-mib 4]
//! ```

use std::time::Instant;

use bevy_walkthrough::gis::crs::{Geodetic, LocalFrame};
use bevy_walkthrough::mesh::MeshData;
use bevy_walkthrough::tiles::scene::{SceneItem, TileMaterial};
use bevy_walkthrough::tiles::stream::settle::{serve, settle};
use bevy_walkthrough::tiles::stream::{StreamOptions, TileStream, ViewCamera};
use bevy_walkthrough::tiles::{self, TileScene};
use glam::{DVec3, Vec3};
use serde_json::json;

const LEVELS: u32 = 10;
const SIZE: f64 = 10_000.0;

fn tileset(frame: &LocalFrame) -> Vec<u8> {
    let t = frame.enu_to_ecef().to_cols_array();
    let half = SIZE / 2.0;
    serde_json::to_vec(&json!({
        "asset": {"version": "1.1"}, "geometricError": 20000.0,
        "root": {
            "boundingVolume": {"box": [half, half, 10.0, half, 0, 0, 0, half, 0, 0, 0, 10.0]},
            "geometricError": 5000.0, "refine": "REPLACE", "transform": t,
            "content": {"uri": "c/{level}/{x}/{y}.glb"},
            "implicitTiling": {"subdivisionScheme": "QUADTREE", "subtreeLevels": 3,
                "availableLevels": LEVELS, "subtrees": {"uri": "s/{level}/{x}/{y}.json"}}
        }
    }))
    .unwrap_or_default()
}

fn subtree(level: u32) -> Vec<u8> {
    let children = if level + 3 < LEVELS { 1 } else { 0 };
    serde_json::to_vec(&json!({
        "tileAvailability": {"constant": 1}, "contentAvailability": [{"constant": 1}],
        "childSubtreeAvailability": {"constant": children}
    }))
    .unwrap_or_default()
}

fn glb() -> Vec<u8> {
    let mut scene = TileScene::new("bench");
    let white = TileMaterial {
        name: "white".into(),
        color: [1.0; 4],
        double_sided: true,
    };
    let m = scene.add_material(white);
    let f = scene.add_feature(Default::default(), m);
    let mesh = MeshData {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Z],
        indices: vec![0, 2, 1],
        ..Default::default()
    };
    scene.items.push(SceneItem {
        mesh,
        feature: f,
        keep_whole: true,
    });
    let dir = std::env::temp_dir().join(format!("tiles_bench_{}", std::process::id()));
    tiles::export(scene, &Default::default(), &dir, &mut |_| {}).expect("export one triangle");
    let bytes = std::fs::read(dir.join("tiles/0.glb")).expect("the GLB");
    let _ = std::fs::remove_dir_all(&dir);
    bytes
}

fn main() {
    let mut args = std::env::args().skip(1);
    let (mut frames, mut budget_mib) = (300usize, 4u64);
    while let Some(a) = args.next() {
        let v = args.next().and_then(|v| v.parse::<u64>().ok()).unwrap_or(0);
        match a.as_str() {
            "--frames" => frames = v as usize,
            "--budget-mib" => budget_mib = v,
            _ => {}
        }
    }
    let frame = LocalFrame::new(Geodetic::new(11.97, 57.7, 0.0)).expect("a place");
    let (root, content) = (tileset(&frame), glb());
    let mut fetch = |uri: &str| -> Result<Vec<u8>, String> {
        match uri.split('/').next() {
            Some("s") => Ok(subtree(
                uri.split('/')
                    .nth(1)
                    .and_then(|l| l.parse().ok())
                    .unwrap_or(0),
            )),
            Some("c") => Ok(content.clone()),
            _ => Err(format!("{uri}: not served")),
        }
    };
    let options = StreamOptions {
        cache_bytes: budget_mib << 20,
        ..Default::default()
    };
    let (mut stream, _) = TileStream::new(&root, "tileset.json", options).expect("the tileset");
    let [east, north, up] = frame.axes();
    let pose = |i: usize| {
        let s = i as f64 / frames.max(1) as f64;
        let at = frame.ecef_from_enu(DVec3::new(500.0 + 9000.0 * s, 300.0 + 4000.0 * s, 120.0));
        let look = (east * 0.8 + north * 0.5 - up * 0.35).normalize();
        ViewCamera::new(at, look, up, 45f64.to_radians(), [1920.0, 1080.0])
    };
    let cold = Instant::now();
    let first = settle(&mut stream, &pose(0), &mut fetch, 100_000);
    let cold_s = cold.elapsed().as_secs_f64();
    let mut times = Vec::new();
    let (mut visited, mut peak, mut evicted, mut served) = (0usize, 0u64, 0usize, 0usize);
    for i in 0..frames {
        let t = Instant::now();
        let update = stream.update(&pose(i));
        times.push(t.elapsed().as_secs_f64() * 1e3);
        visited += update.visited;
        evicted += update.evict.len();
        for request in &update.start {
            let _ = serve(&mut stream, request, &mut fetch);
            served += 1;
        }
        peak = peak.max(stream.stats().bytes);
    }
    times.sort_by(f64::total_cmp);
    let mean = times.iter().sum::<f64>() / times.len().max(1) as f64;
    let p95 = times.get(times.len() * 95 / 100).copied().unwrap_or(0.0);
    let stats = stream.stats();
    println!(
        "{}",
        serde_json::to_string_pretty(&json!({
            "implicit_tiles_available": (4u64.pow(LEVELS) - 1) / 3,
            "tiles_in_tree": stats.tiles,
            "cold_view": {"seconds": cold_s, "frames": first.frames, "selected": first.selected.len()},
            "frames": frames, "traversal_ms_mean": mean, "traversal_ms_p95": p95,
            "tiles_visited_per_frame": visited as f64 / frames.max(1) as f64,
            "requests_served": served, "evicted": evicted,
            "budget_bytes": budget_mib << 20, "peak_bytes_held": peak, "bytes_held_end": stats.bytes,
            "memory_adjusted_sse_end": stream.memory_adjusted_screen_space_error(),
        }))
        .unwrap_or_default()
    );
}
