//! Stage 1, nodes: the node list with names, parents and where each transform comes from.

use std::collections::HashMap;

use glam::{Mat4, Vec3};

use super::super::error::Warning;
use super::super::model::{Keyframer, NodeKind, ObjectKind, ThreeDsFile, TriMesh};
use super::order::hierarchy_order;
use super::placement::{decomposes, stored_placement};
use super::{NodeContent, Trs};

/// Where a node's transform comes from.
#[derive(Debug, Clone, Copy)]
pub(super) enum Source {
    /// Fixed transform (objects without a keyframer node).
    Fixed(Trs),
    /// The tracks of keyframer node `kf`; values missing from the tracks come from `rest`.
    Tracks { kf: usize, rest: Trs },
    /// A camera or spot at its own position, looking at `target`, rolled by `roll_degrees`.
    LookAt {
        kf: Option<usize>,
        position: Vec3,
        roll_degrees: f32,
        target: Target,
    },
}

#[derive(Debug, Clone, Copy)]
pub(super) enum Target {
    /// A scene node (by index) carries the target.
    Node(usize),
    /// A fixed world position.
    Point(Vec3),
}

#[derive(Debug, Clone)]
pub(super) struct PlannedNode {
    pub(super) name: String,
    pub(super) parent: Option<usize>,
    pub(super) content: NodeContent,
    pub(super) hidden: bool,
    pub(super) source: Source,
}

/// The node list before evaluation: names, hierarchy and transform sources.
pub(super) struct Plan<'a> {
    pub(super) nodes: Vec<PlannedNode>,
    pub(super) keyframer: Option<&'a Keyframer>,
    /// The first object of each name (keyframer nodes refer to objects by name).
    object_by_name: HashMap<&'a str, usize>,
    /// Mesh index of each object, for mesh objects.
    mesh_of_object: Vec<Option<usize>>,
    /// Object index of each mesh.
    object_of_mesh: Vec<usize>,
    /// Objects a keyframer node places.
    claimed: Vec<bool>,
}

impl<'a> Plan<'a> {
    pub(super) fn new(file: &'a ThreeDsFile, warnings: &mut Vec<Warning>) -> Self {
        let keyframer = file.keyframer.as_ref().filter(|kf| !kf.nodes.is_empty());
        let mut object_by_name = HashMap::new();
        for (i, o) in file.objects.iter().enumerate() {
            object_by_name.entry(o.name.as_str()).or_insert(i);
        }
        let mut meshes = 0;
        let mesh_of_object = file
            .objects
            .iter()
            .map(|o| {
                matches!(o.kind, ObjectKind::Mesh(_)).then(|| {
                    meshes += 1;
                    meshes - 1
                })
            })
            .collect();
        let object_of_mesh = (0..file.objects.len())
            .filter(|&o| matches!(file.objects[o].kind, ObjectKind::Mesh(_)))
            .collect();
        let mut plan = Self {
            nodes: Vec::new(),
            keyframer,
            object_by_name,
            mesh_of_object,
            object_of_mesh,
            claimed: vec![false; file.objects.len()],
        };
        if let Some(kf) = keyframer {
            plan.add_keyframer_nodes(file, kf, warnings);
        }
        plan.add_unplaced_objects(file);
        plan.make_names_unique();
        plan
    }

    /// Whether mesh `i` is placed by a keyframer node.
    fn keyframed(&self, mesh: usize) -> bool {
        self.object_of_mesh
            .get(mesh)
            .is_some_and(|&o| self.claimed[o])
    }

    /// The matrix taking mesh `i` out of world space: its mesh matrix when a node (or the
    /// matrix itself) will put it back, identity otherwise.
    pub(super) fn mesh_basis(&self, i: usize, mesh: &TriMesh) -> Mat4 {
        if self.keyframed(i) || decomposes(mesh.matrix) {
            mesh.matrix
        } else {
            Mat4::IDENTITY
        }
    }

    fn add_keyframer_nodes(
        &mut self,
        file: &ThreeDsFile,
        kf: &Keyframer,
        warnings: &mut Vec<Warning>,
    ) {
        let order = hierarchy_order(kf, warnings);
        let mut scene_index = vec![None; kf.nodes.len()];
        for &(k, parent_kf) in &order {
            let node = &kf.nodes[k];
            let object = self.object_by_name.get(node.name.as_str()).copied();
            let kind = object.map(|o| &file.objects[o].kind);
            let content = match (node.kind, kind) {
                (NodeKind::Object, Some(ObjectKind::Mesh(_))) => {
                    let o = object.unwrap_or_default();
                    self.claimed[o] = true;
                    let mesh = self.mesh_of_object[o].unwrap_or_default();
                    NodeContent::Mesh {
                        mesh,
                        pivot: node.pivot,
                    }
                }
                (NodeKind::Object, _) => NodeContent::Dummy,
                (NodeKind::Camera, _) => {
                    object.inspect(|&o| self.claimed[o] = true);
                    NodeContent::Camera { object }
                }
                (NodeKind::Light | NodeKind::Spot, _) => {
                    object.inspect(|&o| self.claimed[o] = true);
                    NodeContent::Light { object }
                }
                (NodeKind::CameraTarget | NodeKind::LightTarget, _) => NodeContent::Target,
                (NodeKind::Ambient, _) => continue,
            };
            let name = match node.kind {
                NodeKind::CameraTarget | NodeKind::LightTarget => format!("{}.Target", node.name),
                _ => node.display_name().to_string(),
            };
            let parent = parent_kf.and_then(|p| scene_index[p]);
            let rest = if parent.is_none() {
                object.map_or(Trs::IDENTITY, |o| stored_placement(&file.objects[o].kind))
            } else {
                Trs::IDENTITY
            };
            scene_index[k] = Some(self.nodes.len());
            self.nodes.push(PlannedNode {
                name,
                parent,
                content,
                hidden: object.is_some_and(|o| file.objects[o].hidden),
                source: Source::Tracks { kf: k, rest },
            });
        }
        self.attach_look_at_targets(file, kf, &scene_index);
    }

    /// Cameras and spots look at the target node of the same name, or the stored target.
    fn attach_look_at_targets(
        &mut self,
        file: &ThreeDsFile,
        kf: &Keyframer,
        scene_index: &[Option<usize>],
    ) {
        let mut targets: HashMap<(&str, bool), usize> = HashMap::new();
        for (t, node) in kf.nodes.iter().enumerate() {
            let is_camera = match node.kind {
                NodeKind::CameraTarget => true,
                NodeKind::LightTarget => false,
                _ => continue,
            };
            targets.entry((node.name.as_str(), is_camera)).or_insert(t);
        }
        for i in 0..self.nodes.len() {
            let Source::Tracks { kf: k, .. } = self.nodes[i].source else {
                continue;
            };
            let node = &kf.nodes[k];
            let is_camera = match node.kind {
                NodeKind::Camera => true,
                NodeKind::Spot => false,
                _ => continue,
            };
            let object = self
                .object_by_name
                .get(node.name.as_str())
                .map(|&o| &file.objects[o]);
            let (position, stored_target, roll) = match object.map(|o| &o.kind) {
                Some(ObjectKind::Camera(c)) => (c.position, c.target, c.roll_degrees),
                Some(ObjectKind::Light(l)) => (
                    l.position,
                    l.spot.map_or(l.position - Vec3::Z, |s| s.target),
                    0.0,
                ),
                _ => (Vec3::ZERO, Vec3::NEG_Y, 0.0),
            };
            let target = targets
                .get(&(node.name.as_str(), is_camera))
                .and_then(|&t| scene_index[t])
                .map_or(Target::Point(stored_target), Target::Node);
            self.nodes[i].source = Source::LookAt {
                kf: Some(k),
                position,
                roll_degrees: roll,
                target,
            };
        }
    }

    /// Objects the keyframer does not place (or files without one) become root nodes.
    fn add_unplaced_objects(&mut self, file: &ThreeDsFile) {
        for (o, object) in file.objects.iter().enumerate() {
            if self.claimed[o] {
                continue;
            }
            let (content, source) = match &object.kind {
                ObjectKind::Mesh(_) => {
                    let mesh = self.mesh_of_object[o].unwrap_or_default();
                    let content = NodeContent::Mesh {
                        mesh,
                        pivot: Vec3::ZERO,
                    };
                    (content, Source::Fixed(stored_placement(&object.kind)))
                }
                ObjectKind::Camera(c) => (
                    NodeContent::Camera { object: Some(o) },
                    Source::LookAt {
                        kf: None,
                        position: c.position,
                        roll_degrees: c.roll_degrees,
                        target: Target::Point(c.target),
                    },
                ),
                ObjectKind::Light(l) => {
                    let source = match l.spot {
                        Some(s) => Source::LookAt {
                            kf: None,
                            position: l.position,
                            roll_degrees: 0.0,
                            target: Target::Point(s.target),
                        },
                        None => Source::Fixed(stored_placement(&object.kind)),
                    };
                    (NodeContent::Light { object: Some(o) }, source)
                }
                ObjectKind::Empty => (NodeContent::Dummy, Source::Fixed(Trs::IDENTITY)),
            };
            self.nodes.push(PlannedNode {
                name: object.name.clone(),
                parent: None,
                content,
                hidden: object.hidden,
                source,
            });
        }
    }

    fn make_names_unique(&mut self) {
        let mut seen: HashMap<String, usize> = HashMap::new();
        for node in &mut self.nodes {
            let count = seen.entry(node.name.clone()).or_insert(0);
            *count += 1;
            if *count > 1 {
                node.name = format!("{}_inst_{}", node.name, count);
            }
        }
    }
}
