//! The `.bvh` [`AssetLoader`]: bytes → [`BvhMotion`] with a labelled `AnimationClip`, the
//! skeleton and the parsed file (kept so that edits can be written back).
//!
//! Stages: parse ([`bvh::parse_with_warnings`]; warnings are logged) → skeleton
//! ([`bvh::to_rig`], lengths times [`BvhLoaderSettings::scale`]) → poses
//! ([`BvhRig::clip`]) → `AnimationClip` on the file's own joints ([`animation_clip`]).

use bevy::asset::io::Reader;
use bevy::asset::{AssetLoader, LoadContext};
use bevy::prelude::*;
use serde::{Deserialize, Serialize};

use super::bvh::{self, Bvh, BvhError, BvhRig};
use super::character::name_path_targets;
use super::clip::{ClipTargets, animation_clip};
use super::label::BvhAssetLabel;
use super::skeleton::{PoseClip, Skeleton};

/// Settings of the `.bvh` loader, settable per file in a `.meta` file or with
/// `AssetServer::load_with_settings`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct BvhLoaderSettings {
    /// Skeleton units per file unit: 1 keeps the file's units, 0.01 turns centimetres into
    /// metres, [`BvhLoaderSettings::CMU_SCALE`] turns the CMU/cgspeed files' units into metres.
    /// Retargeting does not depend on it (it scales by leg-length ratios).
    pub scale: f32,
}

impl BvhLoaderSettings {
    /// Metres per unit of the CMU database's BVH conversions (inches / 0.45).
    pub const CMU_SCALE: f32 = 0.0254 / 0.45;
}

impl Default for BvhLoaderSettings {
    fn default() -> Self {
        Self { scale: 1.0 }
    }
}

/// A skeleton as an asset (the `Skeleton` sub-asset of a `.bvh` file).
#[derive(Asset, TypePath, Debug, Clone)]
pub struct RigSkeleton(pub Skeleton);

/// A parsed BVH file and its rig, kept so that an edited clip can be written back.
#[derive(Asset, TypePath, Debug, Clone)]
pub struct BvhSource {
    /// The file as parsed (values exactly as written).
    pub bvh: Bvh,
    /// Its skeleton and the index map between the two.
    pub rig: BvhRig,
}

impl BvhSource {
    /// Every frame as a pose of [`BvhRig::skeleton`].
    pub fn poses(&self) -> PoseClip {
        self.rig.clip(&self.bvh)
    }
}

/// A loaded `.bvh` file. Its parts are also reachable by [`BvhAssetLabel`].
#[derive(Asset, TypePath, Debug)]
pub struct BvhMotion {
    /// The motion on the file's own skeleton (`Animation0`).
    pub clip: Handle<AnimationClip>,
    /// A graph playing [`BvhMotion::clip`] (`AnimationGraph0`) and its clip node.
    pub graph: (Handle<AnimationGraph>, AnimationNodeIndex),
    /// The skeleton (`Skeleton`).
    pub skeleton: Handle<RigSkeleton>,
    /// The parsed file (`Bvh`).
    pub source: Handle<BvhSource>,
    /// Frames read.
    pub frames: usize,
    /// Seconds per frame.
    pub frame_time: f32,
    /// What the parser recovered from (also logged as warnings).
    pub warnings: Vec<String>,
}

/// Why a `.bvh` file failed to load.
#[derive(Debug, thiserror::Error)]
pub enum BvhLoadError {
    /// The bytes could not be read.
    #[error("could not read the file: {0}")]
    Io(#[from] std::io::Error),
    /// The file is not a valid BVH file (or the scale is invalid).
    #[error("invalid .bvh file: {0}")]
    Bvh(#[from] BvhError),
}

/// Every letter case of the extension that occurs (Bevy matches extensions case-sensitively).
pub const EXTENSIONS: &[&str] = &["bvh", "BVH", "Bvh"];

/// Loads `.bvh` motion capture files.
#[derive(Debug, Default, TypePath)]
pub struct BvhLoader;

impl AssetLoader for BvhLoader {
    type Asset = BvhMotion;
    type Settings = BvhLoaderSettings;
    type Error = BvhLoadError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        settings: &BvhLoaderSettings,
        load_context: &mut LoadContext<'_>,
    ) -> Result<BvhMotion, BvhLoadError> {
        let mut bytes = Vec::new();
        reader.read_to_end(&mut bytes).await?;
        let (file, warnings) = bvh::parse_with_warnings(&bytes)?;
        let rig = bvh::to_rig(&file, settings.scale)?;
        let poses = rig.clip(&file);
        let targets = name_path_targets(&rig.skeleton);
        let clip = animation_clip(
            &ClipTargets {
                skeleton: &rig.skeleton,
                targets: &targets,
                root_spaces: &[],
            },
            &poses,
        );
        let clip = load_context.add_labeled_asset(BvhAssetLabel::Animation.to_string(), clip);
        let (graph, node) = AnimationGraph::from_clip(clip.clone());
        let graph =
            load_context.add_labeled_asset(BvhAssetLabel::AnimationGraph.to_string(), graph);
        let skeleton = load_context.add_labeled_asset(
            BvhAssetLabel::Skeleton.to_string(),
            RigSkeleton(rig.skeleton.clone()),
        );
        let (frames, frame_time) = (file.frame_count, file.frame_time);
        let source = load_context
            .add_labeled_asset(BvhAssetLabel::Bvh.to_string(), BvhSource { bvh: file, rig });
        let warnings: Vec<String> = warnings.iter().map(ToString::to_string).collect();
        for w in &warnings {
            warn!("{}: {w}", load_context.path());
        }
        Ok(BvhMotion {
            clip,
            graph: (graph, node),
            skeleton,
            source,
            frames,
            frame_time,
            warnings,
        })
    }

    fn extensions(&self) -> &[&str] {
        EXTENSIONS
    }
}
