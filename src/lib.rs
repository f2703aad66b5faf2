//! # bevy_walkthrough
//!
//! Bevy 0.19 plugins that turn a game into an interactive 3D animation walkthrough, after
//! *The Fusion Method of Virtual Reality Technology and 3D Movie Animation Design*: scenes
//! from 3ds Max files, texture mapping, optimised meshes, animated characters, and roaming.
//!
//! | Plugin | Paper | What it adds |
//! |---|---|---|
//! | [`ScenePlugin`](scene::ScenePlugin) | III.B | `.3ds` loader (meshes, materials, textures, keyframer), placement of any scene |
//! | [`GisPlugin`](gis::GisPlugin) | III.B | `.shp` loader: footprints → rule files → white-model buildings in a local east-north-up frame, with attributes, on `RoamGround` |
//! | [`RigPlugin`](rig::RigPlugin) | III.D–E | `.bvh` loader, motion library, prototype and glTF characters, retargeted playback, mouse pose editing (eq. 10), plausibility check |
//! | [`PanelPlugin`](panel::PanelPlugin) (feature `panel`, on by default) | — | the egui panel: one window, one section per concern (not in `WalkthroughPlugins`: it needs a window) |
//! | [`WalkPlugin`](walk::WalkPlugin) | III.G, IV | the walkthrough camera: first-person on the nav grid at eye height, orbit view |
//! | [`LodPlugin`](lod::LodPlugin) | III.F | improved QEM simplifier; `AutoLod` builds LOD chains off-frame and switches them by distance |
//! | [`RoamPlugin`](roam::RoamPlugin) | III.G | hierarchical A* on a nav grid from the scene, `Roam` agents, gizmos, click-to-roam |
//! | [`TilesPlugin`](tiles::TilesPlugin) | III.B | 3D Tiles 1.0 / 1.1 streamed with CesiumJS' tile selection (external and implicit tilesets, glTF and b3dm, REPLACE without holes, a byte budget, a floating origin); [`tiles::export`] writes any scene as 3D Tiles 1.1 |
//! | [`FilmPlugin`](film::FilmPlugin) | Fig. 1 | camera paths (`.campath.ron` assets; TCB / Catmull-Rom, squad, constant speed), `FollowPath` cameras, `PathRecorder`, `StereoRig` (off-axis stereo 3D) |
//! | [`TexturingPlugin`](texturing::TexturingPlugin) | III.C | B-spline lathe meshes, planar / box / projective UVs, the procedural landscape of Fig. 5 (trees, flowers, grass, terrain, a pond reflecting the sky) |
//!
//! Add them all with [`WalkthroughPlugins`], or one at a time. Without a plugin,
//! [`tiles::export`] writes any scene (a city, a `.3ds` or glTF file, your meshes) as a 3D
//! Tiles 1.1 tileset for Cesium, with measured geometric errors (`examples/export_tiles`).
//!
//! ```no_run
//! use bevy::prelude::*;
//! use bevy_walkthrough::prelude::*;
//!
//! App::new().add_plugins((DefaultPlugins, WalkthroughPlugins)).run();
//! ```
//!
//! Every concern is a folder: a pure algorithm kernel (plain Rust and glam, no Bevy types,
//! testable on its own) and a thin Bevy adapter.

pub mod film;
pub mod gis;
pub mod lod;
pub mod mesh;
#[cfg(feature = "panel")]
pub mod panel;
pub mod rig;
pub mod roam;
pub mod scene;
pub mod texturing;
pub mod tiles;
pub mod walk;

use bevy::app::{PluginGroup, PluginGroupBuilder};

/// Every plugin of the crate.
#[derive(Debug, Default, Clone, Copy)]
pub struct WalkthroughPlugins;

impl PluginGroup for WalkthroughPlugins {
    fn build(self) -> PluginGroupBuilder {
        PluginGroupBuilder::start::<Self>()
            .add(scene::ScenePlugin)
            .add(gis::GisPlugin)
            .add(rig::RigPlugin::default())
            .add(lod::LodPlugin)
            .add(roam::RoamPlugin)
            .add(texturing::TexturingPlugin)
            .add(walk::WalkPlugin)
            .add(tiles::TilesPlugin)
            .add(film::FilmPlugin)
    }
}

/// The most used types.
pub mod prelude {
    pub use crate::WalkthroughPlugins;
    pub use crate::film::{CameraPathAsset, FilmPlugin, FollowPath, PathRecorder, StereoRig};
    pub use crate::gis::{BuildingInfo, City, GisPlugin, ShapefileLoaderSettings};
    pub use crate::lod::{AutoLod, LodGroup, LodPlugin, LodStats, LodView};
    #[cfg(feature = "panel")]
    pub use crate::panel::{PanelAppExt, PanelPlugin};
    pub use crate::rig::{
        BlendMotions, BoneMapReport, BvhAssetLabel, BvhLoaderSettings, BvhMotion, GltfRig,
        MotionLibrary, MotionUnplayable, PlayMotion, PoseCommand, PoseEdited, PoseEditor,
        PoseReport, PrototypeCharacter, Rig, RigPlugin,
    };
    pub use crate::roam::{
        Arrived, ClickToRoam, PathFound, PathNotFound, Roam, RoamDebugSettings, RoamGround,
        RoamMap, RoamObstacle, RoamPath, RoamPlugin, RoamSettings, RoamStats,
    };
    pub use crate::scene::{
        Anchor, Fit, Placed, Placement, ScenePlaced, ScenePlugin, ThreeDs, ThreeDsAssetLabel,
        ThreeDsCamera, ThreeDsLoaderSettings,
    };
    pub use crate::texturing::{
        Landscape, LandscapeGround, LandscapePart, LandscapeSpawned, LatheMeshBuilder,
        ProceduralSky, Ripples, TexturingPlugin,
    };
    pub use crate::tiles::{TileFailed, TilesCamera, TilesPlugin, TilesStats, Tileset};
    pub use crate::walk::{View, WalkCamera, WalkPlugin, WalkSettings};
}

/// The README's Rust snippets, compiled by `cargo test --doc` so they keep working.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
