//! Next-hop tables for small grids: for every free goal cell, the first move of a shortest
//! path from every cell toward it, so a query is a walk down one table row (a compressed
//! all-pairs answer, the idea of "compressed path databases" without the compression).
//!
//! Stages of [`NextHop::build`]:
//! 1. one Dijkstra per free goal over the grid's moves. Only two step costs exist (1 and
//!    √2), so the open list is two FIFO queues, one per cost: cells are settled in
//!    non-decreasing distance, hence each queue stays sorted and the smaller head is the
//!    next cell (exact Dijkstra in O(cells) per goal, no heap);
//! 2. each settled cell stores, as a 4-bit code, the move back to the cell it was reached
//!    from: the first step of a shortest path toward the goal (moves are symmetric).
//!
//! Memory is half a byte per (free goal, cell) pair: a 49 × 49 map with 2,054 free cells
//! takes 2.4 MiB; [`NextHop::build`] refuses grids of more than [`MAX_TABLE_CELLS`] cells.
//! Build time grows with free cells × cells (see `HierarchyParams::table_cells`).

use std::collections::VecDeque;

use glam::UVec2;

use super::grid::{DIRECTIONS, Grid};

/// Largest grid (cells, blocked included) a table is built for: 16,384 cells give at most
/// 128 MiB.
pub const MAX_TABLE_CELLS: usize = 1 << 14;

/// Code of "no move" (the goal itself, or a cell that cannot reach it).
const NONE: u8 = 15;

/// The move opposite to each of [`DIRECTIONS`].
const OPPOSITE: [u8; 8] = [1, 0, 3, 2, 7, 6, 5, 4];

/// First moves of shortest paths toward every free cell.
///
/// ```
/// use bevy_walkthrough::roam::{grid::Grid, table::NextHop};
/// use glam::UVec2;
/// let mut grid = Grid::new(5, 3);
/// for y in 0..2 {
///     grid.set_blocked(UVec2::new(2, y), true);
/// }
/// let table = NextHop::build(&grid).unwrap();
/// let cells = table.path(&grid, UVec2::new(0, 0), UVec2::new(4, 0)).unwrap();
/// // Round the wall's foot: 4 straight steps and 2 diagonals, as A* finds.
/// assert_eq!(cells.len(), 7);
/// assert_eq!((cells[0], cells[6]), (UVec2::new(0, 0), UVec2::new(4, 0)));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NextHop {
    width: u32,
    cells: usize,
    /// Bytes per row: two cells per byte.
    stride: usize,
    /// Row of each goal cell (grid index → row), `u32::MAX` for blocked cells.
    row_of: Vec<u32>,
    /// Row-major 4-bit move codes.
    codes: Vec<u8>,
}

/// Why a table was not built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TableError {
    /// The grid is larger than [`MAX_TABLE_CELLS`].
    #[error("a next-hop table needs at most {MAX_TABLE_CELLS} cells, the grid has {0}")]
    TooLarge(usize),
}

impl NextHop {
    /// Runs the Dijkstras (see the module docs).
    pub fn build(grid: &Grid) -> Result<Self, TableError> {
        let n = grid.len();
        if n > MAX_TABLE_CELLS {
            return Err(TableError::TooLarge(n));
        }
        let mut row_of = vec![u32::MAX; n];
        let goals: Vec<usize> = (0..n).filter(|&i| !grid.blocked_flags()[i]).collect();
        for (row, &g) in goals.iter().enumerate() {
            row_of[g] = row as u32;
        }
        let stride = n.div_ceil(2);
        let mut codes = vec![NONE * 17; goals.len() * stride];
        let mut search = Search::new(grid);
        for (row, &g) in goals.iter().enumerate() {
            search.run(grid, g, &mut codes[row * stride..(row + 1) * stride]);
        }
        Ok(Self {
            width: grid.width(),
            cells: n,
            stride,
            row_of,
            codes,
        })
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.codes.len() + self.row_of.len() * 4
    }

    /// The cells of a shortest path from `start` to `goal`, both included; `None` when
    /// either is blocked or off the grid, or the goal cannot be reached. `grid` must be
    /// the grid the table was built from.
    pub fn path(&self, grid: &Grid, start: UVec2, goal: UVec2) -> Option<Vec<UVec2>> {
        if grid.len() != self.cells || grid.is_blocked(start) || grid.is_blocked(goal) {
            return None;
        }
        let row = self.row_of[grid.index(goal)] as usize;
        let codes = &self.codes[row * self.stride..(row + 1) * self.stride];
        let (mut at, end) = (grid.index(start), grid.index(goal));
        let (mut x, mut y) = (start.x as i32, start.y as i32);
        let mut cells = Vec::with_capacity(
            start.x.abs_diff(goal.x).max(start.y.abs_diff(goal.y)) as usize * 2 + 1,
        );
        cells.push(start);
        // A shortest path visits each cell once; the bound only guards against misuse.
        for _ in 0..self.cells {
            if at == end {
                return Some(cells);
            }
            let code = (codes[at >> 1] >> ((at & 1) * 4)) & 15;
            let (dx, dy) = *DIRECTIONS.get(code as usize)?;
            (x, y) = (x + dx, y + dy);
            at = (y as u32 * self.width + x as u32) as usize;
            cells.push(UVec2::new(x as u32, y as u32));
        }
        None
    }
}

/// Reusable state of the per-goal Dijkstra.
struct Search {
    done: Vec<u32>,
    /// Best distance queued so far (valid where `seen` has the current stamp).
    best: Vec<f64>,
    seen: Vec<u32>,
    stamp: u32,
    /// Open lists for steps of cost 1 and √2: (distance, cell, move code).
    queues: [VecDeque<(f64, u32, u8)>; 2],
}

impl Search {
    fn new(grid: &Grid) -> Self {
        Self {
            done: vec![0; grid.len()],
            best: vec![0.0; grid.len()],
            seen: vec![0; grid.len()],
            stamp: 0,
            queues: [VecDeque::new(), VecDeque::new()],
        }
    }

    /// Settles every cell reachable from `goal`, writing its code into `codes`.
    fn run(&mut self, grid: &Grid, goal: usize, codes: &mut [u8]) {
        self.stamp += 1;
        (self.seen[goal], self.best[goal]) = (self.stamp, 0.0);
        let w = grid.width() as isize;
        let offsets = DIRECTIONS.map(|(dx, dy)| dx as isize + dy as isize * w);
        self.queues[0].push_back((0.0, goal as u32, NONE));
        while let Some((d, cell, code)) = self.pop() {
            let c = cell as usize;
            if self.done[c] == self.stamp {
                continue;
            }
            self.done[c] = self.stamp;
            codes[c >> 1] = (codes[c >> 1] & !(15 << ((c & 1) * 4))) | (code << ((c & 1) * 4));
            let mask = grid.moves(c);
            for (dir, &off) in offsets.iter().enumerate() {
                if mask & (1 << dir) == 0 {
                    continue;
                }
                let n = (c as isize + off) as usize;
                let (q, cost) = if dir < 4 {
                    (0, 1.0)
                } else {
                    (1, std::f64::consts::SQRT_2)
                };
                let nd = d + cost;
                let fresh = self.seen[n] != self.stamp;
                if self.done[n] != self.stamp && (fresh || nd < self.best[n]) {
                    (self.seen[n], self.best[n]) = (self.stamp, nd);
                    self.queues[q].push_back((nd, n as u32, OPPOSITE[dir]));
                }
            }
        }
    }

    /// The open entry of smallest distance.
    fn pop(&mut self) -> Option<(f64, u32, u8)> {
        let pick = match (self.queues[0].front(), self.queues[1].front()) {
            (Some(a), Some(b)) => usize::from(b.0 < a.0),
            (Some(_), None) => 0,
            (None, Some(_)) => 1,
            (None, None) => return None,
        };
        self.queues[pick].pop_front()
    }
}

#[cfg(test)]
mod tests {
    use super::super::astar::AStar;
    use super::super::grid::{check_path, path_cost};
    use super::super::hierarchy::tests::random_grid;
    use super::*;

    #[test]
    fn table_paths_are_legal_and_as_short_as_astar_on_random_grids() {
        for (seed, density) in [(1, 0.1), (2, 0.25), (3, 0.4)] {
            let grid = random_grid(23, 17, density, seed);
            let table = NextHop::build(&grid).unwrap();
            let mut astar = AStar::new();
            for a in (0..grid.len()).step_by(5) {
                for b in (0..grid.len()).step_by(7) {
                    let (a, b) = (grid.cell(a), grid.cell(b));
                    let truth = astar.search(&grid, a, b).path;
                    let ours = table.path(&grid, a, b);
                    assert_eq!(ours.is_some(), truth.is_some(), "{a} -> {b}");
                    let (Some(cells), Some(truth)) = (ours, truth) else {
                        continue;
                    };
                    assert_eq!(check_path(&grid, &cells), Ok(()));
                    assert_eq!((cells[0], *cells.last().unwrap()), (a, b));
                    assert!((path_cost(&cells) - truth.cost).abs() < 1e-9, "{a} -> {b}");
                }
            }
        }
    }

    #[test]
    fn memory_is_half_a_byte_per_goal_and_cell_and_big_grids_are_refused() {
        let grid = random_grid(10, 10, 0.2, 4);
        let free = grid.blocked_flags().iter().filter(|b| !**b).count();
        let t = NextHop::build(&grid).unwrap();
        assert_eq!(t.codes.len(), free * 50);
        assert!(NextHop::build(&Grid::new(200, 100)).is_err());
        assert!(t.path(&Grid::new(3, 3), UVec2::ZERO, UVec2::ONE).is_none());
    }
}
