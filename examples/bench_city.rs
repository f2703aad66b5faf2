//! Scale of the city pipeline (paper III.B, issue "cities from shapefiles"): deterministic
//! synthetic cities of 10 000, 100 000 and 1 000 000 footprints (`gis::synthetic`: blocks of
//! rectangles, L shapes and courtyards with a hole) and the corpus shapefiles, each read and
//! pulled up into white models by `gis::city::for_each_building`, streaming (each building is
//! dropped once counted, as a tiler or exporter that writes it out would).
//!
//! ```text
//! cargo run --release --example bench_city [-- --json] [--sizes 10000,100000] [FILE.shp...]
//! ```
//!
//! Per source: `read_s` is a pass that only reads and repairs every footprint, `total_s` a
//! second pass of the whole pipeline (read, place in the local frame, rules, extrude),
//! `extrude_s` = `total_s − read_s` (placing, rules, triangulating and extruding), each
//! single-threaded; `triangles` built, and `peak_rss_mb` the process's peak resident memory
//! during the two passes (Linux: `/proc/self/status` VmHWM, reset per source by
//! `/proc/self/clear_refs`; null elsewhere). Writing the synthetic files is not timed.
//! Without `--json` it prints a table with footprints/s and triangles/s. Synthetic files go to
//! `target/bench_city/`; the corpus (`$WALKTHROUGH_CORPUS` or `../shared/corpus`) is used
//! when present: nyc-buildings with `assets/rules/nyc.rules.ron`, gothenburg-by14 with the
//! default rules. Files given on the command line use the default rules.

use std::path::{Path, PathBuf};
use std::time::Instant;

use bevy_walkthrough::gis::city::{CityOptions, for_each_building};
use bevy_walkthrough::gis::crs::Crs;
use bevy_walkthrough::gis::read::Shapefile;
use bevy_walkthrough::gis::rules::Rules;
use bevy_walkthrough::gis::synthetic;
use serde_json::json;

/// The synthetic cities' coordinate system: a transverse Mercator true to scale at the origin.
const LOCAL_TM: &str =
    "+proj=tmerc +lat_0=40.7 +lon_0=-74.0 +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m";

/// Corpus shapefiles and their rule files (none: the default rules).
const CORPUS: [(&str, Option<&str>); 2] = [
    (
        "gis/nyc-buildings/buildings.shp",
        Some("assets/rules/nyc.rules.ron"),
    ),
    ("gis/gothenburg-by14/by_14.shp", None),
];

/// One source to measure.
struct Source {
    name: String,
    path: PathBuf,
    rules: Rules,
    crs: Option<Crs>,
}

/// What one source measured.
struct Run {
    footprints: usize,
    read_s: f64,
    extrude_s: f64,
    total_s: f64,
    triangles: usize,
    peak_rss_mb: Option<f64>,
}

fn main() {
    let (json, sizes, files) = match arguments() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{e}\nusage: bench_city [--json] [--sizes N,N,...] [FILE.shp...]");
            std::process::exit(2);
        }
    };
    let sources = match sources(&sizes, &files) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("bench_city: {e}");
            std::process::exit(1);
        }
    };
    if !json {
        println!(
            "{:<28} {:>10} {:>8} {:>9} {:>8} {:>12} {:>12} {:>12} {:>11} {:>8}",
            "source",
            "footprints",
            "read_s",
            "extrude_s",
            "total_s",
            "read fp/s",
            "extrude fp/s",
            "total fp/s",
            "triangles/s",
            "rss MB"
        );
    }
    for source in sources {
        match measure(&source) {
            Ok(run) if json => println!("{}", line(&source.name, &run)),
            Ok(run) => println!("{}", row(&source.name, &run)),
            Err(e) => {
                eprintln!("bench_city: {}: {e}", source.name);
                std::process::exit(1);
            }
        }
    }
}

/// `--json`, `--sizes` and the files.
fn arguments() -> Result<(bool, Vec<usize>, Vec<PathBuf>), String> {
    let (mut json, mut sizes, mut files) = (false, vec![10_000, 100_000, 1_000_000], Vec::new());
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--json" => json = true,
            "--sizes" => {
                let list = args.next().ok_or("--sizes needs a value")?;
                sizes = list
                    .split(',')
                    .map(|n| n.trim().parse().map_err(|e| format!("--sizes {n}: {e}")))
                    .collect::<Result<_, _>>()?;
            }
            a if a.starts_with("--") => return Err(format!("unknown argument {a}")),
            file => files.push(PathBuf::from(file)),
        }
    }
    Ok((json, sizes, files))
}

/// The synthetic cities (written now), the corpus files found, and the given files.
fn sources(sizes: &[usize], files: &[PathBuf]) -> Result<Vec<Source>, String> {
    let mut out = Vec::new();
    let dir = Path::new("target/bench_city");
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let synthetic_rules = rules(Some("assets/rules/synthetic.rules.ron"))?;
    let crs = Crs::from_proj(LOCAL_TM).map_err(|e| e.to_string())?;
    for &n in sizes {
        let path = dir.join(format!("synthetic_{n}.shp"));
        if !path.is_file() {
            eprintln!("writing {} ...", path.display());
            synthetic::write_shapefile(&path, synthetic::footprints(n, 1))
                .map_err(|e| format!("{}: {e}", path.display()))?;
        }
        out.push(Source {
            name: format!("synthetic_{n}"),
            path,
            rules: synthetic_rules.clone(),
            crs: Some(crs.clone()),
        });
    }
    let corpus = std::env::var_os("WALKTHROUGH_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("../shared/corpus"));
    for (file, rule_file) in CORPUS {
        let path = corpus.join(file);
        if path.is_file() {
            out.push(Source {
                name: file.to_string(),
                path,
                rules: rules(rule_file)?,
                crs: None,
            });
        } else {
            eprintln!("{} not found: not measured", path.display());
        }
    }
    for path in files {
        out.push(Source {
            name: path.display().to_string(),
            path: path.clone(),
            rules: Rules::default(),
            crs: None,
        });
    }
    Ok(out)
}

/// A rule file, or the default rules.
fn rules(path: Option<&str>) -> Result<Rules, String> {
    let Some(path) = path else {
        return Ok(Rules::default());
    };
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    Rules::from_ron(&text).map_err(|e| format!("{path}: {e}"))
}

/// The read pass, then the whole pipeline, streaming.
fn measure(source: &Source) -> Result<Run, String> {
    reset_peak_rss();
    let start = Instant::now();
    let mut file = Shapefile::open(&source.path).map_err(|e| e.to_string())?;
    let mut footprints = 0;
    for f in file.footprints().map_err(|e| e.to_string())? {
        footprints += usize::from(f.is_ok());
    }
    let read_s = start.elapsed().as_secs_f64();

    let start = Instant::now();
    let mut file = Shapefile::open(&source.path).map_err(|e| e.to_string())?;
    let options = CityOptions {
        rules: source.rules.clone(),
        crs: source.crs.clone(),
        origin: None,
        floor: false,
    };
    let mut vertices = 0;
    let (_, report) = for_each_building(&mut file, &options, &|_| None, |b| {
        vertices += b.mesh.positions.len();
    })
    .map_err(|e| e.to_string())?;
    let total_s = start.elapsed().as_secs_f64();
    if report.built > 0 && vertices == 0 {
        return Err("buildings without vertices".into());
    }
    Ok(Run {
        footprints,
        read_s,
        extrude_s: (total_s - read_s).max(0.0),
        total_s,
        triangles: report.triangles,
        peak_rss_mb: peak_rss_mb(),
    })
}

/// The JSON line of a run.
fn line(source: &str, run: &Run) -> serde_json::Value {
    json!({
        "source": source,
        "footprints": run.footprints,
        "read_s": round(run.read_s),
        "extrude_s": round(run.extrude_s),
        "total_s": round(run.total_s),
        "triangles": run.triangles,
        "peak_rss_mb": run.peak_rss_mb.map(|m| (m * 10.0).round() / 10.0),
    })
}

/// The table row of a run.
fn row(source: &str, run: &Run) -> String {
    let rate = |n: usize, s: f64| if s > 0.0 { n as f64 / s } else { f64::NAN };
    let rss = run
        .peak_rss_mb
        .map_or("-".to_string(), |m| format!("{m:.0}"));
    format!(
        "{source:<28} {:>10} {:>8.3} {:>9.3} {:>8.3} {:>12.0} {:>12.0} {:>12.0} {:>11.0} {rss:>8}",
        run.footprints,
        run.read_s,
        run.extrude_s,
        run.total_s,
        rate(run.footprints, run.read_s),
        rate(run.footprints, run.extrude_s),
        rate(run.footprints, run.total_s),
        rate(run.triangles, run.total_s),
    )
}

fn round(s: f64) -> f64 {
    (s * 1e4).round() / 1e4
}

/// Resets the kernel's peak-RSS mark (Linux; ignored elsewhere).
fn reset_peak_rss() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// Peak resident memory since the last reset, in MiB (Linux).
fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb / 1024.0)
}
