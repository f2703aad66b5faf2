//! Scenes to export from files other tools wrote: a `.3ds` scene (through the `scene`
//! kernel) and a glTF scene (through the `gltf` crate), each object one feature with its
//! name and file, in a [`TileScene`]. A city comes from [`TileScene::from_city`].

use std::path::Path;

use glam::{Affine3A, Mat4};

use super::core::TilesError;
use super::core::content::{gltf_meshes, parse_gltf};
use super::core::scene::{SceneItem, TileMaterial, TileScene};
use crate::gis::core::{Attributes, Value};
use crate::scene::core::three_ds::{self, NodeContent, SceneGraph, ThreeDsError, Z_UP_TO_Y_UP};

/// A `.3ds` scene at frame 0, turned from 3D Studio's z-up into y-up (as `ScenePlugin`
/// shows it), one feature per mesh node (`name`, `file`), one material per `.3ds` material
/// (its diffuse colour and transparency; textures are not exported).
pub fn scene_from_3ds(bytes: &[u8], file: &str) -> Result<TileScene, ThreeDsError> {
    let parsed = three_ds::parse(bytes)?;
    let graph = SceneGraph::build(&parsed, 0.0);
    let mut scene = TileScene::new("object");
    let default = scene.add_material(TileMaterial {
        name: "default".into(),
        color: [0.6f32.powf(2.2), 0.6f32.powf(2.2), 0.6f32.powf(2.2), 1.0],
        double_sided: false,
    });
    let first = scene.materials.len() as u32;
    for m in &parsed.materials {
        let [r, g, b] = m.diffuse.unwrap_or([0.6; 3]).map(srgb_to_linear);
        let alpha = 1.0 - m.transparency.unwrap_or(0.0).clamp(0.0, 1.0);
        scene.add_material(TileMaterial {
            name: m.name.clone(),
            color: [r, g, b, alpha],
            double_sided: m.two_sided,
        });
    }
    let root = Mat4::from_quat(Z_UP_TO_Y_UP);
    for (node, world) in graph.nodes.iter().zip(graph.world_matrices()) {
        let NodeContent::Mesh { mesh, pivot } = node.content else {
            continue;
        };
        let m = Affine3A::from_mat4(root * world * Mat4::from_translation(-pivot));
        for primitive in &graph.meshes[mesh].primitives {
            let material = primitive.material.map_or(default, |i| first + i as u32);
            let feature = scene.add_feature(object_attributes(&node.name, file), material);
            let mut data = primitive.mesh.clone();
            data.transform(m);
            scene.items.push(SceneItem {
                mesh: plain(data),
                feature,
                keep_whole: false,
            });
        }
    }
    Ok(scene)
}

/// A glTF scene (`.glb`, or `.gltf` with its buffers in files beside it or in base64 data
/// URIs): every triangle
/// primitive of its default scene in world space, one feature per node (`name`, `file`),
/// one material per distinct base colour (textures are not exported).
pub fn scene_from_gltf(path: &Path) -> Result<TileScene, TilesError> {
    let bytes = std::fs::read(path).map_err(|e| TilesError::io(path, e))?;
    let gltf =
        parse_gltf(&bytes).map_err(|e| TilesError::Gltf(format!("{}: {e}", path.display())))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for buffer in gltf.document.buffers() {
        buffers.push(match buffer.source() {
            gltf::buffer::Source::Bin => gltf.blob.clone().unwrap_or_default(),
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                data_uri(uri).map_err(|e| TilesError::Gltf(format!("{}: {e}", path.display())))?
            }
            gltf::buffer::Source::Uri(uri) => {
                let file = dir.join(uri);
                std::fs::read(&file).map_err(|e| TilesError::io(&file, e))?
            }
        });
    }
    let refs: Vec<&[u8]> = buffers.iter().map(Vec::as_slice).collect();
    let file = path.display().to_string();
    let mut scene = TileScene::new("object");
    for m in gltf_meshes(&gltf.document, &refs)? {
        let known = scene
            .materials
            .iter()
            .position(|x| x.color == m.color && x.double_sided == m.double_sided);
        let material = match known {
            Some(i) => i as u32,
            None => scene.add_material(TileMaterial {
                name: format!("material{}", scene.materials.len()),
                color: m.color,
                double_sided: m.double_sided,
            }),
        };
        let feature = scene.add_feature(object_attributes(&m.name, &file), material);
        scene.items.push(SceneItem {
            mesh: plain(m.mesh),
            feature,
            keep_whole: false,
        });
    }
    Ok(scene)
}

/// Adds `other`'s items, features and materials to `into` (the frame of `into` stays).
pub fn merge(into: &mut TileScene, other: TileScene) {
    let (features, materials) = (into.features.len() as u32, into.materials.len() as u32);
    into.materials.extend(other.materials);
    into.features
        .extend(other.features.into_iter().map(|mut f| {
            f.material += materials;
            f
        }));
    into.items.extend(other.items.into_iter().map(|mut i| {
        i.feature += features;
        i
    }));
    into.frame = into.frame.or(other.frame);
}

/// The bytes of a base64 `data:` URI.
fn data_uri(uri: &str) -> Result<Vec<u8>, String> {
    use base64::Engine;
    let (head, data) = uri.split_once(',').ok_or("a data URI without a comma")?;
    if !head.ends_with(";base64") {
        return Err(format!("data URI {head}: only base64 is read"));
    }
    base64::engine::general_purpose::STANDARD
        .decode(data)
        .map_err(|e| format!("data URI: {e}"))
}

fn object_attributes(name: &str, file: &str) -> Attributes {
    Attributes(vec![
        ("name".into(), Value::Text(name.into())),
        ("file".into(), Value::Text(file.into())),
    ])
}

/// Positions, triangles and normals only.
fn plain(mesh: crate::mesh::core::MeshData) -> crate::mesh::core::MeshData {
    crate::mesh::core::MeshData {
        positions: mesh.positions,
        indices: mesh.indices,
        normals: mesh.normals,
        ..Default::default()
    }
}

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}
