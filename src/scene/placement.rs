//! Places any spawned scene (`.3ds`, glTF or other `WorldAsset`) by its bounding box: the
//! paper's glScalef (fit to a size), glRotatef (turn to a direction) and glTranslatef (move to
//! a position), applied once the instance is ready (paper III.B c–f).
//!
//! Add [`Placement`] next to a `WorldAssetRoot`. When the instance is spawned and its meshes
//! are loaded, the bounding box of every mesh vertex under it is measured in the entity's own
//! space, and the instance's top-level entities are transformed so that the box is scaled to
//! fit, rotated, and its anchor point moved to the given position. The entity's own
//! `Transform` is left alone, so it still moves the placed model as a whole. The result is
//! recorded in [`Placed`] and announced with a [`ScenePlaced`] event.
//!
//! Many instances of one asset share its mesh and material handles, the display-list
//! equivalent of the paper: spawning a file twice uploads its meshes once.

use bevy::prelude::*;
use bevy::world_serialization::WorldInstanceReady;

/// How to scale a scene to a size (the paper's glScalef step).
#[derive(Debug, Clone, Copy, PartialEq, Reflect)]
pub enum Fit {
    /// Keep the size as loaded.
    None,
    /// Scale uniformly so that the box fits inside this size (zero components are ignored).
    Within(Vec3),
    /// Scale uniformly so that the box is this tall (along Y).
    Height(f32),
    /// Scale each axis so that the box has exactly this size (zero components are kept).
    Stretch(Vec3),
}

/// Which point of the bounding box lands on [`Placement::translation`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Reflect, Default)]
pub enum Anchor {
    /// The model's own origin.
    Origin,
    /// The centre of the bottom face of the box: the model stands on the position.
    #[default]
    BottomCenter,
    /// The centre of the box.
    Center,
}

/// Places the scene spawned on this entity by its bounding box.
///
/// ```
/// # use bevy::prelude::*;
/// # use bevy_walkthrough::scene::placement::{Placement, Fit};
/// // A 2 m tall model, turned to face +X, standing at (5, 0, 3).
/// let placement = Placement::new(Fit::Height(2.0))
///     .rotated(Quat::from_rotation_y(std::f32::consts::FRAC_PI_2))
///     .at(Vec3::new(5.0, 0.0, 3.0));
/// assert_eq!(placement.translation, Vec3::new(5.0, 0.0, 3.0));
/// ```
#[derive(Component, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct Placement {
    /// Scale to a size.
    pub fit: Fit,
    /// Rotation applied after scaling, about the anchor.
    pub rotation: Quat,
    /// Where the anchor ends up, in the entity's space.
    pub translation: Vec3,
    /// Which point of the box is placed.
    pub anchor: Anchor,
}

impl Placement {
    /// A placement that fits the scene and stands it at the origin.
    pub fn new(fit: Fit) -> Self {
        Self {
            fit,
            rotation: Quat::IDENTITY,
            translation: Vec3::ZERO,
            anchor: Anchor::BottomCenter,
        }
    }

    /// With this rotation.
    pub fn rotated(mut self, rotation: Quat) -> Self {
        self.rotation = rotation;
        self
    }

    /// With the anchor at this position.
    pub fn at(mut self, translation: Vec3) -> Self {
        self.translation = translation;
        self
    }

    /// With this anchor.
    pub fn anchored(mut self, anchor: Anchor) -> Self {
        self.anchor = anchor;
        self
    }

    /// The transform taking a box `(min, max)` to its placed position.
    ///
    /// ```
    /// # use bevy::prelude::*;
    /// # use bevy_walkthrough::scene::placement::{Placement, Fit};
    /// let m = Placement::new(Fit::Within(Vec3::splat(1.0))).matrix(Vec3::ZERO, Vec3::new(4.0, 2.0, 2.0));
    /// // The 4-long box is scaled by 1/4 and stands on the origin.
    /// assert!(m.transform_point3(Vec3::new(2.0, 0.0, 1.0)).abs_diff_eq(Vec3::ZERO, 1e-6));
    /// assert!(m.transform_point3(Vec3::new(4.0, 2.0, 2.0)).abs_diff_eq(Vec3::new(0.5, 0.5, 0.25), 1e-6));
    /// ```
    pub fn matrix(&self, min: Vec3, max: Vec3) -> Mat4 {
        let size = max - min;
        let scale = match self.fit {
            Fit::None => Vec3::ONE,
            Fit::Within(target) => {
                let ratios = [0, 1, 2]
                    .into_iter()
                    .filter(|&a| target[a] > 0.0 && size[a] > 0.0)
                    .map(|a| target[a] / size[a]);
                Vec3::splat(ratios.fold(f32::INFINITY, f32::min))
                    .map(|s| if s.is_finite() { s } else { 1.0 })
            }
            Fit::Height(h) if size.y > 0.0 && h > 0.0 => Vec3::splat(h / size.y),
            Fit::Height(_) => Vec3::ONE,
            Fit::Stretch(target) => Vec3::new(
                ratio(target.x, size.x),
                ratio(target.y, size.y),
                ratio(target.z, size.z),
            ),
        };
        let anchor = match self.anchor {
            Anchor::Origin => Vec3::ZERO,
            Anchor::BottomCenter => Vec3::new((min.x + max.x) * 0.5, min.y, (min.z + max.z) * 0.5),
            Anchor::Center => (min + max) * 0.5,
        };
        Mat4::from_translation(self.translation)
            * Mat4::from_quat(self.rotation)
            * Mat4::from_scale(scale)
            * Mat4::from_translation(-anchor)
    }
}

fn ratio(target: f32, size: f32) -> f32 {
    if target > 0.0 && size > 0.0 {
        target / size
    } else {
        1.0
    }
}

/// What a [`Placement`] did, once applied.
#[derive(Component, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct Placed {
    /// Bounding box of the scene as spawned, in the entity's space.
    pub min: Vec3,
    /// See [`Placed::min`].
    pub max: Vec3,
    /// The matrix applied to the instance's top-level entities.
    pub applied: Mat4,
    /// The placement this was computed from.
    pub placement: Placement,
}

/// A scene was placed: its box and the matrix applied are in the entity's [`Placed`].
#[derive(EntityEvent, Debug, Clone, Copy)]
pub struct ScenePlaced {
    /// The entity with the [`Placement`].
    pub entity: Entity,
}

/// Waiting for meshes before a placement can be measured.
#[derive(Component, Debug, Default)]
pub(crate) struct PlacementPending;

/// Marks placements whose instance became ready.
pub(crate) fn mark_ready(
    ready: On<WorldInstanceReady>,
    placements: Query<(), With<Placement>>,
    mut commands: Commands,
) {
    if placements.contains(ready.entity) {
        commands.entity(ready.entity).insert(PlacementPending);
    }
}

/// Marks placements whose settings changed after they were applied.
pub(crate) fn mark_changed(
    changed: Query<(Entity, &Placement, &Placed), Changed<Placement>>,
    mut commands: Commands,
) {
    for (entity, placement, placed) in &changed {
        if *placement != placed.placement {
            commands.entity(entity).insert(PlacementPending);
        }
    }
}

/// Measures and places every pending instance whose meshes are all loaded.
pub(crate) fn apply_placements(
    pending: Query<(Entity, &Placement, Option<&Placed>), With<PlacementPending>>,
    children: Query<&Children>,
    mut transforms: Query<&mut Transform>,
    meshes_of: Query<&Mesh3d>,
    meshes: Res<Assets<Mesh>>,
    mut commands: Commands,
) {
    for (entity, placement, placed) in &pending {
        let top: Vec<Entity> = children
            .get(entity)
            .map(|c| c.iter().collect())
            .unwrap_or_default();
        let undo = placed.map_or(Mat4::IDENTITY, |p| p.applied.inverse());
        let Some((min, max)) = measure(&top, undo, &children, &transforms, &meshes_of, &meshes)
        else {
            continue;
        };
        let applied = placement.matrix(min, max);
        for &child in &top {
            if let Ok(mut t) = transforms.get_mut(child) {
                *t = Transform::from_matrix(applied * undo * t.to_matrix());
            }
        }
        commands
            .entity(entity)
            .remove::<PlacementPending>()
            .insert(Placed {
                min,
                max,
                applied,
                placement: *placement,
            })
            .trigger(|entity| ScenePlaced { entity });
    }
}

/// The box of every mesh vertex under `top`, with `pre` applied to the top-level transforms;
/// `None` while a mesh is not loaded.
fn measure(
    top: &[Entity],
    pre: Mat4,
    children: &Query<&Children>,
    transforms: &Query<&mut Transform>,
    meshes_of: &Query<&Mesh3d>,
    meshes: &Assets<Mesh>,
) -> Option<(Vec3, Vec3)> {
    let mut stack: Vec<(Entity, Mat4)> = top
        .iter()
        .map(|&e| {
            (
                e,
                pre * transforms.get(e).map_or(Mat4::IDENTITY, |t| t.to_matrix()),
            )
        })
        .collect();
    let mut bounds: Option<(Vec3, Vec3)> = None;
    while let Some((entity, world)) = stack.pop() {
        if let Ok(handle) = meshes_of.get(entity) {
            let mesh = meshes.get(&handle.0)?;
            for p in mesh_positions(mesh) {
                let q = world.transform_point3(p);
                bounds = Some(bounds.map_or((q, q), |(lo, hi)| (lo.min(q), hi.max(q))));
            }
        }
        for child in children.get(entity).into_iter().flatten() {
            let local = transforms
                .get(*child)
                .map_or(Mat4::IDENTITY, |t| t.to_matrix());
            stack.push((*child, world * local));
        }
    }
    // An instance with no meshes at all is placed by its origin.
    Some(bounds.unwrap_or((Vec3::ZERO, Vec3::ZERO)))
}

fn mesh_positions(mesh: &Mesh) -> impl Iterator<Item = Vec3> + '_ {
    mesh.attribute(Mesh::ATTRIBUTE_POSITION)
        .and_then(|a| a.as_float3())
        .into_iter()
        .flatten()
        .map(|p| Vec3::from_array(*p))
}
