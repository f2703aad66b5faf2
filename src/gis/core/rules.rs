//! Rule files (paper III.B: the 3D scene is generated "using rule files"): a declarative RON
//! file that says which `.dbf` fields give a building's base, height or storeys and in what
//! unit (the data rarely says), which records to skip, and how each class of building looks
//! (colour, facade texture, roof). [`Rules::decide`] turns one footprint's attributes into a
//! [`Decision`]; the adapter loads rule files as assets (with hot reload) and pulls the
//! buildings up with `extrude`.
//!
//! ```
//! use bevy_walkthrough::gis::rules::{Decision, HeightSource, Rules};
//! use bevy_walkthrough::gis::{Attributes, Footprint, Value};
//! let rules = Rules::from_ron(r#"(
//!     height: Some((field: "height", unit: Foot)),
//!     skip: [Equals(field: "type", value: "ground")],
//! )"#).unwrap();
//! let tower = Footprint {
//!     attributes: Attributes(vec![("height".into(), Value::Number(100.0)), ("type".into(), Value::Text("building".into()))]),
//!     ..Default::default()
//! };
//! let Decision::Build(b) = rules.decide(&tower, None) else { panic!() };
//! assert!((b.top - 30.48).abs() < 1e-9 && b.height_source == HeightSource::Attribute);
//! ```

use serde::Deserialize;

use super::extrude::Roof;
use super::{Footprint, Value};

/// A length unit of an attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
pub enum Unit {
    /// Metres.
    #[default]
    Metre,
    /// Centimetres.
    Centimetre,
    /// International feet (0.3048 m).
    Foot,
    /// US survey feet (1200/3937 m).
    UsSurveyFoot,
    /// Storeys of [`Rules::storey_height`].
    Storey,
}

impl Unit {
    /// `value` in this unit, in metres.
    pub fn to_metres(self, value: f64, storey_height: f64) -> f64 {
        match self {
            Unit::Metre => value,
            Unit::Centimetre => value * 0.01,
            Unit::Foot => value * 0.3048,
            Unit::UsSurveyFoot => value * 1200.0 / 3937.0,
            Unit::Storey => value * storey_height,
        }
    }
}

/// A field and its unit.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldRule {
    /// The `.dbf` field (case-insensitive).
    pub field: String,
    /// Its unit.
    #[serde(default)]
    pub unit: Unit,
}

/// A test on one record's attributes.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub enum Condition {
    /// The field's text (or number, formatted) equals `value`.
    Equals {
        /// Field name.
        field: String,
        /// The value.
        value: String,
    },
    /// The field's text is one of `values`.
    OneOf {
        /// Field name.
        field: String,
        /// The values.
        values: Vec<String>,
    },
    /// The field is a number below `value`.
    Below {
        /// Field name.
        field: String,
        /// The bound.
        value: f64,
    },
    /// The field is a number at or above `value`.
    AtLeast {
        /// Field name.
        field: String,
        /// The bound.
        value: f64,
    },
    /// The record has no such field, or it is empty.
    Missing {
        /// Field name.
        field: String,
    },
}

impl Condition {
    /// Whether `footprint` passes the test.
    pub fn holds(&self, footprint: &Footprint) -> bool {
        let get = |f: &str| footprint.attributes.get(f).filter(|v| **v != Value::Null);
        let text = |f: &str| {
            get(f)
                .and_then(Value::as_text)
                .map(|s| s.trim().to_string())
        };
        let number = |f: &str| get(f).and_then(Value::as_f64);
        match self {
            Condition::Equals { field, value } => text(field).is_some_and(|t| t == *value),
            Condition::OneOf { field, values } => text(field).is_some_and(|t| values.contains(&t)),
            Condition::Below { field, value } => number(field).is_some_and(|x| x < *value),
            Condition::AtLeast { field, value } => number(field).is_some_and(|x| x >= *value),
            Condition::Missing { field } => get(field).is_none(),
        }
    }
}

/// The roof a class gets.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
pub enum RoofRule {
    /// A flat roof.
    #[default]
    Flat,
    /// Two sloped planes meeting at a ridge along the long side, at `pitch` degrees.
    Gable {
        /// Roof pitch in degrees.
        pitch: f64,
    },
    /// Four sloped planes, at `pitch` degrees.
    Hip {
        /// Roof pitch in degrees.
        pitch: f64,
    },
    /// The roof named by a field's value (`flat`, `gable`, `hip`, case-insensitive), at
    /// `pitch` degrees; other values are flat.
    ByField {
        /// Field name.
        field: String,
        /// Pitch of the sloped kinds.
        pitch: f64,
    },
}

/// How a class of building looks.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Style {
    /// Base colour, linear RGBA (white for the paper's "white model").
    pub color: [f32; 4],
    /// A facade texture (asset path), repeated once per storey.
    pub texture: Option<String>,
    /// The roof.
    pub roof: RoofRule,
}

impl Default for Style {
    fn default() -> Self {
        Self {
            color: [0.92, 0.92, 0.9, 1.0],
            texture: None,
            roof: RoofRule::Flat,
        }
    }
}

/// A named class: the records that pass every condition of `when`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Class {
    /// Name (shown in the panel).
    pub name: String,
    /// All must hold.
    #[serde(default)]
    pub when: Vec<Condition>,
    /// The look.
    #[serde(default)]
    pub style: Style,
}

/// A rule file. Every field has a default, so `()` is a valid rule file: white flat-roofed
/// buildings of [`Rules::default_height`].
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Rules {
    /// The field giving the height of the walls above the base.
    pub height: Option<FieldRule>,
    /// The field giving the base height (else the footprint's z, else the ground).
    pub base: Option<FieldRule>,
    /// The field giving the number of storeys (used when there is no height).
    pub storeys: Option<String>,
    /// Metres per storey (storeys, facade texture repeats).
    pub storey_height: f64,
    /// Height of a building without height or storeys.
    pub default_height: f64,
    /// Records matching any of these are not built.
    pub skip: Vec<Condition>,
    /// Classes, the first match wins.
    pub classes: Vec<Class>,
    /// The look of buildings no class matches.
    pub default_style: Style,
}

impl Default for Rules {
    fn default() -> Self {
        Self {
            height: None,
            base: None,
            storeys: None,
            storey_height: 3.0,
            default_height: 10.0,
            skip: Vec::new(),
            classes: Vec::new(),
            default_style: Style::default(),
        }
    }
}

/// Why a rule file was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RulesError {
    /// Not valid RON for a rule file.
    #[error("rule file: {0}")]
    Syntax(String),
    /// A number that must be positive and finite is not.
    #[error("rule file: {0} must be a positive number")]
    NotPositive(&'static str),
}

/// Where a building's height came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeightSource {
    /// The height field.
    Attribute,
    /// Storeys × storey height.
    Storeys,
    /// [`Rules::default_height`] (no usable height or storeys).
    Default,
}

/// What to build for one footprint.
#[derive(Debug, Clone, PartialEq)]
pub struct Building {
    /// Base height (metres, up).
    pub base: f64,
    /// Eave height (metres, up), above `base`.
    pub top: f64,
    /// Where the height came from.
    pub height_source: HeightSource,
    /// The matching class (index into [`Rules::classes`]), `None` for the default style.
    pub class: Option<usize>,
    /// The roof to build.
    pub roof: Roof,
}

/// The outcome of [`Rules::decide`].
#[derive(Debug, Clone, PartialEq)]
pub enum Decision {
    /// Build it.
    Build(Building),
    /// A skip rule matched (its index).
    Skip(usize),
}

impl Rules {
    /// Reads and checks a rule file.
    ///
    /// ```
    /// use bevy_walkthrough::gis::rules::{Rules, RulesError};
    /// assert_eq!(Rules::from_ron("()").unwrap(), Rules::default());
    /// assert!(matches!(Rules::from_ron("(storey_height: -3.0)"), Err(RulesError::NotPositive(_))));
    /// assert!(matches!(Rules::from_ron("(heigth: None)"), Err(RulesError::Syntax(_))));
    /// ```
    pub fn from_ron(text: &str) -> Result<Rules, RulesError> {
        let rules: Rules = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
            .from_str(text)
            .map_err(|e| RulesError::Syntax(e.to_string()))?;
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !positive(rules.storey_height) {
            return Err(RulesError::NotPositive("storey_height"));
        }
        if !positive(rules.default_height) {
            return Err(RulesError::NotPositive("default_height"));
        }
        Ok(rules)
    }

    /// The building for `footprint`, its base on `ground` (metres up, the sampled terrain)
    /// when neither a base field nor the footprint's own z gives one.
    pub fn decide(&self, footprint: &Footprint, ground: Option<f64>) -> Decision {
        if let Some(i) = self.skip.iter().position(|c| c.holds(footprint)) {
            return Decision::Skip(i);
        }
        let base = self
            .field_metres(self.base.as_ref(), footprint)
            .or(footprint.z.map(|z| z.0))
            .or(ground)
            .unwrap_or(0.0);
        let (height, height_source) = self.height(footprint);
        let class = self
            .classes
            .iter()
            .position(|c| c.when.iter().all(|w| w.holds(footprint)));
        let style = class.map_or(&self.default_style, |i| &self.classes[i].style);
        Decision::Build(Building {
            base,
            top: base + height,
            height_source,
            class,
            roof: resolve_roof(&style.roof, footprint),
        })
    }

    /// The height above the base and where it came from: the height field if positive, else
    /// storeys if positive, else the default.
    fn height(&self, footprint: &Footprint) -> (f64, HeightSource) {
        let positive = |x: &f64| x.is_finite() && *x > 0.0;
        if let Some(h) = self
            .field_metres(self.height.as_ref(), footprint)
            .filter(positive)
        {
            return (h, HeightSource::Attribute);
        }
        let storeys = self.storeys.as_deref().and_then(|f| {
            let n = footprint.attributes.get(f)?.as_f64()?;
            Some(n * self.storey_height).filter(positive)
        });
        match storeys {
            Some(h) => (h, HeightSource::Storeys),
            None => (self.default_height, HeightSource::Default),
        }
    }

    fn field_metres(&self, rule: Option<&FieldRule>, footprint: &Footprint) -> Option<f64> {
        let rule = rule?;
        let value = footprint.attributes.get(&rule.field)?.as_f64()?;
        Some(rule.unit.to_metres(value, self.storey_height)).filter(|x| x.is_finite())
    }
}

/// The roof `rule` gives `footprint`.
fn resolve_roof(rule: &RoofRule, footprint: &Footprint) -> Roof {
    match rule {
        RoofRule::Flat => Roof::Flat,
        RoofRule::Gable { pitch } => Roof::Gable { pitch: *pitch },
        RoofRule::Hip { pitch } => Roof::Hip { pitch: *pitch },
        RoofRule::ByField { field, pitch } => {
            let kind = footprint.attributes.get(field).and_then(Value::as_text);
            match kind.map(|s| s.trim().to_ascii_lowercase()).as_deref() {
                Some("gable") => Roof::Gable { pitch: *pitch },
                Some("hip") => Roof::Hip { pitch: *pitch },
                _ => Roof::Flat,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gis::core::Attributes;

    fn footprint(fields: &[(&str, Value)]) -> Footprint {
        Footprint {
            attributes: Attributes(
                fields
                    .iter()
                    .map(|(n, v)| (n.to_string(), v.clone()))
                    .collect(),
            ),
            ..Default::default()
        }
    }

    const CITY: &str = r#"(
        height: Some((field: "HOJD", unit: Metre)),
        base: None,
        storeys: Some("floors"),
        storey_height: 3.2,
        default_height: 7.0,
        skip: [Equals(field: "type", value: "ground"), Below(field: "HOJD", value: 0.0)],
        classes: [
            (name: "houses", when: [OneOf(field: "use", values: ["villa", "house"])],
             style: (color: (0.9, 0.8, 0.7, 1.0), roof: ByField(field: "roof", pitch: 35.0))),
            (name: "offices", when: [Equals(field: "use", value: "office")],
             style: (texture: Some("textures/facade.png"))),
        ],
    )"#;

    #[test]
    fn heights_come_from_the_field_then_storeys_then_the_default() {
        let rules = Rules::from_ron(CITY).unwrap();
        let build = |f: &[(&str, Value)]| match rules.decide(&footprint(f), Some(2.0)) {
            Decision::Build(b) => b,
            Decision::Skip(i) => panic!("skipped by rule {i}"),
        };
        let b = build(&[("hojd", Value::Number(12.0))]);
        assert_eq!(
            (b.base, b.top, b.height_source),
            (2.0, 14.0, HeightSource::Attribute)
        );
        let b = build(&[
            ("HOJD", Value::Number(0.0)),
            ("floors", Value::Text("4".into())),
        ]);
        assert!((b.top - 2.0 - 12.8).abs() < 1e-12);
        assert_eq!(b.height_source, HeightSource::Storeys);
        let b = build(&[("HOJD", Value::Null)]);
        assert_eq!((b.top, b.height_source), (9.0, HeightSource::Default));
    }

    #[test]
    fn skips_classes_and_roofs_follow_the_rules() {
        let rules = Rules::from_ron(CITY).unwrap();
        let ground = footprint(&[("type", Value::Text("ground".into()))]);
        assert_eq!(rules.decide(&ground, None), Decision::Skip(0));
        let sunk = footprint(&[("HOJD", Value::Number(-1.0))]);
        assert_eq!(rules.decide(&sunk, None), Decision::Skip(1));
        let house = footprint(&[
            ("use", Value::Text("villa".into())),
            ("roof", Value::Text(" Gable ".into())),
        ]);
        let Decision::Build(b) = rules.decide(&house, None) else {
            panic!()
        };
        assert_eq!((b.class, b.roof), (Some(0), Roof::Gable { pitch: 35.0 }));
        let office = footprint(&[("use", Value::Text("office".into()))]);
        let Decision::Build(b) = rules.decide(&office, None) else {
            panic!()
        };
        assert_eq!((b.class, b.roof), (Some(1), Roof::Flat));
        let other = footprint(&[]);
        let Decision::Build(b) = rules.decide(&other, None) else {
            panic!()
        };
        assert_eq!(b.class, None);
    }

    #[test]
    fn a_footprints_own_z_is_its_base_unless_a_field_says_otherwise() {
        let mut f = footprint(&[("base", Value::Number(30.0))]);
        f.z = Some((5.0, 9.0));
        let plain = Rules::default();
        let Decision::Build(b) = plain.decide(&f, Some(1.0)) else {
            panic!()
        };
        assert_eq!((b.base, b.top), (5.0, 15.0));
        let with_base = Rules {
            base: Some(FieldRule {
                field: "base".into(),
                unit: Unit::Foot,
            }),
            ..Rules::default()
        };
        let Decision::Build(b) = with_base.decide(&f, Some(1.0)) else {
            panic!()
        };
        assert!((b.base - 9.144).abs() < 1e-12);
    }

    #[test]
    fn units_convert_to_metres() {
        assert_eq!(Unit::Centimetre.to_metres(250.0, 3.0), 2.5);
        assert!((Unit::UsSurveyFoot.to_metres(3937.0, 3.0) - 1200.0).abs() < 1e-9);
        assert_eq!(Unit::Storey.to_metres(4.0, 2.5), 10.0);
    }
}
