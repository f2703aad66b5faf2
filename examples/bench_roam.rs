//! Side-by-side benchmark of the roam planners (paper III.G) on Moving AI maps: the crate's
//! hierarchical planner ("ours"), its flat A* ("flat") and `pathfinding::astar` ("pf"), in
//! one process, on the same queries.
//!
//! ```text
//! cargo run --release --example bench_roam                 # every corpus map, a table
//! cargo run --release --example bench_roam -- --json       # one JSON line per map
//! cargo run --release --example bench_roam -- a.map a.scen # these files instead
//!     --plot FILE    PNG of median time per bucket (default target/bench_roam.png)
//!     --ours-only    skip flat A* and pathfinding (parameter sweeps)
//!     --region N --min N --r X --spacing N --window N --short N --cache N --landmarks N
//!     --table N
//!                    hierarchy parameters (`HierarchyParams`)
//! ```
//!
//! - The corpus is `$WALKTHROUGH_CORPUS/grids`, else `../shared/corpus/grids` beside the crate.
//! - Scenario files are paired with maps by size, then by file name (`pick_map`); a map with
//!   no scenario gets 1,000 seeded random connected queries whose optimum is the flat A*'s
//!   (marked "generated").
//! - Ours and flat A* run every query. `pathfinding::astar` (integer costs 1e6 / 1414214,
//!   octile heuristic, successors from `Grid::neighbours`) runs every query on maps with at
//!   most 2,000 queries; on larger ones it runs a fixed sample, the first query of every 4th
//!   bucket, and its median is compared with ours **on that same sample**
//!   (`speedup_vs_pathfinding`, and `pathfinding_median_us` is that sample's median).
//! - Each planner runs its own pass over the queries (ours, then flat, then pf), each query
//!   timed alone (`Instant` around one call; a call under 20 µs is repeated back to back,
//!   up to 64 calls, and the mean taken, the same for every planner); build time is
//!   separate. Expanded:
//!   flat and pf count popped cells (pf: successor calls); ours counts node-graph pops
//!   (lattice mode) or node pairs compared (exact mode) plus bounded-A* cells, or table
//!   steps (table mode: grids of at most `table_cells` cells, 4,096 by default).
//! - Suboptimality is `(cost − optimal) / optimal` with the cost recomputed from the cells
//!   (√2 diagonals). A failure is a query with an optimum but no path, a path that is
//!   illegal (blocked cell, cut corner, wrong ends), or one shorter than the optimum beyond
//!   the file's rounding.
//! - The table also counts the queries where the flat A* (the reference) misses the optimum
//!   by more than the slack (1e-3; 0.006 where the file rounds to cents).
//! - Cells and waypoints are ours: the cell path and its string-pulled waypoints
//!   (`smoothing::string_pull`, timed separately as "pull").

use std::collections::BTreeMap;
use std::time::Instant;

use bevy_walkthrough::roam::astar::AStar;
use bevy_walkthrough::roam::grid::{Grid, check_path, octile};
use bevy_walkthrough::roam::hierarchy::{Hierarchy, HierarchyParams, PlanMode};
use bevy_walkthrough::roam::movingai::{Scenario, parse_map, parse_scen, pick_map};
use bevy_walkthrough::roam::route::Scratch;
use bevy_walkthrough::roam::smoothing::string_pull;
use glam::UVec2;
use plotters::prelude::*;

const FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// One map and its queries.
struct Case {
    name: String,
    grid: Grid,
    rows: Vec<Scenario>,
    generated: bool,
}

/// Measurements of one query.
#[derive(Default, Clone)]
struct Query {
    bucket: u32,
    ours_us: f64,
    flat_us: f64,
    pf_us: Option<f64>,
    ours_expanded: usize,
    flat_expanded: usize,
    pf_expanded: usize,
    subopt: f64,
    failed: bool,
    /// The flat A* found no path, or one whose cost is off the optimum beyond the slack.
    flat_off: bool,
    cells: usize,
    waypoints: usize,
    pull_us: f64,
}

struct Report {
    name: String,
    generated: bool,
    build_ms: f64,
    mode: PlanMode,
    nodes: usize,
    cache_mb: f64,
    queries: Vec<Query>,
}

struct Options {
    json: bool,
    ours_only: bool,
    plot: String,
    params: HierarchyParams,
    files: Vec<String>,
}

fn main() {
    let opts = parse_args();
    let cases = load_cases(&opts.files);
    let mut reports = Vec::new();
    for case in &cases {
        let report = run_case(case, &opts);
        if opts.json {
            print_json(&report);
        } else {
            print_table(&report);
        }
        reports.push(report);
    }
    match plot(&reports, &opts.plot) {
        Ok(()) => eprintln!("plot written to {}", opts.plot),
        Err(e) => eprintln!("plot failed: {e}"),
    }
}

fn parse_args() -> Options {
    let mut o = Options {
        json: false,
        ours_only: false,
        plot: "target/bench_roam.png".into(),
        params: HierarchyParams::default(),
        files: Vec::new(),
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().unwrap_or_else(|| panic!("{a} needs a value"));
        let p = &mut o.params;
        match a.as_str() {
            "--json" => o.json = true,
            "--ours-only" => o.ours_only = true,
            "--plot" => o.plot = value(),
            "--region" => p.region_size = value().parse().expect("--region N"),
            "--min" => p.min_size = value().parse().expect("--min N"),
            "--r" => p.r = value().parse().expect("--r X"),
            "--spacing" => p.spacing = value().parse().expect("--spacing N"),
            "--window" => p.shortcut_window = value().parse().expect("--window N"),
            "--short" => p.short_query = value().parse().expect("--short N"),
            "--cache" => p.cache_nodes = value().parse().expect("--cache N"),
            "--landmarks" => p.landmarks = value().parse().expect("--landmarks N"),
            "--table" => p.table_cells = value().parse().expect("--table N"),
            _ => o.files.push(a),
        }
    }
    o
}

fn read(path: &str) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn walk(dir: &str, ext: &str, out: &mut Vec<String>) {
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{dir}: {e}")) {
        let p = entry.expect("directory entry").path();
        if p.is_dir() {
            walk(&p.display().to_string(), ext, out);
        } else if p.extension().is_some_and(|e| e == ext) {
            out.push(p.display().to_string());
        }
    }
}

/// The corpus's grids folder: `$WALKTHROUGH_CORPUS/grids`, else `../shared/corpus/grids`.
fn corpus_grids() -> String {
    let root = std::env::var("WALKTHROUGH_CORPUS")
        .unwrap_or_else(|_| concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/corpus").to_string());
    format!("{root}/grids")
}

/// The maps and scenario files (default: the whole corpus), paired by `pick_map`.
fn load_cases(files: &[String]) -> Vec<Case> {
    let (mut maps, mut scens) = (Vec::new(), Vec::new());
    if files.is_empty() {
        let grids = corpus_grids();
        walk(&format!("{grids}/maps"), "map", &mut maps);
        walk(&format!("{grids}/scenarios"), "scen", &mut scens);
    } else {
        maps.extend(files.iter().filter(|f| f.ends_with(".map")).cloned());
        scens.extend(files.iter().filter(|f| f.ends_with(".scen")).cloned());
    }
    maps.sort();
    scens.sort();
    let grids: Vec<Grid> = maps
        .iter()
        .map(|m| {
            parse_map(&read(m))
                .unwrap_or_else(|e| panic!("{m}: {e}"))
                .grid
        })
        .collect();
    let sizes: Vec<(&str, u32, u32)> = maps
        .iter()
        .zip(&grids)
        .map(|(m, g)| (m.as_str(), g.width(), g.height()))
        .collect();
    let mut rows: Vec<Vec<Scenario>> = vec![Vec::new(); maps.len()];
    for s in &scens {
        let r = parse_scen(&read(s)).unwrap_or_else(|e| panic!("{s}: {e}"));
        let at = pick_map(&r, &sizes).unwrap_or_else(|| panic!("{s}: no map of its size"));
        rows[at].extend(r);
    }
    let short = |m: &str| m.rsplit("/maps/").next().unwrap_or(m).to_string();
    (0..maps.len())
        .map(|i| {
            let generated = rows[i].is_empty();
            let rows = if generated {
                generated_rows(&grids[i], 1_000, 7)
            } else {
                std::mem::take(&mut rows[i])
            };
            Case {
                name: short(&maps[i]),
                grid: grids[i].clone(),
                rows,
                generated,
            }
        })
        .collect()
}

/// Seeded random connected queries, optimum from the flat A*, bucket = floor(optimum / 4).
fn generated_rows(grid: &Grid, count: usize, seed: u64) -> Vec<Scenario> {
    let free: Vec<usize> = (0..grid.len())
        .filter(|&i| !grid.blocked_flags()[i])
        .collect();
    let mut x = seed | 1;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    let mut astar = AStar::new();
    let mut rows = Vec::new();
    while rows.len() < count && !free.is_empty() {
        let (a, b) = (
            grid.cell(free[next() as usize % free.len()]),
            grid.cell(free[next() as usize % free.len()]),
        );
        if let Some(p) = astar.search(grid, a, b).path {
            let (width, height) = (grid.width(), grid.height());
            let bucket = (p.cost / 4.0) as u32;
            rows.push(Scenario {
                bucket,
                map: String::new(),
                width,
                height,
                start: a,
                goal: b,
                optimal: p.cost,
            });
        }
    }
    rows
}

/// The sample `pathfinding::astar` runs on (see the module docs).
fn pf_sample(rows: &[Scenario]) -> Vec<bool> {
    if rows.len() <= 2_000 {
        return vec![true; rows.len()];
    }
    let mut seen = std::collections::BTreeSet::new();
    rows.iter()
        .map(|r| r.bucket % 4 == 0 && seen.insert(r.bucket))
        .collect()
}

fn run_case(case: &Case, opts: &Options) -> Report {
    let t = Instant::now();
    let h = Hierarchy::build(case.grid.clone(), opts.params).expect("valid parameters");
    let build_ms = t.elapsed().as_secs_f64() * 1e3;
    let grid = &case.grid;
    // Optima written with 2 decimals (bg512) are rounded by up to 0.005.
    let cents = |x: f64| ((x * 100.0).round() - x * 100.0).abs() < 1e-6;
    let slack = if case.rows.iter().all(|r| cents(r.optimal)) {
        0.006
    } else {
        1e-3
    };
    let sample = pf_sample(&case.rows);
    let mut queries: Vec<Query> = case
        .rows
        .iter()
        .map(|r| Query {
            bucket: r.bucket,
            ..Query::default()
        })
        .collect();
    let mut scratch = Scratch::default();
    for (row, q) in case.rows.iter().zip(&mut queries) {
        let (us, ours) = timed(|| h.plan(&mut scratch, row.start, row.goal));
        q.ours_us = us;
        let Some(route) = ours else {
            q.failed = true;
            continue;
        };
        let cells = &route.path.cells;
        let legal = check_path(grid, cells).is_ok()
            && cells[0] == row.start
            && cells[cells.len() - 1] == row.goal;
        q.failed = !legal || route.path.cost < row.optimal - slack;
        q.subopt = (route.path.cost - row.optimal).max(0.0) / row.optimal.max(1e-9);
        q.ours_expanded = route.expanded;
        let (us, pulled) = timed(|| string_pull(grid, cells));
        q.pull_us = us;
        (q.cells, q.waypoints) = (cells.len(), pulled.waypoints.len());
    }
    if !opts.ours_only {
        let mut flat = AStar::new();
        for (row, q) in case.rows.iter().zip(&mut queries) {
            let (us, s) = timed(|| flat.search(grid, row.start, row.goal));
            (q.flat_us, q.flat_expanded) = (us, s.expanded);
            q.flat_off = s.path.is_none_or(|p| (p.cost - row.optimal).abs() > slack);
        }
        for ((row, q), _) in case
            .rows
            .iter()
            .zip(&mut queries)
            .zip(&sample)
            .filter(|(_, s)| **s)
        {
            let (us, (found, expanded)) = timed(|| pathfinding_query(grid, row.start, row.goal));
            (q.pf_us, q.pf_expanded) = (Some(us), expanded);
            assert!(found, "pathfinding found no path for {row:?}");
        }
    }
    let cache_mb = h.cache_bytes() as f64 / (1 << 20) as f64;
    Report {
        name: case.name.clone(),
        generated: case.generated,
        build_ms,
        mode: h.mode(),
        nodes: h.node_count(),
        cache_mb,
        queries,
    }
}

/// Microseconds one call of `f` takes, and its result. A call under 20 µs is repeated back
/// to back (up to 64 calls in all) and the mean taken, so that the clock's own cost (about
/// 0.1 µs per reading on this machine) does not swamp sub-microsecond queries. Every planner
/// and the string pulling are timed this way.
fn timed<R>(mut f: impl FnMut() -> R) -> (f64, R) {
    let t = Instant::now();
    let first = f();
    let once = t.elapsed().as_secs_f64() * 1e6;
    let reps = (20.0 / once.max(1e-3)).ceil().min(63.0) as usize;
    if once >= 20.0 || reps == 0 {
        return (once, first);
    }
    let t = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(f());
    }
    let rest = t.elapsed().as_secs_f64() * 1e6;
    ((once + rest) / (reps + 1) as f64, first)
}

/// `pathfinding::astar` over the same moves, with integer costs (floats are not `Ord`).
fn pathfinding_query(grid: &Grid, start: UVec2, goal: UVec2) -> (bool, usize) {
    let expanded = std::cell::Cell::new(0usize);
    let result = pathfinding::directed::astar::astar(
        &start,
        |c| {
            expanded.set(expanded.get() + 1);
            grid.neighbours(*c)
                .map(|(n, w)| (n, if w > 1.5 { 1_414_214u64 } else { 1_000_000 }))
                .collect::<Vec<_>>()
        },
        |c| (octile(*c, goal) * 1e6) as u64,
        |c| *c == goal,
    );
    (result.is_some(), expanded.get())
}

fn percentile(values: &mut [f64], p: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    values[((values.len() - 1) as f64 * p).round() as usize]
}

fn median_of(qs: &[&Query], f: impl Fn(&Query) -> Option<f64>) -> f64 {
    percentile(&mut qs.iter().filter_map(|q| f(q)).collect::<Vec<_>>(), 0.5)
}

fn mean_of(qs: &[&Query], f: impl Fn(&Query) -> f64) -> f64 {
    qs.iter().map(|q| f(q)).sum::<f64>() / qs.len().max(1) as f64
}

/// Medians on the pathfinding sample: (pf, ours), and their ratio.
fn pf_compare(qs: &[&Query]) -> (f64, f64, f64) {
    let sampled: Vec<&Query> = qs.iter().copied().filter(|q| q.pf_us.is_some()).collect();
    let pf = median_of(&sampled, |q| q.pf_us);
    let ours = median_of(&sampled, |q| Some(q.ours_us));
    (pf, ours, pf / ours)
}

fn print_table(r: &Report) {
    let all: Vec<&Query> = r.queries.iter().collect();
    let mode = match r.mode {
        PlanMode::Table => "table",
        PlanMode::Exact => "exact",
        PlanMode::Lattice => "lattice",
    };
    let note = if r.generated {
        " (generated queries)"
    } else {
        ""
    };
    println!(
        "\n{}{note}: {} queries, build {:.1} ms, {mode} mode, {} nodes, {:.1} MiB caches",
        r.name,
        all.len(),
        r.build_ms,
        r.nodes,
        r.cache_mb
    );
    println!(
        "{:>11} {:>5} | {:>15} {:>17} {:>10} | {:>7} {:>8} {:>8} | {:>7} {:>7} | {:>6} {:>5} | {:>4}",
        "buckets",
        "n",
        "ours med/p95 us",
        "flat med/p95 us",
        "pf med(n)",
        "ours ex",
        "flat ex",
        "pf ex",
        "mean %",
        "max %",
        "cells",
        "wpts",
        "fail"
    );
    let buckets: BTreeMap<u32, Vec<&Query>> = all.iter().fold(BTreeMap::new(), |mut m, q| {
        m.entry(q.bucket).or_insert_with(Vec::new).push(*q);
        m
    });
    let keys: Vec<u32> = buckets.keys().copied().collect();
    let groups = keys.len().clamp(1, 10);
    for chunk in keys.chunks(keys.len().div_ceil(groups).max(1)) {
        let qs: Vec<&Query> = chunk
            .iter()
            .flat_map(|b| buckets[b].iter().copied())
            .collect();
        let label = format!("{}-{}", chunk[0], chunk[chunk.len() - 1]);
        print_row(&label, &qs);
    }
    print_row("all", &all);
    let (pf, ours, ratio) = pf_compare(&all);
    let (cells, wp) = (
        mean_of(&all, |q| q.cells as f64),
        mean_of(&all, |q| q.waypoints as f64),
    );
    println!(
        "  pathfinding sample: {} queries, median pf {:.1} us vs ours {:.2} us: {:.1}x; flat/ours (all) {:.1}x; waypoints/cells {:.3}; pull median {:.2} us / mean {:.2} us vs ours median {:.2} / mean {:.2} us",
        all.iter().filter(|q| q.pf_us.is_some()).count(),
        pf,
        ours,
        ratio,
        median_of(&all, |q| Some(q.flat_us)) / median_of(&all, |q| Some(q.ours_us)),
        wp / cells,
        median_of(&all, |q| Some(q.pull_us)),
        mean_of(&all, |q| q.pull_us),
        median_of(&all, |q| Some(q.ours_us)),
        mean_of(&all, |q| q.ours_us)
    );
    // Flat A* is the reference: it should reproduce every optimum (1e-3; 0.006 where the
    // file rounds to cents). Skipped with --ours-only, where it does not run.
    if all.iter().any(|q| q.flat_us > 0.0) {
        let off = all.iter().filter(|q| q.flat_off).count();
        let what = if r.generated { "generated" } else { ".scen" };
        println!(
            "  flat A* off the {what} optimum: {off} of {} queries",
            all.len()
        );
    }
}

fn print_row(label: &str, qs: &[&Query]) {
    let p = |f: &dyn Fn(&Query) -> f64, at: f64| {
        percentile(&mut qs.iter().map(|q| f(q)).collect::<Vec<_>>(), at)
    };
    let pf_n = qs.iter().filter(|q| q.pf_us.is_some()).count();
    let max = qs.iter().map(|q| q.subopt).fold(0.0, f64::max);
    println!(
        "{label:>11} {:>5} | {:>7.2} {:>7.2} {:>8.1} {:>8.1} {:>6.1}({:>3}) | {:>7.0} {:>8.0} {:>8.0} | {:>7.3} {:>7.3} | {:>6.1} {:>5.1} | {:>4}",
        qs.len(),
        p(&|q| q.ours_us, 0.5),
        p(&|q| q.ours_us, 0.95),
        p(&|q| q.flat_us, 0.5),
        p(&|q| q.flat_us, 0.95),
        median_of(qs, |q| q.pf_us),
        pf_n,
        mean_of(qs, |q| q.ours_expanded as f64),
        mean_of(qs, |q| q.flat_expanded as f64),
        mean_of(
            &qs.iter()
                .copied()
                .filter(|q| q.pf_us.is_some())
                .collect::<Vec<_>>(),
            |q| q.pf_expanded as f64
        ),
        100.0 * mean_of(qs, |q| q.subopt),
        100.0 * max,
        mean_of(qs, |q| q.cells as f64),
        mean_of(qs, |q| q.waypoints as f64),
        qs.iter().filter(|q| q.failed).count()
    );
}

fn print_json(r: &Report) {
    let all: Vec<&Query> = r.queries.iter().collect();
    let (pf, _, speedup) = pf_compare(&all);
    let num = |x: f64| {
        if x.is_finite() {
            format!("{x:.4}")
        } else {
            "null".into()
        }
    };
    let fine = |x: f64| format!("{x:.6}");
    println!(
        "{{\"map\":\"{}\",\"queries\":{},\"ours_median_us\":{},\"flat_median_us\":{},\"pathfinding_median_us\":{},\"speedup_vs_pathfinding\":{},\"mean_subopt\":{},\"max_subopt\":{},\"failures\":{},\"mean_cells\":{},\"mean_waypoints\":{},\"build_ms\":{}}}",
        r.name,
        all.len(),
        num(median_of(&all, |q| Some(q.ours_us))),
        num(median_of(&all, |q| Some(q.flat_us))),
        num(pf),
        num(speedup),
        fine(mean_of(&all, |q| q.subopt)),
        fine(all.iter().map(|q| q.subopt).fold(0.0, f64::max)),
        all.iter().filter(|q| q.failed).count(),
        num(mean_of(&all, |q| q.cells as f64)),
        num(mean_of(&all, |q| q.waypoints as f64)),
        num(r.build_ms)
    );
}

/// Median time per bucket, one panel per map, log scale.
fn plot(reports: &[Report], path: &str) -> Result<(), Box<dyn std::error::Error>> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| "bad font")?;
    if let Some(dir) = std::path::Path::new(path).parent() {
        std::fs::create_dir_all(dir)?;
    }
    let cols = 3.min(reports.len().max(1));
    let rows = reports.len().div_ceil(cols).max(1);
    let root = BitMapBackend::new(path, (560 * cols as u32, 380 * rows as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    for (r, area) in reports.iter().zip(root.split_evenly((rows, cols))) {
        plot_one(r, &area)?;
    }
    root.present()?;
    Ok(())
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// A planner's name, colour and (bucket, median µs) points.
type Series = (&'static str, RGBColor, Vec<(u32, f64)>);

fn plot_one(r: &Report, area: &Area) -> Result<(), Box<dyn std::error::Error>> {
    let mut per: BTreeMap<u32, Vec<&Query>> = BTreeMap::new();
    for q in &r.queries {
        per.entry(q.bucket).or_default().push(q);
    }
    let series: [Series; 3] = [
        (
            "ours",
            BLUE,
            per.iter()
                .map(|(b, qs)| (*b, median_of(qs, |q| Some(q.ours_us))))
                .collect(),
        ),
        (
            "flat A*",
            RGBColor(230, 140, 0),
            per.iter()
                .map(|(b, qs)| (*b, median_of(qs, |q| Some(q.flat_us))))
                .collect(),
        ),
        (
            "pathfinding",
            RED,
            per.iter()
                .map(|(b, qs)| (*b, median_of(qs, |q| q.pf_us)))
                .filter(|p| p.1.is_finite())
                .collect(),
        ),
    ];
    let ys = series
        .iter()
        .flat_map(|s| s.2.iter().map(|p| p.1))
        .filter(|y| *y > 0.0);
    let (lo, hi) = ys.fold((f64::INFINITY, 0.0f64), |(lo, hi), y| {
        (lo.min(y), hi.max(y))
    });
    let (lo, hi) = if lo.is_finite() {
        (lo * 0.7, hi * 1.4)
    } else {
        (0.1, 10.0)
    };
    let max_b = per.keys().last().copied().unwrap_or(1).max(1);
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("{} — median µs per query", r.name),
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(55)
        .build_cartesian_2d(0u32..max_b + 1, (lo..hi).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("bucket (optimal length / 4)")
        .light_line_style(RGBColor(238, 238, 238))
        .y_labels(8)
        .label_style(("sans-serif", 12))
        .draw()?;
    for (name, color, points) in series {
        if points.is_empty() {
            continue;
        }
        chart
            .draw_series(LineSeries::new(
                points.iter().map(|p| (p.0, p.1.max(lo))),
                color.stroke_width(2),
            ))?
            .label(name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .draw()?;
    Ok(())
}
