//! Step 1, tiling: an adaptive quadtree or octree over the scene's items, cut until every
//! leaf is within a triangle and byte budget. Items go whole to the child their centre falls
//! in, so a building is never split between tiles; an item over the budget that may be cut
//! ([`SceneItem::keep_whole`] false) is first cut into pieces by space.
//!
//! A node splits along the axes whose spread of item centres is at least half the largest
//! spread: a flat city gives a quadtree (east and south), a compact heap an octree, a tall
//! tower a binary tree by height.

use glam::Vec3;

use super::scene::{SceneItem, TileScene};
use crate::mesh::core::MeshData;

/// Budgets of [`build_tree`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TilingOptions {
    /// Most triangles in one tile's content (default 20,000).
    pub max_triangles: usize,
    /// Most bytes of one tile's vertex and index data, as [`estimated_bytes`] counts them
    /// (default 1 MiB).
    pub max_bytes: usize,
    /// Deepest level (the root is 0; default 16).
    pub max_depth: u32,
}

impl Default for TilingOptions {
    fn default() -> Self {
        Self {
            max_triangles: 20_000,
            max_bytes: 1 << 20,
            max_depth: 16,
        }
    }
}

/// One tile of a [`TileTree`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TileNode {
    /// Items of a leaf (indices into [`TileScene::items`]); empty for an inner tile.
    pub items: Vec<u32>,
    /// Child tiles (indices into [`TileTree::nodes`]), after this one.
    pub children: Vec<u32>,
    /// Level; the root is 0.
    pub depth: u32,
    /// A name unique in the tree, the path of child numbers from the root (`0`, `0_2`, …).
    pub name: String,
}

/// The tile tree; the root is `nodes[0]` and every parent comes before its children.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TileTree {
    /// Tiles.
    pub nodes: Vec<TileNode>,
}

impl TileTree {
    /// Items of every leaf below (and at) `node`.
    pub fn items_below(&self, node: usize) -> Vec<u32> {
        let mut out = Vec::new();
        let mut stack = vec![node];
        while let Some(n) = stack.pop() {
            out.extend(&self.nodes[n].items);
            stack.extend(self.nodes[n].children.iter().map(|&c| c as usize));
        }
        out
    }

    /// The deepest level.
    pub fn depth(&self) -> u32 {
        self.nodes.iter().map(|n| n.depth).max().unwrap_or(0)
    }
}

/// Bytes a mesh takes in a tile: per vertex a position, a normal and a feature id (28),
/// per triangle three 32-bit indices (12).
pub fn estimated_bytes(mesh: &MeshData) -> usize {
    mesh.vertex_count() * 28 + mesh.triangle_count() * 12
}

/// Cuts every item that may be cut and is over the budget into pieces within it (by the
/// median of its triangle centres along the longest axis, again and again); returns how
/// many pieces were added.
pub fn split_items(scene: &mut TileScene, options: &TilingOptions) -> usize {
    let before = scene.items.len();
    let over = |m: &MeshData| {
        m.triangle_count() > options.max_triangles.max(1) || estimated_bytes(m) > options.max_bytes
    };
    let mut i = 0;
    while i < scene.items.len() {
        let item = &scene.items[i];
        if item.keep_whole || item.mesh.triangle_count() < 2 || !over(&item.mesh) {
            i += 1;
            continue;
        }
        let (a, b) = halves(&item.mesh);
        let feature = item.feature;
        scene.items[i].mesh = a;
        scene.items.push(SceneItem {
            mesh: b,
            feature,
            keep_whole: false,
        });
    }
    scene.items.len() - before
}

/// The two halves of a mesh, by the median triangle centre along the longest axis.
fn halves(mesh: &MeshData) -> (MeshData, MeshData) {
    let centres: Vec<Vec3> = mesh
        .triangles()
        .map(|t| (t[0] + t[1] + t[2]) / 3.0)
        .collect();
    let (lo, hi) = bounds(&centres);
    let axis = (hi - lo).max_position();
    let mut order: Vec<u32> = (0..centres.len() as u32).collect();
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |&a, &b| {
        centres[a as usize][axis].total_cmp(&centres[b as usize][axis])
    });
    let mut side = vec![0u32; centres.len()];
    for &t in &order[mid..] {
        side[t as usize] = 1;
    }
    let labelled = MeshData {
        triangle_materials: side,
        ..mesh.clone()
    };
    let half = |s: u32| {
        let mut m = labelled.filter_triangles(|x| x == s);
        m.triangle_materials.clear();
        m
    };
    (half(0), half(1))
}

/// Builds the tile tree over the scene's items (call [`split_items`] first for items that
/// may be cut).
pub fn build_tree(scene: &TileScene, options: &TilingOptions) -> TileTree {
    let info: Vec<(Vec3, usize, usize)> = scene
        .items
        .iter()
        .map(|item| {
            let (lo, hi) = item.mesh.bounds().unwrap_or_default();
            let m = &item.mesh;
            ((lo + hi) * 0.5, m.triangle_count(), estimated_bytes(m))
        })
        .collect();
    let mut tree = TileTree::default();
    let all: Vec<u32> = (0..info.len() as u32)
        .filter(|&i| info[i as usize].1 > 0)
        .collect();
    grow(&mut tree, &info, all, 0, "0".into(), options);
    tree
}

/// Adds the node for `items` and, if it is over the budget, its children.
fn grow(
    tree: &mut TileTree,
    info: &[(Vec3, usize, usize)],
    items: Vec<u32>,
    depth: u32,
    name: String,
    options: &TilingOptions,
) -> u32 {
    let index = tree.nodes.len() as u32;
    let (tris, bytes) = items.iter().fold((0, 0), |(t, b), &i| {
        (t + info[i as usize].1, b + info[i as usize].2)
    });
    let within = tris <= options.max_triangles && bytes <= options.max_bytes;
    let groups = if within || items.len() < 2 || depth >= options.max_depth {
        Vec::new()
    } else {
        partition(info, &items)
    };
    if groups.len() < 2 {
        tree.nodes.push(TileNode {
            items,
            children: Vec::new(),
            depth,
            name,
        });
        return index;
    }
    tree.nodes.push(TileNode {
        depth,
        name: name.clone(),
        ..TileNode::default()
    });
    for (k, group) in groups.into_iter().enumerate() {
        let child = grow(tree, info, group, depth + 1, format!("{name}_{k}"), options);
        tree.nodes[index as usize].children.push(child);
    }
    index
}

/// Items grouped by the octant of their centre around the middle of the centres' box, on
/// the axes that spread at least half as much as the widest; empty groups left out.
fn partition(info: &[(Vec3, usize, usize)], items: &[u32]) -> Vec<Vec<u32>> {
    let centres: Vec<Vec3> = items.iter().map(|&i| info[i as usize].0).collect();
    let (lo, hi) = bounds(&centres);
    let spread = hi - lo;
    let widest = spread.max_element();
    if widest <= 0.0 {
        return Vec::new();
    }
    let mid = (lo + hi) * 0.5;
    let mut groups: [Vec<u32>; 8] = Default::default();
    for (&i, c) in items.iter().zip(&centres) {
        let mut octant = 0;
        for axis in 0..3 {
            if spread[axis] >= 0.5 * widest && c[axis] >= mid[axis] {
                octant |= 1 << axis;
            }
        }
        groups[octant].push(i);
    }
    groups.into_iter().filter(|g| !g.is_empty()).collect()
}

fn bounds(points: &[Vec3]) -> (Vec3, Vec3) {
    points.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    )
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::tiles::core::scene::TileMaterial;

    /// A row of `n` unit boxes (12 triangles each) along x, `gap` apart.
    fn boxes(n: usize, gap: f32, keep_whole: bool) -> TileScene {
        let mut scene = TileScene::new("box");
        let m = scene.add_material(TileMaterial {
            name: "m".into(),
            color: [1.0; 4],
            double_sided: false,
        });
        for i in 0..n {
            let f = scene.add_feature(Default::default(), m);
            let mut mesh = unit_box();
            mesh.positions
                .iter_mut()
                .for_each(|p| *p += Vec3::X * i as f32 * gap);
            scene.items.push(SceneItem {
                mesh,
                feature: f,
                keep_whole,
            });
        }
        scene
    }

    pub(crate) fn unit_box() -> MeshData {
        let positions = (0..8)
            .map(|i| Vec3::new((i & 1) as f32, (i >> 1 & 1) as f32, (i >> 2 & 1) as f32))
            .collect();
        let indices = vec![
            0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4,
            6, 1, 3, 5, 3, 7, 5,
        ];
        MeshData {
            positions,
            indices,
            ..MeshData::default()
        }
    }

    #[test]
    fn leaves_are_within_budget_and_hold_every_item_once() {
        let scene = boxes(100, 3.0, true);
        let options = TilingOptions {
            max_triangles: 60,
            ..TilingOptions::default()
        };
        let tree = build_tree(&scene, &options);
        let mut seen = vec![0; 100];
        for node in &tree.nodes {
            assert!(node.items.is_empty() || node.children.is_empty());
            let tris: usize = node
                .items
                .iter()
                .map(|&i| scene.items[i as usize].mesh.triangle_count())
                .sum();
            assert!(tris <= 60, "{} holds {tris} triangles", node.name);
            node.items.iter().for_each(|&i| seen[i as usize] += 1);
            for &c in &node.children {
                assert!(c as usize > tree.nodes.iter().position(|n| n == node).unwrap());
            }
        }
        assert!(
            seen.iter().all(|&s| s == 1),
            "every item in exactly one leaf"
        );
        // A row splits along x only: a binary tree, ≥ 100·12/60 = 20 leaves.
        assert!(tree.nodes.iter().all(|n| n.children.len() <= 2));
        assert!(tree.nodes.iter().filter(|n| !n.items.is_empty()).count() >= 20);
        assert_eq!(tree.items_below(0).len(), 100);
    }

    #[test]
    fn an_item_over_budget_is_kept_whole_or_cut_as_asked() {
        let mut whole = boxes(1, 0.0, true);
        let options = TilingOptions {
            max_triangles: 4,
            ..TilingOptions::default()
        };
        assert_eq!(split_items(&mut whole, &options), 0);
        assert_eq!(
            build_tree(&whole, &options).nodes.len(),
            1,
            "one leaf over budget"
        );
        let mut cut = boxes(1, 0.0, false);
        let added = split_items(&mut cut, &options);
        assert!(added >= 2, "12 triangles in pieces of at most 4: {added}");
        assert!(cut.items.iter().all(|i| i.mesh.triangle_count() <= 4));
        assert_eq!(cut.triangle_count(), 12, "no triangle lost or doubled");
    }

    #[test]
    fn coincident_centres_stop_splitting() {
        let mut scene = boxes(2, 0.0, true);
        scene.items[1].mesh = unit_box();
        let options = TilingOptions {
            max_triangles: 12,
            ..TilingOptions::default()
        };
        let tree = build_tree(&scene, &options);
        assert_eq!(tree.nodes.len(), 1, "nothing to split by: one leaf");
    }
}
