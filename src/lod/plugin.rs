//! [`LodPlugin`]: put [`AutoLod`] on an entity with a [`Mesh3d`] (or on the root of a spawned
//! scene) and its LOD chain is built on the [`AsyncComputeTaskPool`], then spawned as children
//! that Bevy switches between with [`VisibilityRange`]s, cross-fading.
//!
//! Stages, one system each, in [`Update`] ([`LodSystems`]):
//! 1. **Propagate**: an [`AutoLod`] on an entity without a mesh (a glTF or `.3ds` scene root)
//!    is copied to every descendant with a [`Mesh3d`] once the scene has spawned.
//! 2. **Start**: once the mesh asset is loaded, it is read into [`MeshData`] and
//!    [`build_chain`] runs as a task (no frame hitch).
//! 3. **Finish**: a finished chain becomes mesh assets; level 0 stays on the entity, levels 1..
//!    are spawned as children carrying the same material, skin, morph targets and shadow
//!    and picking settings (`NotShadowCaster`, `NotShadowReceiver`, `Pickable`: a skinned body
//!    that ignores picking keeps ignoring it at every level); each gets the [`VisibilityRange`] in
//!    which its measured error covers at most [`AutoLod::pixel_error`] pixels ([`LodView`]
//!    gives the field of view and viewport height).
//! 4. **Stats**: [`LodStats`] reports progress and triangles drawn against full detail.
//!
//! And in [`PostUpdate`] ([`LodSystems::FollowMorphWeights`]), after the game has set them, the
//! levels of a morphing mesh take on its [`MeshMorphWeights`], so that they sway, blink or
//! talk with it.

use crate::film::FrameExact;
use bevy::app::AnimationSystems;
use bevy::camera::visibility::VisibilityRange;
use bevy::light::{NotShadowCaster, NotShadowReceiver};
use bevy::mesh::morph::MeshMorphWeights;
use bevy::mesh::skinning::SkinnedMesh;
use bevy::picking::Pickable;
use bevy::prelude::*;
use bevy::tasks::{AsyncComputeTaskPool, Task};

use super::chain::{ChainOptions, LodChain, build_chain, fade_bands};
use super::convert::carry_morph_targets;
use super::metrics::SampleOptions;
use crate::mesh::{MeshData, bevy_mesh, mesh_data};

// The kernel's chain settings, reflected as an opaque value (core/ stays free of Bevy).
bevy::reflect::impl_reflect_opaque!(
    (in bevy_walkthrough::lod::chain)
    crate::lod::chain::ChainOptions(Debug, Clone, PartialEq, Default)
);

/// Generates LODs for this mesh entity, or for every mesh below this scene root.
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_walkthrough::prelude::*;
///
/// fn spawn(mut commands: Commands, assets: Res<AssetServer>) {
///     commands.spawn((WorldAssetRoot(assets.load("models/jeep.3ds#Scene0")), AutoLod::default()));
/// }
/// ```
#[derive(Component, Debug, Clone, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, Clone, PartialEq)]
pub struct AutoLod {
    /// A level shows only while its measured error covers at most this many pixels.
    pub pixel_error: f32,
    /// Cross-fade width, relative to the switch distance (0: abrupt switches).
    pub fade: f32,
    /// How the chain is built.
    pub chain: ChainOptions,
}

impl Default for AutoLod {
    fn default() -> Self {
        Self {
            pixel_error: 1.0,
            fade: 0.1,
            chain: ChainOptions {
                measure: Some(SampleOptions {
                    threads: 1,
                    min_samples: 5_000,
                    ..SampleOptions::default()
                }),
                ..ChainOptions::default()
            },
        }
    }
}

/// The view the switch distances are computed for.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Resource, Default, Debug, Clone, PartialEq)]
pub struct LodView {
    /// Vertical field of view in radians (Bevy's default perspective camera: π/4).
    pub fov_y: f32,
    /// Viewport height in pixels.
    pub viewport_height: f32,
}

impl Default for LodView {
    fn default() -> Self {
        Self {
            fov_y: std::f32::consts::FRAC_PI_4,
            viewport_height: 1080.0,
        }
    }
}

/// Progress of LOD generation and the triangles drawn, updated every frame.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Eq, Default, Reflect)]
#[reflect(Resource, Default, Debug, Clone, PartialEq)]
pub struct LodStats {
    /// Chains being built.
    pub pending: usize,
    /// Entities whose LODs are in place.
    pub generated: usize,
    /// Entities whose mesh could not be simplified (see [`LodFailed`]).
    pub failed: usize,
    /// Triangles of the visible levels of LOD groups.
    pub drawn_triangles: usize,
    /// Triangles those groups would draw at full detail.
    pub full_triangles: usize,
}

/// The LOD levels of an entity with [`AutoLod`] (level 0 is the entity itself).
#[derive(Component, Debug, Clone, PartialEq, Reflect)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct LodGroup {
    /// The entity of each level, finest first.
    pub levels: Vec<Entity>,
    /// Triangles of each level.
    pub triangles: Vec<usize>,
    /// Measured error of each level in model units (symmetric Hausdorff to level 0).
    pub errors: Vec<f32>,
}

/// A generated level: a child of the entity carrying the [`LodGroup`].
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct LodMember {
    /// Index in the chain (1 and up).
    pub level: usize,
}

/// Why LODs could not be generated for this entity.
#[derive(Component, Debug, Clone, PartialEq, Eq, Reflect)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct LodFailed(pub String);

/// The chain being built for this entity. Not reflected: it holds the running async task
/// (runtime state, not reflectable).
#[derive(Component)]
pub struct LodTask(Task<Result<LodChain, String>>);

/// System sets of [`LodPlugin`].
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LodSystems {
    /// Propagates, starts and finishes chains, then updates [`LodStats`] (in [`Update`],
    /// after [`TexturingSystems::Animate`](crate::texturing::TexturingSystems::Animate): new
    /// levels start from this frame's morph weights).
    Generate,
    /// Copies each morphing mesh's [`MeshMorphWeights`] to its levels (in [`PostUpdate`],
    /// after Bevy's [`AnimationSystems`] wrote the weights and before transform propagation).
    FollowMorphWeights,
}

/// Automatic runtime LOD (paper III.F): see the module docs.
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_walkthrough::prelude::*;
///
/// fn spawn(mut commands: Commands, mut meshes: ResMut<Assets<Mesh>>) {
///     commands.spawn((Mesh3d(meshes.add(Sphere::new(1.0).mesh().ico(5).unwrap())), AutoLod::default()));
/// }
///
/// App::new().add_plugins((DefaultPlugins, LodPlugin)).add_systems(Startup, spawn).run();
/// ```
#[derive(Debug, Default, Clone, Copy)]
pub struct LodPlugin;

impl Plugin for LodPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<LodView>()
            .register_type::<NoAutoLod>()
            .init_resource::<LodStats>()
            .register_type::<AutoLod>()
            .register_type::<LodView>()
            .register_type::<LodStats>()
            .register_type::<LodGroup>()
            .register_type::<LodMember>()
            .register_type::<LodFailed>()
            .configure_sets(
                Update,
                LodSystems::Generate.after(crate::texturing::TexturingSystems::Animate),
            )
            .configure_sets(
                PostUpdate,
                LodSystems::FollowMorphWeights
                    .after(AnimationSystems)
                    .before(TransformSystems::Propagate),
            )
            .add_systems(
                Update,
                (propagate, start, finish, stats)
                    .chain()
                    .in_set(LodSystems::Generate),
            )
            .add_systems(
                PostUpdate,
                follow_morph_weights.in_set(LodSystems::FollowMorphWeights),
            );
    }
}

/// Keeps an [`AutoLod`] on an ancestor from reaching this mesh (helper meshes such as the
/// rig's bone proxies carry it). An `AutoLod` put on the mesh itself still applies.
#[derive(Component, Debug, Default, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Component, Default, Debug, Clone, PartialEq)]
pub struct NoAutoLod;

/// Copies [`AutoLod`] from mesh-less roots to their mesh descendants.
fn propagate(
    mut commands: Commands,
    roots: Query<(Entity, &AutoLod), Without<Mesh3d>>,
    children: Query<&Children>,
    meshes: Query<(), Unmarked>,
) {
    for (root, lod) in &roots {
        for e in children.iter_descendants(root) {
            if meshes.contains(e) {
                commands.entity(e).insert(lod.clone());
            }
        }
    }
}

/// Mesh entities that neither carry [`AutoLod`] nor are generated levels nor opted out.
type Unmarked = (
    With<Mesh3d>,
    Without<AutoLod>,
    Without<LodMember>,
    Without<NoAutoLod>,
);

/// Entities with nothing started yet.
type Idle = (Without<LodTask>, Without<LodGroup>, Without<LodFailed>);

/// Starts a chain task for every loaded mesh with [`AutoLod`].
fn start(
    mut commands: Commands,
    entities: Query<(Entity, &Mesh3d, &AutoLod), Idle>,
    meshes: Res<Assets<Mesh>>,
) {
    for (entity, mesh, lod) in &entities {
        let Some(mesh) = meshes.get(&mesh.0) else {
            continue;
        };
        let data: MeshData = match mesh_data(mesh) {
            Ok(d) => d,
            Err(e) => {
                commands.entity(entity).insert(LodFailed(e.to_string()));
                continue;
            }
        };
        let options = lod.chain;
        let task = AsyncComputeTaskPool::get()
            .spawn(async move { build_chain(&data, &options).map_err(|e| e.to_string()) });
        commands.entity(entity).insert(LodTask(task));
    }
}

/// An entity whose chain is being built, with what its levels copy.
type Running = (
    Entity,
    &'static mut LodTask,
    &'static AutoLod,
    &'static Mesh3d,
    Option<&'static MeshMaterial3d<StandardMaterial>>,
    Option<&'static SkinnedMesh>,
    Option<&'static MeshMorphWeights>,
    Has<NotShadowCaster>,
    Has<NotShadowReceiver>,
    Option<&'static Pickable>,
);

/// Turns finished chains into level entities.
fn finish(
    mut commands: Commands,
    mut tasks: Query<Running>,
    mut meshes: ResMut<Assets<Mesh>>,
    view: Res<LodView>,
    exact: Option<Res<FrameExact>>,
) {
    for (entity, mut task, lod, mesh, material, skin, morph, no_cast, no_receive, pickable) in
        &mut tasks
    {
        // Frame-exact recording waits: the levels appear a fixed frame after the mesh.
        let Some(result) = FrameExact::poll(exact.is_some(), &mut task.0) else {
            continue;
        };
        commands.entity(entity).remove::<LodTask>();
        let chain = match result {
            Ok(chain) => chain,
            Err(e) => {
                commands.entity(entity).insert(LodFailed(e));
                continue;
            }
        };
        let source = meshes.get(&mesh.0);
        let usage = source.map_or(default(), |m| m.asset_usage);
        let level_meshes: Vec<(Mesh, bool)> = chain
            .levels
            .iter()
            .skip(1)
            .map(|level| {
                let mut m = bevy_mesh(&level.mesh, usage);
                let morphs =
                    source.is_some_and(|s| carry_morph_targets(s, &mut m, &level.source_vertex));
                (m, morphs)
            })
            .collect();
        let distances =
            chain.transition_distances(lod.pixel_error, view.fov_y, view.viewport_height);
        let ranges = visibility_ranges(&distances, lod.fade);
        let mut group = LodGroup {
            levels: vec![entity],
            triangles: vec![chain.levels[0].triangles],
            errors: vec![0.0],
        };
        let levels = chain.levels.iter().skip(1).zip(level_meshes);
        for (i, (level, (level_mesh, morphs))) in (1..).zip(levels) {
            let handle = meshes.add(level_mesh);
            let mut child = commands.spawn((
                Mesh3d(handle),
                ranges[i].clone(),
                LodMember { level: i },
                ChildOf(entity),
            ));
            if let Some(m) = material {
                child.insert(m.clone());
            }
            if let Some(s) = skin {
                child.insert(s.clone());
            }
            if let Some(w) = morph.filter(|_| morphs) {
                child.insert(w.clone());
            }
            if no_cast {
                child.insert(NotShadowCaster);
            }
            if no_receive {
                child.insert(NotShadowReceiver);
            }
            if let Some(p) = pickable {
                child.insert(*p);
            }
            group.levels.push(child.id());
            group.triangles.push(level.triangles);
            group.errors.push(level.switch_error());
        }
        let mut root = commands.entity(entity);
        if chain.levels.len() > 1 {
            root.insert(ranges[0].clone());
        }
        root.insert(group);
    }
}

/// The visibility range of each level for switch distances `distances` (level 0 first, as
/// [`LodChain::transition_distances`] gives them) and a cross-fade of `fade` × the distance.
///
/// Level `i` fades in over `[dᵢ, dᵢ(1 + fade))` and out where level `i + 1` fades in; the last
/// never fades out. A level whose range would be shorter than its fade is skipped (its range
/// is empty) and the previous level stays until the next one.
///
/// ```
/// use bevy_walkthrough::lod::visibility_ranges;
/// let r = visibility_ranges(&[0.0, 10.0, 40.0], 0.1);
/// assert_eq!((r[0].start_margin.clone(), r[0].end_margin.clone()), (0.0..0.0, 10.0..11.0));
/// assert_eq!(r[1].end_margin, r[2].start_margin);
/// assert_eq!(r[2].end_margin.end, f32::MAX);
/// ```
pub fn visibility_ranges(distances: &[f32], fade: f32) -> Vec<VisibilityRange> {
    fade_bands(distances, fade)
        .into_iter()
        .map(|(start, end)| VisibilityRange {
            start_margin: start,
            end_margin: end,
            use_aabb: false,
        })
        .collect()
}

/// Gives the levels of every mesh whose [`MeshMorphWeights`] changed the same weights.
fn follow_morph_weights(
    sources: Query<(&MeshMorphWeights, &LodGroup), Changed<MeshMorphWeights>>,
    mut levels: Query<&mut MeshMorphWeights, (With<LodMember>, Without<LodGroup>)>,
) {
    for (weights, group) in &sources {
        for &e in group.levels.iter().skip(1) {
            let Ok(mut level) = levels.get_mut(e) else {
                continue;
            };
            match (&mut *level, weights) {
                (
                    MeshMorphWeights::Value { weights: to },
                    MeshMorphWeights::Value { weights: from },
                ) if to.len() == from.len() => {
                    to.copy_from_slice(from);
                }
                _ => *level = weights.clone(),
            }
        }
    }
}

/// Counts progress and the triangles drawn.
fn stats(
    mut stats: ResMut<LodStats>,
    pending: Query<(), With<LodTask>>,
    failed: Query<(), With<LodFailed>>,
    groups: Query<&LodGroup>,
    visible: Query<&ViewVisibility>,
) {
    let mut s = LodStats {
        pending: pending.iter().count(),
        failed: failed.iter().count(),
        ..default()
    };
    for group in &groups {
        s.generated += 1;
        let mut drawn = 0;
        let mut any = false;
        for (e, t) in group.levels.iter().zip(&group.triangles) {
            if visible.get(*e).is_ok_and(|v| v.get()) {
                drawn += t;
                any = true;
            }
        }
        if any {
            s.drawn_triangles += drawn;
            s.full_triangles += group.triangles[0];
        }
    }
    stats.set_if_neq(s);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_tile_the_distances_without_gaps() {
        let r = visibility_ranges(&[0.0, 5.0, 20.0, 80.0], 0.2);
        for w in r.windows(2) {
            assert_eq!(w[0].end_margin, w[1].start_margin);
            assert!(w[1].start_margin.end <= w[1].end_margin.start);
        }
        assert!(r[3].is_visible_at_all(1e9));
        assert!(r[0].is_visible_at_all(1.0) && !r[1].is_visible_at_all(1.0));
    }

    #[test]
    fn a_level_too_close_to_the_next_is_skipped() {
        // Level 1 would show over [10, 10.5) only: it is dropped, level 0 lasts until 10.5.
        let r = visibility_ranges(&[0.0, 10.0, 10.5, 50.0], 0.1);
        assert!(!r[1].is_visible_at_all(10.2));
        assert_eq!(r[0].end_margin, r[2].start_margin);
        assert!(r[0].is_visible_at_all(10.2));
    }

    #[test]
    fn a_zero_error_level_replaces_level_zero() {
        let r = visibility_ranges(&[0.0, 0.0], 0.1);
        assert!(!r[0].is_visible_at_all(0.0));
        assert!(r[1].is_visible_at_all(0.0) && r[1].is_visible_at_all(1e6));
    }
}
