//! Bone proxies: what the pointer picks when it reposes a character (paper III.E).
//!
//! Mesh picking ignores skinning (bevy#23378), so every bone of a [`Rig`] gets a proxy: a
//! capsule from the joint to its child, a child entity of the joint so it follows the
//! animated pose, drawn with a fully transparent material (invisible, yet seen by ray casts,
//! which skip hidden entities) and tinted by
//! [`highlight_proxies`](super::check::highlight_proxies): light blue under the pointer, yellow
//! when selected, red when its joint fails the plausibility check. A proxy edits its joint
//! (the bone's parent end): the bone swings about the joint. The pointer side (press, drag,
//! release) is [`pointer`](super::pointer).

use bevy::camera::primitives::MeshAabb;
use bevy::light::{NotShadowCaster, NotShadowReceiver};
use bevy::prelude::*;

use super::character::Rig;

/// A pickable stand-in for one bone.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct BoneProxy {
    /// The entity with the [`Rig`].
    pub rig: Entity,
    /// The joint a drag turns (the bone's parent end).
    pub joint: usize,
    /// The joint at the bone's other end.
    pub child: usize,
}

/// The materials of bone proxies.
#[derive(Resource, Debug, Clone, Reflect)]
#[reflect(Resource, Debug, Clone)]
pub struct ProxyMaterials {
    /// Fully transparent.
    pub hidden: Handle<StandardMaterial>,
    /// The bone under the pointer.
    pub hovered: Handle<StandardMaterial>,
    /// The selected bone.
    pub selected: Handle<StandardMaterial>,
    /// A bone whose joint fails the plausibility check.
    pub offending: Handle<StandardMaterial>,
}

impl FromWorld for ProxyMaterials {
    fn from_world(world: &mut World) -> Self {
        let mut materials = world.resource_mut::<Assets<StandardMaterial>>();
        let mut material = |color: Color| {
            materials.add(StandardMaterial {
                base_color: color,
                alpha_mode: AlphaMode::Blend,
                unlit: true,
                ..default()
            })
        };
        Self {
            hidden: material(Color::srgba(1.0, 1.0, 1.0, 0.0)),
            hovered: material(Color::srgba(0.3, 0.8, 1.0, 0.35)),
            selected: material(Color::srgba(1.0, 0.85, 0.1, 0.35)),
            offending: material(Color::srgba(1.0, 0.1, 0.1, 0.45)),
        }
    }
}

/// The bones of a rig worth a proxy: `(joint, child, offset in the joint's space)`.
pub fn proxy_bones(rig: &Rig) -> Vec<(usize, usize, Vec3)> {
    let size = rig.size();
    (0..rig.skeleton.len())
        .filter_map(|c| {
            let p = rig.skeleton.parent(c)?;
            let offset = rig.skeleton.joints()[c].rest.translation;
            (offset.length() > 0.01 * size).then_some((p, c, offset))
        })
        .collect()
}

/// A capsule along `offset`, its radius a quarter of the bone's length within 1.2–4 % of the
/// rig's size, with the transform that lays it along the bone.
fn proxy_shape(offset: Vec3, size: f32) -> (Capsule3d, Transform) {
    let length = offset.length();
    let radius = (0.25 * length).clamp(0.012 * size, 0.04 * size);
    let capsule = Capsule3d::new(radius, (length - radius).max(0.0));
    let transform = Transform {
        translation: offset * 0.5,
        rotation: Quat::from_rotation_arc(Vec3::Y, offset / length),
        ..default()
    };
    (capsule, transform)
}

/// Spawns the proxies of every rig that was added or changed (old proxies are despawned).
pub fn spawn_bone_proxies(
    mut commands: Commands,
    rigs: Query<(Entity, &Rig), Changed<Rig>>,
    existing: Query<(Entity, &BoneProxy)>,
    mut meshes: ResMut<Assets<Mesh>>,
    materials: Option<Res<ProxyMaterials>>,
) {
    for (entity, rig) in &rigs {
        for (proxy, _) in existing.iter().filter(|(_, p)| p.rig == entity) {
            commands.entity(proxy).try_despawn();
        }
        let size = rig.size();
        for (joint, child, offset) in proxy_bones(rig) {
            let (capsule, transform) = proxy_shape(offset, size);
            let mesh = Mesh::from(capsule);
            // Bounds up front, so ray casts find the proxy in apps without Bevy's
            // visibility systems too (headless).
            let bounds = mesh.compute_aabb();
            let mut proxy = commands.spawn((
                Name::new(format!("proxy {}", rig.joint_name(joint))),
                BoneProxy {
                    rig: entity,
                    joint,
                    child,
                },
                Mesh3d(meshes.add(mesh)),
                transform,
                Visibility::Inherited,
                NotShadowCaster,
                NotShadowReceiver,
                // A character's AutoLod is for its body, not for these helpers.
                crate::lod::NoAutoLod,
                ChildOf(rig.joints[joint]),
            ));
            if let Some(bounds) = bounds {
                proxy.insert(bounds);
            }
            if let Some(materials) = &materials {
                proxy.insert(MeshMaterial3d(materials.hidden.clone()));
            }
        }
    }
}
