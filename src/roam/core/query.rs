//! One roam query on a nav-map layer (paper III.G): the ends mapped to free cells (snapped
//! off obstacles), the hierarchical plan and its string-pulled waypoints ("path nodes"), and
//! the check that a course still crosses only free cells after the grid changed. The roam
//! adapter (`roam/agent.rs`) runs these inline or on the task pool.

use std::cell::RefCell;
use std::time::Instant;

use glam::{UVec2, Vec2, Vec3};

use super::follow::{Follower, centre};
use super::grid::nearest_free;
use super::hierarchy::{Hierarchy, PlanMode};
use super::navgrid::NavGrid;
use super::route::Scratch;
use super::smoothing::{segment_clear, string_pull};

/// Why no path was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoPath {
    /// The entity stands outside the nav map.
    StartOffMap,
    /// The entity stands on an obstacle with no free cell within `snap_cells`.
    StartBlocked,
    /// The target is outside the nav map.
    TargetOffMap,
    /// The target is on an obstacle with no free cell within `snap_cells`.
    TargetBlocked,
    /// No path joins them.
    Unreachable,
}

/// The ends of one query, in cells and grid units.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ends {
    pub(crate) start: UVec2,
    pub(crate) goal: UVec2,
    pub(crate) from: Vec2,
    pub(crate) to: Vec2,
}

/// A finished plan.
pub(crate) struct Planned {
    pub(crate) ends: Ends,
    pub(crate) target: Vec3,
    pub(crate) cells: Vec<UVec2>,
    pub(crate) waypoints: Vec<UVec2>,
    pub(crate) found: bool,
    pub(crate) expanded: usize,
    pub(crate) micros: f32,
    pub(crate) off_thread: bool,
    pub(crate) mode: PlanMode,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// Plans and string-pulls (on whichever thread calls it).
pub(crate) fn plan(planner: &Hierarchy, ends: Ends, target: Vec3, off_thread: bool) -> Planned {
    let t = Instant::now();
    let route = SCRATCH.with_borrow_mut(|s| planner.plan(s, ends.start, ends.goal));
    let (cells, expanded, found) = match route {
        Some(r) => (r.path.cells, r.expanded, true),
        None => (Vec::new(), 0, false),
    };
    let waypoints = string_pull(planner.grid(), &cells).waypoints;
    Planned {
        ends,
        target,
        cells,
        waypoints,
        found,
        expanded,
        micros: t.elapsed().as_secs_f32() * 1e6,
        off_thread,
        mode: planner.mode(),
    }
}

/// Maps a query's ends to free cells.
pub(crate) fn ends(
    nav: &NavGrid,
    snap: u32,
    from: Vec3,
    target: Vec3,
) -> Result<(Ends, Vec3), NoPath> {
    let grid = nav.grid();
    let here = nav.world_to_cell(from).ok_or(NoPath::StartOffMap)?;
    let start = nearest_free(grid, here, snap).ok_or(NoPath::StartBlocked)?;
    let cell = nav.world_to_cell(target).ok_or(NoPath::TargetOffMap)?;
    let goal = nearest_free(grid, cell, snap).ok_or(NoPath::TargetBlocked)?;
    let (to, target) = if goal == cell {
        (nav.to_grid(target), target)
    } else {
        (centre(goal), nav.to_world(centre(goal)))
    };
    let from = nav.to_grid(from);
    Ok((
        Ends {
            start,
            goal,
            from,
            to,
        },
        target,
    ))
}

/// Whether the rest of a course still touches only free cells.
pub(crate) fn course_clear(nav: &NavGrid, follower: &Follower) -> bool {
    let rest = &follower.points()[follower.next_index().min(follower.points().len())..];
    let mut at = follower.position();
    rest.iter().all(|&p| {
        let ok = segment_clear(nav.grid(), at, p);
        at = p;
        ok
    })
}
