//! Step 3, metadata: the features' attributes as an `EXT_structural_metadata` schema (one
//! class, one property per attribute field) and per-tile property tables. A field whose
//! values are all numbers (or empty) is `FLOAT64`, one of only booleans `BOOLEAN`, anything
//! else `STRING` (numbers written as text); empty values are the property's `noData`.

use serde_json::{Value as Json, json};

use super::scene::Feature;
use crate::gis::core::{Attributes, Value};

/// The `noData` of number properties: an empty `.dbf` number.
pub const NO_NUMBER: f64 = f64::MIN;

/// How a property is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PropertyType {
    /// `SCALAR` `FLOAT64`.
    Number,
    /// `BOOLEAN`.
    Boolean,
    /// `STRING`, UTF-8 with 32-bit offsets.
    Text,
}

/// One property of the class.
#[derive(Debug, Clone, PartialEq)]
pub struct Property {
    /// The property id (letters, digits and `_`, not starting with a digit; unique).
    pub id: String,
    /// The attribute field it comes from.
    pub field: String,
    /// How it is stored.
    pub kind: PropertyType,
}

/// The schema of every tile of one tileset.
#[derive(Debug, Clone, PartialEq)]
pub struct Schema {
    /// The class id.
    pub class: String,
    /// Its properties, in field order.
    pub properties: Vec<Property>,
}

/// One property's bytes in a property table.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Index into [`Schema::properties`].
    pub property: usize,
    /// The values: `f64` little-endian, a bit stream, or UTF-8 strings back to back.
    pub values: Vec<u8>,
    /// For strings, `u32` little-endian offsets (one more than the rows).
    pub offsets: Option<Vec<u8>>,
}

impl Schema {
    /// The schema of `features`: every field any feature has, typed by all its values.
    ///
    /// ```
    /// use bevy_walkthrough::gis::{Attributes, Value};
    /// use bevy_walkthrough::tiles::metadata::{PropertyType, Schema};
    /// use bevy_walkthrough::tiles::scene::Feature;
    /// let f = |v: Vec<(&str, Value)>| Feature {
    ///     attributes: Attributes(v.into_iter().map(|(k, v)| (k.to_string(), v)).collect()),
    ///     material: 0,
    /// };
    /// let features = [
    ///     f(vec![("HEIGHT", Value::Number(3.0)), ("2nd name", Value::Text("a".into()))]),
    ///     f(vec![("HEIGHT", Value::Null), ("2nd name", Value::Number(4.0))]),
    /// ];
    /// let schema = Schema::infer("building", &features);
    /// assert_eq!(schema.properties[0].kind, PropertyType::Number);
    /// assert_eq!((schema.properties[1].id.as_str(), schema.properties[1].kind), ("_2nd_name", PropertyType::Text));
    /// ```
    pub fn infer(class: &str, features: &[Feature]) -> Schema {
        let mut fields: Vec<(String, PropertyType)> = Vec::new();
        let mut nulls: Vec<bool> = Vec::new();
        for feature in features {
            for (name, value) in &feature.attributes.0 {
                let at = match fields
                    .iter()
                    .position(|(f, _)| f.eq_ignore_ascii_case(name))
                {
                    Some(at) => at,
                    None => {
                        fields.push((name.clone(), kind_of(value)));
                        nulls.push(false);
                        fields.len() - 1
                    }
                };
                let kind = &mut fields[at].1;
                *kind = widen(*kind, value);
                nulls[at] |= matches!(value, Value::Null);
            }
        }
        let mut ids: Vec<String> = Vec::new();
        let properties = fields
            .into_iter()
            .zip(nulls)
            .map(|((field, kind), null)| {
                let kind = match kind {
                    PropertyType::Boolean if null => PropertyType::Text,
                    k => k,
                };
                let id = unique_id(&field, &ids);
                ids.push(id.clone());
                Property { id, field, kind }
            })
            .collect();
        Schema {
            class: identifier(class),
            properties,
        }
    }

    /// The schema as `EXT_structural_metadata` JSON.
    pub fn to_json(&self) -> Json {
        let mut properties = serde_json::Map::new();
        for p in &self.properties {
            let value = match p.kind {
                PropertyType::Number => json!({
                    "name": p.field, "type": "SCALAR", "componentType": "FLOAT64", "noData": NO_NUMBER
                }),
                PropertyType::Boolean => json!({ "name": p.field, "type": "BOOLEAN" }),
                PropertyType::Text => json!({ "name": p.field, "type": "STRING", "noData": "" }),
            };
            properties.insert(p.id.clone(), value);
        }
        json!({
            "id": "bevy_walkthrough",
            "classes": { self.class.clone(): { "properties": properties } }
        })
    }

    /// The property table of `rows`, one column per property.
    pub fn columns(&self, rows: &[&Attributes]) -> Vec<Column> {
        self.properties
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let values = rows.iter().map(|r| r.get(&p.field).unwrap_or(&Value::Null));
                column(k, p.kind, values)
            })
            .collect()
    }
}

fn kind_of(value: &Value) -> PropertyType {
    match value {
        Value::Number(_) | Value::Null => PropertyType::Number,
        Value::Bool(_) => PropertyType::Boolean,
        _ => PropertyType::Text,
    }
}

/// The type that holds everything seen so far and `value`.
fn widen(kind: PropertyType, value: &Value) -> PropertyType {
    match (kind, value) {
        (_, Value::Null) => kind,
        (PropertyType::Number, Value::Number(_)) => kind,
        (PropertyType::Boolean, Value::Bool(_)) => kind,
        // Mixed values, or booleans after an empty first value (typed as a number).
        _ => PropertyType::Text,
    }
}

fn column<'a>(
    property: usize,
    kind: PropertyType,
    values: impl Iterator<Item = &'a Value>,
) -> Column {
    let mut bytes = Vec::new();
    match kind {
        PropertyType::Number => {
            for v in values {
                let x = match v {
                    Value::Null => NO_NUMBER,
                    v => v.as_f64().unwrap_or(NO_NUMBER),
                };
                bytes.extend_from_slice(&x.to_le_bytes());
            }
            Column {
                property,
                values: bytes,
                offsets: None,
            }
        }
        PropertyType::Boolean => {
            for (i, v) in values.enumerate() {
                if i % 8 == 0 {
                    bytes.push(0);
                }
                if matches!(v, Value::Bool(true)) {
                    *bytes.last_mut().expect("pushed above") |= 1 << (i % 8);
                }
            }
            Column {
                property,
                values: bytes,
                offsets: None,
            }
        }
        PropertyType::Text => {
            let mut offsets = 0u32.to_le_bytes().to_vec();
            for v in values {
                bytes.extend_from_slice(v.as_text().unwrap_or_default().as_bytes());
                offsets.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
            }
            Column {
                property,
                values: bytes,
                offsets: Some(offsets),
            }
        }
    }
}

/// `name` as a metadata identifier: other characters become `_`, a leading digit gets `_`.
fn identifier(name: &str) -> String {
    let mut id: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if id.is_empty() || id.starts_with(|c: char| c.is_ascii_digit()) {
        id.insert(0, '_');
    }
    id
}

fn unique_id(field: &str, taken: &[String]) -> String {
    let base = identifier(field);
    let mut id = base.clone();
    let mut n = 2;
    while taken.contains(&id) {
        id = format!("{base}_{n}");
        n += 1;
    }
    id
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feature(v: Vec<(&str, Value)>) -> Feature {
        Feature {
            attributes: Attributes(v.into_iter().map(|(k, v)| (k.to_string(), v)).collect()),
            material: 0,
        }
    }

    #[test]
    fn columns_encode_numbers_strings_and_bits() {
        let features = [
            feature(vec![
                ("h", Value::Number(2.5)),
                ("n", Value::Text("ab".into())),
                ("b", Value::Bool(true)),
            ]),
            feature(vec![
                ("h", Value::Null),
                ("n", Value::Text("ĉ".into())),
                ("b", Value::Bool(false)),
            ]),
        ];
        let schema = Schema::infer("x", &features);
        let rows: Vec<&Attributes> = features.iter().map(|f| &f.attributes).collect();
        let cols = schema.columns(&rows);
        assert_eq!(cols[0].values[..8], 2.5f64.to_le_bytes());
        assert_eq!(cols[0].values[8..], NO_NUMBER.to_le_bytes());
        assert_eq!(cols[1].values, "abĉ".as_bytes());
        let offsets: Vec<u32> = cols[1]
            .offsets
            .as_ref()
            .unwrap()
            .chunks(4)
            .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(offsets, [0, 2, 4]);
        assert_eq!(cols[2].values, [0b01]);
        assert_eq!(
            schema.to_json()["classes"]["x"]["properties"]["b"]["type"],
            "BOOLEAN"
        );
    }

    #[test]
    fn ids_are_identifiers_and_unique() {
        let features = [feature(vec![
            ("a b", Value::Null),
            ("a-b", Value::Null),
            ("", Value::Bool(true)),
        ])];
        let ids: Vec<String> = Schema::infer("9x", &features)
            .properties
            .into_iter()
            .map(|p| p.id)
            .collect();
        assert_eq!(ids, ["a_b", "a_b_2", "_"]);
        assert_eq!(Schema::infer("9x", &features).class, "_9x");
    }
}
