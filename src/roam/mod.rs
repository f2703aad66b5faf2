//! Roaming (paper III.G): the paper's hierarchical A* — regions ruled by their obstacle ratio
//! E against a threshold R — on a nav grid rasterised from the scene, and a [`Roam`]
//! component that walks any entity (a character or the camera) there around every obstacle.
//!
//! | Part | What it does |
//! |---|---|
//! | [`RoamPlugin`] | nav map, planning, path following, debug gizmos, click-to-roam |
//!
//! Pure kernels (no Bevy types; benchmarked by `bench_roam` on Moving AI maps):
//! * [`grid`]: 8-connected occupancy grid, no corner cutting, connected components;
//! * [`movingai`]: `.map` / `.scen` readers;
//! * [`astar`]: flat A*, cost fields, node-graph A*, all-pairs cache;
//! * [`hierarchy`] and [`route`]: the E-vs-R region tree, border nodes and queries;
//! * [`smoothing`]: line-of-sight string pulling (the paper's "path nodes");
//! * [`navgrid`]: world-space triangles → walkable grid, inflated by the agent radius;
//! * [`layers`]: one grid and planner per agent radius class, patched when obstacles move;
//! * [`table`]: next-hop tables, the answer of every query on small grids;
//! * [`follow`]: walking a smoothed path.
//!
//! Bevy adapter: [`RoamGround`] / [`RoamObstacle`] mark meshes (or scene roots), [`RoamMap`]
//! holds the grids and planners (built off the main thread, rebuilt locally when an obstacle
//! moves), [`Roam`] walks, [`PathFound`] / [`PathNotFound`] / [`Arrived`] are observer
//! events, [`RoamStats`] has the planner figures, [`RoamDebugSettings`] switches the gizmos
//! and [`ClickToRoam`] follows clicks on the ground.
//!
//! ```no_run
//! use bevy::prelude::*;
//! use bevy_walkthrough::prelude::*;
//!
//! fn spawn(mut commands: Commands, assets: Res<AssetServer>) {
//!     // A .3ds (or glTF) scene whose meshes are all walkable ground...
//!     commands.spawn((WorldAssetRoot(assets.load("models/yard.3ds#Scene0")), RoamGround));
//!     // ...with a crate on it, and a camera that walks where the ground is clicked.
//!     commands.spawn((WorldAssetRoot(assets.load("models/crate.3ds#Scene0")), RoamObstacle));
//!     commands.spawn((Camera3d::default(), Roam::idle().with_ground_offset(1.6), ClickToRoam));
//! }
//!
//! App::new()
//!     .add_plugins((DefaultPlugins, MeshPickingPlugin, WalkthroughPlugins))
//!     .add_systems(Startup, spawn)
//!     .run();
//! ```

pub(crate) mod core;

pub use self::core::{
    astar, follow, grid, hierarchy, layers, movingai, navgrid, route, smoothing, table,
};

mod agent;
mod click;
mod debug;
mod map;
mod plugin;

use self::core::query;
pub use self::core::query::NoPath;
pub use agent::{Arrived, PathFound, PathNotFound, PlanStats, Roam, RoamPath, RoamStats};
pub use click::{ClickToRoam, ground_click, roam_to_clicks};
pub use debug::{RoamDebugSettings, rule_colour};
pub use layers::Layer;
pub use map::{MapStats, RoamGround, RoamMap, RoamObstacle};
pub use plugin::{RoamPlugin, RoamSettings, RoamSystems};
