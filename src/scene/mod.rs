//! Scene loading and placement (paper III.B): `.3ds` files load like glTF, and any spawned
//! scene can be fitted, rotated and moved by its bounding box.
//!
//! * [`three_ds`]: the pure chunk parser and scene builder (no Bevy types).
//! * [`texture_lookup`]: pure matching of stored texture names to files.
//! * [`loader`]: the `AssetLoader`, producing [`ThreeDs`] with labelled sub-assets
//!   ([`ThreeDsAssetLabel`]).
//! * [`placement`]: the paper's glScalef / glRotatef / glTranslatef for any scene.
//! * [`ScenePlugin`]: registers both.
//!
//! ```no_run
//! use bevy::prelude::*;
//! use bevy_walkthrough::prelude::*;
//!
//! fn spawn(mut commands: Commands, assets: Res<AssetServer>) {
//!     // Exactly like a glTF: the scene is the `Scene0` sub-asset.
//!     commands.spawn(WorldAssetRoot(assets.load(ThreeDsAssetLabel::Scene(0).from_asset("models/jeep.3ds"))));
//! }
//! ```

pub(crate) mod core;

pub use self::core::{texture_lookup, three_ds};

pub mod label;
pub mod loader;
pub mod materials;
pub mod placement;
mod plugin;
mod world;

pub use label::ThreeDsAssetLabel;
pub use loader::{
    ThreeDs, ThreeDsAutoplay, ThreeDsCamera, ThreeDsLoadError, ThreeDsLoader, ThreeDsLoaderSettings,
};
pub use placement::{Anchor, Fit, Placed, Placement, ScenePlaced};
pub use plugin::{ScenePlugin, SceneSystems};
pub use world::primitive_mesh;
