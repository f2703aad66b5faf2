//! Streaming 3D Tiles (1.0 and 1.1) the way CesiumJS selects them: the pure kernel behind
//! `TilesPlugin` (paper III.B, the city "displayed in the Cesium framework", here streamed
//! back into Bevy).
//!
//! - [`read`]: tileset JSON → tile descriptions, with clear errors.
//! - [`ellipsoid`], [`volume`], [`camera`]: WGS 84, box / region / sphere volumes and the
//!   frustum, with Cesium's distance and culling definitions, in f64.
//! - [`implicit`] and [`b3dm`]: subtrees with availability bitstreams; b3dm and content sniffing.
//! - [`tree`] and [`traverse`]: the tile arena and Cesium's base traversal.
//! - [`driver`]: requests by priority under a concurrency cap, an LRU byte budget.
//! - [`frame`]: ECEF in f64 rendered relative to a floating origin.
//! - [`settle`]: a headless run to a settled selection (the oracle comparison).
//!
//! ```
//! use bevy_walkthrough::tiles::stream::{settle::settle, StreamOptions, TileStream, ViewCamera};
//! use glam::DVec3;
//! let json = br#"{"asset":{"version":"1.1"},"geometricError":100,"root":{"boundingVolume":{"sphere":[0,0,0,10]},
//!   "geometricError":10,"refine":"REPLACE","content":{"uri":"a.glb"}}}"#;
//! let (mut stream, _) = TileStream::new(json, "tileset.json", StreamOptions::default()).unwrap();
//! let camera = ViewCamera::new(DVec3::new(0.0, 0.0, 100.0), -DVec3::Z, DVec3::Y, 1.0, [800.0, 600.0]);
//! let mut fetch = |uri: &str| -> Result<Vec<u8>, String> { Err(format!("{uri}: no such file")) };
//! let run = settle(&mut stream, &camera, &mut fetch, 50);
//! assert!(run.settled && run.selected.is_empty());
//! assert_eq!(run.failures[0].uri, "a.glb"); // reported, not a panic
//! ```

pub mod b3dm;
pub mod camera;
pub mod driver;
pub mod ellipsoid;
pub mod frame;
pub mod implicit;
pub mod read;
pub mod settle;
pub mod traverse;
pub mod tree;
pub mod volume;

pub use camera::ViewCamera;
pub use driver::{Request, RequestKind, StreamOptions, StreamStats, TileStream, Update};
