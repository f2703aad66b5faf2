//! Side-by-side benchmark of `lod::qem::simplify` against meshoptimizer (the `meshopt` crate),
//! in one process on the same welded input (issue 3, item 5).
//!
//! ```text
//! cargo run --release --example bench_qem [-- [--json] [--plot FILE] [--mode simplify|update|both] [MESH...]]
//! ```
//!
//! For each mesh and ratio (0.5, 0.1, 0.02), meshopt runs first with an unlimited error, and
//! ours is then asked for exactly the triangle count meshopt reached. Two pairings:
//! - `simplify`: ours with `Placement::Endpoints` (output vertices are input vertices) against
//!   `meshopt::simplify`;
//! - `update`: ours with `Placement::Optimal` against `meshopt::simplify_with_update`.
//!
//! Both get the mesh with attributes dropped and vertices welded by position. Times are the
//! best of up to five runs of the simplification call alone. Errors are measured, not
//! estimated: symmetric Hausdorff and RMS surface distance by area-weighted sampling with a
//! fixed seed plus all vertices, and the Hausdorff distance between border polylines, all
//! relative to the input's bounding-box diagonal. `--json` prints one line per case with the
//! keys of the issue; in `update` cases the `mesh` value carries an `@update` suffix. A PNG plot
//! of Hausdorff against ratio goes to `--plot` (default `target/bench_qem.png`). Mesh paths
//! given as arguments replace the default list (looked up in `$WALKTHROUGH_CORPUS/meshes`, else
//! `../shared/corpus/meshes`).

#[path = "support/mesh_io.rs"]
mod mesh_io;

use std::path::{Path, PathBuf};
use std::time::Instant;

use bevy_walkthrough::lod::metrics::{Comparison, Reference, SampleOptions};
use bevy_walkthrough::lod::qem::{MeshData, Placement, SimplifyOptions, simplify};
use glam::Vec3;

const DEFAULT_MESHES: [&str; 6] = [
    "bunny.off",
    "stanford-bunny.obj",
    "fandisk.off",
    "spot.obj",
    "arm_16k.ply",
    "beetle.obj",
];
const RATIOS: [f32; 3] = [0.5, 0.1, 0.02];

/// The two pairings compared.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Mode {
    /// Endpoint placement against `meshopt::simplify`.
    Simplify,
    /// Optimal placement against `meshopt::simplify_with_update`.
    Update,
}

/// One measured case.
struct Case {
    mesh: String,
    mode: Mode,
    ratio: f32,
    in_tris: usize,
    out_tris: usize,
    ours_tris: usize,
    ours_ms: f64,
    meshopt_ms: f64,
    ours: Comparison,
    meshopt: Comparison,
}

struct Args {
    json: bool,
    curvature: f32,
    plot: PathBuf,
    modes: Vec<Mode>,
    meshes: Vec<PathBuf>,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        json: false,
        curvature: SimplifyOptions::default().curvature_strength,
        plot: PathBuf::from("target/bench_qem.png"),
        modes: vec![Mode::Simplify, Mode::Update],
        meshes: Vec::new(),
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--json" => args.json = true,
            "--curvature" => {
                args.curvature = it
                    .next()
                    .and_then(|s| s.parse().ok())
                    .ok_or("--curvature needs a number")?
            }
            "--plot" => args.plot = it.next().ok_or("--plot needs a file")?.into(),
            "--mode" => {
                args.modes = match it.next().as_deref() {
                    Some("simplify") => vec![Mode::Simplify],
                    Some("update") => vec![Mode::Update],
                    Some("both") => vec![Mode::Simplify, Mode::Update],
                    other => return Err(format!("unknown mode {other:?}")),
                }
            }
            "--help" | "-h" => return Err(
                "usage: bench_qem [--json] [--plot FILE] [--mode simplify|update|both] [MESH...]"
                    .into(),
            ),
            _ => args.meshes.push(a.into()),
        }
    }
    if args.meshes.is_empty() {
        let root = std::env::var_os("WALKTHROUGH_CORPUS").map_or_else(
            || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/corpus"),
            PathBuf::from,
        );
        args.meshes = DEFAULT_MESHES
            .iter()
            .map(|m| root.join("meshes").join(m))
            .collect();
    }
    Ok(args)
}

/// Runs `f` once, and again up to five times in all while the total stays under 0.3 s;
/// returns the last result and the best time in milliseconds.
fn timed<T>(mut f: impl FnMut() -> T) -> (T, f64) {
    let mut best = f64::INFINITY;
    let mut total = 0.0;
    let mut runs = 0;
    loop {
        let start = Instant::now();
        let out = f();
        let ms = start.elapsed().as_secs_f64() * 1e3;
        best = best.min(ms);
        total += ms;
        runs += 1;
        if runs >= 5 || total > 300.0 {
            return (out, best);
        }
    }
}

fn meshopt_simplify(mesh: &MeshData, target: usize) -> (Vec<u32>, f64) {
    let bytes = meshopt::typed_to_bytes(&mesh.positions);
    let adapter = meshopt::VertexDataAdapter::new(bytes, 12, 0).expect("positions");
    timed(|| {
        meshopt::simplify(
            &mesh.indices,
            &adapter,
            target * 3,
            f32::MAX,
            meshopt::SimplifyOptions::empty(),
            None,
        )
    })
}

fn meshopt_update(mesh: &MeshData, target: usize) -> ((Vec<u32>, Vec<Vec3>), f64) {
    let mut best = f64::INFINITY;
    let mut out = (Vec::new(), Vec::new());
    for _ in 0..5 {
        let mut indices = mesh.indices.clone();
        let mut positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
        let start = Instant::now();
        let n = meshopt::simplify_with_update(
            &mut indices,
            &mut positions,
            &mut [],
            &[],
            0,
            None,
            target * 3,
            f32::MAX,
            meshopt::SimplifyOptions::empty(),
            None,
        );
        let ms = start.elapsed().as_secs_f64() * 1e3;
        best = best.min(ms);
        indices.truncate(n);
        out = (
            indices,
            positions.into_iter().map(Vec3::from_array).collect(),
        );
        if best > 60.0 {
            break;
        }
    }
    (out, best)
}

fn run_case(
    name: &str,
    mesh: &MeshData,
    reference: &Reference,
    ratio: f32,
    mode: Mode,
    curvature: f32,
) -> Case {
    let in_tris = mesh.triangle_count();
    let target = ((in_tris as f64 * f64::from(ratio)).round() as usize).max(1);
    let (mo_idx, mo_pos, meshopt_ms) = match mode {
        Mode::Simplify => {
            let (idx, ms) = meshopt_simplify(mesh, target);
            (idx, mesh.positions.clone(), ms)
        }
        Mode::Update => {
            let ((idx, pos), ms) = meshopt_update(mesh, target);
            (idx, pos, ms)
        }
    };
    let out_tris = mo_idx.len() / 3;
    let options = SimplifyOptions {
        placement: match mode {
            Mode::Simplify => Placement::Endpoints,
            Mode::Update => Placement::Optimal,
        },
        curvature_strength: curvature,
        ..SimplifyOptions::to_triangles(out_tris)
    };
    let (ours, ours_ms) = timed(|| simplify(mesh, &options).expect("valid mesh"));
    Case {
        mesh: name.to_string(),
        mode,
        ratio,
        in_tris,
        out_tris,
        ours_tris: ours.triangles,
        ours_ms,
        meshopt_ms,
        ours: reference.compare(&ours.mesh.positions, &ours.mesh.indices),
        meshopt: reference.compare(&mo_pos, &mo_idx),
    }
}

fn num(x: f32) -> String {
    if x.is_finite() {
        format!("{x:.6}")
    } else {
        "null".into()
    }
}

fn json_line(c: &Case) -> String {
    let mesh = match c.mode {
        Mode::Simplify => c.mesh.clone(),
        Mode::Update => format!("{}@update", c.mesh),
    };
    format!(
        "{{\"mesh\":\"{}\",\"ratio\":{},\"in_tris\":{},\"out_tris\":{},\"ours_ms\":{:.3},\"meshopt_ms\":{:.3},\"speed_ratio\":{:.3},\"ours_hausdorff\":{},\"meshopt_hausdorff\":{},\"ours_rms\":{},\"meshopt_rms\":{},\"ours_boundary_hausdorff\":{},\"meshopt_boundary_hausdorff\":{}}}",
        mesh.replace('\\', "\\\\").replace('"', "\\\""),
        c.ratio,
        c.in_tris,
        c.out_tris,
        c.ours_ms,
        c.meshopt_ms,
        c.meshopt_ms / c.ours_ms,
        num(c.ours.surface.relative_hausdorff()),
        num(c.meshopt.surface.relative_hausdorff()),
        num(c.ours.surface.relative_rms()),
        num(c.meshopt.surface.relative_rms()),
        num(c.ours.relative_boundary_hausdorff()),
        num(c.meshopt.relative_boundary_hausdorff()),
    )
}

fn pct(x: f32) -> String {
    if x.is_finite() {
        format!("{:.3}", x * 100.0)
    } else {
        "-".into()
    }
}

fn table_header() {
    println!(
        "{:<20} {:<8} {:>5} {:>7} {:>7} {:>8} {:>8} {:>6} | {:>7} {:>7} | {:>7} {:>7} | {:>7} {:>7}",
        "mesh",
        "pairing",
        "ratio",
        "in",
        "out",
        "ours ms",
        "mo ms",
        "speed",
        "H ours%",
        "H mo%",
        "RMS o%",
        "RMS mo%",
        "BH o%",
        "BH mo%"
    );
}

fn table_row(c: &Case) {
    let mark = if c.ours_tris == c.out_tris { "" } else { "*" };
    println!(
        "{:<20} {:<8} {:>5} {:>7} {:>6}{:1} {:>8.2} {:>8.2} {:>6.2} | {:>7} {:>7} | {:>7} {:>7} | {:>7} {:>7}",
        c.mesh,
        match c.mode {
            Mode::Simplify => "simplify",
            Mode::Update => "update",
        },
        c.ratio,
        c.in_tris,
        c.out_tris,
        mark,
        c.ours_ms,
        c.meshopt_ms,
        c.meshopt_ms / c.ours_ms,
        pct(c.ours.surface.relative_hausdorff()),
        pct(c.meshopt.surface.relative_hausdorff()),
        pct(c.ours.surface.relative_rms()),
        pct(c.meshopt.surface.relative_rms()),
        pct(c.ours.relative_boundary_hausdorff()),
        pct(c.meshopt.relative_boundary_hausdorff()),
    );
}

/// Curvature weighting on (default strength) against off, optimal placement, same counts.
fn curvature_report(name: &str, mesh: &MeshData, reference: &Reference, out: &mut Vec<String>) {
    for ratio in RATIOS {
        let target = ((mesh.triangle_count() as f64 * f64::from(ratio)).round() as usize).max(1);
        let run = |s: f32| {
            let o = SimplifyOptions {
                curvature_strength: s,
                ..SimplifyOptions::to_triangles(target)
            };
            let r = simplify(mesh, &o).expect("valid mesh");
            reference
                .compare(&r.mesh.positions, &r.mesh.indices)
                .surface
        };
        let (on, off) = (run(SimplifyOptions::default().curvature_strength), run(0.0));
        out.push(format!(
            "{name:<20} {ratio:>5} {target:>7} | H on {:>7}% off {:>7}% | RMS on {:>7}% off {:>7}% | {}",
            pct(on.relative_hausdorff()),
            pct(off.relative_hausdorff()),
            pct(on.relative_rms()),
            pct(off.relative_rms()),
            if on.hausdorff < off.hausdorff { "curvature helps" } else { "curvature does not help" }
        ));
    }
}

fn plot(cases: &[Case], path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| "bad font")?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let root = BitMapBackend::new(path, (1400, 640)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 2));
    for (panel, mode) in panels.iter().zip([Mode::Simplify, Mode::Update]) {
        let mine: Vec<&Case> = cases.iter().filter(|c| c.mode == mode).collect();
        let ys = mine.iter().flat_map(|c| {
            [
                c.ours.surface.relative_hausdorff(),
                c.meshopt.surface.relative_hausdorff(),
            ]
        });
        let (lo, hi) = ys
            .filter(|y| y.is_finite() && *y > 0.0)
            .fold((f32::INFINITY, 0.0f32), |(l, h), y| (l.min(y), h.max(y)));
        let (lo, hi) = if lo.is_finite() {
            (lo * 80.0, hi * 125.0)
        } else {
            (1e-3, 1.0)
        };
        let title = match mode {
            Mode::Simplify => "endpoints vs meshopt::simplify",
            Mode::Update => "optimal vs meshopt::simplify_with_update",
        };
        let mut chart = ChartBuilder::on(panel)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d((0.015f32..0.7f32).log_scale(), (lo..hi).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("ratio (output / input triangles)")
            .y_desc("symmetric Hausdorff, % of bbox diagonal")
            .label_style(("sans-serif", 14))
            .draw()?;
        let mut names: Vec<&str> = mine.iter().map(|c| c.mesh.as_str()).collect();
        names.dedup();
        for (i, name) in names.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            let series = |ours: bool| -> Vec<(f32, f32)> {
                let mut v: Vec<(f32, f32)> = mine
                    .iter()
                    .filter(|c| c.mesh == *name)
                    .map(|c| {
                        let s = if ours { &c.ours } else { &c.meshopt };
                        (c.ratio, s.surface.relative_hausdorff() * 100.0)
                    })
                    .filter(|(_, y)| y.is_finite() && *y > 0.0)
                    .collect();
                v.sort_by(|a, b| a.0.total_cmp(&b.0));
                v
            };
            chart
                .draw_series(LineSeries::new(series(true), color.stroke_width(3)))?
                .label(format!("{name} ours"))
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], color.stroke_width(3))
                });
            chart.draw_series(
                series(false)
                    .into_iter()
                    .map(|p| Cross::new(p, 6, color.stroke_width(2))),
            )?;
            chart
                .draw_series(DashedLineSeries::new(
                    series(false),
                    6,
                    4,
                    color.stroke_width(1),
                ))?
                .label(format!("{name} meshopt"))
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], color.stroke_width(1))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::LowerLeft)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

fn main() {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let sampling = SampleOptions::default();
    let mut cases = Vec::new();
    let mut curvature = Vec::new();
    if !args.json {
        table_header();
    }
    for path in &args.meshes {
        let name = path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        let mesh = match mesh_io::load(path) {
            Ok(m) => mesh_io::positions_only(&m),
            Err(e) => {
                eprintln!("{}: {e}", path.display());
                continue;
            }
        };
        let reference = Reference::new(&mesh.positions, &mesh.indices, sampling);
        for ratio in RATIOS {
            for &mode in &args.modes {
                let case = run_case(&name, &mesh, &reference, ratio, mode, args.curvature);
                if args.json {
                    println!("{}", json_line(&case));
                } else {
                    table_row(&case);
                }
                cases.push(case);
            }
        }
        if name.starts_with("fandisk") || name.starts_with("spot") {
            curvature_report(&name, &mesh, &reference, &mut curvature);
        }
    }
    let report = |line: &str| {
        if args.json {
            eprintln!("{line}");
        } else {
            println!("{line}");
        }
    };
    if !args.json {
        println!(
            "(* ours stopped at a different count; H = symmetric Hausdorff, BH = border Hausdorff, % of bbox diagonal)"
        );
    }
    if !curvature.is_empty() {
        report("\ncurvature weighting (optimal placement, default strength vs 0):");
        curvature.iter().for_each(|l| report(l));
    }
    let wins = cases
        .iter()
        .filter(|c| c.ours.surface.hausdorff <= c.meshopt.surface.hausdorff)
        .count();
    let faster = cases.iter().filter(|c| c.meshopt_ms >= c.ours_ms).count();
    report(&format!(
        "\nHausdorff <= meshopt in {wins}/{} cases; speed_ratio >= 1 in {faster}/{} cases",
        cases.len(),
        cases.len()
    ));
    match plot(&cases, &args.plot) {
        Ok(()) => report(&format!("plot written to {}", args.plot.display())),
        Err(e) => eprintln!("plot failed: {e}"),
    }
}
