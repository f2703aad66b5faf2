//! Published reference points: projected coordinates ↔ longitude and latitude.

use glam::DVec3;

use super::*;

/// Metres between two longitude / latitude pairs a few millimetres apart.
fn ground_distance(a: Geodetic, lon: f64, lat: f64) -> f64 {
    let m = 6_371_000.0 * 1f64.to_radians();
    let (dx, dy) = (
        (a.lon - lon) * m * lat.to_radians().cos(),
        (a.lat - lat) * m,
    );
    dx.hypot(dy)
}

/// Checks `crs` maps (lon, lat) to (x, y) and back within `tolerance` metres.
fn check(crs: &Crs, lon: f64, lat: f64, x: f64, y: f64, tolerance: f64) -> (f64, f64) {
    let unit = crs.linear_unit().unwrap_or(1.0);
    let p = crs.geodetic_to_file(Geodetic::new(lon, lat, 0.0)).unwrap();
    let forward = ((p.x - x) * unit).hypot((p.y - y) * unit);
    let g = crs.file_to_geodetic(DVec3::new(x, y, 0.0)).unwrap();
    let inverse = ground_distance(g, lon, lat);
    assert!(
        forward < tolerance && inverse < tolerance,
        "{}: ({lon}, {lat}) → ({}, {}) vs ({x}, {y}): {forward} m, back {inverse} m",
        crs.description(),
        p.x,
        p.y
    );
    (forward, inverse)
}

fn dm(d: f64, m: f64) -> f64 {
    d + m / 60.0
}

/// Lantmäteriet (Informationsförsörjning Geodesi), "Kontrollpunkter för SWEREF 99 TM",
/// 2007-11-20: SWEREF 99 latitude, longitude → N, E (millimetres). SWEREF 99 TM is UTM
/// zone 33 on GRS 1980, so the same points check EPSG:25833, and EPSG:32633 (WGS 84's
/// ellipsoid, a tenth of a millimetre away) within 1 mm.
#[test]
fn sweref99_tm_and_utm_33n_control_points() {
    let points = [
        (dm(55.0, 0.0), dm(12.0, 45.0), 6097106.672, 356083.438),
        (dm(55.0, 0.0), dm(14.0, 15.0), 6095048.642, 452024.069),
        (dm(57.0, 0.0), dm(12.0, 45.0), 6319636.937, 363331.554),
        (dm(57.0, 0.0), dm(19.0, 30.0), 6326392.707, 773251.054),
        (dm(59.0, 0.0), dm(11.0, 15.0), 6546096.724, 284626.066),
        (dm(59.0, 0.0), dm(19.0, 30.0), 6548757.206, 758410.519),
        (dm(61.0, 0.0), dm(12.0, 45.0), 6764877.311, 378323.440),
        (dm(61.0, 0.0), dm(18.0, 45.0), 6768593.345, 702745.127),
        (dm(63.0, 0.0), dm(12.0, 0.0), 6989134.048, 348083.148),
        (dm(63.0, 0.0), dm(19.0, 30.0), 6993565.630, 727798.671),
        (dm(65.0, 0.0), dm(13.0, 30.0), 7209293.753, 429270.201),
        (dm(65.0, 0.0), dm(21.0, 45.0), 7225449.115, 817833.405),
        (dm(67.0, 0.0), dm(16.0, 30.0), 7432168.174, 565398.458),
        (dm(67.0, 0.0), dm(24.0, 0.0), 7459745.672, 891298.142),
        (dm(69.0, 0.0), dm(21.0, 0.0), 7666089.698, 739639.195),
    ];
    let wkt = Crs::from_wkt(super::fixtures::ESRI_SWEREF99_TM).unwrap();
    let crss = [
        wkt,
        Crs::from_epsg(3006).unwrap(),
        Crs::from_epsg(25833).unwrap(),
        Crs::from_epsg(32633).unwrap(),
        Crs::from_wkt(super::fixtures::WKT2_UTM33N).unwrap(),
    ];
    let mut worst = (0.0f64, 0.0f64);
    for crs in &crss {
        for (lat, lon, n, e) in points {
            let (f, i) = check(crs, lon, lat, e, n, 1e-3);
            worst = (worst.0.max(f), worst.1.max(i));
        }
    }
    println!(
        "SWEREF 99 TM control points: worst {:.2e} m forward, {:.2e} m back",
        worst.0, worst.1
    );
}

/// PROJ's test suite, `test/gie/builtins.gie`: `+proj=utm +zone=32` (GRS 1980, i.e.
/// EPSG:25832) takes 12°E 56°N to (687071.43910944, 6210141.32674801) within 0.001 mm, and
/// `+proj=tmerc +ellps=GRS80` takes 2°E 1°N to (222650.796795778, 110642.229411927).
#[test]
fn proj_gie_transverse_mercator_points() {
    let utm32 = Crs::from_epsg(25832).unwrap();
    check(&utm32, 12.0, 56.0, 687071.43910944, 6210141.32674801, 1e-4);
    let tmerc = Crs::from_proj("+proj=tmerc +ellps=GRS80").unwrap();
    check(&tmerc, 2.0, 1.0, 222650.796795778, 110642.229411927, 1e-4);
}

/// The worked examples of EPSG Guidance Note 7 part 2 (Coordinate Conversions and
/// Transformations including Formulas), published to 1 cm or 0.01 US survey foot: method
/// 1024 Popular Visualisation Pseudo Mercator, 24°22'54.433"N 100°20'W → (−11169055.58,
/// 2800000.00) (unrounded (−11169055.576258, 2800000.003136), as PROJ and PyGeodesy's
/// tests give it); method 9802 Lambert Conic Conformal (2SP), NAD27 / Texas South Central,
/// 28°30'N 96°W → (2963503.91, 254759.80) US survey feet; method 9807 Transverse Mercator,
/// OSGB 1936 / British National Grid, 50°30'N 0°30'E → (577274.99, 69740.50) (from the
/// series formula; the exact one gives 577274.984, 69740.492, so 2 cm here). The Ordnance
/// Survey's own worked example ("A guide to coordinate systems in Great Britain", the
/// National Grid projection), 52°39'27.2531"N 1°43'4.5177"E → (651409.903, 313177.270), is
/// checked to 1 mm. The last three on their own datums (no `+towgs84`, no shift to WGS 84).
#[test]
fn epsg_guidance_note_7_2_examples() {
    let lat = 24.0 + 22.0 / 60.0 + 54.433 / 3600.0;
    let lon = -(100.0 + 20.0 / 60.0);
    let web = [
        Crs::from_epsg(3857).unwrap(),
        Crs::from_wkt(super::fixtures::ESRI_WEB_MERCATOR).unwrap(),
        Crs::from_wkt(super::fixtures::WKT2_PSEUDO_MERCATOR).unwrap(),
    ];
    for crs in &web {
        check(crs, lon, lat, -11169055.576258, 2800000.003136, 1e-3);
        check(crs, lon, lat, -11169055.58, 2800000.00, 0.006);
    }
    let texas = Crs::from_proj(
        "+proj=lcc +lat_1=28.383333333333333 +lat_2=30.283333333333333 \
         +lat_0=27.833333333333333 +lon_0=-99 +x_0=609601.2192024384 +y_0=0 +ellps=clrk66 \
         +to_meter=0.3048006096012192",
    )
    .unwrap();
    check(&texas, -96.0, 28.5, 2963503.91, 254759.80, 0.005 * 0.3048);
    let bng = Crs::from_proj(
        "+proj=tmerc +lat_0=49 +lon_0=-2 +k=0.9996012717 +x_0=400000 +y_0=-100000 +ellps=airy",
    )
    .unwrap();
    check(&bng, 0.5, 50.5, 577274.99, 69740.50, 0.02);
    let (lat, lon) = (
        52.0 + 39.0 / 60.0 + 27.2531 / 3600.0,
        1.0 + 43.0 / 60.0 + 4.5177 / 3600.0,
    );
    check(&bng, lon, lat, 651409.903, 313177.270, 1e-3);
}

/// The UTM zone numbers and hemispheres of the EPSG table put a zone's central meridian at
/// its false easting.
#[test]
fn epsg_utm_zones() {
    for (code, lon, lat) in [
        (32601, -177.0, 0.0),
        (32660, 177.0, 0.0),
        (32733, 15.0, 0.0),
        (25832, 9.0, 0.0),
        (26918, -75.0, 0.0),
    ] {
        let crs = Crs::from_epsg(code).unwrap();
        let y = if code > 32700 && code < 32800 {
            10_000_000.0
        } else {
            0.0
        };
        check(&crs, lon, lat, 500_000.0, y, 1e-6);
    }
    let mut count = 0;
    for &(first, last) in supported_epsg_codes() {
        for code in first..=last {
            let crs = Crs::from_epsg(code).unwrap_or_else(|e| panic!("{e}"));
            assert!(crs.description().starts_with(&format!("EPSG:{code} ")));
            count += 1;
        }
    }
    assert_eq!(count, 2 * 60 + 11 + 23 + 18);
}
