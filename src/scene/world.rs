//! Builds the Bevy side of a [`SceneGraph`]: mesh assets, the animation clip and the scene
//! world with one entity per node, like `bevy_gltf` does.
//!
//! Layout of the spawned world: a root entity (the file name, carrying the Z-up → Y-up
//! rotation and the `AnimationPlayer`), then one entity per node with its local transform and
//! `Name`; a mesh node has one child per primitive at T(−pivot) with `Mesh3d` and
//! `MeshMaterial3d`. Animated nodes carry `AnimationTargetId` and `AnimatedBy`.

use crate::mesh::bevy_mesh;
use bevy::animation::{AnimatedBy, AnimationTargetId, animated_field};
use bevy::asset::{LoadContext, RenderAssetUsages};
use bevy::math::curve::UnevenSampleAutoCurve;
use bevy::prelude::*;

use super::label::ThreeDsAssetLabel;
use super::loader::{ThreeDsAutoplay, ThreeDsCamera, ThreeDsLoaderSettings};
use super::three_ds::{NodeContent, ObjectKind, Primitive, SceneGraph, ThreeDsFile, Z_UP_TO_Y_UP};

/// Adds every primitive as `Mesh{i}/Primitive{j}`.
pub(super) fn build_meshes(
    load_context: &mut LoadContext,
    graph: &SceneGraph,
) -> Vec<Vec<Handle<Mesh>>> {
    graph
        .meshes
        .iter()
        .enumerate()
        .map(|(m, object)| {
            object
                .primitives
                .iter()
                .enumerate()
                .map(|(p, prim)| {
                    let label = ThreeDsAssetLabel::Primitive {
                        mesh: m,
                        primitive: p,
                    };
                    load_context.add_labeled_asset(label.to_string(), primitive_mesh(prim))
                })
                .collect()
        })
        .collect()
}

/// A primitive as a triangle-list `Mesh` with positions, normals and, when present, UVs.
pub fn primitive_mesh(prim: &Primitive) -> Mesh {
    bevy_mesh(&prim.mesh, RenderAssetUsages::default())
}

/// The baked animation as a clip, times in seconds at `fps` frames per second.
pub(super) fn build_clip(
    graph: &SceneGraph,
    fps: f32,
    warnings: &mut Vec<String>,
) -> Option<AnimationClip> {
    let animation = graph.animation.as_ref()?;
    let fps = if fps > 0.0 && fps.is_finite() {
        fps
    } else {
        30.0
    };
    let times: Vec<f32> = animation.frames.iter().map(|f| f / fps).collect();
    let paths = target_ids(graph);
    let mut clip = AnimationClip::default();
    for channel in &animation.channels {
        let target = paths[channel.node];
        let mut add = |ok: bool| {
            if !ok {
                warnings.push(format!(
                    "node {:?}: animation curve could not be built",
                    graph.nodes[channel.node].name
                ));
            }
        };
        if let Some(v) = &channel.translation {
            let curve = UnevenSampleAutoCurve::new(times.iter().copied().zip(v.iter().copied()));
            add(curve.is_ok());
            if let Ok(curve) = curve {
                clip.add_curve_to_target(
                    target,
                    AnimatableCurve::new(animated_field!(Transform::translation), curve),
                );
            }
        }
        if let Some(v) = &channel.rotation {
            let curve = UnevenSampleAutoCurve::new(times.iter().copied().zip(v.iter().copied()));
            add(curve.is_ok());
            if let Ok(curve) = curve {
                clip.add_curve_to_target(
                    target,
                    AnimatableCurve::new(animated_field!(Transform::rotation), curve),
                );
            }
        }
        if let Some(v) = &channel.scale {
            let curve = UnevenSampleAutoCurve::new(times.iter().copied().zip(v.iter().copied()));
            add(curve.is_ok());
            if let Ok(curve) = curve {
                clip.add_curve_to_target(
                    target,
                    AnimatableCurve::new(animated_field!(Transform::scale), curve),
                );
            }
        }
    }
    Some(clip)
}

/// The animation target id of every node: the names from the scene root down.
fn target_ids(graph: &SceneGraph) -> Vec<AnimationTargetId> {
    let mut paths: Vec<Vec<Name>> = Vec::with_capacity(graph.nodes.len());
    for node in &graph.nodes {
        let mut path = node.parent.map_or_else(Vec::new, |p| paths[p].clone());
        path.push(Name::new(node.name.clone()));
        paths.push(path);
    }
    paths
        .iter()
        .map(|p| AnimationTargetId::from_names(p.iter()))
        .collect()
}

/// Handles and settings [`build_world`] needs.
pub(super) struct WorldParts<'a> {
    pub root_name: String,
    pub meshes: &'a [Vec<Handle<Mesh>>],
    pub materials: &'a [Handle<StandardMaterial>],
    pub default_material: &'a Handle<StandardMaterial>,
    pub animation: Option<(Handle<AnimationGraph>, AnimationNodeIndex)>,
    pub settings: &'a ThreeDsLoaderSettings,
}

/// The scene world: root, node entities and primitive entities.
pub(super) fn build_world(file: &ThreeDsFile, graph: &SceneGraph, parts: &WorldParts) -> World {
    let mut world = World::default();
    let settings = parts.settings;
    let mut root_transform = Transform::IDENTITY;
    if settings.convert_z_up {
        root_transform.rotation = Z_UP_TO_Y_UP;
    }
    if settings.apply_master_scale {
        root_transform.scale = Vec3::splat(file.master_scale);
    }
    let root = world
        .spawn((
            root_transform,
            Visibility::default(),
            Name::new(parts.root_name.clone()),
        ))
        .id();
    if let Some((graph_handle, node)) = &parts.animation {
        world.entity_mut(root).insert((
            AnimationPlayer::default(),
            AnimationGraphHandle(graph_handle.clone()),
        ));
        if settings.autoplay {
            world.entity_mut(root).insert(ThreeDsAutoplay(*node));
        }
    }
    let animated: Vec<bool> = animated_nodes(graph);
    let targets = target_ids(graph);
    let mut entities: Vec<Entity> = Vec::with_capacity(graph.nodes.len());
    for (i, node) in graph.nodes.iter().enumerate() {
        let parent = node.parent.map_or(root, |p| entities[p]);
        let t = node.transform;
        let visibility = if node.hidden {
            Visibility::Hidden
        } else {
            Visibility::Inherited
        };
        let transform = Transform {
            translation: t.translation,
            rotation: t.rotation,
            scale: t.scale,
        };
        let entity = world
            .spawn((
                transform,
                visibility,
                Name::new(node.name.clone()),
                ChildOf(parent),
            ))
            .id();
        if animated[i] {
            world
                .entity_mut(entity)
                .insert((targets[i], AnimatedBy(root)));
        }
        add_content(&mut world, entity, file, graph, node.content, parts);
        entities.push(entity);
    }
    world
}

/// Which nodes an animation channel drives.
fn animated_nodes(graph: &SceneGraph) -> Vec<bool> {
    let mut out = vec![false; graph.nodes.len()];
    for channel in graph.animation.iter().flat_map(|a| &a.channels) {
        out[channel.node] = true;
    }
    out
}

fn add_content(
    world: &mut World,
    entity: Entity,
    file: &ThreeDsFile,
    graph: &SceneGraph,
    content: NodeContent,
    parts: &WorldParts,
) {
    match content {
        NodeContent::Mesh { mesh, pivot } => {
            for (p, prim) in graph.meshes[mesh].primitives.iter().enumerate() {
                let material = prim
                    .material
                    .and_then(|m| parts.materials.get(m))
                    .unwrap_or(parts.default_material);
                world.spawn((
                    Mesh3d(parts.meshes[mesh][p].clone()),
                    MeshMaterial3d(material.clone()),
                    Transform::from_translation(-pivot),
                    Visibility::Inherited,
                    Name::new(format!("{}.{}", graph.meshes[mesh].name, p)),
                    ChildOf(entity),
                ));
            }
        }
        NodeContent::Camera { object } if parts.settings.load_cameras => {
            let camera = object.and_then(|o| match &file.objects[o].kind {
                ObjectKind::Camera(c) => Some(*c),
                _ => None,
            });
            let horizontal = camera.map_or(45f32.to_radians(), |c| c.horizontal_fov());
            world.entity_mut(entity).insert(ThreeDsCamera {
                horizontal_fov: horizontal,
                vertical_fov: 2.0 * ((horizontal * 0.5).tan() * 0.75).atan(),
                ranges: camera.and_then(|c| c.ranges).map(|(n, f)| Vec2::new(n, f)),
            });
        }
        NodeContent::Light { object: Some(o) } if parts.settings.load_lights => {
            let ObjectKind::Light(light) = &file.objects[o].kind else {
                return;
            };
            if light.off {
                return;
            }
            let [r, g, b] = light.color;
            let color = Color::srgb(r, g, b);
            let intensity = parts.settings.light_lumens * light.multiplier.max(0.0);
            let range = if light.attenuate {
                light.outer_range.unwrap_or(1000.0)
            } else {
                1.0e4
            };
            match light.spot {
                Some(spot) => world.entity_mut(entity).insert(SpotLight {
                    color,
                    intensity,
                    range,
                    outer_angle: (spot.falloff_degrees.to_radians() * 0.5)
                        .clamp(0.0, core::f32::consts::FRAC_PI_2),
                    inner_angle: (spot.hotspot_degrees.to_radians() * 0.5)
                        .clamp(0.0, core::f32::consts::FRAC_PI_2),
                    shadow_maps_enabled: true,
                    ..default()
                }),
                None => world.entity_mut(entity).insert(PointLight {
                    color,
                    intensity,
                    range,
                    ..default()
                }),
            };
        }
        _ => {}
    }
}
