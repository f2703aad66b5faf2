//! The shapefile reader against the corpus (issue 16): every `*.truth.json` under `gis/`
//! (made by tools/shp_truth.py from pyshp and a raw walk of the headers) matches what the
//! kernel reads; the invalid set is handled as its README says (`gis/invalid.rs`); cut or
//! damaged copies of every corpus shapefile give error values, never a panic
//! (`gis/damage.rs`).

mod damage;
mod invalid;

use std::collections::BTreeMap;
use std::path::PathBuf;

use bevy_walkthrough::gis::read::{ReadError, ReadReport, Shapefile, ShapefileInfo, polygon_area};
use bevy_walkthrough::gis::{Attributes, Footprint, Value};
use serde_json::Value as Json;

use crate::corpus;

/// Every truth file under `gis/` and the `.shp` it describes.
fn truths() -> Vec<(PathBuf, Json)> {
    let files = corpus::files("gis", |p| p.to_string_lossy().ends_with(".truth.json"));
    assert!(files.len() >= 12, "{files:?}");
    files
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            let t: Json = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{p:?}: {e}"));
            (p.with_file_name(t["file"].as_str().unwrap()), t)
        })
        .collect()
}

fn f(v: &Json) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn u(v: &Json) -> usize {
    v.as_u64().unwrap_or_else(|| panic!("not a count: {v}")) as usize
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

fn assert_floats(what: &str, got: &[f64], want: &Json) {
    let want: Vec<f64> = want.as_array().unwrap().iter().map(f).collect();
    assert_eq!(got.len(), want.len(), "{what}");
    for (g, w) in got.iter().zip(&want) {
        assert!(close(*g, *w, 1e-15), "{what}: {got:?} vs {want:?}");
    }
}

/// The `.shp` and `.shx` header facts against the oracle's raw walk.
fn check_shp_header(name: &str, info: &ShapefileInfo, t: &Json) {
    let raw = &t["raw"]["shp"];
    assert_eq!(
        i64::from(info.shape_type.code()),
        raw["shape_type"].as_i64().unwrap(),
        "{name}"
    );
    assert_eq!(
        info.shape_type.name(),
        raw["shape_type_name"].as_str().unwrap(),
        "{name}"
    );
    assert_eq!(info.bytes, raw["bytes"].as_u64().unwrap(), "{name}");
    assert_eq!(
        info.declared_bytes,
        raw["declared_length_bytes"].as_u64().unwrap(),
        "{name}"
    );
    assert_floats(&format!("{name} bbox"), &info.bbox, &raw["bbox_header"]);
    assert_floats(
        &format!("{name} z range"),
        &info.z_range,
        &raw["z_range_header"],
    );
    assert_eq!(info.records, u(&raw["complete_records_walked"]), "{name}");
    let shx = t["raw"]["shx"]["records"].as_u64().map(|n| n as usize);
    assert_eq!(info.shx_records, shx, "{name}");
}

/// The `.dbf` header facts, fields and text encoding against the oracle.
fn check_dbf_header(name: &str, info: &ShapefileInfo, t: &Json) {
    let raw = &t["raw"]["dbf"];
    let Some(d) = &info.dbf else {
        assert!(raw.is_null(), "{name}: the oracle has a .dbf");
        return;
    };
    let got = (
        d.declared_records,
        d.complete_records,
        d.header_bytes,
        d.record_bytes,
    );
    let want = (
        u(&raw["declared_records"]),
        u(&raw["complete_records_present"]),
        u(&raw["header_bytes"]),
        u(&raw["record_bytes"]),
    );
    assert_eq!(got, want, "{name}");
    if let Some(fields) = t["fields"].as_array() {
        let got: Vec<(String, String, usize, usize)> = info
            .fields()
            .iter()
            .map(|x| {
                (
                    x.name.clone(),
                    x.kind.to_string(),
                    x.length.into(),
                    x.decimals.into(),
                )
            })
            .collect();
        let want: Vec<(String, String, usize, usize)> = fields
            .iter()
            .map(|x| {
                let s = |k: &str| x[k].as_str().unwrap().to_string();
                (s("name"), s("type"), u(&x["size"]), u(&x["decimal"]))
            })
            .collect();
        assert_eq!(got, want, "{name}");
    }
    let encoding = match t["encoding_used"].as_str() {
        Some("utf-8" | "utf_8") => "UTF-8",
        Some("latin1") => "windows-1252",
        Some("936") => "GBK",
        Some(other) => panic!("{name}: encoding {other} is not mapped in the test"),
        None => return,
    };
    assert_eq!(info.encoding, encoding, "{name}");
}

/// A `.dbf` value as the oracle writes it (pyshp: empty text is "", numbers are numbers).
fn same_value(got: Option<&Value>, want: &Json) -> bool {
    match (got, want) {
        (Some(Value::Null), Json::Null) => true,
        (Some(Value::Null), Json::String(s)) => s.is_empty(),
        (Some(Value::Text(a)), Json::String(b)) => a == b,
        (Some(Value::Number(a)), Json::Number(b)) => close(*a, b.as_f64().unwrap(), 1e-12),
        _ => false,
    }
}

/// Attributes: the first and last records, and the counts of categorical fields.
fn check_attributes(name: &str, rows: &[Attributes], t: &Json) {
    for (key, row) in [("first_record", rows.first()), ("last_record", rows.last())] {
        let Some(want) = t[key]["attributes"].as_object() else {
            continue;
        };
        let row = row.unwrap_or_else(|| panic!("{name}: no {key}"));
        for (field, value) in want {
            let got = row.get(field);
            assert!(
                same_value(got, value),
                "{name} {key} {field}: {got:?} vs {value}"
            );
        }
    }
    let Some(categories) = t["categorical_fields"].as_object() else {
        return;
    };
    for (field, want) in categories {
        let mut got: BTreeMap<String, usize> = BTreeMap::new();
        for row in rows {
            let text = row.get(field).and_then(Value::as_text).unwrap_or_default();
            *got.entry(text).or_default() += 1;
        }
        let want: BTreeMap<String, usize> = want
            .as_object()
            .unwrap()
            .iter()
            .map(|(k, v)| (k.clone(), u(v)))
            .collect();
        assert_eq!(got, want, "{name} {field}");
    }
}

/// How far the oracle's area may be from the truth: it sums the shoelace over absolute
/// coordinates, so its rounding grows with `ε √points |x| |y|` (by_14 in SWEREF99 metres and
/// polygonz in state-plane units lose digits that way; the reader sums relative to a point of
/// each ring).
fn oracle_area_tolerance(t: &Json, want: f64, points: f64) -> f64 {
    let b: Vec<f64> = t["bbox_computed"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    let (x, y) = (b[0].abs().max(b[2].abs()), b[1].abs().max(b[3].abs()));
    1e-9 * want.abs() + 4.0 * f64::EPSILON * points.sqrt() * x * y
}

/// Null shapes, the bounding box of all points, the z range, MultiPatch triangles.
fn check_extent(name: &str, fps: &[Footprint], r: &ReadReport, t: &Json) {
    assert_eq!(r.records_null, u(&t["geometry"]["null_shapes"]), "{name}");
    assert_floats(
        &format!("{name} computed bbox"),
        &r.bbox.unwrap(),
        &t["bbox_computed"],
    );
    if let Some(z) = t["z_computed"].as_array() {
        let zs = || fps.iter().filter_map(|f| f.z);
        let lo = zs().map(|z| z.0).fold(f64::INFINITY, f64::min);
        let hi = zs().map(|z| z.1).fold(f64::NEG_INFINITY, f64::max);
        assert!(
            close(lo, f(&z[0]), 1e-15) && close(hi, f(&z[1]), 1e-15),
            "{name} z"
        );
    }
    if let Some(kinds) = t["multipatch_part_types"].as_object() {
        assert!(kinds.contains_key("TriangleStrip") || kinds.contains_key("TriangleFan"));
        assert!(
            r.triangles > 0 && fps.iter().any(|f| !f.triangles.is_empty()),
            "{name}"
        );
    }
}

/// Ring counts against the oracle's; `true` when the file is clean enough (no orphan holes,
/// nothing dropped) that areas and hole indices must match too.
fn check_rings(name: &str, r: &ReadReport, g: &Json) -> bool {
    let n = |k: &str| g[k].as_u64().unwrap_or(0) as usize;
    assert_eq!(r.rings_unclosed, n("rings_unclosed"), "{name}");
    let dropped = r.rings_self_intersecting + r.rings_non_finite;
    let all = r.rings_outer + r.rings_hole + r.rings_zero_area + dropped;
    assert_eq!(all, n("parts_total"), "{name}");
    // Slivers the oracle's absolute-coordinate sums cannot resolve are zero-area here (nyc has
    // two 2e-14 deg² triangles, one the oracle calls zero-area, one a hole); each such ring
    // may be any one of the oracle's outers, holes or zero-area rings.
    assert!(r.rings_zero_area >= n("rings_zero_area"), "{name}");
    let slivers = r.rings_zero_area - n("rings_zero_area");
    let orphans = n("holes_not_inside_an_outer_of_same_record");
    if orphans > 0 || dropped > 0 {
        // polygon.shp: a bow tie and two "holes" outside the only outer.
        assert_eq!(r.rings_hole + orphans, n("rings_hole_ccw"), "{name}");
        assert!(
            r.rings_rewound + r.rings_self_intersecting >= orphans,
            "{name}"
        );
        return false;
    }
    let off =
        r.rings_outer.abs_diff(n("rings_outer_cw")) + r.rings_hole.abs_diff(n("rings_hole_ccw"));
    assert!(
        off <= slivers,
        "{name}: {} outers, {} holes, {slivers} slivers",
        r.rings_outer,
        r.rings_hole
    );
    assert_eq!(r.rings_rewound, 0, "{name}");
    true
}

/// Net areas (the file's, the first record's) and which records have holes or several
/// outers.
fn check_areas(name: &str, fps: &[Footprint], r: &ReadReport, t: &Json) {
    let g = &t["geometry"];
    let want = f(&t["area"]["net_area_sum"]);
    let tol = oracle_area_tolerance(t, want, f(&g["points_total"]));
    assert!(
        (r.net_area - want).abs() <= tol,
        "{name} net area {} vs {want} ± {tol}",
        r.net_area
    );
    let first = &t["first_record"]["geometry"];
    if let Some(want) = first["net_area"].as_f64() {
        let got: f64 = fps[0].polygons.iter().map(polygon_area).sum();
        let tol = oracle_area_tolerance(t, want, f(&first["points"]));
        assert!(
            (got - want).abs() <= tol,
            "{name} first record area {got} vs {want}"
        );
    }
    let indices = |k: &str| -> Vec<usize> { g[k].as_array().unwrap().iter().map(u).collect() };
    let holed: Vec<usize> = fps
        .iter()
        .filter(|f| f.polygons.iter().any(|p| !p.holes.is_empty()))
        .map(|f| f.record)
        .collect();
    assert_eq!(holed, indices("record_indices_with_holes"), "{name}");
    let multi: Vec<usize> = fps
        .iter()
        .filter(|f| f.polygons.len() > 1)
        .map(|f| f.record)
        .collect();
    assert_eq!(
        multi,
        indices("record_indices_with_multiple_outers"),
        "{name}"
    );
}

/// Height statistics of numeric fields, with the net area of each record.
fn check_heights(name: &str, fps: &[Footprint], t: &Json) {
    let Some(fields) = t["height_like_fields"].as_object() else {
        return;
    };
    for (field, want) in fields {
        let values: Vec<(f64, Option<f64>)> = fps
            .iter()
            .map(|fp| {
                let area: f64 = fp.polygons.iter().map(polygon_area).sum();
                (area, fp.attributes.get(field).and_then(Value::as_f64))
            })
            .collect();
        let present: Vec<f64> = values.iter().filter_map(|v| v.1).collect();
        assert_eq!(present.len(), u(&want["count"]), "{name} {field}");
        assert_eq!(
            values.len() - present.len(),
            u(&want["nulls"]),
            "{name} {field}"
        );
        let zeros = present.iter().filter(|v| **v == 0.0).count();
        assert_eq!(zeros, u(&want["zeros"]), "{name} {field}");
        let min = present.iter().copied().fold(f64::INFINITY, f64::min);
        let max = present.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(
            (min, max),
            (f(&want["min"]), f(&want["max"])),
            "{name} {field}"
        );
        let mean = present.iter().sum::<f64>() / present.len() as f64;
        assert!(close(mean, f(&want["mean"]), 1e-12), "{name} {field} mean");
        let weighted: f64 = values.iter().filter_map(|(a, v)| v.map(|v| a * v)).sum();
        let w = f(&want["sum_net_area_times_value"]);
        let points = f(&t["geometry"]["points_total"]);
        let tol = oracle_area_tolerance(t, w, points) * max.abs().max(1.0);
        assert!(
            (weighted - w).abs() <= tol,
            "{name} {field}: Σ area × value {weighted} vs {w}"
        );
    }
}

/// One footprint file the oracle read without error: everything it states.
fn check_footprints(name: &str, file: &mut Shapefile, t: &Json) {
    let results: Vec<Result<Footprint, ReadError>> = file.footprints().unwrap().collect();
    let fps: Vec<Footprint> = results.into_iter().map(|r| r.unwrap()).collect();
    assert_eq!(fps.len(), u(&t["record_count"]["shapes"]), "{name}");
    let report = file.report().clone();
    check_extent(name, &fps, &report, t);
    if t["geometry"].get("rings_outer_cw").is_some() && check_rings(name, &report, &t["geometry"]) {
        check_areas(name, &fps, &report, t);
    }
    check_heights(name, &fps, t);
    let rows: Vec<Attributes> = fps.iter().map(|f| f.attributes.clone()).collect();
    check_attributes(name, &rows, t);
    println!("{name}: {} footprints, {report:?}", fps.len());
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn every_truth_file_matches_what_the_reader_reads() {
    for (shp, t) in truths() {
        let name = shp.display().to_string();
        if t["raw"]["shp"]["file_code"].as_i64() != Some(9994) {
            let err = Shapefile::open(&shp)
                .err()
                .unwrap_or_else(|| panic!("{name} opened"));
            assert!(
                matches!(err, ReadError::NotShapefile { .. }),
                "{name}: {err}"
            );
            continue;
        }
        let mut file = Shapefile::open(&shp).unwrap_or_else(|e| panic!("{e}"));
        let info = file.info().clone();
        check_shp_header(&name, &info, &t);
        check_dbf_header(&name, &info, &t);
        if t.get("pyshp_error").is_some() {
            continue; // the cut copies: see invalid.rs
        }
        if t["record_count"]["dbf_records"].is_u64() {
            let rows = info.dbf.as_ref().map(|d| d.complete_records);
            assert_eq!(rows, Some(u(&t["record_count"]["dbf_records"])), "{name}");
        }
        if info.shape_type.is_footprint() {
            check_footprints(&name, &mut file, &t);
        } else {
            assert!(file.footprints().is_err(), "{name}");
            let rows: Vec<Attributes> = file.rows().map(Result::unwrap).collect();
            assert_eq!(rows.len(), u(&t["record_count"]["dbf_records"]), "{name}");
            check_attributes(&name, &rows, &t);
        }
    }
}
