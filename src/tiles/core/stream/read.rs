//! Reading a tileset JSON (3D Tiles 1.0 and 1.1) into plain tile descriptions, with clear
//! errors that name the JSON pointer of the bad value. What Cesium reads anyway but the
//! specification forbids (a refine in the wrong case, a child whose geometric error exceeds
//! its parent's, an empty `children`) is kept as a recovered problem; what has no meaning (a
//! missing volume, a box of 4 numbers, a non-affine transform) refuses the file.

use glam::DMat4;
use serde_json::Value;

use crate::tiles::core::TilesError;

/// How a tile's children add to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refine {
    /// Children are drawn with the tile.
    Add,
    /// Children are drawn instead of the tile.
    Replace,
}

/// A bounding volume as written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VolumeJson {
    /// `box`: centre and three half axes.
    Box([f64; 12]),
    /// `region`: west, south, east, north (radians), min and max height.
    Region([f64; 6]),
    /// `sphere`: centre and radius.
    Sphere([f64; 4]),
}

/// One content of a tile.
#[derive(Debug, Clone, PartialEq)]
pub struct ContentJson {
    /// Its URI (relative to the tileset JSON; a template in implicit tiling).
    pub uri: String,
    /// `content.boundingVolume`.
    pub bounding_volume: Option<VolumeJson>,
}

/// Quadtree or octree.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Subdivision {
    /// Four children per tile.
    Quadtree,
    /// Eight children per tile.
    Octree,
}

impl Subdivision {
    /// Children per tile.
    pub fn branching(self) -> usize {
        match self {
            Subdivision::Quadtree => 4,
            Subdivision::Octree => 8,
        }
    }
}

/// `implicitTiling`.
#[derive(Debug, Clone, PartialEq)]
pub struct ImplicitJson {
    /// The scheme.
    pub subdivision: Subdivision,
    /// Levels per subtree file.
    pub subtree_levels: u32,
    /// Levels in all.
    pub available_levels: u32,
    /// The subtree URI template.
    pub subtrees_uri: String,
}

/// One tile as written.
#[derive(Debug, Clone, PartialEq)]
pub struct TileJson {
    /// Its JSON pointer, `/root/children/1`.
    pub pointer: String,
    /// `boundingVolume`.
    pub bounding_volume: VolumeJson,
    /// `geometricError`, metres.
    pub geometric_error: f64,
    /// `refine`, if written.
    pub refine: Option<Refine>,
    /// `transform` (column-major), if written.
    pub transform: Option<DMat4>,
    /// `content` or `contents`.
    pub contents: Vec<ContentJson>,
    /// `viewerRequestVolume`.
    pub viewer_request_volume: Option<VolumeJson>,
    /// `implicitTiling`.
    pub implicit: Option<ImplicitJson>,
    /// `children`.
    pub children: Vec<TileJson>,
}

/// A tileset JSON.
#[derive(Debug, Clone, PartialEq)]
pub struct TilesetJson {
    /// `asset.version`.
    pub version: String,
    /// The tileset's `geometricError`.
    pub geometric_error: f64,
    /// The root tile.
    pub root: TileJson,
    /// Spec violations read the way CesiumJS reads them.
    pub problems: Vec<String>,
}

fn bad(pointer: &str, what: impl std::fmt::Display) -> TilesError {
    match pointer {
        "" => TilesError::Json(what.to_string()),
        _ => TilesError::Json(format!("{pointer}: {what}")),
    }
}

/// Parses and checks a tileset JSON.
///
/// ```
/// use bevy_walkthrough::tiles::stream::read::parse_tileset;
/// let json = br#"{"asset":{"version":"1.1"},"geometricError":10,
///   "root":{"boundingVolume":{"sphere":[0,0,0,5]},"geometricError":1,"refine":"ADD","content":{"uri":"a.glb"}}}"#;
/// let t = parse_tileset(json).unwrap();
/// assert_eq!(t.root.contents[0].uri, "a.glb");
/// let err = parse_tileset(br#"{"asset":{"version":"1.1"},"geometricError":10,"root":{"boundingVolume":{},"geometricError":1}}"#).unwrap_err();
/// assert!(err.to_string().contains("/root/boundingVolume"));
/// ```
pub fn parse_tileset(bytes: &[u8]) -> Result<TilesetJson, TilesError> {
    if bytes.starts_with(&[0xEF, 0xBB, 0xBF]) {
        return Err(bad(
            "",
            "the file starts with a UTF-8 byte order mark, which JSON forbids",
        ));
    }
    let value: Value =
        serde_json::from_slice(bytes).map_err(|e| bad("", format!("not JSON: {e}")))?;
    let version = value
        .get("asset")
        .ok_or_else(|| bad("/asset", "missing"))?
        .get("version")
        .and_then(Value::as_str)
        .ok_or_else(|| bad("/asset/version", "missing or not a string"))?
        .to_string();
    if !matches!(version.as_str(), "0.0" | "1.0" | "1.1") {
        return Err(bad(
            "/asset/version",
            format!("{version:?}: only 1.0 and 1.1 are read"),
        ));
    }
    let geometric_error = error_at(&value, "")?;
    let root = value.get("root").ok_or_else(|| bad("/root", "missing"))?;
    let mut problems = Vec::new();
    let root = parse_tile(root, "/root".into(), geometric_error, &mut problems)?;
    if root.refine.is_none() && !root.children.is_empty() {
        problems
            .push("/root: has children but no refine (REPLACE assumed, as CesiumJS does)".into());
    }
    Ok(TilesetJson {
        version,
        geometric_error,
        root,
        problems,
    })
}

fn error_at(v: &Value, pointer: &str) -> Result<f64, TilesError> {
    let p = format!("{pointer}/geometricError");
    let e = v.get("geometricError").ok_or_else(|| bad(&p, "missing"))?;
    let e = e.as_f64().ok_or_else(|| bad(&p, "not a number"))?;
    if !e.is_finite() || e < 0.0 {
        return Err(bad(&p, format!("{e} is not a distance (must be ≥ 0)")));
    }
    Ok(e)
}

fn numbers<const N: usize>(v: &Value, pointer: &str) -> Result<[f64; N], TilesError> {
    let array = v.as_array().ok_or_else(|| bad(pointer, "not an array"))?;
    if array.len() != N {
        return Err(bad(
            pointer,
            format!("{} numbers, expected {N}", array.len()),
        ));
    }
    let mut out = [0.0; N];
    for (i, x) in array.iter().enumerate() {
        out[i] = x
            .as_f64()
            .filter(|x| x.is_finite())
            .ok_or_else(|| bad(&format!("{pointer}/{i}"), "not a finite number"))?;
    }
    Ok(out)
}

/// Reads a `boundingVolume` object.
pub fn parse_volume(v: &Value, pointer: &str) -> Result<VolumeJson, TilesError> {
    if !v.is_object() {
        return Err(bad(pointer, "not an object"));
    }
    if let Some(b) = v.get("box") {
        return Ok(VolumeJson::Box(numbers(b, &format!("{pointer}/box"))?));
    }
    if let Some(r) = v.get("region") {
        let r: [f64; 6] = numbers(r, &format!("{pointer}/region"))?;
        let ok = (-std::f64::consts::PI..=std::f64::consts::PI).contains(&r[0])
            && (-std::f64::consts::PI..=std::f64::consts::PI).contains(&r[2])
            && (-std::f64::consts::FRAC_PI_2..=std::f64::consts::FRAC_PI_2).contains(&r[1])
            && r[1] <= r[3]
            && r[3] <= std::f64::consts::FRAC_PI_2
            && r[4] <= r[5];
        if !ok {
            return Err(bad(
                &format!("{pointer}/region"),
                format!("{r:?} is not a region"),
            ));
        }
        return Ok(VolumeJson::Region(r));
    }
    if let Some(s) = v.get("sphere") {
        let s: [f64; 4] = numbers(s, &format!("{pointer}/sphere"))?;
        if s[3] < 0.0 {
            return Err(bad(&format!("{pointer}/sphere"), "negative radius"));
        }
        return Ok(VolumeJson::Sphere(s));
    }
    Err(bad(pointer, "has none of box, region or sphere"))
}

fn parse_content(v: &Value, pointer: &str) -> Result<ContentJson, TilesError> {
    if !v.is_object() {
        return Err(bad(pointer, "not an object"));
    }
    let uri = v
        .get("uri")
        .or_else(|| v.get("url"))
        .and_then(Value::as_str)
        .ok_or_else(|| bad(&format!("{pointer}/uri"), "missing or not a string"))?;
    if uri.is_empty() {
        return Err(bad(
            &format!("{pointer}/uri"),
            "empty (a tile without content omits it)",
        ));
    }
    let bounding_volume = v
        .get("boundingVolume")
        .map(|b| parse_volume(b, &format!("{pointer}/boundingVolume")))
        .transpose()?;
    Ok(ContentJson {
        uri: uri.to_string(),
        bounding_volume,
    })
}

fn parse_transform(v: &Value, pointer: &str) -> Result<DMat4, TilesError> {
    let m: [f64; 16] = numbers(v, pointer)?;
    if m[3] != 0.0 || m[7] != 0.0 || m[11] != 0.0 || m[15] != 1.0 {
        return Err(bad(
            pointer,
            "not affine: its bottom row must be 0, 0, 0, 1",
        ));
    }
    Ok(DMat4::from_cols_array(&m))
}

fn parse_refine(
    v: &Value,
    pointer: &str,
    problems: &mut Vec<String>,
) -> Result<Refine, TilesError> {
    let s = v.as_str().ok_or_else(|| bad(pointer, "not a string"))?;
    let refine = match s.to_ascii_uppercase().as_str() {
        "ADD" => Refine::Add,
        "REPLACE" => Refine::Replace,
        _ => return Err(bad(pointer, format!("{s:?} is neither ADD nor REPLACE"))),
    };
    if s != "ADD" && s != "REPLACE" {
        problems.push(format!(
            "{pointer}: {s:?} must be upper case (read as {refine:?})"
        ));
    }
    Ok(refine)
}

/// Reads an `implicitTiling` object.
pub fn parse_implicit(v: &Value, pointer: &str) -> Result<ImplicitJson, TilesError> {
    let subdivision = match v.get("subdivisionScheme").and_then(Value::as_str) {
        Some("QUADTREE") => Subdivision::Quadtree,
        Some("OCTREE") => Subdivision::Octree,
        other => {
            return Err(bad(
                &format!("{pointer}/subdivisionScheme"),
                format!("{other:?}"),
            ));
        }
    };
    let level = |key: &str| {
        v.get(key)
            .and_then(Value::as_u64)
            .filter(|n| (1..=31).contains(n))
            .map(|n| n as u32)
            .ok_or_else(|| bad(&format!("{pointer}/{key}"), "missing or not in 1..=31"))
    };
    let subtrees_uri = v
        .get("subtrees")
        .and_then(|s| s.get("uri"))
        .and_then(Value::as_str)
        .ok_or_else(|| bad(&format!("{pointer}/subtrees/uri"), "missing"))?;
    let (subtree_levels, available_levels) = (level("subtreeLevels")?, level("availableLevels")?);
    let most = match subdivision {
        Subdivision::Quadtree => 15,
        Subdivision::Octree => 10,
    };
    if subtree_levels > most {
        return Err(bad(
            &format!("{pointer}/subtreeLevels"),
            format!("{subtree_levels} levels per subtree is more than {most} ({subdivision:?})"),
        ));
    }
    Ok(ImplicitJson {
        subdivision,
        subtree_levels,
        available_levels,
        subtrees_uri: subtrees_uri.to_string(),
    })
}

fn parse_tile(
    v: &Value,
    pointer: String,
    parent_error: f64,
    problems: &mut Vec<String>,
) -> Result<TileJson, TilesError> {
    if !v.is_object() {
        return Err(bad(&pointer, "not an object"));
    }
    let at = |key: &str| format!("{pointer}/{key}");
    let volume = v
        .get("boundingVolume")
        .ok_or_else(|| bad(&at("boundingVolume"), "missing"))?;
    let bounding_volume = parse_volume(volume, &at("boundingVolume"))?;
    let geometric_error = error_at(v, &pointer)?;
    if geometric_error > parent_error {
        problems.push(format!(
            "{pointer}: geometricError {geometric_error} exceeds its parent's {parent_error}"
        ));
    }
    let refine = v
        .get("refine")
        .map(|r| parse_refine(r, &at("refine"), problems))
        .transpose()?;
    let transform = v
        .get("transform")
        .map(|t| parse_transform(t, &at("transform")))
        .transpose()?;
    let extensions = v.get("extensions");
    let mut contents = Vec::new();
    if let Some(c) = v.get("content") {
        contents.push(parse_content(c, &at("content"))?);
    }
    let multiple = v.get("contents").map(|c| (c, at("contents"))).or_else(|| {
        let c = extensions?
            .get("3DTILES_multiple_contents")?
            .get("contents")?;
        Some((c, at("extensions/3DTILES_multiple_contents/contents")))
    });
    if let Some((list, p)) = multiple {
        let list = list.as_array().ok_or_else(|| bad(&p, "not an array"))?;
        for (i, c) in list.iter().enumerate() {
            contents.push(parse_content(c, &format!("{p}/{i}"))?);
        }
    }
    let viewer_request_volume = v
        .get("viewerRequestVolume")
        .map(|b| parse_volume(b, &at("viewerRequestVolume")))
        .transpose()?;
    let implicit = v
        .get("implicitTiling")
        .map(|i| (i, at("implicitTiling")))
        .or_else(|| {
            Some((
                extensions?.get("3DTILES_implicit_tiling")?,
                at("extensions/3DTILES_implicit_tiling"),
            ))
        })
        .map(|(i, p)| parse_implicit(i, &p))
        .transpose()?;
    let mut children = Vec::new();
    if let Some(list) = v.get("children") {
        if implicit.is_some() {
            return Err(bad(
                &at("children"),
                "a tile with implicitTiling may not have children",
            ));
        }
        let list = list
            .as_array()
            .ok_or_else(|| bad(&at("children"), "not an array"))?;
        if list.is_empty() {
            problems.push(format!(
                "{}: an empty array (omit it instead)",
                at("children")
            ));
        }
        for (i, c) in list.iter().enumerate() {
            children.push(parse_tile(
                c,
                format!("{pointer}/children/{i}"),
                geometric_error,
                problems,
            )?);
        }
    }
    Ok(TileJson {
        pointer,
        bounding_volume,
        geometric_error,
        refine,
        transform,
        contents,
        viewer_request_volume,
        implicit,
        children,
    })
}
