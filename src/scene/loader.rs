//! The `.3ds` [`AssetLoader`]: bytes → [`ThreeDs`] with labelled meshes, materials, a
//! `WorldAsset` scene and an `AnimationClip`, the same shape `bevy_gltf` produces.
//!
//! Stages: parse ([`three_ds::parse`]) → scene graph ([`SceneGraph::build`]) → textures
//! resolved next to the file ([`super::texture_lookup`]) → materials
//! ([`super::materials`]) → meshes → animation clip → scene world (`world`).
//! A missing texture is a warning and a visible checkerboard, not a failed load.

use bevy::asset::io::Reader;
use bevy::asset::{AssetLoader, LoadContext};
use bevy::prelude::*;

use crate::film::{Aim, CameraPath, PathKey, Tcb, Timing};
use bevy::tasks::futures_lite::StreamExt;
use serde::{Deserialize, Serialize};

use super::label::ThreeDsAssetLabel;
use super::materials::{MaterialBuilder, TextureRef};
use super::three_ds::{self, SceneGraph, ThreeDsError};
use super::world::{build_clip, build_meshes, build_world};

/// Settings of the `.3ds` loader, settable per file in a `.meta` file or with
/// `AssetServer::load_with_settings`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ThreeDsLoaderSettings {
    /// Rotate the scene root from 3D Studio's Z-up to Bevy's Y-up, (x, y, z) → (x, z, −y), the
    /// rotation assimp applies, so placements agree with assimp-based tools. On by default.
    pub convert_z_up: bool,
    /// Scale the scene root by the file's master scale. Off by default (most files say 1).
    pub apply_master_scale: bool,
    /// Frame at which node transforms are evaluated for the static scene. 0 by default.
    pub frame: f32,
    /// Playback rate of keyframer frames; 3D Studio's is 30.
    pub frames_per_second: f32,
    /// Spawn the file's lights as `PointLight`/`SpotLight` entities.
    pub load_lights: bool,
    /// Luminous power of a light with multiplier 1, in lumens.
    pub light_lumens: f32,
    /// Spawn the file's cameras as entities with a [`ThreeDsCamera`] (not active cameras).
    pub load_cameras: bool,
    /// Start the keyframer animation, looping, as soon as the scene spawns.
    pub autoplay: bool,
}

impl Default for ThreeDsLoaderSettings {
    fn default() -> Self {
        Self {
            convert_z_up: true,
            apply_master_scale: false,
            frame: 0.0,
            frames_per_second: 30.0,
            load_lights: true,
            light_lumens: 100_000.0,
            load_cameras: true,
            autoplay: false,
        }
    }
}

/// A loaded `.3ds` file. Its parts are also reachable by [`ThreeDsAssetLabel`].
#[derive(Asset, TypePath, Debug)]
pub struct ThreeDs {
    /// The scene (`Scene0`): spawn it with `WorldAssetRoot`.
    pub scene: Handle<WorldAsset>,
    /// Primitives of each mesh object, in file order (`Mesh{i}/Primitive{j}`).
    pub meshes: Vec<Vec<Handle<Mesh>>>,
    /// Mesh object names, parallel to [`ThreeDs::meshes`].
    pub mesh_names: Vec<String>,
    /// Materials in file order (`Material{i}`).
    pub materials: Vec<Handle<StandardMaterial>>,
    /// Material names, parallel to [`ThreeDs::materials`].
    pub material_names: Vec<String>,
    /// The keyframer animation (`Animation0`), when anything moves.
    pub animation: Option<Handle<AnimationClip>>,
    /// A graph playing [`ThreeDs::animation`] (`AnimationGraph0`) and its clip node.
    pub animation_graph: Option<(Handle<AnimationGraph>, AnimationNodeIndex)>,
    /// Every texture the materials name, and where it was found.
    pub textures: Vec<TextureRef>,
    /// Nodes in the scene.
    pub node_count: usize,
    /// The file's cameras as camera paths (name, path), in the scene's space: their keyframer
    /// motion sampled every frame at `frames_per_second`, or one still key. Play one with
    /// [`FollowPath`](crate::film::FollowPath) after
    /// [`CameraPath::transformed`](crate::film::CameraPath::transformed) by where the scene is.
    pub cameras: Vec<(String, CameraPath)>,
    /// Everything the parser and loader recovered from (also logged as warnings).
    pub warnings: Vec<String>,
}

/// Marks a spawned 3D Studio camera. Attach a `Camera3d` to look through it; Bevy's
/// camera looks along −Z like this entity.
#[derive(Component, Reflect, Debug, Clone, Copy, PartialEq)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct ThreeDsCamera {
    /// Vertical field of view in radians (from the lens, assuming a 4:3 frame).
    pub vertical_fov: f32,
    /// Horizontal field of view in radians, as 3ds Max gives it.
    pub horizontal_fov: f32,
    /// Near and far ranges, when the file sets them.
    pub ranges: Option<Vec2>,
}

/// Plays this animation node as soon as the scene is spawned (from [`ThreeDsLoaderSettings::autoplay`]).
#[derive(Component, Reflect, Debug, Clone, Copy, PartialEq, Eq)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct ThreeDsAutoplay(pub AnimationNodeIndex);

/// Why a `.3ds` file failed to load.
#[derive(Debug, thiserror::Error)]
pub enum ThreeDsLoadError {
    /// The bytes could not be read.
    #[error("could not read the file: {0}")]
    Io(#[from] std::io::Error),
    /// The file is not a valid `.3ds` file.
    #[error("invalid .3ds file: {0}")]
    Parse(#[from] ThreeDsError),
}

/// Every letter case of the `.3ds` extension (Bevy matches extensions case-sensitively).
pub const EXTENSIONS: &[&str] = &["3ds", "3DS", "3Ds", "3dS"];

/// Loads `.3ds` files (any letter case of the extension).
#[derive(TypePath)]
pub struct ThreeDsLoader {
    asset_server: AssetServer,
}

impl FromWorld for ThreeDsLoader {
    fn from_world(world: &mut World) -> Self {
        Self {
            asset_server: world.resource::<AssetServer>().clone(),
        }
    }
}

impl AssetLoader for ThreeDsLoader {
    type Asset = ThreeDs;
    type Settings = ThreeDsLoaderSettings;
    type Error = ThreeDsLoadError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        settings: &ThreeDsLoaderSettings,
        load_context: &mut LoadContext<'_>,
    ) -> Result<ThreeDs, ThreeDsLoadError> {
        let mut bytes = Vec::new();
        reader.read_to_end(&mut bytes).await?;
        let file = three_ds::parse(&bytes)?;
        let graph = SceneGraph::build(&file, settings.frame);
        let directory = self.list_directory(load_context).await;
        let mut warnings: Vec<String> = file
            .warnings
            .iter()
            .chain(&graph.warnings)
            .map(ToString::to_string)
            .collect();

        let mut materials = MaterialBuilder::new(load_context, directory.as_deref());
        let material_handles = materials.build_all(&file.materials);
        let default_material = materials.default_material();
        let textures = materials.finish(&mut warnings);

        let meshes = build_meshes(load_context, &graph);
        let (animation, animation_graph) =
            match build_clip(&graph, settings.frames_per_second, &mut warnings) {
                Some(clip) => {
                    let clip = load_context
                        .add_labeled_asset(ThreeDsAssetLabel::Animation(0).to_string(), clip);
                    let (anim_graph, node) = AnimationGraph::from_clip(clip.clone());
                    let anim_graph = load_context.add_labeled_asset(
                        ThreeDsAssetLabel::AnimationGraph(0).to_string(),
                        anim_graph,
                    );
                    (Some(clip), Some((anim_graph, node)))
                }
                None => (None, None),
            };
        let root_name = load_context.path().path().file_name().map_or_else(
            || "3ds scene".to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        let world = build_world(
            &file,
            &graph,
            &super::world::WorldParts {
                root_name,
                meshes: &meshes,
                materials: &material_handles,
                default_material: &default_material,
                animation: animation_graph.clone(),
                settings,
            },
        );
        let scene = load_context.add_labeled_asset(
            ThreeDsAssetLabel::Scene(0).to_string(),
            WorldAsset::new(world),
        );

        for w in &warnings {
            warn!("{}: {w}", load_context.path());
        }
        Ok(ThreeDs {
            scene,
            mesh_names: graph.meshes.iter().map(|m| m.name.clone()).collect(),
            meshes,
            materials: material_handles,
            material_names: file.materials.iter().map(|m| m.name.clone()).collect(),
            animation,
            animation_graph,
            textures,
            node_count: graph.nodes.len(),
            cameras: camera_paths(&file, settings, &mut warnings),
            warnings,
        })
    }

    fn extensions(&self) -> &[&str] {
        EXTENSIONS
    }
}

/// The file's cameras as paths in the scene root's space (Z-up converted and scaled as the
/// scene root is), with the vertical field of view of a 4:3 frame like [`ThreeDsCamera`].
fn camera_paths(
    file: &three_ds::ThreeDsFile,
    settings: &ThreeDsLoaderSettings,
    warnings: &mut Vec<String>,
) -> Vec<(String, CameraPath)> {
    let mut root = bevy::math::Affine3A::IDENTITY;
    if settings.convert_z_up {
        root = bevy::math::Affine3A::from_quat(three_ds::Z_UP_TO_Y_UP);
    }
    if settings.apply_master_scale && file.master_scale.is_finite() && file.master_scale > 0.0 {
        root *= bevy::math::Affine3A::from_scale(Vec3::splat(file.master_scale));
    }
    let fps = settings.frames_per_second.max(1e-3);
    let mut paths = Vec::new();
    for motion in three_ds::camera_motions(file) {
        let start = motion.samples[0].frame;
        let keys = motion
            .samples
            .iter()
            .map(|s| PathKey {
                time: (s.frame - start) / fps,
                position: s.position,
                aim: Aim::Rotation(s.rotation),
                fov_y: (2.0 * ((s.horizontal_fov * 0.5).tan() * 0.75).atan())
                    .clamp(1e-3, std::f32::consts::PI - 1e-3),
                tcb: Tcb::default(),
            })
            .collect();
        match CameraPath::new(keys, Timing::Keys).and_then(|p| p.transformed(root)) {
            Ok(path) => paths.push((motion.name, path)),
            Err(e) => warnings.push(format!("camera {}: no path ({e})", motion.name)),
        }
    }
    paths
}

impl ThreeDsLoader {
    /// File names in the directory of the file being loaded; `None` when the source cannot list.
    async fn list_directory(&self, load_context: &LoadContext<'_>) -> Option<Vec<String>> {
        let path = load_context.path();
        let source = self.asset_server.get_source(path.source()).ok()?;
        let dir = path.path().parent().unwrap_or(std::path::Path::new(""));
        let mut stream = source.reader().read_directory(dir).await.ok()?;
        let mut names = Vec::new();
        while let Some(entry) = stream.next().await {
            if let Some(name) = entry.file_name() {
                names.push(name.to_string_lossy().into_owned());
            }
        }
        Some(names)
    }
}
