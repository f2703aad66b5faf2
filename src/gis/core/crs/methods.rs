//! The projection methods a `.prj` may name, and ESRI's names for them. Only the methods in
//! [`SUPPORTED`] pass: `proj4wkt` maps a few more, some wrongly (its polar stereographic takes
//! the latitude of true scale for the projection centre), and a CRS placed wrongly is worse
//! than one refused.

use super::CrsError;
use super::tree::Node;

/// One supported method: its OGC WKT1 name, WKT2 name and EPSG method code.
pub(super) struct Method {
    /// OGC WKT1 name, as `proj4wkt` maps it.
    pub wkt1: &'static str,
    /// WKT2 / EPSG name.
    pub wkt2: &'static str,
    /// EPSG method code.
    pub epsg: u32,
}

const fn m(wkt1: &'static str, wkt2: &'static str, epsg: u32) -> Method {
    Method { wkt1, wkt2, epsg }
}

/// The projection methods read from WKT.
pub(super) const SUPPORTED: [Method; 9] = [
    m("Transverse_Mercator", "Transverse Mercator", 9807),
    m(
        "Lambert_Conformal_Conic_1SP",
        "Lambert Conic Conformal (1SP)",
        9801,
    ),
    m(
        "Lambert_Conformal_Conic_2SP",
        "Lambert Conic Conformal (2SP)",
        9802,
    ),
    m("Mercator_1SP", "Mercator (variant A)", 9804),
    m("Mercator_2SP", "Mercator (variant B)", 9805),
    m(
        "Popular_Visualisation_Pseudo_Mercator",
        "Popular Visualisation Pseudo Mercator",
        1024,
    ),
    m("Albers_Conic_Equal_Area", "Albers Equal Area", 9822),
    m(
        "Lambert_Azimuthal_Equal_Area",
        "Lambert Azimuthal Equal Area",
        9820,
    ),
    m("Oblique_Stereographic", "Oblique Stereographic", 9809),
];

/// ESRI names (simplified, see [`simplify`]) that are one of [`SUPPORTED`] as they are.
const ESRI_SAME: [(&str, &str); 4] = [
    ("gausskruger", "Transverse_Mercator"),
    ("gausskrueger", "Transverse_Mercator"),
    ("transversemercatorcomplex", "Transverse_Mercator"),
    ("doublestereographic", "Oblique_Stereographic"),
];

/// Lower case, letters and digits only: `Lambert Conic Conformal (2SP)` →
/// `lambertconicconformal2sp`.
fn simplify(s: &str) -> String {
    s.chars()
        .filter(char::is_ascii_alphanumeric)
        .map(|c| c.to_ascii_lowercase())
        .collect()
}

/// Checks the projection method of `holder` (a WKT1 `PROJCS` or a WKT2 `CONVERSION`) and
/// rewrites ESRI's names (of the method and its parameters) to the OGC WKT1 ones.
pub(super) fn normalise(holder: &mut Node, crs: &str) -> Result<(), CrsError> {
    let method = holder
        .child(&["PROJECTION", "METHOD"])
        .ok_or_else(|| CrsError::NotUnderstood(format!("{crs}: no projection method")))?;
    let raw = method.name().unwrap_or_default();
    if let Some(code) = method.epsg() {
        // proj4wkt maps by the EPSG code first.
        return match SUPPORTED.iter().any(|m| m.epsg == code) {
            true => Ok(()),
            false => Err(unsupported(crs, &format!("{raw} (EPSG method {code})"))),
        };
    }
    let key = simplify(&raw);
    let wkt1 = match esri(holder, &key, crs, &raw)? {
        Some(name) => name,
        None => SUPPORTED
            .iter()
            .find(|m| simplify(m.wkt1) == key || simplify(m.wkt2) == key)
            .map(|m| m.wkt1)
            .ok_or_else(|| unsupported(crs, &raw))?,
    };
    if wkt1 == "Mercator_1SP" && param(holder, "standard_parallel_1").is_some_and(|x| x != 0.0) {
        return Err(unsupported(crs, "Mercator_1SP with a standard parallel"));
    }
    if let Some(method) = holder.child_mut(&["PROJECTION", "METHOD"]) {
        method.set_name(wkt1);
    }
    Ok(())
}

fn unsupported(crs: &str, method: &str) -> CrsError {
    let names: Vec<&str> = SUPPORTED.iter().map(|m| m.wkt1).collect();
    CrsError::NotUnderstood(format!(
        "{crs}: projection \"{method}\" is not supported (supported: {}, and ESRI's \
         Mercator_Auxiliary_Sphere, Lambert_Conformal_Conic, Mercator, Albers, Gauss_Kruger, \
         Double_Stereographic)",
        names.join(", ")
    ))
}

/// ESRI method names: the OGC name to use, after renaming parameters where ESRI's differ.
fn esri(
    holder: &mut Node,
    key: &str,
    crs: &str,
    raw: &str,
) -> Result<Option<&'static str>, CrsError> {
    if let Some((_, name)) = ESRI_SAME.iter().find(|(k, _)| *k == key) {
        return Ok(Some(name));
    }
    let bad = |what: &str| Err(unsupported(crs, &format!("{raw} with {what}")));
    Ok(Some(match key {
        "albers" | "lambertazimuthalequalarea" => {
            rename_param(holder, "central_meridian", "longitude_of_center");
            rename_param(holder, "latitude_of_origin", "latitude_of_center");
            if key == "albers" {
                "Albers_Conic_Equal_Area"
            } else {
                "Lambert_Azimuthal_Equal_Area"
            }
        }
        "mercatorauxiliarysphere" => {
            // Type 0: the sphere of WGS 84's semi-major axis, i.e. EPSG:3857.
            if param(holder, "auxiliary_sphere_type").is_some_and(|t| t != 0.0) {
                return bad("an auxiliary sphere type other than 0");
            }
            if param(holder, "standard_parallel_1").is_some_and(|x| x != 0.0) {
                return bad("a standard parallel other than 0");
            }
            remove_param(holder, "auxiliary_sphere_type");
            remove_param(holder, "standard_parallel_1");
            "Popular_Visualisation_Pseudo_Mercator"
        }
        "mercator" if param(holder, "standard_parallel_1").is_some() => "Mercator_2SP",
        "mercator" => "Mercator_1SP",
        "lambertconformalconic" => return lambert_conformal_conic(holder, crs, raw).map(Some),
        _ => return Ok(None),
    }))
}

/// ESRI's `Lambert_Conformal_Conic` is the 2SP method when it has a second standard
/// parallel, else the 1SP method (its `Standard_Parallel_1` is the latitude of origin).
fn lambert_conformal_conic(
    holder: &mut Node,
    crs: &str,
    raw: &str,
) -> Result<&'static str, CrsError> {
    let k = param(holder, "scale_factor").unwrap_or(1.0);
    if param(holder, "standard_parallel_2").is_some() {
        if (k - 1.0).abs() > 1e-12 {
            return Err(unsupported(
                crs,
                &format!("{raw} with two parallels and scale {k}"),
            ));
        }
        return Ok("Lambert_Conformal_Conic_2SP");
    }
    let sp1 = param(holder, "standard_parallel_1");
    match (param(holder, "latitude_of_origin"), sp1) {
        (None, Some(_)) => rename_param(holder, "standard_parallel_1", "latitude_of_origin"),
        (Some(lat0), Some(sp1)) if (lat0 - sp1).abs() > 1e-12 => {
            return Err(unsupported(
                crs,
                &format!("{raw} with one parallel {sp1} apart from its origin {lat0}"),
            ));
        }
        _ => remove_param(holder, "standard_parallel_1"),
    }
    Ok("Lambert_Conformal_Conic_1SP")
}

fn params_named<'a>(holder: &'a mut Node, name: &'a str) -> impl Iterator<Item = &'a mut Node> {
    holder
        .children_mut(&["PARAMETER"])
        .filter(move |p| p.name().is_some_and(|n| n.eq_ignore_ascii_case(name)))
}

/// The value of the parameter `name` (case-insensitive).
fn param(holder: &Node, name: &str) -> Option<f64> {
    holder
        .children(&["PARAMETER"])
        .find(|p| p.name().is_some_and(|n| n.eq_ignore_ascii_case(name)))
        .and_then(|p| p.number(1))
}

fn rename_param(holder: &mut Node, from: &str, to: &str) {
    params_named(holder, from).for_each(|p| p.set_name(to));
}

fn remove_param(holder: &mut Node, name: &str) {
    holder.attrs.retain(|a| {
        !matches!(a, super::tree::Attr::Node(p)
            if p.key == "PARAMETER" && p.name().is_some_and(|n| n.eq_ignore_ascii_case(name)))
    });
}
