//! The nav map of a scene (paper III.G: the scene model "regarded as a complete map"): the
//! world-space triangles of meshes marked [`RoamGround`] and [`RoamObstacle`], rasterised
//! into a [`NavGrid`](super::navgrid::NavGrid) per agent radius, each with its [`Hierarchy`]
//! planner (the kernel's [`layers`](super::layers)).
//!
//! Stages, every frame in [`RoamSystems::Map`](super::RoamSystems::Map):
//! 1. **Scan.** For each marked entity, the meshes on it and under it (`Mesh3d`, so scene
//!    children spawned later count too; generated LOD levels, `LodMember`, do not: they
//!    repeat a mesh already listed) are listed with their mesh asset and world
//!    transform (the `Transform`s up the hierarchy, so a mesh counts where it is in the
//!    frame it is spawned or moved); a marked entity whose list changed has its triangles
//!    read again (`TriangleList` meshes: world transform × positions, by the indices).
//! 2. **Full build** (ground changed, settings changed, an agent radius with no grid yet): a
//!    task on the `AsyncComputeTaskPool` rasterises one grid per radius class and builds its
//!    hierarchy; the map switches to the result when it is done.
//! 3. **Local rebuild** (only obstacles changed): on the main thread every grid
//!    re-rasterises just the dirty rectangle (the old and new footprints grown by the
//!    inflation), so agents see the obstacle at once; `Hierarchy::apply` then runs as a task
//!    and replaces the planner when done. Until then a [`Layer`] is not
//!    [settled](Layer::is_settled) and plans are checked against the new grid.
//!
//! One task runs at a time; changes that arrive meanwhile are queued.

use std::collections::BTreeMap;
use std::hash::BuildHasher;
use std::sync::Arc;
use std::time::Instant;

use crate::film::FrameExact;
use bevy::ecs::system::SystemParam;
use bevy::math::Affine3A;
use bevy::platform::hash::FixedHasher;
use bevy::prelude::*;
use bevy::tasks::{AsyncComputeTaskPool, Task};

use super::agent::{Roam, RoamStats};
use super::hierarchy::{Hierarchy, PlanMode};
use super::layers::{Layer, build_layers, radius_class, radius_classes};
use super::navgrid::{NavGridSettings, Triangle};
use super::plugin::RoamSettings;
use crate::lod::LodMember;
use crate::mesh::mesh_positions;

/// Marks walkable ground: this entity's mesh and every mesh under it.
#[derive(Component, Debug, Default, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Component, Default, Debug, Clone, PartialEq)]
pub struct RoamGround;

/// Marks an obstacle: this entity's mesh and every mesh under it. Moving it rebuilds only
/// the cells around its old and new footprints.
#[derive(Component, Debug, Default, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Component, Default, Debug, Clone, PartialEq)]
pub struct RoamObstacle;

/// Figures of the nav map, for the walkthrough panel ([`RoamStats::map`]).
#[derive(Debug, Clone, Default, PartialEq, Reflect)]
#[reflect(Default, Debug, Clone, PartialEq)]
pub struct MapStats {
    /// Full builds finished.
    pub full_builds: u64,
    /// Local (obstacle) rebuilds of the planners finished.
    pub local_rebuilds: u64,
    /// Wall time of the last full build (all layers), off the main thread.
    pub last_build_ms: f32,
    /// Wall time of the last planner update after an obstacle moved.
    pub last_local_ms: f32,
    /// Grid size of the first layer, in cells.
    pub width: u32,
    /// Grid size of the first layer, in cells.
    pub height: u32,
    /// Side of a cell.
    pub cell_size: f32,
    /// Blocked cells of the first layer.
    pub blocked: usize,
    /// Regions of the first layer's tree.
    pub regions: usize,
    /// Border nodes of the first layer.
    pub nodes: usize,
    /// How the first layer answers queries.
    pub mode: Option<PlanMode>,
    /// Bytes of caches over all layers.
    pub cache_bytes: usize,
    /// Grids (one per agent radius class).
    pub layers: usize,
    /// Why the last build failed, if it did.
    pub error: Option<String>,
}

/// The nav map: one [`Layer`] per agent radius class, kept up to date with the marked
/// meshes (see the module docs). Its grids, planners, mesh sources and running task are
/// runtime state, not reflected (reflection shows the generation, the queue and the stats).
#[derive(Resource, Default, Reflect)]
#[reflect(Resource, Default)]
pub struct RoamMap {
    #[reflect(ignore)]
    layers: Vec<Layer>,
    generation: u64,
    epoch: u64,
    #[reflect(ignore)]
    ground: BTreeMap<Entity, Source>,
    #[reflect(ignore)]
    obstacles: BTreeMap<Entity, Source>,
    #[reflect(ignore)]
    ground_all: Arc<Vec<Triangle>>,
    #[reflect(ignore)]
    obstacles_all: Arc<Vec<Triangle>>,
    /// Settings and radii of the latest full build started.
    built_with: Option<(RoamSettings, Vec<f32>)>,
    full_pending: bool,
    queued: Vec<Vec<(UVec2, bool)>>,
    /// The running task; `true` for a full build.
    #[reflect(ignore)]
    job: Option<(bool, Task<Done>)>,
    stats: MapStats,
}

impl RoamMap {
    /// Every layer, smallest radius first.
    pub fn layers(&self) -> &[Layer] {
        &self.layers
    }

    /// The layer agents of this radius use, once it is built.
    pub fn layer_for(&self, radius: f32) -> Option<&Layer> {
        self.layers.iter().find(|l| {
            let cell = l.nav.settings().cell_size;
            radius_class(l.radius, cell) == radius_class(radius, cell)
        })
    }

    /// Bumps whenever a grid or a planner changes.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Whether a build or a planner update is running or queued.
    pub fn is_busy(&self) -> bool {
        self.job.is_some() || self.full_pending || self.queued.iter().any(|q| !q.is_empty())
    }

    /// Figures for the panel.
    pub fn stats(&self) -> &MapStats {
        &self.stats
    }
}

/// The meshes found under one marked entity and their world-space triangles.
struct Source {
    /// [`Marked::digest`] when the triangles were read.
    digest: u64,
    triangles: Vec<Triangle>,
}

/// The digest of an entity with no mesh on or under it.
const EMPTY_DIGEST: u64 = 0xcbf2_9ce4_8422_2325;

/// A finished task.
enum Done {
    Full {
        layers: Result<Vec<Layer>, String>,
        ms: f32,
    },
    Local {
        epoch: u64,
        planners: Vec<(usize, Hierarchy)>,
        ms: f32,
    },
}

/// The marked entities and the meshes under them.
#[derive(SystemParam)]
pub(super) struct Marked<'w, 's> {
    meshes: Res<'w, Assets<Mesh>>,
    grounds: Query<'w, 's, Entity, With<RoamGround>>,
    obstacles: Query<'w, 's, Entity, With<RoamObstacle>>,
    nodes: Query<'w, 's, &'static Mesh3d>,
    /// Generated LOD levels: simplified copies of a mesh already scanned.
    lod_levels: Query<'w, 's, (), With<LodMember>>,
    children: Query<'w, 's, &'static Children>,
    transforms: Query<'w, 's, (&'static Transform, Option<&'static ChildOf>)>,
}

impl Marked<'_, '_> {
    /// The mesh entities on and under `root`, generated LOD levels aside.
    fn mesh_nodes(&self, root: Entity) -> impl Iterator<Item = (Entity, &Mesh3d)> + '_ {
        std::iter::once(root)
            .chain(self.children.iter_descendants(root))
            .filter(|&e| !self.lod_levels.contains(e))
            .filter_map(|e| Some((e, self.nodes.get(e).ok()?)))
    }

    /// A digest (FxHash-style) of what `root`'s triangles depend on: each mesh entity under it, its
    /// mesh, whether that is loaded, and its world transform's bits. Cheap enough for every
    /// frame and every obstacle (no allocation); the triangles are re-read when it changes.
    fn digest(&self, root: Entity) -> u64 {
        let mut h = EMPTY_DIGEST;
        let mut mix = |v: u64| h = (h.rotate_left(5) ^ v).wrapping_mul(0x517c_c1b7_2722_0a95);
        for (e, mesh) in self.mesh_nodes(root) {
            mix(e.to_bits());
            mix(self.meshes.contains(&mesh.0) as u64);
            mix(FixedHasher.hash_one(mesh.0.id()));
            for bits in self.world(e).to_cols_array().map(f32::to_bits) {
                mix(u64::from(bits));
            }
        }
        h
    }

    /// The world-space triangles of the loaded meshes on and under `root`.
    fn triangles(&self, root: Entity) -> Vec<Triangle> {
        let mut out = Vec::new();
        for (e, mesh) in self.mesh_nodes(root) {
            if let Some(mesh) = self.meshes.get(&mesh.0) {
                mesh_triangles(mesh, &self.world(e), &mut out);
            }
        }
        out
    }

    /// The world transform of `e` from the `Transform`s up its hierarchy: right in the frame
    /// an entity is spawned or moved, before `GlobalTransform` is propagated.
    fn world(&self, mut e: Entity) -> Affine3A {
        let mut affine = Affine3A::IDENTITY;
        // Hierarchies are trees; the bound only guards against a malformed one.
        for _ in 0..256 {
            let Ok((t, parent)) = self.transforms.get(e) else {
                break;
            };
            affine = t.compute_affine() * affine;
            match parent {
                Some(p) => e = p.parent(),
                None => break,
            }
        }
        affine
    }
}

/// Scans marked entities, patches grids, runs and collects build tasks.
pub(super) fn update_map(
    mut map: ResMut<RoamMap>,
    mut stats: ResMut<RoamStats>,
    settings: Res<RoamSettings>,
    marked: Marked,
    agents: Query<&Roam>,
    exact: Option<Res<FrameExact>>,
) {
    let exact = exact.is_some();
    let map = &mut *map;
    let ground_moved = refresh(&mut map.ground, marked.grounds.iter(), &marked);
    let obstacles_moved = refresh(&mut map.obstacles, marked.obstacles.iter(), &marked);
    if !ground_moved.is_empty() {
        map.ground_all = Arc::new(flatten(&map.ground));
    }
    if !obstacles_moved.is_empty() {
        map.obstacles_all = Arc::new(flatten(&map.obstacles));
    }
    let radii = wanted_radii(map, &settings, agents.iter().map(|r| r.radius));
    let stale = map
        .built_with
        .as_ref()
        .is_none_or(|(s, r)| s != &*settings || r != &radii)
        || !ground_moved.is_empty();
    let full_running = matches!(map.job, Some((true, _)));
    if stale || (!obstacles_moved.is_empty() && (map.layers.is_empty() || full_running)) {
        map.full_pending = true;
    } else if !obstacles_moved.is_empty() {
        patch_layers(map, &obstacles_moved);
    }
    // Frame-exact recording waits for the job: the map changes in a frame that does not
    // depend on the machine's speed.
    if let Some(done) = map
        .job
        .as_mut()
        .and_then(|(_, t)| FrameExact::poll(exact, t))
    {
        map.job = None;
        install(map, done);
        stats.map = map.stats.clone();
    }
    if map.job.is_none() {
        start_job(map, &settings, radii);
    }
}

/// Re-reads the triangles of every marked entity whose meshes changed (by its
/// [`Signature`]); returns the (old, new) triangles of each, a removed entity giving no new
/// ones.
fn refresh(
    sources: &mut BTreeMap<Entity, Source>,
    roots: impl Iterator<Item = Entity>,
    marked: &Marked,
) -> Vec<(Vec<Triangle>, Vec<Triangle>)> {
    let mut changed = Vec::new();
    let mut live: Vec<Entity> = roots.collect();
    live.sort();
    for &root in &live {
        let digest = marked.digest(root);
        let previous = match sources.get(&root) {
            Some(old) if old.digest == digest => continue,
            Some(_) => sources
                .remove(&root)
                .map(|s| s.triangles)
                .unwrap_or_default(),
            None if digest == EMPTY_DIGEST => continue,
            None => Vec::new(),
        };
        let fresh = Source {
            triangles: marked.triangles(root),
            digest,
        };
        changed.push((previous, fresh.triangles.clone()));
        sources.insert(root, fresh);
    }
    let gone: Vec<Entity> = sources
        .keys()
        .filter(|e| live.binary_search(e).is_err())
        .copied()
        .collect();
    for e in gone {
        let old = sources.remove(&e).expect("listed key");
        changed.push((old.triangles, Vec::new()));
    }
    changed
}

/// Appends a triangle-list mesh's triangles in world space; other topologies, meshes
/// without main-world data and out-of-range indices are skipped.
fn mesh_triangles(mesh: &Mesh, affine: &Affine3A, out: &mut Vec<Triangle>) {
    if let Ok(mut data) = mesh_positions(mesh) {
        data.transform(*affine);
        out.extend(data.triangles());
    }
}

fn flatten(sources: &BTreeMap<Entity, Source>) -> Vec<Triangle> {
    sources
        .values()
        .flat_map(|s| s.triangles.iter().copied())
        .collect()
}

/// Radius classes needed: every agent's plus those of the last build (never fewer), or the
/// default radius when there is none; as radii, ascending.
fn wanted_radii(map: &RoamMap, s: &RoamSettings, agents: impl Iterator<Item = f32>) -> Vec<f32> {
    let previous = map
        .built_with
        .as_ref()
        .filter(|b| b.0.cell_size == s.cell_size)
        .map(|b| b.1.clone())
        .unwrap_or_default();
    radius_classes(agents.chain(previous), s.default_radius, s.cell_size)
}

/// Re-rasterises the dirty rectangles of every layer now and queues the planner updates.
fn patch_layers(map: &mut RoamMap, moved: &[(Vec<Triangle>, Vec<Triangle>)]) {
    let (ground, obstacles) = (map.ground_all.clone(), map.obstacles_all.clone());
    for (i, layer) in map.layers.iter_mut().enumerate() {
        for (old, new) in moved {
            let changes = layer.patch(old, new, &ground, &obstacles);
            if !changes.is_empty() {
                map.queued[i].extend(changes);
                map.generation += 1;
            }
        }
    }
}

/// A layer's planner and the cell changes to apply to it.
type PlannerWork = (usize, Arc<Hierarchy>, Vec<(UVec2, bool)>);

/// Starts a full build or a planner update when one is due.
fn start_job(map: &mut RoamMap, settings: &RoamSettings, radii: Vec<f32>) {
    let pool = AsyncComputeTaskPool::get();
    if map.full_pending && map.ground_all.is_empty() && settings.bounds.is_none() {
        // No ground triangles (none marked, or their meshes still loading): nothing to
        // build and nothing to warn about; the build starts when ground appears.
        map.stats.error = Some("no RoamGround mesh triangles yet".into());
        return;
    }
    if map.full_pending {
        map.full_pending = false;
        map.built_with = Some((settings.clone(), radii.clone()));
        let (ground, obstacles) = (map.ground_all.clone(), map.obstacles_all.clone());
        let settings = settings.clone();
        let task = pool.spawn(async move {
            let t = Instant::now();
            let grid = NavGridSettings {
                cell_size: settings.cell_size,
                min: Vec2::ZERO,
                max: Vec2::ZERO,
                agent_radius: 0.0,
                agent_height: settings.agent_height,
                step_height: settings.step_height,
            };
            let bounds = settings.bounds.map(|r| (r.min, r.max));
            let layers = build_layers(
                grid,
                bounds,
                settings.hierarchy,
                &ground,
                &obstacles,
                &radii,
            );
            Done::Full {
                layers,
                ms: t.elapsed().as_secs_f32() * 1e3,
            }
        });
        map.job = Some((true, task));
        return;
    }
    let work: Vec<PlannerWork> = map
        .queued
        .iter_mut()
        .enumerate()
        .filter(|(_, q)| !q.is_empty())
        .map(|(i, q)| (i, map.layers[i].planner.clone(), std::mem::take(q)))
        .collect();
    if work.is_empty() {
        return;
    }
    let epoch = map.epoch;
    let task = pool.spawn(async move {
        let t = Instant::now();
        let planners = work
            .into_iter()
            .map(|(i, planner, cells)| {
                let mut h = Arc::unwrap_or_clone(planner);
                h.apply(cells);
                (i, h)
            })
            .collect();
        Done::Local {
            epoch,
            planners,
            ms: t.elapsed().as_secs_f32() * 1e3,
        }
    });
    map.job = Some((false, task));
}

/// Switches to a finished build or planner update.
fn install(map: &mut RoamMap, done: Done) {
    match done {
        Done::Full { layers, ms } => match layers {
            Ok(layers) => {
                map.queued = vec![Vec::new(); layers.len()];
                map.layers = layers;
                map.epoch += 1;
                map.generation += 1;
                map.stats.full_builds += 1;
                map.stats.last_build_ms = ms;
                map.stats.error = None;
            }
            Err(e) => {
                warn!("roam: nav map not built: {e}");
                map.stats.error = Some(e);
            }
        },
        Done::Local {
            epoch,
            planners,
            ms,
        } => {
            if epoch != map.epoch {
                return;
            }
            for (i, planner) in planners {
                map.layers[i].planner = Arc::new(planner);
                map.layers[i].settled = map.queued[i].is_empty();
            }
            map.generation += 1;
            map.stats.local_rebuilds += 1;
            map.stats.last_local_ms = ms;
        }
    }
    describe(map);
}

/// Refreshes the grid figures of [`MapStats`].
fn describe(map: &mut RoamMap) {
    let s = &mut map.stats;
    s.layers = map.layers.len();
    s.cache_bytes = map.layers.iter().map(|l| l.planner.cache_bytes()).sum();
    if let Some(first) = map.layers.first() {
        let grid = first.nav.grid();
        (s.width, s.height) = (grid.width(), grid.height());
        s.cell_size = first.nav.settings().cell_size;
        s.blocked = grid.blocked_flags().iter().filter(|b| **b).count();
        s.regions = first.planner.regions().count();
        s.nodes = first.planner.node_count();
        s.mode = Some(first.planner.mode());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::roam::layers::xz_bounds;

    #[test]
    fn indexed_and_plain_triangle_lists_are_read_in_world_space() {
        let mesh = Mesh::from(Cuboid::new(2.0, 2.0, 2.0));
        let mut out = Vec::new();
        mesh_triangles(&mesh, &Affine3A::from_translation(Vec3::X * 10.0), &mut out);
        assert_eq!(out.len(), 12);
        let (lo, hi) = xz_bounds(&out).unwrap();
        assert_eq!((lo, hi), (Vec2::new(9.0, -1.0), Vec2::new(11.0, 1.0)));
        let plain = mesh.clone().with_duplicated_vertices();
        let mut out2 = Vec::new();
        mesh_triangles(&plain, &Affine3A::IDENTITY, &mut out2);
        assert_eq!(out2.len(), 12);
    }
}
