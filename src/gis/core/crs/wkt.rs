//! `.prj` WKT → PROJ string. The text is read into a tree ([`super::tree`]), its ESRI and
//! WKT2 quirks are normalised to the OGC WKT1 form `proj4wkt` maps (ESRI projection and
//! parameter names, WKT2 per-parameter units, datum ensembles, bound and compound CRSs), the
//! datum's shift to WGS 84 is checked, and `proj4wkt` writes the PROJ string, which is then
//! corrected where `proj4wkt` and `proj4rs` disagree ([`super::proj`]).

use super::proj::ProjString;
use super::tree::{Node, parse_wkt};
use super::{CrsError, methods};

/// What a WKT text was understood as.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Understood {
    /// The PROJ string for `proj4rs`.
    pub proj: String,
    /// The CRS's name, tidied (`GCS_WGS_1984` → `WGS 84`).
    pub name: String,
    /// Its EPSG code, when the WKT gives one.
    pub epsg: Option<u32>,
    /// Metres per unit of z, from the vertical part of a compound CRS.
    pub z_to_metre: Option<f64>,
    /// Geographic CRSs: radians per file unit of longitude and latitude.
    pub angle_unit: f64,
    /// Geographic CRSs: the prime meridian, degrees east of Greenwich.
    pub prime_meridian: f64,
}

const PROJECTED: &[&str] = &["PROJCS", "PROJCRS", "PROJECTEDCRS"];
const GEOGRAPHIC: &[&str] = &[
    "GEOGCS",
    "GEOGCRS",
    "GEOGRAPHICCRS",
    "GEODCRS",
    "GEODETICCRS",
    "BASEGEOGCRS",
    "BASEGEODCRS",
];
const COMPOUND: &[&str] = &["COMPD_CS", "COMPOUNDCRS"];
const VERTICAL: &[&str] = &["VERT_CS", "VERTCRS", "VERTICALCRS"];
const DATUM: &[&str] = &["DATUM", "GEODETICDATUM", "TRF", "ENSEMBLE"];
const ELLIPSOID: &[&str] = &["SPHEROID", "ELLIPSOID"];
const LENGTH_UNIT: &[&str] = &["UNIT", "LENGTHUNIT"];
const ANGLE_UNIT: &[&str] = &["UNIT", "ANGLEUNIT"];
const ANY_UNIT: &[&str] = &["UNIT", "LENGTHUNIT", "ANGLEUNIT", "SCALEUNIT"];
const DEGREE: f64 = std::f64::consts::PI / 180.0;

/// Reads a `.prj` WKT text (OGC WKT1, ESRI WKT1 or WKT2).
pub(super) fn understand(text: &str) -> Result<Understood, CrsError> {
    let mut root = parse_wkt(text)?;
    let mut z_to_metre = None;
    let mut shift = None;
    for _ in 0..3 {
        if COMPOUND.contains(&root.key.as_str()) {
            z_to_metre = root
                .child(VERTICAL)
                .and_then(|v| crs_unit(v, LENGTH_UNIT))
                .map(|(_, f)| f)
                .filter(|f| *f > 0.0);
            root = take_horizontal(root)?;
        } else if root.key == "BOUNDCRS" {
            shift = Some(bound_shift(&root)?);
            root = root
                .take_child(&["SOURCECRS"])
                .and_then(|mut s| s.attrs.pop())
                .and_then(|a| match a {
                    super::tree::Attr::Node(n) => Some(n),
                    _ => None,
                })
                .ok_or_else(|| not_understood(&root, "a BOUNDCRS without SOURCECRS"))?;
        }
    }
    let name = tidy_name(&root.name().unwrap_or_default());
    let epsg = root.epsg();
    let key = root.key.clone();
    let mut out = if PROJECTED.contains(&key.as_str()) {
        projected(root, &name, epsg, shift)?
    } else if GEOGRAPHIC.contains(&key.as_str()) {
        geographic(root, &name, shift)?
    } else {
        return Err(CrsError::NotUnderstood(format!(
            "{key} \"{name}\" is not a geographic or projected coordinate system"
        )));
    };
    out.epsg = epsg;
    out.z_to_metre = z_to_metre;
    Ok(out)
}

fn not_understood(node: &Node, what: &str) -> CrsError {
    let name = node.name().unwrap_or_default();
    CrsError::NotUnderstood(format!("{} \"{name}\": {what}", node.key))
}

/// The horizontal part of a compound CRS.
fn take_horizontal(mut root: Node) -> Result<Node, CrsError> {
    let keys: Vec<&str> = PROJECTED.iter().chain(GEOGRAPHIC).copied().collect();
    root.take_child(&keys)
        .ok_or_else(|| not_understood(&root, "a compound CRS without a horizontal CRS"))
}

/// `ABRIDGEDTRANSFORMATION` of a WKT2 `BOUNDCRS` as `TOWGS84` values (position vector
/// convention: metres, arc-seconds, parts per million).
fn bound_shift(bound: &Node) -> Result<Vec<f64>, CrsError> {
    let t = bound
        .child(&["ABRIDGEDTRANSFORMATION"])
        .ok_or_else(|| not_understood(bound, "a BOUNDCRS without ABRIDGEDTRANSFORMATION"))?;
    let target = bound.child(&["TARGETCRS"]).and_then(|t| t.find(ELLIPSOID));
    let wgs84 = target.is_some_and(|e| match (e.number(1), e.number(2)) {
        (Some(a), Some(rf)) => super::datums::is_wgs84_like(a, rf),
        _ => false,
    });
    if !wgs84 {
        return Err(not_understood(
            bound,
            "a BOUNDCRS whose target is not WGS 84",
        ));
    }
    let method = t
        .child(&["METHOD"])
        .and_then(Node::name)
        .unwrap_or_default();
    let m = method.to_ascii_lowercase();
    let count = if m.contains("geocentric translation") {
        3
    } else if m.contains("position vector") || m.contains("coordinate frame") {
        7
    } else {
        return Err(not_understood(
            t,
            &format!("datum transformation method \"{method}\" is not supported"),
        ));
    };
    const NAMES: [&str; 7] = [
        "x-axis translation",
        "y-axis translation",
        "z-axis translation",
        "x-axis rotation",
        "y-axis rotation",
        "z-axis rotation",
        "scale difference",
    ];
    let mut v = [0.0; 7];
    for p in t.children(&["PARAMETER"]) {
        let name = p.name().unwrap_or_default().to_ascii_lowercase();
        let (Some(i), Some(x)) = (NAMES.iter().position(|n| *n == name), p.number(1)) else {
            continue;
        };
        let factor = unit_factor(p, ANY_UNIT);
        v[i] = match (i, factor) {
            (0..=2, f) => x * f.unwrap_or(1.0),
            (3..=5, f) => x * f.map_or(1.0, |f| f / (DEGREE / 3600.0)),
            (_, f) => x * f.map_or(1.0, |f| f * 1e6),
        };
    }
    if m.contains("coordinate frame") {
        v[3..6].iter_mut().for_each(|r| *r = -*r);
    }
    Ok(v[..count].to_vec())
}

/// A geographic CRS: `proj4wkt` writes `+proj=longlat` for the datum; the angular unit and
/// prime meridian are applied by [`super::Crs`] itself.
fn geographic(mut g: Node, name: &str, shift: Option<Vec<f64>>) -> Result<Understood, CrsError> {
    if g.child(&["CS"])
        .and_then(|cs| cs.attrs.first())
        .is_some_and(
            |a| matches!(a, super::tree::Attr::Label(l) if l.eq_ignore_ascii_case("cartesian")),
        )
    {
        return Err(not_understood(
            &g,
            "a geocentric (Cartesian) CRS, not geographic",
        ));
    }
    g.key = "GEOGCS".into();
    let angle_unit = angle_unit(&g)?;
    let prime_meridian = prime_meridian(&g);
    let datum = prepare_datum(&mut g, shift)?;
    g.remove_children(ANY_UNIT);
    let proj = to_proj(&g, name)?;
    Ok(Understood {
        proj: datum.apply(proj).to_string(),
        name: name.into(),
        epsg: None,
        z_to_metre: None,
        angle_unit,
        prime_meridian,
    })
}

/// A projected CRS, normalised to OGC WKT1 for `proj4wkt`.
fn projected(
    mut p: Node,
    name: &str,
    epsg: Option<u32>,
    shift: Option<Vec<f64>>,
) -> Result<Understood, CrsError> {
    let done = |proj: String| Understood {
        proj,
        name: name.into(),
        epsg: None,
        z_to_metre: None,
        angle_unit: DEGREE,
        prime_meridian: 0.0,
    };
    if let Some(code) = epsg.filter(|c| super::epsg::is_web_mercator(*c)) {
        return Ok(done(
            super::epsg::lookup(code)
                .map(|(_, p)| p)
                .unwrap_or_default(),
        ));
    }
    if let Some(proj4) = proj4_extension(&p) {
        return Ok(done(proj4?));
    }
    let linear = linear_unit(&p)?;
    p.remove_children(LENGTH_UNIT);
    p.push(Node::named("UNIT", &linear.0, linear.1));
    let base = p
        .child_mut(GEOGRAPHIC)
        .ok_or_else(|| CrsError::NotUnderstood(format!("{name}: no base geographic CRS")))?;
    base.key = "GEOGCS".into();
    let pm = prime_meridian(base);
    let datum = prepare_datum(base, shift)?;
    base.remove_children(&["ANGLEUNIT"]);
    let holder = match p.child_mut(&["CONVERSION"]) {
        Some(c) => c,
        None => &mut p,
    };
    wkt2_parameter_units(holder, linear.1)?;
    methods::normalise(holder, name)?;
    let proj = to_proj(&p, name)?;
    let mut proj = datum.apply(proj);
    proj.shift_longitude("lon_0", pm);
    Ok(done(proj.to_string()))
}

/// `proj4wkt`'s PROJ string for a normalised tree, tidied.
fn to_proj(node: &Node, name: &str) -> Result<ProjString, CrsError> {
    let text = proj4wkt::wkt_to_projstring(&node.to_wkt())
        .map_err(|e| CrsError::NotUnderstood(format!("{name}: {e}")))?;
    Ok(ProjString::parse(&text).tidied())
}

/// GDAL's `EXTENSION["PROJ4", "..."]`, which overrides the WKT (GDAL writes EPSG:3857 as
/// `Mercator_1SP` with this extension); its `+pm` folded into `+lon_0` as for
/// [`super::Crs::from_proj`].
fn proj4_extension(p: &Node) -> Option<Result<String, CrsError>> {
    let ext = p
        .children(&["EXTENSION"])
        .find(|e| e.name().is_some_and(|n| n.eq_ignore_ascii_case("PROJ4")))?;
    let super::tree::Attr::Quoted(text) = ext.attrs.get(1)? else {
        return None;
    };
    let mut proj = ProjString::parse(text).tidied();
    let bad = || CrsError::NotUnderstood(format!("EXTENSION[\"PROJ4\",\"{text}\"]: bad +pm"));
    Some(match proj.take_prime_meridian() {
        Ok(pm) if proj.shift_longitude("lon_0", pm) => Ok(proj.to_string()),
        _ => Err(bad()),
    })
}

/// The factor (SI units per unit) of the first unit child of `node` among `keys`.
fn unit_factor(node: &Node, keys: &[&str]) -> Option<f64> {
    node.child(keys).and_then(|u| u.number(1))
}

/// The unit named directly on a CRS, or else on its first axis (WKT2 often puts it there).
fn crs_unit(node: &Node, keys: &[&str]) -> Option<(String, f64)> {
    let axis_unit = || node.children(&["AXIS"]).find_map(|a| a.child(keys));
    let u = node.child(keys).or_else(axis_unit)?;
    Some((u.name().unwrap_or_default(), u.number(1)?))
}

fn linear_unit(p: &Node) -> Result<(String, f64), CrsError> {
    let (name, f) = crs_unit(p, LENGTH_UNIT).unwrap_or(("metre".into(), 1.0));
    if f > 0.0 {
        Ok((name, f))
    } else {
        Err(not_understood(
            p,
            &format!("linear unit \"{name}\" of {f} m"),
        ))
    }
}

fn angle_unit(g: &Node) -> Result<f64, CrsError> {
    let (name, f) = crs_unit(g, ANGLE_UNIT).unwrap_or(("degree".into(), DEGREE));
    if f > 0.0 && f < 10.0 {
        Ok(f)
    } else {
        Err(not_understood(
            g,
            &format!("angular unit \"{name}\" of {f} rad"),
        ))
    }
}

/// The prime meridian in degrees east of Greenwich (WKT1 writes degrees; WKT2 may give a
/// unit).
fn prime_meridian(g: &Node) -> f64 {
    let Some(pm) = g.child(&["PRIMEM"]) else {
        return 0.0;
    };
    let value = pm.number(1).unwrap_or(0.0);
    match unit_factor(pm, ANGLE_UNIT) {
        Some(f) => (value * f).to_degrees(),
        None => value,
    }
}

/// WKT2 parameters carry their own units, which `proj4wkt` does not read: converts angles
/// to degrees, lengths to the CRS's linear unit and scales to plain numbers, and drops the
/// unit nodes.
fn wkt2_parameter_units(holder: &mut Node, linear: f64) -> Result<(), CrsError> {
    for p in holder.children_mut(&["PARAMETER"]) {
        let Some(unit) = p.take_child(ANY_UNIT) else {
            continue;
        };
        let (Some(value), Some(f)) = (p.number(1), unit.number(1)) else {
            return Err(not_understood(
                p,
                "a parameter without a numeric value and unit",
            ));
        };
        let v = match unit.key.as_str() {
            "ANGLEUNIT" => (value * f).to_degrees(),
            "LENGTHUNIT" => value * f / linear,
            _ => value * f,
        };
        p.set_number(1, v);
    }
    Ok(())
}

/// How the datum reaches WGS 84.
enum DatumShift {
    /// `proj4wkt`'s `+towgs84` stands (given, looked up, or zero for WGS 84 / GRS 1980).
    Helmert,
    /// A sphere of WGS 84's major radius (ESRI's Web Mercator auxiliary sphere): its
    /// latitudes and longitudes are WGS 84's, no shift (`+nadgrids=@null`).
    None,
}

impl DatumShift {
    fn apply(&self, mut proj: ProjString) -> ProjString {
        if let DatumShift::None = self {
            proj.remove("towgs84");
            proj.set("nadgrids", "@null");
        }
        proj
    }
}

/// Normalises the datum of a geographic node for `proj4wkt` and decides its shift to WGS 84:
/// an explicit `TOWGS84` (or a bound CRS's), a well-known datum, a WGS 84 or GRS 1980
/// ellipsoid (shift zero); anything else is refused rather than placed hundreds of metres off.
fn prepare_datum(geog: &mut Node, shift: Option<Vec<f64>>) -> Result<DatumShift, CrsError> {
    let geog_name = geog.name().unwrap_or_default();
    let datum = geog.child_mut(DATUM).ok_or_else(|| {
        CrsError::NotUnderstood(format!("geographic CRS \"{geog_name}\" has no DATUM"))
    })?;
    datum.key = "DATUM".into();
    let dname = datum.name().unwrap_or_default();
    let ellipsoid = datum
        .child_mut(ELLIPSOID)
        .ok_or_else(|| CrsError::NotUnderstood(format!("datum \"{dname}\" has no ellipsoid")))?;
    ellipsoid.key = "SPHEROID".into();
    let (Some(mut a), Some(rf)) = (ellipsoid.number(1), ellipsoid.number(2)) else {
        return Err(CrsError::NotUnderstood(format!(
            "datum \"{dname}\": ellipsoid without semi-major axis and inverse flattening"
        )));
    };
    if let Some(f) = ellipsoid.take_child(LENGTH_UNIT).and_then(|u| u.number(1)) {
        a *= f;
        ellipsoid.set_number(1, a);
    }
    if !(a > 1.0 && rf >= 0.0) {
        return Err(CrsError::NotUnderstood(format!(
            "datum \"{dname}\": ellipsoid a = {a} m, 1/f = {rf}"
        )));
    }
    let explicit = datum.child(&["TOWGS84"]).is_some();
    let known = || super::datums::known_shift(&dname).map(<[f64]>::to_vec);
    if let Some(t) = shift.or_else(|| if explicit { None } else { known() }) {
        datum.remove_children(&["TOWGS84"]);
        let attrs = t
            .iter()
            .map(|x| super::tree::Attr::Number(super::tree::fmt_number(*x)));
        datum.push(Node {
            key: "TOWGS84".into(),
            attrs: attrs.collect(),
        });
        return Ok(DatumShift::Helmert);
    }
    if explicit || super::datums::is_wgs84_like(a, rf) {
        return Ok(DatumShift::Helmert);
    }
    if rf == 0.0 && a == 6_378_137.0 {
        return Ok(DatumShift::None);
    }
    Err(CrsError::NotUnderstood(format!(
        "datum \"{dname}\" (ellipsoid a = {a} m, 1/f = {rf}) has no TOWGS84 and its shift to \
         WGS 84 is not known; give the CRS as a PROJ string with +towgs84 (Crs::from_proj)"
    )))
}

/// A CRS name as people write it: underscores to spaces, ESRI's `GCS_` prefix dropped,
/// `WGS 1984` → `WGS 84`.
pub(super) fn tidy_name(raw: &str) -> String {
    let spaced = raw.replace('_', " ");
    let s = spaced.trim();
    let s = s.strip_prefix("GCS ").unwrap_or(s);
    let s = s.split_whitespace().collect::<Vec<_>>().join(" ");
    if s.eq_ignore_ascii_case("WGS 1984") {
        "WGS 84".into()
    } else {
        s
    }
}
