//! The components of a loaded city: [`CityRoot`] on the scene root, [`BuildingInfo`] (the
//! record's typed attributes and what the rules decided) on every building, and the
//! [`SelectedBuilding`] a click picks (the panel shows its attributes).

use bevy::picking::events::{Click, Pointer};
use bevy::picking::pointer::PointerButton;
use bevy::prelude::*;

use super::Value;
use super::city::PlacedBuilding;
use super::rules::HeightSource;

/// Marks the root of a spawned city.
#[derive(Component, Reflect, Debug, Default, Clone, Copy, PartialEq, Eq)]
#[reflect(Component, Default, Debug, Clone, PartialEq)]
pub struct CityRoot;

/// One attribute value of a building, as the `.dbf` typed it.
#[derive(Reflect, Debug, Clone, PartialEq)]
#[reflect(Debug, Clone, PartialEq)]
pub enum AttributeValue {
    /// Text.
    Text(String),
    /// A number.
    Number(f64),
    /// A logical value.
    Bool(bool),
    /// A date, `YYYY-MM-DD`.
    Date(String),
    /// Empty.
    Null,
}

impl From<&Value> for AttributeValue {
    fn from(v: &Value) -> Self {
        match v {
            Value::Text(s) => AttributeValue::Text(s.clone()),
            Value::Number(x) => AttributeValue::Number(*x),
            Value::Bool(b) => AttributeValue::Bool(*b),
            Value::Date(d) => AttributeValue::Date(d.clone()),
            Value::Null => AttributeValue::Null,
        }
    }
}

impl std::fmt::Display for AttributeValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AttributeValue::Text(s) | AttributeValue::Date(s) => f.write_str(s),
            AttributeValue::Number(x) => write!(f, "{x}"),
            AttributeValue::Bool(b) => write!(f, "{b}"),
            AttributeValue::Null => f.write_str("—"),
        }
    }
}

/// A building of a city: its shapefile record, attributes and what the rules made of it.
#[derive(Component, Reflect, Debug, Clone, PartialEq)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct BuildingInfo {
    /// Record number in the shapefile (0-based).
    pub record: usize,
    /// The record's attributes, in field order.
    pub attributes: Vec<(String, AttributeValue)>,
    /// The rule class, `"default"` when none matched.
    pub class: String,
    /// Base and eave heights (metres, up).
    pub heights: Vec2,
    /// Where the height came from: `"attribute"`, `"storeys"` or `"default"`.
    pub height_source: String,
}

impl BuildingInfo {
    /// The info of a built building.
    pub fn new(b: &PlacedBuilding, class: String) -> Self {
        Self {
            record: b.record,
            attributes: b
                .attributes
                .0
                .iter()
                .map(|(n, v)| (n.clone(), v.into()))
                .collect(),
            class,
            heights: Vec2::new(b.decision.base as f32, b.decision.top as f32),
            height_source: match b.decision.height_source {
                HeightSource::Attribute => "attribute",
                HeightSource::Storeys => "storeys",
                HeightSource::Default => "default",
            }
            .into(),
        }
    }
}

/// The building the last primary click hit, if any.
#[derive(Resource, Reflect, Debug, Default, Clone, PartialEq)]
#[reflect(Resource, Default, Debug, Clone, PartialEq)]
pub struct SelectedBuilding(pub Option<Entity>);

/// Selects the building under each primary click (a click elsewhere keeps the selection).
pub fn select_buildings(
    mut clicks: MessageReader<Pointer<Click>>,
    buildings: Query<(), With<BuildingInfo>>,
    parents: Query<&ChildOf>,
    mut selected: ResMut<SelectedBuilding>,
) {
    for click in clicks.read() {
        if click.event.button != PointerButton::Primary {
            continue;
        }
        // The building itself, or the building a part of it (a facade's roof) belongs to.
        let mut hit = Some(click.entity);
        for _ in 0..3 {
            match hit {
                Some(e) if buildings.contains(e) => {
                    selected.0 = Some(e);
                    break;
                }
                Some(e) => hit = parents.get(e).ok().map(ChildOf::parent),
                None => break,
            }
        }
    }
}
