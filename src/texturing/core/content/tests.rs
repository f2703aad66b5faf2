use glam::Vec2;

use super::*;
use crate::mesh::core::MeshData;

fn assert_outward(m: &MeshData) {
    assert!(m.is_surface());
    for t in m.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
        let face = (b - a).cross(c - a);
        // At sharp creases smooth normals lean away from the face; a reversed winding
        // would disagree with all three.
        let agrees = t.iter().any(|&v| face.dot(m.normals[v as usize]) > 0.0);
        assert!(face.length() < 1e-12 || agrees, "{a} {b} {c}");
    }
}

#[test]
fn trees_flowers_vases_pillars_and_grass_are_well_formed() {
    for kind in [TreeKind::Broadleaf, TreeKind::Conifer] {
        let t = tree(&TreeParams {
            kind,
            height: 6.0,
            ..Default::default()
        })
        .unwrap();
        assert_outward(&t.trunk);
        assert_outward(&t.canopy);
        let low = t
            .trunk
            .positions
            .iter()
            .map(|p| p.y)
            .fold(f32::MAX, f32::min);
        let top = t.canopy.positions.iter().map(|p| p.y).fold(0.0, f32::max);
        assert!(
            low.abs() < 1e-4 && (top - 6.0).abs() < 0.6,
            "{kind:?}: {low} {top}"
        );
    }
    let f = flower(&FlowerParams {
        petals: 5,
        ..Default::default()
    })
    .unwrap();
    assert_outward(&f);
    let petal_colour = FlowerParams::default().petal_color;
    let petal_vertices = f.colors.iter().filter(|c| **c == petal_colour).count();
    let centre_vertices = f.colors.iter().filter(|c| c.x > 0.9 && c.y > 0.7).count();
    assert_eq!(petal_vertices, 5 * centre_vertices);
    for m in [vase(0.6).unwrap(), pillar(3.0, 0.3).unwrap()] {
        assert_outward(&m);
    }
    let g = grass_tuft(5, 0.3, 9).unwrap();
    assert!(g.is_surface() && g.colors.len() == g.vertex_count());
    assert!(g.positions.iter().all(|p| p.y >= 0.0 && p.y <= 0.3 + 1e-5));
    assert!(
        tree(&TreeParams {
            height: -1.0,
            ..Default::default()
        })
        .is_err()
    );
    assert!(
        flower(&FlowerParams {
            petals: 40,
            ..Default::default()
        })
        .is_err()
    );
    assert!(grass_tuft(0, 0.3, 1).is_err() && vase(f32::NAN).is_err());
}

#[test]
fn meadow_is_deterministic_and_keeps_things_out_of_the_water() {
    let m = meadow(3).unwrap();
    assert_eq!(m, meadow(3).unwrap());
    let p = m.terrain.params.pond.unwrap();
    assert_eq!(m.tree_placements.len(), 7);
    for pl in m
        .tree_placements
        .iter()
        .chain(&m.flower_placements)
        .chain(&m.stone_placements)
    {
        let at = pl.transform.translation;
        assert!(Vec2::new(at.x, at.z).distance(p.centre) > p.radius);
        assert!((at.y - m.terrain.height_at(at.x, at.z)).abs() < 0.05);
    }
    assert!(m.grass.len() >= 9);
    assert!(m.grass.iter().all(|p| p.mesh.is_surface()));
    let vertices: usize = m.grass.iter().map(|p| p.mesh.vertex_count()).sum();
    assert!(vertices > 1000);
}
