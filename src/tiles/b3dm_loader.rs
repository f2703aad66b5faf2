//! The `.b3dm` asset loader: strips the b3dm header and tables and hands the GLB inside to
//! Bevy's own glTF loader (`GltfLoader::load_gltf`), so its meshes, materials and scenes are
//! the usual labelled sub-assets; `RTC_CENTER` travels beside them.

use std::sync::{Arc, Mutex};

use async_lock::RwLock;
use bevy::asset::io::Reader;
use bevy::asset::{AssetLoader, LoadContext};
use bevy::gltf::{Gltf, GltfLoader, GltfLoaderSettings};
use bevy::image::{CompressedImageFormats, ImageSamplerDescriptor};
use bevy::prelude::*;

use super::core::stream::b3dm::parse_b3dm;

/// A loaded b3dm: its glTF (label `Gltf`) and the feature table's `RTC_CENTER`.
#[derive(Asset, TypePath, Debug)]
pub struct B3dmContent {
    /// The embedded glTF, loaded by Bevy's glTF loader.
    pub gltf: Handle<Gltf>,
    /// Added to every position in the z-up tile frame.
    pub rtc_center: Option<[f64; 3]>,
}

/// Loads `.b3dm` files into [`B3dmContent`].
#[derive(TypePath)]
pub struct B3dmLoader {
    gltf: GltfLoader,
}

impl B3dmLoader {
    /// A loader that decodes the GLB the way the app's `GltfPlugin` does: its extension
    /// handlers (which make the `StandardMaterial`s), image sampler and compressed formats;
    /// plus the b3dm's `_BATCHID` and our `_FEATURE_ID_0` as known vertex attributes.
    pub fn from_world(world: &World) -> Self {
        use bevy::gltf::DefaultGltfImageSampler;
        use bevy::gltf::extensions::GltfExtensionHandlers;
        use bevy::image::CompressedImageFormatSupport;
        use bevy::mesh::{MeshVertexAttribute, VertexFormat};
        let mut custom_vertex_attributes = bevy::platform::collections::HashMap::default();
        for (name, id) in [
            ("_BATCHID", 0x3d_7111_0001u64),
            ("_FEATURE_ID_0", 0x3d_7111_0002),
        ] {
            custom_vertex_attributes.insert(
                name.into(),
                MeshVertexAttribute::new(name, id, VertexFormat::Float32),
            );
        }
        Self {
            gltf: GltfLoader {
                supported_compressed_formats: world
                    .get_resource::<CompressedImageFormatSupport>()
                    .map_or(CompressedImageFormats::NONE, |c| c.0),
                custom_vertex_attributes,
                default_sampler: world.get_resource::<DefaultGltfImageSampler>().map_or_else(
                    || Arc::new(Mutex::new(ImageSamplerDescriptor::default())),
                    |s| s.get_internal(),
                ),
                default_convert_coordinates: Default::default(),
                extensions: world
                    .get_resource::<GltfExtensionHandlers>()
                    .map_or_else(|| Arc::new(RwLock::new(Vec::new())), |e| e.0.clone()),
                default_skinned_mesh_bounds_policy: Default::default(),
            },
        }
    }
}

/// Why a b3dm did not load.
#[derive(Debug, thiserror::Error)]
pub enum B3dmError {
    /// Reading failed.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The b3dm header or tables are bad.
    #[error("{0}")]
    Format(#[from] crate::tiles::TilesError),
    /// The glTF inside is bad.
    #[error("{0}")]
    Gltf(#[from] bevy::gltf::GltfError),
}

impl AssetLoader for B3dmLoader {
    type Asset = B3dmContent;
    type Settings = ();
    type Error = B3dmError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _: &(),
        load_context: &mut LoadContext<'_>,
    ) -> Result<B3dmContent, B3dmError> {
        let mut bytes = Vec::new();
        reader.read_to_end(&mut bytes).await?;
        let b3dm = parse_b3dm(&bytes)?;
        let settings = GltfLoaderSettings::default();
        let gltf = GltfLoader::load_gltf(&self.gltf, b3dm.glb, load_context, &settings).await?;
        let rtc_center = b3dm.rtc_center.map(|c| c.to_array());
        Ok(B3dmContent {
            gltf: load_context.add_labeled_asset("Gltf", gltf),
            rtc_center,
        })
    }

    fn extensions(&self) -> &[&str] {
        &["b3dm"]
    }
}
