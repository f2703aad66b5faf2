//! Queries on a [`Hierarchy`] (paper III.G: search the path region by region, handing over
//! at border points): [`Hierarchy::plan`] and the per-thread [`Scratch`] it reuses.
//!
//! Stages of one query:
//! 1. **Unreachable?** The components answer without a search. On a small grid with a
//!    next-hop table ([`super::table`]) the answer is then the walk down the goal's row.
//! 2. **Same Straight leaf:** the octile line is optimal (octile distance is a lower bound).
//! 3. **Upper bound:** a bounded A* inside the shared AStar leaf, and in lattice mode also
//!    around a short query's bounding box (`short_query`); if it already achieves the octile
//!    distance it is returned.
//! 4. **Abstract search:** exact mode takes the best (start node, goal node) pair through the
//!    all-pairs cache — the start nodes are tried in lower-bound order and pruned against
//!    the best so far; lattice mode runs A* over the node graph with one extra goal node.
//! 5. **Refinement:** lattice mode replaces runs of nodes by free octile lines
//!    (`shortcut_window`); the legs are then walked: octile lines in Straight leaves, the
//!    cached cost fields in AStar leaves, single moves between leaves.
//!
//! Should the node graph ever miss a connected goal (it cannot by construction), the flat
//! A* answers instead.

use glam::UVec2;

use super::astar::{AStar, AllPairs, Graph, GraphAStar, Path, Search};
use super::grid::{CellRect, octile, octile_line};
use super::hierarchy::{Hierarchy, octile32};
use super::smoothing::octile_shortcuts;

/// Documented worst suboptimality (cost ratio − 1) of lattice mode: the seeded random grids
/// of this file's tests (61×47, 10–38 % blocked, `region_size` 16, `min_size` 4, other
/// parameters default) reach 0.092; the corpus in `bench_roam` at most 0.024 (bg512).
/// Exact mode is optimal.
pub const LATTICE_BOUND: f64 = 0.10;

/// A planned path and the work it took.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// The cells and their exact length.
    pub path: Path,
    /// Work done: abstract nodes popped (lattice mode) or node pairs compared (exact cache),
    /// plus cells expanded by bounded A*; table steps in table mode.
    pub expanded: usize,
}

/// Per-thread query state: reuse one for many [`Hierarchy::plan`] calls.
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    graph: GraphAStar,
    goal_costs: Vec<(u32, f32)>,
    start_costs: Vec<(u32, f32)>,
    lows: Vec<f32>,
    landmark_goal: Vec<f32>,
    ids: Vec<u32>,
    legs: Vec<(UVec2, Leg)>,
    back: Vec<UVec2>,
    astar: AStar,
}

/// How one step of the abstract path is walked.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Leg {
    /// An octile line (Straight leaf, inter-leaf move or shortcut).
    Line,
    /// Down the cost field of this node (the leg's end).
    Toward(u32),
    /// Up the cost field of this node (the leg's start; the goal leg).
    Away(u32),
    /// The bounded A* path between start and goal.
    Direct,
}

/// Start and goal of one query, with their leaves.
#[derive(Debug, Clone, Copy)]
struct Ends {
    start: UVec2,
    goal: UVec2,
    la: u32,
    lb: u32,
}

/// The node graph plus one extra node (id = node count) standing for the goal, reached from
/// the nodes of the goal's leaf.
struct ToGoal<'a> {
    h: &'a Hierarchy,
    ends: Ends,
}

impl Graph for ToGoal<'_> {
    fn node_count(&self) -> usize {
        self.h.nodes.len() + 1
    }

    fn for_each_edge(&self, u: u32, mut f: impl FnMut(u32, f32)) {
        if u as usize == self.h.nodes.len() {
            return;
        }
        self.h.for_each_edge(u, &mut f);
        if self.h.nodes[u as usize].leaf == self.ends.lb {
            let d = self.h.to_node(u, self.ends.goal);
            if d.is_finite() {
                f(self.h.nodes.len() as u32, d);
            }
        }
    }
}

impl Hierarchy {
    /// One-off plan with fresh scratch state.
    pub fn plan_once(&self, start: UVec2, goal: UVec2) -> Option<Route> {
        self.plan(&mut Scratch::default(), start, goal)
    }

    /// Plans a path from `start` to `goal`, or `None` when either is blocked, off the grid, or
    /// the two are not connected (answered from the components, without a search).
    ///
    /// ```
    /// use bevy_walkthrough::roam::{grid::Grid, hierarchy::{Hierarchy, HierarchyParams}, route::Scratch};
    /// use glam::UVec2;
    /// let h = Hierarchy::build(Grid::new(40, 40), HierarchyParams::default()).unwrap();
    /// let mut scratch = Scratch::default();
    /// let r = h.plan(&mut scratch, UVec2::new(1, 1), UVec2::new(38, 20)).unwrap();
    /// // On open ground the route is octile-optimal: 37 + 19·(√2 − 1).
    /// assert!((r.path.cost - (37.0 + 19.0 * (2f64.sqrt() - 1.0))).abs() < 1e-6);
    /// ```
    pub fn plan(&self, scratch: &mut Scratch, start: UVec2, goal: UVec2) -> Option<Route> {
        if !self.connected(start, goal) {
            return None;
        }
        if let Some(table) = &self.table {
            let cells = table.path(&self.grid, start, goal)?;
            let expanded = cells.len() - 1;
            let path = Path::from_cells(cells);
            return Some(Route { path, expanded });
        }
        let e = Ends {
            start,
            goal,
            la: self.leaf_at(start),
            lb: self.leaf_at(goal),
        };
        if e.la == e.lb && self.leaves[e.la as usize].straight {
            let path = Path::from_cells(octile_line(start, goal).collect());
            return Some(Route { path, expanded: 0 });
        }
        let direct = self.direct(scratch, &e);
        let mut expanded = direct.as_ref().map_or(0, |s| s.expanded);
        let direct = direct.and_then(|s| s.path);
        if let Some(path) = direct
            .as_ref()
            .filter(|p| p.cost <= octile(start, goal) + 1e-9)
        {
            // As short as the octile distance: nothing can beat it.
            return Some(Route {
                path: path.clone(),
                expanded,
            });
        }
        let bound = direct.as_ref().map(|p| p.cost as f32);
        let work = match &self.cache {
            Some(cache) => Some(self.best_pair(cache, scratch, &e, bound)),
            None => self.search(scratch, &e, bound),
        };
        let Some(work) = work else {
            // Unreachable in the node graph although connected: cannot happen by
            // construction; answer with the flat A* rather than fail.
            let s = scratch.astar.search(&self.grid, start, goal);
            return s.path.map(|path| Route {
                path,
                expanded: expanded + s.expanded,
            });
        };
        expanded += work;
        self.legs(scratch, &e);
        if self.cache.is_none() {
            self.shortcut(scratch);
        }
        let path = Path::from_cells(self.emit(scratch, direct.as_ref()));
        Some(Route { path, expanded })
    }

    fn leaf_at(&self, cell: UVec2) -> u32 {
        self.leaf_of[self.grid.index(cell)]
    }

    /// The bounded A* upper bound: inside the shared AStar leaf, and in lattice mode also
    /// around a short query's bounding box.
    fn direct(&self, s: &mut Scratch, e: &Ends) -> Option<Search> {
        let (w, h) = (self.grid.width(), self.grid.height());
        let same = (e.la == e.lb).then(|| self.leaves[e.la as usize].rect);
        let reach = self.params.short_query;
        let short = self.cache.is_none() && octile32(e.start, e.goal) <= reach as f32;
        let near = short.then(|| {
            CellRect::cell(e.start)
                .union(&CellRect::cell(e.goal))
                .grown(reach / 2, w, h)
        });
        let window = match (same, near) {
            (Some(a), Some(b)) => a.union(&b),
            (a, b) => a.or(b)?,
        };
        Some(s.astar.search_within(&self.grid, e.start, e.goal, window))
    }

    /// Cost from `cell` (inside node `node`'s leaf) to that node.
    #[inline]
    fn to_node(&self, node: u32, cell: UVec2) -> f32 {
        let nd = self.nodes[node as usize];
        let leaf = &self.leaves[nd.leaf as usize];
        if leaf.straight {
            octile32(cell, nd.cell)
        } else {
            leaf.dist[leaf.rect.local(cell) * leaf.nodes.len() + nd.slot as usize]
        }
    }

    /// The finite costs from `cell` to the nodes of its leaf `leaf`, into `out`.
    fn costs_to_nodes(&self, leaf: u32, cell: UVec2, out: &mut Vec<(u32, f32)>) {
        out.clear();
        let leaf = &self.leaves[leaf as usize];
        if leaf.straight {
            let node = |&n: &u32| (n, octile32(cell, self.nodes[n as usize].cell));
            out.extend(leaf.nodes.iter().map(node));
            return;
        }
        let t = leaf.nodes.len();
        let at = leaf.rect.local(cell) * t;
        let row = leaf.nodes.iter().zip(&leaf.dist[at..at + t]);
        out.extend(row.filter(|(_, d)| d.is_finite()).map(|(&n, &d)| (n, d)));
    }

    /// Exact mode: the best (start node, goal node) pair through the cache; its node path
    /// goes to `s.ids` (empty when the direct path wins). The start node with the smallest
    /// lower bound `d(start, u) + octile(u, goal)` goes first, then every other one whose
    /// bound is still below the best found. Returns the pairs compared.
    fn best_pair(&self, cache: &AllPairs, s: &mut Scratch, e: &Ends, bound: Option<f32>) -> usize {
        self.costs_to_nodes(e.lb, e.goal, &mut s.goal_costs);
        self.costs_to_nodes(e.la, e.start, &mut s.start_costs);
        s.lows.clear();
        let (mut first, mut first_low) = (0, f32::INFINITY);
        for (i, &(u, d)) in s.start_costs.iter().enumerate() {
            let low = d + octile32(self.nodes[u as usize].cell, e.goal);
            if low < first_low {
                (first, first_low) = (i, low);
            }
            s.lows.push(low);
        }
        let (mut best, mut pair, mut work) = (bound.unwrap_or(f32::INFINITY), None, 0);
        let order = std::iter::once(first).chain((0..s.start_costs.len()).filter(|&i| i != first));
        for i in order.take(s.start_costs.len()) {
            let (u, ds) = s.start_costs[i];
            if s.lows[i] >= best {
                continue;
            }
            let row = cache.row(u);
            work += s.goal_costs.len();
            for &(v, dg) in &s.goal_costs {
                let c = ds + row[v as usize] + dg;
                if c < best {
                    (best, pair) = (c, Some((u, v)));
                }
            }
        }
        match pair {
            Some((u, v)) => cache.path(u, v, &mut s.ids),
            None => s.ids.clear(),
        }
        work
    }

    /// Lattice mode: A* over the node graph from the start's leaf nodes to the goal; the
    /// node path goes to `s.ids` (empty when the direct path wins). Returns the nodes popped.
    fn search(&self, s: &mut Scratch, e: &Ends, bound: Option<f32>) -> Option<usize> {
        let dst = self.nodes.len() as u32;
        self.costs_to_nodes(e.la, e.start, &mut s.start_costs);
        s.start_costs.extend(bound.map(|d| (dst, d)));
        self.landmarks_to_goal(s, e);
        let graph = ToGoal { h: self, ends: *e };
        let lands = s.landmark_goal.len();
        let (landmark_goal, landmark_dist) = (&s.landmark_goal, &self.landmark_dist);
        let h = |v: u32| {
            let Some(n) = self.nodes.get(v as usize) else {
                return 0.0;
            };
            let row = &landmark_dist[v as usize * lands..(v as usize + 1) * lands];
            let alt = row
                .iter()
                .zip(landmark_goal)
                .map(|(a, b)| (a - b).abs())
                .filter(|d| d.is_finite());
            alt.fold(octile32(n.cell, e.goal), f32::max)
        };
        let popped = s.graph.search(&graph, &s.start_costs, dst, h, &mut s.ids)?;
        s.ids.pop();
        Some(popped)
    }

    /// Distance from each landmark to the goal, through the goal leaf's nodes.
    fn landmarks_to_goal(&self, s: &mut Scratch, e: &Ends) {
        let lands = self.landmark_dist.len() / self.nodes.len().max(1);
        self.costs_to_nodes(e.lb, e.goal, &mut s.goal_costs);
        s.landmark_goal.clear();
        s.landmark_goal.extend((0..lands).map(|l| {
            let via = s
                .goal_costs
                .iter()
                .map(|&(w, d)| self.landmark_dist[w as usize * lands + l] + d);
            via.fold(f32::INFINITY, f32::min)
        }));
    }

    /// Waypoints with the leg leading to each, from `s.ids`, into `s.legs`.
    fn legs(&self, s: &mut Scratch, e: &Ends) {
        let straight = |l: u32| self.leaves[l as usize].straight;
        s.legs.clear();
        s.legs.push((e.start, Leg::Line));
        let Some(&first) = s.ids.first() else {
            s.legs.push((e.goal, Leg::Direct));
            return;
        };
        let leg = if straight(e.la) {
            Leg::Line
        } else {
            Leg::Toward(first)
        };
        s.legs.push((self.nodes[first as usize].cell, leg));
        for w in s.ids.windows(2) {
            let (a, b) = (self.nodes[w[0] as usize], self.nodes[w[1] as usize]);
            let inside = a.leaf == b.leaf && !straight(a.leaf);
            s.legs
                .push((b.cell, if inside { Leg::Toward(w[1]) } else { Leg::Line }));
        }
        let last = s.ids[s.ids.len() - 1];
        s.legs.push((
            e.goal,
            if straight(e.lb) {
                Leg::Line
            } else {
                Leg::Away(last)
            },
        ));
    }

    /// Lattice mode: replaces runs of legs by free octile lines.
    fn shortcut(&self, s: &mut Scratch) {
        let points: Vec<UVec2> = s.legs.iter().map(|l| l.0).collect();
        let kept = octile_shortcuts(&self.grid, &points, self.params.shortcut_window);
        let mut prev = 0;
        for (k, &j) in kept.iter().enumerate() {
            s.legs[k] = if j <= prev + 1 {
                s.legs[j]
            } else {
                (s.legs[j].0, Leg::Line)
            };
            prev = j;
        }
        s.legs.truncate(kept.len());
    }

    /// The cells of `s.legs`, start to goal.
    fn emit(&self, s: &mut Scratch, direct: Option<&Path>) -> Vec<UVec2> {
        // Every step costs at least 1, so an octile bound on each leg bounds the cell count.
        let bound: f32 = s
            .legs
            .windows(2)
            .map(|w| octile32(w[0].0, w[1].0) * 1.5 + 1.0)
            .sum();
        let mut cells = Vec::with_capacity(bound.min(self.grid.len() as f32) as usize + 1);
        cells.push(s.legs[0].0);
        for w in s.legs.windows(2) {
            let (a, (b, leg)) = (w[0].0, w[1]);
            match leg {
                Leg::Line => cells.extend(octile_line(a, b).skip(1)),
                Leg::Direct => cells.extend(direct.map_or(&[][..], |p| &p.cells[1..])),
                Leg::Toward(node) => self.walk_field(node, a, &mut cells),
                Leg::Away(node) => {
                    s.back.clear();
                    s.back.push(b);
                    self.walk_field(node, b, &mut s.back);
                    cells.extend(s.back.iter().rev().skip(1));
                }
            }
        }
        cells
    }

    /// Appends the cells after `from` down node `node`'s cost field, ending at the node.
    fn walk_field(&self, node: u32, from: UVec2, cells: &mut Vec<UVec2>) {
        let n = self.nodes[node as usize];
        let leaf = &self.leaves[n.leaf as usize];
        let (rect, area) = (leaf.rect, leaf.rect.area());
        let next = &leaf.next[n.slot as usize * area..(n.slot as usize + 1) * area];
        let (mut i, end) = (rect.local(from), rect.local(n.cell));
        // A field path visits each cell at most once; the bound only guards against misuse.
        for _ in 0..area {
            if i == end {
                break;
            }
            i = next[i] as usize;
            cells.push(rect.at(i));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::astar::AStar;
    use super::super::grid::{Grid, check_path};
    use super::super::hierarchy::tests::random_grid;
    use super::super::hierarchy::{HierarchyParams, PlanMode};
    use super::*;

    /// Plans every (start, goal) pair of a sample on random grids; checks legality, that a
    /// path exists exactly when flat A* finds one, and returns the worst cost ratio.
    fn worst_ratio(params: HierarchyParams, mode: PlanMode) -> f64 {
        let mut worst: f64 = 1.0;
        for (seed, density) in [(1, 0.1), (2, 0.2), (3, 0.3), (4, 0.38)] {
            let grid = random_grid(61, 47, density, seed);
            let h = Hierarchy::build(grid.clone(), params).unwrap();
            assert_eq!(h.mode(), mode);
            let (mut scratch, mut flat) = (Scratch::default(), AStar::new());
            for k in 0..300usize {
                let a = grid.cell((k * 7919 + seed as usize) % grid.len());
                let b = grid.cell((k * 104_729 + 17) % grid.len());
                let (ours, truth) = (h.plan(&mut scratch, a, b), flat.search(&grid, a, b).path);
                assert_eq!(
                    ours.is_some(),
                    truth.is_some(),
                    "{a} -> {b}, density {density}"
                );
                let (Some(ours), Some(truth)) = (ours, truth) else {
                    continue;
                };
                assert_eq!(check_path(&grid, &ours.path.cells), Ok(()), "{a} -> {b}");
                assert_eq!(
                    (ours.path.cells[0], *ours.path.cells.last().unwrap()),
                    (a, b)
                );
                assert!(ours.path.cost >= truth.cost - 1e-6);
                worst = worst.max(ours.path.cost / truth.cost.max(1e-9));
            }
        }
        worst
    }

    #[test]
    fn exact_mode_is_optimal_on_random_grids() {
        let p = HierarchyParams {
            region_size: 16,
            min_size: 4,
            cache_nodes: 8000,
            table_cells: 0,
            ..HierarchyParams::default()
        };
        assert!(worst_ratio(p, PlanMode::Exact) < 1.0 + 1e-5);
    }

    #[test]
    fn table_mode_is_optimal_on_random_grids() {
        let p = HierarchyParams::default();
        assert!(worst_ratio(p, PlanMode::Table) < 1.0 + 1e-9);
    }

    #[test]
    fn lattice_mode_stays_within_its_documented_bound_on_random_grids() {
        let p = HierarchyParams {
            region_size: 16,
            min_size: 4,
            cache_nodes: 0,
            table_cells: 0,
            ..HierarchyParams::default()
        };
        let worst = worst_ratio(p, PlanMode::Lattice);
        println!("lattice mode worst ratio on random grids: {worst:.4}");
        assert!(worst <= 1.0 + LATTICE_BOUND, "{worst}");
    }

    #[test]
    fn degenerate_grids_plan_without_panicking() {
        for (w, h) in [(0, 0), (1, 1), (1, 9), (300, 1)] {
            let h = Hierarchy::build(Grid::new(w, h), HierarchyParams::default()).unwrap();
            let far = UVec2::new(w.saturating_sub(1), h.grid().height().saturating_sub(1));
            let route = h.plan_once(UVec2::ZERO, far);
            assert_eq!(route.is_some(), w > 0, "{w}x{}", h.grid().height());
            if let Some(r) = route {
                assert_eq!(r.path.cells.len() as u32, w.max(h.grid().height()));
            }
        }
    }

    #[test]
    fn blocked_or_disconnected_ends_give_none_without_search() {
        let mut grid = Grid::new(20, 10);
        for y in 0..10 {
            grid.set_blocked(UVec2::new(10, y), true);
        }
        let h = Hierarchy::build(grid, HierarchyParams::default()).unwrap();
        assert!(h.plan_once(UVec2::new(0, 0), UVec2::new(19, 9)).is_none());
        assert!(h.plan_once(UVec2::new(10, 0), UVec2::new(0, 0)).is_none());
        assert!(h.plan_once(UVec2::new(0, 0), UVec2::new(50, 0)).is_none());
        let same = h.plan_once(UVec2::new(3, 3), UVec2::new(3, 3)).unwrap();
        assert_eq!(same.path.cells, vec![UVec2::new(3, 3)]);
    }

    #[test]
    fn local_rebuild_matches_a_fresh_build() {
        for mode in [PlanMode::Exact, PlanMode::Lattice, PlanMode::Table] {
            let mut p = HierarchyParams {
                region_size: 16,
                min_size: 4,
                r: 0.25,
                table_cells: 0,
                ..HierarchyParams::default()
            };
            match mode {
                PlanMode::Exact => p.cache_nodes = 4096,
                PlanMode::Lattice => p.cache_nodes = 0,
                PlanMode::Table => p.table_cells = 4096,
            }
            let mut grid = random_grid(50, 40, 0.15, 11);
            let mut h = Hierarchy::build(grid.clone(), p).unwrap();
            assert_eq!(h.mode(), mode);
            let edits = random_grid(50, 40, 0.03, 12);
            for batch in 0..3u32 {
                let cells: Vec<(UVec2, bool)> = (0..edits.len())
                    .filter(|&i| edits.blocked_flags()[i] && i as u32 % 3 == batch)
                    .map(|i| (grid.cell(i), grid.is_free(grid.cell(i))))
                    .collect();
                let made = h.apply(cells.iter().copied());
                for &(c, b) in &cells {
                    grid.set_blocked(c, b);
                }
                assert_eq!(made.len(), cells.len());
                let fresh = Hierarchy::build(grid.clone(), p).unwrap();
                assert_eq!(h.grid(), fresh.grid());
                assert_eq!(
                    h.regions().collect::<Vec<_>>(),
                    fresh.regions().collect::<Vec<_>>()
                );
                assert_eq!(
                    h.node_cells().collect::<Vec<_>>(),
                    fresh.node_cells().collect::<Vec<_>>()
                );
                for (a, b) in [(0, 1999), (37, 1500), (410, 990), (1234, 55)] {
                    let (a, b) = (grid.cell(a), grid.cell(b));
                    let costs = (h.plan_once(a, b), fresh.plan_once(a, b));
                    assert_eq!(costs.0.map(|r| r.path.cost), costs.1.map(|r| r.path.cost));
                }
            }
        }
    }
}
