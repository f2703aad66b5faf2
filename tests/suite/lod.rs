//! Corpus tests of the QEM simplifier, LOD chains and metrics (issue 3, item 6), on the real
//! meshes of ../shared/corpus/meshes.

#[path = "../../examples/support/mesh_io.rs"]
mod mesh_io;

use std::f64::consts::PI;
use std::path::Path;

use bevy_walkthrough::lod::chain::{ChainOptions, build_chain};
use bevy_walkthrough::lod::metrics::{
    Reference, SampleOptions, boundary_segments, point_triangle_distance2,
};
use bevy_walkthrough::lod::qem::curvature::angle_deficits;
use bevy_walkthrough::lod::qem::topology::weld_positions;
use bevy_walkthrough::lod::qem::{BoundaryMode, MeshData, Placement, SimplifyOptions, simplify};
use glam::{DVec3, Vec3};

fn load(name: &str) -> MeshData {
    let path = crate::corpus::path(&format!("meshes/{name}"));
    mesh_io::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Welded point triangles (degenerate ones dropped) and point positions.
fn welded(mesh: &MeshData) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let w = weld_positions(&mesh.positions);
    let pos = w
        .first_vertex
        .iter()
        .map(|&v| mesh.positions[v as usize].as_dvec3())
        .collect();
    let tris = mesh
        .indices
        .chunks_exact(3)
        .map(|t| [0, 1, 2].map(|c| w.point_of_vertex[t[c] as usize]))
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .collect();
    (pos, tris)
}

/// Euler characteristic V − E + F of the referenced points.
fn euler(tris: &[[u32; 3]]) -> i64 {
    let mut edges: Vec<(u32, u32)> = tris
        .iter()
        .flat_map(|t| (0..3).map(move |c| (t[c].min(t[(c + 1) % 3]), t[c].max(t[(c + 1) % 3]))))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let mut verts: Vec<u32> = tris.iter().flatten().copied().collect();
    verts.sort_unstable();
    verts.dedup();
    verts.len() as i64 - edges.len() as i64 + tris.len() as i64
}

/// No repeated positions in a triangle, no zero-area triangle, indices in range.
fn assert_valid(name: &str, mesh: &MeshData) {
    mesh.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|i| mesh.positions[t[i] as usize]);
        assert!(
            a != b && b != c && a != c,
            "{name}: triangle repeats a position"
        );
    }
}

fn degenerate_count(mesh: &MeshData) -> usize {
    mesh.indices
        .chunks_exact(3)
        .filter(|t| {
            let [a, b, c] = [0, 1, 2].map(|i| mesh.positions[t[i] as usize].as_dvec3());
            let span = a.distance_squared(b) + b.distance_squared(c) + c.distance_squared(a);
            (b - a).cross(c - a).length() <= 1e-9 * span
        })
        .count()
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn gauss_bonnet_holds_on_closed_meshes() {
    for name in [
        "bunny.off",
        "bunny_1k.obj",
        "bunny_2k.ply",
        "fandisk.off",
        "spot.obj",
        "arm_16k.ply",
        "Cube.off",
    ] {
        let (pos, tris) = welded(&load(name));
        let chi = euler(&tris);
        let total: f64 = angle_deficits(&pos, &tris, &vec![false; pos.len()])
            .iter()
            .sum();
        assert!(
            (total - 2.0 * PI * chi as f64).abs() < 1e-6 * tris.len() as f64,
            "{name}: total deficit {total} vs 2πχ with χ = {chi}"
        );
        if name != "arm_16k.ply" {
            assert_eq!(chi, 2, "{name} is a topological sphere");
            assert!(
                (total - 4.0 * PI).abs() < 1e-6 * tris.len() as f64,
                "{name}: {total}"
            );
        }
    }
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn scaling_a_real_model_does_not_change_the_collapses() {
    let mesh = mesh_io::positions_only(&load("bunny_1k.obj"));
    let options = SimplifyOptions::to_triangles(mesh.triangle_count() / 5);
    let base = simplify(&mesh, &options).unwrap();
    for s in [16.0f32, 0.125] {
        let scaled = MeshData {
            positions: mesh.positions.iter().map(|p| *p * s).collect(),
            ..mesh.clone()
        };
        let out = simplify(&scaled, &options).unwrap();
        assert_eq!(out.mesh.indices, base.mesh.indices, "scale {s}");
        assert_eq!(out.relative_error, base.relative_error, "scale {s}");
    }
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn locked_borders_have_zero_boundary_hausdorff() {
    for name in [
        "stanford-bunny.obj",
        "hemisphere.off",
        "woody.obj",
        "suzanne.obj",
    ] {
        let mesh = load(name);
        let options = SimplifyOptions {
            boundary: BoundaryMode::Lock,
            ..SimplifyOptions::to_triangles(mesh.triangle_count() / 4)
        };
        let out = simplify(&mesh, &options).unwrap();
        assert!(out.triangles < mesh.triangle_count(), "{name} simplified");
        let reference = Reference::new(&mesh.positions, &mesh.indices, SampleOptions::default());
        let c = reference.compare(&out.mesh.positions, &out.mesh.indices);
        // Zero up to the f32 rounding of the sampled border points.
        assert!(
            c.relative_boundary_hausdorff() < 1e-6,
            "{name}: {}",
            c.boundary_hausdorff
        );
        assert_eq!(
            boundary_segments(&mesh.positions, &mesh.indices).len(),
            boundary_segments(&out.mesh.positions, &out.mesh.indices).len(),
            "{name}: every border edge kept"
        );
    }
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn simplified_meshes_have_no_flipped_or_degenerate_triangles() {
    for name in ["bunny_1k.obj", "bunny_2k.ply", "spot.obj", "fandisk.off"] {
        let mesh = mesh_io::positions_only(&load(name));
        let (pos, tris) = welded(&mesh);
        for placement in [Placement::Optimal, Placement::Endpoints] {
            let options = SimplifyOptions {
                placement,
                ..SimplifyOptions::to_triangles(mesh.triangle_count() / 3)
            };
            let out = simplify(&mesh, &options).unwrap();
            assert_valid(name, &out.mesh);
            assert_eq!(degenerate_count(&out.mesh), 0, "{name} {placement:?}");
            // Orientation agrees with the input face nearest each output centroid (thin parts
            // such as the bunny's ears can put the nearest input face on the far side, so a
            // handful may disagree without any flip), and no two neighbouring output faces fold
            // onto each other.
            let flipped = out
                .mesh
                .indices
                .chunks_exact(3)
                .filter(|t| {
                    let [a, b, c] = [0, 1, 2].map(|i| out.mesh.positions[t[i] as usize].as_dvec3());
                    let (n, centre) = ((b - a).cross(c - a), (a + b + c) / 3.0);
                    let nearest = tris
                        .iter()
                        .min_by(|x, y| {
                            let d = |t: &[u32; 3]| {
                                let tri = t.map(|i| pos[i as usize].as_vec3());
                                point_triangle_distance2(centre.as_vec3(), &tri)
                            };
                            d(x).total_cmp(&d(y))
                        })
                        .unwrap();
                    let [p, q, r] = nearest.map(|i| pos[i as usize]);
                    n.dot((q - p).cross(r - p)) < 0.0
                })
                .count();
            assert!(
                flipped * 100 <= out.triangles,
                "{name} {placement:?}: {flipped} disagree"
            );
            // Near sharp tips the input already has such edges; allow 1% more, no runaway.
            let (f_out, f_in) = (folds(&out.mesh), folds(&mesh));
            assert!(
                f_out <= f_in + out.triangles / 100,
                "{name} {placement:?}: {f_out} folds, input {f_in}"
            );
        }
    }
}

/// Edges whose two faces point nearly opposite ways (cosine below -0.95): fold-overs.
fn folds(mesh: &MeshData) -> usize {
    let (pos, tris) = welded(mesh);
    let normal = |t: &[u32; 3]| {
        let [a, b, c] = t.map(|i| pos[i as usize]);
        (b - a).cross(c - a).normalize_or_zero()
    };
    let mut edges: Vec<((u32, u32), usize)> = Vec::new();
    for (i, t) in tris.iter().enumerate() {
        for c in 0..3 {
            let (a, b) = (t[c], t[(c + 1) % 3]);
            edges.push(((a.min(b), a.max(b)), i));
        }
    }
    edges.sort_unstable();
    edges
        .windows(2)
        .filter(|w| w[0].0 == w[1].0 && normal(&tris[w[0].1]).dot(normal(&tris[w[1].1])) < -0.95)
        .count()
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn every_corpus_mesh_simplifies_to_a_valid_mesh() {
    let files = crate::corpus::files("meshes", |p: &Path| {
        matches!(
            p.extension().and_then(|e| e.to_str()),
            Some("obj" | "off" | "ply")
        )
    });
    assert!(files.len() >= 25, "{}", files.len());
    for path in files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let invalid = path.parent().is_some_and(|d| d.ends_with("invalid"));
        let loaded = mesh_io::load(&path);
        if invalid {
            assert!(loaded.is_err(), "{name} must fail to load");
            continue;
        }
        let mesh = loaded.unwrap_or_else(|e| panic!("{name}: {e}"));
        let before = degenerate_count(&mesh);
        for placement in [Placement::Optimal, Placement::Endpoints] {
            if placement == Placement::Endpoints && mesh.triangle_count() > 20_000 {
                continue; // keep the debug-build run short
            }
            let options = SimplifyOptions {
                placement,
                ..SimplifyOptions::to_triangles(mesh.triangle_count() / 4)
            };
            let out = simplify(&mesh, &options).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_valid(&name, &out.mesh);
            assert!(out.triangles > 0, "{name} vanished");
            assert!(
                degenerate_count(&out.mesh) <= before,
                "{name}: new degenerate triangles"
            );
            assert_eq!(
                out.mesh.uvs.len(),
                if mesh.uvs.is_empty() {
                    0
                } else {
                    out.mesh.positions.len()
                }
            );
        }
    }
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn off_reader_rejects_the_bogus_count_without_allocating() {
    let err = mesh_io::load(&crate::corpus::path("meshes/invalid/OutOfMemory.off")).unwrap_err();
    assert!(err.to_string().contains("353535235358"), "{err}");
    let beetle = load("beetle.off"); // OFF BINARY
    assert_eq!(beetle.positions.len(), 5105);
    assert!(beetle.triangle_count() >= 9664);
    let igea = load("igea.ply"); // faces as a tristrips element
    assert!(igea.triangle_count() > 200_000, "{}", igea.triangle_count());
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn spot_keeps_its_uvs_and_chains_nest() {
    let mesh = load("spot.obj");
    assert!(!mesh.uvs.is_empty());
    let options = ChainOptions {
        levels: 4,
        measure: Some(SampleOptions {
            min_samples: 5_000,
            ..SampleOptions::default()
        }),
        ..ChainOptions::default()
    };
    let chain = build_chain(&mesh, &options).unwrap();
    assert_eq!(chain.levels.len(), 5);
    let mut last = 0.0;
    for level in &chain.levels[1..] {
        assert_eq!(level.mesh.uvs.len(), level.mesh.positions.len());
        let h = level.measured.unwrap().surface.relative_hausdorff();
        assert!(
            h >= last * 0.8 && h < 0.1,
            "measured error grows level by level: {h}"
        );
        last = h;
    }
    let lod1: Vec<Vec3> = chain.levels[1].mesh.positions.clone();
    assert!(lod1.iter().all(|p| p.is_finite()));
}

/// A skinned-looking ico sphere (joint attributes present) for the plugin tests.
fn lod_test_mesh() -> bevy::mesh::Mesh {
    use bevy::mesh::{Mesh, VertexAttributeValues};
    use bevy::prelude::*;
    let mut mesh = Sphere::new(1.0).mesh().ico(5).unwrap();
    let n = mesh.count_vertices();
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_JOINT_INDEX,
        VertexAttributeValues::Uint16x4(vec![[0, 1, 0, 0]; n]),
    );
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_JOINT_WEIGHT,
        vec![[0.75f32, 0.25, 0.0, 0.0]; n],
    );
    mesh
}

/// A headless app with meshes, materials and `LodPlugin`, but no renderer.
fn lod_app(name: &str) -> bevy::app::App {
    use bevy::prelude::*;
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        TransformPlugin,
        AssetPlugin {
            file_path: crate::app::temp_dir(name).to_string_lossy().into_owned(),
            ..default()
        },
        bevy::mesh::MeshPlugin,
        bevy_walkthrough::lod::LodPlugin,
    ))
    .init_asset::<StandardMaterial>();
    app.finish();
    app.cleanup();
    app
}

#[test]
fn plugin_turns_a_mesh_entity_into_lod_children_with_visibility_ranges() {
    use bevy::camera::visibility::VisibilityRange;
    use bevy::mesh::Mesh;
    use bevy::prelude::*;
    use bevy_walkthrough::lod::{AutoLod, LodGroup, LodMember, LodStats};

    let mut app = lod_app("lod_plugin_mesh");
    let full = lod_test_mesh();
    let full_tris = full.indices().unwrap().len() / 3;
    let handle = app.world_mut().resource_mut::<Assets<Mesh>>().add(full);
    let root = app
        .world_mut()
        .spawn((
            Mesh3d(handle),
            AutoLod::default(),
            bevy::light::NotShadowCaster,
        ))
        .id();
    crate::app::run_until(&mut app, 2000, |w| w.get::<LodGroup>(root).is_some());
    app.update();

    let world = app.world();
    let group = world.get::<LodGroup>(root).unwrap().clone();
    assert!(group.levels.len() >= 3, "levels: {:?}", group.triangles);
    assert_eq!(group.triangles[0], full_tris);
    assert!(group.triangles.windows(2).all(|w| w[1] < w[0]));
    assert!(group.errors.windows(2).all(|w| w[1] >= w[0]));
    let ranges: Vec<VisibilityRange> = group
        .levels
        .iter()
        .map(|&e| world.get::<VisibilityRange>(e).unwrap().clone())
        .collect();
    // Level 0 shows up close, the last one far away, and each hands over to the next.
    assert!(ranges[0].is_visible_at_all(0.0));
    assert!(ranges.last().unwrap().is_visible_at_all(1e6));
    let shown: Vec<&VisibilityRange> = ranges.iter().filter(|r| r.end_margin.end > 0.0).collect();
    for w in shown.windows(2) {
        assert_eq!(w[0].end_margin, w[1].start_margin);
    }
    let meshes = world.resource::<Assets<Mesh>>();
    for (i, &e) in group.levels.iter().enumerate().skip(1) {
        assert_eq!(world.get::<ChildOf>(e).unwrap().parent(), root);
        assert_eq!(world.get::<LodMember>(e).unwrap().level, i);
        let mesh = meshes.get(&world.get::<Mesh3d>(e).unwrap().0).unwrap();
        assert_eq!(mesh.indices().unwrap().len() / 3, group.triangles[i]);
        assert!(mesh.attribute(Mesh::ATTRIBUTE_NORMAL).is_some());
        let joints = mesh.attribute(Mesh::ATTRIBUTE_JOINT_INDEX).unwrap();
        assert_eq!(joints.len(), mesh.count_vertices(), "skinning kept");
        assert!(
            world.get::<bevy::light::NotShadowCaster>(e).is_some(),
            "casts no shadow"
        );
        assert!(world.get::<bevy::light::NotShadowReceiver>(e).is_none());
    }
    let stats = world.resource::<LodStats>();
    assert_eq!((stats.pending, stats.generated, stats.failed), (0, 1, 0));
}

#[test]
fn levels_keep_morph_targets_and_follow_the_weights() {
    use bevy::mesh::Mesh;
    use bevy::mesh::morph::{MeshMorphWeights, MorphAttributes};
    use bevy::prelude::*;
    use bevy_walkthrough::lod::{AutoLod, LodGroup};

    let mut app = lod_app("lod_plugin_morph");
    // Two targets: one inflates the sphere by a tenth, one shifts it along x.
    let mut full = lod_test_mesh();
    let positions: Vec<Vec3> = match full.attribute(Mesh::ATTRIBUTE_POSITION) {
        Some(bevy::mesh::VertexAttributeValues::Float32x3(p)) => {
            p.iter().copied().map(Vec3::from).collect()
        }
        _ => unreachable!("ico spheres have Float32x3 positions"),
    };
    let shift = MorphAttributes::new(Vec3::X * 0.2, Vec3::ZERO, Vec3::ZERO);
    let inflate = positions
        .iter()
        .map(|&p| MorphAttributes::new(p * 0.1, Vec3::ZERO, Vec3::ZERO));
    let targets: Vec<MorphAttributes> = inflate
        .chain(std::iter::repeat_n(shift, positions.len()))
        .collect();
    full.set_morph_targets(targets.clone());
    full.set_morph_target_names(vec!["inflate".into(), "shift".into()]);
    let handle = app.world_mut().resource_mut::<Assets<Mesh>>().add(full);
    let calm = MeshMorphWeights::Value {
        weights: vec![0.0, 0.0],
    };
    let root = app
        .world_mut()
        .spawn((Mesh3d(handle), AutoLod::default(), calm))
        .id();
    crate::app::run_until(&mut app, 2000, |w| w.get::<LodGroup>(root).is_some());
    app.update();

    let inflations: std::collections::HashSet<[u32; 3]> = targets[..positions.len()]
        .iter()
        .map(|t| t.position.to_array().map(f32::to_bits))
        .collect();
    let world = app.world();
    let group = world.get::<LodGroup>(root).unwrap().clone();
    assert!(group.levels.len() >= 3);
    let meshes = world.resource::<Assets<Mesh>>();
    for &e in &group.levels[1..] {
        let mesh = meshes.get(&world.get::<Mesh3d>(e).unwrap().0).unwrap();
        let n = mesh.count_vertices();
        let level_targets = mesh.morph_targets().expect("the level keeps the targets");
        assert_eq!(level_targets.len(), 2 * n);
        assert_eq!(mesh.morph_target_names().unwrap(), ["inflate", "shift"]);
        let Some(bevy::mesh::VertexAttributeValues::Float32x3(level_positions)) =
            mesh.attribute(Mesh::ATTRIBUTE_POSITION)
        else {
            panic!("level positions");
        };
        let at = |i: usize| Vec3::from(level_positions[i]);
        let indices: Vec<usize> = mesh.indices().unwrap().iter().collect();
        let longest_edge = indices
            .chunks_exact(3)
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .map(|(a, b)| at(a).distance(at(b)))
            .fold(0.0, f32::max);
        for (v, p) in level_positions.iter().enumerate() {
            let inflate = level_targets[v].position;
            // Each vertex inflates as one input vertex did: by a tenth of the position of a
            // point less than an edge away.
            assert!(inflations.contains(&inflate.to_array().map(f32::to_bits)));
            let off = (inflate - Vec3::from(*p) * 0.1).length();
            assert!(off < 0.1 * longest_edge, "vertex {v} of {n}: {off}");
            assert_eq!(level_targets[n + v], shift);
        }
    }
    let weights_of = |app: &App, e: Entity| match app.world().get::<MeshMorphWeights>(e) {
        Some(MeshMorphWeights::Value { weights }) => weights.clone(),
        other => panic!("level {e} has morph weights {other:?}"),
    };
    assert!(
        group.levels[1..]
            .iter()
            .all(|&e| weights_of(&app, e) == [0.0, 0.0])
    );
    app.world_mut()
        .entity_mut(root)
        .insert(MeshMorphWeights::Value {
            weights: vec![0.5, 1.0],
        });
    app.update();
    for &e in &group.levels[1..] {
        assert_eq!(
            weights_of(&app, e),
            [0.5, 1.0],
            "the levels follow the weights"
        );
    }
}

#[test]
fn plugin_reaches_meshes_below_a_scene_root() {
    use bevy::mesh::Mesh;
    use bevy::prelude::*;
    use bevy_walkthrough::lod::{AutoLod, LodGroup, LodMember};

    let mut app = lod_app("lod_plugin_scene");
    let handle = app
        .world_mut()
        .resource_mut::<Assets<Mesh>>()
        .add(lod_test_mesh());
    let root = app
        .world_mut()
        .spawn((Transform::default(), AutoLod::default()))
        .id();
    let part = app.world_mut().spawn((Mesh3d(handle), ChildOf(root))).id();
    crate::app::run_until(&mut app, 2000, |w| w.get::<LodGroup>(part).is_some());
    for _ in 0..3 {
        app.update();
    }
    let world = app.world_mut();
    assert!(world.get::<LodGroup>(root).is_none());
    // Generated levels are not simplified again.
    let mut members = world.query_filtered::<Entity, With<LodMember>>();
    let members: Vec<Entity> = members.iter(world).collect();
    assert!(!members.is_empty());
    assert!(members.iter().all(|&e| world.get::<AutoLod>(e).is_none()));
}
