//! One JSON line per shapefile: what the `gis` reader makes of it.
//!
//! ```text
//! cargo run --release --example shp_info -- ../shared/corpus/gis/nyc-buildings/buildings.shp
//! ```
//!
//! Keys: `file`, `shape_type`, `records`, `dbf_records` (complete rows), `rings_outer`,
//! `rings_hole`, `rings_zero_area`, `bbox` (header, `[min x, min y, max x, max y]` in file
//! coordinates), `fields` (`[{name, type}]`), `net_area` (file units squared, outers minus
//! holes), `crs` (the `.prj` as understood, its error text, or null), `encoding`, `error`
//! (null, or the first error: the file, or the first record that could not be read), and the
//! report's other counts and warnings. Files of points or lines get their facts and null ring
//! counts.

use bevy_walkthrough::gis::crs::describe_wkt;
use bevy_walkthrough::gis::read::{ReadReport, Shapefile, ShapefileInfo};
use serde_json::{Value, json};

fn main() {
    let paths: Vec<String> = std::env::args().skip(1).collect();
    if paths.is_empty() {
        eprintln!("usage: shp_info FILE.shp...");
        std::process::exit(2);
    }
    for path in paths {
        println!("{}", describe(&path));
    }
}

/// The JSON line for one file.
fn describe(path: &str) -> Value {
    let mut file = match Shapefile::open(path) {
        Ok(f) => f,
        Err(e) => return json!({ "file": path, "error": e.to_string() }),
    };
    let info = file.info().clone();
    let mut line = facts(&info);
    let mut error = Value::Null;
    match file.footprints() {
        Ok(footprints) => {
            for fp in footprints {
                if let Err(e) = fp
                    && error.is_null()
                {
                    error = json!(e.to_string());
                }
            }
            counts(&mut line, file.report());
        }
        Err(e) => line["footprints"] = json!(e.to_string()),
    }
    line["error"] = error;
    line["warnings"] = json!(file.report().warnings);
    line
}

/// The header facts.
fn facts(info: &ShapefileInfo) -> Value {
    let fields: Vec<Value> = info
        .fields()
        .iter()
        .map(|f| json!({ "name": f.name, "type": f.kind.to_string() }))
        .collect();
    let crs = info.prj.as_deref().map(|wkt| match describe_wkt(wkt) {
        Ok(s) => s,
        Err(e) => e.to_string(),
    });
    json!({
        "file": info.file,
        "shape_type": info.shape_type.name(),
        "records": info.records,
        "shx_records": info.shx_records,
        "dbf_records": info.dbf.as_ref().map(|d| d.complete_records),
        "rings_outer": null,
        "rings_hole": null,
        "rings_zero_area": null,
        "bbox": info.bbox,
        "z_range": info.z_range,
        "fields": if info.dbf.is_some() { json!(fields) } else { Value::Null },
        "net_area": null,
        "crs": crs,
        "encoding": info.encoding,
    })
}

/// The report's counts.
fn counts(line: &mut Value, r: &ReadReport) {
    for (key, value) in [
        ("footprints", r.records),
        ("rings_outer", r.rings_outer),
        ("rings_hole", r.rings_hole),
        ("rings_zero_area", r.rings_zero_area),
        ("rings_rewound", r.rings_rewound),
        ("rings_unclosed", r.rings_unclosed),
        ("rings_self_intersecting", r.rings_self_intersecting),
        ("records_null", r.records_null),
        ("records_skipped", r.records_skipped),
        ("records_without_attributes", r.records_without_attributes),
        ("triangles", r.triangles),
    ] {
        line[key] = json!(value);
    }
    line["net_area"] = json!(r.net_area);
}
