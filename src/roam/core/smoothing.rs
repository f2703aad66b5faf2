//! Line-of-sight string pulling: turns a cell path into the few waypoints an agent walks
//! between in straight lines (paper III.G and its Fig. 9, which counts these "path nodes").
//!
//! Stages:
//! 1. [`line_of_sight`]: walk the segment between two cell centres through every cell it
//!    passes (a supercover walk). Where the segment goes exactly through a cell corner, both
//!    cells beside that corner must be free as well — the grid's no-corner-cutting rule — so
//!    a visible segment is always a legal cell path;
//! 2. [`string_pull`]: from each waypoint, the next one is a visible cell of the path whose
//!    successor is not. The rest of the waypoint's straight run is visible without a test;
//!    beyond it, galloping over the path's turns then bisecting finds the cell in O(log L)
//!    sight tests instead of one per cell (visibility along a path is not monotone, but
//!    the cell found is at least as far as the first one a linear scan stops before);
//! 3. a pruning pass drops any waypoint whose two neighbours see each other.
//!
//! Greedy pulling plus pruning is not guaranteed to reach the global minimum number of
//! waypoints on every path, but no segment it returns ever crosses a blocked cell.

use glam::{UVec2, Vec2};

use super::grid::{Grid, line_is_free};

/// Whether the segment between the centres of `a` and `b` touches only free cells, passing a
/// cell corner only where both cells beside it are free.
///
/// ```
/// use bevy_walkthrough::roam::{grid::Grid, smoothing::line_of_sight};
/// use glam::UVec2;
/// let mut grid = Grid::new(5, 5);
/// assert!(line_of_sight(&grid, UVec2::new(0, 0), UVec2::new(4, 2)));
/// grid.set_blocked(UVec2::new(2, 1), true);
/// assert!(!line_of_sight(&grid, UVec2::new(0, 0), UVec2::new(4, 2)));
/// // Exactly through the corner shared with a blocked cell: a cut corner.
/// grid.set_blocked(UVec2::new(1, 0), true);
/// assert!(!line_of_sight(&grid, UVec2::new(0, 0), UVec2::new(1, 1)));
/// ```
pub fn line_of_sight(grid: &Grid, a: UVec2, b: UVec2) -> bool {
    grid.is_free(a) && grid.is_free(b) && Sight::new(grid).sees(a, b)
}

/// Line of sight between cells already known to be free, without re-checking them.
#[derive(Clone, Copy)]
struct Sight<'a> {
    blocked: &'a [bool],
    width: u32,
}

impl<'a> Sight<'a> {
    fn new(grid: &'a Grid) -> Self {
        Self {
            blocked: grid.blocked_flags(),
            width: grid.width(),
        }
    }

    /// [`line_of_sight`] for two free cells of the grid.
    fn sees(&self, a: UVec2, b: UVec2) -> bool {
        let (nx, ny) = (a.x.abs_diff(b.x) as i64, a.y.abs_diff(b.y) as i64);
        let w = self.width as isize;
        let sx: isize = if b.x >= a.x { 1 } else { -1 };
        let sy: isize = if b.y >= a.y { w } else { -w };
        let mut i = (a.y as usize * self.width as usize + a.x as usize) as isize;
        // `e` compares the parameters at which the segment crosses the next vertical line,
        // (0.5 + ix) / nx, and the next horizontal one, (0.5 + iy) / ny, without division:
        // e = (1 + 2 ix) ny − (1 + 2 iy) nx. Every cell visited lies in the bounding box of
        // `a` and `b`, so the index arithmetic stays on the grid.
        let mut e = ny - nx;
        let (mut ix, mut iy) = (0, 0);
        while ix < nx || iy < ny {
            match e.cmp(&0) {
                std::cmp::Ordering::Equal => {
                    if self.blocked[(i + sx) as usize] || self.blocked[(i + sy) as usize] {
                        return false;
                    }
                    (i, ix, iy, e) = (i + sx + sy, ix + 1, iy + 1, e + 2 * (ny - nx));
                }
                std::cmp::Ordering::Less => (i, ix, e) = (i + sx, ix + 1, e + 2 * ny),
                std::cmp::Ordering::Greater => (i, iy, e) = (i + sy, iy + 1, e - 2 * nx),
            }
            if self.blocked[i as usize] {
                return false;
            }
        }
        true
    }
}

/// Whether the segment between two arbitrary points (grid units: cell `(x, y)` covers
/// `[x, x + 1) × [y, y + 1)`) crosses only free cells. Where it passes within `1e-4` cells of
/// a cell corner, both cells beside the corner must be free too (the corner rule, with a
/// margin for rounding), so an agent moved along it in floating point never lands in a
/// blocked cell. Used for the off-centre first and last legs of a walk.
///
/// ```
/// use bevy_walkthrough::roam::{grid::Grid, smoothing::segment_clear};
/// use glam::{UVec2, Vec2};
/// let mut grid = Grid::new(4, 4);
/// grid.set_blocked(UVec2::new(1, 1), true);
/// assert!(segment_clear(&grid, Vec2::new(0.2, 0.5), Vec2::new(3.7, 0.9)));
/// assert!(!segment_clear(&grid, Vec2::new(0.2, 0.5), Vec2::new(3.7, 2.5)));
/// // Through the corner (1, 1) of the blocked cell: refused.
/// assert!(!segment_clear(&grid, Vec2::new(0.5, 1.5), Vec2::new(1.5, 0.5)));
/// assert!(!segment_clear(&grid, Vec2::new(-1.0, 0.5), Vec2::new(0.5, 0.5)));
/// ```
pub fn segment_clear(grid: &Grid, a: Vec2, b: Vec2) -> bool {
    let size = Vec2::new(grid.width() as f32, grid.height() as f32);
    let inside = |p: Vec2| p.is_finite() && p.cmpge(Vec2::ZERO).all() && p.cmplt(size).all();
    if !inside(a) || !inside(b) {
        return false;
    }
    let free = |x: i64, y: i64| x >= 0 && y >= 0 && grid.is_free(UVec2::new(x as u32, y as u32));
    let (start, end) = (a.floor().as_i64vec2(), b.floor().as_i64vec2());
    let d = b - a;
    let step = glam::I64Vec2::new(d.x.signum() as i64, d.y.signum() as i64);
    // Parameter t at which the segment crosses the next vertical / horizontal grid line, and
    // the t between two such lines (Amanatides & Woo).
    let next_line = |p: f32, dp: f32, cell: i64| match dp {
        0.0 => f32::INFINITY,
        _ if dp > 0.0 => ((cell + 1) as f32 - p) / dp,
        _ => (cell as f32 - p) / dp,
    };
    let (mut cell, len) = (start, d.length().max(1e-12));
    let mut t = Vec2::new(next_line(a.x, d.x, cell.x), next_line(a.y, d.y, cell.y));
    let delta = Vec2::new(1.0 / d.x.abs(), 1.0 / d.y.abs());
    if !free(cell.x, cell.y) {
        return false;
    }
    // Each step moves at least one cell nearer; the bound only guards against rounding.
    let mut budget = (end - start).abs().element_sum() + 2;
    while cell != end {
        budget -= 1;
        let near_corner = (t.x - t.y).abs() * len < 1e-4;
        if near_corner {
            if !free(cell.x + step.x, cell.y) || !free(cell.x, cell.y + step.y) {
                return false;
            }
            cell += step;
            t += delta;
        } else if t.x < t.y {
            cell.x += step.x;
            t.x += delta.x;
        } else {
            cell.y += step.y;
            t.y += delta.y;
        }
        if !free(cell.x, cell.y) || budget == 0 {
            return false;
        }
    }
    true
}

/// A smoothed path: its waypoints, and the cell count of the path they came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoothed {
    /// Start, turning points, goal.
    pub waypoints: Vec<UVec2>,
    /// Cells of the original path.
    pub cells: usize,
}

impl Smoothed {
    /// Euclidean length through the waypoints, in cells (any-angle, so at most the cell
    /// path's octile length).
    ///
    /// ```
    /// use bevy_walkthrough::roam::smoothing::Smoothed;
    /// use glam::UVec2;
    /// let s = Smoothed { waypoints: vec![UVec2::new(0, 0), UVec2::new(3, 4)], cells: 5 };
    /// assert!((s.length() - 5.0).abs() < 1e-6);
    /// ```
    pub fn length(&self) -> f64 {
        self.waypoints
            .windows(2)
            .map(|w| {
                Vec2::new(w[0].x as f32, w[0].y as f32)
                    .distance(Vec2::new(w[1].x as f32, w[1].y as f32)) as f64
            })
            .sum()
    }
}

/// Pulls a legal cell path (start to goal) taut. The waypoints are cells of the path, the
/// first and last included, and every consecutive pair has [`line_of_sight`].
///
/// ```
/// use bevy_walkthrough::roam::{astar::find_path, grid::Grid, smoothing::string_pull};
/// use glam::UVec2;
/// let mut grid = Grid::new(10, 10);
/// for x in 0..8 {
///     grid.set_blocked(UVec2::new(x, 5), true);
/// }
/// let path = find_path(&grid, UVec2::new(0, 0), UVec2::new(0, 9)).unwrap();
/// let s = string_pull(&grid, &path.cells);
/// assert_eq!(s.cells, path.cells.len());
/// assert!(s.waypoints.len() <= 4 && s.waypoints.len() < s.cells);
/// ```
pub fn string_pull(grid: &Grid, cells: &[UVec2]) -> Smoothed {
    let done = |waypoints: Vec<UVec2>| Smoothed {
        waypoints,
        cells: cells.len(),
    };
    if !cells.iter().all(|c| grid.is_free(*c)) {
        // Not a legal path: nothing to pull it taut around.
        return done(cells.to_vec());
    }
    let sight = Sight::new(grid);
    match cells {
        [] | [_] | [_, _] => return done(cells.to_vec()),
        // Most short paths on open maps are one straight leg: try that first.
        [first, .., last] if sight.sees(*first, *last) => return done(vec![*first, *last]),
        _ => {}
    }
    let turns = turns(cells);
    let mut waypoints = vec![cells[0]];
    let (mut anchor, mut t) = (0, 0);
    while anchor + 1 < cells.len() {
        anchor = farthest_visible(sight, cells, &turns, &mut t, anchor);
        waypoints.push(cells[anchor]);
    }
    prune(sight, &mut waypoints);
    done(waypoints)
}

/// Indices of the cells where the path changes direction, and the last index. Between two
/// consecutive ones the path is a straight run, which always sees itself: orthogonal runs
/// trivially, diagonal runs because each legal diagonal step has both corner cells free.
fn turns(cells: &[UVec2]) -> Vec<usize> {
    let step = |i: usize| (cells[i + 1].as_ivec2() - cells[i].as_ivec2()).to_array();
    let mut out = Vec::with_capacity(cells.len() / 4 + 1);
    let mut prev = step(0);
    for i in 1..cells.len() - 1 {
        let next = step(i);
        if next != prev {
            out.push(i);
        }
        prev = next;
    }
    out.push(cells.len() - 1);
    out
}

/// An index `j > anchor` of `cells` visible from `cells[anchor]` with `j + 1` not visible
/// (or the last index). The end of the anchor's straight run is visible without a test;
/// galloping over the following turns (the 1st, 2nd, 4th, … after it) brackets the answer
/// between a visible and an invisible cell, then bisection narrows the bracket, trying the
/// cell just past the visible end first (in corridors the waypoint is the turn itself).
/// The answer is at least as far as the cell before the first invisible one, the linear
/// scan's answer: while the bracket's visible end is before that cell, its invisible end
/// is at or after it. `t` is a cursor into `turns`, advanced across calls.
fn farthest_visible(
    sight: Sight,
    cells: &[UVec2],
    turns: &[usize],
    t: &mut usize,
    anchor: usize,
) -> usize {
    let (last, from) = (cells.len() - 1, cells[anchor]);
    while turns[*t] <= anchor {
        *t += 1;
    }
    let (mut k, mut step) = (*t, 1);
    let mut lo = turns[k];
    let mut hi = loop {
        if lo == last {
            return lo;
        }
        let next = (k + step).min(turns.len() - 1);
        if !sight.sees(from, cells[turns[next]]) {
            break turns[next];
        }
        (lo, k, step) = (turns[next], next, step * 2);
    };
    if hi - lo > 1 {
        if !sight.sees(from, cells[lo + 1]) {
            return lo;
        }
        lo += 1;
    }
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if sight.sees(from, cells[mid]) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Drops every interior waypoint whose neighbours see each other.
fn prune(sight: Sight, waypoints: &mut Vec<UVec2>) {
    let mut keep = 1;
    for i in 1..waypoints.len().saturating_sub(1) {
        if !sight.sees(waypoints[keep - 1], waypoints[i + 1]) {
            waypoints[keep] = waypoints[i];
            keep += 1;
        }
    }
    if waypoints.len() > 1 {
        let last = waypoints[waypoints.len() - 1];
        waypoints.truncate(keep);
        waypoints.push(last);
    }
}

/// Greedy octile shortcuts over a waypoint sequence (the hierarchy's node path): from each
/// kept point, skip ahead — at most `window` points — while the `octile_line` to the next
/// point is legal. An octile line is a shortest path, so this never lengthens a route.
/// Returns the kept indices, first and last included; `window < 2` keeps every point.
///
/// ```
/// use bevy_walkthrough::roam::{grid::Grid, smoothing::octile_shortcuts};
/// use glam::UVec2;
/// let points = [UVec2::new(0, 0), UVec2::new(3, 0), UVec2::new(3, 3), UVec2::new(6, 6)];
/// assert_eq!(octile_shortcuts(&Grid::new(8, 8), &points, 8), vec![0, 3]);
/// assert_eq!(octile_shortcuts(&Grid::new(8, 8), &points, 1), vec![0, 1, 2, 3]);
/// ```
pub fn octile_shortcuts(grid: &Grid, points: &[UVec2], window: usize) -> Vec<usize> {
    let mut kept: Vec<usize> = (!points.is_empty()).then_some(0).into_iter().collect();
    let mut i = 0;
    while i + 1 < points.len() {
        let mut j = i + 1;
        while window >= 2
            && j + 1 < points.len()
            && j < i + window
            && line_is_free(grid, points[i], points[j + 1])
        {
            j += 1;
        }
        kept.push(j);
        i = j;
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::super::astar::AStar;
    use super::super::grid::check_path;
    use super::super::grid::tests::grid_from;
    use super::super::hierarchy::tests::random_grid;
    use super::*;

    /// Exact reference: does the closed segment between the centres touch the closed square
    /// of cell `c`? Coordinates are doubled so everything is an integer; t-intervals are
    /// compared as fractions.
    fn touches(a: UVec2, b: UVec2, c: UVec2) -> bool {
        let (mut lo, mut hi) = ((0i64, 1i64), (1i64, 1i64));
        for (p0, d, low) in [
            (
                2 * a.x as i64 + 1,
                2 * (b.x as i64 - a.x as i64),
                2 * c.x as i64,
            ),
            (
                2 * a.y as i64 + 1,
                2 * (b.y as i64 - a.y as i64),
                2 * c.y as i64,
            ),
        ] {
            if d == 0 {
                if p0 < low || p0 > low + 2 {
                    return false;
                }
                continue;
            }
            let (mut t0, mut t1) = ((low - p0, d), (low + 2 - p0, d));
            if d < 0 {
                (t0, t1) = ((-(low + 2 - p0), -d), (-(low - p0), -d));
            }
            if t0.0 * lo.1 > lo.0 * t0.1 {
                lo = t0;
            }
            if t1.0 * hi.1 < hi.0 * t1.1 {
                hi = t1;
            }
        }
        lo.0 * hi.1 <= hi.0 * lo.1
    }

    fn reference_visible(grid: &Grid, a: UVec2, b: UVec2) -> bool {
        (0..grid.len()).all(|i| grid.is_free(grid.cell(i)) || !touches(a, b, grid.cell(i)))
    }

    #[test]
    fn line_of_sight_agrees_with_exact_geometry() {
        let g = grid_from(&[
            "......@.", "..@.....", "........", ".....@..", "@.......", "...@....",
        ]);
        for i in 0..g.len() {
            for j in 0..g.len() {
                let (a, b) = (g.cell(i), g.cell(j));
                if g.is_free(a) && g.is_free(b) {
                    assert_eq!(
                        line_of_sight(&g, a, b),
                        reference_visible(&g, a, b),
                        "{a} -> {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn visible_segments_are_symmetric() {
        let g = grid_from(&["....", ".@..", "...@", "...."]);
        for i in 0..g.len() {
            for j in 0..g.len() {
                assert_eq!(
                    line_of_sight(&g, g.cell(i), g.cell(j)),
                    line_of_sight(&g, g.cell(j), g.cell(i))
                );
            }
        }
    }

    #[test]
    fn pulled_paths_keep_ends_and_only_visible_legs() {
        let g = grid_from(&[
            "..........",
            ".@@@@@@@@.",
            ".@......@.",
            ".@.@@@@.@.",
            ".@.@..@.@.",
            "...@..@...",
        ]);
        let p = AStar::new()
            .search(&g, UVec2::new(7, 3), UVec2::new(0, 5))
            .path
            .unwrap();
        assert_eq!(check_path(&g, &p.cells), Ok(()));
        let s = string_pull(&g, &p.cells);
        assert_eq!(s.waypoints.first(), p.cells.first());
        assert_eq!(s.waypoints.last(), p.cells.last());
        assert!(
            s.waypoints
                .windows(2)
                .all(|w| line_of_sight(&g, w[0], w[1]))
        );
        assert!(s.waypoints.iter().all(|w| p.cells.contains(w)));
        assert!(s.waypoints.len() < p.cells.len());
        assert!(s.length() <= p.cost + 1e-9);
    }

    /// The linear greedy pull plus pruning (the previous implementation), for comparison.
    fn linear_pull(grid: &Grid, cells: &[UVec2]) -> Vec<UVec2> {
        let mut waypoints = vec![cells[0]];
        let mut anchor = 0;
        for i in 1..cells.len() {
            if i > anchor + 1 && !line_of_sight(grid, cells[anchor], cells[i]) {
                anchor = i - 1;
                waypoints.push(cells[anchor]);
            }
        }
        waypoints.push(cells[cells.len() - 1]);
        prune(Sight::new(grid), &mut waypoints);
        waypoints
    }

    #[test]
    fn pulling_random_paths_is_legal_and_no_worse_than_the_linear_scan() {
        let (mut ours, mut linear) = (0, 0);
        for (seed, density) in [(5, 0.05), (6, 0.15), (7, 0.3)] {
            let g = random_grid(60, 45, density, seed);
            let mut astar = AStar::new();
            for k in 0..200usize {
                let a = g.cell((k * 7919 + 3) % g.len());
                let b = g.cell((k * 104_729 + 11) % g.len());
                let Some(p) = astar.search(&g, a, b).path else {
                    continue;
                };
                let s = string_pull(&g, &p.cells);
                assert_eq!((s.waypoints[0], *s.waypoints.last().unwrap()), (a, b));
                assert!(
                    s.waypoints
                        .windows(2)
                        .all(|w| line_of_sight(&g, w[0], w[1]))
                );
                assert!(s.waypoints.iter().all(|w| p.cells.contains(w)));
                ours += s.waypoints.len();
                linear += linear_pull(&g, &p.cells).len();
            }
        }
        println!("{ours} waypoints against {linear} for the linear scan");
        assert!(ours <= linear, "{ours} waypoints against {linear}");
    }

    #[test]
    fn clear_segments_only_cross_free_cells() {
        let g = random_grid(30, 20, 0.2, 9);
        let mut x = 12345u64;
        let mut unit = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x % 1_000_000) as f32 / 1_000_000.0
        };
        let (mut clear, mut tried) = (0, 0);
        while tried < 4000 {
            let a = Vec2::new(unit() * 30.0, unit() * 20.0);
            let b = a + Vec2::new(unit() - 0.5, unit() - 0.5) * 12.0;
            tried += 1;
            if !segment_clear(&g, a, b) {
                continue;
            }
            clear += 1;
            for k in 0..=500 {
                let p = a.lerp(b, k as f32 / 500.0);
                assert!(g.is_free(p.floor().as_uvec2()), "{a} -> {b} at {p}");
            }
        }
        assert!(clear > 200, "only {clear} clear segments");
    }

    #[test]
    fn straight_corridor_needs_two_waypoints_and_an_l_needs_three() {
        let g = Grid::new(9, 1);
        let cells: Vec<UVec2> = (0..9).map(|x| UVec2::new(x, 0)).collect();
        assert_eq!(
            string_pull(&g, &cells).waypoints,
            vec![UVec2::new(0, 0), UVec2::new(8, 0)]
        );
        let l = grid_from(&["....", "@@@.", "@@@.", "@@@."]);
        let p = AStar::new()
            .search(&l, UVec2::new(0, 0), UVec2::new(3, 3))
            .path
            .unwrap();
        assert_eq!(string_pull(&l, &p.cells).waypoints.len(), 3);
        assert_eq!(string_pull(&g, &cells[..1]).waypoints.len(), 1);
        assert!(string_pull(&g, &[]).waypoints.is_empty());
    }
}
