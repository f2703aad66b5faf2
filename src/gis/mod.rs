//! The geographic layer (paper III.B): a base map exported as ESRI shapefiles becomes a city
//! of "white model" buildings. Footprints are read with their attributes ([`read`]), placed in
//! a local east-north-up frame from the `.prj` coordinate system ([`crs`]) and pulled up into
//! buildings ([`extrude`]) by rule files ([`rules`]); [`city`] is the whole pipeline.
//! [`GisPlugin`] loads a `.shp` as a [`City`] whose `Scene0` holds the buildings.

mod building;
pub(crate) mod core;
mod loader;
mod plugin;
mod rules_asset;
mod scene;

pub use self::core::{
    Attributes, Footprint, Polygon, Value, city, crs, elevation, extrude, read, rules, synthetic,
};

pub use building::{AttributeValue, BuildingInfo, CityRoot, SelectedBuilding, select_buildings};
pub use loader::{City, CityLoadError, ShapefileLoader, ShapefileLoaderSettings};
pub use plugin::{GisPlugin, GisSystems};
pub use rules_asset::{CityRules, RULES_EXTENSION, RulesLoadError, RulesLoader};
