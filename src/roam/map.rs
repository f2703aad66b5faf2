//! The nav map of a scene (paper III.G: the scene model "regarded as a complete map"): the
//! world-space triangles of meshes marked [`RoamGround`] and [`RoamObstacle`], rasterised
//! into a [`NavGrid`] per agent radius, each with its [`Hierarchy`] planner.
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
use std::sync::Arc;
use std::time::Instant;

use bevy::asset::AssetId;
use bevy::ecs::system::SystemParam;
use bevy::math::Affine3A;
use bevy::mesh::{PrimitiveTopology, VertexAttributeValues};
use bevy::prelude::*;
use bevy::tasks::{AsyncComputeTaskPool, Task, block_on, poll_once};

use super::agent::{Roam, RoamStats};
use super::hierarchy::{Hierarchy, PlanMode};
use super::navgrid::{NavGrid, NavGridSettings, Triangle};
use super::plugin::RoamSettings;
use crate::lod::LodMember;

/// Marks walkable ground: this entity's mesh and every mesh under it.
#[derive(Component, Debug, Default, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Component, Default)]
pub struct RoamGround;

/// Marks an obstacle: this entity's mesh and every mesh under it. Moving it rebuilds only
/// the cells around its old and new footprints.
#[derive(Component, Debug, Default, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Component, Default)]
pub struct RoamObstacle;

/// One nav grid, for agents of one radius class, and its planner.
#[derive(Debug, Clone)]
pub struct Layer {
    radius: f32,
    nav: NavGrid,
    planner: Arc<Hierarchy>,
    settled: bool,
}

impl Layer {
    /// The inflation radius of the grid (an agent's radius rounded up to a quarter cell).
    pub fn radius(&self) -> f32 {
        self.radius
    }

    /// The current grid, obstacle moves included.
    pub fn nav(&self) -> &NavGrid {
        &self.nav
    }

    /// The planner; its grid lags [`Layer::nav`] while a local rebuild runs.
    pub fn planner(&self) -> &Arc<Hierarchy> {
        &self.planner
    }

    /// Whether the planner has caught up with every change of the grid.
    pub fn is_settled(&self) -> bool {
        self.settled
    }

    /// Whether the cell under a world position is free (false off the map).
    pub fn is_free_at(&self, position: Vec3) -> bool {
        self.nav
            .world_to_cell(position)
            .is_some_and(|c| self.nav.grid().is_free(c))
    }
}

/// Figures of the nav map, for the walkthrough panel ([`RoamStats::map`]).
#[derive(Debug, Clone, Default, PartialEq)]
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
/// meshes (see the module docs).
#[derive(Resource, Default)]
pub struct RoamMap {
    layers: Vec<Layer>,
    generation: u64,
    epoch: u64,
    ground: BTreeMap<Entity, Source>,
    obstacles: BTreeMap<Entity, Source>,
    ground_all: Arc<Vec<Triangle>>,
    obstacles_all: Arc<Vec<Triangle>>,
    /// Settings and radii of the latest full build started.
    built_with: Option<(RoamSettings, Vec<f32>)>,
    full_pending: bool,
    queued: Vec<Vec<(UVec2, bool)>>,
    /// The running task; `true` for a full build.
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
#[derive(Default)]
struct Source {
    signature: Vec<(Entity, AssetId<Mesh>, bool, [u32; 12])>,
    triangles: Vec<Triangle>,
}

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

/// Radius classes are quarter cells, rounded up.
fn radius_class(radius: f32, cell: f32) -> u32 {
    (radius.max(0.0) / (cell * 0.25) - 1e-3).ceil().max(0.0) as u32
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
) {
    let map = &mut *map;
    let ground_moved = refresh(&mut map.ground, marked.grounds.iter(), |e| scan(e, &marked));
    let obstacles_moved = refresh(&mut map.obstacles, marked.obstacles.iter(), |e| {
        scan(e, &marked)
    });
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
    if let Some(done) = map.job.as_mut().and_then(|(_, t)| block_on(poll_once(t))) {
        map.job = None;
        install(map, done);
        stats.map = map.stats.clone();
    }
    if map.job.is_none() {
        start_job(map, &settings, radii);
    }
}

/// Re-reads the triangles of every marked entity whose meshes changed; returns the
/// (old, new) triangles of each, a removed entity giving no new ones.
fn refresh(
    sources: &mut BTreeMap<Entity, Source>,
    roots: impl Iterator<Item = Entity>,
    scan: impl Fn(Entity) -> Source,
) -> Vec<(Vec<Triangle>, Vec<Triangle>)> {
    let mut changed = Vec::new();
    let mut live: Vec<Entity> = roots.collect();
    live.sort();
    for &root in &live {
        let fresh = scan(root);
        let previous = match sources.get(&root) {
            Some(old) if old.signature == fresh.signature => continue,
            Some(_) => sources
                .remove(&root)
                .map(|s| s.triangles)
                .unwrap_or_default(),
            None if fresh.triangles.is_empty() && fresh.signature.is_empty() => continue,
            None => Vec::new(),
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

/// The meshes on and under `root` (LOD levels aside) with their triangles in world space.
fn scan(root: Entity, marked: &Marked) -> Source {
    let mut source = Source::default();
    let under = marked.children.iter_descendants(root);
    for e in std::iter::once(root).chain(under) {
        let Ok(mesh) = marked.nodes.get(e) else {
            continue;
        };
        if marked.lod_levels.contains(e) {
            continue;
        }
        let affine = marked.world(e);
        let loaded = marked.meshes.get(&mesh.0);
        let bits = affine.to_cols_array().map(f32::to_bits);
        source
            .signature
            .push((e, mesh.0.id(), loaded.is_some(), bits));
        if let Some(mesh) = loaded {
            mesh_triangles(mesh, &affine, &mut source.triangles);
        }
    }
    source
}

/// Appends a triangle-list mesh's triangles in world space; other topologies, meshes
/// without main-world data and out-of-range indices are skipped.
fn mesh_triangles(mesh: &Mesh, affine: &Affine3A, out: &mut Vec<Triangle>) {
    if mesh.primitive_topology() != PrimitiveTopology::TriangleList {
        return;
    }
    let Ok(Some(VertexAttributeValues::Float32x3(positions))) =
        mesh.try_attribute_option(Mesh::ATTRIBUTE_POSITION)
    else {
        return;
    };
    let world: Vec<Vec3> = positions
        .iter()
        .map(|p| affine.transform_point3(Vec3::from(*p)))
        .collect();
    let triangle =
        |i: usize, j: usize, k: usize| Some([*world.get(i)?, *world.get(j)?, *world.get(k)?]);
    match mesh.try_indices_option() {
        Ok(Some(indices)) => {
            let idx: Vec<usize> = indices.iter().collect();
            out.extend(
                idx.chunks_exact(3)
                    .filter_map(|c| triangle(c[0], c[1], c[2])),
            );
        }
        Ok(None) => {
            out.extend((0..world.len() / 3).filter_map(|t| triangle(3 * t, 3 * t + 1, 3 * t + 2)))
        }
        Err(_) => {}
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
    let cell = s.cell_size;
    let quarter = cell * 0.25;
    let mut classes: Vec<u32> = agents.map(|r| radius_class(r, cell)).collect();
    if let Some((_, radii)) = map.built_with.as_ref().filter(|b| b.0.cell_size == cell) {
        classes.extend(radii.iter().map(|&r| radius_class(r, cell)));
    }
    if classes.is_empty() {
        classes.push(radius_class(s.default_radius, cell));
    }
    classes.sort_unstable();
    classes.dedup();
    classes.into_iter().map(|c| c as f32 * quarter).collect()
}

/// Re-rasterises the dirty rectangles of every layer now and queues the planner updates.
fn patch_layers(map: &mut RoamMap, moved: &[(Vec<Triangle>, Vec<Triangle>)]) {
    let (ground, obstacles) = (map.ground_all.clone(), map.obstacles_all.clone());
    for (i, layer) in map.layers.iter_mut().enumerate() {
        for (old, new) in moved {
            let Some(rect) = layer.nav.dirty_rect(old, new) else {
                continue;
            };
            let changes = layer.nav.rebuild(rect, &ground, &obstacles);
            if !changes.is_empty() {
                layer.settled = false;
                map.queued[i].extend(changes.iter().map(|c| (c.cell, c.blocked)));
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
            let layers = build_layers(&settings, &ground, &obstacles, &radii);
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

/// Rasterises and plans one layer per radius (runs on the task pool).
fn build_layers(
    s: &RoamSettings,
    ground: &[Triangle],
    obstacles: &[Triangle],
    radii: &[f32],
) -> Result<Vec<Layer>, String> {
    let (min, max) = match s.bounds {
        Some(r) => (r.min, r.max),
        None => xz_bounds(ground).ok_or("no RoamGround mesh triangles yet")?,
    };
    radii
        .iter()
        .map(|&radius| {
            let grid_settings = NavGridSettings {
                cell_size: s.cell_size,
                min,
                max,
                agent_radius: radius,
                agent_height: s.agent_height,
                step_height: s.step_height,
            };
            let nav =
                NavGrid::build(grid_settings, ground, obstacles).map_err(|e| e.to_string())?;
            let planner =
                Hierarchy::build(nav.grid().clone(), s.hierarchy).map_err(|e| e.to_string())?;
            Ok(Layer {
                radius,
                nav,
                planner: Arc::new(planner),
                settled: true,
            })
        })
        .collect()
}

fn xz_bounds(triangles: &[Triangle]) -> Option<(Vec2, Vec2)> {
    let xz = triangles.iter().flatten().map(|v| Vec2::new(v.x, v.z));
    let (min, max) = xz.fold((Vec2::INFINITY, Vec2::NEG_INFINITY), |(lo, hi), p| {
        (lo.min(p), hi.max(p))
    });
    (max.cmpgt(min).all() && min.is_finite() && max.is_finite()).then_some((min, max))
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

    #[test]
    fn radius_classes_round_up_to_quarter_cells() {
        assert_eq!(radius_class(0.0, 0.25), 0);
        assert_eq!(radius_class(0.0625, 0.25), 1);
        assert_eq!(radius_class(0.07, 0.25), 2);
        assert_eq!(radius_class(0.3, 0.25), 5);
        assert_eq!(radius_class(-1.0, 0.25), 0);
    }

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
