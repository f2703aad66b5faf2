//! Nav-map layers (paper III.G: the scene "regarded as a complete map"): one [`NavGrid`] and
//! its [`Hierarchy`] planner per agent radius class, built from world-space triangles and
//! patched in place when an obstacle moves. The roam adapter (`roam/map.rs`) keeps the
//! triangles of the marked meshes and runs these steps on the task pool.

use std::sync::Arc;

use glam::{UVec2, Vec2};

use super::hierarchy::{Hierarchy, HierarchyParams};
use super::navgrid::{NavGrid, NavGridSettings, Triangle};

/// One nav grid, for agents of one radius class, and its planner.
#[derive(Debug, Clone)]
pub struct Layer {
    pub(crate) radius: f32,
    pub(crate) nav: NavGrid,
    pub(crate) planner: Arc<Hierarchy>,
    pub(crate) settled: bool,
}

impl Layer {
    /// The inflation radius of the grid (an agent's radius rounded up to a quarter cell).
    pub fn radius(&self) -> f32 {
        self.radius
    }

    /// The current grid, obstacle moves included.
    pub fn nav(&self) -> &NavGrid {
        &self.nav
    }

    /// The planner; its grid lags [`Layer::nav`] while a local rebuild runs.
    pub fn planner(&self) -> &Arc<Hierarchy> {
        &self.planner
    }

    /// Whether the planner has caught up with every change of the grid.
    pub fn is_settled(&self) -> bool {
        self.settled
    }

    /// Whether the cell under a world position is free (false off the map).
    pub fn is_free_at(&self, position: glam::Vec3) -> bool {
        self.nav
            .world_to_cell(position)
            .is_some_and(|c| self.nav.grid().is_free(c))
    }

    /// Re-rasterises the cells an obstacle moving from `old` to `new` triangles touches
    /// (against all of `ground` and `obstacles` as they are now); returns the cells whose
    /// state changed, to apply to the planner. The layer is unsettled when any did.
    pub fn patch(
        &mut self,
        old: &[Triangle],
        new: &[Triangle],
        ground: &[Triangle],
        obstacles: &[Triangle],
    ) -> Vec<(UVec2, bool)> {
        let Some(rect) = self.nav.dirty_rect(old, new) else {
            return Vec::new();
        };
        let changes = self.nav.rebuild(rect, ground, obstacles);
        if !changes.is_empty() {
            self.settled = false;
        }
        changes.iter().map(|c| (c.cell, c.blocked)).collect()
    }
}

/// An agent radius as its class: quarter cells, rounded up.
///
/// ```
/// use bevy_walkthrough::roam::layers::radius_class;
/// assert_eq!(radius_class(0.3, 0.25), 5); // 0.3 m needs 5 quarters of a 0.25 m cell
/// assert_eq!(radius_class(-1.0, 0.25), 0);
/// ```
pub fn radius_class(radius: f32, cell: f32) -> u32 {
    (radius.max(0.0) / (cell * 0.25) - 1e-3).ceil().max(0.0) as u32
}

/// The radius classes a map needs, as radii, ascending and without repeats: every one of
/// `radii`, or `fallback`'s when there is none.
pub fn radius_classes(radii: impl Iterator<Item = f32>, fallback: f32, cell: f32) -> Vec<f32> {
    let mut classes: Vec<u32> = radii.map(|r| radius_class(r, cell)).collect();
    if classes.is_empty() {
        classes.push(radius_class(fallback, cell));
    }
    classes.sort_unstable();
    classes.dedup();
    classes
        .into_iter()
        .map(|c| c as f32 * cell * 0.25)
        .collect()
}

/// Rasterises and plans one layer per radius of `radii`, over `grid`'s area (with
/// `grid.min`/`max` replaced by the XZ bounds of `ground` when `bounds` is `None`).
pub fn build_layers(
    grid: NavGridSettings,
    bounds: Option<(Vec2, Vec2)>,
    hierarchy: HierarchyParams,
    ground: &[Triangle],
    obstacles: &[Triangle],
    radii: &[f32],
) -> Result<Vec<Layer>, String> {
    let (min, max) = match bounds {
        Some(b) => b,
        None => xz_bounds(ground).ok_or("no RoamGround mesh triangles yet")?,
    };
    radii
        .iter()
        .map(|&radius| {
            let settings = NavGridSettings {
                min,
                max,
                agent_radius: radius,
                ..grid
            };
            let nav = NavGrid::build(settings, ground, obstacles).map_err(|e| e.to_string())?;
            let planner =
                Hierarchy::build(nav.grid().clone(), hierarchy).map_err(|e| e.to_string())?;
            Ok(Layer {
                radius,
                nav,
                planner: Arc::new(planner),
                settled: true,
            })
        })
        .collect()
}

/// The XZ bounding rectangle of `triangles`, `None` when it is empty or flat.
///
/// ```
/// use bevy_walkthrough::roam::layers::xz_bounds;
/// use glam::{Vec2, Vec3};
/// let t = [[Vec3::ZERO, Vec3::new(2.0, 5.0, 0.0), Vec3::new(0.0, 0.0, 3.0)]];
/// assert_eq!(xz_bounds(&t), Some((Vec2::ZERO, Vec2::new(2.0, 3.0))));
/// assert_eq!(xz_bounds(&[]), None);
/// ```
pub fn xz_bounds(triangles: &[Triangle]) -> Option<(Vec2, Vec2)> {
    let xz = triangles.iter().flatten().map(|v| Vec2::new(v.x, v.z));
    let (min, max) = xz.fold((Vec2::INFINITY, Vec2::NEG_INFINITY), |(lo, hi), p| {
        (lo.min(p), hi.max(p))
    });
    (max.cmpgt(min).all() && min.is_finite() && max.is_finite()).then_some((min, max))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radius_classes_round_up_to_quarter_cells() {
        assert_eq!(radius_class(0.0, 0.25), 0);
        assert_eq!(radius_class(0.0625, 0.25), 1);
        assert_eq!(radius_class(0.07, 0.25), 2);
        assert_eq!(radius_class(0.3, 0.25), 5);
        assert_eq!(radius_class(-1.0, 0.25), 0);
        let radii = radius_classes([0.3, 0.07, 0.29].into_iter(), 1.0, 0.25);
        assert_eq!(radii, [0.125, 0.3125]);
        assert_eq!(radius_classes(std::iter::empty(), 0.3, 0.25), [0.3125]);
    }
}
