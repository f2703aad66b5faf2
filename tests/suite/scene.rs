//! Scene loading: `.3ds` files through the parser, the scene builder and the AssetServer.

use std::path::Path;

use bevy::prelude::*;
use bevy::world_serialization::WorldAssetRoot;
use bevy_walkthrough::scene::three_ds::{
    self, ObjectKind, SceneGraph, ThreeDsFile, Z_UP_TO_Y_UP, test_file::*,
};
use bevy_walkthrough::scene::{
    Fit, Placed, Placement, ThreeDs, ThreeDsAssetLabel, ThreeDsLoaderSettings,
};

use crate::app::{headless, run_until, temp_dir};
use crate::corpus;

fn png(path: &Path) {
    let img = image::RgbaImage::from_fn(4, 4, |x, y| {
        image::Rgba([(x * 60) as u8, (y * 60) as u8, 200, 255])
    });
    img.save(path).expect("write png");
}

fn textured_material(name: &str, map: &str) -> Vec<u8> {
    let map = chunk(
        0xA200,
        &cat(&[chunk(0x0030, &shorts(&[100])), chunk(0xA300, &cstr(map))]),
    );
    chunk(
        0xAFFF,
        &cat(&[
            chunk(0xA000, &cstr(name)),
            chunk(0xA020, &chunk(0x0011, &[255, 0, 0])),
            map,
        ]),
    )
}

fn named(world: &mut World, name: &str) -> Option<Entity> {
    let mut q = world.query::<(Entity, &Name)>();
    q.iter(world)
        .find(|(_, n)| n.as_str() == name)
        .map(|(e, _)| e)
}

fn material_of(world: &mut World, node: Entity) -> StandardMaterial {
    let child = world
        .entity(node)
        .get::<Children>()
        .expect("mesh node has children")[0];
    let handle = world
        .entity(child)
        .get::<MeshMaterial3d<StandardMaterial>>()
        .expect("primitive material")
        .0
        .clone();
    world
        .resource::<Assets<StandardMaterial>>()
        .get(&handle)
        .expect("material loaded")
        .clone()
}

#[test]
fn a_3ds_file_loads_and_spawns_like_gltf() {
    let dir = temp_dir("load_3ds");
    png(&dir.join("checker.png"));
    let bytes = file(
        &[
            textured_material("RED", "CHECKER.PNG"),
            cube_object("Cube", [2.0, 0.0, 0.0], "RED"),
        ],
        None,
    );
    std::fs::write(dir.join("box.3DS"), bytes).unwrap();
    let mut app = headless(&dir);
    let scene = app
        .world()
        .resource::<AssetServer>()
        .load(ThreeDsAssetLabel::Scene(0).from_asset("box.3DS"));
    app.world_mut().spawn(WorldAssetRoot(scene));
    run_until(&mut app, 500, |w| named(w, "Cube").is_some());

    let cube = named(app.world_mut(), "Cube").unwrap();
    let material = material_of(app.world_mut(), cube);
    let texture = material.base_color_texture.expect("diffuse map loaded");
    let path = app
        .world()
        .resource::<AssetServer>()
        .get_path(&texture)
        .expect("texture has a path");
    assert_eq!(
        path.path(),
        Path::new("checker.png"),
        "TEX name matched case-insensitively"
    );
    // A full-strength map shows the texture unmodulated.
    assert_eq!(material.base_color, Color::WHITE);

    let file: Handle<ThreeDs> = app.world().resource::<AssetServer>().load("box.3DS");
    run_until(&mut app, 200, |w| {
        w.resource::<Assets<ThreeDs>>().contains(&file)
    });
    let asset = app
        .world()
        .resource::<Assets<ThreeDs>>()
        .get(&file)
        .unwrap();
    assert_eq!(asset.material_names, vec!["RED".to_string()]);
    assert_eq!(asset.mesh_names, vec!["Cube".to_string()]);
    assert!(asset.warnings.is_empty(), "{:?}", asset.warnings);
    assert!(asset.textures[0].resolved.is_some());
}

#[test]
fn missing_textures_warn_and_show_a_checkerboard() {
    let dir = temp_dir("missing_texture");
    let bytes = file(
        &[
            textured_material("RED", "NOPE.PNG"),
            cube_object("Cube", [0.0; 3], "RED"),
        ],
        None,
    );
    std::fs::write(dir.join("box.3ds"), bytes).unwrap();
    let mut app = headless(&dir);
    let file: Handle<ThreeDs> = app.world().resource::<AssetServer>().load("box.3ds");
    run_until(&mut app, 200, |w| {
        w.resource::<Assets<ThreeDs>>().contains(&file)
    });
    let asset = app
        .world()
        .resource::<Assets<ThreeDs>>()
        .get(&file)
        .unwrap();
    assert!(
        asset
            .warnings
            .iter()
            .any(|w| w.contains("NOPE.PNG") && w.contains("checkerboard")),
        "{:?}",
        asset.warnings
    );
    let material = app
        .world()
        .resource::<Assets<StandardMaterial>>()
        .get(&asset.materials[0])
        .unwrap();
    let texture = material.base_color_texture.clone().unwrap();
    let path = app
        .world()
        .resource::<AssetServer>()
        .get_path(&texture)
        .unwrap();
    assert_eq!(path.label(), Some("MissingTexture"));
}

#[test]
fn a_broken_file_fails_to_load_with_an_error() {
    let dir = temp_dir("broken_3ds");
    std::fs::write(dir.join("empty.3ds"), []).unwrap();
    let mut app = headless(&dir);
    let file: Handle<ThreeDs> = app.world().resource::<AssetServer>().load("empty.3ds");
    run_until(&mut app, 200, |w| {
        w.resource::<AssetServer>().load_state(&file).is_failed()
    });
    let state = app.world().resource::<AssetServer>().load_state(&file);
    let bevy::asset::LoadState::Failed(err) = state else {
        unreachable!()
    };
    assert!(err.to_string().contains("empty"), "{err}");
}

#[test]
fn instances_share_meshes_and_are_placed_by_their_bounds() {
    let dir = temp_dir("placement");
    let bytes = file(
        &[
            material("GREY", [128, 128, 128]),
            cube_object("Box", [0.0; 3], "GREY"),
        ],
        None,
    );
    std::fs::write(dir.join("box.3ds"), bytes).unwrap();
    let mut app = headless(&dir);
    let scene = app
        .world()
        .resource::<AssetServer>()
        .load(ThreeDsAssetLabel::Scene(0).from_asset("box.3ds"));
    let a = app
        .world_mut()
        .spawn((
            WorldAssetRoot(scene.clone()),
            Placement::new(Fit::Height(2.0)).at(Vec3::new(5.0, 0.0, 0.0)),
        ))
        .id();
    let b = app
        .world_mut()
        .spawn((
            WorldAssetRoot(scene),
            Placement::new(Fit::Within(Vec3::splat(0.5))),
        ))
        .id();
    run_until(&mut app, 500, |w| {
        w.entity(a).contains::<Placed>() && w.entity(b).contains::<Placed>()
    });
    app.update();

    let world = app.world_mut();
    let mut meshes = world.query::<(Entity, &Mesh3d, &GlobalTransform)>();
    let mut handles = Vec::new();
    let mut bounds_of = |root: Entity, world: &World| {
        let mut lo = Vec3::splat(f32::MAX);
        let mut hi = Vec3::splat(f32::MIN);
        for (entity, mesh3d, global) in meshes.iter(world) {
            if !descends_from(world, entity, root) {
                continue;
            }
            handles.push(mesh3d.0.id());
            let mesh = world.resource::<Assets<Mesh>>().get(&mesh3d.0).unwrap();
            for p in mesh
                .attribute(Mesh::ATTRIBUTE_POSITION)
                .unwrap()
                .as_float3()
                .unwrap()
            {
                let q = global.transform_point(Vec3::from_array(*p));
                lo = lo.min(q);
                hi = hi.max(q);
            }
        }
        (lo, hi)
    };
    let (lo, hi) = bounds_of(a, world);
    assert!(
        (hi.y - lo.y - 2.0).abs() < 1e-4,
        "fitted to 2 tall: {lo} {hi}"
    );
    assert!(lo.y.abs() < 1e-4, "stands on the position");
    assert!(((lo.x + hi.x) * 0.5 - 5.0).abs() < 1e-4, "centred on x = 5");
    let (lo, hi) = bounds_of(b, world);
    assert!(
        ((hi - lo).max_element() - 0.5).abs() < 1e-4,
        "fits in 0.5: {lo} {hi}"
    );
    handles.sort();
    handles.dedup();
    assert_eq!(handles.len(), 1, "both instances draw the same mesh asset");
}

fn descends_from(world: &World, mut entity: Entity, root: Entity) -> bool {
    loop {
        if entity == root {
            return true;
        }
        match world.entity(entity).get::<ChildOf>() {
            Some(parent) => entity = parent.parent(),
            None => return false,
        }
    }
}

/// An object node with two position keys 30 frames apart.
fn moving_cube_file() -> Vec<u8> {
    let mut hdr = cstr("Cube");
    hdr.extend(shorts(&[0x4000, 0, 0xFFFF]));
    let mut track = shorts(&[0]);
    track.extend([0u8; 8]);
    track.extend(2u32.to_le_bytes());
    for (frame, x) in [(0u32, 0.0f32), (30, 3.0)] {
        track.extend(frame.to_le_bytes());
        track.extend(shorts(&[0]));
        track.extend(floats(&[x, 0.0, 0.0]));
    }
    let node = chunk(
        0xB002,
        &cat(&[
            chunk(0xB030, &shorts(&[0])),
            chunk(0xB010, &hdr),
            chunk(0xB020, &track),
        ]),
    );
    file(
        &[
            material("RED", [255, 0, 0]),
            cube_object("Cube", [0.0; 3], "RED"),
        ],
        Some(node),
    )
}

#[test]
fn keyframer_tracks_play_as_an_animation_clip() {
    let dir = temp_dir("animation");
    std::fs::write(dir.join("moving.3ds"), moving_cube_file()).unwrap();
    let mut app = headless(&dir);
    let scene = app
        .world()
        .resource::<AssetServer>()
        .load_builder()
        .with_settings(|s: &mut ThreeDsLoaderSettings| s.autoplay = true)
        .load(ThreeDsAssetLabel::Scene(0).from_asset("moving.3ds"));
    app.world_mut().spawn(WorldAssetRoot(scene));
    run_until(&mut app, 500, |w| named(w, "Cube").is_some());
    let cube = named(app.world_mut(), "Cube").unwrap();
    assert_eq!(
        app.world()
            .entity(cube)
            .get::<Transform>()
            .unwrap()
            .translation
            .x,
        0.0
    );
    // Half a second at 30 frames per second is frame 15: halfway between the keys.
    for _ in 0..30 {
        app.update();
    }
    let x = app
        .world()
        .entity(cube)
        .get::<Transform>()
        .unwrap()
        .translation
        .x;
    assert!(
        x > 0.5 && x < 2.5,
        "the node moves along its track: x = {x}"
    );
}

// ---------------------------------------------------------------- corpus suite

/// The valid corpus files: every `.3ds` (any case) and the extension-less
/// `testFormatDetection`, outside `invalid/`.
fn corpus_3ds_files() -> Vec<std::path::PathBuf> {
    corpus::files("3ds", |p| {
        let name = p
            .file_name()
            .unwrap()
            .to_string_lossy()
            .to_ascii_lowercase();
        let invalid = p.parent().is_some_and(|d| d.ends_with("invalid"));
        !invalid && (name.ends_with(".3ds") || name == "testformatdetection")
    })
}

/// Counts objects, faces and material names by a walk that shares no code with the parser.
fn independent_walk(bytes: &[u8]) -> (usize, usize, Vec<String>) {
    fn walk(d: &[u8], mut pos: usize, end: usize, out: &mut (usize, usize, Vec<String>)) {
        while pos + 6 <= end {
            let id = u16::from_le_bytes([d[pos], d[pos + 1]]);
            let len = u32::from_le_bytes([d[pos + 2], d[pos + 3], d[pos + 4], d[pos + 5]]) as usize;
            let body = pos + 6;
            let stop = (pos + len).min(end);
            match id {
                0x4D4D | 0x3D3D | 0x4100 | 0xAFFF => walk(d, body, stop, out),
                0x4000 => {
                    out.0 += 1;
                    let nul = d[body..stop].iter().position(|&b| b == 0).unwrap();
                    walk(d, body + nul + 1, stop, out);
                }
                0x4120 => out.1 += usize::from(u16::from_le_bytes([d[body], d[body + 1]])),
                0xA000 => {
                    let nul = d[body..stop].iter().position(|&b| b == 0).unwrap();
                    out.2
                        .push(String::from_utf8_lossy(&d[body..body + nul]).into_owned());
                }
                _ => {}
            }
            pos += len.max(6);
        }
    }
    let mut out = (0, 0, Vec::new());
    walk(bytes, 0, bytes.len(), &mut out);
    out
}

fn raw_bounds(file: &ThreeDsFile) -> Option<(Vec3, Vec3)> {
    let mut it = file.meshes().flat_map(|(_, m)| m.vertices.iter().copied());
    let first = it.next()?;
    Some(it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn every_corpus_file_parses_and_matches_an_independent_walk() {
    let files = corpus_3ds_files();
    // 12 top-level files, testFormatDetection and 12 in UVTransformTest/.
    assert_eq!(files.len(), 25, "{files:?}");
    for path in files {
        let bytes = std::fs::read(&path).unwrap();
        let parsed = three_ds::parse(&bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let (objects, faces, materials) = independent_walk(&bytes);
        assert_eq!(parsed.objects.len(), objects, "{}", path.display());
        assert_eq!(parsed.face_count(), faces, "{}", path.display());
        let names: Vec<String> = parsed.materials.iter().map(|m| m.name.clone()).collect();
        assert_eq!(names, materials, "{}", path.display());
        assert!(
            parsed.warnings.is_empty(),
            "{}: {:?}",
            path.display(),
            parsed.warnings
        );
        let scene = SceneGraph::build(&parsed, 0.0);
        let drawn: usize = scene
            .meshes
            .iter()
            .flat_map(|m| &m.primitives)
            .map(|p| p.mesh.triangle_count())
            .sum();
        assert_eq!(drawn, faces, "{}: every face is drawn once", path.display());
    }
    let empty = std::fs::read(corpus::path("3ds/invalid/empty.3ds")).unwrap();
    assert_eq!(three_ds::parse(&empty), Err(three_ds::ThreeDsError::Empty));
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn files_without_a_keyframer_keep_their_raw_bounds() {
    let mut checked = 0;
    for path in corpus_3ds_files() {
        let parsed = three_ds::parse(&std::fs::read(&path).unwrap()).unwrap();
        if parsed.keyframer.is_some() {
            continue;
        }
        let (lo, hi) = raw_bounds(&parsed).unwrap();
        let to_y_up = Mat4::from_quat(Z_UP_TO_Y_UP);
        let (a, b) = (to_y_up.transform_point3(lo), to_y_up.transform_point3(hi));
        let (raw_lo, raw_hi) = (a.min(b), a.max(b));
        let (scene_lo, scene_hi) = SceneGraph::build(&parsed, 0.0).bounds(to_y_up).unwrap();
        let tol = 1e-4 * (1.0 + (raw_hi - raw_lo).length());
        assert!(
            scene_lo.abs_diff_eq(raw_lo, tol) && scene_hi.abs_diff_eq(raw_hi, tol),
            "{}",
            path.display()
        );
        checked += 1;
    }
    assert!(checked >= 1, "fels.3ds has no keyframer");
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn the_keyframer_puts_every_mesh_back_where_the_file_stored_it() {
    // 3ds Max saves vertices and mesh matrices at the file's current frame; evaluating the
    // node hierarchy, pivots and tracks at that frame must reproduce them.
    let mut checked = 0;
    for path in corpus_3ds_files() {
        let parsed = three_ds::parse(&std::fs::read(&path).unwrap()).unwrap();
        let Some(kf) = &parsed.keyframer else {
            continue;
        };
        let frame = kf.current_frame() as f32;
        let scene = SceneGraph::build(&parsed, frame);
        let worlds = scene.world_matrices();
        for (node, world) in scene.nodes.iter().zip(&worlds) {
            let three_ds::NodeContent::Mesh { mesh, pivot } = node.content else {
                continue;
            };
            let stored = parsed.meshes().nth(mesh).unwrap().1;
            let placed = *world * Mat4::from_translation(-pivot);
            let prim = &scene.meshes[mesh];
            // Every drawn vertex lands on a stored vertex.
            let scale = 1.0
                + stored
                    .vertices
                    .iter()
                    .map(|v| v.length())
                    .fold(0.0, f32::max);
            for p in prim.primitives.iter().flat_map(|p| &p.mesh.positions) {
                let q = placed.transform_point3(*p);
                let nearest = stored
                    .vertices
                    .iter()
                    .map(|v| v.distance(q))
                    .fold(f32::MAX, f32::min);
                assert!(
                    nearest < 1e-4 * scale,
                    "{} node {}: {q} is {nearest} from the stored vertices",
                    path.display(),
                    node.name
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 20, "mesh nodes checked: {checked}");
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn keyframer_hierarchy_and_pivots_are_read() {
    let parsed = three_ds::parse(
        &std::fs::read(corpus::path("3ds/CameraRollAnimWithChildObject.3ds")).unwrap(),
    )
    .unwrap();
    let scene = SceneGraph::build(&parsed, 0.0);
    let index = |name: &str| scene.nodes.iter().position(|n| n.name == name).unwrap();
    let (camera, child) = (index("Camera01"), index("Box02"));
    assert_eq!(
        scene.nodes[child].parent,
        Some(camera),
        "Box02 is linked to the camera"
    );
    assert!(matches!(
        scene.nodes[camera].content,
        three_ds::NodeContent::Camera { .. }
    ));
    assert!(scene.nodes.iter().any(|n| n.name == "Camera01.Target"));
    assert!(scene.animation.is_some(), "Box02 and the target move");
    // The spot light of pyramob looks at its target.
    let parsed = three_ds::parse(&std::fs::read(corpus::path("3ds/pyramob.3DS")).unwrap()).unwrap();
    let lights = parsed
        .objects
        .iter()
        .filter(|o| matches!(o.kind, ObjectKind::Light(_)))
        .count();
    assert_eq!(lights, 3);
    let scene = SceneGraph::build(&parsed, 0.0);
    let worlds = scene.world_matrices();
    let spot = scene.nodes.iter().position(|n| n.name == "Spot01").unwrap();
    let target = scene
        .nodes
        .iter()
        .position(|n| n.name == "Spot01.Target")
        .unwrap();
    let forward = -worlds[spot].z_axis.truncate();
    let to_target = (worlds[target].w_axis - worlds[spot].w_axis)
        .truncate()
        .normalize();
    assert!(
        forward.normalize().dot(to_target) > 0.9999,
        "spot points at its target"
    );
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn corpus_prefixes_and_bit_flips_never_panic() {
    for path in corpus_3ds_files() {
        let bytes = std::fs::read(&path).unwrap();
        // Every prefix of small files; of big ones, the first 4 KiB and 4096 spread cuts.
        let cuts: Vec<usize> = if bytes.len() <= 40_000 {
            (0..bytes.len()).collect()
        } else {
            (0..4096)
                .chain((0..4096).map(|i| i * bytes.len() / 4096))
                .collect()
        };
        for &len in &cuts {
            if let Ok(file) = three_ds::parse(&bytes[..len])
                && len % 97 == 0
            {
                let _ = SceneGraph::build(&file, 0.0);
            }
        }
        let mut state = 0x9E37_79B9_7F4A_7C15u64 ^ bytes.len() as u64;
        for _ in 0..300 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let mut damaged = bytes.clone();
            for k in 0..4 {
                let bit = ((state >> (k * 16)) % (damaged.len() as u64 * 8)) as usize;
                damaged[bit / 8] ^= 1 << (bit % 8);
            }
            if let Ok(file) = three_ds::parse(&damaged) {
                let _ = SceneGraph::build(&file, 0.0);
            }
        }
    }
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn corpus_files_load_and_spawn_through_the_asset_server() {
    let dir = corpus::path("3ds");
    let mut app = headless(&dir);
    let names = [
        "test1.3ds",
        "cube_with_diffuse_texture.3DS",
        "cubes_with_alpha.3DS",
        "UVTransformTest/UVTransform_ScaleUV2x_Rotate45.3DS",
        "mar_rifle.3ds",
        "RotatingCube.3DS",
        "pyramob.3DS",
    ];
    let handles: Vec<Handle<ThreeDs>> = names
        .iter()
        .map(|n| app.world().resource::<AssetServer>().load(*n))
        .collect();
    run_until(&mut app, 2000, |w| {
        handles
            .iter()
            .all(|h| w.resource::<Assets<ThreeDs>>().contains(h))
    });
    let assets = app.world().resource::<Assets<ThreeDs>>();
    let resolved = |i: usize| -> Vec<Option<String>> {
        assets
            .get(&handles[i])
            .unwrap()
            .textures
            .iter()
            .map(|t| {
                t.resolved
                    .as_ref()
                    .map(|p| p.path().to_string_lossy().into_owned())
            })
            .collect()
    };
    assert_eq!(
        resolved(0),
        vec![
            Some("IMAGE1.jpg".into()),
            Some("CWALL02.jpg".into()),
            Some("IMAGE2.jpg".into())
        ]
    );
    assert_eq!(resolved(1), vec![Some("test.png".into())]);
    assert_eq!(
        resolved(2),
        vec![None],
        "BERETTA_.JPG is missing everywhere"
    );
    assert_eq!(
        resolved(3),
        vec![Some("UVTransformTest/UVTransformTestImg.png".into())],
        "8.3 name UVTRANSF.PNG"
    );
    assert_eq!(resolved(4), vec![Some("m_rifl.bmp".into())]);
    assert!(
        assets.get(&handles[5]).unwrap().animation.is_some(),
        "RotatingCube rotates"
    );
    assert_eq!(resolved(6), vec![None], "REFMAP.GIF is missing");
    // Spawn one of them and check its materials reached the entities.
    let scene = app
        .world()
        .resource::<AssetServer>()
        .load(ThreeDsAssetLabel::Scene(0).from_asset("test1.3ds"));
    app.world_mut().spawn(WorldAssetRoot(scene));
    run_until(&mut app, 500, |w| named(w, "Box10").is_some());
    let box10 = named(app.world_mut(), "Box10").unwrap();
    assert!(
        material_of(app.world_mut(), box10)
            .base_color_texture
            .is_some()
    );
}
