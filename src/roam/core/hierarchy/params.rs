//! The tuning of the region tree and the node graph, and its checks.

use super::super::table::MAX_TABLE_CELLS;

/// Tuning of the region tree and the node graph.
///
/// Measured with `bench_roam --ours-only` (release build, this project's 2-core machine while
/// other builds ran, so times carry ±20 % noise), changing one parameter from the default:
/// median query time, then mean / max suboptimality against the `.scen` optima; "exact"
/// marks maps whose full crossing graph fits `cache_nodes` (optimal paths).
///
/// | change | bg512 (lattice) | maze512 (lattice) | den011d | arena |
/// |---|---|---|---|---|
/// | defaults | 39 µs, 0.11 / 2.38 %; 39 MiB, 0.5 s build | 96 µs, 0 / 0 %; 84 MiB | 6.8 µs exact; 17 MiB | 2.3 µs exact; 6 MiB |
/// | `region_size` 16, `min_size` 4 | 104 µs, 0.29 / 4.93 % | 256 µs | 53 µs, lattice, 0.24 / 6.4 % | 2.0 µs |
/// | `region_size` 32 | 68 µs, 0.20 / 3.69 % | 170 µs | 6.1 µs | 2.0 µs |
/// | `region_size` 128 | 39 µs, 0.08 / 1.89 %; 85 MiB, 1.4 s | 40 µs, exact; 155 MiB, 1.1 s | 11 µs (p95 706 µs) | 1.4 µs |
/// | `min_size` 4 / 16 | 43 / 42 µs, same paths | 103 / 97 µs | 8.3 / 8.0 µs | 1.3 / 2.1 µs |
/// | `r` 0.05 | 38 µs, 0.10 / 1.98 % | 94 µs | 11 µs | 10.4 µs: one A* leaf |
/// | `r` 0.5 | 91 µs, 0.24 / 3.69 % | 210 µs | 20 µs, lattice, 0.15 / 2.5 % | 2.3 µs |
/// | `spacing` 2 | 62 µs, 0.05 / 2.72 %; 72 MiB | 95 µs | (exact) | (exact) |
/// | `spacing` 8 | 31 µs, 0.22 / 6.63 % | 95 µs | (exact) | (exact) |
/// | `shortcut_window` 0 | 37 µs, 0.32 / 4.34 % | 92 µs | (exact) | (exact) |
/// | `landmarks` 0 / 16 | 69 / 45 µs | 323 / 96 µs | (exact) | (exact) |
/// | `cache_nodes` 0 | (lattice) | (lattice) | 12 µs, 0.10 / 2.5 % | 9.9 µs, 0.48 / 7.6 % |
///
/// In words: a larger R subdivides more regions into more, smaller leaves, so more nodes
/// and slower queries (the paper's "positive correlation with the search time"); larger
/// regions mean fewer nodes and faster lattice queries at the price of memory and build
/// time; `spacing` trades speed against detours; the shortcut pass halves the remaining
/// detours; landmarks (ALT) cut lattice-mode search 2–3× on obstacle-rich maps.
/// `short_query` made no difference on the corpus but cut the worst ratio on the seeded
/// random grids of the route tests from 1.22 to 1.09.
///
/// ```
/// use bevy_walkthrough::roam::{grid::Grid, hierarchy::{Hierarchy, HierarchyParams}};
/// let lattice = HierarchyParams { cache_nodes: 0, ..HierarchyParams::default() };
/// assert!(!Hierarchy::build(Grid::new(100, 100), lattice).unwrap().is_exact());
/// assert!(Hierarchy::build(Grid::new(100, 100), HierarchyParams::default()).unwrap().is_exact());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HierarchyParams {
    /// Side of the top regions, in cells (4 to 256).
    pub region_size: u32,
    /// Smallest side subdivision goes down to (1 to `region_size`).
    pub min_size: u32,
    /// Threshold R on the obstacle ratio E (0 to 1).
    pub r: f32,
    /// Lattice step of nodes along long entrances in lattice mode (≥ 1).
    pub spacing: u32,
    /// Lattice mode: how many nodes ahead the shortcut pass looks (0 turns it off).
    pub shortcut_window: usize,
    /// Lattice mode: start–goal octile distance up to which a bounded A* is also run.
    pub short_query: u32,
    /// Largest exact node graph whose all-pairs distances are cached (0 to 65,535).
    pub cache_nodes: usize,
    /// Lattice mode: landmarks of the ALT heuristic (0 to 64; 0 leaves plain octile).
    pub landmarks: usize,
    /// Grids of at most this many cells (blocked included; 0 to
    /// [`MAX_TABLE_CELLS`](super::super::table::MAX_TABLE_CELLS)) get a next-hop table
    /// ([`super::super::table`]) instead of the all-pairs node cache, so a query is a table walk.
    pub table_cells: usize,
}

impl Default for HierarchyParams {
    fn default() -> Self {
        Self {
            region_size: 64,
            min_size: 8,
            r: 0.2,
            spacing: 4,
            shortcut_window: 6,
            short_query: 24,
            cache_nodes: 2048,
            landmarks: 8,
            table_cells: 4096,
        }
    }
}

/// Why a hierarchy could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HierarchyError {
    /// A parameter is out of its documented range.
    #[error("invalid hierarchy parameter: {0}")]
    InvalidParams(&'static str),
}

pub(super) fn check(p: &HierarchyParams) -> Result<(), HierarchyError> {
    let bad = |why| Err(HierarchyError::InvalidParams(why));
    if !(4..=256).contains(&p.region_size) {
        return bad("region_size must be 4 to 256 (cost fields index cells with u16)");
    }
    if p.min_size == 0 || p.min_size > p.region_size {
        return bad("min_size must be 1 to region_size");
    }
    if !(0.0..=1.0).contains(&p.r) {
        return bad("r must be between 0 and 1");
    }
    if p.spacing == 0 {
        return bad("spacing must be at least 1");
    }
    if p.cache_nodes > u16::MAX as usize {
        return bad("cache_nodes must be at most 65535");
    }
    if p.landmarks > 64 {
        return bad("landmarks must be at most 64");
    }
    if p.table_cells > MAX_TABLE_CELLS {
        return bad("table_cells must be at most 16384");
    }
    Ok(())
}
