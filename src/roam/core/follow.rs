//! Walking a smoothed path (paper III.G: the roaming character moves along the planned path
//! nodes). Pure geometry in grid units — cell `(x, y)` covers `[x, x + 1) × [y, y + 1)` — so
//! the Bevy adapter only converts to and from world space.
//!
//! Stages:
//! 1. [`course`]: the polyline from the agent's exact position through the waypoint cell
//!    centres to the exact target. The first and last legs start and end off-centre, so they
//!    are checked with [`segment_clear`]; where one is not clear the course goes through the
//!    start (or goal) cell's centre first, which is always safe: a cell is convex and free.
//! 2. [`Follower::advance`]: move a distance along the course, reporting the new position,
//!    the direction of travel and arrival. A step never leaves the course, and every course
//!    leg touches only free cells, so the agent never stands in a blocked cell.

use glam::{UVec2, Vec2};

use super::grid::Grid;
use super::smoothing::segment_clear;

/// The centre of a cell, in grid units.
///
/// ```
/// use bevy_walkthrough::roam::follow::centre;
/// assert_eq!(centre(glam::UVec2::new(2, 0)), glam::Vec2::new(2.5, 0.5));
/// ```
pub fn centre(cell: UVec2) -> Vec2 {
    cell.as_vec2() + 0.5
}

/// The points to walk through, `from` (inside `waypoints[0]`) first and `to` (inside the
/// last waypoint) last; consecutive equal points are merged. `waypoints` come from
/// `string_pull`, so the legs between their centres are clear; see the module docs for the
/// first and last legs. Empty when `waypoints` is empty.
///
/// ```
/// use bevy_walkthrough::roam::{follow::course, grid::Grid};
/// use glam::{UVec2, Vec2};
/// let mut grid = Grid::new(6, 3);
/// grid.set_blocked(UVec2::new(2, 1), true);
/// // From the lower-left corner region of cell (1, 0) to (4, 0): the straight leg is clear.
/// let c = course(&grid, Vec2::new(1.2, 0.3), &[UVec2::new(1, 0), UVec2::new(4, 0)], Vec2::new(4.9, 0.1));
/// assert_eq!(c, vec![Vec2::new(1.2, 0.3), Vec2::new(4.9, 0.1)]);
/// ```
pub fn course(grid: &Grid, from: Vec2, waypoints: &[UVec2], to: Vec2) -> Vec<Vec2> {
    let (Some(&first), Some(&last)) = (waypoints.first(), waypoints.last()) else {
        return Vec::new();
    };
    let mut points = vec![from];
    let inner = &waypoints[1..waypoints.len().saturating_sub(1).max(1)];
    match inner.first() {
        Some(&next) if !segment_clear(grid, from, centre(next)) => points.push(centre(first)),
        None if waypoints.len() > 1 && !segment_clear(grid, from, to) => points.push(centre(first)),
        _ => {}
    }
    points.extend(inner.iter().map(|&c| centre(c)));
    let here = *points.last().expect("course has a start");
    if waypoints.len() > 1 && !segment_clear(grid, here, to) {
        points.push(centre(last));
    }
    points.push(to);
    points.dedup();
    points
}

/// One step of a [`Follower`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Advance {
    /// Where the agent is now.
    pub position: Vec2,
    /// Unit direction of the leg walked last (zero when the course is a single point).
    pub direction: Vec2,
    /// Whether the last point was reached.
    pub arrived: bool,
}

/// Walks a [`course`] at a given distance per step.
///
/// ```
/// use bevy_walkthrough::roam::follow::Follower;
/// use glam::Vec2;
/// let mut f = Follower::new(vec![Vec2::ZERO, Vec2::new(2.0, 0.0), Vec2::new(2.0, 2.0)]);
/// let a = f.advance(3.0);
/// assert_eq!((a.position, a.direction, a.arrived), (Vec2::new(2.0, 1.0), Vec2::Y, false));
/// assert!(f.advance(5.0).arrived);
/// assert_eq!(f.position(), Vec2::new(2.0, 2.0));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Follower {
    points: Vec<Vec2>,
    /// Index of the point being walked to.
    next: usize,
    position: Vec2,
    direction: Vec2,
}

impl Follower {
    /// A follower at the first point of `points` (at the origin if empty).
    pub fn new(points: Vec<Vec2>) -> Self {
        let position = points.first().copied().unwrap_or(Vec2::ZERO);
        Self {
            points,
            next: 1,
            position,
            direction: Vec2::ZERO,
        }
    }

    /// The course.
    pub fn points(&self) -> &[Vec2] {
        &self.points
    }

    /// Index of the point being walked to (`points().len()` once arrived).
    pub fn next_index(&self) -> usize {
        self.next
    }

    /// Current position.
    pub fn position(&self) -> Vec2 {
        self.position
    }

    /// Whether the last point was reached.
    pub fn arrived(&self) -> bool {
        self.next >= self.points.len()
    }

    /// Moves `distance` along the course (negative or non-finite counts as 0).
    pub fn advance(&mut self, distance: f32) -> Advance {
        let mut left = if distance.is_finite() {
            distance.max(0.0)
        } else {
            0.0
        };
        while let Some(&target) = self.points.get(self.next) {
            let gap = target - self.position;
            let len = gap.length();
            if len > 0.0 {
                self.direction = gap / len;
            }
            if len > left {
                self.position += self.direction * left;
                break;
            }
            left -= len;
            self.position = target;
            self.next += 1;
        }
        Advance {
            position: self.position,
            direction: self.direction,
            arrived: self.arrived(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::grid::tests::grid_from;
    use super::super::smoothing::line_of_sight;
    use super::*;

    #[test]
    fn off_centre_ends_detour_through_the_cell_centre_only_when_needed() {
        let g = grid_from(&[".@...", "....."]);
        let wps = [UVec2::new(0, 1), UVec2::new(4, 0), UVec2::new(4, 1)];
        assert!(wps.windows(2).all(|w| line_of_sight(&g, w[0], w[1])));
        let to = Vec2::new(4.2, 1.9);
        // From near the top of cell (0, 1) the leg to (4, 0)'s centre would clip the
        // blocked (1, 0): the course goes through the centre of (0, 1) first.
        let from = Vec2::new(0.9, 1.05);
        assert!(!segment_clear(&g, from, centre(wps[1])));
        let c = course(&g, from, &wps, to);
        assert_eq!(c, vec![from, centre(wps[0]), centre(wps[1]), to]);
        // From lower in the cell the leg is clear and is taken straight.
        let from = Vec2::new(0.5, 1.9);
        assert_eq!(course(&g, from, &wps, to), vec![from, centre(wps[1]), to]);
    }

    #[test]
    fn a_single_cell_course_is_its_two_points() {
        let g = Grid::new(3, 3);
        let c = course(
            &g,
            Vec2::new(1.1, 1.1),
            &[UVec2::new(1, 1)],
            Vec2::new(1.9, 1.8),
        );
        assert_eq!(c, vec![Vec2::new(1.1, 1.1), Vec2::new(1.9, 1.8)]);
        assert!(course(&g, Vec2::ZERO, &[], Vec2::ONE).is_empty());
    }

    #[test]
    fn follower_splits_steps_across_corners_and_stops_at_the_end() {
        let mut f = Follower::new(vec![Vec2::ZERO, Vec2::X, Vec2::new(1.0, 1.0)]);
        let a = f.advance(0.5);
        assert_eq!((a.position, a.direction), (Vec2::new(0.5, 0.0), Vec2::X));
        let a = f.advance(1.0);
        assert_eq!((a.position, a.direction), (Vec2::new(1.0, 0.5), Vec2::Y));
        assert_eq!(f.next_index(), 2);
        let a = f.advance(10.0);
        assert!(a.arrived && a.position == Vec2::new(1.0, 1.0));
        assert_eq!(f.advance(f32::NAN).position, Vec2::new(1.0, 1.0));
        assert!(Follower::new(Vec::new()).advance(1.0).arrived);
    }

    #[test]
    fn walking_a_course_in_small_steps_never_enters_a_blocked_cell() {
        let g = grid_from(&["........", ".@@@@@@.", ".@....@.", ".@.@@.@.", "...@...."]);
        let wps = [
            UVec2::new(2, 2),
            UVec2::new(5, 2),
            UVec2::new(5, 4),
            UVec2::new(7, 4),
        ];
        let mut f = Follower::new(course(&g, Vec2::new(2.2, 2.8), &wps, Vec2::new(7.3, 4.6)));
        for _ in 0..1000 {
            let a = f.advance(0.013);
            let cell = a.position.floor().as_uvec2();
            assert!(g.is_free(cell), "{}", a.position);
            if a.arrived {
                return;
            }
        }
        panic!("did not arrive");
    }
}
