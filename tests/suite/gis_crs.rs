//! The corpus `.prj` files (issue 16): every one is understood, as what its truth file says,
//! and the bounding-box corners of every set with a `.prj` and a header bbox go to local ENU
//! metres and back within 1 m (in fact within a micrometre), landing where the city is.

use std::path::Path;

use bevy_walkthrough::gis::crs::{Crs, LocalFrame};
use glam::DVec3;

use crate::corpus;

fn truth(prj: &Path) -> Option<serde_json::Value> {
    let path = prj.with_extension("truth.json");
    let text = std::fs::read_to_string(&path).ok()?;
    Some(serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
}

fn read_crs(path: &Path) -> Crs {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Crs::from_wkt(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn every_corpus_prj_is_understood() {
    let files = corpus::files("gis", |p| {
        p.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("prj") || e.eq_ignore_ascii_case("qpj"))
    });
    assert!(files.len() >= 6, "{files:?}");
    for path in &files {
        let crs = read_crs(path);
        println!("{}: {}", path.display(), crs.description());
        let Some(t) = truth(path).filter(|t| t.get("prj").is_some()) else {
            continue;
        };
        let prj = &t["prj"];
        assert_eq!(
            crs.is_geographic(),
            !prj["projected"].as_bool().unwrap(),
            "{path:?}"
        );
        let name = prj["name"].as_str().unwrap().replace('_', " ");
        let name = name
            .strip_prefix("GCS ")
            .unwrap_or(&name)
            .replace("WGS 1984", "WGS 84");
        assert!(
            crs.description().contains(&name),
            "{}: {name}",
            crs.description()
        );
    }
}

/// Where each set is: longitude, latitude of its bbox centre within 0.1°.
const PLACES: [(&str, f64, f64); 3] = [
    ("nyc-buildings", -74.0, 40.71),
    ("gothenburg-by14", 11.9, 57.7),
    ("htmlcpg", -108.8, 41.25),
];

#[test]
#[ignore = "needs ../shared/corpus"]
fn corpus_bbox_corners_round_trip_in_enu() {
    let prjs = corpus::files("gis", |p| p.extension().is_some_and(|e| e == "prj"));
    let mut sets = 0;
    for prj in &prjs {
        let Some(bbox) = truth(prj).and_then(|t| t["bbox_header"].as_array().cloned()) else {
            continue;
        };
        let b: Vec<f64> = bbox.iter().map(|v| v.as_f64().unwrap()).collect();
        let crs = read_crs(prj);
        let frame = LocalFrame::from_bbox(&crs, [b[0], b[1], b[2], b[3]]).unwrap();
        let o = frame.origin();
        let name = prj.file_stem().unwrap().to_string_lossy().to_string();
        let (_, lon, lat) = PLACES
            .iter()
            .find(|(set, _, _)| prj.to_string_lossy().contains(set) || name == *set)
            .unwrap_or_else(|| panic!("no expected place for {}", prj.display()));
        assert!(
            (o.lon - lon).abs() < 0.1 && (o.lat - lat).abs() < 0.1,
            "{prj:?}: {o:?}"
        );
        let mut worst = 0.0f64;
        for (x, y) in [(b[0], b[1]), (b[2], b[1]), (b[2], b[3]), (b[0], b[3])] {
            let file = DVec3::new(x, y, 25.0);
            let enu = frame.file_to_enu(&crs, file).unwrap();
            assert!(
                enu.truncate().length() < 50_000.0,
                "{prj:?}: corner {enu} from the centre"
            );
            let back = frame.enu_to_file(&crs, enu).unwrap();
            let d = back - file;
            let metres = match crs.linear_unit() {
                Some(unit) => d.truncate().length() * unit,
                None => d.truncate().length() * 111_320.0,
            };
            worst = worst.max(metres).max(d.z.abs() * crs.z_unit());
        }
        assert!(worst < 1.0, "{prj:?}: {worst} m");
        println!(
            "{}: {} at {o:?}, corners back within {worst:.1e} m",
            prj.display(),
            crs.description()
        );
        sets += 1;
    }
    assert!(
        sets >= 3,
        "expected nyc-buildings, gothenburg-by14 and htmlcpg, got {sets}"
    );
}
