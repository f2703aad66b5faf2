//! Builds the scene a `.3ds` file describes: node hierarchy, transforms at a frame, object-space
//! meshes and baked animation (paper III.B c–f: scale, rotate and translate each model into the
//! scene, then draw it).
//!
//! Stages:
//! 1. **Nodes** from the keyframer (0xB002 objects and dummies, 0xB003/0xB004 cameras and
//!    targets, 0xB005–0xB007 lights); objects with no keyframer node become root nodes placed
//!    by their mesh matrix. Parents are resolved by node id; unknown parents, cycles and
//!    hierarchies deeper than [`MAX_DEPTH`] are cut (with a warning) so that nodes always come
//!    after their parent.
//! 2. **Transforms**: a node's local transform is T(position) · R(rotation) · S(scale) of its
//!    tracks (see [`super::tracks`]); cameras and spot lights look at their target node (local
//!    −Z towards the target, +Y up towards world +Z, then roll about the view axis). A mesh is
//!    drawn at T(−pivot) inside its node, as in lib3ds and assimp: the mesh's own child, so the
//!    node's children are not shifted by the pivot.
//! 3. **Meshes** in object space (see [`super::geometry`]).
//! 4. **Animation**: when any track has more than one key, every node is sampled at every key
//!    frame and at up to eight steps between keys (more for big rotations), and each property
//!    that changes becomes a channel.
//!
//! Consistency check used in the tests: evaluated at the file's current frame, a mesh node's
//! world transform times T(−pivot) equals its stored mesh matrix, so the scene reproduces the
//! stored vertices. The file stays in 3D Studio's Z-up space here; the loader converts.

mod bake;
mod cameras;
mod evaluate;
mod order;
mod placement;
mod plan;

use glam::{Mat4, Quat, Vec3};

use super::error::Warning;
use super::geometry::{ObjectMesh, object_meshes};
use super::model::ThreeDsFile;
pub use cameras::{CameraMotion, CameraSample, MAX_CAMERA_SAMPLES, camera_motions};
use evaluate::Evaluator;
use plan::Plan;

/// Deepest hierarchy kept; deeper nodes are attached to the root (Bevy propagates transforms
/// recursively, and no real scene nests this deep).
pub const MAX_DEPTH: usize = 256;

/// Rotation that takes 3D Studio's Z-up space to Bevy's Y-up: (x, y, z) → (x, z, −y), the
/// same rotation assimp applies to its root node.
pub const Z_UP_TO_Y_UP: Quat = Quat::from_xyzw(
    -core::f32::consts::FRAC_1_SQRT_2,
    0.0,
    0.0,
    core::f32::consts::FRAC_1_SQRT_2,
);

/// Translation, rotation and scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trs {
    /// Translation.
    pub translation: Vec3,
    /// Rotation.
    pub rotation: Quat,
    /// Scale.
    pub scale: Vec3,
}

impl Trs {
    /// No transformation.
    pub const IDENTITY: Self = Self {
        translation: Vec3::ZERO,
        rotation: Quat::IDENTITY,
        scale: Vec3::ONE,
    };

    /// The matrix T · R · S.
    pub fn matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }

    fn from_matrix(m: Mat4) -> Self {
        let (scale, rotation, translation) = m.to_scale_rotation_translation();
        Self {
            translation,
            rotation: rotation.normalize(),
            scale,
        }
    }
}

/// What a node carries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NodeContent {
    /// An object mesh, drawn at T(−pivot) inside the node.
    Mesh {
        /// Index into [`SceneGraph::meshes`].
        mesh: usize,
        /// Pivot point in object space.
        pivot: Vec3,
    },
    /// A camera; `object` indexes [`ThreeDsFile::objects`].
    Camera {
        /// The camera object.
        object: Option<usize>,
    },
    /// A light; `object` indexes [`ThreeDsFile::objects`].
    Light {
        /// The light object.
        object: Option<usize>,
    },
    /// A camera or spot-light target.
    Target,
    /// A dummy helper, or a node whose object is missing.
    Dummy,
}

/// One node of the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneNode {
    /// Name, unique in the graph (instances get `_inst_N`).
    pub name: String,
    /// Parent node; always before this node in [`SceneGraph::nodes`].
    pub parent: Option<usize>,
    /// Local transform at the graph's frame.
    pub transform: Trs,
    /// What the node carries.
    pub content: NodeContent,
    /// Hidden in the editor.
    pub hidden: bool,
}

/// Sampled animation of the whole scene.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Animation {
    /// Sample times in frames, increasing.
    pub frames: Vec<f32>,
    /// Channels of the nodes that move.
    pub channels: Vec<Channel>,
}

/// The sampled local transform of one node; properties that never change are `None`.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Index into [`SceneGraph::nodes`].
    pub node: usize,
    /// Translations at [`Animation::frames`].
    pub translation: Option<Vec<Vec3>>,
    /// Rotations at [`Animation::frames`], sign-continuous.
    pub rotation: Option<Vec<Quat>>,
    /// Scales at [`Animation::frames`].
    pub scale: Option<Vec<Vec3>>,
}

/// A `.3ds` file as a scene: nodes, meshes and animation, in 3D Studio's Z-up space.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SceneGraph {
    /// Nodes, every parent before its children.
    pub nodes: Vec<SceneNode>,
    /// Object meshes, one per mesh object of the file.
    pub meshes: Vec<ObjectMesh>,
    /// Animation, when the keyframer moves anything.
    pub animation: Option<Animation>,
    /// The frame [`SceneNode::transform`] was evaluated at.
    pub frame: f32,
    /// What was recovered from while building.
    pub warnings: Vec<Warning>,
}

impl SceneGraph {
    /// Builds the scene of `file` with node transforms at `frame`.
    ///
    /// ```
    /// use bevy_walkthrough::scene::three_ds::{parse, SceneGraph};
    /// # let bytes = bevy_walkthrough::scene::three_ds::test_file::cube_file();
    /// let file = parse(&bytes).unwrap();
    /// let scene = SceneGraph::build(&file, 0.0);
    /// assert_eq!(scene.meshes.len(), 1);
    /// ```
    pub fn build(file: &ThreeDsFile, frame: f32) -> Self {
        let mut warnings = Vec::new();
        let plan = Plan::new(file, &mut warnings);
        let meshes = object_meshes(file, |i, mesh| plan.mesh_basis(i, mesh), &mut warnings);
        let eval = Evaluator::new(&plan);
        let locals = eval.locals_at(frame);
        let nodes = plan
            .nodes
            .iter()
            .zip(locals)
            .map(|(n, transform)| SceneNode {
                name: n.name.clone(),
                parent: n.parent,
                transform,
                content: n.content,
                hidden: n.hidden,
            })
            .collect();
        let animation = eval.bake(&mut warnings);
        Self {
            nodes,
            meshes,
            animation,
            frame,
            warnings,
        }
    }

    /// World matrix of every node, in 3D Studio space.
    pub fn world_matrices(&self) -> Vec<Mat4> {
        world_matrices(
            self.nodes.iter().map(|n| n.parent),
            self.nodes.iter().map(|n| n.transform.matrix()),
        )
    }

    /// Axis-aligned bounds of every mesh vertex after all transforms and then `root`.
    pub fn bounds(&self, root: Mat4) -> Option<(Vec3, Vec3)> {
        let worlds = self.world_matrices();
        let mut bounds: Option<(Vec3, Vec3)> = None;
        for (node, world) in self.nodes.iter().zip(&worlds) {
            let NodeContent::Mesh { mesh, pivot } = node.content else {
                continue;
            };
            let m = root * *world * Mat4::from_translation(-pivot);
            for p in self.meshes[mesh]
                .primitives
                .iter()
                .flat_map(|p| &p.mesh.positions)
            {
                let q = m.transform_point3(*p);
                bounds = Some(match bounds {
                    Some((lo, hi)) => (lo.min(q), hi.max(q)),
                    None => (q, q),
                });
            }
        }
        bounds
    }
}

/// World matrices from parent links (parents first) and local matrices.
fn world_matrices(
    parents: impl IntoIterator<Item = Option<usize>>,
    locals: impl IntoIterator<Item = Mat4>,
) -> Vec<Mat4> {
    let mut out: Vec<Mat4> = Vec::new();
    for (parent, local) in parents.into_iter().zip(locals) {
        let world = match parent {
            Some(p) => out[p] * local,
            None => local,
        };
        out.push(world);
    }
    out
}
