//! Gable and hip roofs: closed-form volumes, ridges, closedness and the fallback to flat.

use glam::{DVec2, Vec3};

use super::checks::*;
use super::shapes::*;
use crate::gis::core::Polygon;
use crate::gis::core::extrude::*;

/// The rectangles the sloped-roof tests run over: (length, width, angle) with length ≥ width.
const RECTANGLES: [(f64, f64, f64); 4] = [
    (20.0, 8.0, 0.0),
    (15.0, 9.0, 0.52),
    (12.0, 5.0, 1.35),
    (10.0, 10.0, 0.3),
];

fn shape(roof: Roof) -> BuildingShape {
    BuildingShape {
        roof,
        floor: true,
        ..BuildingShape::new(1.0, 7.0)
    }
}

fn build(polygon: &Polygon, s: &BuildingShape) -> Building {
    extrude(polygon, centroid(polygon).unwrap(), s).unwrap()
}

/// The ridge height a pitch gives over a footprint `width` wide.
fn ridge(pitch: f64, width: f64) -> f64 {
    pitch.to_radians().tan() * width / 2.0
}

/// The mesh vertices at the greatest height, and that height.
fn highest(m: &MeshData) -> (Vec<Vec3>, f32) {
    let top = m.positions.iter().map(|p| p.y).fold(f32::MIN, f32::max);
    (
        m.positions
            .iter()
            .filter(|p| (p.y - top).abs() < 1e-4)
            .copied()
            .collect(),
        top,
    )
}

#[test]
fn gable_volume_on_rectangles_is_the_prism_plus_half_the_ridge() {
    for (l, w, angle) in RECTANGLES {
        let polygon = rectangle(l, w, angle, DVec2::new(7.0, -3.0));
        let s = shape(Roof::Gable { pitch: 35.0 });
        let b = build(&polygon, &s);
        assert_eq!(b.summary.roof, RoofKind::Gable);
        let expected = l * w * (s.top - s.base) + l * w * ridge(35.0, w) / 2.0;
        assert!(close(signed_volume(&b.mesh), expected, 1e-6), "{l}×{w}");
        assert!(
            close(b.summary.volume, expected, 1e-9),
            "{l}×{w}: f64 volume"
        );
    }
}

#[test]
fn hip_volume_on_rectangles_is_the_prism_plus_the_hip_roof() {
    for (l, w, angle) in RECTANGLES {
        let polygon = rectangle(l, w, angle, DVec2::new(-2.0, 11.0));
        let s = shape(Roof::Hip { pitch: 28.0 });
        let b = build(&polygon, &s);
        assert_eq!(b.summary.roof, RoofKind::Hip);
        // Two half-prisms' worth between the hips plus a pyramid: r·w·(3l − w)/6; a square's
        // pyramid is w²·r/3.
        let r = ridge(28.0, w);
        let expected = l * w * (s.top - s.base) + r * w * (3.0 * l - w) / 6.0;
        assert!(close(signed_volume(&b.mesh), expected, 1e-6), "{l}×{w}");
        assert!(
            close(b.summary.volume, expected, 1e-9),
            "{l}×{w}: f64 volume"
        );
    }
}

#[test]
fn sloped_roofs_with_floors_are_closed_outward_2_manifolds() {
    let mut footprints: Vec<Polygon> = RECTANGLES
        .iter()
        .map(|&(l, w, a)| rectangle(l, w, a, DVec2::new(1.0, 2.0)))
        .collect();
    footprints.push(notched(30.0, 12.0, DVec2::new(4.0, 3.0)));
    footprints.push(notched(12.0, 11.0, DVec2::new(1.0, 2.0)));
    for polygon in &footprints {
        for roof in [Roof::Gable { pitch: 40.0 }, Roof::Hip { pitch: 40.0 }] {
            let b = build(polygon, &shape(roof));
            assert!(b.summary.fallback.is_none(), "{roof:?} on {polygon:?}");
            assert_closed_building(&b.mesh);
            assert!(close(b.summary.cap_area, shoelace(polygon), 1e-9));
        }
    }
}

#[test]
fn the_gable_ridge_runs_the_full_length_of_the_long_axis() {
    for (l, w, angle) in RECTANGLES.into_iter().filter(|r| r.0 > r.1) {
        let polygon = rectangle(l, w, angle, DVec2::ZERO);
        let s = shape(Roof::Gable { pitch: 30.0 });
        let b = build(&polygon, &s);
        let (ridge_points, height) = highest(&b.mesh);
        assert!(((height as f64) - (s.top + ridge(30.0, w))).abs() < 1e-4);
        assert!(close(b.summary.ridge_height, ridge(30.0, w), 1e-12));
        // In y-up axes the long axis (east turned by `angle`) is (cos, 0, −sin).
        let (long, across) = (
            Vec3::new(angle.cos() as f32, 0.0, -angle.sin() as f32),
            Vec3::Y,
        );
        let side = long.cross(across);
        let along: Vec<f32> = ridge_points.iter().map(|p| p.dot(long)).collect();
        assert!(
            ridge_points.iter().all(|p| p.dot(side).abs() < 1e-4),
            "on the centre line"
        );
        let span = along.iter().fold(f32::MIN, |a, &b| a.max(b))
            - along.iter().fold(f32::MAX, |a, &b| a.min(b));
        assert!(
            (span as f64 - l).abs() < 1e-4,
            "ridge span {span} for length {l}"
        );
    }
}

#[test]
fn the_hip_ridge_is_shorter_than_the_building_by_its_width() {
    for (l, w, angle) in RECTANGLES {
        let polygon = rectangle(l, w, angle, DVec2::ZERO);
        let b = build(&polygon, &shape(Roof::Hip { pitch: 45.0 }));
        let (ridge_points, _) = highest(&b.mesh);
        let long = Vec3::new(angle.cos() as f32, 0.0, -angle.sin() as f32);
        let along: Vec<f32> = ridge_points.iter().map(|p| p.dot(long)).collect();
        let span = along.iter().fold(f32::MIN, |a, &b| a.max(b))
            - along.iter().fold(f32::MAX, |a, &b| a.min(b));
        assert!(
            (span as f64 - (l - w)).abs() < 1e-4,
            "ridge span {span} for {l}×{w}"
        );
    }
}

#[test]
fn gable_walls_rise_above_the_eaves_only_on_the_short_sides() {
    let (l, w) = (18.0, 7.0);
    let s = shape(Roof::Gable { pitch: 45.0 });
    let m = build(&rectangle(l, w, 0.0, DVec2::ZERO), &s).mesh;
    for t in 0..m.triangle_count() {
        if m.triangle_materials[t] != Part::Wall as u32 {
            continue;
        }
        for k in 0..3 {
            let p = m.positions[m.indices[3 * t + k] as usize];
            if p.y as f64 > s.top + 1e-4 {
                assert!(
                    (p.x.abs() as f64 - l / 2.0).abs() < 1e-4,
                    "gable vertex {p}"
                );
            }
        }
    }
}

#[test]
fn a_notched_gable_follows_its_walls_and_loses_the_notch_volume() {
    let (l, w, notch) = (30.0, 12.0, DVec2::new(4.0, 3.0));
    let s = shape(Roof::Gable { pitch: 30.0 });
    let b = build(&notched(l, w, notch), &s);
    assert_eq!(b.summary.roof, RoofKind::Gable);
    assert_closed_building(&b.mesh);
    // Over the notch (in the north half) the roof rises tan(pitch) per metre from y = w:
    // it held a·b·(top − base) + tan·a·b²/2 of the full rectangle's volume.
    let tan = 30f64.to_radians().tan();
    let (a, d) = (notch.x, notch.y);
    let full = l * w * (s.top - s.base) + l * w * ridge(30.0, w) / 2.0;
    let expected = full - (a * d * (s.top - s.base) + tan * a * d * d / 2.0);
    assert!(close(signed_volume(&b.mesh), expected, 1e-6));
}

#[test]
fn holed_or_unrectangular_footprints_fall_back_to_flat() {
    for roof in [Roof::Gable { pitch: 30.0 }, Roof::Hip { pitch: 30.0 }] {
        let holed = build(&square_with_hole(), &shape(roof)).summary;
        assert_eq!(
            (holed.roof, holed.fallback),
            (RoofKind::Flat, Some(RoofFallback::Holes))
        );
        let l = build(&l_shape(), &shape(roof));
        assert_eq!(l.summary.roof, RoofKind::Flat);
        let Some(RoofFallback::NotRectangular { rectangularity }) = l.summary.fallback else {
            panic!("{:?}", l.summary.fallback)
        };
        // The L fills 3/4 of its bounding square; no rectangle can do better than that by much.
        assert!((0.75 - 1e-12..MIN_RECTANGULARITY).contains(&rectangularity));
        let s = shape(roof);
        assert!(close(
            signed_volume(&l.mesh),
            shoelace(&l_shape()) * (s.top - s.base),
            1e-6
        ));
        assert_eq!(l.summary.ridge_height, 0.0);
        assert_closed_building(&l.mesh);
    }
    let round = build(
        &circle(100, 5.0, DVec2::ZERO),
        &shape(Roof::Hip { pitch: 30.0 }),
    );
    assert_eq!(
        round.summary.roof,
        RoofKind::Flat,
        "π/4 of its square is under 0.9"
    );
}

#[test]
fn a_square_hip_roof_is_a_pyramid_with_one_apex() {
    let b = build(
        &rectangle(9.0, 9.0, 0.2, DVec2::ZERO),
        &shape(Roof::Hip { pitch: 45.0 }),
    );
    let (apex, height) = highest(&b.mesh);
    assert!(
        apex.iter().all(|p| (p.x.abs() + p.z.abs()) < 1e-4),
        "one apex over the middle"
    );
    assert!(
        (height as f64 - (7.0 + 4.5)).abs() < 1e-4,
        "tan 45° · 9 / 2 above the eaves"
    );
}

/// A rectangle turned and moved at random, with extra points pushed a little off its sides.
fn jittered_rectangle(state: &mut u64) -> Polygon {
    let (l, w) = (4.0 + 40.0 * lcg(state), 3.0 + 12.0 * lcg(state));
    let mut polygon = rectangle(
        l,
        w,
        6.3 * lcg(state),
        DVec2::new(lcg(state), lcg(state)) * 50.0,
    );
    let corners = polygon.outer.clone();
    polygon.outer.clear();
    for (i, &a) in corners.iter().enumerate() {
        let b = corners[(i + 1) % 4];
        polygon.outer.push(a);
        // Sorted along the side, so the ring stays simple.
        let mut along: Vec<f64> = (0..(lcg(state) * 3.0) as usize)
            .map(|_| 0.1 + 0.8 * lcg(state))
            .collect();
        along.sort_by(f64::total_cmp);
        for t in along {
            let inward = (b - a).perp().normalize() * 0.3 * lcg(state);
            polygon.outer.push(a.lerp(b, t) + inward);
        }
    }
    polygon
}

#[test]
fn jittered_rectangles_get_closed_sloped_roofs() {
    let mut state = 11;
    let mut sloped = 0;
    for case in 0..300 {
        let polygon = jittered_rectangle(&mut state);
        let roof = if case % 2 == 0 {
            Roof::Gable { pitch: 35.0 }
        } else {
            Roof::Hip { pitch: 35.0 }
        };
        let b = build(&polygon, &shape(roof));
        if b.summary.fallback.is_none() {
            sloped += 1;
            assert_closed_building(&b.mesh);
            assert!(
                close(b.summary.cap_area, shoelace(&polygon), 1e-9),
                "case {case}"
            );
            assert!(
                close(signed_volume(&b.mesh), b.summary.volume, 1e-6),
                "case {case}"
            );
        }
    }
    assert!(sloped > 250, "only {sloped} of 300 got a sloped roof");
}

#[test]
fn slivers_under_a_crease_stay_closed_in_f32() {
    // A nearly straight east wall: its middle corner 0.1 µm out from the line, so earcut
    // clips it as a sliver ear, which the ridge (and the hips) cut twice a hair apart.
    let p = |x: f64, y: f64| DVec2::new(x, y);
    let polygon = Polygon {
        outer: vec![
            p(10.0, -4.0),
            p(10.0 + 1e-7, 0.3),
            p(10.0, 4.0),
            p(-10.0, 4.0),
            p(-10.0, -4.0),
        ],
        holes: vec![],
    };
    for roof in [Roof::Gable { pitch: 30.0 }, Roof::Hip { pitch: 30.0 }] {
        let b = build(&polygon, &shape(roof));
        assert!(b.summary.fallback.is_none());
        assert_closed_building(&b.mesh);
        assert!(close(b.summary.cap_area, shoelace(&polygon), 1e-9));
    }
}
