//! Flat-array A* on a [`Grid`]: the reference planner and the fallback (paper III.G, steps 1–3:
//! open list ordered by f = g + h, closed list, parent pointers).
//!
//! Stages of one search: reset by bumping a generation counter (no array is cleared between
//! searches), push the start, pop the lowest f (ties: the larger g, which runs toward the goal),
//! relax the legal moves from the cell's move mask, and walk the parents back when the goal is
//! popped. The heuristic is the octile distance, consistent for this move rule, so the first
//! time the goal is popped its cost is optimal.
//!
//! One [`AStar`] keeps its arrays between searches; make one per thread and reuse it.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use glam::UVec2;

use super::grid::{CellRect, DIRECTIONS, Grid, move_cost, octile, path_cost};

/// A path of cells, start and goal included, with its exact length.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// The cells, each one legal move from the previous one.
    pub cells: Vec<UVec2>,
    /// Length (1 per orthogonal step, √2 per diagonal step).
    pub cost: f64,
}

impl Path {
    /// A path from its cells; the cost is recomputed from them.
    ///
    /// ```
    /// use bevy_walkthrough::roam::astar::Path;
    /// use glam::UVec2;
    /// let p = Path::from_cells(vec![UVec2::new(0, 0), UVec2::new(1, 0), UVec2::new(2, 1)]);
    /// assert!((p.cost - (1.0 + 2f64.sqrt())).abs() < 1e-12);
    /// ```
    pub fn from_cells(cells: Vec<UVec2>) -> Self {
        let cost = path_cost(&cells);
        Self { cells, cost }
    }
}

/// The outcome of one search.
#[derive(Debug, Clone, PartialEq)]
pub struct Search {
    /// The path, or `None` when the goal is unreachable (or a cell is blocked or off the grid).
    pub path: Option<Path>,
    /// Cells popped from the open list and closed.
    pub expanded: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Open {
    f: u64,
    g: u64,
    index: u32,
}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        // BinaryHeap pops the greatest: smallest f first, then largest g.
        other
            .f
            .cmp(&self.f)
            .then(self.g.cmp(&other.g))
            .then(other.index.cmp(&self.index))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Heap key of a cost: fixed point with 2^-32 steps. Costs are sums of 1s and √2s, so two
/// equal path lengths summed in different orders differ by float noise; rounding makes them
/// tie exactly, so the larger-g tie-break can work (it halves the cells expanded on open
/// maps). Rounding is monotone, so the search stays optimal to within 1e-9.
fn key(cost: f64) -> u64 {
    (cost * 4_294_967_296.0 + 0.5) as u64
}

/// Generation-stamped search state, one entry per node: whether a node was reached and
/// closed in the current search, its g value and parent. Starting a search bumps the stamp,
/// so nothing needs clearing (a wrapped stamp clears the stamps once).
#[derive(Debug, Clone, Default)]
struct Stamps<G> {
    generation: u32,
    seen: Vec<u32>,
    closed: Vec<u32>,
    g: Vec<G>,
    parent: Vec<u32>,
}

impl<G: Copy + Default> Stamps<G> {
    /// Starts a search over `n` nodes.
    fn begin(&mut self, n: usize) {
        if self.seen.len() < n {
            self.seen.resize(n, 0);
            self.closed.resize(n, 0);
            self.g.resize(n, G::default());
            self.parent.resize(n, 0);
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.seen.fill(0);
            self.closed.fill(0);
            self.generation = 1;
        }
    }
}

/// Reusable A* state: g values, parents and generation stamps, one per cell.
#[derive(Debug, Clone, Default)]
pub struct AStar {
    stamps: Stamps<f64>,
    open: BinaryHeap<Open>,
}

impl AStar {
    /// Empty state; arrays grow to the grid's size on the first search.
    pub fn new() -> Self {
        Self::default()
    }

    fn begin(&mut self, cells: usize) {
        self.stamps.begin(cells);
        self.open.clear();
    }

    /// Shortest path from `start` to `goal` over the whole grid.
    ///
    /// ```
    /// use bevy_walkthrough::roam::{astar::AStar, grid::Grid};
    /// use glam::UVec2;
    /// let mut grid = Grid::new(5, 3);
    /// for y in 0..2 {
    ///     grid.set_blocked(UVec2::new(2, y), true);
    /// }
    /// let s = AStar::new().search(&grid, UVec2::new(0, 0), UVec2::new(4, 0));
    /// let path = s.path.unwrap();
    /// // Round the wall's foot: two diagonals (neither may cut its corner) and four steps.
    /// assert!((path.cost - (4.0 + 2.0 * std::f64::consts::SQRT_2)).abs() < 1e-9);
    /// assert_eq!(path.cells.len(), 7);
    /// ```
    pub fn search(&mut self, grid: &Grid, start: UVec2, goal: UVec2) -> Search {
        self.run(grid, start, goal, None)
    }

    /// Shortest path that stays inside `bounds`.
    ///
    /// ```
    /// use bevy_walkthrough::roam::{astar::AStar, grid::{CellRect, Grid}};
    /// use glam::UVec2;
    /// let mut grid = Grid::new(3, 3);
    /// grid.set_blocked(UVec2::new(1, 0), true);
    /// let top_row = CellRect::new(UVec2::ZERO, UVec2::new(3, 1));
    /// let s = AStar::new().search_within(&grid, UVec2::new(0, 0), UVec2::new(2, 0), top_row);
    /// assert!(s.path.is_none());
    /// ```
    pub fn search_within(
        &mut self,
        grid: &Grid,
        start: UVec2,
        goal: UVec2,
        bounds: CellRect,
    ) -> Search {
        self.run(grid, start, goal, Some(bounds))
    }

    fn run(&mut self, grid: &Grid, start: UVec2, goal: UVec2, bounds: Option<CellRect>) -> Search {
        let inside = |c: UVec2| bounds.is_none_or(|b| b.contains(c));
        if grid.is_blocked(start) || grid.is_blocked(goal) || !inside(start) || !inside(goal) {
            return Search {
                path: None,
                expanded: 0,
            };
        }
        self.begin(grid.len());
        let (s, t) = (grid.index(start) as u32, grid.index(goal) as u32);
        let generation = self.stamps.generation;
        (
            self.stamps.seen[s as usize],
            self.stamps.g[s as usize],
            self.stamps.parent[s as usize],
        ) = (generation, 0.0, s);
        self.open.push(Open {
            f: key(octile(start, goal)),
            g: 0,
            index: s,
        });
        let mut expanded = 0;
        while let Some(Open { index, .. }) = self.open.pop() {
            if self.stamps.closed[index as usize] == generation {
                continue;
            }
            self.stamps.closed[index as usize] = generation;
            expanded += 1;
            if index == t {
                let path = Some(self.walk_back(grid, s, t));
                return Search { path, expanded };
            }
            self.expand(grid, index, goal, &inside);
        }
        Search {
            path: None,
            expanded,
        }
    }

    /// Relaxes the legal moves out of cell `index` (staying where `inside` allows).
    fn expand(&mut self, grid: &Grid, index: u32, goal: UVec2, inside: &impl Fn(UVec2) -> bool) {
        let (i, generation) = (index as usize, self.stamps.generation);
        let (gi, here, mask) = (self.stamps.g[i], grid.cell(i), grid.moves(i));
        let w = grid.width() as i64;
        for (d, &(dx, dy)) in DIRECTIONS.iter().enumerate() {
            if mask & (1 << d) == 0 {
                continue;
            }
            let j = (i as i64 + dx as i64 + dy as i64 * w) as usize;
            let cell = UVec2::new(
                here.x.wrapping_add_signed(dx),
                here.y.wrapping_add_signed(dy),
            );
            if self.stamps.closed[j] == generation || !inside(cell) {
                continue;
            }
            let gj = gi + move_cost(d);
            if self.stamps.seen[j] != generation || gj < self.stamps.g[j] {
                (self.stamps.seen[j], self.stamps.g[j], self.stamps.parent[j]) =
                    (generation, gj, index);
                let (f, g) = (key(gj + octile(cell, goal)), key(gj));
                self.open.push(Open {
                    f,
                    g,
                    index: j as u32,
                });
            }
        }
    }

    fn walk_back(&self, grid: &Grid, s: u32, t: u32) -> Path {
        let mut cells = vec![grid.cell(t as usize)];
        let mut i = t;
        while i != s {
            i = self.stamps.parent[i as usize];
            cells.push(grid.cell(i as usize));
        }
        cells.reverse();
        Path::from_cells(cells)
    }
}

/// One-off shortest path (allocates fresh state; reuse an [`AStar`] for many searches).
///
/// ```
/// use bevy_walkthrough::roam::{astar::find_path, grid::Grid};
/// use glam::UVec2;
/// let p = find_path(&Grid::new(4, 4), UVec2::new(0, 0), UVec2::new(3, 3)).unwrap();
/// assert_eq!(p.cells.len(), 4);
/// ```
pub fn find_path(grid: &Grid, start: UVec2, goal: UVec2) -> Option<Path> {
    AStar::new().search(grid, start, goal).path
}

/// Distances to one cell from every cell of a rectangle, moving only inside it (a Dijkstra
/// from that cell), with the next step toward it: what a hierarchy leaf caches per node.
#[derive(Debug, Clone, PartialEq)]
pub struct CostField {
    /// Per cell of the rectangle (row-major): distance to the source, `INFINITY` if cut off.
    pub dist: Vec<f32>,
    /// Per cell: local index of the next cell toward the source (the source points to itself).
    pub next: Vec<u16>,
}

/// A [`CostField`] toward `source` inside `rect` (at most 65,536 cells).
///
/// ```
/// use bevy_walkthrough::roam::{astar::cost_field, grid::{CellRect, Grid}};
/// use glam::UVec2;
/// let rect = CellRect::new(UVec2::ZERO, UVec2::new(3, 2));
/// let f = cost_field(&Grid::new(3, 2), rect, UVec2::new(0, 0));
/// assert_eq!(f.dist[rect.local(UVec2::new(2, 0))], 2.0);
/// assert_eq!(f.next[rect.local(UVec2::new(1, 0))] as usize, rect.local(UVec2::new(0, 0)));
/// ```
pub fn cost_field(grid: &Grid, rect: CellRect, source: UVec2) -> CostField {
    let n = rect.area();
    assert!(
        n <= 1 << 16 && rect.contains(source),
        "cost field rectangle"
    );
    let mut field = CostField {
        dist: vec![f32::INFINITY; n],
        next: vec![0; n],
    };
    let s = rect.local(source);
    field.dist[s] = 0.0;
    field.next[s] = s as u16;
    let mut heap = BinaryHeap::new();
    heap.push(Open32 {
        f: 0,
        g: 0,
        id: s as u32,
    });
    while let Some(Open32 { f, id, .. }) = heap.pop() {
        let (i, d) = (id as usize, f32::from_bits(f));
        if d > field.dist[i] {
            continue;
        }
        let cell = rect.at(i);
        let mask = grid.moves(grid.index(cell));
        for (dir, &(dx, dy)) in DIRECTIONS.iter().enumerate() {
            let c = UVec2::new(
                cell.x.wrapping_add_signed(dx),
                cell.y.wrapping_add_signed(dy),
            );
            if mask & (1 << dir) == 0 || !rect.contains(c) {
                continue;
            }
            let j = rect.local(c);
            let nd = d + move_cost(dir) as f32;
            if nd < field.dist[j] {
                field.dist[j] = nd;
                field.next[j] = i as u16;
                heap.push(Open32 {
                    f: nd.to_bits(),
                    g: 0,
                    id: j as u32,
                });
            }
        }
    }
    field
}

/// An implicit graph over nodes `0..node_count()` with `f32` edge costs (the hierarchy's
/// border-node graph).
pub trait Graph {
    /// Number of nodes.
    fn node_count(&self) -> usize;
    /// Calls `f(v, cost)` for every edge `u → v`.
    fn for_each_edge(&self, u: u32, f: impl FnMut(u32, f32));
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Open32 {
    f: u32,
    g: u32,
    id: u32,
}

impl Ord for Open32 {
    fn cmp(&self, o: &Self) -> Ordering {
        o.f.cmp(&self.f)
            .then(self.g.cmp(&o.g))
            .then(o.id.cmp(&self.id))
    }
}

impl PartialOrd for Open32 {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// Reusable A* state for a [`Graph`] (generation-stamped like [`AStar`]).
#[derive(Debug, Clone, Default)]
pub struct GraphAStar {
    stamps: Stamps<f32>,
    open: BinaryHeap<Open32>,
}

/// Parent marker of the nodes reached straight from a source.
const FROM_SOURCE: u32 = u32::MAX;

impl GraphAStar {
    /// Shortest path from any of `sources` (node, starting cost) to `goal`; `h` must be a
    /// consistent lower bound on the cost to the goal. On success `path` holds the nodes
    /// from the first one after the sources' side to `goal` and the nodes popped are
    /// returned; `None` when the goal cannot be reached.
    ///
    /// ```
    /// use bevy_walkthrough::roam::astar::{Graph, GraphAStar};
    /// struct Line;
    /// impl Graph for Line {
    ///     fn node_count(&self) -> usize { 4 }
    ///     fn for_each_edge(&self, u: u32, mut f: impl FnMut(u32, f32)) {
    ///         if u > 0 { f(u - 1, 1.0) }
    ///         if u < 3 { f(u + 1, 1.0) }
    ///     }
    /// }
    /// let mut path = Vec::new();
    /// let popped = GraphAStar::default().search(&Line, &[(0, 0.0)], 3, |v| (3 - v) as f32, &mut path);
    /// assert_eq!((popped.is_some(), path), (true, vec![0, 1, 2, 3]));
    /// ```
    pub fn search(
        &mut self,
        graph: &impl Graph,
        sources: &[(u32, f32)],
        goal: u32,
        h: impl Fn(u32) -> f32,
        path: &mut Vec<u32>,
    ) -> Option<usize> {
        self.begin(graph.node_count());
        let generation = self.stamps.generation;
        for &(v, g) in sources {
            self.relax(FROM_SOURCE, v, g, h(v));
        }
        let mut popped = 0;
        while let Some(Open32 { id, .. }) = self.open.pop() {
            let u = id as usize;
            if self.stamps.closed[u] == generation {
                continue;
            }
            self.stamps.closed[u] = generation;
            popped += 1;
            if id == goal {
                path.clear();
                let mut at = goal;
                while at != FROM_SOURCE {
                    path.push(at);
                    at = self.stamps.parent[at as usize];
                }
                path.reverse();
                return Some(popped);
            }
            let g = self.stamps.g[u];
            graph.for_each_edge(id, |v, c| self.relax(id, v, g + c, h(v)));
        }
        None
    }

    fn relax(&mut self, from: u32, to: u32, g: f32, h: f32) {
        let t = to as usize;
        let generation = self.stamps.generation;
        if self.stamps.closed[t] != generation
            && (self.stamps.seen[t] != generation || g < self.stamps.g[t])
        {
            (self.stamps.seen[t], self.stamps.g[t], self.stamps.parent[t]) = (generation, g, from);
            let (f, g) = ((g + h).to_bits(), g.to_bits());
            self.open.push(Open32 { f, g, id: to });
        }
    }

    fn begin(&mut self, n: usize) {
        self.stamps.begin(n);
        self.open.clear();
    }
}

/// Shortest distances from `source` to every node of a [`Graph`] (Dijkstra).
///
/// ```
/// use bevy_walkthrough::roam::astar::{Graph, distances_from};
/// struct Path3;
/// impl Graph for Path3 {
///     fn node_count(&self) -> usize { 3 }
///     fn for_each_edge(&self, u: u32, mut f: impl FnMut(u32, f32)) {
///         if u > 0 { f(u - 1, 2.0) }
///         if u < 2 { f(u + 1, 2.0) }
///     }
/// }
/// assert_eq!(distances_from(&Path3, 0), vec![0.0, 2.0, 4.0]);
/// ```
pub fn distances_from(graph: &impl Graph, source: u32) -> Vec<f32> {
    let mut dist = vec![f32::INFINITY; graph.node_count()];
    let mut heap = BinaryHeap::new();
    dist[source as usize] = 0.0;
    heap.push(Open32 {
        f: 0,
        g: 0,
        id: source,
    });
    while let Some(Open32 { f, id, .. }) = heap.pop() {
        let d = f32::from_bits(f);
        if d > dist[id as usize] {
            continue;
        }
        graph.for_each_edge(id, |v, c| {
            if d + c < dist[v as usize] {
                dist[v as usize] = d + c;
                heap.push(Open32 {
                    f: (d + c).to_bits(),
                    g: 0,
                    id: v,
                });
            }
        });
    }
    dist
}

/// All-pairs shortest distances of a [`Graph`] of at most 65,536 nodes (one Dijkstra per
/// node), with each source's predecessor tree for path recovery.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AllPairs {
    n: usize,
    dist: Vec<f32>,
    pred: Vec<u16>,
}

impl AllPairs {
    /// Runs the Dijkstras.
    ///
    /// ```
    /// use bevy_walkthrough::roam::astar::{AllPairs, Graph};
    /// struct Triangle;
    /// impl Graph for Triangle {
    ///     fn node_count(&self) -> usize { 3 }
    ///     fn for_each_edge(&self, u: u32, mut f: impl FnMut(u32, f32)) {
    ///         for v in 0..3 { if v != u { f(v, if u + v == 1 { 5.0 } else { 1.0 }) } }
    ///     }
    /// }
    /// let all = AllPairs::new(&Triangle);
    /// assert_eq!(all.dist(0, 1), 2.0);
    /// let mut path = Vec::new();
    /// all.path(0, 1, &mut path);
    /// assert_eq!(path, vec![0, 2, 1]);
    /// ```
    pub fn new(graph: &impl Graph) -> Self {
        let n = graph.node_count();
        assert!(n <= 1 << 16, "all-pairs graph too large");
        let mut all = Self {
            n,
            dist: vec![f32::INFINITY; n * n],
            pred: vec![0; n * n],
        };
        let mut heap = BinaryHeap::new();
        for u in 0..n {
            let dist = &mut all.dist[u * n..(u + 1) * n];
            let pred = &mut all.pred[u * n..(u + 1) * n];
            (dist[u], pred[u]) = (0.0, u as u16);
            heap.push(Open32 {
                f: 0,
                g: 0,
                id: u as u32,
            });
            while let Some(Open32 { f, id, .. }) = heap.pop() {
                let d = f32::from_bits(f);
                if d > dist[id as usize] {
                    continue;
                }
                graph.for_each_edge(id, |v, c| {
                    if d + c < dist[v as usize] {
                        (dist[v as usize], pred[v as usize]) = (d + c, id as u16);
                        heap.push(Open32 {
                            f: (d + c).to_bits(),
                            g: 0,
                            id: v,
                        });
                    }
                });
            }
        }
        all
    }

    /// Distances from `u` to every node.
    pub fn row(&self, u: u32) -> &[f32] {
        &self.dist[u as usize * self.n..(u as usize + 1) * self.n]
    }

    /// Distance from `u` to `v` (`INFINITY` when unreachable).
    pub fn dist(&self, u: u32, v: u32) -> f32 {
        self.dist[u as usize * self.n + v as usize]
    }

    /// The nodes of a shortest `u → v` path, both included (`v` must be reachable).
    pub fn path(&self, u: u32, v: u32, out: &mut Vec<u32>) {
        out.clear();
        out.push(v);
        let mut at = v;
        // A shortest path visits each node once; the bound only guards against misuse.
        for _ in 0..self.n {
            if at == u {
                break;
            }
            at = self.pred[u as usize * self.n + at as usize] as u32;
            out.push(at);
        }
        out.reverse();
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.dist.len() * 4 + self.pred.len() * 2
    }
}

#[cfg(test)]
mod tests {
    use super::super::grid::tests::grid_from;
    use super::super::grid::{SQRT2, check_path};
    use super::*;

    /// Dijkstra by repeated relaxation: slow, obviously correct.
    fn brute_distances(grid: &Grid, start: UVec2) -> Vec<f64> {
        let mut d = vec![f64::INFINITY; grid.len()];
        d[grid.index(start)] = 0.0;
        let mut changed = true;
        while changed {
            changed = false;
            for i in 0..grid.len() {
                for (n, c) in grid.neighbours(grid.cell(i)) {
                    let j = grid.index(n);
                    if d[i] + c < d[j] - 1e-12 {
                        d[j] = d[i] + c;
                        changed = true;
                    }
                }
            }
        }
        d
    }

    #[test]
    fn matches_brute_force_on_a_small_map() {
        let g = grid_from(&[
            "....@.....",
            ".@@.@.@@@.",
            ".@..@...@.",
            ".@.@@@@.@.",
            "...@....@.",
            "@@.@.@@.@.",
            "...@.@....",
        ]);
        let start = UVec2::new(0, 0);
        let truth = brute_distances(&g, start);
        let mut astar = AStar::new();
        for (i, &expected) in truth.iter().enumerate() {
            let goal = g.cell(i);
            let s = astar.search(&g, start, goal);
            match s.path {
                Some(p) => {
                    assert!((p.cost - expected).abs() < 1e-9, "goal {goal}");
                    assert_eq!(check_path(&g, &p.cells), Ok(()));
                    assert_eq!((p.cells[0], *p.cells.last().unwrap()), (start, goal));
                }
                None => assert!(expected.is_infinite(), "goal {goal}"),
            }
        }
    }

    #[test]
    fn never_cuts_a_corner() {
        let g = grid_from(&[".@", ".."]);
        let p = find_path(&g, UVec2::new(0, 0), UVec2::new(1, 1)).unwrap();
        assert_eq!(p.cost, 2.0);
        let diag = find_path(&Grid::new(2, 2), UVec2::new(0, 0), UVec2::new(1, 1)).unwrap();
        assert_eq!(diag.cost, SQRT2);
    }

    #[test]
    fn blocked_or_outside_endpoints_have_no_path() {
        let g = grid_from(&[".@."]);
        let mut a = AStar::new();
        assert_eq!(a.search(&g, UVec2::new(0, 0), UVec2::new(1, 0)).path, None);
        assert_eq!(a.search(&g, UVec2::new(0, 0), UVec2::new(7, 0)).path, None);
        let cut_off = a.search(&g, UVec2::new(0, 0), UVec2::new(2, 0));
        assert_eq!((cut_off.path, cut_off.expanded), (None, 1));
    }

    #[test]
    fn reused_state_gives_the_same_answers() {
        let g = grid_from(&["....", ".@@.", "...."]);
        let mut a = AStar::new();
        let first = a.search(&g, UVec2::new(0, 1), UVec2::new(3, 1));
        for _ in 0..3 {
            a.search(&g, UVec2::new(3, 2), UVec2::new(0, 0));
        }
        assert_eq!(a.search(&g, UVec2::new(0, 1), UVec2::new(3, 1)), first);
    }

    #[test]
    fn cost_field_agrees_with_bounded_search() {
        let g = grid_from(&["....@", ".@@.@", "....."]);
        let rect = CellRect::new(UVec2::ZERO, UVec2::new(4, 3));
        let source = UVec2::new(3, 0);
        let f = cost_field(&g, rect, source);
        let mut a = AStar::new();
        for local in 0..rect.area() {
            let c = rect.at(local);
            let s = a.search_within(&g, c, source, rect);
            match s.path {
                Some(p) => {
                    assert!((f.dist[local] as f64 - p.cost).abs() < 1e-5, "{c}");
                    let mut walk = vec![c];
                    while *walk.last().unwrap() != source {
                        walk.push(rect.at(f.next[rect.local(*walk.last().unwrap())] as usize));
                    }
                    assert!((path_cost(&walk) - p.cost).abs() < 1e-9);
                    assert_eq!(check_path(&g, &walk), Ok(()));
                }
                None => assert!(f.dist[local].is_infinite()),
            }
        }
    }

    #[test]
    fn bounded_search_stays_inside() {
        let g = grid_from(&["....", ".@@.", "...."]);
        let top = CellRect::new(UVec2::ZERO, UVec2::new(4, 2));
        let p = AStar::new()
            .search_within(&g, UVec2::new(0, 1), UVec2::new(3, 1), top)
            .path
            .unwrap();
        assert!(p.cells.iter().all(|c| top.contains(*c)));
        // Up, along the top row, down: the blocked row-1 cells forbid every diagonal.
        assert_eq!(p.cost, 5.0);
    }
}
