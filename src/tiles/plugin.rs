//! The Bevy adapter of the 3D Tiles stream (paper III.B, the tileset streamed back into the
//! walkthrough): [`TilesPlugin`], the [`Tileset`] component, the camera it selects for, the
//! render frame with its floating origin, and the messages and counts users see. The
//! systems that load and select live in `streaming`.

use bevy::prelude::*;
use bevy::world_serialization::WorldInstanceReady;

use super::b3dm_loader::{B3dmContent, B3dmLoader};
use super::core::stream::frame::RenderFrame;
use super::core::stream::{StreamOptions, ViewCamera};
use super::streaming::{TileInstance, finish_loads, select_tiles, start_tilesets};

/// System sets of [`TilesPlugin`], in [`PostUpdate`] after the rig's pose check
/// ([`RigSystems::Check`](crate::rig::RigSystems::Check)) and before transform propagation:
/// the camera has moved for this frame, tile transforms are propagated next.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TilesSystems {
    /// Root JSON reads started, finished links and contents reported to the streams.
    Load,
    /// The floating origin, the traversal, requests, evictions and visibility.
    Select,
}

/// Streams 3D Tiles (1.0 and 1.1) with CesiumJS' tile selection: add a [`Tileset`] to an
/// entity. Needs the asset, glTF and scene plugins (`DefaultPlugins` has them).
#[derive(Debug, Default, Clone, Copy)]
pub struct TilesPlugin;

impl Plugin for TilesPlugin {
    fn build(&self, app: &mut App) {
        app.init_asset::<B3dmContent>()
            .init_resource::<TilesStats>()
            .add_message::<TileFailed>()
            .add_message::<TilesOriginShifted>()
            .register_type::<Tileset>()
            .register_type::<TilesCamera>()
            .register_type::<TilesStats>()
            .configure_sets(
                PostUpdate,
                (TilesSystems::Load, TilesSystems::Select)
                    .chain()
                    .after(crate::rig::RigSystems::Check)
                    .before(bevy::transform::TransformSystems::Propagate),
            )
            .add_systems(
                PostUpdate,
                (start_tilesets, finish_loads)
                    .chain()
                    .in_set(TilesSystems::Load),
            )
            .add_systems(PostUpdate, select_tiles.in_set(TilesSystems::Select))
            .add_observer(instance_ready);
    }

    fn finish(&self, app: &mut App) {
        // After `GltfPlugin::finish`: the b3dm loader shares its material handlers.
        let loader = B3dmLoader::from_world(app.world());
        app.register_asset_loader(loader);
    }
}

/// A streamed tileset: the asset path of its `tileset.json` (a URL with a web asset
/// source), and its streaming settings (read every frame, so they may change at run time).
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_walkthrough::tiles::{Tileset, TilesPlugin};
/// App::new()
///     .add_plugins((DefaultPlugins, TilesPlugin))
///     .add_systems(Startup, |mut commands: Commands| {
///         commands.spawn(Camera3d::default());
///         commands.spawn(Tileset::new("tiles/nyc/tileset.json"));
///     })
///     .run();
/// ```
#[derive(Component, Reflect, Debug, Clone, PartialEq)]
#[reflect(Component, Debug, Clone)]
#[require(Transform, Visibility)]
pub struct Tileset {
    /// Asset path of the tileset JSON.
    pub path: String,
    /// Refine while a tile's screen-space error is above this many pixels (Cesium: 16).
    pub maximum_screen_space_error: f64,
    /// Requests in flight at most.
    pub max_requests: usize,
    /// Content bytes to hold at most; out-of-view tiles are evicted beyond it, and the
    /// threshold rises while the view alone needs more.
    pub cache_bytes: u64,
}

impl Tileset {
    /// A tileset with Cesium's defaults (16 px, 18 requests, 512 MiB).
    pub fn new(path: impl Into<String>) -> Self {
        let o = StreamOptions::default();
        Self {
            path: path.into(),
            maximum_screen_space_error: o.maximum_screen_space_error,
            max_requests: o.max_requests,
            cache_bytes: o.cache_bytes,
        }
    }

    /// The kernel's options.
    pub fn options(&self) -> StreamOptions {
        StreamOptions {
            maximum_screen_space_error: self.maximum_screen_space_error,
            max_requests: self.max_requests.max(1),
            cache_bytes: self.cache_bytes,
            ..StreamOptions::default()
        }
    }
}

/// Marks the camera tiles are selected for (else an active perspective camera);
/// `viewport` stands in for the pixel size of a camera with no render target.
#[derive(Component, Reflect, Debug, Clone, Default, PartialEq)]
#[reflect(Component, Debug, Clone, Default)]
pub struct TilesCamera {
    /// Viewport size in pixels, if the camera has no render target.
    pub viewport: Option<UVec2>,
}

/// A tileset JSON, subtree or tile content that failed to load or parse, or a specification
/// problem read around; the rest keeps streaming.
#[derive(Message, Debug, Clone, PartialEq)]
pub struct TileFailed {
    /// The [`Tileset`] entity.
    pub tileset: Entity,
    /// The tile id (`file#/json/pointer`), empty for the root tileset JSON.
    pub tile: String,
    /// The asset path.
    pub path: String,
    /// Why.
    pub error: String,
}

/// The floating origin moved by `by` (render units): the tiles camera (and its
/// `WalkCamera` orbit focus) moved back by it; move other world-placed entities likewise.
#[derive(Message, Debug, Clone, Copy, PartialEq)]
pub struct TilesOriginShifted {
    /// The shift subtracted from every render position.
    pub by: Vec3,
}

/// Counts over every tileset (the panel's 3D Tiles section).
#[derive(Resource, Reflect, Debug, Clone, Copy, Default, PartialEq)]
#[reflect(Resource, Debug, Clone, Default)]
pub struct TilesStats {
    /// Tilesets streaming.
    pub tilesets: usize,
    /// Tiles known (implicit and external ones as they load).
    pub tiles: usize,
    /// Contents held.
    pub loaded: usize,
    /// Tiles drawn this frame.
    pub visible: usize,
    /// Tiles the traversal evaluated this frame.
    pub visited: usize,
    /// Bytes of content held (vertex and index data).
    pub bytes: u64,
    /// Requests in flight.
    pub in_flight: usize,
    /// Requests that failed.
    pub failed: usize,
    /// The largest threshold in use after memory adjustment.
    pub screen_space_error: f64,
}

/// The render frame shared by every tileset: rotation fixed at the first tileset's root
/// volume, origin floating with the camera.
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct TilesFrame {
    /// The frame.
    pub frame: RenderFrame,
    /// The origin moves to the camera when it strays farther than this (render units).
    pub recenter_distance: f32,
}

impl TilesFrame {
    /// A frame anchored at `anchor` (ECEF) that recentres beyond 2 km.
    pub fn at(anchor: glam::DVec3) -> Self {
        Self {
            frame: RenderFrame::at(anchor),
            recenter_distance: 2_000.0,
        }
    }
}

fn instance_ready(ready: On<WorldInstanceReady>, mut instances: Query<&mut TileInstance>) {
    if let Ok(mut instance) = instances.get_mut(ready.entity) {
        instance.ready = true;
    }
}

/// The cameras the traversal may use.
pub(super) type CameraQuery<'w, 's> = Query<
    'w,
    's,
    (
        Entity,
        &'static Camera,
        &'static GlobalTransform,
        &'static Projection,
        Option<&'static TilesCamera>,
    ),
>;

/// The tiles camera as the kernel sees it (ECEF), its entity and its render position.
pub(super) fn view_camera(
    cameras: &CameraQuery,
    frame: &RenderFrame,
) -> Option<(ViewCamera, Entity, Vec3)> {
    let (entity, transform, fov, near, far, size) = cameras
        .iter()
        .filter(|(_, c, ..)| c.is_active)
        .filter_map(|(e, camera, transform, projection, marker)| {
            let Projection::Perspective(p) = projection else {
                return None;
            };
            let size = marker
                .and_then(|m| m.viewport)
                .or_else(|| camera.physical_viewport_size())?;
            Some(((e, transform, p.fov, p.near, p.far, size), marker.is_some()))
        })
        .max_by_key(|(_, marked)| *marked)?
        .0;
    let t = transform.compute_transform();
    let mut view = ViewCamera::new(
        frame.to_ecef(t.translation.as_dvec3()),
        frame.direction_to_ecef(t.forward().as_vec3().as_dvec3()),
        frame.direction_to_ecef(t.up().as_vec3().as_dvec3()),
        f64::from(fov),
        [f64::from(size.x), f64::from(size.y)],
    );
    (view.near, view.far) = (f64::from(near), f64::from(far));
    Some((view, entity, t.translation))
}
