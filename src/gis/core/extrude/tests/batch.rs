//! Batches: one mesh, a triangle range per building.

use glam::DVec2;

use super::checks::*;
use super::shapes::*;
use crate::gis::core::Polygon;
use crate::gis::core::extrude::*;

#[test]
fn batch_ranges_map_every_triangle_back_to_its_building() {
    let anchor = DVec2::new(20.0, 10.0);
    let flat = BuildingShape::new(0.0, 9.0);
    let gable = BuildingShape {
        roof: Roof::Gable { pitch: 30.0 },
        floor: true,
        ..flat
    };
    let footprints = [
        (rectangle(12.0, 6.0, 0.2, DVec2::new(0.0, 0.0)), gable),
        (Polygon::default(), flat),
        (l_shape(), gable),
        (square_with_hole(), flat),
    ];
    let batch = Batch::extrude_all(anchor, footprints.iter().map(|(p, s)| (p, s)));
    assert_eq!(batch.entries.len(), footprints.len());
    assert_eq!(
        (batch.built(), batch.failed(), batch.fallbacks()),
        (3, 1, 1)
    );
    assert_eq!(
        (
            batch.roof_count(RoofKind::Gable),
            batch.roof_count(RoofKind::Flat)
        ),
        (1, 2)
    );
    let mut alone = MeshData::default();
    for ((polygon, shape), entry) in footprints.iter().zip(&batch.entries) {
        let own = extrude(polygon, anchor, shape)
            .map(|b| b.mesh)
            .unwrap_or_default();
        assert_eq!(entry.triangles.len(), own.triangle_count());
        assert_eq!(entry.result.is_ok(), own.triangle_count() > 0);
        alone.append(&own);
    }
    assert_eq!(batch.mesh, alone, "the batch is its buildings appended");
    for (i, entry) in batch.entries.iter().enumerate() {
        for t in entry.triangles.clone() {
            assert_eq!(batch.building_of_triangle(t), Some(i));
        }
    }
    assert_eq!(
        batch.building_of_triangle(batch.mesh.triangle_count() as u32),
        None
    );
    assert_eq!(batch.mesh.validate(), Ok(()));
}

#[test]
fn a_batch_volume_is_the_sum_of_its_buildings() {
    let shape = BuildingShape {
        floor: true,
        ..BuildingShape::new(2.0, 14.0)
    };
    // Side by side, apart: a tower, a block with courtyards, a notched house.
    let polygons = [
        circle(100, 6.0, DVec2::new(-10.0, 10.0)),
        two_holes(),
        moved(
            notched(30.0, 12.0, DVec2::new(4.0, 3.0)),
            DVec2::new(0.0, 25.0),
        ),
    ];
    let batch = Batch::extrude_all(DVec2::new(15.0, 5.0), polygons.iter().map(|p| (p, &shape)));
    let expected: f64 = polygons.iter().map(|p| shoelace(p) * 12.0).sum();
    assert!(close(signed_volume(&batch.mesh), expected, 1e-6));
    assert_closed_manifold(&batch.mesh);
}
