//! The pure kernel of `gis` (paper III.B, the geographic layer): building footprints read from
//! ESRI shapefiles, their coordinates in a local east-north-up frame, and the "white model"
//! pulled up from them by rule files. Plain Rust, glam and the format crates (`shapefile`,
//! `proj4rs`, `earcutr`), no Bevy (the architecture test checks).
//!
//! Shared types live here: a [`Polygon`] is one outer ring and its holes, in `f64` file
//! coordinates while read and in local metres once placed; a [`Footprint`] is one record with
//! its polygons and [`Attributes`].

pub mod city;
pub mod crs;
pub mod elevation;
pub mod extrude;
pub mod read;
pub mod rules;
pub mod synthetic;

use glam::DVec2;

/// One polygon: an outer ring and the holes in it. Rings are open (the closing point is not
/// repeated); the outer ring runs counter-clockwise and holes clockwise, seen with x east and
/// y north (the reader re-winds rings the file winds the other way, and counts them).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Polygon {
    /// The outer ring.
    pub outer: Vec<DVec2>,
    /// Holes, each inside `outer`.
    pub holes: Vec<Vec<DVec2>>,
}

/// One attribute value of a `.dbf` record.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// Character field, decoded by the `.cpg` code page.
    Text(String),
    /// Numeric, float or currency field.
    Number(f64),
    /// Logical field.
    Bool(bool),
    /// Date field as `YYYY-MM-DD`.
    Date(String),
    /// An empty or unreadable value.
    Null,
}

impl Value {
    /// The value as a number: numbers as they are, text that parses as one, else `None`.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Number(x) => Some(*x),
            Value::Text(s) => s.trim().parse().ok(),
            _ => None,
        }
    }

    /// The value as text (numbers formatted), `None` for [`Value::Null`].
    pub fn as_text(&self) -> Option<String> {
        match self {
            Value::Text(s) => Some(s.clone()),
            Value::Number(x) => Some(x.to_string()),
            Value::Bool(b) => Some(b.to_string()),
            Value::Date(d) => Some(d.clone()),
            Value::Null => None,
        }
    }
}

/// The attributes of one record, in field order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Attributes(pub Vec<(String, Value)>);

impl Attributes {
    /// The value of field `name` (case-insensitive, as `.dbf` field names are).
    ///
    /// ```
    /// use bevy_walkthrough::gis::{Attributes, Value};
    /// let a = Attributes(vec![("HEIGHT".into(), Value::Number(12.5))]);
    /// assert_eq!(a.get("height").and_then(Value::as_f64), Some(12.5));
    /// assert_eq!(a.get("roof"), None);
    /// ```
    pub fn get(&self, name: &str) -> Option<&Value> {
        self.0
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map(|(_, v)| v)
    }
}

/// One shapefile record: its polygons (empty for a null shape), the z range of a PolygonZ or
/// MultiPatch record, and its `.dbf` attributes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Footprint {
    /// Record number, 0-based, in file order.
    pub record: usize,
    /// The polygons of the record.
    pub polygons: Vec<Polygon>,
    /// Smallest and largest z of the record's points (PolygonZ, MultiPatch).
    pub z: Option<(f64, f64)>,
    /// The record's attributes.
    pub attributes: Attributes,
    /// The 3D triangles of a MultiPatch record's triangle strips and fans, in file
    /// coordinates with z (empty for every other shape type).
    pub triangles: Vec<[glam::DVec3; 3]>,
}
