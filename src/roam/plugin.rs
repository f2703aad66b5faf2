//! [`RoamPlugin`]: the nav map, planning, path following, debug gizmos and click-to-roam.

use bevy::gizmos::config::GizmoConfigStore;
use bevy::picking::events::{Click, Pointer, Press};
use bevy::prelude::*;

use super::agent::{self, Roam, RoamPath, RoamStats};
use super::click::{self, ClickToRoam};
use super::debug::{self, RoamDebugSettings};
use super::hierarchy::HierarchyParams;
use super::map::{self, RoamGround, RoamMap, RoamObstacle};

// Kernel types held by the adapter's components and resources, reflected as opaque values
// (core/ stays free of Bevy).
bevy::reflect::impl_reflect_opaque!(
    (in bevy_walkthrough::roam::hierarchy)
    crate::roam::hierarchy::HierarchyParams(Debug, Clone, PartialEq, Default)
);
bevy::reflect::impl_reflect_opaque!(
    (in bevy_walkthrough::roam::hierarchy)
    crate::roam::hierarchy::PlanMode(Debug, Clone, PartialEq, Hash)
);

/// Roaming (paper III.G): a `Roam` entity walks to its target around every obstacle.
///
/// Mark walkable meshes (or any ancestor of them, such as a scene root) with [`RoamGround`]
/// and obstacles with [`RoamObstacle`]; the nav map is rasterised from their world-space
/// triangles off the main thread. Then give any entity a [`Roam`].
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_walkthrough::prelude::*;
///
/// fn spawn(mut commands: Commands, mut meshes: ResMut<Assets<Mesh>>) {
///     commands.spawn((Mesh3d(meshes.add(Plane3d::default().mesh().size(20.0, 20.0))), RoamGround));
///     commands.spawn((
///         Mesh3d(meshes.add(Cuboid::new(0.5, 2.0, 12.0))),
///         Transform::from_xyz(0.0, 1.0, 0.0),
///         RoamObstacle,
///     ));
///     commands
///         .spawn((Transform::from_xyz(-5.0, 0.0, 0.0), Roam::to(Vec3::new(5.0, 0.0, 0.0))))
///         .observe(|arrived: On<Arrived>| info!("arrived at {}", arrived.position));
/// }
///
/// App::new().add_plugins((DefaultPlugins, RoamPlugin)).add_systems(Startup, spawn).run();
/// ```
#[derive(Debug, Default, Clone, Copy)]
pub struct RoamPlugin;

/// System sets of [`RoamPlugin`], in [`Update`], in this order.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RoamSystems {
    /// Reads marked meshes, updates the nav map, runs and collects map builds.
    Map,
    /// Turns clicks into targets (when picking is present).
    Input,
    /// Plans and re-plans paths, collects off-thread plans.
    Plan,
    /// Moves agents along their paths.
    Move,
    /// Draws the debug gizmos (when gizmos are present).
    Debug,
}

/// Nav map and planner settings. Changing them rebuilds the map.
///
/// ```
/// use bevy_walkthrough::roam::RoamSettings;
/// let fine = RoamSettings { cell_size: 0.1, ..RoamSettings::default() };
/// assert!(fine.cell_size < RoamSettings::default().cell_size);
/// ```
#[derive(Resource, Debug, Clone, PartialEq, Reflect)]
#[reflect(Resource, Default, Debug, Clone, PartialEq)]
pub struct RoamSettings {
    /// Side of a nav-grid cell, in world units.
    pub cell_size: f32,
    /// XZ area of the map; `None` takes the bounding box of the ground triangles.
    pub bounds: Option<Rect>,
    /// Agents fit under obstacles higher than this above the ground.
    pub agent_height: f32,
    /// Obstacles lower than this above the ground (kerbs, rugs) do not block.
    pub step_height: f32,
    /// Radius of the map built when no `Roam` entity exists yet (e.g. for the gizmos).
    pub default_radius: f32,
    /// Region tree and node graph parameters.
    pub hierarchy: HierarchyParams,
    /// Plans whose ends are at most this many cells apart (octile distance) run on the main
    /// thread, in the frame they are asked for; longer ones run on the async compute pool.
    pub sync_plan_cells: u32,
    /// A target (or start) in a blocked cell moves to the nearest free cell within this many
    /// cells; farther than that, the target is refused with [`PathNotFound`](super::PathNotFound).
    pub snap_cells: u32,
}

impl Default for RoamSettings {
    fn default() -> Self {
        Self {
            cell_size: 0.25,
            bounds: None,
            agent_height: 1.8,
            step_height: 0.3,
            default_radius: 0.3,
            hierarchy: HierarchyParams::default(),
            sync_plan_cells: 64,
            snap_cells: 8,
        }
    }
}

impl Plugin for RoamPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<RoamSettings>()
            .init_resource::<RoamMap>()
            .init_resource::<RoamStats>()
            .init_resource::<RoamDebugSettings>()
            .register_type::<Roam>()
            .register_type::<RoamGround>()
            .register_type::<RoamObstacle>()
            .register_type::<ClickToRoam>()
            .register_type::<RoamDebugSettings>()
            .register_type::<RoamSettings>()
            .register_type::<RoamMap>()
            .register_type::<RoamStats>()
            .register_type::<RoamPath>()
            .configure_sets(
                Update,
                (
                    RoamSystems::Map,
                    RoamSystems::Input,
                    RoamSystems::Plan,
                    RoamSystems::Move,
                    RoamSystems::Debug,
                )
                    .chain(),
            )
            .add_systems(Update, map::update_map.in_set(RoamSystems::Map))
            .add_systems(
                Update,
                (agent::plan_paths, agent::collect_plans)
                    .chain()
                    .in_set(RoamSystems::Plan),
            )
            .add_systems(Update, agent::follow_paths.in_set(RoamSystems::Move));
    }

    fn finish(&self, app: &mut App) {
        // Optional parts: only where the app has gizmos and picking.
        if app.world().contains_resource::<GizmoConfigStore>() {
            app.add_systems(
                Update,
                debug::draw_gizmos
                    .run_if(debug::gizmos_enabled)
                    .in_set(RoamSystems::Debug),
            );
        }
        if app.world().contains_resource::<Messages<Pointer<Click>>>() {
            app.add_message::<Pointer<Press>>()
                .add_systems(Update, click::roam_to_clicks.in_set(RoamSystems::Input));
        }
    }
}
