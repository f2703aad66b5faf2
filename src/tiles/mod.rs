//! 3D Tiles export (paper III.B: the scenes "converted into 3D Tiles" and "displayed in the
//! Cesium framework"). Any scene, a city from `gis`, a `.3ds` or glTF file, or meshes of
//! your own, becomes a 3D Tiles 1.1 tileset that CesiumJS (or any 3D Tiles viewer) streams:
//!
//! 1. [`tiling`]: an adaptive quadtree / octree by a triangle and byte budget per tile;
//!    buildings are never split between tiles.
//! 2. [`hlod`]: each inner tile holds the crate's QEM simplification of its children, and
//!    its `geometricError` is the measured one-sided Hausdorff distance (metres) from the
//!    full detail below to that content.
//! 3. [`metadata`] and [`content`]: glTF binary tiles with per-vertex feature ids
//!    (`EXT_mesh_features`) and the features' attributes (`EXT_structural_metadata`, a schema
//!    from the `.dbf` fields), so a Cesium user can pick a building and read its height.
//! 4. [`tileset`] and [`export()`]: the `tileset.json`, with the ENU → ECEF root transform
//!    of a georeferenced scene.
//!
//! And back: [`TilesPlugin`] streams any 3D Tiles 1.0 / 1.1 tileset into Bevy, selecting the
//! tiles CesiumJS selects for the same camera (the kernel is [`stream`]: reading, volumes,
//! Cesium's traversal, implicit tiling, b3dm, the byte budget, the floating origin).
//!
//! ```
//! use bevy_walkthrough::tiles::{export, ExportOptions, TileScene, scene::{SceneItem, TileMaterial}};
//! use bevy_walkthrough::mesh::MeshData;
//! use glam::Vec3;
//! let mut scene = TileScene::new("object");
//! let white = scene.add_material(TileMaterial { name: "white".into(), color: [1.0; 4], double_sided: true });
//! let f = scene.add_feature(Default::default(), white);
//! let mesh = MeshData { positions: vec![Vec3::ZERO, Vec3::X, Vec3::Z], indices: vec![0, 2, 1], ..Default::default() };
//! scene.items.push(SceneItem { mesh, feature: f, keep_whole: true });
//! let dir = std::env::temp_dir().join(format!("tiles_doc_{}", std::process::id()));
//! let report = export(scene, &ExportOptions::default(), &dir, &mut |_| {}).unwrap();
//! assert_eq!((report.tiles.len(), report.triangles), (1, 1));
//! assert!(dir.join("tileset.json").exists() && dir.join("tiles/0.glb").exists());
//! # std::fs::remove_dir_all(&dir).unwrap();
//! ```

mod b3dm_loader;
pub(crate) mod core;
mod plugin;
mod source;
mod streaming;

pub use self::core::export::{ExportOptions, ExportReport, Progress, TileReport, export};
pub use self::core::scene::TileScene;
pub use self::core::{TilesError, content, hlod, metadata, scene, stream, tileset, tiling};
pub use b3dm_loader::{B3dmContent, B3dmError, B3dmLoader};
pub use plugin::{
    TileFailed, TilesCamera, TilesFrame, TilesOriginShifted, TilesPlugin, TilesStats, TilesSystems,
    Tileset,
};
pub use source::{merge, scene_from_3ds, scene_from_gltf};
pub use streaming::TilesetStream;
