//! Build steps 3–6 put together: leaves flattened, nodes placed, leaf cost fields and pruned
//! edges (reused where nothing changed), then the table, the exact cache or the landmarks.

use glam::UVec2;

use super::super::astar::{AllPairs, CostField, cost_field};
use super::super::grid::CellRect;
use super::super::table::NextHop;
use super::border::crossings;
use super::graph::octile32;
use super::{Hierarchy, Leaf};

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

impl Hierarchy {
    /// Flattens the leaves, finds nodes and edges, rebuilds cost fields (keeping, with
    /// `dirty`, those of leaves outside it whose node cells did not change) and the cache.
    pub(super) fn link(&mut self, dirty: Option<CellRect>) {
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
}
