//! Parents before children: keyframer parents resolved by id, cycles and too-deep chains cut.

use std::collections::HashMap;

use super::super::error::Warning;
use super::super::model::Keyframer;
use super::MAX_DEPTH;

/// Keyframer nodes in an order where parents come first, each with its parent's position in
/// `kf.nodes`. Unknown parents, cycles and too-deep chains are cut with a warning.
pub(super) fn hierarchy_order(
    kf: &Keyframer,
    warnings: &mut Vec<Warning>,
) -> Vec<(usize, Option<usize>)> {
    let mut parent = parents_by_id(kf, warnings);
    let depth = chain_depths(kf, &mut parent, warnings);
    let mut order: Vec<usize> = (0..kf.nodes.len()).collect();
    order.sort_by_key(|&i| (depth[i].unwrap_or(0), i));
    order.into_iter().map(|i| (i, parent[i])).collect()
}

/// Each node's parent as a position in `kf.nodes`; a parent id that names no node makes the
/// node a root, with a warning.
fn parents_by_id(kf: &Keyframer, warnings: &mut Vec<Warning>) -> Vec<Option<usize>> {
    let by_id: HashMap<u16, usize> = kf
        .nodes
        .iter()
        .enumerate()
        .map(|(i, n)| (n.id, i))
        .collect();
    kf.nodes
        .iter()
        .map(|node| {
            let p = node.parent?;
            let found = by_id.get(&p).copied();
            if found.is_none() {
                warnings.push(Warning {
                    offset: 0,
                    message: format!("node {:?}: parent id {p} not found; made a root", node.name),
                });
            }
            found
        })
        .collect()
}

/// Depth by walking up each chain once (memoised); a walk that meets itself is a cycle,
/// cut at the node where it closes; a node deeper than [`MAX_DEPTH`] is cut from its parent.
fn chain_depths(
    kf: &Keyframer,
    parent: &mut [Option<usize>],
    warnings: &mut Vec<Warning>,
) -> Vec<Option<usize>> {
    let n = kf.nodes.len();
    let mut depth: Vec<Option<usize>> = vec![None; n];
    let mut on_chain = vec![usize::MAX; n];
    for start in 0..n {
        let mut chain = Vec::new();
        let mut at = start;
        let mut d = loop {
            if let Some(d) = depth[at] {
                break d + 1;
            }
            if on_chain[at] == start {
                warnings.push(Warning {
                    offset: 0,
                    message: format!(
                        "node {:?}: parent chain loops; made a root",
                        kf.nodes[at].name
                    ),
                });
                parent[at] = None;
                depth[at] = Some(0);
                chain.retain(|&c| c != at);
                break 1;
            }
            chain.push(at);
            on_chain[at] = start;
            match parent[at] {
                Some(p) => at = p,
                None => break 0,
            }
        };
        for &c in chain.iter().rev() {
            if d > MAX_DEPTH {
                warnings.push(Warning {
                    offset: 0,
                    message: format!(
                        "node {:?} is deeper than {MAX_DEPTH} levels; made a root",
                        kf.nodes[c].name
                    ),
                });
                parent[c] = None;
                d = 0;
            }
            depth[c] = Some(d);
            d += 1;
        }
    }
    depth
}
