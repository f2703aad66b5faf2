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
//! 3. **Leaf caches.** An AStar leaf keeps, per node, a [`CostField`](super::astar::CostField) (distance and next step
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

mod border;
mod graph;
mod link;
mod params;
#[cfg(test)]
pub(super) mod tests;
mod tree;

use glam::UVec2;

use super::astar::AllPairs;
use super::grid::{CellChange, CellRect, Components, Grid};
use super::table::NextHop;
use params::check;
use tree::{split_region, top_count, top_rect};

pub(super) use graph::octile32;
pub use params::{HierarchyError, HierarchyParams};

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
}
