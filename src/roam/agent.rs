//! [`Roam`] agents (paper III.G): plan on the nav map, walk the smoothed path on the ground
//! at walking speed, re-plan when the grid changes under the path.
//!
//! Per agent, in [`RoamSystems::Plan`](super::RoamSystems::Plan) and
//! [`RoamSystems::Move`](super::RoamSystems::Move):
//! 1. **Query.** A new target is mapped to its cell (snapped to the nearest free cell within
//!    `snap_cells` when it lands on an obstacle; off the map or nowhere free gives
//!    [`PathNotFound`]).
//! 2. **Plan.** `Hierarchy::plan` then `string_pull`: inline when the ends are at most
//!    `sync_plan_cells` apart, else as a task on the async compute pool (the agent waits).
//!    A path is accepted only if it is legal on the *current* grid (the planner may lag an
//!    obstacle move for a few frames); otherwise the agent waits for the planner.
//! 3. **Walk.** `follow::course` from the exact position through the waypoint centres to
//!    the exact target; each frame the agent moves `speed × dt` along it, stands on the
//!    ground (`ground_offset` above it), faces its direction of travel (−Z forward) and
//!    triggers [`Arrived`] at the end.
//! 4. **Re-plan.** Whenever the map changes, the rest of the course is checked against the
//!    grid; if a leg now crosses a blocked cell the agent stops and plans again.

use crate::film::FrameExact;
use bevy::prelude::*;
use bevy::tasks::{AsyncComputeTaskPool, Task, block_on, poll_once};

use super::Layer;
use super::follow::{Follower, course};
use super::grid::{check_path, octile};
use super::hierarchy::PlanMode;
use super::map::{MapStats, RoamMap};
use super::plugin::RoamSettings;
use super::query::{NoPath, Planned, course_clear, ends, plan};

/// Walk to `target` around every obstacle, at `speed`, keeping `radius` clear of them.
/// Works on any entity with a top-level `Transform`: a character or the camera.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_walkthrough::roam::Roam;
/// let walker = Roam::to(Vec3::new(5.0, 0.0, 2.0)).with_speed(1.2).with_radius(0.25);
/// let camera = Roam::idle().with_ground_offset(1.6); // eye height above the ground
/// assert_eq!((walker.speed, camera.target), (1.2, None));
/// ```
#[derive(Component, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, Clone, PartialEq)]
#[require(Transform, RoamAgent)]
pub struct Roam {
    /// Where to go (`None`: stay).
    pub target: Option<Vec3>,
    /// Walking speed, world units per second.
    pub speed: f32,
    /// Clearance kept from obstacles (the nav grid of its radius class is used).
    pub radius: f32,
    /// Height of the entity's origin above the ground (0 for a character's feet, eye height
    /// for a camera).
    pub ground_offset: f32,
}

impl Default for Roam {
    fn default() -> Self {
        Self {
            target: None,
            speed: 1.4,
            radius: 0.3,
            ground_offset: 0.0,
        }
    }
}

impl Roam {
    /// Walking to `target` at 1.4 units/s with radius 0.3.
    pub fn to(target: Vec3) -> Self {
        Self {
            target: Some(target),
            ..Self::default()
        }
    }

    /// Standing still until a target is set.
    pub fn idle() -> Self {
        Self::default()
    }

    /// With this speed.
    pub fn with_speed(mut self, speed: f32) -> Self {
        self.speed = speed;
        self
    }

    /// With this radius.
    pub fn with_radius(mut self, radius: f32) -> Self {
        self.radius = radius;
        self
    }

    /// With this height above the ground.
    pub fn with_ground_offset(mut self, offset: f32) -> Self {
        self.ground_offset = offset;
        self
    }
}

/// What one plan cost and produced.
#[derive(Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Debug, Clone, PartialEq)]
pub struct PlanStats {
    /// Planner plus string pulling, microseconds.
    pub micros: f32,
    /// Planner work (nodes popped, pairs compared, cells expanded or table steps).
    pub expanded: usize,
    /// Cells of the planned path.
    pub cells: usize,
    /// Waypoints after string pulling (the paper's "path nodes").
    pub waypoints: usize,
    /// Length of the walked course, world units.
    pub length: f32,
    /// Whether it ran on the async compute pool.
    pub off_thread: bool,
    /// How the planner answered.
    pub mode: PlanMode,
}

/// Planner figures for the walkthrough panel.
#[derive(Resource, Debug, Clone, Default, PartialEq, Reflect)]
#[reflect(Resource, Default, Debug, Clone, PartialEq)]
pub struct RoamStats {
    /// The latest successful plan, and whose it was.
    pub last_plan: Option<(Entity, PlanStats)>,
    /// Plans made (successful ones).
    pub plans: u64,
    /// Of those, how many ran off the main thread.
    pub off_thread_plans: u64,
    /// [`PathNotFound`]s triggered.
    pub not_found: u64,
    /// Re-plans after the grid changed under a path.
    pub replans: u64,
    /// The nav map.
    pub map: MapStats,
}

/// The path a [`Roam`] entity is walking (present while it walks).
#[derive(Component, Debug, Clone, PartialEq, Reflect)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct RoamPath {
    /// Where it leads (the target, or the free cell it was snapped to).
    pub target: Vec3,
    /// The course in world space: start, waypoints, target.
    pub points: Vec<Vec3>,
    /// Index in `points` of the point being walked to.
    pub next: usize,
    /// The planned cells.
    pub cells: Vec<UVec2>,
    /// The string-pulled waypoints (cells).
    pub waypoints: Vec<UVec2>,
    /// What planning it cost.
    pub stats: PlanStats,
}

/// A path to the target was planned (again, if `replanned`).
#[derive(EntityEvent, Debug, Clone, PartialEq)]
pub struct PathFound {
    /// The [`Roam`] entity.
    pub entity: Entity,
    /// Where the path leads.
    pub target: Vec3,
    /// Cells of the path.
    pub cells: usize,
    /// Waypoints after string pulling.
    pub waypoints: usize,
    /// Whether it replaces a path the grid changed under.
    pub replanned: bool,
}

/// No path leads to the target; the entity stays where it is (it tries again when the map
/// changes).
#[derive(EntityEvent, Debug, Clone, PartialEq)]
pub struct PathNotFound {
    /// The [`Roam`] entity.
    pub entity: Entity,
    /// The target asked for.
    pub target: Vec3,
    /// Why.
    pub reason: NoPath,
}

/// The entity reached its target.
#[derive(EntityEvent, Debug, Clone, PartialEq)]
pub struct Arrived {
    /// The [`Roam`] entity.
    pub entity: Entity,
    /// Where it stands.
    pub position: Vec3,
}

/// Per-agent state (added with [`Roam`]).
#[derive(Component, Default)]
pub(super) struct RoamAgent {
    /// The target being served.
    goal: Option<Vec3>,
    need_plan: bool,
    replanning: bool,
    /// Waiting for the map to change (generation at which it started waiting).
    waiting: Option<u64>,
    arrived: bool,
    task: Option<Task<Planned>>,
    follower: Option<Follower>,
    /// Map generation the course was last checked at.
    checked: u64,
}

/// Starts plans for new targets and for paths the grid changed under.
pub(super) fn plan_paths(
    mut commands: Commands,
    map: Res<RoamMap>,
    settings: Res<RoamSettings>,
    mut stats: ResMut<RoamStats>,
    mut agents: Query<(Entity, &Roam, &Transform, &mut RoamAgent)>,
    exact: Option<Res<FrameExact>>,
) {
    for (entity, roam, transform, mut agent) in &mut agents {
        if roam.target != agent.goal {
            *agent = RoamAgent {
                goal: roam.target,
                need_plan: roam.target.is_some(),
                ..RoamAgent::default()
            };
            commands.entity(entity).remove::<RoamPath>();
        }
        let (Some(target), Some(layer)) = (agent.goal, map.layer_for(roam.radius)) else {
            continue;
        };
        if agent.arrived || agent.task.is_some() {
            continue;
        }
        if agent.checked != map.generation() {
            agent.checked = map.generation();
            if agent
                .follower
                .as_ref()
                .is_some_and(|f| !course_clear(layer.nav(), f))
            {
                agent.follower = None;
                (agent.need_plan, agent.replanning) = (true, true);
                stats.replans += 1;
            }
        }
        if agent.waiting.is_some_and(|g| g != map.generation()) {
            (agent.waiting, agent.need_plan) = (None, true);
        }
        if !agent.need_plan || agent.waiting.is_some() {
            continue;
        }
        agent.need_plan = false;
        let (q, target) = match ends(
            layer.nav(),
            settings.snap_cells,
            transform.translation,
            target,
        ) {
            Ok(found) => found,
            Err(reason) => {
                agent.waiting = Some(map.generation());
                stats.not_found += 1;
                commands.trigger(PathNotFound {
                    entity,
                    target,
                    reason,
                });
                continue;
            }
        };
        // Frame-exact recording plans in the frame the target is set.
        if exact.is_some() || octile(q.start, q.goal) <= settings.sync_plan_cells as f64 {
            let planned = plan(layer.planner(), q, target, false);
            accept(
                &mut commands,
                entity,
                roam,
                &mut agent,
                layer,
                &map,
                &mut stats,
                planned,
            );
        } else {
            let planner = layer.planner().clone();
            let task =
                AsyncComputeTaskPool::get().spawn(async move { plan(&planner, q, target, true) });
            agent.task = Some(task);
        }
    }
}

/// Collects plans finished on the async compute pool.
pub(super) fn collect_plans(
    mut commands: Commands,
    map: Res<RoamMap>,
    mut stats: ResMut<RoamStats>,
    mut agents: Query<(Entity, &Roam, &mut RoamAgent)>,
) {
    for (entity, roam, mut agent) in &mut agents {
        let Some(planned) = agent.task.as_mut().and_then(|t| block_on(poll_once(t))) else {
            continue;
        };
        agent.task = None;
        let Some(layer) = map.layer_for(roam.radius) else {
            agent.need_plan = true;
            continue;
        };
        accept(
            &mut commands,
            entity,
            roam,
            &mut agent,
            layer,
            &map,
            &mut stats,
            planned,
        );
    }
}

/// Takes a finished plan: the course to walk, or a reason to wait or give up.
#[allow(clippy::too_many_arguments)]
fn accept(
    commands: &mut Commands,
    entity: Entity,
    roam: &Roam,
    agent: &mut RoamAgent,
    layer: &Layer,
    map: &RoamMap,
    stats: &mut RoamStats,
    p: Planned,
) {
    let nav = layer.nav();
    let legal = p.found && check_path(nav.grid(), &p.cells).is_ok();
    if !legal {
        // A lagging planner may be wrong either way: wait for it before giving up.
        agent.waiting = Some(map.generation());
        if !p.found && layer.is_settled() {
            stats.not_found += 1;
            commands.trigger(PathNotFound {
                entity,
                target: p.target,
                reason: NoPath::Unreachable,
            });
        }
        return;
    }
    let points = course(nav.grid(), p.ends.from, &p.waypoints, p.ends.to);
    let lift = Vec3::Y * roam.ground_offset;
    let world: Vec<Vec3> = points.iter().map(|&g| nav.to_world(g) + lift).collect();
    let length = world.windows(2).map(|w| w[0].distance(w[1])).sum();
    let plan_stats = PlanStats {
        micros: p.micros,
        expanded: p.expanded,
        cells: p.cells.len(),
        waypoints: p.waypoints.len(),
        length,
        off_thread: p.off_thread,
        mode: p.mode,
    };
    stats.plans += 1;
    stats.off_thread_plans += p.off_thread as u64;
    stats.last_plan = Some((entity, plan_stats));
    commands.trigger(PathFound {
        entity,
        target: p.target,
        cells: p.cells.len(),
        waypoints: p.waypoints.len(),
        replanned: agent.replanning,
    });
    agent.follower = Some(Follower::new(points));
    agent.checked = map.generation();
    commands.entity(entity).insert(RoamPath {
        target: p.target,
        points: world,
        next: 1,
        cells: p.cells,
        waypoints: p.waypoints,
        stats: plan_stats,
    });
}

/// Moves every walking agent along its course.
pub(super) fn follow_paths(
    mut commands: Commands,
    time: Res<Time>,
    map: Res<RoamMap>,
    mut agents: Query<(
        Entity,
        &Roam,
        &mut Transform,
        &mut RoamAgent,
        Option<&mut RoamPath>,
    )>,
) {
    for (entity, roam, mut transform, mut agent, path) in &mut agents {
        let (Some(follower), Some(layer)) = (agent.follower.as_mut(), map.layer_for(roam.radius))
        else {
            continue;
        };
        let nav = layer.nav();
        let step = roam.speed * time.delta_secs() / nav.settings().cell_size;
        let a = follower.advance(step);
        let next = follower.next_index();
        transform.translation = nav.to_world(a.position) + Vec3::Y * roam.ground_offset;
        if a.direction != Vec2::ZERO {
            let forward = Vec3::new(a.direction.x, 0.0, a.direction.y);
            transform.look_to(forward, Vec3::Y);
        }
        if let Some(mut path) = path {
            path.next = next;
        }
        if a.arrived {
            (agent.follower, agent.arrived) = (None, true);
            commands.entity(entity).remove::<RoamPath>();
            commands.trigger(Arrived {
                entity,
                position: transform.translation,
            });
        }
    }
}
