//! Build step 2, border nodes: entrance runs between leaves, their node cells and the moves
//! joining nodes of different leaves.

use glam::UVec2;

use super::super::grid::{DIRECTIONS, Grid};
use super::{Hierarchy, Leaf, Node};

impl Hierarchy {
    /// Numbers the node cells (sorted by leaf, row, column) and joins every legal move
    /// between nodes of different leaves.
    pub(super) fn make_nodes(&mut self, mut cells: Vec<UVec2>) {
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

/// Node cells on both sides of every leaf's east and south borders (see the module docs).
pub(super) fn crossings(grid: &Grid, leaves: &[Leaf], leaf_of: &[u32], spacing: u32) -> Vec<UVec2> {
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
