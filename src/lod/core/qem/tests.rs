//! Behaviour tests of [`super::simplify`] on small self-made meshes: the tetrahedron, a box,
//! a plane, spheres, seams, skinning, soups and broken input.
use super::*;
use glam::{Vec2, Vec3, Vec4};

/// An `n × n` vertex grid over [0, n-1]², lifted by `h(x, y)`.
fn grid(n: u32, h: impl Fn(f32, f32) -> f32) -> MeshData {
    let positions = (0..n * n)
        .map(|i| {
            let (x, y) = ((i % n) as f32, (i / n) as f32);
            Vec3::new(x, y, h(x, y))
        })
        .collect();
    let mut indices = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let a = j * n + i;
            indices.extend([a, a + 1, a + n + 1, a, a + n + 1, a + n]);
        }
    }
    MeshData {
        positions,
        indices,
        ..Default::default()
    }
}

/// A closed cube with `n × n` quads per face, centred at the origin, outward winding.
fn cube(n: u32) -> MeshData {
    let mut mesh = MeshData::default();
    let axes = [Vec3::X, Vec3::Y, Vec3::Z];
    for (a, &normal) in axes.iter().enumerate() {
        for sign in [1.0f32, -1.0] {
            let (u, v) = (axes[(a + 1) % 3], axes[(a + 2) % 3]);
            let (u, v) = if sign > 0.0 { (u, v) } else { (v, u) };
            let base = mesh.positions.len() as u32;
            for j in 0..=n {
                for i in 0..=n {
                    let (s, t) = (i as f32 / n as f32 - 0.5, j as f32 / n as f32 - 0.5);
                    mesh.positions.push(normal * sign * 0.5 + u * s + v * t);
                }
            }
            for j in 0..n {
                for i in 0..n {
                    let q = base + j * (n + 1) + i;
                    let (b, c, d) = (q + 1, q + n + 2, q + n + 1);
                    mesh.indices.extend([q, b, c, q, c, d]);
                }
            }
        }
    }
    mesh
}

/// A UV sphere of radius 1 (closed, genus 0), `rings × segments` quads closed by poles.
pub(crate) fn sphere(rings: u32, segments: u32) -> MeshData {
    let mut positions = vec![Vec3::Y, Vec3::NEG_Y];
    for r in 1..rings {
        let phi = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..segments {
            let th = std::f32::consts::TAU * s as f32 / segments as f32;
            positions.push(Vec3::new(
                phi.sin() * th.cos(),
                phi.cos(),
                phi.sin() * th.sin(),
            ));
        }
    }
    let ring = |r: u32, s: u32| 2 + (r - 1) * segments + s % segments;
    let mut indices = Vec::new();
    for s in 0..segments {
        indices.extend([0, ring(1, s + 1), ring(1, s)]);
        indices.extend([1, ring(rings - 1, s), ring(rings - 1, s + 1)]);
    }
    for r in 1..rings - 1 {
        for s in 0..segments {
            let (a, b, c, d) = (
                ring(r, s),
                ring(r, s + 1),
                ring(r + 1, s),
                ring(r + 1, s + 1),
            );
            indices.extend([a, b, d, a, d, c]);
        }
    }
    MeshData {
        positions,
        indices,
        ..Default::default()
    }
}

fn normals(mesh: &MeshData) -> Vec<(Vec3, Vec3)> {
    mesh.indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [0, 1, 2].map(|i| mesh.positions[t[i] as usize]);
            ((b - a).cross(c - a), (a + b + c) / 3.0)
        })
        .collect()
}

/// Indices in range, three distinct positions per triangle, no sliver below 1e-6.
fn assert_valid(mesh: &MeshData) {
    mesh.validate().expect("valid mesh");
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|i| mesh.positions[t[i] as usize]);
        assert!(
            a != b && b != c && a != c,
            "triangle repeats a position: {t:?}"
        );
        let span = a.distance_squared(b) + b.distance_squared(c) + c.distance_squared(a);
        let area2 = (b - a).cross(c - a).length();
        assert!(area2 > 1e-6 * span, "degenerate triangle {t:?}");
    }
}

fn both_placements() -> [SimplifyOptions; 2] {
    [Placement::Optimal, Placement::Endpoints].map(|placement| SimplifyOptions {
        placement,
        ..SimplifyOptions::default()
    })
}

#[test]
fn tetrahedron_cannot_go_below_four_faces() {
    let mesh = MeshData {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
        indices: vec![0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3],
        ..Default::default()
    };
    for o in both_placements() {
        let out = simplify(&mesh, &o).unwrap();
        assert_eq!(out.triangles, 4);
        assert_eq!(out.stop, StopReason::NoCollapse);
        assert_valid(&out.mesh);
    }
}

/// Each undirected edge of `mesh` (by index) with its triangle count.
fn edge_counts(mesh: &MeshData) -> std::collections::HashMap<(u32, u32), usize> {
    let mut edges = std::collections::HashMap::new();
    for t in mesh.indices.chunks_exact(3) {
        for i in 0..3 {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    edges
}

#[test]
fn a_bubble_on_non_manifold_edges_folds_into_one_face() {
    // Three triangles around a triangular hole k, a, b (facing +z), and a closed tetrahedron
    // whose bottom face fills the hole from below: every edge of the hole has three
    // triangles. Collapsing the apex doubles a face; one copy goes, the one facing +z stays.
    let (k, a, b, r) = (0, 1, 2, 3);
    let mesh = MeshData {
        positions: vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::new(0.3, 0.3, 0.1),
            Vec3::new(0.5, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 0.5, 0.0),
        ],
        indices: vec![
            a, k, 4, b, a, 5, k, b, 6, k, b, a, k, a, r, a, b, r, b, k, r,
        ],
        ..Default::default()
    };
    assert!(edge_counts(&mesh).values().filter(|&&n| n == 3).count() == 3);
    for o in both_placements() {
        let out = simplify(
            &mesh,
            &SimplifyOptions {
                target_triangles: 4,
                boundary: BoundaryMode::Lock,
                ..o
            },
        )
        .unwrap();
        assert_eq!(out.triangles, 4, "{:?}", out.stop);
        assert_valid(&out.mesh);
        assert!(edge_counts(&out.mesh).values().all(|&n| n <= 2));
        let p = &out.mesh.positions;
        for t in out.mesh.indices.chunks_exact(3) {
            let [x, y, z] = [0, 1, 2].map(|i| p[t[i] as usize]);
            assert!((y - x).cross(z - x).z > 0.0, "a face turned down: {t:?}");
            assert!(
                [x, y, z].iter().all(|q| q.z == 0.0),
                "the apex stayed: {t:?}"
            );
        }
    }
}

#[test]
fn a_box_does_not_vanish_and_keeps_outward_faces() {
    let mesh = cube(4);
    for o in both_placements() {
        let all_the_way = simplify(&mesh, &o).unwrap();
        assert!(all_the_way.triangles >= 4, "{}", all_the_way.triangles);
        assert_valid(&all_the_way.mesh);
        let out = simplify(
            &mesh,
            &SimplifyOptions {
                target_triangles: 12,
                ..o
            },
        )
        .unwrap();
        assert_eq!(out.triangles, 12, "a box is 12 triangles");
        assert!(
            out.relative_error < 1e-3,
            "{:?}: {}",
            o.placement,
            out.relative_error
        );
        assert_valid(&out.mesh);
        for (n, c) in normals(&out.mesh) {
            assert!(
                n.dot(c) > 0.0,
                "{:?}: face turned inward {n} at {c}",
                o.placement
            );
        }
    }
}

#[test]
fn a_flat_plane_does_not_vanish_or_flip() {
    let mesh = grid(12, |_, _| 0.0);
    for o in both_placements() {
        let out = simplify(&mesh, &o).unwrap();
        assert!(out.triangles >= 1);
        assert_valid(&out.mesh);
        assert!(
            normals(&out.mesh).iter().all(|(n, _)| n.z > 0.0),
            "flipped face"
        );
        assert!(out.mesh.positions.iter().all(|p| p.z.abs() < 1e-5));
    }
}

#[test]
fn sphere_simplifies_without_flips_and_stays_round() {
    let mesh = sphere(32, 64);
    for o in both_placements() {
        let target = mesh.triangle_count() / 10;
        let out = simplify(
            &mesh,
            &SimplifyOptions {
                target_triangles: target,
                ..o
            },
        )
        .unwrap();
        assert_eq!(out.triangles, target);
        assert_eq!(out.stop, StopReason::ReachedTarget);
        assert_valid(&out.mesh);
        for (n, c) in normals(&out.mesh) {
            assert!(n.dot(c) > 0.0, "face turned inward");
        }
        for p in &out.mesh.positions {
            assert!(
                (p.length() - 1.0).abs() < 0.05,
                "vertex left the sphere: {p}"
            );
        }
        assert!(out.relative_error > 0.0 && out.relative_error < 0.02);
    }
}

#[test]
fn locked_border_is_kept_exactly() {
    let mesh = grid(20, |x, y| (x * 0.5).sin() * (y * 0.3).cos());
    let border: Vec<[Vec3; 2]> = crate_border(&mesh);
    let options = SimplifyOptions {
        boundary: BoundaryMode::Lock,
        ..SimplifyOptions::to_triangles(100)
    };
    let out = simplify(&mesh, &options).unwrap();
    assert!(out.triangles < 300);
    assert_valid(&out.mesh);
    // Every border vertex stays, so every input border edge is still a border edge.
    assert_eq!(crate_border(&out.mesh), border);
}

/// Border edges as sorted position pairs.
fn crate_border(mesh: &MeshData) -> Vec<[Vec3; 2]> {
    let mut edges: Vec<([u32; 3], [u32; 3])> = Vec::new();
    for t in mesh.indices.chunks_exact(3) {
        for c in 0..3 {
            let [a, b] = [t[c], t[(c + 1) % 3]].map(|i| mesh.positions[i as usize]);
            let (ka, kb) = (
                a.to_array().map(f32::to_bits),
                b.to_array().map(f32::to_bits),
            );
            edges.push((ka.min(kb), ka.max(kb)));
        }
    }
    edges.sort_unstable();
    let mut out = Vec::new();
    for (i, e) in edges.iter().enumerate() {
        let dup = (i > 0 && edges[i - 1] == *e) || edges.get(i + 1) == Some(e);
        if !dup {
            let f = |k: [u32; 3]| Vec3::from_array(k.map(f32::from_bits));
            out.push([f(e.0), f(e.1)]);
        }
    }
    out
}

#[test]
fn border_planes_keep_the_outline_of_an_open_surface() {
    let mesh = grid(20, |x, y| 0.2 * (x * 0.5).sin() * (y * 0.3).cos());
    let out = simplify(&mesh, &SimplifyOptions::to_triangles(120)).unwrap();
    assert_eq!(out.triangles, 120);
    assert_valid(&out.mesh);
    // The square's corners survive: they are where two border planes meet.
    for corner in [Vec3::new(0.0, 0.0, 0.0), Vec3::new(19.0, 19.0, 0.0)] {
        let near = out
            .mesh
            .positions
            .iter()
            .any(|p| (p.truncate() - corner.truncate()).length() < 1e-3);
        assert!(near, "corner {corner} moved");
    }
}

#[test]
fn scaling_the_model_does_not_change_the_collapses() {
    // A bumpy, irregular surface (a sphere would be all ties).
    let mut mesh = sphere(16, 32);
    for (i, p) in mesh.positions.iter_mut().enumerate() {
        *p *= 1.0 + 0.05 * ((i as f32) * 1.7).sin();
    }
    let options = SimplifyOptions::to_triangles(100);
    let base = simplify(&mesh, &options).unwrap();
    let scaled = |s: f32| MeshData {
        positions: mesh.positions.iter().map(|p| *p * s).collect(),
        ..mesh.clone()
    };
    // Power-of-two factors scale every coordinate exactly: the same collapses follow.
    for s in [8.0f32, 0.25, 1024.0] {
        let out = simplify(&scaled(s), &options).unwrap();
        assert_eq!(out.mesh.indices, base.mesh.indices, "scale {s}");
        assert_eq!(out.source_vertex, base.source_vertex, "scale {s}");
        assert_eq!(out.relative_error, base.relative_error, "scale {s}");
        assert!((out.error - base.error * s).abs() <= 1e-5 * out.error);
    }
    // Other factors round the input itself; the result is the same up to those ties.
    for s in [10.0f32, 3.7] {
        let out = simplify(&scaled(s), &options).unwrap();
        assert_eq!(out.triangles, base.triangles);
        let rel = (out.relative_error - base.relative_error).abs() / base.relative_error;
        assert!(
            rel < 0.05,
            "scale {s}: relative error {} vs {}",
            out.relative_error,
            base.relative_error
        );
    }
}

#[test]
fn results_are_deterministic() {
    let mesh = sphere(12, 24);
    let a = simplify(&mesh, &SimplifyOptions::to_triangles(50)).unwrap();
    let b = simplify(&mesh, &SimplifyOptions::to_triangles(50)).unwrap();
    assert_eq!(a, b);
}

#[test]
fn error_target_stops_at_the_limit() {
    let mesh = sphere(24, 48);
    let out = simplify(&mesh, &SimplifyOptions::to_error(0.002)).unwrap();
    assert_eq!(out.stop, StopReason::ErrorLimit);
    assert!(out.relative_error <= 0.002, "{}", out.relative_error);
    assert!(out.triangles < mesh.triangle_count() && out.triangles > 8);
    let looser = simplify(&mesh, &SimplifyOptions::to_error(0.02)).unwrap();
    assert!(looser.triangles < out.triangles);
}

#[test]
fn uv_seams_do_not_open_cracks() {
    // A bumpy grid whose left and right halves have separate UV charts: the vertices on
    // the column x = 6 are duplicated with different UVs.
    let n = 13u32;
    let mut mesh = grid(n, |x, y| 0.3 * (x * 0.7).sin() * (y * 0.4).cos());
    mesh.uvs = mesh
        .positions
        .iter()
        .map(|p| Vec2::new(p.x / 12.0, p.y / 12.0))
        .collect();
    let mut copies = std::collections::HashMap::new();
    for t in mesh.indices.chunks_exact_mut(3) {
        let right = t.iter().any(|&i| mesh.positions[i as usize].x > 6.0);
        for i in t.iter_mut() {
            if right && mesh.positions[*i as usize].x == 6.0 {
                let p = mesh.positions[*i as usize];
                let id = *copies.entry(*i).or_insert_with(|| {
                    mesh.positions.push(p);
                    mesh.uvs.push(Vec2::new(0.9, p.y / 12.0));
                    mesh.positions.len() as u32 - 1
                });
                *i = id;
            }
        }
    }
    let out = simplify(&mesh, &SimplifyOptions::to_triangles(60)).unwrap();
    assert_valid(&out.mesh);
    assert_eq!(out.mesh.uvs.len(), out.mesh.positions.len());
    // Welded by position, the only border is the outer square: the seam stayed closed.
    for [a, b] in crate_border(&out.mesh) {
        let on = |c: f32, v: f32| (c - v).abs() < 0.05;
        let on_outline = |p: Vec3| on(p.x, 0.0) || on(p.y, 0.0) || on(p.x, 12.0) || on(p.y, 12.0);
        assert!(on_outline(a) && on_outline(b), "crack between {a} and {b}");
    }
}

#[test]
fn skinning_and_colours_are_carried() {
    let mut mesh = sphere(12, 24);
    let n = mesh.positions.len();
    mesh.joint_indices = (0..n).map(|i| [(i % 4) as u16, 7, 0, 0]).collect();
    mesh.joint_weights = vec![Vec4::new(0.75, 0.25, 0.0, 0.0); n];
    mesh.colors = vec![Vec4::ONE; n];
    mesh.normals = mesh.positions.clone();
    let out = simplify(&mesh, &SimplifyOptions::to_triangles(60)).unwrap();
    let m = &out.mesh;
    assert_eq!(m.joint_indices.len(), m.positions.len());
    assert_eq!(m.joint_weights.len(), m.positions.len());
    assert!(m.joint_indices.iter().all(|j| j[0] < 4 && j[1] == 7));
    assert!(
        m.joint_weights
            .iter()
            .all(|w| *w == Vec4::new(0.75, 0.25, 0.0, 0.0))
    );
    assert!(m.colors.iter().all(|c| (*c - Vec4::ONE).length() < 1e-5));
    assert!(m.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-4));
}

#[test]
fn soups_and_broken_input_simplify_without_panic() {
    // Isolated triangles: nothing can collapse without deleting a component.
    let mut soup = MeshData::default();
    for i in 0..20 {
        let o = Vec3::new(i as f32 * 3.0, 0.0, 0.0);
        let b = soup.positions.len() as u32;
        soup.positions.extend([o, o + Vec3::X, o + Vec3::Y]);
        soup.indices.extend([b, b + 1, b + 2]);
    }
    let out = simplify(&soup, &SimplifyOptions::to_triangles(0)).unwrap();
    assert_eq!(out.triangles, 20);
    // Repeated indices, zero-area triangles, duplicates and a fin of three triangles on
    // one edge, glued to a grid.
    let mut broken = grid(8, |x, y| 0.1 * x * y);
    let last = broken.positions.len() as u32;
    broken.positions.push(Vec3::new(3.0, 3.0, 5.0));
    broken
        .indices
        .extend([0, 0, 1, 2, 2, 2, 0, 1, 2, 0, 1, 2, 9, 10, last, 10, 9, last]);
    broken.indices.extend([1, 2, 3]); // collinear: zero area
    for o in both_placements() {
        let out = simplify(&broken, &o).unwrap();
        out.mesh.validate().unwrap();
        assert!(out.triangles > 0);
    }
}

#[test]
fn bad_input_is_an_error() {
    let mut mesh = grid(3, |_, _| 0.0);
    mesh.indices.push(0);
    assert_eq!(
        simplify(&mesh, &SimplifyOptions::default()),
        Err(MeshError::IndexCount(25))
    );
    let mut mesh = grid(3, |_, _| 0.0);
    mesh.positions[4].x = f32::NAN;
    assert_eq!(
        simplify(&mesh, &SimplifyOptions::default()),
        Err(MeshError::NonFinitePosition(4))
    );
    let mut mesh = grid(3, |_, _| 0.0);
    mesh.uvs = vec![Vec2::ZERO; 2];
    assert!(matches!(
        simplify(&mesh, &SimplifyOptions::default()),
        Err(MeshError::AttributeLength {
            attribute: "uvs",
            ..
        })
    ));
    let empty = simplify(&MeshData::default(), &SimplifyOptions::default()).unwrap();
    assert_eq!(empty.triangles, 0);
}

#[test]
fn materials_keep_their_borders() {
    let mut mesh = grid(11, |x, y| 0.2 * (x * 0.6).sin() * (y * 0.5).cos());
    let tri_x = |t: &[u32]| t.iter().map(|&i| mesh.positions[i as usize].x).sum::<f32>() / 3.0;
    mesh.triangle_materials = mesh
        .indices
        .chunks_exact(3)
        .map(|t| u32::from(tri_x(t) > 5.0))
        .collect();
    let out = simplify(&mesh, &SimplifyOptions::to_triangles(40)).unwrap();
    assert_eq!(out.mesh.triangle_materials.len(), out.triangles);
    assert!(out.mesh.triangle_materials.contains(&0) && out.mesh.triangle_materials.contains(&1));
    assert_valid(&out.mesh);
}

/// Edges (by position) used by more than two triangles.
fn non_manifold_edges(mesh: &MeshData) -> usize {
    let key = |i: u32| mesh.positions[i as usize].to_array().map(f32::to_bits);
    let mut edges = std::collections::HashMap::new();
    for t in mesh.indices.chunks_exact(3) {
        for i in 0..3 {
            let (a, b) = (key(t[i]), key(t[(i + 1) % 3]));
            *edges
                .entry(if a < b { (a, b) } else { (b, a) })
                .or_insert(0) += 1;
        }
    }
    edges.values().filter(|&&n| n > 2).count()
}

#[test]
fn a_fin_on_a_plane_simplifies_without_new_non_manifold_edges() {
    // A 9×9 floor with a wall of 8 × 3 quads standing on its middle row: the 8 floor edges
    // under the wall have three triangles each, and their points are complex.
    let mut mesh = grid(9, |_, _| 0.0);
    let base = mesh.positions.len() as u32;
    for z in 1..=3 {
        for x in 0..9 {
            mesh.positions.push(Vec3::new(x as f32, 4.0, z as f32));
        }
    }
    let wall = |x: u32, z: u32| {
        if z == 0 {
            4 * 9 + x
        } else {
            base + (z - 1) * 9 + x
        }
    };
    for z in 0..3 {
        for x in 0..8 {
            let (a, b, c, d) = (
                wall(x, z),
                wall(x + 1, z),
                wall(x + 1, z + 1),
                wall(x, z + 1),
            );
            mesh.indices.extend([a, b, c, a, c, d]);
        }
    }
    assert_eq!(non_manifold_edges(&mesh), 8);
    for o in both_placements() {
        let out = simplify(
            &mesh,
            &SimplifyOptions {
                target_triangles: 12,
                ..o
            },
        )
        .unwrap();
        assert_valid(&out.mesh);
        assert!(
            non_manifold_edges(&out.mesh) <= 8,
            "{:?}: {} non-manifold edges",
            o.placement,
            non_manifold_edges(&out.mesh)
        );
        assert_eq!(out.stop, StopReason::ReachedTarget, "{:?}", o.placement);
        let top = out.mesh.positions.iter().map(|p| p.z).fold(0.0, f32::max);
        assert_eq!(top, 3.0, "the wall keeps its height");
    }
}
