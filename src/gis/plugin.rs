//! The Bevy adapter of `gis`: [`GisPlugin`] registers the `.shp` and rule-file loaders, the
//! city components, and click-to-select buildings.

use bevy::picking::events::{Click, Pointer};
use bevy::prelude::*;

use super::building::{BuildingInfo, CityRoot, SelectedBuilding, select_buildings};
use super::loader::{City, ShapefileLoader};
use super::rules_asset::{CityRules, RulesLoader};
use crate::roam::{RoamGround, RoamObstacle};

/// System sets of [`GisPlugin`].
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GisSystems {
    /// In [`Update`]: select the clicked building.
    Select,
}

/// Cities from shapefiles (paper III.B): load a `.shp` as a [`City`] and spawn its
/// `Scene0` with `WorldAssetRoot`.
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_walkthrough::gis::{GisPlugin, ShapefileLoaderSettings};
///
/// fn spawn(mut commands: Commands, assets: Res<AssetServer>) {
///     let city = assets
///         .load_builder()
///         .with_settings(|s: &mut ShapefileLoaderSettings| {
///             s.rules = Some("city/buildings.rules.ron".into());
///             s.ground = true;
///         })
///         .load("city/buildings.shp#Scene0");
///     commands.spawn(WorldAssetRoot(city));
/// }
///
/// App::new().add_plugins((DefaultPlugins, GisPlugin)).add_systems(Startup, spawn).run();
/// ```
#[derive(Debug, Default, Clone, Copy)]
pub struct GisPlugin;

impl Plugin for GisPlugin {
    fn build(&self, app: &mut App) {
        app.init_asset::<City>()
            .init_asset::<CityRules>()
            .init_asset_loader::<ShapefileLoader>()
            .init_asset_loader::<RulesLoader>()
            .init_resource::<SelectedBuilding>()
            .register_type::<CityRoot>()
            .register_type::<BuildingInfo>()
            .register_type::<SelectedBuilding>()
            // A city's scene holds these; registered here so it spawns without RoamPlugin
            // or Bevy's PbrPlugin (headless apps).
            .register_type::<RoamGround>()
            .register_type::<RoamObstacle>()
            .register_type::<MeshMaterial3d<StandardMaterial>>();
        if app.world().contains_resource::<Messages<Pointer<Click>>>() {
            app.add_systems(Update, select_buildings.in_set(GisSystems::Select));
        }
    }
}
