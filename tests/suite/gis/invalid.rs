//! `gis/invalid/` handled as its README says: which sets are errors, which are recoveries.

use std::path::PathBuf;

use bevy_walkthrough::gis::Footprint;
use bevy_walkthrough::gis::read::{ReadError, Shapefile};
use serde_json::Value as Json;

use crate::corpus;

fn invalid(name: &str) -> (PathBuf, Json) {
    let shp = corpus::path(&format!("gis/invalid/{name}.shp"));
    let text = std::fs::read_to_string(shp.with_extension("truth.json")).unwrap();
    (shp, serde_json::from_str(&text).unwrap())
}

fn count(t: &Json, pointer: &str) -> usize {
    t.pointer(pointer).and_then(Json::as_u64).unwrap() as usize
}

/// An error: dBase bytes whose "header" declares 2.18 GB; nothing is sized by it.
#[test]
#[ignore = "needs ../shared/corpus"]
fn bad_shp_is_refused_naming_its_declared_length() {
    let (shp, t) = invalid("bad");
    let err = Shapefile::open(&shp).err().unwrap();
    let ReadError::NotShapefile {
        declared, bytes, ..
    } = &err
    else {
        panic!("{err}");
    };
    assert_eq!(
        *declared,
        t["raw"]["shp"]["declared_length_bytes"].as_i64().unwrap()
    );
    assert_eq!(*bytes, t["raw"]["shp"]["bytes"].as_u64().unwrap());
    assert!(
        err.to_string().contains("bad.shp: not a shapefile"),
        "{err}"
    );
}

/// A recovery: exactly the records the headers declare, warnings for the bytes after them.
#[test]
#[ignore = "needs ../shared/corpus"]
fn corrupt_too_long_reads_its_records_and_warns() {
    let (shp, t) = invalid("corrupt_too_long");
    let mut file = Shapefile::open(&shp).unwrap();
    assert_eq!(file.info().records, count(&t, "/record_count/shapes"));
    let w = file.info().warnings.join("\n");
    assert!(w.contains("5 bytes after the last record"), "{w}");
    assert!(w.contains(".dbf has 5 bytes after its last row"), "{w}");
    assert_eq!(file.rows().count(), count(&t, "/record_count/dbf_records"));
}

/// A recovery: an HTML page for a `.cpg` falls back to UTF-8, with a warning.
#[test]
#[ignore = "needs ../shared/corpus"]
fn htmlcpg_falls_back_to_utf8() {
    let (shp, t) = invalid("htmlcpg");
    let mut file = Shapefile::open(&shp).unwrap();
    assert_eq!(file.info().encoding, "UTF-8");
    let warned = file
        .info()
        .warnings
        .iter()
        .any(|w| w.contains(".cpg holds no code page name"));
    assert!(warned, "{:?}", file.info().warnings);
    let texts: Vec<String> = file
        .rows()
        .map(|r| r.unwrap().get("field").unwrap().as_text().unwrap())
        .collect();
    let want: Vec<&str> = ["first_record", "last_record"]
        .map(|k| t[k]["attributes"]["field"].as_str().unwrap())
        .to_vec();
    assert_eq!(texts, want);
    assert_eq!(texts, ["💩", "Hněvošický háj"]);
}

/// The complete records, then one error naming the record the cut goes through.
#[test]
#[ignore = "needs ../shared/corpus"]
fn a_truncated_shp_ends_with_an_error_naming_the_cut_record() {
    let (shp, t) = invalid("derived/buildings_trunc_shp");
    let complete = count(&t, "/raw/shp/complete_records_walked");
    let mut file = Shapefile::open(&shp).unwrap();
    assert_eq!(file.info().shx_records, Some(count(&t, "/raw/shx/records")));
    let results: Vec<_> = file.footprints().unwrap().collect();
    assert_eq!(results.len(), complete + 1);
    let with_attributes =
        |r: &Result<Footprint, ReadError>| r.as_ref().is_ok_and(|f| !f.attributes.0.is_empty());
    assert!(results[..complete].iter().all(with_attributes));
    let err = results[complete].as_ref().unwrap_err();
    assert_eq!(err.record(), Some(complete));
    let named = format!(
        "buildings_trunc_shp.shp: record index {complete} (number {})",
        complete + 1
    );
    assert!(err.to_string().contains(&named), "{err}");
    assert_eq!(file.report().records_skipped, 1);
}

/// Every record; those with a complete row get attributes, the rest are counted.
#[test]
#[ignore = "needs ../shared/corpus"]
fn a_truncated_dbf_leaves_the_rest_without_attributes() {
    let (shp, t) = invalid("derived/buildings_trunc_dbf");
    let rows = count(&t, "/raw/dbf/complete_records_present");
    let records = count(&t, "/raw/shp/complete_records_walked");
    let mut file = Shapefile::open(&shp).unwrap();
    let warned = file
        .info()
        .warnings
        .iter()
        .any(|w| w.contains(&format!("holds {rows} complete")));
    assert!(warned, "{:?}", file.info().warnings);
    let fps: Vec<Footprint> = file.footprints().unwrap().map(Result::unwrap).collect();
    assert_eq!(fps.len(), records);
    assert!(
        fps[..rows]
            .iter()
            .all(|f| f.attributes.get("height").is_some())
    );
    assert!(fps[rows..].iter().all(|f| f.attributes.0.is_empty()));
    assert_eq!(file.report().records_without_attributes, records - rows);
}
