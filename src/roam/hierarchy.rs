//! The paper's hierarchical A* (III.G): a region tree ruled by the obstacle ratio E against a
//! threshold R, joined HPA*-style through border nodes with cached intra-region costs.
//!
//! Build (once per grid, [`Hierarchy::build`]):
//! 1. **Tree.** The grid is cut into `region_size` squares ("areas of consistent size"). Each
//!    region's E = blocked / cells picks its rule ([`classify`]): E = 0 → [`Rule::Straight`]
//!    (crossed by octile lines: inside a free rectangle the octile distance is always
//!    achievable, so lengths stay comparable with the benchmark optimum, never a Euclidean
//!    shortcut); 0 < E < R → [`Rule::Subdivide`] into quadrants, down to `min_size` where a
//!    region is searched like a dense one; E ≥ R → [`Rule::AStar`].
//! 2. **Border nodes.** A cell of a leaf with a free orthogonal neighbour in another leaf is a
//!    crossing. Each maximal run of crossings toward one neighbour leaf is an entrance; its
//!    nodes are the run ends plus the cells on a `spacing` lattice. Every legal move between
//!    nodes of different leaves is an edge (1 or √2).
//! 3. **Leaf caches.** An AStar leaf keeps, per node, a [`CostField`] (distance and next step
//!    from every leaf cell, moving inside the leaf); Straight leaves need none (octile). The
//!    intra-leaf edges leave out every `a → b` that a third node `c` matches exactly
//!    (`d(a, c) + d(c, b) = d(a, b)`): distances are unchanged and the graph search relaxes
//!    a fraction of the edges (bg512: 2.4× faster queries).
//! 4. **Exact cache.** If making *every* crossing a node keeps the graph at most `cache_nodes`
//!    nodes, that graph is used and its all-pairs node distances are cached. Any optimal path
//!    splits into in-leaf pieces between crossings, so this mode is exact (optimal) and a
//!    query is a few table look-ups. Larger graphs use the `spacing` lattice and A*.
//! 5. **Components** of the grid, so unreachable goals are answered without a search.
//! 6. **Small grids** (at most `table_cells` cells) get a next-hop table ([`super::table`])
//!    instead of the exact cache: every query is then one table-row walk.
//!
//! Queries ([`Hierarchy::plan`]) are in [`super::route`].
//!
//! [`Hierarchy::apply`] rebuilds only the top regions holding changed cells and the cost
//! fields of leaves whose cells or nodes changed; entrances, components and the exact cache
//! are recomputed whole (cheap next to the fields).

use glam::UVec2;

use super::astar::{AllPairs, CostField, Graph, cost_field, distances_from};
use super::grid::{CellChange, CellRect, Components, DIRECTIONS, Grid};
use super::table::{MAX_TABLE_CELLS, NextHop};

/// Tuning of the region tree and the node graph.
///
/// Measured with `bench_roam --ours-only` (release build, this project's 2-core machine while
/// other builds ran, so times carry ±20 % noise), changing one parameter from the default:
/// median query time, then mean / max suboptimality against the `.scen` optima; "exact"
/// marks maps whose full crossing graph fits `cache_nodes` (optimal paths).
///
/// | change | bg512 (lattice) | maze512 (lattice) | den011d | arena |
/// |---|---|---|---|---|
/// | defaults | 39 µs, 0.11 / 2.38 %; 39 MiB, 0.5 s build | 96 µs, 0 / 0 %; 84 MiB | 6.8 µs exact; 17 MiB | 2.3 µs exact; 6 MiB |
/// | `region_size` 16, `min_size` 4 | 104 µs, 0.29 / 4.93 % | 256 µs | 53 µs, lattice, 0.24 / 6.4 % | 2.0 µs |
/// | `region_size` 32 | 68 µs, 0.20 / 3.69 % | 170 µs | 6.1 µs | 2.0 µs |
/// | `region_size` 128 | 39 µs, 0.08 / 1.89 %; 85 MiB, 1.4 s | 40 µs, exact; 155 MiB, 1.1 s | 11 µs (p95 706 µs) | 1.4 µs |
/// | `min_size` 4 / 16 | 43 / 42 µs, same paths | 103 / 97 µs | 8.3 / 8.0 µs | 1.3 / 2.1 µs |
/// | `r` 0.05 | 38 µs, 0.10 / 1.98 % | 94 µs | 11 µs | 10.4 µs: one A* leaf |
/// | `r` 0.5 | 91 µs, 0.24 / 3.69 % | 210 µs | 20 µs, lattice, 0.15 / 2.5 % | 2.3 µs |
/// | `spacing` 2 | 62 µs, 0.05 / 2.72 %; 72 MiB | 95 µs | (exact) | (exact) |
/// | `spacing` 8 | 31 µs, 0.22 / 6.63 % | 95 µs | (exact) | (exact) |
/// | `shortcut_window` 0 | 37 µs, 0.32 / 4.34 % | 92 µs | (exact) | (exact) |
/// | `landmarks` 0 / 16 | 69 / 45 µs | 323 / 96 µs | (exact) | (exact) |
/// | `cache_nodes` 0 | (lattice) | (lattice) | 12 µs, 0.10 / 2.5 % | 9.9 µs, 0.48 / 7.6 % |
///
/// In words: a larger R subdivides more regions into more, smaller leaves, so more nodes
/// and slower queries (the paper's "positive correlation with the search time"); larger
/// regions mean fewer nodes and faster lattice queries at the price of memory and build
/// time; `spacing` trades speed against detours; the shortcut pass halves the remaining
/// detours; landmarks (ALT) cut lattice-mode search 2–3× on obstacle-rich maps.
/// `short_query` made no difference on the corpus but cut the worst ratio on the seeded
/// random grids of the route tests from 1.22 to 1.09.
///
/// ```
/// use bevy_walkthrough::roam::{grid::Grid, hierarchy::{Hierarchy, HierarchyParams}};
/// let lattice = HierarchyParams { cache_nodes: 0, ..HierarchyParams::default() };
/// assert!(!Hierarchy::build(Grid::new(100, 100), lattice).unwrap().is_exact());
/// assert!(Hierarchy::build(Grid::new(100, 100), HierarchyParams::default()).unwrap().is_exact());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HierarchyParams {
    /// Side of the top regions, in cells (4 to 256).
    pub region_size: u32,
    /// Smallest side subdivision goes down to (1 to `region_size`).
    pub min_size: u32,
    /// Threshold R on the obstacle ratio E (0 to 1).
    pub r: f32,
    /// Lattice step of nodes along long entrances in lattice mode (≥ 1).
    pub spacing: u32,
    /// Lattice mode: how many nodes ahead the shortcut pass looks (0 turns it off).
    pub shortcut_window: usize,
    /// Lattice mode: start–goal octile distance up to which a bounded A* is also run.
    pub short_query: u32,
    /// Largest exact node graph whose all-pairs distances are cached (0 to 65,535).
    pub cache_nodes: usize,
    /// Lattice mode: landmarks of the ALT heuristic (0 to 64; 0 leaves plain octile).
    pub landmarks: usize,
    /// Grids of at most this many cells (blocked included; 0 to
    /// [`MAX_TABLE_CELLS`](super::table::MAX_TABLE_CELLS)) get a next-hop table
    /// ([`super::table`]) instead of the all-pairs node cache, so a query is a table walk.
    pub table_cells: usize,
}

impl Default for HierarchyParams {
    fn default() -> Self {
        Self {
            region_size: 64,
            min_size: 8,
            r: 0.2,
            spacing: 4,
            shortcut_window: 6,
            short_query: 24,
            cache_nodes: 2048,
            landmarks: 8,
            table_cells: 4096,
        }
    }
}

/// Why a hierarchy could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HierarchyError {
    /// A parameter is out of its documented range.
    #[error("invalid hierarchy parameter: {0}")]
    InvalidParams(&'static str),
}

/// What the paper's E-vs-R rules decided for a region.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Rule {
    /// E = 0: no obstacle; crossed in a straight (octile) line.
    Straight,
    /// 0 < E < R: split into quadrants.
    Subdivide,
    /// E ≥ R (or a sparse region at the minimum size): searched with A*.
    AStar,
}

/// The paper's rule for a region of obstacle ratio `e` and longest side `side`.
///
/// ```
/// use bevy_walkthrough::roam::hierarchy::{classify, Rule};
/// assert_eq!(classify(0.0, 0.2, 16, 4), Rule::Straight);
/// assert_eq!(classify(0.1, 0.2, 16, 4), Rule::Subdivide);
/// assert_eq!(classify(0.1, 0.2, 4, 4), Rule::AStar);
/// assert_eq!(classify(0.5, 0.2, 16, 4), Rule::AStar);
/// ```
pub fn classify(e: f32, r: f32, side: u32, min_size: u32) -> Rule {
    if e == 0.0 {
        Rule::Straight
    } else if e < r && side > min_size {
        Rule::Subdivide
    } else {
        Rule::AStar
    }
}

/// How a [`Hierarchy`] answers queries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlanMode {
    /// A small grid: a next-hop table row is walked (optimal paths).
    Table,
    /// Every crossing is a node and all-pairs node distances are cached: optimal paths.
    Exact,
    /// Nodes on a `spacing` lattice, A* over the node graph: near-optimal paths.
    Lattice,
}

/// One region of the tree, as decided at build time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// Its cells.
    pub rect: CellRect,
    /// Obstacle ratio E = blocked cells / cells.
    pub obstacle_ratio: f32,
    /// The rule E vs R chose.
    pub rule: Rule,
    /// 0 for a top region, +1 per subdivision.
    pub depth: u32,
}

#[derive(Debug, Clone)]
pub(super) struct Leaf {
    pub(super) rect: CellRect,
    pub(super) straight: bool,
    /// Node ids, in (row, column) order.
    pub(super) nodes: Vec<u32>,
    /// AStar leaves, cell-major: `dist[local * t + slot]` is the in-leaf distance from a
    /// cell to node `slot`, so one cell's distances to all nodes are contiguous.
    pub(super) dist: Vec<f32>,
    /// AStar leaves, node-major: `next[slot * n + local]`, the next cell toward node `slot`.
    pub(super) next: Vec<u16>,
    /// Intra-leaf edges, CSR by slot: `edges[edge_at[slot]..edge_at[slot + 1]]` holds
    /// (slot, cost); an edge matched exactly through a third node is left out.
    pub(super) edge_at: Vec<u32>,
    pub(super) edges: Vec<(u32, f32)>,
}

impl Leaf {
    /// Fills the cell-major distances and the steps from per-node fields.
    fn set_fields(&mut self, fields: Vec<CostField>) {
        let (t, n) = (fields.len(), self.rect.area());
        self.dist = (0..n * t).map(|k| fields[k % t].dist[k / t]).collect();
        self.next = fields.into_iter().flat_map(|f| f.next).collect();
    }

    /// Builds the intra-leaf edges from the node-to-node costs (octile in a Straight leaf),
    /// leaving out `a → b` when some `c` gives `d(a, c) + d(c, b) <= d(a, b)`: every
    /// distance is kept, most edges of open leaves go.
    fn set_edges(&mut self, cells: &[UVec2]) {
        let t = cells.len();
        let d: Vec<f32> = (0..t * t)
            .map(|k| match self.straight {
                true => octile32(cells[k / t], cells[k % t]),
                false => self.dist[self.rect.local(cells[k / t]) * t + k % t],
            })
            .collect();
        self.edge_at = vec![0];
        self.edges.clear();
        for a in 0..t {
            for b in (0..t).filter(|&b| b != a && d[a * t + b].is_finite()) {
                let ab = d[a * t + b];
                let through =
                    (0..t).any(|c| c != a && c != b && d[a * t + c] + d[c * t + b] <= ab + 1e-4);
                if !through {
                    self.edges.push((b as u32, ab));
                }
            }
            self.edge_at.push(self.edges.len() as u32);
        }
    }
}

#[derive(Debug, Clone, Copy)]
pub(super) struct Node {
    pub(super) cell: UVec2,
    pub(super) leaf: u32,
    pub(super) slot: u32,
}

/// One top region's subtree: its regions in pre-order and its leaves (rect, Straight?).
#[derive(Debug, Clone)]
pub(super) struct Top {
    regions: Vec<Region>,
    leaves: Vec<(CellRect, bool)>,
}

/// The region tree, its border nodes and caches, over an owned grid.
#[derive(Debug, Clone)]
pub struct Hierarchy {
    pub(super) grid: Grid,
    pub(super) params: HierarchyParams,
    pub(super) components: Components,
    /// Per top region: its regions (pre-order) and its leaves (rect, straight).
    pub(super) tops: Vec<Top>,
    pub(super) leaves: Vec<Leaf>,
    pub(super) leaf_of: Vec<u32>,
    pub(super) nodes: Vec<Node>,
    /// CSR of inter-leaf edges: `inter[inter_at[n]..inter_at[n + 1]]`.
    pub(super) inter_at: Vec<u32>,
    pub(super) inter: Vec<u32>,
    pub(super) cache: Option<AllPairs>,
    /// Lattice mode: node-graph distances from each landmark, node-major
    /// (`landmark_dist[node * L + l]`), for the ALT heuristic.
    pub(super) landmark_dist: Vec<f32>,
    /// Small grids: the next-hop table that answers every query.
    pub(super) table: Option<NextHop>,
}

fn check(p: &HierarchyParams) -> Result<(), HierarchyError> {
    let bad = |why| Err(HierarchyError::InvalidParams(why));
    if !(4..=256).contains(&p.region_size) {
        return bad("region_size must be 4 to 256 (cost fields index cells with u16)");
    }
    if p.min_size == 0 || p.min_size > p.region_size {
        return bad("min_size must be 1 to region_size");
    }
    if !(0.0..=1.0).contains(&p.r) {
        return bad("r must be between 0 and 1");
    }
    if p.spacing == 0 {
        return bad("spacing must be at least 1");
    }
    if p.cache_nodes > u16::MAX as usize {
        return bad("cache_nodes must be at most 65535");
    }
    if p.landmarks > 64 {
        return bad("landmarks must be at most 64");
    }
    if p.table_cells > MAX_TABLE_CELLS {
        return bad("table_cells must be at most 16384");
    }
    Ok(())
}

impl Hierarchy {
    /// Builds the tree, nodes and caches for `grid`.
    ///
    /// ```
    /// use bevy_walkthrough::roam::{grid::Grid, hierarchy::{Hierarchy, HierarchyParams}};
    /// use glam::UVec2;
    /// let mut grid = Grid::new(32, 32);
    /// for y in 0..28 {
    ///     grid.set_blocked(UVec2::new(16, y), true);
    /// }
    /// let h = Hierarchy::build(grid, HierarchyParams::default()).unwrap();
    /// let route = h.plan_once(UVec2::new(2, 2), UVec2::new(30, 2)).unwrap();
    /// assert!(route.path.cost >= 28.0 + 2.0 * 24.0 * 0.4142);
    /// assert!(route.path.cells.iter().all(|c| h.grid().is_free(*c)));
    /// ```
    pub fn build(grid: Grid, params: HierarchyParams) -> Result<Self, HierarchyError> {
        check(&params)?;
        let tops = (0..top_count(&grid, &params))
            .map(|i| split_region(&grid, &params, top_rect(&grid, &params, i)))
            .collect();
        let mut h = Self {
            components: Components::new(&grid),
            leaf_of: vec![0; grid.len()],
            grid,
            params,
            tops,
            leaves: Vec::new(),
            nodes: Vec::new(),
            inter_at: Vec::new(),
            inter: Vec::new(),
            cache: None,
            landmark_dist: Vec::new(),
            table: None,
        };
        h.link(None);
        Ok(h)
    }

    /// The grid planned on.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The parameters it was built with.
    pub fn params(&self) -> &HierarchyParams {
        &self.params
    }

    /// Every region of the tree (pre-order within each top region), for tests and gizmos.
    ///
    /// ```
    /// use bevy_walkthrough::roam::{grid::Grid, hierarchy::{classify, Hierarchy, HierarchyParams, Rule}};
    /// use glam::UVec2;
    /// let mut grid = Grid::new(64, 64);
    /// grid.set_blocked(UVec2::new(3, 3), true);
    /// let p = HierarchyParams::default();
    /// let h = Hierarchy::build(grid, p).unwrap();
    /// for r in h.regions() {
    ///     let side = r.rect.width().max(r.rect.height());
    ///     assert_eq!(r.rule, classify(r.obstacle_ratio, p.r, side, p.min_size));
    /// }
    /// // One blocked cell: the 64×64 top region and the quadrants holding it subdivide.
    /// assert_eq!(h.regions().filter(|r| r.rule == Rule::Subdivide).count(), 3);
    /// ```
    pub fn regions(&self) -> impl Iterator<Item = &Region> {
        self.tops.iter().flat_map(|t| t.regions.iter())
    }

    /// Number of leaves.
    pub fn leaf_count(&self) -> usize {
        self.leaves.len()
    }

    /// Number of border nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The border nodes' cells.
    pub fn node_cells(&self) -> impl Iterator<Item = UVec2> + '_ {
        self.nodes.iter().map(|n| n.cell)
    }

    /// Whether every crossing is a node and all-pairs distances are cached (exact mode).
    pub fn is_exact(&self) -> bool {
        self.cache.is_some()
    }

    /// How queries are answered.
    pub fn mode(&self) -> PlanMode {
        if self.table.is_some() {
            PlanMode::Table
        } else if self.cache.is_some() {
            PlanMode::Exact
        } else {
            PlanMode::Lattice
        }
    }

    /// Bytes held by cost fields, leaf matrices and the exact cache.
    pub fn cache_bytes(&self) -> usize {
        let leaf = |l: &Leaf| l.edges.len() * 8 + l.dist.len() * 4 + l.next.len() * 2;
        let cache = self.cache.as_ref().map_or(0, AllPairs::bytes);
        let table = self.table.as_ref().map_or(0, NextHop::bytes);
        self.leaves.iter().map(leaf).sum::<usize>() + cache + table
    }

    /// Whether any path joins `a` and `b`.
    pub fn connected(&self, a: UVec2, b: UVec2) -> bool {
        self.components.connected(&self.grid, a, b)
    }

    /// Sets one cell and rebuilds what it touches; returns the change, if any.
    ///
    /// ```
    /// use bevy_walkthrough::roam::{grid::Grid, hierarchy::{Hierarchy, HierarchyParams}};
    /// use glam::UVec2;
    /// let mut h = Hierarchy::build(Grid::new(3, 1), HierarchyParams::default()).unwrap();
    /// assert!(h.connected(UVec2::new(0, 0), UVec2::new(2, 0)));
    /// assert!(h.set_blocked(UVec2::new(1, 0), true).is_some());
    /// assert!(!h.connected(UVec2::new(0, 0), UVec2::new(2, 0)));
    /// ```
    pub fn set_blocked(&mut self, cell: UVec2, blocked: bool) -> Option<CellChange> {
        self.apply([(cell, blocked)]).into_iter().next()
    }

    /// Sets many cells, then rebuilds once (see the module docs). Returns the changes made.
    ///
    /// ```
    /// use bevy_walkthrough::roam::{grid::Grid, hierarchy::{Hierarchy, HierarchyParams}};
    /// use glam::UVec2;
    /// let mut h = Hierarchy::build(Grid::new(16, 8), HierarchyParams::default()).unwrap();
    /// let wall: Vec<_> = (0..8).map(|y| (UVec2::new(8, y), true)).collect();
    /// assert_eq!(h.apply(wall).len(), 8);
    /// assert!(h.plan_once(UVec2::new(0, 0), UVec2::new(15, 0)).is_none());
    /// ```
    pub fn apply(&mut self, cells: impl IntoIterator<Item = (UVec2, bool)>) -> Vec<CellChange> {
        let changes: Vec<CellChange> = cells
            .into_iter()
            .filter_map(|(c, b)| self.grid.set_blocked(c, b))
            .collect();
        let Some(first) = changes.first() else {
            return changes;
        };
        let dirty = changes.iter().fold(CellRect::cell(first.cell), |r, c| {
            r.union(&CellRect::cell(c.cell))
        });
        // A diagonal move's legality depends on cells one step away: widen by one.
        let dirty = dirty.grown(1, self.grid.width(), self.grid.height());
        for i in 0..self.tops.len() {
            let rect = top_rect(&self.grid, &self.params, i);
            if rect.intersects(&dirty) {
                self.tops[i] = split_region(&self.grid, &self.params, rect);
            }
        }
        self.components = Components::new(&self.grid);
        self.link(Some(dirty));
        changes
    }

    /// Flattens the leaves, finds nodes and edges, rebuilds cost fields (keeping, with
    /// `dirty`, those of leaves outside it whose node cells did not change) and the cache.
    fn link(&mut self, dirty: Option<CellRect>) {
        let mut old = self.take_leaves();
        let leaf = |&(rect, straight): &(CellRect, bool)| Leaf {
            rect,
            straight,
            nodes: Vec::new(),
            dist: Vec::new(),
            next: Vec::new(),
            edge_at: Vec::new(),
            edges: Vec::new(),
        };
        self.leaves = self
            .tops
            .iter()
            .flat_map(|t| t.leaves.iter())
            .map(leaf)
            .collect();
        for (i, leaf) in self.leaves.iter().enumerate() {
            for y in leaf.rect.min.y..leaf.rect.max.y {
                let row = y as usize * self.grid.width() as usize;
                let r = row + leaf.rect.min.x as usize..row + leaf.rect.max.x as usize;
                self.leaf_of[r].fill(i as u32);
            }
        }
        let mut cells = crossings(&self.grid, &self.leaves, &self.leaf_of, 1);
        let exact = cells.len() <= self.params.cache_nodes;
        if !exact {
            cells = crossings(&self.grid, &self.leaves, &self.leaf_of, self.params.spacing);
        }
        self.make_nodes(cells);
        for li in 0..self.leaves.len() {
            self.fill_leaf(li, dirty, &mut old);
        }
        self.cache = None;
        self.table = None;
        let small = self.grid.len() <= self.params.table_cells;
        self.table = small.then(|| NextHop::build(&self.grid).ok()).flatten();
        let table = self.table.is_some();
        self.cache = (exact && !table).then(|| AllPairs::new(&*self));
        self.landmark_dist = if exact || table {
            Vec::new()
        } else {
            self.landmarks()
        };
    }

    /// The current leaves with their node cells, sorted by corner, for reuse by `fill_leaf`.
    fn take_leaves(&mut self) -> Vec<(Vec<UVec2>, Leaf)> {
        let mut old: Vec<(Vec<UVec2>, Leaf)> = std::mem::take(&mut self.leaves)
            .into_iter()
            .map(|l| {
                (
                    l.nodes
                        .iter()
                        .map(|&n| self.nodes[n as usize].cell)
                        .collect(),
                    l,
                )
            })
            .collect();
        old.sort_by_key(|(_, l)| (l.rect.min.y, l.rect.min.x));
        old
    }

    /// Cost fields (reused from `old` when the leaf lies outside `dirty` and has the same
    /// rectangle and node cells) and pruned edges of leaf `li`.
    fn fill_leaf(&mut self, li: usize, dirty: Option<CellRect>, old: &mut [(Vec<UVec2>, Leaf)]) {
        let leaf = &self.leaves[li];
        let (rect, straight) = (leaf.rect, leaf.straight);
        let cells: Vec<UVec2> = leaf
            .nodes
            .iter()
            .map(|&n| self.nodes[n as usize].cell)
            .collect();
        if !straight {
            let key = (rect.min.y, rect.min.x);
            let reuse = dirty
                .filter(|d| !rect.intersects(d))
                .and_then(|_| {
                    old.binary_search_by_key(&key, |(_, l)| (l.rect.min.y, l.rect.min.x))
                        .ok()
                })
                .filter(|&at| old[at].1.rect == rect && old[at].0 == cells);
            match reuse {
                Some(at) => {
                    let kept = &mut old[at].1;
                    self.leaves[li].dist = std::mem::take(&mut kept.dist);
                    self.leaves[li].next = std::mem::take(&mut kept.next);
                }
                None => {
                    let fields = cells
                        .iter()
                        .map(|&c| cost_field(&self.grid, rect, c))
                        .collect();
                    self.leaves[li].set_fields(fields);
                }
            }
        }
        self.leaves[li].set_edges(&cells);
    }

    /// Picks landmarks by farthest-point sampling over the node graph (each new one the
    /// node farthest from those chosen, among the reachable) and returns their distances,
    /// node-major. `|d(L, goal) − d(L, v)|` then bounds `d(v, goal)` from below (ALT).
    fn landmarks(&self) -> Vec<f32> {
        let (k, count) = (
            self.nodes.len(),
            self.params.landmarks.min(self.nodes.len()),
        );
        let mut rows: Vec<Vec<f32>> = Vec::with_capacity(count);
        let mut nearest = vec![f32::INFINITY; k];
        let mut next = distances_from(self, 0)
            .iter()
            .enumerate()
            .filter(|(_, d)| d.is_finite())
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(i, _)| i);
        while let (Some(l), true) = (next, rows.len() < count) {
            let row = distances_from(self, l as u32);
            for (n, d) in nearest.iter_mut().zip(&row) {
                *n = n.min(*d);
            }
            rows.push(row);
            let far = nearest
                .iter()
                .enumerate()
                .filter(|(_, d)| d.is_finite() && **d > 0.0);
            next = far.max_by(|a, b| a.1.total_cmp(b.1)).map(|(i, _)| i);
        }
        (0..k * rows.len())
            .map(|i| rows[i % rows.len()][i / rows.len()])
            .collect()
    }

    /// Numbers the node cells (sorted by leaf, row, column) and joins every legal move
    /// between nodes of different leaves.
    fn make_nodes(&mut self, mut cells: Vec<UVec2>) {
        let leaf_of = |c: UVec2| self.leaf_of[self.grid.index(c)];
        cells.sort_by_key(|&c| (leaf_of(c), c.y, c.x));
        cells.dedup();
        let mut id_of = vec![u32::MAX; self.grid.len()];
        let mut nodes = Vec::with_capacity(cells.len());
        for (id, &cell) in cells.iter().enumerate() {
            let leaf = leaf_of(cell);
            let list = &mut self.leaves[leaf as usize].nodes;
            list.push(id as u32);
            nodes.push(Node {
                cell,
                leaf,
                slot: list.len() as u32 - 1,
            });
            id_of[self.grid.index(cell)] = id as u32;
        }
        self.inter_at = vec![0];
        self.inter.clear();
        for node in &nodes {
            let mask = self.grid.moves(self.grid.index(node.cell));
            for (d, &(dx, dy)) in DIRECTIONS.iter().enumerate() {
                let Some(n) = self.grid.offset(node.cell, dx, dy) else {
                    continue;
                };
                let id = id_of[self.grid.index(n)];
                if mask & (1 << d) != 0 && id != u32::MAX && leaf_of(n) != node.leaf {
                    self.inter.push(id);
                }
            }
            self.inter_at.push(self.inter.len() as u32);
        }
        self.nodes = nodes;
    }
}

/// The border-node graph: intra-leaf edges (pruned) and inter-leaf moves.
impl Graph for Hierarchy {
    fn node_count(&self) -> usize {
        self.nodes.len()
    }

    fn for_each_edge(&self, u: u32, mut f: impl FnMut(u32, f32)) {
        let node = self.nodes[u as usize];
        let leaf = &self.leaves[node.leaf as usize];
        let slot = node.slot as usize;
        let (a, b) = (leaf.edge_at[slot] as usize, leaf.edge_at[slot + 1] as usize);
        for &(v, c) in &leaf.edges[a..b] {
            f(leaf.nodes[v as usize], c);
        }
        let (a, b) = (
            self.inter_at[u as usize] as usize,
            self.inter_at[u as usize + 1] as usize,
        );
        for &v in &self.inter[a..b] {
            f(v, octile32(node.cell, self.nodes[v as usize].cell));
        }
    }
}

fn top_count(grid: &Grid, p: &HierarchyParams) -> usize {
    grid.width().div_ceil(p.region_size) as usize * grid.height().div_ceil(p.region_size) as usize
}

fn top_rect(grid: &Grid, p: &HierarchyParams, i: usize) -> CellRect {
    let across = grid.width().div_ceil(p.region_size) as usize;
    let min = UVec2::new((i % across) as u32, (i / across) as u32) * p.region_size;
    CellRect::new(
        min,
        (min + p.region_size).min(UVec2::new(grid.width(), grid.height())),
    )
}

/// Applies the E-vs-R rules to one top region: its regions (pre-order) and leaves.
fn split_region(grid: &Grid, p: &HierarchyParams, top: CellRect) -> Top {
    let (mut regions, mut leaves) = (Vec::new(), Vec::new());
    let mut stack = vec![(top, 0)];
    while let Some((rect, depth)) = stack.pop() {
        let e = grid.blocked_in(rect) as f32 / rect.area() as f32;
        let rule = classify(e, p.r, rect.width().max(rect.height()), p.min_size);
        regions.push(Region {
            rect,
            obstacle_ratio: e,
            rule,
            depth,
        });
        if rule != Rule::Subdivide {
            leaves.push((rect, rule == Rule::Straight));
            continue;
        }
        let mid = rect.min + UVec2::new(rect.width().div_ceil(2), rect.height().div_ceil(2));
        for (y0, y1) in [(mid.y, rect.max.y), (rect.min.y, mid.y)] {
            for (x0, x1) in [(mid.x, rect.max.x), (rect.min.x, mid.x)] {
                if x1 > x0 && y1 > y0 {
                    stack.push((
                        CellRect::new(UVec2::new(x0, y0), UVec2::new(x1, y1)),
                        depth + 1,
                    ));
                }
            }
        }
    }
    Top { regions, leaves }
}

/// Node cells on both sides of every leaf's east and south borders (see the module docs).
fn crossings(grid: &Grid, leaves: &[Leaf], leaf_of: &[u32], spacing: u32) -> Vec<UVec2> {
    let mut out = Vec::new();
    for leaf in leaves {
        let r = leaf.rect;
        if r.max.x < grid.width() {
            let east =
                (r.min.y..r.max.y).map(|y| (UVec2::new(r.max.x - 1, y), UVec2::new(r.max.x, y), y));
            runs(grid, leaf_of, east, spacing, &mut out);
        }
        if r.max.y < grid.height() {
            let south =
                (r.min.x..r.max.x).map(|x| (UVec2::new(x, r.max.y - 1), UVec2::new(x, r.max.y), x));
            runs(grid, leaf_of, south, spacing, &mut out);
        }
    }
    out
}

/// Splits one border into entrance runs (free on both sides, one neighbour leaf) and emits
/// both cells of each run end and of each lattice position.
fn runs(
    grid: &Grid,
    leaf_of: &[u32],
    border: impl Iterator<Item = (UVec2, UVec2, u32)>,
    spacing: u32,
    out: &mut Vec<UVec2>,
) {
    let mut run: Vec<(UVec2, UVec2, u32)> = Vec::new();
    let mut flush = |run: &mut Vec<(UVec2, UVec2, u32)>| {
        let last = run.len().saturating_sub(1);
        for (i, &(a, b, t)) in run.iter().enumerate() {
            if i == 0 || i == last || t % spacing == 0 {
                out.extend([a, b]);
            }
        }
        run.clear();
    };
    let mut prev = u32::MAX;
    for (a, b, t) in border {
        let open = grid.is_free(a) && grid.is_free(b);
        let neighbour = leaf_of[grid.index(b)];
        if !open || neighbour != prev {
            flush(&mut run);
        }
        prev = neighbour;
        if open {
            run.push((a, b, t));
        }
    }
    flush(&mut run);
}

/// Octile distance in `f32`, for the node graph.
pub(super) fn octile32(a: UVec2, b: UVec2) -> f32 {
    let dx = a.x.abs_diff(b.x) as f32;
    let dy = a.y.abs_diff(b.y) as f32;
    dx.max(dy) + (std::f32::consts::SQRT_2 - 1.0) * dx.min(dy)
}

#[cfg(test)]
pub(super) mod tests {
    use super::super::astar::find_path;
    use super::*;

    /// A seeded random grid (xorshift64*).
    pub(in super::super) fn random_grid(w: u32, h: u32, density: f64, seed: u64) -> Grid {
        let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let blocked = (0..w * h)
            .map(|_| {
                x ^= x >> 12;
                x ^= x << 25;
                x ^= x >> 27;
                let unit =
                    (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
                unit < density
            })
            .collect();
        Grid::from_blocked(w, h, blocked)
    }

    /// Parameters without the next-hop table, so the node graph is what gets tested.
    fn params(region_size: u32, min_size: u32, r: f32) -> HierarchyParams {
        HierarchyParams {
            region_size,
            min_size,
            r,
            table_cells: 0,
            ..HierarchyParams::default()
        }
    }

    #[test]
    fn every_region_rule_matches_its_obstacle_ratio_and_leaves_tile_the_grid() {
        for (seed, density, p) in [
            (1, 0.05, params(16, 4, 0.2)),
            (2, 0.15, params(16, 2, 0.1)),
            (3, 0.30, params(32, 8, 0.5)),
            (4, 0.02, params(8, 8, 0.0)),
        ] {
            let grid = random_grid(45, 37, density, seed);
            let h = Hierarchy::build(grid.clone(), p).unwrap();
            let mut cover = vec![0u32; grid.len()];
            for region in h.regions() {
                let r = region.rect;
                let blocked = (0..r.area()).filter(|&i| grid.is_blocked(r.at(i))).count();
                assert_eq!(region.obstacle_ratio, blocked as f32 / r.area() as f32);
                let side = r.width().max(r.height());
                assert_eq!(
                    region.rule,
                    classify(region.obstacle_ratio, p.r, side, p.min_size)
                );
                if region.depth == 0 {
                    assert_eq!(r.min % p.region_size, UVec2::ZERO);
                    assert!(r.width() == p.region_size || r.max.x == 45);
                }
                if region.rule != Rule::Subdivide {
                    (0..r.area()).for_each(|i| cover[grid.index(r.at(i))] += 1);
                }
            }
            assert!(
                cover.iter().all(|&c| c == 1),
                "leaves must tile the grid once"
            );
        }
    }

    #[test]
    fn invalid_parameters_are_rejected() {
        let g = Grid::new(8, 8);
        for p in [
            params(2, 1, 0.2),
            params(512, 8, 0.2),
            params(16, 0, 0.2),
            params(16, 32, 0.2),
            params(16, 4, 1.5),
            HierarchyParams {
                spacing: 0,
                ..HierarchyParams::default()
            },
            HierarchyParams {
                cache_nodes: 70_000,
                ..HierarchyParams::default()
            },
            HierarchyParams {
                table_cells: 1 << 20,
                ..HierarchyParams::default()
            },
        ] {
            assert!(Hierarchy::build(g.clone(), p).is_err(), "{p:?}");
        }
    }

    #[test]
    fn exact_graph_distances_are_grid_distances() {
        let grid = random_grid(40, 40, 0.2, 7);
        let h = Hierarchy::build(grid.clone(), params(16, 4, 0.2)).unwrap();
        assert!(h.is_exact());
        let cache = h.cache.as_ref().unwrap();
        let k = h.node_count() as u32;
        for u in (0..k).step_by(7) {
            for v in (0..k).step_by(11) {
                let (a, b) = (h.nodes[u as usize].cell, h.nodes[v as usize].cell);
                match find_path(&grid, a, b) {
                    Some(p) => assert!((cache.dist(u, v) as f64 - p.cost).abs() < 1e-3, "{a} {b}"),
                    None => assert!(cache.dist(u, v).is_infinite()),
                }
            }
        }
    }

    #[test]
    fn lattice_mode_is_used_when_the_full_graph_is_too_big() {
        let grid = random_grid(40, 40, 0.1, 8);
        let small = HierarchyParams {
            cache_nodes: 0,
            ..params(16, 4, 0.2)
        };
        let h = Hierarchy::build(grid.clone(), small).unwrap();
        assert!(!h.is_exact());
        let full = Hierarchy::build(grid, params(16, 4, 0.2)).unwrap();
        assert!(h.node_count() < full.node_count());
    }
}
