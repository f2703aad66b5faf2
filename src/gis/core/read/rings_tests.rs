//! Tests of ring cleaning and sorting.

use super::*;

fn square(x: f64, y: f64, size: f64, clockwise: bool) -> Vec<DVec2> {
    let mut r = vec![
        DVec2::new(x, y),
        DVec2::new(x + size, y),
        DVec2::new(x + size, y + size),
        DVec2::new(x, y + size),
        DVec2::new(x, y),
    ];
    if clockwise {
        r.reverse();
    }
    r
}

fn read(rings: Vec<Vec<DVec2>>) -> (Vec<Polygon>, ReadReport) {
    let mut report = ReadReport::default();
    let cleaned = rings
        .into_iter()
        .filter_map(|r| clean(r, &mut report))
        .collect();
    (polygons(cleaned, &mut report), report)
}

#[test]
fn spec_winding_becomes_kernel_winding_with_holes_in_their_outers() {
    // Two outers (clockwise in the file), a hole (counter-clockwise) in the second.
    let (polys, report) = read(vec![
        square(0.0, 0.0, 1.0, true),
        square(10.0, 0.0, 4.0, true),
        square(11.0, 1.0, 1.0, false),
    ]);
    assert_eq!((report.rings_outer, report.rings_hole), (2, 1));
    assert_eq!(report.rings_rewound, 0);
    assert_eq!(polys.len(), 2);
    assert!(polys[0].holes.is_empty());
    assert_eq!(polys[1].holes.len(), 1);
    assert!(signed_area(&polys[1].outer) > 0.0);
    assert!(signed_area(&polys[1].holes[0]) < 0.0);
    assert_eq!(polygon_area(&polys[1]), 15.0);
    // Rings are open.
    assert_eq!(polys[0].outer.len(), 4);
}

#[test]
fn records_wound_all_one_way_are_sorted_by_containment() {
    for clockwise in [false, true] {
        let (polys, report) = read(vec![
            square(1.0, 1.0, 1.0, clockwise),
            square(0.0, 0.0, 10.0, clockwise),
            square(20.0, 0.0, 1.0, clockwise),
        ]);
        assert_eq!((report.rings_outer, report.rings_hole), (2, 1));
        assert_eq!(polys.iter().map(|p| p.holes.len()).sum::<usize>(), 1);
        let rewound = if clockwise { 1 } else { 2 };
        assert_eq!(report.rings_rewound, rewound, "clockwise {clockwise}");
        for p in &polys {
            assert!(signed_area(&p.outer) > 0.0);
            assert!(p.holes.iter().all(|h| signed_area(h) < 0.0));
        }
    }
}

#[test]
fn an_island_in_a_lake_is_an_outer_again() {
    let (polys, report) = read(vec![
        square(0.0, 0.0, 10.0, false),
        square(2.0, 2.0, 6.0, false),
        square(4.0, 4.0, 1.0, false),
    ]);
    assert_eq!((report.rings_outer, report.rings_hole), (2, 1));
    assert_eq!(polys.len(), 2);
}

#[test]
fn a_hole_outside_every_outer_becomes_an_outer() {
    let (polys, report) = read(vec![
        square(0.0, 0.0, 1.0, true),
        square(5.0, 5.0, 1.0, false),
    ]);
    assert_eq!((report.rings_outer, report.rings_hole), (2, 0));
    assert_eq!(report.rings_rewound, 1);
    assert!(polys.iter().all(|p| signed_area(&p.outer) > 0.0));
}

#[test]
fn a_single_counter_clockwise_ring_is_an_outer() {
    let (polys, report) = read(vec![square(0.0, 0.0, 2.0, false)]);
    assert_eq!((report.rings_outer, report.rings_rewound), (1, 1));
    assert_eq!(polygon_area(&polys[0]), 4.0);
}

#[test]
fn unclosed_repeated_and_spiky_rings_are_repaired() {
    let p = |x: f64, y: f64| DVec2::new(x, y);
    // Unclosed, a repeated point, and a spike out to (5, 0) and back.
    let ring = vec![
        p(0.0, 0.0),
        p(2.0, 0.0),
        p(5.0, 0.0),
        p(2.0, 0.0),
        p(2.0, 0.0),
        p(2.0, 2.0),
        p(0.0, 2.0),
    ];
    let (polys, report) = read(vec![ring]);
    assert_eq!(report.rings_unclosed, 1);
    assert_eq!(report.points_duplicate, 2);
    assert_eq!(report.points_spike, 1);
    assert_eq!(polys[0].outer.len(), 4);
    assert_eq!(polygon_area(&polys[0]), 4.0);
}

#[test]
fn degenerate_rings_are_skipped_and_counted() {
    let p = |x: f64, y: f64| DVec2::new(x, y);
    let line = vec![p(0.0, 0.0), p(1.0, 1.0), p(2.0, 2.0), p(0.0, 0.0)];
    let two_points = vec![p(0.0, 0.0), p(1.0, 0.0), p(0.0, 0.0)];
    let bow_tie = vec![
        p(0.0, 0.0),
        p(4.0, 2.0),
        p(4.0, 0.0),
        p(0.0, 1.0),
        p(0.0, 0.0),
    ];
    let nan = vec![p(0.0, 0.0), p(f64::NAN, 0.0), p(1.0, 1.0), p(0.0, 0.0)];
    let (polys, report) = read(vec![line, two_points, bow_tie, nan, vec![]]);
    assert!(polys.is_empty());
    assert_eq!(report.rings_zero_area, 3);
    assert_eq!(report.rings_self_intersecting, 1);
    assert_eq!(report.rings_non_finite, 1);
}

#[test]
fn touching_at_a_vertex_is_not_a_crossing_but_overlapping_edges_are() {
    let p = |x: f64, y: f64| DVec2::new(x, y);
    // A ring that touches itself at (1, 1) (two lobes): allowed.
    let lobes = vec![
        p(0.0, 0.0),
        p(1.0, 1.0),
        p(2.0, 0.0),
        p(2.0, 2.0),
        p(1.0, 1.0),
        p(0.0, 2.0),
    ];
    let mut budget = CROSSING_BUDGET;
    assert_eq!(self_intersects(&lobes, &mut budget), Some(false));
    // Two edges running along the same line in opposite directions.
    let overlap = vec![
        p(0.0, 0.0),
        p(4.0, 0.0),
        p(4.0, 1.0),
        p(3.0, 0.0),
        p(1.0, 0.0),
        p(0.0, 1.0),
    ];
    assert_eq!(self_intersects(&overlap, &mut budget), Some(true));
    let mut tiny = 0;
    assert_eq!(self_intersects(&overlap, &mut tiny), None);
}

#[test]
fn slivers_below_the_coordinate_resolution_are_zero_area() {
    // A thin triangle of 2e-14 square degrees near New York: its winding in an
    // absolute-coordinate shoelace sum is rounding noise.
    let p = |x: f64, y: f64| DVec2::new(x, y);
    let sliver = vec![
        p(-73.991_778_464_054_68, 40.712_795_775_905_33),
        p(-73.991_840_863_952_58, 40.712_874_264_532_3),
        p(-73.991_795_042_877_29, 40.712_816_629_839_665),
    ];
    assert!(signed_area(&sliver).abs() > 0.0);
    let (polys, report) = read(vec![sliver]);
    assert!(polys.is_empty());
    assert_eq!(report.rings_zero_area, 1);
    // A 0.05 m² ring in SWEREF99 TM metres is kept.
    let (polys, _) = read(vec![square(318_050.0, 6_399_103.0, 0.22, true)]);
    assert_eq!(polys.len(), 1);
}

#[test]
fn large_coordinates_keep_their_area() {
    let base = DVec2::new(318_050.0, 6_399_103.0);
    let ring: Vec<DVec2> = square(0.0, 0.0, 0.25, true)
        .iter()
        .map(|&q| q + base)
        .collect();
    assert!((signed_area(&ring) + 0.0625).abs() < 1e-12);
}
