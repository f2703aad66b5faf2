//! Self-made footprints, counter-clockwise outer rings and clockwise holes.

use std::f64::consts::TAU;

use glam::DVec2;

use crate::gis::core::Polygon;

/// A counter-clockwise axis-aligned rectangle ring from `lo` to `hi`.
pub fn rect_ring(lo: DVec2, hi: DVec2) -> Vec<DVec2> {
    vec![lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)]
}

/// The same ring running the other way (a hole).
pub fn reversed(mut ring: Vec<DVec2>) -> Vec<DVec2> {
    ring.reverse();
    ring
}

/// A `length` × `width` rectangle, its long side `length` turned `angle` radians from east,
/// centred on `center`.
pub fn rectangle(length: f64, width: f64, angle: f64, center: DVec2) -> Polygon {
    let ring = rect_ring(
        DVec2::new(-length, -width) / 2.0,
        DVec2::new(length, width) / 2.0,
    );
    let turn = DVec2::from_angle(angle);
    Polygon {
        outer: ring.into_iter().map(|p| center + turn.rotate(p)).collect(),
        holes: vec![],
    }
}

/// A concave L: a 20 m square without its north-east 10 m quarter.
pub fn l_shape() -> Polygon {
    let p = |x: f64, y: f64| DVec2::new(x, y);
    Polygon {
        outer: vec![
            p(0.0, 0.0),
            p(20.0, 0.0),
            p(20.0, 10.0),
            p(10.0, 10.0),
            p(10.0, 20.0),
            p(0.0, 20.0),
        ],
        holes: vec![],
    }
}

/// A 30 m square with a 10 m square courtyard in the middle.
pub fn square_with_hole() -> Polygon {
    Polygon {
        outer: rect_ring(DVec2::ZERO, DVec2::splat(30.0)),
        holes: vec![reversed(rect_ring(DVec2::splat(10.0), DVec2::splat(20.0)))],
    }
}

/// A regular `n`-gon of radius `r` round `center` (a round tower).
pub fn circle(n: usize, r: f64, center: DVec2) -> Polygon {
    let outer = (0..n)
        .map(|i| center + DVec2::from_angle(TAU * i as f64 / n as f64) * r)
        .collect();
    Polygon {
        outer,
        holes: vec![],
    }
}

/// A 40 × 20 m block with two courtyards, one square and one a triangle.
pub fn two_holes() -> Polygon {
    let p = |x: f64, y: f64| DVec2::new(x, y);
    Polygon {
        outer: rect_ring(DVec2::ZERO, p(40.0, 20.0)),
        holes: vec![
            reversed(rect_ring(p(5.0, 5.0), p(15.0, 15.0))),
            vec![p(25.0, 5.0), p(30.0, 15.0), p(35.0, 5.0)],
        ],
    }
}

/// A `length` × `width` rectangle (long side east, south-west corner at the origin) without
/// a `notch.x` × `notch.y` piece at its north-east corner.
pub fn notched(length: f64, width: f64, notch: DVec2) -> Polygon {
    let p = |x: f64, y: f64| DVec2::new(x, y);
    let (a, b) = (length - notch.x, width - notch.y);
    Polygon {
        outer: vec![
            p(0.0, 0.0),
            p(length, 0.0),
            p(length, b),
            p(a, b),
            p(a, width),
            p(0.0, width),
        ],
        holes: vec![],
    }
}

/// `polygon` moved by `offset`.
pub fn moved(mut polygon: Polygon, offset: DVec2) -> Polygon {
    for p in polygon
        .outer
        .iter_mut()
        .chain(polygon.holes.iter_mut().flatten())
    {
        *p += offset;
    }
    polygon
}

/// The footprints every flat-roof test runs over.
pub fn all_flat() -> Vec<(&'static str, Polygon)> {
    vec![
        (
            "rectangle",
            rectangle(24.0, 10.0, 0.4, DVec2::new(3.0, -2.0)),
        ),
        ("L shape", l_shape()),
        ("square with a hole", square_with_hole()),
        ("100-gon", circle(100, 12.0, DVec2::new(-5.0, 7.0))),
        ("two holes", two_holes()),
        ("notched", notched(30.0, 12.0, DVec2::new(4.0, 3.0))),
    ]
}

/// A small deterministic generator of numbers in [0, 1).
pub fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}
