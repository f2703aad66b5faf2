//! A glTF skin read as a [`Skeleton`] without Bevy (for tools such as the `retarget_report`
//! example; in a game, [`GltfRig`](crate::rig::GltfRig) reads the spawned scene instead).
//!
//! The skin with the most joints is used. A joint's parent is its nearest ancestor node that
//! is a joint of the same skin; roots carry every ancestor node's transform, so the
//! skeleton's model space is the glTF scene's space. Unnamed nodes are called
//! `GltfNode{index}`, as Bevy names them.

use glam::{Mat4, Quat, Vec3};

use super::skeleton::{Joint, JointTransform, Skeleton};

/// Reads the largest skin of `document`.
///
/// ```
/// use bevy_walkthrough::rig::gltf_skin::skeleton;
/// let bytes = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/models/Fox.glb")).unwrap();
/// let doc = gltf::Gltf::from_slice(&bytes).unwrap().document;
/// assert_eq!(skeleton(&doc).unwrap().len(), 24);
/// ```
pub fn skeleton(document: &gltf::Document) -> Result<Skeleton, String> {
    let skin = document
        .skins()
        .max_by_key(|s| s.joints().count())
        .ok_or("the file has no skin")?;
    let nodes: Vec<gltf::Node> = document.nodes().collect();
    let mut parent_of = vec![None; nodes.len()];
    for node in &nodes {
        for child in node.children() {
            parent_of[child.index()] = Some(node.index());
        }
    }
    let joints: Vec<usize> = skin.joints().map(|n| n.index()).collect();
    let local = |n: usize| {
        let (t, r, s) = nodes[n].transform().decomposed();
        Mat4::from_scale_rotation_translation(Vec3::from(s), Quat::from_array(r), Vec3::from(t))
    };
    let mut out = Vec::with_capacity(joints.len());
    for &n in &joints {
        let mut space = Mat4::IDENTITY;
        let mut cur = parent_of[n];
        let mut parent = None;
        let mut steps = 0;
        while let Some(p) = cur {
            steps += 1;
            if steps > nodes.len() {
                return Err(format!("node {n}'s ancestors form a cycle"));
            }
            if let Some(k) = joints.iter().position(|&j| j == p) {
                parent = Some(k);
                break;
            }
            space = local(p) * space;
            cur = parent_of[p];
        }
        let matrix = if parent.is_some() {
            local(n)
        } else {
            space * local(n)
        };
        let (scale, rotation, translation) = matrix.to_scale_rotation_translation();
        let name = nodes[n]
            .name()
            .map_or_else(|| format!("GltfNode{n}"), str::to_owned);
        out.push(Joint::new(
            name,
            parent,
            JointTransform {
                translation,
                rotation: rotation.normalize(),
                scale,
            },
        ));
    }
    Skeleton::new(out).map_err(|e| e.to_string())
}
