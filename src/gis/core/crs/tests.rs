//! WKT reading, round trips, the ENU frame and bad input.

use glam::{DVec3, Vec3};

use super::fixtures::*;
use super::*;

/// WGS 84: semi-major axis and first eccentricity squared.
const A: f64 = 6_378_137.0;
const E2: f64 = (1.0 / 298.257_223_563) * (2.0 - 1.0 / 298.257_223_563);

/// The standard closed-form geodetic → ECEF formula (independent of `proj4rs`).
fn ecef(lon: f64, lat: f64, h: f64) -> DVec3 {
    let (sl, cl) = lon.to_radians().sin_cos();
    let (sp, cp) = lat.to_radians().sin_cos();
    let n = A / (1.0 - E2 * sp * sp).sqrt();
    DVec3::new(
        (n + h) * cp * cl,
        (n + h) * cp * sl,
        (n * (1.0 - E2) + h) * sp,
    )
}

fn wkt(text: &str) -> Crs {
    Crs::from_wkt(text).unwrap_or_else(|e| panic!("{e}"))
}

/// The ECEF distance between file point `pa` of `a` and `pb` of `b`.
fn apart(a: &Crs, pa: DVec3, b: &Crs, pb: DVec3) -> f64 {
    let (mut qa, mut qb) = ([pa], [pb]);
    a.file_to_ecef_in_place(&mut qa).unwrap();
    b.file_to_ecef_in_place(&mut qb).unwrap();
    (qa[0] - qb[0]).length()
}

/// Each WKT flavour places a point where the same CRS given another way does.
#[test]
fn wkt_flavours_agree_with_epsg_and_proj() {
    let cases: [(&str, &str, Crs, DVec3); 16] = [
        ("ESRI WGS 84", ESRI_WGS84, Crs::from_epsg(4326).unwrap(), DVec3::new(-74.0, 40.7, 5.0)),
        ("WKT2 WGS 84", WKT2_WGS84, Crs::from_epsg(4326).unwrap(), DVec3::new(11.9, 57.7, 0.0)),
        ("ESRI SWEREF99 TM", ESRI_SWEREF99_TM, Crs::from_epsg(3006).unwrap(), DVec3::new(318213.0, 6399243.0, 3.0)),
        ("OGC UTM 33N", OGC_UTM33N, Crs::from_epsg(32633).unwrap(), DVec3::new(420000.0, 6500000.0, 0.0)),
        ("WKT2 UTM 33N", WKT2_UTM33N, Crs::from_epsg(32633).unwrap(), DVec3::new(620000.0, 5500000.0, 0.0)),
        ("ESRI Web Mercator", ESRI_WEB_MERCATOR, Crs::from_epsg(3857).unwrap(), DVec3::new(-8238000.0, 4970000.0, 0.0)),
        ("ESRI Web Mercator sphere", ESRI_WEB_MERCATOR_SPHERE, Crs::from_epsg(3857).unwrap(), DVec3::new(1325000.0, 7900000.0, 0.0)),
        ("GDAL Web Mercator", OGC_WEB_MERCATOR_EXTENSION, Crs::from_epsg(3857).unwrap(), DVec3::new(-8238000.0, 4970000.0, 0.0)),
        ("WKT2 Pseudo-Mercator", WKT2_PSEUDO_MERCATOR, Crs::from_epsg(3857).unwrap(), DVec3::new(-8238000.0, 4970000.0, 0.0)),
        ("OGC BNG", OGC_BNG, Crs::from_epsg(27700).unwrap(), DVec3::new(530000.0, 180000.0, 0.0)),
        ("ESRI BNG", ESRI_BNG, Crs::from_epsg(27700).unwrap(), DVec3::new(530000.0, 180000.0, 0.0)),
        ("ESRI NY ftUS", ESRI_NY_LONG_ISLAND_FT, Crs::from_epsg(2263).unwrap(), DVec3::new(983000.0, 199000.0, 30.0)),
        ("WKT2 NY ftUS", WKT2_NY_LONG_ISLAND_FT, Crs::from_epsg(2263).unwrap(), DVec3::new(983000.0, 199000.0, 30.0)),
        ("OGC LAEA Europe", OGC_LAEA_EUROPE, Crs::from_epsg(3035).unwrap(), DVec3::new(4321000.0, 3210000.0, 0.0)),
        ("ESRI Albers", ESRI_ALBERS, Crs::from_proj("+proj=aea +lat_0=37.5 +lon_0=-96 +lat_1=29.5 +lat_2=45.5 +datum=NAD83").unwrap(), DVec3::new(1_500_000.0, 300_000.0, 0.0)),
        ("OGC RD New", OGC_RD_NEW, Crs::from_proj("+proj=sterea +lat_0=52.15616055555555 +lon_0=5.38763888888889 +k=0.9999079 +x_0=155000 +y_0=463000 +ellps=bessel +towgs84=565.2369,50.0087,465.658,-0.406857,0.350733,-1.87035,4.0812").unwrap(), DVec3::new(121000.0, 487000.0, 0.0)),
    ];
    for (what, text, reference, p) in cases {
        let crs = wkt(text);
        let d = apart(&crs, p, &reference, p);
        assert!(
            d < 1e-3,
            "{what}: {d} m from {} ({})",
            reference.description(),
            crs.proj_string()
        );
    }
}

/// Grads, the Paris meridian and an LCC 1SP scale factor (which `proj4rs` reads only as
/// `k`) all arrive.
#[test]
fn grads_prime_meridian_and_lcc_1sp_scale() {
    let lambert = wkt(OGC_LAMBERT_II);
    let same = Crs::from_proj(
        "+proj=lcc +lat_1=46.8 +lat_0=46.8 +lon_0=0 +k_0=0.99987742 +x_0=600000 +y_0=2200000 \
         +a=6378249.2 +rf=293.4660212936269 +towgs84=-168,-60,320,0,0,0,0 +pm=2.33722917",
    )
    .unwrap();
    let p = DVec3::new(650_000.0, 2_150_000.0, 0.0);
    assert!(
        apart(&lambert, p, &same, p) < 1e-3,
        "{}",
        lambert.proj_string()
    );
    let unscaled = Crs::from_proj(&same.proj_string().replace("+k=0.99987742", "+k=1")).unwrap();
    assert!(
        apart(&lambert, p, &unscaled, p) > 1.0,
        "the scale factor must count"
    );
    // The false origin is on the Paris meridian at 52 grad = 46.8°, about 100 m off on WGS 84.
    let g = lambert
        .file_to_geodetic(DVec3::new(600_000.0, 2_200_000.0, 0.0))
        .unwrap();
    assert!(
        (g.lon - 2.33722917).abs() < 0.002 && (g.lat - 46.8).abs() < 0.002,
        "{g:?}"
    );

    let ntf = wkt(OGC_NTF_PARIS);
    assert_eq!(ntf.description(), "EPSG:4807 NTF (Paris) geographic (grad)");
    let deg = Crs::from_proj(
        "+proj=longlat +a=6378249.2 +rf=293.4660212936269 +towgs84=-168,-60,320 +pm=paris",
    )
    .unwrap();
    let d = apart(
        &ntf,
        DVec3::new(1.0, 52.0, 0.0),
        &deg,
        DVec3::new(0.9, 46.8, 0.0),
    );
    assert!(d < 0.01, "{d}");
}

/// A compound CRS's vertical unit is z's; a bound CRS's transformation is the datum shift.
#[test]
fn compound_and_bound_crs() {
    let compound = wkt(COMPOUND_NY_FT);
    assert!((compound.z_unit() - 1200.0 / 3937.0).abs() < 1e-12);
    assert!((wkt(ESRI_NY_LONG_ISLAND_FT).z_unit() - 1200.0 / 3937.0).abs() < 1e-12);
    assert_eq!(wkt(ESRI_SWEREF99_TM).z_unit(), 1.0);
    assert_eq!(wkt(ESRI_WGS84).z_unit(), 1.0);

    let bound = wkt(WKT2_BOUND_PULKOVO);
    let same = Crs::from_proj(
        "+proj=tmerc +lat_0=0 +lon_0=39 +k=1 +x_0=7500000 +y_0=0 +ellps=krass \
         +towgs84=23.92,-141.27,-80.9,0,-0.35,-0.82,-0.12",
    )
    .unwrap();
    let p = DVec3::new(7_410_000.0, 6_180_000.0, 0.0);
    assert!(apart(&bound, p, &same, p) < 1e-3, "{}", bound.proj_string());
    // Without the bound transformation Pulkovo 1942 has no known shift: refused.
    let inner = WKT2_BOUND_PULKOVO
        .split_once("SOURCECRS[")
        .and_then(|(_, rest)| rest.split_once("],TARGETCRS"))
        .map(|(crs, _)| crs)
        .unwrap();
    let err = Crs::from_wkt(inner).unwrap_err().to_string();
    assert!(
        err.contains("Pulkovo 1942") && err.contains("TOWGS84"),
        "{err}"
    );
}

#[test]
fn descriptions() {
    let cases = [
        (ESRI_WGS84, "WGS 84 geographic (degree)"),
        (WKT2_WGS84, "EPSG:4326 WGS 84 geographic (degree)"),
        (
            ESRI_SWEREF99_TM,
            "EPSG:3006 SWEREF99 TM (Transverse Mercator, metre)",
        ),
        (
            ESRI_NY_LONG_ISLAND_FT,
            "NAD 1983 StatePlane New York Long Island FIPS 3104 Feet \
             (Lambert conformal conic (2SP), US survey foot)",
        ),
        (
            ESRI_WEB_MERCATOR,
            "WGS 1984 Web Mercator Auxiliary Sphere (Popular Visualisation Pseudo Mercator, metre)",
        ),
        (
            OGC_LAMBERT_II,
            "EPSG:27572 NTF (Paris) / Lambert zone II (Lambert conformal conic (1SP), metre)",
        ),
    ];
    for (text, want) in cases {
        assert_eq!(describe_wkt(text).unwrap(), want);
    }
    assert_eq!(
        Crs::from_epsg(32756).unwrap().description(),
        "EPSG:32756 WGS 84 / UTM zone 56S (Transverse Mercator, UTM zone 56S, metre)"
    );
}

/// Every supported projection: vertices 20 km from the origin go ENU → file → ENU and
/// file → ENU → file within 1 mm; in fact within a micrometre (measured: 1e-8 m), since the
/// reverse pass is corrected against the forward one.
#[test]
fn round_trips_20_km_within_a_millimetre() {
    let cases: Vec<(Crs, Geodetic)> = vec![
        (wkt(ESRI_WGS84), Geodetic::new(-74.0, 40.71, 0.0)),
        (wkt(OGC_NTF_PARIS), Geodetic::new(2.35, 48.85, 0.0)),
        (wkt(ESRI_SWEREF99_TM), Geodetic::new(11.97, 57.71, 0.0)),
        (wkt(OGC_UTM33N), Geodetic::new(16.37, 48.21, 0.0)),
        (
            Crs::from_epsg(32756).unwrap(),
            Geodetic::new(151.2, -33.87, 0.0),
        ),
        (wkt(ESRI_WEB_MERCATOR), Geodetic::new(-74.0, 40.71, 0.0)),
        (
            wkt(ESRI_WEB_MERCATOR_SPHERE),
            Geodetic::new(139.7, 35.68, 0.0),
        ),
        (wkt(OGC_BNG), Geodetic::new(-0.13, 51.5, 0.0)),
        (
            wkt(ESRI_NY_LONG_ISLAND_FT),
            Geodetic::new(-73.95, 40.75, 0.0),
        ),
        (
            wkt(WKT2_NY_LONG_ISLAND_FT),
            Geodetic::new(-73.95, 40.75, 0.0),
        ),
        (wkt(OGC_LAMBERT_II), Geodetic::new(4.85, 45.76, 0.0)),
        (
            Crs::from_epsg(2154).unwrap(),
            Geodetic::new(-1.55, 47.22, 0.0),
        ),
        (
            Crs::from_epsg(3395).unwrap(),
            Geodetic::new(103.8, 1.35, 0.0),
        ),
        (wkt(ESRI_ALBERS), Geodetic::new(-87.63, 41.88, 0.0)),
        (wkt(OGC_LAEA_EUROPE), Geodetic::new(12.5, 41.9, 0.0)),
        (wkt(OGC_RD_NEW), Geodetic::new(4.9, 52.37, 0.0)),
        (wkt(WKT2_BOUND_PULKOVO), Geodetic::new(37.62, 55.75, 0.0)),
    ];
    let offsets = [
        DVec3::new(20_000.0, 0.0, 50.0),
        DVec3::new(0.0, -20_000.0, 10.0),
        DVec3::new(-14_142.1, 14_142.1, 0.0),
        DVec3::new(14_142.1, 14_142.1, -30.0),
    ];
    let mut worst = 0.0f64;
    for (crs, origin) in &cases {
        let frame = LocalFrame::new(*origin).unwrap();
        for enu in offsets {
            let file = frame.enu_to_file(crs, enu).unwrap();
            let again = frame.file_to_enu(crs, file).unwrap();
            let e1 = (again - enu).length();
            let file2 = frame.enu_to_file(crs, again).unwrap();
            let e2 = file_distance(crs, file, file2, origin.lat);
            worst = worst.max(e1).max(e2);
            assert!(
                e1 < 1e-6 && e2 < 1e-6,
                "{}: {enu} → {file} → {again}",
                crs.description()
            );
        }
    }
    println!(
        "worst 20 km round trip over {} CRSs: {worst:.3e} m",
        cases.len()
    );
}

/// The distance in metres between two file coordinates of `crs` near latitude `lat`.
fn file_distance(crs: &Crs, a: DVec3, b: DVec3, lat: f64) -> f64 {
    let d = b - a;
    let dz = d.z * crs.z_unit();
    match crs.linear_unit() {
        Some(unit) => (d.truncate() * unit).extend(dz).length(),
        None => {
            let m = 6_371_000.0 * 1f64.to_radians();
            DVec3::new(d.x * m * lat.to_radians().cos(), d.y * m, dz).length()
        }
    }
}

/// ENU → ECEF against the closed-form geodetic → ECEF formula: the origin, points along the
/// ellipsoid normal and arbitrary ENU points through closed-form axes; axes orthonormal,
/// up the ellipsoid normal; the two matrices inverse.
#[test]
fn enu_frame_against_closed_form_geodesy() {
    for (lon, lat, h) in [
        (0.0, 0.0, 0.0),
        (11.97, 57.71, 12.0),
        (-74.0, 40.71, -30.0),
        (151.2, -33.87, 500.0),
        (-179.9, 89.5, 0.0),
    ] {
        let frame = LocalFrame::new(Geodetic::new(lon, lat, h)).unwrap();
        assert!((frame.origin_ecef() - ecef(lon, lat, h)).length() < 1e-3);
        let m = frame.enu_to_ecef();
        for up in [100.0, -2000.0] {
            let p = m.transform_point3(DVec3::new(0.0, 0.0, up));
            assert!(
                (p - ecef(lon, lat, h + up)).length() < 1e-3,
                "{lon} {lat} {up}"
            );
        }
        let [e, n, u] = frame.axes();
        for (a, b) in [(e, n), (n, u), (u, e)] {
            assert!(a.dot(b).abs() < 1e-12);
        }
        for v in [e, n, u] {
            assert!((v.length() - 1.0).abs() < 1e-12);
        }
        assert!((e.cross(n) - u).length() < 1e-12, "right-handed");
        // Up is the normal of x²/a² + y²/a² + z²/b² = 1 at the origin (h = 0 there).
        let o = ecef(lon, lat, 0.0);
        let b2 = A * A * (1.0 - E2);
        let normal = DVec3::new(o.x / (A * A), o.y / (A * A), o.z / b2).normalize();
        assert!((normal - u).length() < 1e-12);
        // An arbitrary ENU point through closed-form axes.
        let (sl, cl) = lon.to_radians().sin_cos();
        let (sp, cp) = lat.to_radians().sin_cos();
        let (ce, cn, cu) = (
            DVec3::new(-sl, cl, 0.0),
            DVec3::new(-sp * cl, -sp * sl, cp),
            DVec3::new(cp * cl, cp * sl, sp),
        );
        let enu = DVec3::new(20_000.0, -7_000.0, 35.0);
        let want = ecef(lon, lat, h) + ce * enu.x + cn * enu.y + cu * enu.z;
        assert!((m.transform_point3(enu) - want).length() < 1e-3);
        let back = frame.ecef_to_enu().transform_point3(want);
        assert!((back - enu).length() < 1e-6);
        assert!((frame.ecef_to_enu() * m).abs_diff_eq(glam::DMat4::IDENTITY, 1e-12));
        let g = Geodetic::from_ecef(frame.ecef_from_enu(DVec3::new(0.0, 0.0, 7.0))).unwrap();
        assert!(
            (g.lat - lat).abs() < 1e-10 && (g.height - h - 7.0).abs() < 1e-6,
            "{g:?}"
        );
    }
}

/// The y-up convention, and the one step to `f32`: per axis within 1 mm at 20 km.
#[test]
fn y_up_axes_and_f32_at_20_km() {
    assert_eq!(enu_to_y_up(DVec3::X), Vec3::X);
    assert_eq!(enu_to_y_up(DVec3::Y), Vec3::NEG_Z);
    assert_eq!(enu_to_y_up(DVec3::Z), Vec3::Y);
    assert_eq!(Y_UP_FROM_ENU.determinant(), 1.0);
    let crs = wkt(ESRI_SWEREF99_TM);
    let frame = LocalFrame::from_bbox(&crs, [318051.0, 6399103.0, 318375.0, 6399383.0]).unwrap();
    for enu in [
        DVec3::new(20_000.123_4, 0.5, 3.25),
        DVec3::new(-3.3, -19_999.876, 41.7),
    ] {
        let file = frame.enu_to_file(&crs, enu).unwrap();
        let back = y_up_to_enu(enu_to_y_up(frame.file_to_enu(&crs, file).unwrap()));
        let file2 = frame.enu_to_file(&crs, back).unwrap();
        let d = (file2 - file).abs();
        assert!(d.max_element() < 1e-3, "{d}");
    }
}

#[test]
fn frame_from_bbox_is_the_centre() {
    let crs = wkt(ESRI_WGS84);
    let frame = LocalFrame::from_bbox(&crs, [-74.01, 40.70, -73.99, 40.72]).unwrap();
    let o = frame.origin();
    assert!((o.lon + 74.0).abs() < 1e-9 && (o.lat - 40.71).abs() < 1e-9 && o.height == 0.0);
    let centre = frame
        .file_to_enu(&crs, DVec3::new(-74.0, 40.71, 0.0))
        .unwrap();
    assert!(centre.length() < 1e-6);
    for bad in [[1.0, 0.0, 0.0, 1.0], [f64::NAN, 0.0, 1.0, 1.0]] {
        assert!(matches!(
            LocalFrame::from_bbox(&crs, bad),
            Err(CrsError::InvalidFrame(_))
        ));
    }
    assert!(LocalFrame::new(Geodetic::new(0.0, 91.0, 0.0)).is_err());
    assert!(LocalFrame::from_bbox(&crs, [0.0, 95.0, 1.0, 96.0]).is_err());
}

/// Unsupported or unreadable systems are errors naming them.
#[test]
fn unknown_systems_are_named_errors() {
    let hotine = ESRI_BNG.replace(
        "Transverse_Mercator",
        "Hotine_Oblique_Mercator_Azimuth_Center",
    );
    let polar = OGC_UTM33N.replace("Transverse_Mercator", "Polar_Stereographic");
    let pulkovo = ESRI_BNG
        .replace("D_OSGB_1936", "D_Pulkovo_1942")
        .replace("6377563.396,299.3249646", "6378245.0,298.3");
    let cases = [
        (hotine.as_str(), "Hotine_Oblique_Mercator_Azimuth_Center"),
        (polar.as_str(), "Polar_Stereographic"),
        (pulkovo.as_str(), "D_Pulkovo_1942"),
        (
            r#"LOCAL_CS["Site grid",LOCAL_DATUM["x",0],UNIT["m",1]]"#,
            "LOCAL_CS \"Site grid\"",
        ),
        (
            r#"GEOCCS["WGS 84 geocentric",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563]]]"#,
            "GEOCCS",
        ),
        ("<html>not a prj</html>", "<html>"),
        ("", "empty"),
        (
            r#"PROJCS["no method",GEOGCS["g",DATUM["d",SPHEROID["s",6378137,298.257223563]]]]"#,
            "no method",
        ),
        (
            r#"GEOGCS["bad",DATUM["d",SPHEROID["s",1e999,298.2]]]"#,
            "not finite",
        ),
    ];
    for (text, name) in cases {
        let err = Crs::from_wkt(text).unwrap_err().to_string();
        assert!(err.contains(name), "{err} should name {name}");
    }
    let deep = format!("{}1{}", "A[".repeat(10_000), "]".repeat(10_000));
    assert!(
        Crs::from_wkt(&deep)
            .unwrap_err()
            .to_string()
            .contains("deep")
    );
    assert!(Crs::from_proj("+proj=nonesuch").is_err());
    assert!(Crs::from_proj("+proj=longlat +pm=atlantis").is_err());
    assert_eq!(
        Crs::from_epsg(9999).unwrap_err(),
        CrsError::UnknownEpsg(9999)
    );
}

/// Truncations and byte flips of every fixture: an error or a CRS, never a panic.
#[test]
fn mangled_wkt_never_panics() {
    let all = [
        ESRI_WGS84,
        ESRI_SWEREF99_TM,
        WKT2_UTM33N,
        ESRI_NY_LONG_ISLAND_FT,
        WKT2_BOUND_PULKOVO,
        OGC_LAMBERT_II,
        COMPOUND_NY_FT,
    ];
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    for text in all {
        let bytes = text.as_bytes();
        for cut in (0..bytes.len()).step_by(7) {
            let _ = Crs::from_wkt(&String::from_utf8_lossy(&bytes[..cut]));
        }
        for _ in 0..300 {
            let mut b = bytes.to_vec();
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let i = (seed % b.len() as u64) as usize;
            b[i] = b"[]\",.-0e9AZ_ (\n"[(seed >> 32) as usize % 15];
            if let Ok(crs) = Crs::from_wkt(&String::from_utf8_lossy(&b)) {
                let _ = crs.file_to_geodetic(DVec3::new(1.0, 2.0, 3.0));
            }
        }
    }
}

#[test]
fn bad_points_are_errors() {
    let crs = wkt(ESRI_WGS84);
    let frame = LocalFrame::new(Geodetic::new(0.0, 0.0, 0.0)).unwrap();
    let mut pts = [DVec3::new(1.0, 1.0, 0.0), DVec3::new(f64::NAN, 0.0, 0.0)];
    match frame.file_to_enu_in_place(&crs, &mut pts) {
        Err(CrsError::Transform { index: 1, .. }) => {}
        other => panic!("{other:?}"),
    }
    assert!(crs.file_to_geodetic(DVec3::new(0.0, 95.0, 0.0)).is_err());
    assert!(wkt(ESRI_WGS84).with_z_unit(0.0).is_err());
    fn send_sync<T: Send + Sync>() {}
    send_sync::<Crs>();
    send_sync::<LocalFrame>();
}
