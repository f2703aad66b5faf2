//! The 8-connected occupancy grid every planner of the crate searches (paper III.G: the scene
//! "map" whose nodes are free or occupied by obstacles).
//!
//! The movement rule is the Moving AI benchmark's, so lengths compare with published optima:
//! orthogonal steps cost 1, diagonal steps cost √2, and a diagonal step is allowed only when
//! both orthogonal cells it passes between are free (no corner cutting).
//!
//! Stages kept here:
//! 1. storage: one `bool` per cell plus a per-cell mask of the legal moves ([`Grid::moves`]),
//!    updated around a cell whenever [`Grid::set_blocked`] changes it;
//! 2. queries: [`Grid::neighbours`], [`octile`] distance, [`path_cost`], [`check_path`];
//! 3. [`Components`]: connected components, so that an unreachable goal is answered in O(1).
//!
//! Cells are `UVec2 { x: column, y: row }` with (0, 0) the upper-left cell, as in `.map` files.

use glam::UVec2;

/// √2, the cost of a diagonal step.
pub const SQRT2: f64 = std::f64::consts::SQRT_2;

/// The eight moves in mask-bit order: E, W, S, N (orthogonal, bits 0–3), then SE, NE, SW, NW.
pub const DIRECTIONS: [(i32, i32); 8] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

/// Cost of the move with index `dir` in [`DIRECTIONS`].
pub fn move_cost(dir: usize) -> f64 {
    if dir < 4 { 1.0 } else { SQRT2 }
}

/// Octile distance: the length of a shortest 8-connected path on an empty grid.
///
/// ```
/// use bevy_walkthrough::roam::grid::octile;
/// use glam::UVec2;
/// let d = octile(UVec2::new(0, 0), UVec2::new(3, 1));
/// assert!((d - (2.0 + std::f64::consts::SQRT_2)).abs() < 1e-12);
/// ```
pub fn octile(a: UVec2, b: UVec2) -> f64 {
    let dx = a.x.abs_diff(b.x) as f64;
    let dy = a.y.abs_diff(b.y) as f64;
    dx.max(dy) + (SQRT2 - 1.0) * dx.min(dy)
}

/// A cell whose state [`Grid::set_blocked`] changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CellChange {
    /// The cell.
    pub cell: UVec2,
    /// Its new state.
    pub blocked: bool,
}

/// A rectangle of cells, `min` inclusive, `max` exclusive.
///
/// ```
/// use bevy_walkthrough::roam::grid::CellRect;
/// use glam::UVec2;
/// let r = CellRect::new(UVec2::new(2, 2), UVec2::new(4, 5));
/// assert_eq!((r.width(), r.height(), r.area()), (2, 3, 6));
/// assert!(r.contains(UVec2::new(3, 4)) && !r.contains(UVec2::new(4, 4)));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct CellRect {
    /// First cell (inclusive).
    pub min: UVec2,
    /// One past the last cell (exclusive).
    pub max: UVec2,
}

impl CellRect {
    /// The rectangle `min..max`.
    pub fn new(min: UVec2, max: UVec2) -> Self {
        Self {
            min,
            max: max.max(min),
        }
    }

    /// The single cell `cell`.
    pub fn cell(cell: UVec2) -> Self {
        Self::new(cell, cell + UVec2::ONE)
    }

    /// Columns.
    pub fn width(&self) -> u32 {
        self.max.x - self.min.x
    }

    /// Rows.
    pub fn height(&self) -> u32 {
        self.max.y - self.min.y
    }

    /// Number of cells.
    pub fn area(&self) -> usize {
        self.width() as usize * self.height() as usize
    }

    /// Whether the rectangle holds `cell`.
    pub fn contains(&self, cell: UVec2) -> bool {
        cell.cmpge(self.min).all() && cell.cmplt(self.max).all()
    }

    /// Whether the two share a cell.
    pub fn intersects(&self, other: &CellRect) -> bool {
        self.min.cmplt(other.max).all() && other.min.cmplt(self.max).all()
    }

    /// The smallest rectangle holding both.
    pub fn union(&self, other: &CellRect) -> CellRect {
        CellRect::new(self.min.min(other.min), self.max.max(other.max))
    }

    /// Grown by `n` cells on every side, clipped to a `width` × `height` grid.
    pub fn grown(&self, n: u32, width: u32, height: u32) -> CellRect {
        CellRect::new(
            self.min.saturating_sub(UVec2::splat(n)),
            (self.max + UVec2::splat(n)).min(UVec2::new(width, height)),
        )
    }

    /// Row-major index of `cell` inside this rectangle (`cell` must be inside).
    pub fn local(&self, cell: UVec2) -> usize {
        (cell.y - self.min.y) as usize * self.width() as usize + (cell.x - self.min.x) as usize
    }

    /// The cell at a local row-major index.
    pub fn at(&self, local: usize) -> UVec2 {
        let w = self.width() as usize;
        self.min + UVec2::new((local % w) as u32, (local / w) as u32)
    }
}

/// An 8-connected occupancy grid with the no-corner-cutting rule.
///
/// ```
/// use bevy_walkthrough::roam::grid::Grid;
/// use glam::UVec2;
/// let mut grid = Grid::new(3, 3);
/// grid.set_blocked(UVec2::new(1, 0), true);
/// // (0,0) -> (1,1) would cut the corner of the blocked (1,0).
/// let n: Vec<_> = grid.neighbours(UVec2::new(0, 0)).map(|(c, _)| c).collect();
/// assert_eq!(n, vec![UVec2::new(0, 1)]);
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Grid {
    width: u32,
    height: u32,
    blocked: Vec<bool>,
    moves: Vec<u8>,
}

impl Grid {
    /// An all-free grid. Panics only if `width * height` overflows `usize`.
    pub fn new(width: u32, height: u32) -> Self {
        let n = (width as usize)
            .checked_mul(height as usize)
            .expect("grid size overflows usize");
        Self::from_blocked(width, height, vec![false; n])
    }

    /// A grid drawn as text, one string per row from y = 0: `@` is blocked, any other
    /// character free. `None` when there are no rows or they differ in length.
    ///
    /// ```
    /// use bevy_walkthrough::roam::grid::Grid;
    /// use glam::UVec2;
    /// let g = Grid::from_rows(&["..@", "..."]).unwrap();
    /// assert_eq!((g.width(), g.height()), (3, 2));
    /// assert!(!g.is_free(UVec2::new(2, 0)) && g.is_free(UVec2::new(2, 1)));
    /// assert!(Grid::from_rows(&["..", "."]).is_none());
    /// ```
    pub fn from_rows(rows: &[&str]) -> Option<Grid> {
        let width = rows.first()?.len();
        if width == 0 || rows.iter().any(|r| r.len() != width) {
            return None;
        }
        let blocked = rows
            .iter()
            .flat_map(|r| r.bytes().map(|b| b == b'@'))
            .collect();
        Some(Grid::from_blocked(width as u32, rows.len() as u32, blocked))
    }

    /// A grid from one `blocked` flag per cell, row-major. Panics if the length is not
    /// `width * height` (a caller bug, not input data: parsers check sizes first).
    pub fn from_blocked(width: u32, height: u32, blocked: Vec<bool>) -> Self {
        assert_eq!(
            blocked.len(),
            width as usize * height as usize,
            "cell count"
        );
        let mut grid = Self {
            width,
            height,
            moves: vec![0; blocked.len()],
            blocked,
        };
        for i in 0..grid.moves.len() {
            grid.moves[i] = grid.compute_moves(i);
        }
        grid
    }

    /// Columns.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Rows.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.blocked.len()
    }

    /// True for a 0×N or N×0 grid.
    pub fn is_empty(&self) -> bool {
        self.blocked.is_empty()
    }

    /// Whether `cell` lies on the grid.
    pub fn contains(&self, cell: UVec2) -> bool {
        cell.x < self.width && cell.y < self.height
    }

    /// Row-major index of a cell on the grid.
    pub fn index(&self, cell: UVec2) -> usize {
        cell.y as usize * self.width as usize + cell.x as usize
    }

    /// The cell at a row-major index.
    pub fn cell(&self, index: usize) -> UVec2 {
        UVec2::new(
            (index % self.width as usize) as u32,
            (index / self.width as usize) as u32,
        )
    }

    /// True for blocked cells and for cells off the grid.
    pub fn is_blocked(&self, cell: UVec2) -> bool {
        !self.contains(cell) || self.blocked[self.index(cell)]
    }

    /// True for free cells on the grid.
    pub fn is_free(&self, cell: UVec2) -> bool {
        !self.is_blocked(cell)
    }

    /// The per-cell flags, row-major.
    pub fn blocked_flags(&self) -> &[bool] {
        &self.blocked
    }

    /// Legal-move mask of the cell at `index`: bit `d` set when move `DIRECTIONS[d]` is allowed.
    pub fn moves(&self, index: usize) -> u8 {
        self.moves[index]
    }

    /// Sets a cell's state; returns the change, or `None` when the cell was already in that
    /// state or lies off the grid. The move masks of the cell and its 8 neighbours follow.
    pub fn set_blocked(&mut self, cell: UVec2, blocked: bool) -> Option<CellChange> {
        if !self.contains(cell) || self.blocked[self.index(cell)] == blocked {
            return None;
        }
        let i = self.index(cell);
        self.blocked[i] = blocked;
        for dy in -1..=1 {
            for dx in -1..=1 {
                if let Some(n) = self.offset(cell, dx, dy) {
                    let j = self.index(n);
                    self.moves[j] = self.compute_moves(j);
                }
            }
        }
        Some(CellChange { cell, blocked })
    }

    /// `cell + (dx, dy)` when that lies on the grid.
    pub fn offset(&self, cell: UVec2, dx: i32, dy: i32) -> Option<UVec2> {
        let x = cell.x.checked_add_signed(dx)?;
        let y = cell.y.checked_add_signed(dy)?;
        let n = UVec2::new(x, y);
        self.contains(n).then_some(n)
    }

    fn free_at(&self, cell: UVec2, dx: i32, dy: i32) -> bool {
        self.offset(cell, dx, dy)
            .is_some_and(|n| !self.blocked[self.index(n)])
    }

    fn compute_moves(&self, index: usize) -> u8 {
        if self.blocked[index] {
            return 0;
        }
        let c = self.cell(index);
        let mut mask = 0u8;
        for (d, &(dx, dy)) in DIRECTIONS.iter().enumerate() {
            let ok = self.free_at(c, dx, dy)
                && (d < 4 || (self.free_at(c, dx, 0) && self.free_at(c, 0, dy)));
            if ok {
                mask |= 1 << d;
            }
        }
        mask
    }

    /// Legal moves from `cell`: each neighbour with its step cost.
    pub fn neighbours(&self, cell: UVec2) -> impl Iterator<Item = (UVec2, f64)> + '_ {
        let mask = if self.contains(cell) {
            self.moves[self.index(cell)]
        } else {
            0
        };
        DIRECTIONS
            .iter()
            .enumerate()
            .filter(move |(d, _)| mask & (1 << d) != 0)
            .map(move |(d, &(dx, dy))| {
                let n = UVec2::new(
                    cell.x.wrapping_add_signed(dx),
                    cell.y.wrapping_add_signed(dy),
                );
                (n, move_cost(d))
            })
    }

    /// Whether one legal move leads from `a` to `b`.
    pub fn is_step(&self, a: UVec2, b: UVec2) -> bool {
        if !self.contains(a) || !self.contains(b) {
            return false;
        }
        let (dx, dy) = (b.x as i32 - a.x as i32, b.y as i32 - a.y as i32);
        DIRECTIONS
            .iter()
            .position(|&d| d == (dx, dy))
            .is_some_and(|d| self.moves[self.index(a)] & (1 << d) != 0)
    }

    /// The whole grid as a rectangle.
    pub fn bounds(&self) -> CellRect {
        CellRect::new(UVec2::ZERO, UVec2::new(self.width, self.height))
    }

    /// Number of blocked cells in `rect` (clipped to the grid).
    pub fn blocked_in(&self, rect: CellRect) -> usize {
        let x0 = rect.min.x.min(self.width) as usize;
        let x1 = rect.max.x.min(self.width) as usize;
        let y1 = rect.max.y.min(self.height);
        (rect.min.y..y1)
            .map(|y| {
                let row = y as usize * self.width as usize;
                self.blocked[row + x0..row + x1]
                    .iter()
                    .filter(|b| **b)
                    .count()
            })
            .sum()
    }
}

/// The free cell nearest to `cell` (Chebyshev rings outward, at most `max_ring` rings; ties
/// go to the smaller octile distance, then row-major order), e.g. to snap a clicked target
/// that lands on an obstacle. `cell` itself when it is free.
///
/// ```
/// use bevy_walkthrough::roam::grid::{nearest_free, Grid};
/// use glam::UVec2;
/// let mut grid = Grid::new(5, 5);
/// for y in 1..4 {
///     for x in 1..4 {
///         grid.set_blocked(UVec2::new(x, y), true);
///     }
/// }
/// assert_eq!(nearest_free(&grid, UVec2::new(2, 2), 1), None);
/// assert_eq!(nearest_free(&grid, UVec2::new(2, 2), 2), Some(UVec2::new(2, 0)));
/// assert_eq!(nearest_free(&grid, UVec2::new(0, 0), 3), Some(UVec2::new(0, 0)));
/// ```
pub fn nearest_free(grid: &Grid, cell: UVec2, max_ring: u32) -> Option<UVec2> {
    let c = cell.as_ivec2();
    for ring in 0..=max_ring as i32 {
        let best = (-ring..=ring)
            .flat_map(|dy| (-ring..=ring).map(move |dx| (dx, dy)))
            .filter(|&(dx, dy)| dx.abs() == ring || dy.abs() == ring)
            .map(|(dx, dy)| c + glam::IVec2::new(dx, dy))
            .filter(|p| p.cmpge(glam::IVec2::ZERO).all() && grid.is_free(p.as_uvec2()))
            .map(|p| p.as_uvec2())
            .min_by(|a, b| {
                octile(cell, *a)
                    .total_cmp(&octile(cell, *b))
                    .then((a.y, a.x).cmp(&(b.y, b.x)))
            });
        if best.is_some() {
            return best;
        }
    }
    None
}

/// Length of a cell path: 1 per orthogonal step, √2 per diagonal step (exact, recomputed
/// from the cells, never from a planner's running sum).
///
/// ```
/// use bevy_walkthrough::roam::grid::path_cost;
/// use glam::UVec2;
/// let p = [UVec2::new(0, 0), UVec2::new(1, 1), UVec2::new(2, 1)];
/// assert!((path_cost(&p) - (1.0 + std::f64::consts::SQRT_2)).abs() < 1e-12);
/// ```
pub fn path_cost(cells: &[UVec2]) -> f64 {
    let (mut straight, mut diagonal) = (0u64, 0u64);
    for w in cells.windows(2) {
        if w[0].x != w[1].x && w[0].y != w[1].y {
            diagonal += 1;
        } else {
            straight += 1;
        }
    }
    straight as f64 + diagonal as f64 * SQRT2
}

/// The cells of an octile-optimal straight path from `a` to `b`, both included: the
/// `min(|dx|, |dy|)` diagonal steps spread evenly among the straight ones (Bresenham), so the
/// path stays close to the segment. Its length is exactly [`octile`]`(a, b)`.
///
/// ```
/// use bevy_walkthrough::roam::grid::{octile, octile_line, path_cost};
/// use glam::UVec2;
/// let (a, b) = (UVec2::new(0, 0), UVec2::new(4, 2));
/// let cells: Vec<_> = octile_line(a, b).collect();
/// assert_eq!((cells.len(), cells[0], cells[4]), (5, a, b));
/// assert!((path_cost(&cells) - octile(a, b)).abs() < 1e-12);
/// ```
pub fn octile_line(a: UVec2, b: UVec2) -> impl Iterator<Item = UVec2> {
    let (dx, dy) = (b.x as i64 - a.x as i64, b.y as i64 - a.y as i64);
    let n = dx.abs().max(dy.abs());
    let m = dx.abs().min(dy.abs());
    let x_major = dx.abs() >= dy.abs();
    let (sx, sy) = (dx.signum(), dy.signum());
    (0..=n).map(move |k| {
        // Diagonal steps taken after k steps, rounded to the nearest: floor((2km + n) / 2n).
        let diag = if n == 0 { 0 } else { (2 * k * m + n) / (2 * n) };
        let (major, minor) = (k, diag);
        let (ox, oy) = if x_major {
            (major, minor)
        } else {
            (minor, major)
        };
        UVec2::new((a.x as i64 + sx * ox) as u32, (a.y as i64 + sy * oy) as u32)
    })
}

/// Whether [`octile_line`]`(a, b)` is a legal path: every cell free, no corner cut.
///
/// ```
/// use bevy_walkthrough::roam::grid::{line_is_free, Grid};
/// use glam::UVec2;
/// let mut grid = Grid::new(4, 4);
/// assert!(line_is_free(&grid, UVec2::new(0, 0), UVec2::new(3, 2)));
/// grid.set_blocked(UVec2::new(1, 1), true);
/// assert!(!line_is_free(&grid, UVec2::new(0, 0), UVec2::new(3, 3)));
/// ```
pub fn line_is_free(grid: &Grid, a: UVec2, b: UVec2) -> bool {
    if grid.is_blocked(a) || grid.is_blocked(b) {
        return false;
    }
    let mut prev = a;
    octile_line(a, b).skip(1).all(|c| {
        let ok = grid.is_step(prev, c);
        prev = c;
        ok
    })
}

/// What is wrong with a path, if anything (see [`check_path`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathDefect {
    /// The path has no cells.
    Empty,
    /// A cell is blocked or off the grid.
    BlockedCell(UVec2),
    /// Two consecutive cells are not one legal move apart (too far, or a cut corner).
    IllegalStep(UVec2, UVec2),
}

/// Checks that every cell is free and every step a legal move (no cut corner).
///
/// ```
/// use bevy_walkthrough::roam::grid::{check_path, Grid, PathDefect};
/// use glam::UVec2;
/// let mut grid = Grid::new(2, 2);
/// grid.set_blocked(UVec2::new(1, 0), true);
/// let cut = [UVec2::new(0, 0), UVec2::new(1, 1)];
/// assert_eq!(check_path(&grid, &cut), Err(PathDefect::IllegalStep(cut[0], cut[1])));
/// ```
pub fn check_path(grid: &Grid, cells: &[UVec2]) -> Result<(), PathDefect> {
    let first = *cells.first().ok_or(PathDefect::Empty)?;
    if grid.is_blocked(first) {
        return Err(PathDefect::BlockedCell(first));
    }
    for w in cells.windows(2) {
        if grid.is_blocked(w[1]) {
            return Err(PathDefect::BlockedCell(w[1]));
        }
        if !grid.is_step(w[0], w[1]) {
            return Err(PathDefect::IllegalStep(w[0], w[1]));
        }
    }
    Ok(())
}

/// Label of the blocked cells in [`Components`].
pub const NO_COMPONENT: u32 = u32::MAX;

/// Connected components of the free cells under the grid's move rule (a flood fill).
///
/// Moves are symmetric, so "same component" is exactly "a path exists".
///
/// ```
/// use bevy_walkthrough::roam::grid::{Components, Grid};
/// use glam::UVec2;
/// let mut grid = Grid::new(3, 1);
/// grid.set_blocked(UVec2::new(1, 0), true);
/// let comps = Components::new(&grid);
/// assert!(!comps.connected(&grid, UVec2::new(0, 0), UVec2::new(2, 0)));
/// assert_eq!(comps.count(), 2);
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Components {
    label: Vec<u32>,
    count: u32,
}

impl Components {
    /// Labels every free cell of `grid`.
    pub fn new(grid: &Grid) -> Self {
        let mut label = vec![NO_COMPONENT; grid.len()];
        let mut stack = Vec::new();
        let mut count = 0;
        for seed in 0..grid.len() {
            if grid.blocked[seed] || label[seed] != NO_COMPONENT {
                continue;
            }
            label[seed] = count;
            stack.push(seed);
            while let Some(i) = stack.pop() {
                for (n, _) in grid.neighbours(grid.cell(i)) {
                    let j = grid.index(n);
                    if label[j] == NO_COMPONENT {
                        label[j] = count;
                        stack.push(j);
                    }
                }
            }
            count += 1;
        }
        Self { label, count }
    }

    /// Number of components.
    pub fn count(&self) -> usize {
        self.count as usize
    }

    /// Component of a cell, [`NO_COMPONENT`] when blocked or off the grid.
    pub fn of(&self, grid: &Grid, cell: UVec2) -> u32 {
        if grid.contains(cell) {
            self.label[grid.index(cell)]
        } else {
            NO_COMPONENT
        }
    }

    /// Whether a path joins `a` and `b` (both free and in one component).
    pub fn connected(&self, grid: &Grid, a: UVec2, b: UVec2) -> bool {
        let ca = self.of(grid, a);
        ca != NO_COMPONENT && ca == self.of(grid, b)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A rectangular test grid drawn as text (`@` blocked).
    pub(crate) fn grid_from(rows: &[&str]) -> Grid {
        Grid::from_rows(rows).expect("a rectangular test grid")
    }

    #[test]
    fn open_cell_has_eight_moves_and_corner_has_three() {
        let g = Grid::new(3, 3);
        assert_eq!(g.neighbours(UVec2::new(1, 1)).count(), 8);
        assert_eq!(g.neighbours(UVec2::new(0, 0)).count(), 3);
        let diag: Vec<f64> = g.neighbours(UVec2::new(1, 1)).map(|(_, c)| c).collect();
        assert_eq!(diag.iter().filter(|c| **c == SQRT2).count(), 4);
    }

    #[test]
    fn diagonal_needs_both_orthogonals_free() {
        let g = grid_from(&["..", "@."]);
        assert!(!g.is_step(UVec2::new(0, 0), UVec2::new(1, 1)));
        assert!(!g.is_step(UVec2::new(1, 1), UVec2::new(0, 0)));
        assert!(g.is_step(UVec2::new(0, 0), UVec2::new(1, 0)));
    }

    #[test]
    fn set_blocked_updates_neighbour_masks_and_reports() {
        let mut g = Grid::new(3, 3);
        let change = g.set_blocked(UVec2::new(1, 0), true);
        assert_eq!(
            change,
            Some(CellChange {
                cell: UVec2::new(1, 0),
                blocked: true
            })
        );
        assert_eq!(g.set_blocked(UVec2::new(1, 0), true), None);
        assert_eq!(g.set_blocked(UVec2::new(9, 0), true), None);
        assert!(!g.is_step(UVec2::new(0, 0), UVec2::new(1, 1)));
        assert!(!g.is_step(UVec2::new(2, 1), UVec2::new(1, 0)));
        g.set_blocked(UVec2::new(1, 0), false);
        assert_eq!(g, Grid::new(3, 3));
    }

    #[test]
    fn check_path_rejects_blocked_and_jumps() {
        let g = grid_from(&["...", ".@.", "..."]);
        let through = [UVec2::new(0, 1), UVec2::new(1, 1)];
        assert_eq!(
            check_path(&g, &through),
            Err(PathDefect::BlockedCell(UVec2::new(1, 1)))
        );
        let jump = [UVec2::new(0, 0), UVec2::new(2, 0)];
        assert!(matches!(
            check_path(&g, &jump),
            Err(PathDefect::IllegalStep(..))
        ));
        let ok = [UVec2::new(0, 0), UVec2::new(1, 0), UVec2::new(2, 0)];
        assert_eq!(check_path(&g, &ok), Ok(()));
        assert_eq!(check_path(&g, &[]), Err(PathDefect::Empty));
    }

    #[test]
    fn components_respect_the_corner_rule() {
        // The two free cells touch only diagonally, through two blocked corners.
        let g = grid_from(&[".@", "@."]);
        let c = Components::new(&g);
        assert_eq!(c.count(), 2);
        assert!(!c.connected(&g, UVec2::new(0, 0), UVec2::new(1, 1)));
        assert_eq!(c.of(&g, UVec2::new(1, 0)), NO_COMPONENT);
    }

    #[test]
    fn blocked_in_counts_a_clipped_rectangle() {
        let g = grid_from(&["@.@", "...", "@@."]);
        assert_eq!(g.blocked_in(g.bounds()), 4);
        assert_eq!(
            g.blocked_in(CellRect::new(UVec2::new(1, 1), UVec2::new(5, 5))),
            1
        );
    }

    #[test]
    fn octile_lines_are_optimal_and_monotone_in_every_octant() {
        let c = UVec2::new(5, 5);
        for y in 0..11 {
            for x in 0..11 {
                let b = UVec2::new(x, y);
                let cells: Vec<_> = octile_line(c, b).collect();
                assert_eq!((cells[0], *cells.last().unwrap()), (c, b));
                assert!((path_cost(&cells) - octile(c, b)).abs() < 1e-9, "{b}");
                assert!(
                    cells
                        .windows(2)
                        .all(|w| Grid::new(11, 11).is_step(w[0], w[1]))
                );
            }
        }
    }

    #[test]
    fn octile_matches_a_breadth_first_search_on_an_empty_grid() {
        let g = Grid::new(7, 5);
        let start = UVec2::new(2, 1);
        let mut dist = vec![f64::INFINITY; g.len()];
        dist[g.index(start)] = 0.0;
        // Bellman-Ford style relaxation is enough on 35 cells.
        for _ in 0..g.len() {
            for i in 0..g.len() {
                for (n, c) in g.neighbours(g.cell(i)) {
                    let j = g.index(n);
                    if dist[i] + c < dist[j] {
                        dist[j] = dist[i] + c;
                    }
                }
            }
        }
        for (i, d) in dist.iter().enumerate() {
            assert!((d - octile(start, g.cell(i))).abs() < 1e-9);
        }
    }
}
