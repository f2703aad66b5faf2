use super::super::astar::find_path;
use super::*;

/// A seeded random grid (xorshift64*).
pub(in super::super) fn random_grid(w: u32, h: u32, density: f64, seed: u64) -> Grid {
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let blocked = (0..w * h)
        .map(|_| {
            x ^= x >> 12;
            x ^= x << 25;
            x ^= x >> 27;
            let unit = (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
            unit < density
        })
        .collect();
    Grid::from_blocked(w, h, blocked)
}

/// Parameters without the next-hop table, so the node graph is what gets tested.
fn params(region_size: u32, min_size: u32, r: f32) -> HierarchyParams {
    HierarchyParams {
        region_size,
        min_size,
        r,
        table_cells: 0,
        ..HierarchyParams::default()
    }
}

#[test]
fn every_region_rule_matches_its_obstacle_ratio_and_leaves_tile_the_grid() {
    for (seed, density, p) in [
        (1, 0.05, params(16, 4, 0.2)),
        (2, 0.15, params(16, 2, 0.1)),
        (3, 0.30, params(32, 8, 0.5)),
        (4, 0.02, params(8, 8, 0.0)),
    ] {
        let grid = random_grid(45, 37, density, seed);
        let h = Hierarchy::build(grid.clone(), p).unwrap();
        let mut cover = vec![0u32; grid.len()];
        for region in h.regions() {
            let r = region.rect;
            let blocked = (0..r.area()).filter(|&i| grid.is_blocked(r.at(i))).count();
            assert_eq!(region.obstacle_ratio, blocked as f32 / r.area() as f32);
            let side = r.width().max(r.height());
            assert_eq!(
                region.rule,
                classify(region.obstacle_ratio, p.r, side, p.min_size)
            );
            if region.depth == 0 {
                assert_eq!(r.min % p.region_size, UVec2::ZERO);
                assert!(r.width() == p.region_size || r.max.x == 45);
            }
            if region.rule != Rule::Subdivide {
                (0..r.area()).for_each(|i| cover[grid.index(r.at(i))] += 1);
            }
        }
        assert!(
            cover.iter().all(|&c| c == 1),
            "leaves must tile the grid once"
        );
    }
}

#[test]
fn invalid_parameters_are_rejected() {
    let g = Grid::new(8, 8);
    for p in [
        params(2, 1, 0.2),
        params(512, 8, 0.2),
        params(16, 0, 0.2),
        params(16, 32, 0.2),
        params(16, 4, 1.5),
        HierarchyParams {
            spacing: 0,
            ..HierarchyParams::default()
        },
        HierarchyParams {
            cache_nodes: 70_000,
            ..HierarchyParams::default()
        },
        HierarchyParams {
            table_cells: 1 << 20,
            ..HierarchyParams::default()
        },
    ] {
        assert!(Hierarchy::build(g.clone(), p).is_err(), "{p:?}");
    }
}

#[test]
fn exact_graph_distances_are_grid_distances() {
    let grid = random_grid(40, 40, 0.2, 7);
    let h = Hierarchy::build(grid.clone(), params(16, 4, 0.2)).unwrap();
    assert!(h.is_exact());
    let cache = h.cache.as_ref().unwrap();
    let k = h.node_count() as u32;
    for u in (0..k).step_by(7) {
        for v in (0..k).step_by(11) {
            let (a, b) = (h.nodes[u as usize].cell, h.nodes[v as usize].cell);
            match find_path(&grid, a, b) {
                Some(p) => assert!((cache.dist(u, v) as f64 - p.cost).abs() < 1e-3, "{a} {b}"),
                None => assert!(cache.dist(u, v).is_infinite()),
            }
        }
    }
}

#[test]
fn lattice_mode_is_used_when_the_full_graph_is_too_big() {
    let grid = random_grid(40, 40, 0.1, 8);
    let small = HierarchyParams {
        cache_nodes: 0,
        ..params(16, 4, 0.2)
    };
    let h = Hierarchy::build(grid.clone(), small).unwrap();
    assert!(!h.is_exact());
    let full = Hierarchy::build(grid, params(16, 4, 0.2)).unwrap();
    assert!(h.node_count() < full.node_count());
}
