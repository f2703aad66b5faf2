//! The whole city pipeline (paper III.B) on a synthetic shapefile and on nyc-buildings:
//! read → place in ENU → rules → extrude, streamed building by building.

use bevy_walkthrough::gis::city::{CityOptions, for_each_building};
use bevy_walkthrough::gis::crs::{Crs, Geodetic};
use bevy_walkthrough::gis::extrude::centroid;
use bevy_walkthrough::gis::read::{Shapefile, polygon_area};
use bevy_walkthrough::gis::rules::Rules;
use bevy_walkthrough::gis::synthetic;
use bevy_walkthrough::gis::{Footprint, Value};

use crate::app::temp_dir;

/// A transverse Mercator centred on the synthetic city's origin (true scale there).
const LOCAL_TM: &str =
    "+proj=tmerc +lat_0=57.7 +lon_0=11.97 +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m";

/// A rule file shipped in `assets/rules/`.
fn shipped_rules(name: &str) -> Rules {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/rules")
        .join(format!("{name}.rules.ron"));
    Rules::from_ron(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

fn heights_in_metres() -> Rules {
    Rules::from_ron(r#"(height: (field: "height", unit: Metre), storeys: "storeys")"#).unwrap()
}

#[test]
fn a_synthetic_city_streams_into_closed_buildings_of_the_right_volume_and_place() {
    let dir = temp_dir("gis_city_synthetic");
    let path = dir.join("city.shp");
    let n = 96;
    synthetic::write_shapefile(&path, synthetic::footprints(n, 5)).unwrap();
    let expected: Vec<Footprint> = synthetic::footprints(n, 5).collect();
    let mut file = Shapefile::open(&path).unwrap();
    assert_eq!(
        shipped_rules("synthetic").height,
        heights_in_metres().height
    );
    let options = CityOptions {
        rules: heights_in_metres(),
        crs: Some(Crs::from_proj(LOCAL_TM).unwrap()),
        // The projection's own origin, so ENU metres and projected metres nearly agree.
        origin: Some(Geodetic::new(11.97, 57.7, 0.0)),
        floor: true,
    };
    let mut seen = 0;
    let (frame, report) = for_each_building(&mut file, &options, &|_| None, |b| {
        let source = &expected[b.record];
        let height = source
            .attributes
            .get("height")
            .and_then(Value::as_f64)
            .unwrap();
        let area = polygon_area(&source.polygons[0]);
        let summary = &b.summaries[0];
        // Volume of a flat-roofed prism: footprint area × height (the TM is true to scale
        // at the origin, so areas agree to well under a millimetre per metre).
        assert!(
            (summary.volume / (area * height) - 1.0).abs() < 1e-5,
            "record {}",
            b.record
        );
        assert!((summary.cap_area / area - 1.0).abs() < 1e-5);
        // The anchor is the footprint's centroid, placed in ENU within a centimetre.
        let c = centroid(&source.polygons[0]).unwrap();
        assert!(
            (b.anchor.truncate() - c).length() < 0.01,
            "record {}",
            b.record
        );
        assert!(b.mesh.validate().is_ok());
        seen += 1;
    })
    .unwrap();
    assert_eq!(
        (seen, report.built, report.unreadable, report.extrude_failed),
        (n, n, 0, 0)
    );
    assert_eq!(report.heights, [n, 0, 0], "every height from the field");
    assert_eq!(frame.origin(), Geodetic::new(11.97, 57.7, 0.0));
}

#[test]
fn a_shapefile_without_prj_needs_a_crs() {
    let dir = temp_dir("gis_city_no_prj");
    let path = dir.join("city.shp");
    synthetic::write_shapefile(&path, synthetic::footprints(3, 1)).unwrap();
    let mut file = Shapefile::open(&path).unwrap();
    let err = for_each_building(&mut file, &CityOptions::default(), &|_| None, |_| {}).unwrap_err();
    assert!(err.to_string().contains("has no .prj"), "{err}");
}

#[test]
#[ignore = "corpus"]
fn nyc_buildings_extrude_to_prisms_of_cap_area_times_height() {
    let path = crate::corpus::path("gis/nyc-buildings/buildings.shp");
    let mut file = Shapefile::open(&path).unwrap();
    let options = CityOptions {
        rules: shipped_rules("nyc"),
        floor: true,
        ..Default::default()
    };
    let (mut volume, mut expected) = (0.0, 0.0);
    let (_, report) = for_each_building(&mut file, &options, &|_| None, |b| {
        for s in &b.summaries {
            volume += s.volume;
            expected += s.cap_area * (b.decision.top - b.decision.base);
        }
    })
    .unwrap();
    assert!(
        (volume / expected - 1.0).abs() < 1e-6,
        "{volume} vs {expected}"
    );
    assert_eq!(report.skipped_by_rule, 1, "the one `ground` record");
    assert!(report.built >= 640, "{report:?}");
}

#[test]
fn a_shapefile_loads_as_a_city_scene_of_obstacles_on_roamable_ground() {
    use bevy::picking::events::{Click, Pointer};
    use bevy::prelude::*;
    use bevy::world_serialization::WorldAssetRoot;
    use bevy_walkthrough::gis::{BuildingInfo, City, GisPlugin, ShapefileLoaderSettings};
    use bevy_walkthrough::roam::{RoamGround, RoamMap, RoamObstacle, RoamPlugin};

    let dir = temp_dir("gis_city_in_app");
    let n = 48;
    synthetic::write_shapefile(&dir.join("city.shp"), synthetic::footprints(n, 9)).unwrap();
    std::fs::write(
        dir.join("city.rules.ron"),
        r#"(height: (field: "height", unit: Metre),
            classes: [(name: "tall", when: [AtLeast(field: "height", value: 30.0)],
                       style: (color: (0.6, 0.7, 0.9, 1.0), texture: "facade.png"))])"#,
    )
    .unwrap();
    let facade =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/textures/facade.png");
    std::fs::copy(facade, dir.join("facade.png")).unwrap();
    // Click messages before GisPlugin, as Bevy's picking would add them: selection is on.
    let clicks = |app: &mut App| {
        app.add_message::<Pointer<Click>>();
    };
    let mut app = crate::app::headless_with(&dir, (clicks, GisPlugin, RoamPlugin));
    let server = app.world().resource::<AssetServer>().clone();
    let city: Handle<City> = server
        .load_builder()
        .with_settings(|s: &mut ShapefileLoaderSettings| {
            s.rules = Some("city.rules.ron".into());
            s.crs = Some(LOCAL_TM.into());
            s.ground = true;
        })
        .load("city.shp");
    crate::app::run_until(&mut app, 600, |w| {
        w.resource::<Assets<City>>().contains(&city)
    });
    let scene = app
        .world()
        .resource::<Assets<City>>()
        .get(&city)
        .unwrap()
        .scene
        .clone();
    {
        let c = app.world().resource::<Assets<City>>().get(&city).unwrap();
        // A facade building has a second mesh, its roof.
        let tall = synthetic::footprints(n, 9)
            .filter(|f| f.attributes.get("height").and_then(Value::as_f64) >= Some(30.0))
            .count();
        assert_eq!((c.report.built, c.meshes.len()), (n, n + tall));
    }
    app.world_mut().spawn(WorldAssetRoot(scene));
    let built = |w: &mut World| w.query::<&BuildingInfo>().iter(w).count();
    crate::app::run_until(&mut app, 600, |w| built(w) == n);
    let world = app.world_mut();
    let expected: Vec<Footprint> = synthetic::footprints(n, 9).collect();
    let mut buildings = world.query_filtered::<&BuildingInfo, With<RoamObstacle>>();
    let mut tall = 0;
    for info in buildings.iter(world) {
        let height = expected[info.record]
            .attributes
            .get("height")
            .and_then(Value::as_f64)
            .unwrap();
        assert!((f64::from(info.heights.y - info.heights.x) - height).abs() < 1e-4);
        assert_eq!(
            info.class == "tall",
            height >= 30.0,
            "record {}",
            info.record
        );
        tall += usize::from(info.class == "tall");
    }
    assert!(tall > 0 && tall < n);
    check_facades(world, tall);
    check_selection(&mut app);
    let world = app.world_mut();
    assert_eq!(
        world
            .query_filtered::<(), With<RoamGround>>()
            .iter(world)
            .count(),
        1
    );
    // The roam map rasterises the city: its streets are walkable, its buildings blocked.
    crate::app::run_until(&mut app, 2000, |w| {
        !w.resource::<RoamMap>().layers().is_empty()
    });
    let map = app.world().resource::<RoamMap>();
    let blocked = map.stats().blocked;
    assert!(blocked > 0 && blocked < map.stats().width as usize * map.stats().height as usize);
}

/// Buildings of a class with a facade texture: walls (vertical faces only) with the textured
/// material, roofs (upward faces) plain on a child; the others one plain mesh of both.
fn check_facades(world: &mut bevy::prelude::World, textured: usize) {
    use bevy::prelude::*;
    use bevy_walkthrough::gis::BuildingInfo;
    use bevy_walkthrough::mesh::mesh_data;

    let mut buildings = world.query::<(
        &BuildingInfo,
        &Mesh3d,
        &MeshMaterial3d<StandardMaterial>,
        Option<&Children>,
    )>();
    let mut parts = Vec::new();
    for (info, mesh, material, children) in buildings.iter(world) {
        let roof = children.and_then(|c| c.first().copied());
        parts.push((info.class.clone(), mesh.0.clone(), material.0.clone(), roof));
    }
    let (meshes, materials, images) = (
        world.resource::<Assets<Mesh>>(),
        world.resource::<Assets<StandardMaterial>>(),
        world.resource::<Assets<Image>>(),
    );
    let normals_y = |h: &Handle<Mesh>| -> Vec<f32> {
        let m = mesh_data(meshes.get(h).unwrap()).unwrap();
        m.normals.iter().map(|n| n.y).collect()
    };
    let mut seen = 0;
    for (class, mesh, material, roof) in parts {
        let texture = materials.get(&material).unwrap().base_color_texture.clone();
        let textured_material = texture.is_some();
        if let Some(texture) = texture {
            // The 128 px facade, mipmapped down to 1 px.
            let image = images
                .get(&texture)
                .expect("the facade image is a sub-asset");
            assert_eq!(image.texture_descriptor.mip_level_count, 8);
        }
        let ys = normals_y(&mesh);
        if class == "tall" {
            seen += 1;
            assert!(textured_material, "a facade class has a textured material");
            assert!(ys.iter().all(|y| y.abs() < 1e-4), "walls only");
            let roof = world.get::<Mesh3d>(roof.expect("a roof child")).unwrap();
            let roof_ys = normals_y(&roof.0);
            assert!(
                !roof_ys.is_empty() && roof_ys.iter().all(|y| *y > 0.5),
                "roofs only"
            );
        } else {
            assert!(!textured_material && roof.is_none());
            assert!(ys.iter().any(|y| y.abs() < 1e-4) && ys.iter().any(|y| *y > 0.5));
        }
    }
    assert_eq!(seen, textured);
}

/// A primary click on a facade building's roof (its child) selects the building; a secondary
/// click on another building keeps that selection, a primary one moves it.
fn check_selection(app: &mut bevy::prelude::App) {
    use bevy::picking::pointer::PointerButton;
    use bevy::prelude::*;
    use bevy_walkthrough::gis::{BuildingInfo, SelectedBuilding};

    let click = |entity: Entity, button: PointerButton| crate::app::click(entity, button, None);
    let world = app.world_mut();
    let mut buildings = world.query::<(Entity, &BuildingInfo, Option<&Children>)>();
    let (mut facade, mut plain) = (None, None);
    for (e, info, children) in buildings.iter(world) {
        match children.and_then(|c| c.first().copied()) {
            Some(roof) if info.class == "tall" => facade = Some((e, roof)),
            None => plain = Some(e),
            _ => {}
        }
    }
    let ((building, roof), other) = (facade.unwrap(), plain.unwrap());
    let selected = |app: &App| app.world().resource::<SelectedBuilding>().0;
    app.world_mut()
        .write_message(click(roof, PointerButton::Primary));
    app.update();
    assert_eq!(selected(app), Some(building), "the roof's building");
    app.world_mut()
        .write_message(click(other, PointerButton::Secondary));
    app.update();
    assert_eq!(selected(app), Some(building));
    app.world_mut()
        .write_message(click(other, PointerButton::Primary));
    app.update();
    assert_eq!(selected(app), Some(other));
}
