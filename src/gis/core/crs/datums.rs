//! Datums a `.prj` names without a `TOWGS84`: which are WGS 84 for placing a city (WGS 84,
//! GRS 1980 based realisations such as ETRS89, SWEREF99 and NAD83, within a metre or two),
//! and well-known older datums with their published mean shifts to WGS 84. Any other datum
//! without `TOWGS84` is refused, since ignoring its shift would put the city hundreds of
//! metres off.

/// Mean Helmert shifts to WGS 84 (`+towgs84`: metres, arc-seconds, parts per million,
/// position vector convention), keyed by the datum name simplified as in [`simplify`]
/// (ESRI's `D_` prefix dropped). Sources: the EPSG transformations named, as PROJ 4's
/// `epsg` file and `pj_datums` table carry them.
const KNOWN: &[(&str, &[f64])] = &[
    // EPSG:1314 OSGB 1936 to WGS 84 (Petroleum).
    (
        "osgb1936",
        &[446.448, -125.157, 542.06, 0.15, 0.247, 0.842, -20.489],
    ),
    // EPSG:1777 DHDN to WGS 84 (PROJ 4 `potsdam`).
    (
        "deutscheshauptdreiecksnetz",
        &[598.1, 73.7, 418.2, 0.202, 0.045, -2.455, 6.7],
    ),
    // Amersfoort to WGS 84 as in PROJ 4's EPSG:28992.
    (
        "amersfoort",
        &[
            565.417, 50.3319, 465.552, -0.398957, 0.343988, -1.8774, 4.0725,
        ],
    ),
    // EPSG:1133 ED50 to WGS 84 (1), the mean for western Europe.
    ("europeandatum1950", &[-87.0, -98.0, -121.0]),
    ("european1950", &[-87.0, -98.0, -121.0]),
    // EPSG:1193 NTF to WGS 84 (1).
    ("nouvelletriangulationfrancaise", &[-168.0, -60.0, 320.0]),
    (
        "nouvelletriangulationfrancaiseparis",
        &[-168.0, -60.0, 320.0],
    ),
    ("ntf", &[-168.0, -60.0, 320.0]),
    // RT90 to WGS 84 as in proj4js's and proj4rs's EPSG:3021 test.
    ("rt90", &[414.1, 41.3, 603.1, -0.855, 2.141, -7.023, 0.0]),
    ("rt1990", &[414.1, 41.3, 603.1, -0.855, 2.141, -7.023, 0.0]),
    (
        "riketskoordinatsystem1990",
        &[414.1, 41.3, 603.1, -0.855, 2.141, -7.023, 0.0],
    ),
    // PROJ 4 `pj_datums`: ch1903, nzgd49, rnb72, GGRS87 (GRS 1980, yet 200 m off WGS 84).
    ("ch1903", &[674.374, 15.056, 405.346]),
    (
        "newzealandgeodeticdatum1949",
        &[59.47, -5.04, 187.44, 0.47, -0.1, 1.024, -4.5993],
    ),
    (
        "newzealand1949",
        &[59.47, -5.04, 187.44, 0.47, -0.1, 1.024, -4.5993],
    ),
    (
        "reseaunationalbelge1972",
        &[
            106.869, -52.2978, 103.724, -0.33657, 0.456955, -1.84218, 1.0,
        ],
    ),
    (
        "belge1972",
        &[
            106.869, -52.2978, 103.724, -0.33657, 0.456955, -1.84218, 1.0,
        ],
    ),
    (
        "greekgeodeticreferencesystem1987",
        &[-199.87, 74.79, 246.62],
    ),
    ("ggrs1987", &[-199.87, 74.79, 246.62]),
];

/// Lower case, letters and digits only, ESRI's `D_` prefix dropped.
fn simplify(name: &str) -> String {
    let name = name.trim();
    let name = name
        .strip_prefix("D_")
        .or_else(|| name.strip_prefix("d_"))
        .unwrap_or(name);
    name.chars()
        .filter(char::is_ascii_alphanumeric)
        .map(|c| c.to_ascii_lowercase())
        .collect()
}

/// The shift to WGS 84 of a well-known datum without `TOWGS84`.
pub(super) fn known_shift(datum: &str) -> Option<&'static [f64]> {
    let key = simplify(datum);
    KNOWN.iter().find(|(k, _)| *k == key).map(|(_, t)| *t)
}

/// WGS 84's or GRS 1980's ellipsoid: a datum on it is taken as WGS 84 (ETRS89, SWEREF99,
/// NAD83, GDA94 and the like are within a metre or two) unless [`known_shift`] says otherwise.
pub(super) fn is_wgs84_like(a: f64, rf: f64) -> bool {
    a == 6_378_137.0 && ((rf - 298.257_223_563).abs() < 1e-6 || (rf - 298.257_222_101).abs() < 1e-6)
}
