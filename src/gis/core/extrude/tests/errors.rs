//! Bad footprints and shapes are errors, never panics.

use glam::DVec2;

use super::checks::assert_closed_manifold;
use super::shapes::*;
use crate::gis::core::Polygon;
use crate::gis::core::extrude::*;

fn square() -> Polygon {
    rectangle(10.0, 10.0, 0.0, DVec2::ZERO)
}

fn try_flat(polygon: &Polygon) -> Result<Building, ExtrudeError> {
    extrude(polygon, DVec2::ZERO, &BuildingShape::new(0.0, 5.0))
}

#[test]
fn rings_with_fewer_than_three_points_are_errors() {
    let mut polygon = square();
    polygon.outer.truncate(2);
    assert_eq!(
        try_flat(&polygon),
        Err(ExtrudeError::TooFewPoints { ring: 0, points: 2 })
    );
    let mut holed = square();
    holed.holes.push(vec![DVec2::ZERO]);
    assert_eq!(
        try_flat(&holed),
        Err(ExtrudeError::TooFewPoints { ring: 1, points: 1 })
    );
    assert!(matches!(
        try_flat(&Polygon::default()),
        Err(ExtrudeError::TooFewPoints { .. })
    ));
}

#[test]
fn non_finite_points_and_anchors_are_errors() {
    let mut polygon = square();
    polygon.outer[2].y = f64::NAN;
    assert_eq!(
        try_flat(&polygon),
        Err(ExtrudeError::NonFinitePoint { ring: 0, index: 2 })
    );
    polygon.outer[2].y = f64::INFINITY;
    assert_eq!(
        try_flat(&polygon),
        Err(ExtrudeError::NonFinitePoint { ring: 0, index: 2 })
    );
    let anchor = DVec2::new(f64::NAN, 0.0);
    let err = extrude(&square(), anchor, &BuildingShape::new(0.0, 1.0));
    assert_eq!(err, Err(ExtrudeError::NonFiniteAnchor));
    // Finite points far apart whose offset from the anchor overflows.
    let huge = Polygon {
        outer: vec![
            DVec2::splat(-f64::MAX),
            DVec2::new(f64::MAX, 0.0),
            DVec2::splat(f64::MAX),
        ],
        holes: vec![],
    };
    assert!(matches!(
        extrude(&huge, DVec2::splat(f64::MAX), &BuildingShape::new(0.0, 1.0)),
        Err(ExtrudeError::NonFinitePoint { .. })
    ));
}

#[test]
fn zero_area_footprints_are_errors() {
    let p = |x: f64, y: f64| DVec2::new(x, y);
    let line = Polygon {
        outer: vec![p(0.0, 0.0), p(1.0, 1.0), p(2.0, 2.0), p(3.0, 3.0)],
        holes: vec![],
    };
    assert_eq!(try_flat(&line), Err(ExtrudeError::ZeroArea { ring: 0 }));
    let repeated = Polygon {
        outer: vec![p(1.0, 1.0); 5],
        holes: vec![],
    };
    assert_eq!(try_flat(&repeated), Err(ExtrudeError::ZeroArea { ring: 0 }));
    let bowtie = Polygon {
        outer: vec![p(0.0, 0.0), p(2.0, 2.0), p(2.0, 0.0), p(0.0, 2.0)],
        holes: vec![],
    };
    assert_eq!(try_flat(&bowtie), Err(ExtrudeError::ZeroArea { ring: 0 }));
    // Ten metres long and 30 µm wide: a sliver, not a building.
    let sliver = Polygon {
        outer: vec![p(0.0, 0.0), p(10.0, 0.0), p(5.0, 3e-5)],
        holes: vec![],
    };
    assert_eq!(try_flat(&sliver), Err(ExtrudeError::ZeroArea { ring: 0 }));
    let mut flat_hole = square();
    flat_hole
        .holes
        .push(vec![p(-1.0, 0.0), p(0.0, 0.0), p(1.0, 0.0)]);
    assert_eq!(
        try_flat(&flat_hole),
        Err(ExtrudeError::ZeroArea { ring: 1 })
    );
}

#[test]
fn holes_covering_the_outer_ring_are_errors() {
    let mut polygon = square();
    polygon.holes.push(reversed(polygon.outer.clone()));
    assert!(matches!(
        try_flat(&polygon),
        Err(ExtrudeError::NoNetArea { .. })
    ));
}

#[test]
fn crossing_rings_are_errors_and_stray_holes_coverage_errors() {
    let p = |x: f64, y: f64| DVec2::new(x, y);
    // A lopsided bowtie: its lobes' areas do not cancel.
    let bowtie = Polygon {
        outer: vec![p(0.0, 0.0), p(4.0, 4.0), p(4.0, 0.0), p(0.0, 1.0)],
        holes: vec![],
    };
    assert_eq!(
        try_flat(&bowtie),
        Err(ExtrudeError::RingsCross {
            first: 0,
            second: 0
        })
    );
    let mut crossing = square();
    crossing
        .holes
        .push(reversed(rect_ring(p(3.0, 3.0), p(7.0, 7.0))));
    assert_eq!(
        try_flat(&crossing),
        Err(ExtrudeError::RingsCross {
            first: 0,
            second: 1
        })
    );
    let mut on_the_wall = square();
    on_the_wall
        .holes
        .push(vec![p(-5.0, 0.0), p(-3.0, 2.0), p(-3.0, -2.0)]);
    assert_eq!(
        try_flat(&on_the_wall),
        Err(ExtrudeError::RingsTouch {
            first: 0,
            second: 1
        })
    );
    // A courtyard touching the outer corner: the wall edge there would join four walls.
    let mut at_the_corner = square();
    at_the_corner
        .holes
        .push(vec![p(5.0, 5.0), p(3.0, 1.0), p(1.0, 3.0)]);
    assert_eq!(
        try_flat(&at_the_corner),
        Err(ExtrudeError::RingsTouch {
            first: 0,
            second: 1
        })
    );
    let pinched = Polygon {
        outer: vec![
            p(0.0, 0.0),
            p(2.0, 0.0),
            p(1.0, 1.0),
            p(2.0, 2.0),
            p(0.0, 2.0),
            p(1.0, 1.0),
        ],
        holes: vec![],
    };
    assert_eq!(
        try_flat(&pinched),
        Err(ExtrudeError::RingsTouch {
            first: 0,
            second: 0
        })
    );
    let mut stray = square();
    stray
        .holes
        .push(reversed(rect_ring(p(20.0, 20.0), p(22.0, 22.0))));
    assert!(
        matches!(try_flat(&stray), Err(ExtrudeError::Coverage { .. })),
        "{:?}",
        try_flat(&stray)
    );
}

#[test]
fn bad_heights_storeys_and_pitches_are_errors() {
    let bad = |s: BuildingShape| extrude(&square(), DVec2::ZERO, &s).unwrap_err();
    let base = BuildingShape::new(0.0, 5.0);
    assert_eq!(
        bad(BuildingShape::new(5.0, 5.0)),
        ExtrudeError::BadHeights {
            base: 5.0,
            top: 5.0
        }
    );
    assert!(matches!(
        bad(BuildingShape::new(0.0, f64::NAN)),
        ExtrudeError::BadHeights { .. }
    ));
    assert_eq!(
        bad(BuildingShape {
            storey_height: 0.0,
            ..base
        }),
        ExtrudeError::BadStoreyHeight(0.0)
    );
    for pitch in [0.0, -10.0, 90.0, f64::NAN] {
        let e = bad(BuildingShape {
            roof: Roof::Hip { pitch },
            ..base
        });
        assert!(matches!(e, ExtrudeError::BadPitch(_)), "{pitch}: {e}");
    }
}

#[test]
fn random_garbage_is_an_error_or_a_valid_mesh_never_a_panic() {
    let mut state = 7;
    let roofs = [
        Roof::Flat,
        Roof::Gable { pitch: 30.0 },
        Roof::Hip { pitch: 50.0 },
    ];
    for case in 0..20000 {
        let ring = |state: &mut u64, n: usize, scale: f64| -> Vec<DVec2> {
            (0..n)
                .map(|_| DVec2::new(lcg(state), lcg(state)) * scale)
                .collect()
        };
        let n = 3 + (lcg(&mut state) * 12.0) as usize;
        // Some rings on a coarse grid, so repeated and collinear points turn up.
        let grid = if case % 3 == 0 { 1.0 } else { 0.0 };
        let mut outer = ring(&mut state, n, 20.0);
        if grid > 0.0 {
            outer.iter_mut().for_each(|p| *p = p.round());
        }
        let holes = (0..(case % 3))
            .map(|_| ring(&mut state, 3 + case % 4, 10.0))
            .collect();
        let polygon = Polygon { outer, holes };
        let shape = BuildingShape {
            roof: roofs[case % 3],
            floor: true,
            ..BuildingShape::new(0.0, 6.0)
        };
        if let Ok(b) = extrude(&polygon, DVec2::splat(10.0), &shape) {
            assert_eq!(b.mesh.validate(), Ok(()), "case {case}");
            assert_closed_manifold(&b.mesh);
            assert!(
                b.summary.cap_area > 0.0 && b.summary.volume > 0.0,
                "case {case}"
            );
        }
    }
}
