//! CesiumJS' base traversal (`Cesium3DTilesetBaseTraversal`, 1.140) on a [`Tree`]: frustum
//! culling with plane masks, the screen-space error against `maximum_screen_space_error`,
//! ADD children culled early by their parent's error, links (external tilesets, subtrees)
//! traversed through, and REPLACE tiles that refine only when all their children can be
//! drawn, so a parent stays on screen until its children are loaded (no holes, no flicker).

use super::camera::ViewCamera;
use super::ellipsoid::Cartographic;
use super::read::Refine;
use super::tree::{TileId, Tree};
use super::volume::{Intersect, Plane};

const MASK_INSIDE: u32 = 0;
const MASK_OUTSIDE: u32 = u32::MAX;
const MASK_INDETERMINATE: u32 = 0x7fff_ffff;

/// What one traversal decided.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Selection {
    /// Tiles to draw.
    pub selected: Vec<TileId>,
    /// Tiles whose content (or link) should be requested, most wanted first.
    pub requests: Vec<TileId>,
    /// Tiles evaluated this frame.
    pub visited: usize,
}

struct Frame<'a> {
    camera: &'a ViewCamera,
    cartographic: Cartographic,
    planes: [Plane; 6],
    max_sse: f64,
    number: u64,
}

/// Runs one traversal for `camera` with threshold `max_sse`; `frame` must grow by one per
/// call (it dates the per-tile values and the cache's touches).
pub fn select(tree: &mut Tree, camera: &ViewCamera, max_sse: f64, frame: u64) -> Selection {
    let f = Frame {
        camera,
        cartographic: camera.cartographic(),
        planes: camera.planes(),
        max_sse,
        number: frame,
    };
    let mut out = Selection::default();
    if tree.tiles.is_empty() {
        return out;
    }
    update_tile_visibility(tree, 0, &f);
    let root = &tree.tiles[0];
    if !root.now.visible {
        return out;
    }
    let root_sse = camera.screen_space_error(tree.geometric_error, root.now.distance);
    if root_sse <= max_sse {
        return out;
    }
    execute(tree, &f, &mut out);
    // Nearest first, then shallower, then in tree order (so equal keys sort together).
    let distance = |t: &TileId| tree.tiles[*t].now.distance;
    out.requests.sort_by(|a, b| {
        distance(a)
            .total_cmp(&distance(b))
            .then(tree.tiles[*a].depth.cmp(&tree.tiles[*b].depth))
            .then(a.cmp(b))
    });
    out.requests.dedup();
    out
}

fn update_visibility(tree: &mut Tree, t: TileId, f: &Frame) {
    if tree.tiles[t].now.frame == f.number {
        return;
    }
    let parent_mask = tree.tiles[t]
        .parent
        .map_or(MASK_INDETERMINATE, |p| tree.tiles[p].now.mask);
    let tile = &mut tree.tiles[t];
    let p = f.camera.position;
    let distance = tile.volume.distance(p, &f.cartographic);
    tile.now.frame = f.number;
    tile.now.distance = distance;
    tile.now.center_z = f.camera.direction.dot(tile.volume.center() - p);
    tile.now.sse = f.camera.screen_space_error(tile.geometric_error, distance);
    tile.now.mask = plane_mask(&tile.volume, &f.planes, parent_mask);
    tile.now.visible = tile.now.mask != MASK_OUTSIDE;
    tile.now.in_request_volume = tile
        .request_volume
        .as_ref()
        .is_none_or(|v| v.distance(p, &f.cartographic) == 0.0);
}

fn plane_mask(volume: &super::volume::Volume, planes: &[Plane; 6], parent: u32) -> u32 {
    if parent == MASK_OUTSIDE || parent == MASK_INSIDE {
        return parent;
    }
    let mut mask = MASK_INSIDE;
    for (k, plane) in planes.iter().enumerate() {
        let flag = 1u32 << k;
        if parent & flag == 0 {
            continue;
        }
        match volume.intersect_plane(plane) {
            Intersect::Outside => return MASK_OUTSIDE,
            Intersect::Intersecting => mask |= flag,
            Intersect::Inside => {}
        }
    }
    mask
}

fn update_tile_visibility(tree: &mut Tree, t: TileId, f: &Frame) {
    update_visibility(tree, t, f);
    if !tree.tiles[t].now.visible {
        return;
    }
    if tree.tiles[t].is_loaded_link() && !tree.tiles[t].children.is_empty() {
        let child = tree.tiles[t].children[0];
        update_tile_visibility(tree, child, f);
        tree.tiles[t].now.visible = tree.tiles[child].now.visible;
        return;
    }
    if meets_sse_early(tree, t, f) {
        tree.tiles[t].now.visible = false;
    }
}

fn meets_sse_early(tree: &Tree, t: TileId, f: &Frame) -> bool {
    let Some(p) = tree.tiles[t].parent else {
        return false;
    };
    let parent = &tree.tiles[p];
    if parent.is_loaded_link() || parent.refine != Refine::Add {
        return false;
    }
    f.camera
        .screen_space_error(parent.geometric_error, tree.tiles[t].now.distance)
        <= f.max_sse
}

fn can_traverse(tree: &Tree, t: TileId, f: &Frame) -> bool {
    let tile = &tree.tiles[t];
    if tile.children.is_empty() {
        return false;
    }
    tile.is_loaded_link() || tile.now.sse > f.max_sse
}

fn load(tree: &Tree, t: TileId, out: &mut Selection) {
    if tree.tiles[t].has_unloaded_content() {
        out.requests.push(t);
    }
}

fn touch(tree: &mut Tree, t: TileId, f: &Frame) {
    tree.tiles[t].now.touched = f.number;
}

fn select_desired(tree: &Tree, t: TileId, f: &Frame, out: &mut Selection) {
    let tile = &tree.tiles[t];
    if !tile.content_available() {
        return;
    }
    let outside = tile.now.mask != MASK_INSIDE
        && tile.contents.len() == 1
        && tile.contents[0]
            .volume
            .as_ref()
            .is_some_and(|v| v.visibility(&f.planes) == Intersect::Outside);
    if !outside {
        out.selected.push(t);
    }
}

fn execute(tree: &mut Tree, f: &Frame, out: &mut Selection) {
    let mut stack = vec![0];
    while let Some(t) = stack.pop() {
        out.visited += 1;
        let parent_refines = tree.tiles[t]
            .parent
            .is_none_or(|p| tree.tiles[p].now.refines);
        let refines = can_traverse(tree, t, f)
            && update_and_push_children(tree, t, f, &mut stack, out)
            && parent_refines;
        tree.tiles[t].now.refines = refines;
        let stopped = !refines && parent_refines;
        let tile = &tree.tiles[t];
        if !tile.has_renderable_content() {
            load(tree, t, out);
            if stopped {
                select_desired(tree, t, f, out);
            }
        } else if tile.refine == Refine::Add {
            select_desired(tree, t, f, out);
            load(tree, t, out);
        } else {
            load(tree, t, out);
            if stopped {
                select_desired(tree, t, f, out);
            }
        }
        touch(tree, t, f);
    }
}

fn update_and_push_children(
    tree: &mut Tree,
    t: TileId,
    f: &Frame,
    stack: &mut Vec<TileId>,
    out: &mut Selection,
) -> bool {
    let children = tree.tiles[t].children.clone();
    for &c in &children {
        update_tile_visibility(tree, c, f);
    }
    let mut sorted = children;
    sorted.sort_by(|a, b| {
        let (x, y) = (&tree.tiles[*a].now, &tree.tiles[*b].now);
        let key = if x.distance == 0.0 && y.distance == 0.0 {
            y.center_z.partial_cmp(&x.center_z)
        } else {
            y.distance.partial_cmp(&x.distance)
        };
        key.unwrap_or(std::cmp::Ordering::Equal)
    });
    let tile = &tree.tiles[t];
    let check_refines = tile.refine == Refine::Replace && tile.has_renderable_content();
    let mut refines = true;
    let mut any_visible = false;
    for &c in &sorted {
        if tree.tiles[c].now.visible {
            stack.push(c);
            any_visible = true;
        } else if check_refines {
            load(tree, c, out);
            touch(tree, c, f);
        }
        if check_refines {
            let child = &tree.tiles[c];
            let child_refines = if !child.now.in_request_volume {
                false
            } else if !child.has_renderable_content() {
                execute_empty(tree, c, f, out)
            } else {
                child.content_available()
            };
            refines &= child_refines;
        }
    }
    refines && any_visible
}

fn execute_empty(tree: &mut Tree, root: TileId, f: &Frame, out: &mut Selection) -> bool {
    let mut all_loaded = true;
    let mut stack = vec![root];
    while let Some(t) = stack.pop() {
        let traverse = !tree.tiles[t].has_renderable_content() && can_traverse(tree, t, f);
        if !traverse && !tree.tiles[t].content_available() {
            all_loaded = false;
        }
        update_tile_visibility(tree, t, f);
        if !tree.tiles[t].now.visible {
            load(tree, t, out);
            touch(tree, t, f);
        }
        if traverse {
            stack.extend(tree.tiles[t].children.iter().copied());
        }
    }
    tree.tiles[root].has_empty_content() || all_loaded
}
