//! The pure kernel of `tiles` (paper III.B, "converted into 3D Tiles ... displayed in the
//! Cesium framework"): a scene of meshes and their features cut into an adaptive tile tree,
//! each inner tile the QEM simplification of its children with a measured geometric error,
//! written as 3D Tiles 1.1 (`tileset.json` + glTF binary content with `EXT_mesh_features` and
//! `EXT_structural_metadata`). Plain Rust, glam, `gltf-json` and `serde_json`, no Bevy (the
//! architecture test checks).

pub mod content;
pub mod export;
pub mod hlod;
pub mod metadata;
pub mod scene;
pub mod stream;
pub mod tileset;
pub mod tiling;

/// Why a tileset could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum TilesError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// The output folder holds files this exporter did not write.
    #[error(
        "{0} is not empty and holds no tileset this exporter wrote: choose an empty or new folder"
    )]
    NotOurs(String),
    /// The scene has nothing to tile.
    #[error("the scene has no triangles to export")]
    Empty,
    /// A mesh of the scene is invalid.
    #[error("item {item}: {source}")]
    Mesh {
        /// The scene item.
        item: usize,
        /// Why.
        source: crate::mesh::core::MeshError,
    },
    /// A glTF could not be written or read.
    #[error("glTF: {0}")]
    Gltf(String),
    /// A tileset JSON (or subtree) could not be written or read.
    #[error("tileset JSON: {0}")]
    Json(String),
    /// A tile content file is damaged or of a kind not drawn.
    #[error("tile content: {0}")]
    Content(String),
}

impl TilesError {
    /// An IO error on `path`.
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        TilesError::Io {
            path: path.display().to_string(),
            source,
        }
    }
}
