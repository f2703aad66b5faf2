//! The EPSG codes [`super::Crs::from_epsg`] knows, as PROJ strings (the definitions of PROJ
//! 4's `epsg` file, the same as epsg.io's "PROJ.4" export).

/// ETRS89 and the other GRS 1980 realisations aligned with WGS 84.
const GRS80: &str = "+ellps=GRS80 +towgs84=0,0,0,0,0,0,0";
/// OSGB 1936 → WGS 84, EPSG:1314.
const OSGB36: &str = "+ellps=airy +towgs84=446.448,-125.157,542.06,0.15,0.247,0.842,-20.489";

/// EPSG:3857 and the older codes used for it (3785, 900913 and ESRI's 102100 and 102113).
pub(super) fn is_web_mercator(code: u32) -> bool {
    matches!(code, 3857 | 3785 | 900913 | 102100 | 102113)
}

/// Every code [`lookup`] knows, as inclusive ranges.
pub(super) const CODES: [(u32, u32); 22] = [
    (4326, 4326),
    (4258, 4258),
    (4269, 4269),
    (4619, 4619),
    (4277, 4277),
    (3857, 3857),
    (3785, 3785),
    (900913, 900913),
    (102100, 102100),
    (102113, 102113),
    (3395, 3395),
    (32601, 32660),
    (32701, 32760),
    (25828, 25838),
    (26901, 26923),
    (3006, 3006),
    (27700, 27700),
    (2154, 2154),
    (2263, 2263),
    (28992, 28992),
    (3035, 3035),
    (5070, 5070),
];

/// The name and PROJ string of EPSG `code`.
pub(super) fn lookup(code: u32) -> Option<(String, String)> {
    let s = |name: &str, proj: String| Some((name.to_owned(), proj));
    match code {
        4326 => s("WGS 84", "+proj=longlat +datum=WGS84".into()),
        4258 => s("ETRS89", format!("+proj=longlat {GRS80}")),
        4269 => s("NAD83", "+proj=longlat +datum=NAD83".into()),
        4619 => s("SWEREF99", format!("+proj=longlat {GRS80}")),
        4277 => s("OSGB 1936", format!("+proj=longlat {OSGB36}")),
        c if is_web_mercator(c) => s(
            "WGS 84 / Pseudo-Mercator",
            "+proj=webmerc +lat_0=0 +lon_0=0 +x_0=0 +y_0=0 +datum=WGS84 +units=m".into(),
        ),
        3395 => s(
            "WGS 84 / World Mercator",
            "+proj=merc +lon_0=0 +k=1 +x_0=0 +y_0=0 +datum=WGS84 +units=m".into(),
        ),
        32601..=32660 | 32701..=32760 | 25828..=25838 | 26901..=26923 => utm(code),
        3006 => s(
            "SWEREF99 TM",
            format!("+proj=utm +zone=33 {GRS80} +units=m"),
        ),
        27700 => s(
            "OSGB 1936 / British National Grid",
            format!(
                "+proj=tmerc +lat_0=49 +lon_0=-2 +k=0.9996012717 +x_0=400000 +y_0=-100000 \
                 {OSGB36} +units=m"
            ),
        ),
        2154 => s(
            "RGF93 / Lambert-93",
            format!(
                "+proj=lcc +lat_0=46.5 +lon_0=3 +lat_1=49 +lat_2=44 +x_0=700000 +y_0=6600000 \
                 {GRS80} +units=m"
            ),
        ),
        2263 => s(
            "NAD83 / New York Long Island (ftUS)",
            "+proj=lcc +lat_1=41.03333333333333 +lat_2=40.66666666666666 \
             +lat_0=40.16666666666666 +lon_0=-74 +x_0=300000.0000000001 +y_0=0 +datum=NAD83 \
             +to_meter=0.3048006096012192"
                .into(),
        ),
        28992 => s(
            "Amersfoort / RD New",
            "+proj=sterea +lat_0=52.15616055555555 +lon_0=5.38763888888889 +k=0.9999079 \
             +x_0=155000 +y_0=463000 +ellps=bessel \
             +towgs84=565.417,50.3319,465.552,-0.398957,0.343988,-1.8774,4.0725 +units=m"
                .into(),
        ),
        3035 => s(
            "ETRS89-extended / LAEA Europe",
            format!("+proj=laea +lat_0=52 +lon_0=10 +x_0=4321000 +y_0=3210000 {GRS80} +units=m"),
        ),
        5070 => s(
            "NAD83 / Conus Albers",
            "+proj=aea +lat_0=23 +lon_0=-96 +lat_1=29.5 +lat_2=45.5 +x_0=0 +y_0=0 \
             +datum=NAD83 +units=m"
                .into(),
        ),
        _ => None,
    }
}

/// The UTM zones of WGS 84 (north and south), ETRS89 and NAD83.
fn utm(code: u32) -> Option<(String, String)> {
    let zone = code % 100;
    let (datum, crs, south) = match code {
        32601..=32660 => ("+datum=WGS84", "WGS 84", false),
        32701..=32760 => ("+datum=WGS84", "WGS 84", true),
        25828..=25838 => (GRS80, "ETRS89", false),
        26901..=26923 => ("+datum=NAD83", "NAD83", false),
        _ => return None,
    };
    let (hemi, flag) = if south { ("S", " +south") } else { ("N", "") };
    let name = format!("{crs} / UTM zone {zone}{hemi}");
    Some((
        name,
        format!("+proj=utm +zone={zone}{flag} {datum} +units=m"),
    ))
}
