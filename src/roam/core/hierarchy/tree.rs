//! Build step 1, the tree: top regions of `region_size`, split by the E-vs-R rules.

use glam::UVec2;

use super::super::grid::{CellRect, Grid};
use super::{HierarchyParams, Region, Rule, Top, classify};

pub(super) fn top_count(grid: &Grid, p: &HierarchyParams) -> usize {
    grid.width().div_ceil(p.region_size) as usize * grid.height().div_ceil(p.region_size) as usize
}

pub(super) fn top_rect(grid: &Grid, p: &HierarchyParams, i: usize) -> CellRect {
    let across = grid.width().div_ceil(p.region_size) as usize;
    let min = UVec2::new((i % across) as u32, (i / across) as u32) * p.region_size;
    CellRect::new(
        min,
        (min + p.region_size).min(UVec2::new(grid.width(), grid.height())),
    )
}

/// Applies the E-vs-R rules to one top region: its regions (pre-order) and leaves.
pub(super) fn split_region(grid: &Grid, p: &HierarchyParams, top: CellRect) -> Top {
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
