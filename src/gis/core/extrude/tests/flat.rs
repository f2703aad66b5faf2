//! Flat roofs: closedness, volume, cap area, UVs, winding and frames.

use glam::{DVec2, Vec3};

use super::checks::*;
use super::shapes::*;
use crate::gis::core::Polygon;
use crate::gis::core::extrude::*;

fn shape(base: f64, top: f64, floor: bool) -> BuildingShape {
    BuildingShape {
        floor,
        storey_height: 3.2,
        ..BuildingShape::new(base, top)
    }
}

fn build(polygon: &Polygon, s: &BuildingShape) -> Building {
    let anchor = centroid(polygon).expect("test footprints have area");
    extrude(polygon, anchor, s).expect("test footprints extrude")
}

#[test]
fn flat_buildings_with_floors_are_closed_outward_2_manifolds() {
    for (name, polygon) in all_flat() {
        let b = build(&polygon, &shape(2.0, 17.0, true));
        assert_eq!(b.summary.roof, RoofKind::Flat, "{name}");
        assert_closed_building(&b.mesh);
    }
}

#[test]
fn flat_volume_is_cap_area_times_height() {
    for (name, polygon) in all_flat() {
        let (base, top) = (-1.5, 21.0);
        let b = build(&polygon, &shape(base, top, true));
        let expected = shoelace(&polygon) * (top - base);
        let measured = signed_volume(&b.mesh);
        assert!(
            close(measured, expected, 1e-6),
            "{name}: {measured} vs {expected}"
        );
        assert!(
            close(b.summary.volume, expected, 1e-9),
            "{name}: f64 volume"
        );
        let open = build(&polygon, &shape(base, top, false));
        assert!(
            close(open.summary.volume, expected, 1e-9),
            "{name}: without a floor"
        );
    }
}

#[test]
fn cap_area_equals_the_shoelace_area_with_holes() {
    for (name, polygon) in all_flat() {
        let b = build(&polygon, &shape(0.0, 5.0, false));
        let expected = shoelace(&polygon);
        assert!(
            close(b.summary.cap_area, expected, 1e-9),
            "{name}: cap area"
        );
        assert!(
            close(b.summary.footprint_area, expected, 1e-9),
            "{name}: footprint area"
        );
    }
}

#[test]
fn wall_uvs_repeat_once_per_storey() {
    for (name, polygon) in all_flat() {
        let s = shape(1.0, 13.5, false);
        let m = build(&polygon, &s).mesh;
        let eaves = -(s.top - s.base) / s.storey_height;
        let walls = wall_vertices(&m);
        for &i in &walls {
            let (height, v) = (m.positions[i].y as f64, m.uvs[i].y as f64);
            let expected = if (height - s.top).abs() < 1e-4 {
                eaves
            } else {
                0.0
            };
            assert!(
                (v - expected).abs() < 1e-5,
                "{name}: v {v} at height {height}"
            );
        }
        // Each ring's u ends at its length over the storey height.
        let u_max = walls.iter().map(|&i| m.uvs[i].x as f64).fold(0.0, f64::max);
        let longest = perimeters(&polygon).into_iter().fold(0.0, f64::max);
        assert!(
            close(u_max, longest / s.storey_height, 1e-5),
            "{name}: u {u_max}"
        );
    }
}

/// The vertices of wall triangles.
fn wall_vertices(m: &MeshData) -> Vec<usize> {
    let mut out: Vec<usize> = (0..m.triangle_count())
        .filter(|&t| m.triangle_materials[t] == Part::Wall as u32)
        .flat_map(|t| (0..3).map(move |k| m.indices[3 * t + k] as usize))
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

#[test]
fn roofs_face_up_floors_down_and_hole_walls_into_the_hole() {
    let polygon = square_with_hole();
    let m = build(&polygon, &shape(0.0, 6.0, true)).mesh;
    for t in 0..m.triangle_count() {
        let i = m.indices[3 * t] as usize;
        let (p, n) = (m.positions[i], m.normals[i]);
        match m.triangle_materials[t] {
            x if x == Part::Roof as u32 => assert_eq!(n, Vec3::Y),
            x if x == Part::Floor as u32 => assert_eq!(n, Vec3::NEG_Y),
            _ => {
                let horizontal = Vec3::new(p.x, 0.0, p.z);
                let in_courtyard = horizontal.abs().max_element() < 5.0 + 1e-4;
                // The anchor is the courtyard's centre: outer walls face away from it, the
                // courtyard's walls towards it.
                let away = n.dot(horizontal) > 0.0;
                assert_eq!(away, !in_courtyard, "wall at {p} faces {n}");
            }
        }
    }
}

#[test]
fn axes_are_east_up_and_minus_north() {
    let polygon = rectangle(4.0, 2.0, 0.0, DVec2::new(100.0, 50.0));
    let m = extrude(&polygon, DVec2::ZERO, &shape(0.0, 3.0, false))
        .unwrap()
        .mesh;
    let (lo, hi) = m.bounds().unwrap();
    assert_eq!(
        (lo, hi),
        (Vec3::new(98.0, 0.0, -51.0), Vec3::new(102.0, 3.0, -49.0))
    );
}

#[test]
fn clockwise_outer_rings_are_rewound() {
    for (name, polygon) in all_flat() {
        let mut flipped = polygon.clone();
        flipped.outer.reverse();
        for hole in &mut flipped.holes {
            hole.reverse();
        }
        let b = build(&flipped, &shape(0.0, 8.0, true));
        assert_closed_building(&b.mesh);
        assert!(
            close(signed_volume(&b.mesh), shoelace(&polygon) * 8.0, 1e-6),
            "{name}"
        );
    }
}

#[test]
fn footprints_far_from_the_origin_stay_exact_around_their_anchor() {
    let far = DVec2::new(583_960.25, 4_507_523.5);
    for polygon in [rectangle(30.0, 12.0, 0.3, far), circle(100, 9.0, far)] {
        let b = build(&polygon, &shape(0.0, 10.0, true));
        let (lo, hi) = b.mesh.bounds().unwrap();
        assert!(
            (lo + hi).x.abs() < 1e-4 && (lo + hi).z.abs() < 1e-4,
            "centred: {lo} {hi}"
        );
        assert!(close(b.summary.cap_area, shoelace(&polygon), 1e-9));
        assert!(close(
            signed_volume(&b.mesh),
            shoelace(&polygon) * 10.0,
            1e-6
        ));
        assert_closed_building(&b.mesh);
    }
}

#[test]
fn repeated_and_collinear_points_are_cleaned_away() {
    let p = |x: f64, y: f64| DVec2::new(x, y);
    let messy = Polygon {
        // A 10 m square with a repeated corner, a point half way along the south side, a spike
        // and the closing point repeated.
        outer: vec![
            p(0.0, 0.0),
            p(0.0, 0.0),
            p(5.0, 0.0),
            p(10.0, 0.0),
            p(10.0, 10.0),
            p(10.0, 14.0),
            p(10.0, 10.0),
            p(0.0, 10.0),
            p(0.0, 0.0),
        ],
        holes: vec![],
    };
    let b = build(&messy, &shape(0.0, 4.0, true));
    assert_closed_building(&b.mesh);
    let walls = (0..b.mesh.triangle_count())
        .filter(|&t| b.mesh.triangle_materials[t] == Part::Wall as u32)
        .count();
    assert_eq!(walls, 8, "four walls of two triangles");
    assert!(close(b.summary.cap_area, 100.0, 1e-12));
}

#[test]
fn centroid_of_a_circle_and_a_courtyard_is_their_middle() {
    let c = DVec2::new(-40.0, 12.5);
    assert!((centroid(&circle(100, 7.0, c)).unwrap() - c).length() < 1e-9);
    let courtyard = centroid(&square_with_hole()).unwrap();
    assert!((courtyard - DVec2::splat(15.0)).length() < 1e-9);
}
