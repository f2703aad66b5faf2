//! Texture mapping adapters: kernel meshes as Bevy meshes, UV helpers on Bevy meshes, and the
//! procedural landscape spawned in a headless app.

use std::time::Duration;

use bevy::asset::AssetPlugin;
use bevy::image::ImagePlugin;
use bevy::light::{GeneratedEnvironmentMapLight, Skybox};
use bevy::mesh::morph::MeshMorphWeights;
use bevy::mesh::{Indices, MeshPlugin, VertexAttributeValues};
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_walkthrough::mesh::mesh_data;
use bevy_walkthrough::texturing::content::{
    self, FlowerParams, SWAY_TARGETS, TreeKind, TreeParams, flower, grass_tuft, pillar, tree, vase,
};
use bevy_walkthrough::texturing::projection::{Grouping, PlanarMapping};
use bevy_walkthrough::texturing::projective_uv::{FeaturePoint, ProjectiveH, fit_general};
use bevy_walkthrough::texturing::terrain::{TerrainParams, pond, terrain};
use bevy_walkthrough::texturing::{
    GUST_TIP, Landscape, LandscapeGround, LandscapeMaterials, LandscapePart, LandscapeSpawned,
    LatheMeshBuilder, ProceduralSky, Ripples, TexturingPlugin, TexturingSettings, Wind,
    set_projective_uvs, with_box_uvs, with_patch_uvs,
};
use glam::{DVec2, DVec3};

fn vec3s(mesh: &Mesh, id: impl Into<bevy::mesh::MeshVertexAttributeId>) -> Vec<Vec3> {
    match mesh.attribute(id) {
        Some(VertexAttributeValues::Float32x3(v)) => v.iter().map(|p| Vec3::from(*p)).collect(),
        other => panic!("expected Float32x3, got {other:?}"),
    }
}

fn vec2s(mesh: &Mesh) -> Vec<Vec2> {
    match mesh.attribute(Mesh::ATTRIBUTE_UV_0) {
        Some(VertexAttributeValues::Float32x2(v)) => v.iter().map(|p| Vec2::from(*p)).collect(),
        other => panic!("expected UVs, got {other:?}"),
    }
}

fn tangents(mesh: &Mesh) -> Vec<Vec4> {
    match mesh.attribute(Mesh::ATTRIBUTE_TANGENT) {
        Some(VertexAttributeValues::Float32x4(v)) => v.iter().map(|p| Vec4::from(*p)).collect(),
        other => panic!("expected tangents, got {other:?}"),
    }
}

fn indices(mesh: &Mesh) -> Vec<u32> {
    match mesh.indices() {
        Some(Indices::U32(i)) => i.clone(),
        Some(Indices::U16(i)) => i.iter().map(|&i| i as u32).collect(),
        None => (0..mesh.count_vertices() as u32).collect(),
    }
}

/// Every attribute has one value per vertex, indices are in range, normals are unit.
fn assert_valid(name: &str, mesh: &Mesh) {
    let n = mesh.count_vertices();
    assert!(n > 0, "{name}: empty");
    for (attribute, values) in mesh.attributes() {
        assert_eq!(values.len(), n, "{name}: {} length", attribute.name);
    }
    let idx = indices(mesh);
    assert!(
        idx.len().is_multiple_of(3) && !idx.is_empty(),
        "{name}: not triangles"
    );
    assert!(
        idx.iter().all(|&i| (i as usize) < n),
        "{name}: index out of range"
    );
    for normal in vec3s(mesh, Mesh::ATTRIBUTE_NORMAL) {
        assert!(
            (normal.length() - 1.0).abs() < 1e-3,
            "{name}: normal {normal}"
        );
    }
}

#[test]
fn kernel_meshes_are_valid_bevy_meshes() {
    let fir = tree(&TreeParams {
        kind: TreeKind::Conifer,
        ..default()
    })
    .unwrap();
    let ground = terrain(&TerrainParams {
        resolution: 24,
        ..default()
    })
    .unwrap();
    let water = pond(&ground).unwrap().unwrap();
    let lathe = LatheMeshBuilder::new(&[
        Vec2::new(0.2, 0.0),
        Vec2::new(0.5, 0.3),
        Vec2::new(0.25, 0.8),
        Vec2::new(0.3, 1.0),
    ])
    .unwrap()
    .segments(20);
    let pieces = [
        ("trunk", Mesh::from(fir.trunk.clone())),
        ("crown", Mesh::from(fir.canopy.clone())),
        (
            "flower",
            Mesh::from(flower(&FlowerParams::default()).unwrap()),
        ),
        ("vase", Mesh::from(vase(0.6).unwrap())),
        ("pillar", Mesh::from(pillar(2.5, 0.2).unwrap())),
        ("grass", Mesh::from(grass_tuft(6, 0.3, 2).unwrap())),
        ("terrain", Mesh::from(ground.mesh.clone())),
        ("water", Mesh::from(water.water.clone())),
        ("bed", Mesh::from(water.bed.clone())),
        ("lathe", lathe.build()),
    ];
    for (name, mesh) in &pieces {
        assert_valid(name, mesh);
        assert!(mesh.contains_attribute(Mesh::ATTRIBUTE_UV_0), "{name}");
        assert!(mesh.contains_attribute(Mesh::ATTRIBUTE_TANGENT), "{name}");
        // Reading back gives the kernel's data.
        assert!(mesh_data(mesh).unwrap().is_surface(), "{name}");
    }
    assert_eq!(mesh_data(&pieces[0].1).unwrap(), fir.trunk);
    // Flowers and grass carry their colours; the rest are textured.
    assert!(pieces[2].1.contains_attribute(Mesh::ATTRIBUTE_COLOR));
    assert!(!pieces[3].1.contains_attribute(Mesh::ATTRIBUTE_COLOR));
    // A lathe the kernel rejects is an empty mesh, not a panic.
    let bad = lathe.clone().segments(0);
    assert!(bad.try_mesh().is_err());
    assert_eq!(bad.build().count_vertices(), 0);
}

/// The lathe's analytic tangents point the way mikktspace's do, with the same handedness,
/// wherever the surface is regular (rows away from the poles and the seam's duplicates).
#[test]
fn lathe_tangents_agree_with_mikktspace() {
    for (name, data) in [
        ("vase", vase(0.6).unwrap()),
        ("pillar", pillar(2.5, 0.2).unwrap()),
        ("trunk", tree(&TreeParams::default()).unwrap().trunk),
    ] {
        let ours = Mesh::from(data.clone());
        let mut theirs = ours.clone();
        theirs.generate_tangents().unwrap();
        let (a, b) = (tangents(&ours), tangents(&theirs));
        let normals = vec3s(&ours, Mesh::ATTRIBUTE_NORMAL);
        let (mut agree, mut regular) = (0, 0);
        for ((t, m), n) in a.iter().zip(&b).zip(&normals) {
            // Skip vertices on the axis (poles and cap centres), where u is arbitrary.
            if t.truncate().length() < 0.5 || m.truncate().length() < 0.5 {
                continue;
            }
            regular += 1;
            let (t3, m3) = (
                (t.truncate() - *n * n.dot(t.truncate())).normalize(),
                m.truncate().normalize(),
            );
            if t3.dot(m3) > 0.95 && t.w == m.w {
                agree += 1;
            }
        }
        let share = agree as f32 / regular as f32;
        assert!(share > 0.9, "{name}: {agree} of {regular} tangents agree");
    }
}

#[test]
fn box_uvs_of_a_cube_are_undistorted_squares() {
    // Bevy's cuboid comes without tangents: give it some, to see them regenerated.
    let cube = Cuboid::new(2.0, 2.0, 2.0)
        .mesh()
        .build()
        .with_generated_tangents()
        .unwrap();
    let mapping = PlanarMapping {
        texture_size: Vec2::splat(0.5),
        offset: Vec2::ZERO,
    };
    let mapped = with_box_uvs(&cube, &mapping).unwrap();
    assert_valid("cube", &mapped);
    let (p, uv, idx) = (
        vec3s(&mapped, Mesh::ATTRIBUTE_POSITION),
        vec2s(&mapped),
        indices(&mapped),
    );
    // Every edge of every triangle: texture length = world length / 0.5 m.
    for t in idx.chunks_exact(3) {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            let (world, tex) = (p[a].distance(p[b]), uv[a].distance(uv[b]));
            assert!((tex - world / 0.5).abs() < 1e-5, "{world} -> {tex}");
        }
    }
    // The cuboid's tangents were regenerated for the new UVs.
    let mut check = mapped.clone();
    check.generate_tangents().unwrap();
    assert_eq!(tangents(&check), tangents(&mapped));
}

#[test]
fn patch_uvs_split_vertices_only_where_patches_meet() {
    // A subdivided plane is one patch: no vertex is split.
    let plane = Plane3d::default()
        .mesh()
        .size(4.0, 4.0)
        .subdivisions(3)
        .build();
    let mapped = with_patch_uvs(&plane, Grouping::Connected, &PlanarMapping::default()).unwrap();
    assert_eq!(mapped.count_vertices(), plane.count_vertices());
    let (p, uv) = (vec3s(&mapped, Mesh::ATTRIBUTE_POSITION), vec2s(&mapped));
    for (p, uv) in p.iter().zip(&uv) {
        // Projected on ZX (it faces +y): u follows x, v follows z.
        assert!(
            (uv.x - p.x).abs() < 1e-5 && (uv.y - p.z).abs() < 1e-5,
            "{p} {uv}"
        );
    }
    // A welded cube (8 shared corners): its six faces are six patches (90° folds), each
    // projected flat, so corners split where faces meet and every face is undistorted.
    let corners: Vec<Vec3> = (0..8u32)
        .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
        .collect();
    let mut faces = Vec::new();
    for axis in 0..3 {
        let (b, c) = (1 << ((axis + 1) % 3), 1 << ((axis + 2) % 3));
        for side in [0, 1 << axis] {
            let q = [side, side | b, side | b | c, side | c];
            faces.extend([q[0], q[1], q[2], q[0], q[2], q[3]]);
        }
    }
    let normals: Vec<[f32; 3]> = corners
        .iter()
        .map(|p| (*p - 0.5).normalize().into())
        .collect();
    let welded = Mesh::new(
        bevy::mesh::PrimitiveTopology::TriangleList,
        bevy::asset::RenderAssetUsages::default(),
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, corners)
    .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, normals)
    .with_inserted_indices(Indices::U32(faces));
    let sides = Grouping::Smooth {
        max_angle: 25f32.to_radians(),
    };
    let patched = with_patch_uvs(&welded, sides, &PlanarMapping::default()).unwrap();
    assert_valid("welded cube", &patched);
    // At most three copies of each corner (fewer where two faces' UVs happen to agree).
    let n = patched.count_vertices();
    assert!(8 < n && n <= 24, "{n} vertices");
    let (p, uv) = (vec3s(&patched, Mesh::ATTRIBUTE_POSITION), vec2s(&patched));
    for t in indices(&patched).chunks_exact(3) {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            let (world, tex) = (p[a].distance(p[b]), uv[a].distance(uv[b]));
            assert!((tex - world).abs() < 1e-5, "{world} -> {tex}");
        }
    }
    // A closed surface as one patch has no general direction: a clear error, not a panic.
    let ball = Sphere::new(1.0).mesh().ico(2).unwrap();
    let err = with_patch_uvs(&ball, Grouping::Connected, &PlanarMapping::default());
    assert!(
        err.unwrap_err()
            .to_string()
            .contains("no general direction")
    );
}

#[test]
fn projective_uvs_reproduce_a_slide_projector() {
    // A pinhole projector at (0, 0, 5) looking down -z, focal length 2, image centre (0.5, 0.5).
    let project = |p: Vec3| {
        let d = DVec3::new(p.x as f64, p.y as f64, 5.0 - p.z as f64);
        DVec2::new(0.5 + 0.4 * d.x / d.z, 0.5 - 0.4 * d.y / d.z)
    };
    let mut ball = Sphere::new(1.0).mesh().uv(24, 12);
    let positions = vec3s(&ball, Mesh::ATTRIBUTE_POSITION);
    let features: Vec<FeaturePoint> = positions
        .iter()
        .step_by(23)
        .filter(|p| p.z > 0.0)
        .map(|p| FeaturePoint {
            position: p.as_dvec3(),
            uv: project(*p),
        })
        .collect();
    assert!(features.len() >= 6);
    let fit = fit_general(&features).unwrap();
    set_projective_uvs(&mut ball, &fit.h).unwrap();
    for (p, uv) in positions.iter().zip(vec2s(&ball)) {
        let truth = project(*p).as_vec2();
        assert!(uv.distance(truth) < 1e-5, "{p}: {uv} vs {truth}");
    }
    // A projector that sees some vertex at infinity is an error, not NaN UVs.
    let flat = ProjectiveH {
        rows: [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
        ],
    };
    assert!(set_projective_uvs(&mut ball, &flat).is_err());
}

/// An app with assets, meshes, materials and the texturing plugin, but no renderer.
fn landscape_app() -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        TransformPlugin,
        AssetPlugin::default(),
        ImagePlugin::default(),
        MeshPlugin,
        TexturingPlugin,
    ))
    .init_asset::<StandardMaterial>()
    .insert_resource(TexturingSettings {
        texture_size: 32,
        sky_size: 16,
        seed: 1,
    })
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
        250,
    )));
    app.finish();
    app.cleanup();
    app
}

#[derive(Resource, Default)]
struct Spawned(Vec<Entity>);

#[test]
fn a_landscape_marks_its_ground_and_obstacles_for_roaming_unless_told_not_to() {
    use bevy_walkthrough::roam::{RoamGround, RoamObstacle};
    let mut app = landscape_app();
    let marked = app.world_mut().spawn(Landscape::default()).id();
    let plain = app
        .world_mut()
        .spawn(Landscape {
            roam: false,
            ..default()
        })
        .id();
    app.update();
    let world = app.world_mut();
    let mut parts = world.query::<(&LandscapePart, &ChildOf, Has<RoamGround>, Has<RoamObstacle>)>();
    let mut seen = 0;
    for (part, parent, ground, obstacle) in parts.iter(world) {
        let marks = parent.parent() == marked;
        let blocks = matches!(
            part,
            LandscapePart::Trunk | LandscapePart::Stone | LandscapePart::Water
        );
        assert_eq!(ground, marks && *part == LandscapePart::Terrain, "{part:?}");
        assert_eq!(obstacle, marks && blocks, "{part:?}");
        assert!(parent.parent() == marked || parent.parent() == plain);
        seen += usize::from(ground || obstacle);
    }
    assert!(seen > 5, "terrain, trunks, stones and water: {seen}");
}

#[test]
fn a_landscape_spawns_every_fig5_piece_with_materials() {
    let mut app = landscape_app();
    app.init_resource::<Spawned>();
    app.add_observer(|e: On<LandscapeSpawned>, mut spawned: ResMut<Spawned>| {
        spawned.0.push(e.entity);
    });
    let seed = 4;
    let root = app.world_mut().spawn(Landscape { seed, ..default() }).id();
    let camera = app.world_mut().spawn(ProceduralSky::default()).id();
    app.update();
    assert_eq!(app.world().resource::<Spawned>().0, vec![root]);

    let layout = content::meadow(seed).unwrap();
    let world = app.world_mut();
    let mut parts = world.query::<(&LandscapePart, &ChildOf)>();
    let parts: Vec<LandscapePart> = parts
        .iter(world)
        .filter(|(_, c)| c.parent() == root)
        .map(|(p, _)| *p)
        .collect();
    let count = |part: LandscapePart| parts.iter().filter(|p| **p == part).count();
    let trees = layout.tree_placements.len();
    for (part, expected) in [
        (LandscapePart::Terrain, 1),
        (LandscapePart::Backdrop, 1),
        (LandscapePart::PondBed, 1),
        (LandscapePart::Water, 1),
        (LandscapePart::Grass, layout.grass.len()),
        (LandscapePart::Sun, 1),
        (LandscapePart::Trunk, trees),
        (LandscapePart::Canopy, trees),
        (LandscapePart::Flower, layout.flower_placements.len()),
        (LandscapePart::Stone, layout.stone_placements.len()),
    ] {
        assert_eq!(count(part), expected, "{part:?}");
    }
    assert!(trees >= 5 && layout.flower_placements.len() >= 20);

    // Every mesh is valid and every material exists.
    let mut drawn = world.query::<(&Mesh3d, &MeshMaterial3d<StandardMaterial>)>();
    let handles: Vec<_> = drawn
        .iter(world)
        .map(|(m, s)| (m.0.clone(), s.0.clone()))
        .collect();
    assert!(handles.len() > 40);
    for (mesh, material) in &handles {
        let mesh = world.resource::<Assets<Mesh>>().get(mesh).expect("mesh");
        assert_valid("landscape piece", mesh);
        assert!(
            world
                .resource::<Assets<StandardMaterial>>()
                .get(material)
                .is_some()
        );
    }

    // The ground is there to stand on, and the water lies in its basin.
    let ground = world.get::<LandscapeGround>(root).expect("ground").clone();
    let p = layout.terrain.params.pond.unwrap();
    assert!(ground.height_at(p.centre.x, p.centre.y) < ground.water_level - 0.5);
    assert_eq!(ground.water_level, layout.pond.level);

    // The camera reflects the generated sky.
    let sky = world.resource::<LandscapeMaterials>().textures.sky.clone();
    assert_eq!(
        world.get::<Skybox>(camera).unwrap().image,
        Some(sky.clone())
    );
    assert_eq!(
        world
            .get::<GeneratedEnvironmentMapLight>(camera)
            .unwrap()
            .environment_map,
        sky
    );

    // The water is blended over its bed, glossy, with a normal map that ripples.
    let mut water = world.query_filtered::<&MeshMaterial3d<StandardMaterial>, With<Ripples>>();
    let handle = water.single(world).unwrap().0.clone();
    let before = world
        .resource::<Assets<StandardMaterial>>()
        .get(&handle)
        .unwrap()
        .clone();
    assert_eq!(before.alpha_mode, AlphaMode::Premultiplied);
    assert!(before.normal_map_texture.is_some() && before.perceptual_roughness < 0.2);
    app.update();
    app.update();
    let after = app
        .world()
        .resource::<Assets<StandardMaterial>>()
        .get(&handle)
        .unwrap()
        .uv_transform;
    assert_ne!(after, before.uv_transform, "the ripples move");

    // The grass sways: per patch, five morph targets, one displacement per vertex each, roots
    // still, tips that lean by a full gust and lag by where they stand, and weights that
    // change from frame to frame and from patch to patch.
    let values = |w: &MeshMorphWeights| match w {
        MeshMorphWeights::Value { weights } => weights.clone(),
        MeshMorphWeights::Reference(_) => panic!("grass holds its own weights"),
    };
    let world = app.world_mut();
    let mut grass = world.query_filtered::<(&Mesh3d, &MeshMorphWeights, &Transform), With<Wind>>();
    let patches: Vec<_> = grass
        .iter(world)
        .map(|(m, w, t)| (m.0.clone(), values(w), t.translation))
        .collect();
    assert_eq!(patches.len(), layout.grass.len());
    let mut wave = Vec::new();
    for (mesh, _, at) in &patches {
        assert!(layout.grass.iter().any(|p| p.centre == *at));
        let mesh = world.resource::<Assets<Mesh>>().get(mesh).unwrap();
        let targets = mesh.morph_targets().expect("morph targets");
        let vertices = mesh.count_vertices();
        assert_eq!(targets.len(), SWAY_TARGETS * vertices);
        let tips = targets
            .iter()
            .map(|t| t.position.length())
            .fold(0.0, f32::max);
        assert!((tips - GUST_TIP).abs() < 1e-5, "tips move {tips}");
        assert!(targets.iter().filter(|t| t.position == Vec3::ZERO).count() >= vertices / 4);
        // The wave lags by x: its second quadrature part (−D sin β) leans tips on either side
        // of a patch's centre opposite ways.
        wave.extend(
            targets[2 * vertices..3 * vertices]
                .iter()
                .map(|t| t.position)
                .filter(|p| p.length() > 0.5 * GUST_TIP),
        );
    }
    assert!(wave.iter().any(|p| p.x < 0.0) && wave.iter().any(|p| p.x > 0.0));
    let before: Vec<Vec<f32>> = patches.into_iter().map(|(_, w, _)| w).collect();
    assert!(before.iter().all(|w| w.len() == SWAY_TARGETS));
    assert!(
        before.iter().any(|w| *w != before[0]),
        "gusts roll across the field"
    );
    app.update();
    let world = app.world_mut();
    let after: Vec<Vec<f32>> = grass.iter(world).map(|(_, w, _)| values(w)).collect();
    assert_ne!(after, before, "the grass sways");
}

#[test]
fn textures_are_made_once_for_many_landscapes() {
    let mut app = landscape_app();
    app.world_mut().spawn(Landscape::default());
    app.update();
    let images = app.world().resource::<Assets<Image>>().len();
    app.world_mut().spawn(Landscape {
        seed: 2,
        sun: false,
        ..default()
    });
    app.update();
    assert_eq!(app.world().resource::<Assets<Image>>().len(), images);
    let world = app.world_mut();
    let mut suns = world.query::<&LandscapePart>();
    let n = suns
        .iter(world)
        .filter(|p| **p == LandscapePart::Sun)
        .count();
    assert_eq!(n, 1, "only the first landscape asked for a sun");
}
