//! Corpus tests of the roam kernels on the Moving AI maps and scenarios in
//! `../shared/corpus/grids` (paper III.G). Run with `cargo test -- --ignored`.
//!
//! The maze512-1-0 scenario has 11,960 rows; flat A* on all of them takes minutes in a debug
//! build, so the flat-A* test checks a fixed sample of it (every 25th row plus the last 10,
//! 488 rows, covering every length range) and every row of arena; `bench_roam` (release)
//! checks the flat A* against every row of every scenario, the maze's included. The hierarchy tests run
//! every row of every scenario except the maze, where they take every 5th row.

use std::path::{Path, PathBuf};

use bevy_walkthrough::roam::astar::AStar;
use bevy_walkthrough::roam::grid::{Grid, check_path};
use bevy_walkthrough::roam::hierarchy::{Hierarchy, HierarchyParams, PlanMode, Rule, classify};
use bevy_walkthrough::roam::movingai::{MovingAiMap, Scenario, parse_map, parse_scen, pick_map};
use bevy_walkthrough::roam::route::{LATTICE_BOUND, Scratch};
use bevy_walkthrough::roam::smoothing::{line_of_sight, string_pull};

use crate::corpus;

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn maps() -> Vec<(PathBuf, MovingAiMap)> {
    let files = corpus::files("grids/maps", |p| p.extension().is_some_and(|e| e == "map"));
    files
        .into_iter()
        .map(|p| {
            let map = parse_map(&read(&p)).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (p, map)
        })
        .collect()
}

/// Every scenario file with the map it belongs to (picked by size, then name).
fn pairs() -> Vec<(String, Grid, Vec<Scenario>)> {
    let maps = maps();
    let names: Vec<String> = maps.iter().map(|(p, _)| p.display().to_string()).collect();
    let sizes: Vec<(&str, u32, u32)> = maps
        .iter()
        .zip(&names)
        .map(|((_, m), n)| (n.as_str(), m.grid.width(), m.grid.height()))
        .collect();
    let scens = corpus::files("grids/scenarios", |p| {
        p.extension().is_some_and(|e| e == "scen")
    });
    scens
        .into_iter()
        .map(|p| {
            let rows = parse_scen(&read(&p)).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            let at =
                pick_map(&rows, &sizes).unwrap_or_else(|| panic!("no map for {}", p.display()));
            (p.display().to_string(), maps[at].1.grid.clone(), rows)
        })
        .collect()
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn every_scenario_pairs_with_the_right_map() {
    let maps = maps();
    assert_eq!(maps.len(), 6);
    let pairs = pairs();
    assert_eq!(pairs.len(), 6);
    for (scen, grid, rows) in &pairs {
        assert!(rows.iter().all(|r| r.fits(grid)), "{scen}");
        assert!(
            rows.iter()
                .all(|r| grid.is_free(r.start) && grid.is_free(r.goal)),
            "{scen}"
        );
    }
    // The bg512 file names the 216x224 bgmaps original; its rows are for the 512x512 map.
    let (_, bg, rows) = pairs.iter().find(|(s, ..)| s.contains("bg512")).unwrap();
    assert!(rows[0].map.contains("bgmaps"));
    let bg512 = &maps
        .iter()
        .find(|(p, _)| p.ends_with("bg512/AR0011SR.map"))
        .unwrap()
        .1
        .grid;
    assert_eq!(bg, bg512);
}

fn check_flat(grid: &Grid, rows: &[&Scenario], name: &str) {
    let mut astar = AStar::new();
    for row in rows {
        let path = astar
            .search(grid, row.start, row.goal)
            .path
            .unwrap_or_else(|| panic!("{name}: no path"));
        assert_eq!(check_path(grid, &path.cells), Ok(()));
        let error = (path.cost - row.optimal).abs();
        assert!(
            error < 1e-3,
            "{name} {row:?}: {} vs {}",
            path.cost,
            row.optimal
        );
    }
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn flat_astar_reproduces_the_arena_and_maze_optima() {
    let pairs = pairs();
    let (_, arena, rows) = pairs
        .iter()
        .find(|(s, ..)| s.ends_with("arena.map.scen"))
        .unwrap();
    check_flat(arena, &rows.iter().collect::<Vec<_>>(), "arena");
    let (_, maze, rows) = pairs
        .iter()
        .find(|(s, ..)| s.ends_with("maze512-1-0.map.scen"))
        .unwrap();
    let sample: Vec<&Scenario> = rows
        .iter()
        .enumerate()
        .filter(|(i, _)| i % 25 == 0 || *i + 10 >= rows.len())
        .map(|(_, r)| r)
        .collect();
    assert_eq!(sample.len(), 488);
    check_flat(maze, &sample, "maze512-1-0");
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn hierarchy_paths_are_legal_and_near_optimal_on_every_scenario() {
    for (name, grid, rows) in pairs() {
        let h = Hierarchy::build(grid.clone(), HierarchyParams::default()).unwrap();
        let step = if rows.len() > 5000 { 5 } else { 1 };
        // Optima written with 2 decimals (bg512) carry up to 0.005 of rounding.
        let cents = |x: f64| ((x * 100.0).round() - x * 100.0).abs() < 1e-6;
        let slack = if rows.iter().all(|r| cents(r.optimal)) {
            0.006
        } else {
            1e-3
        };
        let bound = match h.mode() {
            PlanMode::Lattice => LATTICE_BOUND,
            PlanMode::Exact | PlanMode::Table => 0.0,
        };
        let mut scratch = Scratch::default();
        let (mut total, mut count) = (0.0, 0);
        for row in rows.iter().step_by(step) {
            let route = h
                .plan(&mut scratch, row.start, row.goal)
                .unwrap_or_else(|| panic!("{name} {row:?}"));
            let cells = &route.path.cells;
            assert_eq!(check_path(&grid, cells), Ok(()), "{name} {row:?}");
            assert_eq!((cells[0], cells[cells.len() - 1]), (row.start, row.goal));
            let cost = route.path.cost;
            assert!(
                cost >= row.optimal - slack,
                "{name} {row:?}: shorter than optimal: {cost}"
            );
            assert!(
                cost <= row.optimal * (1.0 + bound) + slack,
                "{name} {row:?}: {cost}"
            );
            let pulled = string_pull(&grid, cells);
            assert!(
                pulled
                    .waypoints
                    .windows(2)
                    .all(|w| line_of_sight(&grid, w[0], w[1]))
            );
            total += cost / row.optimal.max(1.0) - 1.0;
            count += 1;
        }
        let mean = total / count as f64;
        assert!(mean < 0.01, "{name}: mean suboptimality {mean}");
    }
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn region_rules_follow_e_against_r_on_the_corpus() {
    for (_, map) in maps() {
        for r in [0.05, 0.2, 0.5] {
            let p = HierarchyParams {
                r,
                cache_nodes: 0,
                ..HierarchyParams::default()
            };
            let h = Hierarchy::build(map.grid.clone(), p).unwrap();
            for region in h.regions() {
                let rect = region.rect;
                let blocked = map.grid.blocked_in(rect) as f32 / rect.area() as f32;
                assert_eq!(region.obstacle_ratio, blocked);
                let side = rect.width().max(rect.height());
                assert_eq!(region.rule, classify(blocked, r, side, p.min_size));
                assert_eq!(region.rule == Rule::Straight, blocked == 0.0);
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Headless App tests of `RoamPlugin`: no corpus, no renderer.

use std::time::Duration;

use bevy::asset::AssetPlugin;
use bevy::image::ImagePlugin;
use bevy::mesh::MeshPlugin;
use bevy::picking::events::{Click, Pointer};
use bevy::picking::pointer::PointerButton;
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_walkthrough::lod::LodMember;
use bevy_walkthrough::roam::{
    Arrived, ClickToRoam, NoPath, PathFound, PathNotFound, Roam, RoamGround, RoamMap, RoamObstacle,
    RoamPlugin, RoamStats,
};

/// Everything the roam agents see, in order.
#[derive(Resource, Default)]
struct Log {
    found: Vec<PathFound>,
    not_found: Vec<PathNotFound>,
    arrived: Vec<Arrived>,
}

/// A window-less app with meshes, `RoamPlugin` and 60 fps of manual time; `clicks` also
/// registers picking's click messages, so that the click-to-roam system is added.
fn roam_app(clicks: bool) -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        TransformPlugin,
        AssetPlugin::default(),
        ImagePlugin::default(),
        MeshPlugin,
    ));
    if clicks {
        app.add_message::<Pointer<Click>>();
    }
    app.add_plugins(RoamPlugin)
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f32(
            1.0 / 60.0,
        )))
        .init_resource::<Log>()
        .add_observer(|e: On<PathFound>, mut log: ResMut<Log>| log.found.push(e.event().clone()))
        .add_observer(|e: On<PathNotFound>, mut log: ResMut<Log>| {
            log.not_found.push(e.event().clone())
        })
        .add_observer(|e: On<Arrived>, mut log: ResMut<Log>| log.arrived.push(e.event().clone()));
    app.finish();
    app.cleanup();
    app
}

fn spawn_mesh(app: &mut App, mesh: Mesh, at: Vec3, marker: impl Bundle) -> Entity {
    let handle = app.world_mut().resource_mut::<Assets<Mesh>>().add(mesh);
    app.world_mut()
        .spawn((Mesh3d(handle), Transform::from_translation(at), marker))
        .id()
}

/// A 20 × 20 floor centred on the origin.
fn floor(app: &mut App) -> Entity {
    let plane = Plane3d::default().mesh().size(20.0, 20.0).build();
    spawn_mesh(app, plane, Vec3::ZERO, RoamGround)
}

/// A wall 2 high and 0.5 thick, `length` long along Z, centred at `(x, z)`.
fn wall(app: &mut App, x: f32, z: f32, length: f32) -> Entity {
    let cuboid = Mesh::from(Cuboid::new(0.5, 2.0, length));
    spawn_mesh(app, cuboid, Vec3::new(x, 1.0, z), RoamObstacle)
}

/// What one walk looked like.
#[derive(Debug, Default)]
struct Walk {
    frames: usize,
    max_abs_z: f32,
    moving: usize,
    facing_travel: usize,
}

/// Updates until `agent` arrives, asserting every frame that it stands on a free cell of
/// the current grid (once there is one) and `ground_offset` above the ground; `each` runs
/// before each update.
fn walk(app: &mut App, agent: Entity, mut each: impl FnMut(&mut App, usize)) -> Walk {
    let mut w = Walk::default();
    let mut last = app.world().get::<Transform>(agent).unwrap().translation;
    // Frames spent waiting for the map build (off the main thread, slow in a loaded debug
    // build) are not bounded by a count but by a minute of wall time.
    let started = std::time::Instant::now();
    for frame in 0.. {
        if started.elapsed() > Duration::from_secs(60) {
            break;
        }
        each(app, frame);
        app.update();
        let world = app.world();
        let t = *world.get::<Transform>(agent).unwrap();
        let roam = *world.get::<Roam>(agent).unwrap();
        if let Some(layer) = world.resource::<RoamMap>().layer_for(roam.radius) {
            assert!(
                layer.is_free_at(t.translation),
                "frame {frame}: {} is in a blocked cell",
                t.translation
            );
        }
        // The floor is at y = 0; the entity's origin stays `ground_offset` above it.
        assert!(
            (t.translation.y - roam.ground_offset).abs() < 1e-4,
            "off the ground: {}",
            t.translation
        );
        let step = t.translation - last;
        if step.length() > 1e-4 {
            w.moving += 1;
            w.facing_travel += (t.forward().dot(step.normalize()) > 0.999) as usize;
        }
        (last, w.max_abs_z) = (t.translation, w.max_abs_z.max(t.translation.z.abs()));
        w.frames = frame;
        if !world.resource::<Log>().arrived.is_empty() {
            return w;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    panic!("never arrived: {w:?}");
}

#[test]
fn a_roam_entity_walks_around_a_wall_to_its_target_on_free_cells_only() {
    let mut app = roam_app(false);
    floor(&mut app);
    wall(&mut app, 0.0, 0.0, 12.0);
    let target = Vec3::new(5.0, 0.0, 0.0);
    let agent = app
        .world_mut()
        .spawn((
            Transform::from_xyz(-5.0, 0.0, 0.0),
            Roam::to(target).with_speed(3.0),
        ))
        .id();
    let w = walk(&mut app, agent, |_, _| {});
    let world = app.world();
    let end = world.get::<Transform>(agent).unwrap().translation;
    assert!(end.distance(target) < 1e-3, "stopped at {end}");
    // Around the end of the 12-long wall (|z| up to 6, plus the radius).
    assert!(w.max_abs_z > 6.0, "{w:?}");
    // About 2 × √(25 + 36) ≈ 15.6 long at 3 per second: 313 frames of walking and some.
    assert!((300..420).contains(&w.moving), "{w:?}");
    assert!(w.facing_travel * 100 >= w.moving * 95, "{w:?}");
    let log = world.resource::<Log>();
    assert_eq!(log.found.len(), 1);
    assert!(!log.found[0].replanned && log.found[0].waypoints < log.found[0].cells);
    assert_eq!(log.arrived[0].entity, agent);
    let stats = world.resource::<RoamStats>();
    let (who, plan) = stats.last_plan.unwrap();
    assert_eq!((who, plan.waypoints), (agent, log.found[0].waypoints));
    // The ends are 40 cells apart, less than `sync_plan_cells`: planned inline.
    assert!(!plan.off_thread && plan.cells > 40);
    assert_eq!(stats.map.full_builds, 1);
    assert_eq!((stats.map.width, stats.map.height), (80, 80));
    assert!(
        world
            .get::<bevy_walkthrough::roam::RoamPath>(agent)
            .is_none()
    );
}

#[test]
fn a_roaming_camera_walks_around_a_wall_at_eye_height() {
    let mut app = roam_app(false);
    floor(&mut app);
    wall(&mut app, 0.0, 0.0, 12.0);
    // The camera starts at eye height; its walk is checked against the grid of its radius.
    let target = Vec3::new(5.0, 0.0, 0.0);
    let camera = app
        .world_mut()
        .spawn((
            Camera3d::default(),
            Transform::from_xyz(-5.0, 1.6, 0.0),
            Roam::to(target)
                .with_speed(4.0)
                .with_radius(0.4)
                .with_ground_offset(1.6),
        ))
        .id();
    let w = walk(&mut app, camera, |_, _| {});
    let end = app.world().get::<Transform>(camera).unwrap().translation;
    assert!(
        end.distance(target + Vec3::Y * 1.6) < 1e-3,
        "stopped at {end}"
    );
    assert!(w.max_abs_z > 6.0, "around the wall: {w:?}");
    // It looks where it walks: −Z forward along the direction of travel, level.
    assert!(w.facing_travel * 100 >= w.moving * 95, "{w:?}");
    let forward = app.world().get::<Transform>(camera).unwrap().forward();
    assert!(forward.y.abs() < 1e-4, "looks level: {forward:?}");
}

#[test]
fn long_plans_run_off_the_main_thread() {
    let mut app = roam_app(false);
    floor(&mut app);
    wall(&mut app, 0.0, 2.0, 16.0);
    let target = Vec3::new(9.0, 0.0, 9.0);
    let agent = app
        .world_mut()
        .spawn((
            Transform::from_xyz(-9.0, 0.0, -9.0),
            Roam::to(target).with_speed(6.0),
        ))
        .id();
    walk(&mut app, agent, |_, _| {});
    let stats = app.world().resource::<RoamStats>();
    assert_eq!((stats.plans, stats.off_thread_plans), (1, 1));
    let end = app.world().get::<Transform>(agent).unwrap().translation;
    assert!(end.distance(target) < 1e-3);
}

#[test]
fn unreachable_and_off_map_targets_give_path_not_found() {
    let mut app = roam_app(false);
    floor(&mut app);
    // A closed pen around (5, 5): two walls along Z and two along X.
    wall(&mut app, 3.5, 5.0, 3.5);
    wall(&mut app, 6.5, 5.0, 3.5);
    let along_x = Mesh::from(Cuboid::new(3.5, 2.0, 0.5));
    spawn_mesh(
        &mut app,
        along_x.clone(),
        Vec3::new(5.0, 1.0, 3.5),
        RoamObstacle,
    );
    spawn_mesh(&mut app, along_x, Vec3::new(5.0, 1.0, 6.5), RoamObstacle);
    let start = Vec3::new(-5.0, 0.0, -5.0);
    let penned = app
        .world_mut()
        .spawn((
            Transform::from_translation(start),
            Roam::to(Vec3::new(5.0, 0.0, 5.0)),
        ))
        .id();
    let off = app
        .world_mut()
        .spawn((
            Transform::from_translation(start),
            Roam::to(Vec3::new(50.0, 0.0, 0.0)),
        ))
        .id();
    let started = std::time::Instant::now();
    while started.elapsed() < Duration::from_secs(60) {
        app.update();
        if app.world().resource::<Log>().not_found.len() >= 2 {
            break;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    for _ in 0..30 {
        app.update();
    }
    let world = app.world();
    let log = world.resource::<Log>();
    let reason = |e: Entity| {
        log.not_found
            .iter()
            .find(|n| n.entity == e)
            .map(|n| n.reason)
    };
    assert_eq!(reason(penned), Some(NoPath::Unreachable));
    assert_eq!(reason(off), Some(NoPath::TargetOffMap));
    // Reported once each (retried only when the map changes), and nobody moved.
    assert_eq!(log.not_found.len(), 2);
    assert!(log.found.is_empty());
    for e in [penned, off] {
        assert_eq!(world.get::<Transform>(e).unwrap().translation, start);
    }
}

#[test]
fn an_obstacle_moved_onto_the_path_makes_the_agent_replan_around_it() {
    let mut app = roam_app(false);
    floor(&mut app);
    // Parked out of the way, then moved across the path at x = 2 once the walk started.
    let blocker = wall(&mut app, 7.0, -5.0, 8.0);
    let target = Vec3::new(5.0, 0.0, 0.0);
    let agent = app
        .world_mut()
        .spawn((
            Transform::from_xyz(-5.0, 0.0, 0.0),
            Roam::to(target).with_speed(3.0),
        ))
        .id();
    let mut moved_at = None;
    let w = walk(&mut app, agent, |app, frame| {
        let walking = app.world().resource::<Log>().found.len() == 1;
        if moved_at.is_none() && walking && frame > 20 {
            moved_at = Some(frame);
            let mut t = app.world_mut().get_mut::<Transform>(blocker).unwrap();
            t.translation = Vec3::new(2.0, 1.0, 0.0);
        }
    });
    assert!(moved_at.is_some());
    let world = app.world();
    let end = world.get::<Transform>(agent).unwrap().translation;
    assert!(end.distance(target) < 1e-3);
    assert!(w.max_abs_z > 4.0, "went around the moved wall: {w:?}");
    let log = world.resource::<Log>();
    assert_eq!(log.found.len(), 2, "one plan and one re-plan");
    assert!(log.found[1].replanned);
    let stats = world.resource::<RoamStats>();
    assert_eq!(stats.replans, 1);
    // The move was handled by a local rebuild, not a second full build.
    assert_eq!(stats.map.full_builds, 1);
    assert!(stats.map.local_rebuilds >= 1);
}

#[test]
fn clicking_the_ground_sends_click_to_roam_entities_there() {
    let mut app = roam_app(true);
    let ground = floor(&mut app);
    let obstacle = wall(&mut app, 0.0, -8.0, 2.0);
    let follower = app
        .world_mut()
        .spawn((Transform::default(), Roam::idle(), ClickToRoam))
        .id();
    let bystander = app
        .world_mut()
        .spawn((Transform::default(), Roam::idle()))
        .id();
    let click = |entity: Entity, point: Vec3, button: PointerButton| {
        crate::app::click(entity, button, Some(point))
    };
    let point = Vec3::new(3.0, 0.0, -2.0);
    app.world_mut()
        .write_message(click(obstacle, Vec3::Y, PointerButton::Primary));
    app.world_mut()
        .write_message(click(ground, point, PointerButton::Secondary));
    app.update();
    assert_eq!(app.world().get::<Roam>(follower).unwrap().target, None);
    app.world_mut()
        .write_message(click(ground, point, PointerButton::Primary));
    app.update();
    assert_eq!(
        app.world().get::<Roam>(follower).unwrap().target,
        Some(point)
    );
    assert_eq!(app.world().get::<Roam>(bystander).unwrap().target, None);
}

#[test]
fn generated_lod_levels_under_an_obstacle_are_not_scanned_again() {
    let mut app = roam_app(false);
    floor(&mut app);
    let obstacle = wall(&mut app, 0.0, 0.0, 4.0);
    let built = |w: &mut World| w.resource::<RoamStats>().map.full_builds == 1;
    crate::app::run_until(&mut app, 3_000, built);
    let blocked = app.world().resource::<RoamStats>().map.blocked;
    // A LOD level is a child of the mesh it simplifies. This one is a second wall placed
    // apart, so that it would block cells of its own if the map read it.
    let cuboid = Mesh::from(Cuboid::new(0.5, 2.0, 4.0));
    let handle = app.world_mut().resource_mut::<Assets<Mesh>>().add(cuboid);
    app.world_mut().spawn((
        Mesh3d(handle),
        Transform::from_xyz(-6.0, 0.0, 6.0),
        LodMember { level: 1 },
        ChildOf(obstacle),
    ));
    for _ in 0..30 {
        app.update();
    }
    let world = app.world();
    let stats = &world.resource::<RoamStats>().map;
    assert_eq!((stats.full_builds, stats.local_rebuilds), (1, 0));
    assert_eq!(stats.blocked, blocked);
    let layer = world.resource::<RoamMap>().layer_for(0.3).expect("a layer");
    assert!(layer.is_free_at(Vec3::new(-6.0, 0.0, 6.0)));
}
