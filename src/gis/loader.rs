//! The `.shp` [`AssetLoader`] (paper III.B): a shapefile and its sidecars (`.shx`, `.dbf`,
//! `.cpg`, `.prj`, read beside it) → a [`City`] with a labelled `WorldAsset` (`Scene0`) of
//! white-model buildings, one mesh (`Building{i}`) per building and one material
//! (`Material{c}`, `Facade{c}` for a facade texture) per rule class (see `gis/scene.rs`), all
//! built by the pure pipeline in `gis::city`.
//!
//! Each building entity carries its attributes ([`BuildingInfo`]) and is a `RoamObstacle`;
//! the ground under the city is a `RoamGround` plane, so roaming agents walk the streets.
//! The rule file named in the settings is read as a load dependency: editing it reloads the
//! city where the app watches files.

use std::io::Cursor;

use bevy::asset::io::Reader;
use bevy::asset::{AssetLoader, AssetPath, LoadContext};
use bevy::prelude::*;
use serde::{Deserialize, Serialize};

use super::city::{CityError, CityOptions, CityReport, for_each_building};
use super::crs::{Crs, CrsError};
use super::read::{Shapefile, Sources};
use super::rules::Rules;
use super::rules_asset::{RulesLoadError, parse_rules};
use super::scene::CityParts;

/// Settings of the `.shp` loader (per file in a `.meta` file, or with
/// `AssetServer::load_builder().with_settings(…)`).
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct ShapefileLoaderSettings {
    /// Asset path of the rule file (`*.rules.ron`); default rules when `None`.
    pub rules: Option<String>,
    /// The coordinate system of a file without `.prj`: WKT, a PROJ string, or `EPSG:n`.
    pub crs: Option<String>,
    /// Close every building with a floor.
    pub floor: bool,
    /// Spawn a `RoamGround` plane under the city, 30 m beyond its buildings.
    pub ground: bool,
}

/// A loaded city.
#[derive(Asset, TypePath, Debug)]
pub struct City {
    /// The buildings (`Scene0`): spawn with `WorldAssetRoot`.
    pub scene: Handle<WorldAsset>,
    /// Building meshes, in record order of the buildings built (a building of a facade class
    /// has two: its walls, then its roof and floor).
    pub meshes: Vec<Handle<Mesh>>,
    /// What was read, repaired, skipped and built.
    pub report: CityReport,
    /// Longitude, latitude (degrees) and height (metres) of the local frame's origin.
    pub origin: [f64; 3],
    /// The frame's east-north-up → ECEF transform, column-major (3D Tiles' root transform).
    pub enu_to_ecef: [f64; 16],
}

/// Why a city failed to load.
#[derive(Debug, thiserror::Error)]
pub enum CityLoadError {
    /// The `.shp` bytes could not be read.
    #[error("could not read the shapefile: {0}")]
    Io(#[from] std::io::Error),
    /// The rule file could not be read or is invalid.
    #[error("rule file {path}: {source}")]
    Rules {
        /// Its asset path.
        path: String,
        /// Why.
        source: RulesLoadError,
    },
    /// The `crs` setting is not understood.
    #[error("the crs setting: {0}")]
    Crs(#[from] CrsError),
    /// The city could not be built.
    #[error(transparent)]
    City(#[from] CityError),
}

/// Loads ESRI shapefiles (`.shp`) as cities.
#[derive(Debug, Default, TypePath)]
pub struct ShapefileLoader;

impl AssetLoader for ShapefileLoader {
    type Asset = City;
    type Settings = ShapefileLoaderSettings;
    type Error = CityLoadError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        settings: &ShapefileLoaderSettings,
        load_context: &mut LoadContext<'_>,
    ) -> Result<City, CityLoadError> {
        let mut shp = Vec::new();
        reader.read_to_end(&mut shp).await?;
        let options = CityOptions {
            rules: load_rules(settings, load_context).await?,
            crs: settings.crs.as_deref().map(Crs::parse).transpose()?,
            floor: settings.floor,
            ..Default::default()
        };
        let sources = sidecars(load_context, Cursor::new(shp)).await;
        let mut file = Shapefile::from_sources(sources).map_err(CityError::from)?;
        let mut parts = CityParts::new(&options.rules);
        parts.load_facades(load_context).await;
        let (frame, report) = for_each_building(&mut file, &options, &|_| None, |b| {
            parts.add(b);
        })?;
        for m in &report.messages {
            warn!("{}: {m}", load_context.path());
        }
        let (scene, meshes) = parts.finish(load_context, settings.ground);
        let origin = frame.origin();
        Ok(City {
            scene,
            meshes,
            report,
            origin: [origin.lon, origin.lat, origin.height],
            enu_to_ecef: frame.enu_to_ecef().to_cols_array(),
        })
    }

    fn extensions(&self) -> &[&str] {
        &["shp", "SHP"]
    }
}

/// The rule file of `settings`, read as a dependency.
async fn load_rules(
    settings: &ShapefileLoaderSettings,
    load_context: &mut LoadContext<'_>,
) -> Result<Rules, CityLoadError> {
    let Some(path) = &settings.rules else {
        return Ok(Rules::default());
    };
    let error = |source| CityLoadError::Rules {
        path: path.clone(),
        source,
    };
    let bytes = load_context
        .read_asset_bytes(AssetPath::parse(path).clone_owned())
        .await
        .map_err(|e| error(RulesLoadError::Io(std::io::Error::other(e.to_string()))))?;
    parse_rules(&bytes).map_err(error)
}

/// The `.shp` with whatever sidecars exist beside it (either letter case).
async fn sidecars(
    load_context: &mut LoadContext<'_>,
    shp: Cursor<Vec<u8>>,
) -> Sources<Cursor<Vec<u8>>> {
    let path = load_context.path().clone_owned();
    let mut sources = Sources::shp(path.to_string(), shp);
    let mut read = async |ext: &str| -> Option<Vec<u8>> {
        for e in [ext.to_ascii_lowercase(), ext.to_ascii_uppercase()] {
            let side: AssetPath = path.path().with_extension(&e).into();
            let side = side.with_source(path.source().clone_owned());
            if let Ok(bytes) = load_context.read_asset_bytes(side).await {
                return Some(bytes);
            }
        }
        None
    };
    sources.shx = read("shx").await.map(Cursor::new);
    sources.dbf = read("dbf").await.map(Cursor::new);
    let text = |b: Vec<u8>| String::from_utf8_lossy(&b).into_owned();
    sources.cpg = read("cpg").await.map(text);
    sources.prj = read("prj").await.map(text);
    sources
}
