//! The border-node graph as the searches see it, its landmarks (ALT), and the octile metric.

use glam::UVec2;

use super::super::astar::{Graph, distances_from};
use super::Hierarchy;

impl Hierarchy {
    /// Picks landmarks by farthest-point sampling over the node graph (each new one the
    /// node farthest from those chosen, among the reachable) and returns their distances,
    /// node-major. `|d(L, goal) − d(L, v)|` then bounds `d(v, goal)` from below (ALT).
    pub(super) fn landmarks(&self) -> Vec<f32> {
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

/// Octile distance in `f32`, for the node graph.
pub(in crate::roam::core) fn octile32(a: UVec2, b: UVec2) -> f32 {
    let dx = a.x.abs_diff(b.x) as f32;
    let dy = a.y.abs_diff(b.y) as f32;
    dx.max(dy) + (std::f32::consts::SQRT_2 - 1.0) * dx.min(dy)
}
