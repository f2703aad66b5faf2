//! Whole-file tests of the reader on shapefiles written in memory by `test_file`.

use std::io::Cursor;

use super::test_file::{Rec, dbf, reversed, shp, square};
use super::*;
use crate::gis::core::{Footprint, Value};

type Mem = Cursor<Vec<u8>>;

fn sources(shp: Vec<u8>, shx: Option<Vec<u8>>, dbf: Option<Vec<u8>>) -> Sources<Mem> {
    Sources {
        name: "mem/x.shp".into(),
        shp: Cursor::new(shp),
        shx: shx.map(Cursor::new),
        dbf: dbf.map(Cursor::new),
        cpg: None,
        prj: None,
    }
}

fn read_all(file: &mut Shapefile<Mem>) -> Vec<Result<Footprint, ReadError>> {
    file.footprints().unwrap().collect()
}

fn heights(n: usize) -> Vec<u8> {
    let rows: Vec<(bool, Vec<&[u8]>)> = (0..n).map(|_| (false, vec![&b"12.5"[..]])).collect();
    dbf(&[("HEIGHT", 'N', 6, 1)], &rows, 0)
}

#[test]
fn records_become_footprints_with_attributes_and_counts() {
    let records = [
        Rec::Rings(vec![
            square(0.0, 0.0, 10.0),
            reversed(square(2.0, 2.0, 2.0)),
        ]),
        Rec::Null,
        Rec::Rings(vec![reversed(square(20.0, 0.0, 1.0))]),
    ];
    let (shp_bytes, shx) = shp(5, &records);
    let mut file =
        Shapefile::from_sources(sources(shp_bytes, Some(shx), Some(heights(3)))).unwrap();
    let info = file.info().clone();
    assert_eq!(info.shape_type, ShapeType::Polygon);
    assert_eq!((info.records, info.shx_records), (3, Some(3)));
    assert_eq!(info.bbox, [0.0, 0.0, 21.0, 10.0]);
    assert_eq!(info.fields()[0].name, "HEIGHT");
    assert!(info.warnings.is_empty(), "{:?}", info.warnings);
    let fps: Vec<Footprint> = read_all(&mut file)
        .into_iter()
        .map(Result::unwrap)
        .collect();
    assert_eq!(fps.iter().map(|f| f.record).collect::<Vec<_>>(), [0, 1, 2]);
    assert_eq!(fps[0].polygons[0].holes.len(), 1);
    assert!(fps[1].polygons.is_empty());
    assert_eq!(fps[2].attributes.get("height"), Some(&Value::Number(12.5)));
    let r = file.report();
    assert_eq!((r.records, r.records_null), (3, 1));
    assert_eq!((r.rings_outer, r.rings_hole, r.rings_rewound), (2, 1, 1));
    assert_eq!(r.net_area, 100.0 - 4.0 + 1.0);
    assert_eq!(r.bbox, Some([0.0, 0.0, 21.0, 10.0]));
}

#[test]
fn polygon_z_keeps_its_z_range() {
    let ring: Vec<(f64, f64, f64)> = square(0.0, 0.0, 1.0)
        .into_iter()
        .enumerate()
        .map(|(i, (x, y))| (x, y, 10.0 + i as f64))
        .collect();
    let (bytes, _) = shp(15, &[Rec::RingsZ(vec![ring])]);
    let mut file = Shapefile::from_sources(sources(bytes, None, None)).unwrap();
    let fp = read_all(&mut file).remove(0).unwrap();
    assert_eq!(fp.z, Some((10.0, 14.0)));
    assert_eq!(fp.polygons.len(), 1);
}

#[test]
fn other_shape_types_have_facts_but_no_footprints() {
    let (mut bytes, _) = shp(5, &[Rec::Null, Rec::Null]);
    bytes[32..36].copy_from_slice(&3i32.to_le_bytes());
    let mut file = Shapefile::from_sources(sources(bytes, None, Some(heights(2)))).unwrap();
    assert_eq!(file.info().records, 2);
    let err = file.footprints().err().unwrap();
    assert!(
        err.to_string().contains("unsupported shape type POLYLINE"),
        "{err}"
    );
    let rows: Vec<_> = file.rows().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 2);
}

#[test]
fn a_bad_record_is_an_error_naming_it_and_reading_goes_on() {
    let records = vec![Rec::Rings(vec![square(0.0, 0.0, 1.0)]); 3];
    let (mut bytes, shx) = shp(5, &records);
    // Record 1's first part start: make it point past the record's points.
    let second = 100 + (bytes.len() - 100) / 3;
    let part0 = second + 8 + 44;
    bytes[part0..part0 + 4].copy_from_slice(&9i32.to_le_bytes());
    let mut file = Shapefile::from_sources(sources(bytes, Some(shx), Some(heights(3)))).unwrap();
    let results = read_all(&mut file);
    assert_eq!(results.len(), 3);
    assert!(results[0].is_ok() && results[2].is_ok());
    let err = results[1].as_ref().unwrap_err();
    assert_eq!(err.record(), Some(1));
    assert!(
        err.to_string()
            .contains("mem/x.shp: record index 1 (number 2)"),
        "{err}"
    );
    assert_eq!(file.report().records_skipped, 1);
    // Attributes stay with their records after the bad one.
    assert_eq!(results[2].as_ref().unwrap().attributes.0.len(), 1);
}

#[test]
fn a_truncated_shp_gives_its_complete_records_then_one_error() {
    let records = vec![Rec::Rings(vec![square(0.0, 0.0, 1.0)]); 4];
    let (bytes, shx) = shp(5, &records);
    let cut = bytes[..bytes.len() - 20].to_vec();
    let mut file = Shapefile::from_sources(sources(cut, Some(shx), None)).unwrap();
    assert_eq!(file.info().records, 3);
    assert_eq!(file.info().shx_records, Some(4));
    assert!(file.info().warnings.iter().any(|w| w.contains("cut short")));
    let results = read_all(&mut file);
    assert_eq!(results.len(), 4);
    assert!(results[..3].iter().all(Result::is_ok));
    assert_eq!(results[3].as_ref().unwrap_err().record(), Some(3));
}

#[test]
fn deleted_rows_skip_their_records_and_keep_the_rest_aligned() {
    let records = vec![Rec::Rings(vec![square(0.0, 0.0, 1.0)]); 3];
    let (bytes, _) = shp(5, &records);
    let table = dbf(
        &[("ID", 'N', 3, 0)],
        &[(false, vec![b"1"]), (true, vec![b"2"]), (false, vec![b"3"])],
        0,
    );
    let mut file = Shapefile::from_sources(sources(bytes, None, Some(table))).unwrap();
    let fps: Vec<Footprint> = read_all(&mut file)
        .into_iter()
        .map(Result::unwrap)
        .collect();
    assert_eq!(fps.iter().map(|f| f.record).collect::<Vec<_>>(), [0, 2]);
    assert_eq!(fps[1].attributes.get("id"), Some(&Value::Number(3.0)));
    assert_eq!(file.report().skipped[0].record, 1);
}

#[test]
fn headers_that_are_no_shapefile_are_errors() {
    let (good, _) = shp(5, &[Rec::Null]);
    let mut not_shp = good.clone();
    not_shp[..4].copy_from_slice(&[3, 0x7D, 1, 1]);
    let err = Shapefile::from_sources(sources(not_shp, None, None))
        .err()
        .unwrap();
    assert!(err.to_string().contains("not a shapefile"), "{err}");
    let err = Shapefile::from_sources(sources(good[..60].to_vec(), None, None))
        .err()
        .unwrap();
    assert!(err.to_string().contains("too short"), "{err}");
    let mut bad_dbf = heights(1);
    bad_dbf[8..10].copy_from_slice(&5u16.to_le_bytes());
    let err = Shapefile::from_sources(sources(good, None, Some(bad_dbf)))
        .err()
        .unwrap();
    assert!(err.to_string().starts_with("mem/x.dbf:"), "{err}");
}

#[test]
fn missing_dbf_rows_leave_footprints_without_attributes() {
    let records = vec![Rec::Rings(vec![square(0.0, 0.0, 1.0)]); 3];
    let (bytes, _) = shp(5, &records);
    let mut file = Shapefile::from_sources(sources(bytes, None, Some(heights(2)))).unwrap();
    assert!(
        file.info()
            .warnings
            .iter()
            .any(|w| w.contains("2 rows for 3 records"))
    );
    let fps: Vec<Footprint> = read_all(&mut file)
        .into_iter()
        .map(Result::unwrap)
        .collect();
    assert!(fps[2].attributes.0.is_empty());
    assert_eq!(file.report().records_without_attributes, 1);
}

#[test]
fn files_open_with_their_sidecars() {
    let dir = std::env::temp_dir().join(format!("gis_read_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (bytes, shx) = shp(5, &[Rec::Rings(vec![square(0.0, 0.0, 1.0)])]);
    std::fs::write(dir.join("a.shp"), bytes).unwrap();
    std::fs::write(dir.join("a.SHX"), shx).unwrap();
    std::fs::write(dir.join("a.dbf"), heights(1)).unwrap();
    std::fs::write(dir.join("a.cpg"), "UTF-8\n").unwrap();
    std::fs::write(dir.join("a.prj"), "GEOGCS[\"GCS_WGS_1984\"]").unwrap();
    let mut file = Shapefile::open(dir.join("a.shp")).unwrap();
    assert_eq!(file.info().shx_records, Some(1));
    assert_eq!(file.info().cpg.as_deref(), Some("UTF-8\n"));
    assert!(file.info().prj.as_deref().unwrap().starts_with("GEOGCS"));
    assert_eq!(file.info().encoding, "UTF-8");
    assert_eq!(file.footprints().unwrap().count(), 1);
    let missing = Shapefile::open(dir.join("nope.shp")).err().unwrap();
    assert!(matches!(missing, ReadError::Io { .. }));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_shapefile_can_move_to_another_thread() {
    fn send<T: Send>(_: &T) {}
    let (bytes, _) = shp(5, &[Rec::Null]);
    let file = Shapefile::from_sources(sources(bytes, None, Some(heights(1)))).unwrap();
    send(&file);
}

#[test]
fn every_prefix_and_many_bit_flips_of_a_small_file_are_handled() {
    let records = [
        Rec::Rings(vec![
            square(0.0, 0.0, 10.0),
            reversed(square(2.0, 2.0, 2.0)),
        ]),
        Rec::Null,
        Rec::RingsZ(vec![vec![
            (0.0, 0.0, 1.0),
            (0.0, 1.0, 2.0),
            (1.0, 1.0, 3.0),
            (0.0, 0.0, 1.0),
        ]]),
    ];
    let (bytes, shx) = shp(5, &records);
    let table = heights(3);
    let exercise = |shp: Vec<u8>, shx: Vec<u8>, dbf: Vec<u8>| {
        let Ok(mut file) = Shapefile::from_sources(sources(shp, Some(shx), Some(dbf))) else {
            return;
        };
        if let Ok(it) = file.footprints() {
            // Every record, read or refused (`take` only guards against a runaway).
            assert!(it.take(10_000).count() < 10_000);
        }
    };
    for len in 0..bytes.len() {
        exercise(bytes[..len].to_vec(), shx.clone(), table.clone());
    }
    for len in 0..table.len() {
        exercise(bytes.clone(), shx.clone(), table[..len].to_vec());
    }
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    for _ in 0..2000 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let (mut s, mut x, mut d) = (bytes.clone(), shx.clone(), table.clone());
        for (k, target) in [&mut s, &mut x, &mut d].into_iter().enumerate() {
            let bit = ((state >> (k * 20)) % (target.len() as u64 * 8)) as usize;
            target[bit / 8] ^= 1 << (bit % 8);
        }
        exercise(s, x, d);
    }
}
