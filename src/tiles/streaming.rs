//! The systems of `TilesPlugin`: per [`Tileset`], a [`TilesetStream`] holding the kernel's
//! [`TileStream`]. Links (tileset JSON, subtrees and their buffers) are read through the
//! asset sources on Bevy's IO task pool; contents load through the `AssetServer` (Bevy's glTF
//! loader, the b3dm loader), spawn as hidden `WorldAssetRoot`s and count as loaded only once
//! their instance is ready, so a REPLACE parent stays drawn until its children can be.

use std::collections::HashMap;

use bevy::asset::{AssetPath, LoadState};
use bevy::ecs::system::SystemParam;
use bevy::gltf::{Gltf, GltfMesh};
use bevy::prelude::*;
use bevy::tasks::{IoTaskPool, Task, block_on, poll_once};
use bevy::world_serialization::WorldAssetRoot;
use glam::{DMat4, DVec3};

use super::b3dm_loader::B3dmContent;
use super::core::stream::frame::{RenderFrame, Y_UP_TO_Z_UP};
use super::core::stream::implicit::SubtreeFile;
use super::core::stream::tree::{TileId, folder, resolve};
use super::core::stream::{Request, RequestKind, TileStream, ViewCamera};
use super::plugin::{
    CameraQuery, TileFailed, TilesFrame, TilesOriginShifted, TilesStats, Tileset, view_camera,
};
use crate::walk::WalkCamera;

type Bytes = Result<Vec<u8>, String>;
type LinkTask = Task<Result<(Vec<u8>, Vec<Vec<u8>>), String>>;

/// The running stream of a [`Tileset`] (added by `TilesPlugin`).
#[derive(Component)]
pub struct TilesetStream {
    stream: Option<TileStream>,
    root: Option<Task<Bytes>>,
    links: Vec<(Request, LinkTask)>,
    contents: HashMap<(TileId, usize), ContentSlot>,
    selected: Vec<TileId>,
    path: String,
    base: String,
}

impl TilesetStream {
    /// The kernel stream, once the root JSON is read.
    pub fn stream(&self) -> Option<&TileStream> {
        self.stream.as_ref()
    }

    /// Tiles drawn this frame.
    pub fn selected(&self) -> &[TileId] {
        &self.selected
    }

    /// The asset path of a URI the kernel asked for (relative to the root tileset's
    /// folder, or absolute).
    fn path(&self, uri: &str) -> String {
        asset_path(&self.base, uri)
    }
}

fn asset_path(base: &str, uri: &str) -> String {
    match uri.contains("://") {
        true => uri.to_string(),
        false => format!("{base}{uri}"),
    }
}

struct ContentSlot {
    request: Request,
    handle: ContentHandle,
    entity: Option<Entity>,
    settled: bool,
    rtc: DVec3,
}

enum ContentHandle {
    Gltf(Handle<Gltf>),
    B3dm(Handle<B3dmContent>),
}

/// On a content entity: whether its instance has spawned.
#[derive(Component)]
pub(super) struct TileInstance {
    pub(super) ready: bool,
}

/// The assets a content goes through.
#[derive(SystemParam)]
pub(super) struct ContentAssets<'w> {
    server: Res<'w, AssetServer>,
    b3dms: Res<'w, Assets<B3dmContent>>,
    gltfs: Res<'w, Assets<Gltf>>,
    gltf_meshes: Res<'w, Assets<GltfMesh>>,
    meshes: Res<'w, Assets<Mesh>>,
}

async fn read_one(server: &AssetServer, path: &str) -> Bytes {
    let asset_path = AssetPath::parse(path).into_owned();
    let at = |e: &dyn std::fmt::Display| format!("{path}: {e}");
    let source = server.get_source(asset_path.source()).map_err(|e| at(&e))?;
    let mut reader = source
        .reader()
        .read(asset_path.path())
        .await
        .map_err(|e| at(&e))?;
    let mut bytes = Vec::new();
    reader.read_to_end(&mut bytes).await.map_err(|e| at(&e))?;
    Ok(bytes)
}

/// Reads a link; for a subtree, its external buffers too.
fn read_link(server: &AssetServer, path: String, subtree: bool) -> LinkTask {
    let server = server.clone();
    IoTaskPool::get().spawn(async move {
        let bytes = read_one(&server, &path).await?;
        let mut buffers = Vec::new();
        if subtree {
            let file = SubtreeFile::parse(&bytes).map_err(|e| e.to_string())?;
            for (_, uri) in file.external_buffers() {
                buffers.push(read_one(&server, &resolve(folder(&path), &uri)).await?);
            }
        }
        Ok((bytes, buffers))
    })
}

/// Starts reading the root JSON of each new [`Tileset`].
pub(super) fn start_tilesets(
    mut commands: Commands,
    server: Res<AssetServer>,
    tilesets: Query<(Entity, &Tileset, Option<&TilesetStream>), Changed<Tileset>>,
) {
    for (entity, tileset, running) in &tilesets {
        // A new tileset, or a new path: start over (the old instances go).
        if let Some(running) = running {
            if running.path == tileset.path {
                continue;
            }
            for e in running.contents.values().filter_map(|slot| slot.entity) {
                commands.entity(e).despawn();
            }
        }
        let (path, server) = (tileset.path.clone(), server.clone());
        let root = IoTaskPool::get().spawn(async move { read_one(&server, &path).await });
        commands.entity(entity).insert(TilesetStream {
            stream: None,
            root: Some(root),
            links: Vec::new(),
            contents: HashMap::new(),
            selected: Vec::new(),
            path: tileset.path.clone(),
            base: folder(&tileset.path).to_string(),
        });
    }
}

/// Reports what came back: the root JSON, links, and contents whose instance is ready.
pub(super) fn finish_loads(
    mut commands: Commands,
    mut tilesets: Query<(Entity, &Tileset, &mut TilesetStream)>,
    instances: Query<&TileInstance>,
    assets: ContentAssets,
    mut failed: MessageWriter<TileFailed>,
    frame: Option<Res<TilesFrame>>,
) {
    let mut have_frame = frame.is_some();
    for (entity, tileset, mut s) in &mut tilesets {
        let mut fail = |tile: &str, path: String, error: String| {
            failed.write(TileFailed {
                tileset: entity,
                tile: tile.into(),
                path,
                error,
            });
        };
        poll_root(&mut s, tileset, &mut fail);
        if let (Some(stream), false) = (&s.stream, have_frame) {
            commands.insert_resource(TilesFrame::at(stream.tree.tiles[0].volume.center()));
            have_frame = true;
        }
        poll_links(&mut s, &mut fail);
        poll_contents(
            &mut s,
            entity,
            &instances,
            &assets,
            &mut commands,
            &mut fail,
        );
    }
}

type Fail<'a> = dyn FnMut(&str, String, String) + 'a;

fn poll_root(s: &mut TilesetStream, tileset: &Tileset, fail: &mut Fail) {
    let Some(result) = s.root.as_mut().and_then(|task| block_on(poll_once(task))) else {
        return;
    };
    s.root = None;
    let file = tileset.path.rsplit('/').next().unwrap_or_default();
    match result
        .and_then(|b| TileStream::new(&b, file, tileset.options()).map_err(|e| e.to_string()))
    {
        Ok((stream, problems)) => {
            for problem in problems {
                fail("", tileset.path.clone(), format!("read around: {problem}"));
            }
            s.stream = Some(stream);
        }
        Err(e) => fail("", tileset.path.clone(), e),
    }
}

fn poll_links(s: &mut TilesetStream, fail: &mut Fail) {
    let mut pending = Vec::new();
    for (request, mut task) in std::mem::take(&mut s.links) {
        let Some(result) = block_on(poll_once(&mut task)) else {
            pending.push((request, task));
            continue;
        };
        let path = s.path(&request.uri);
        let Some(stream) = &mut s.stream else {
            continue;
        };
        let id = stream.tree.tiles[request.tile].id.clone();
        let attached = result.and_then(|(bytes, buffers)| {
            stream
                .link_loaded(&request, &bytes, buffers)
                .map_err(|e| e.to_string())
        });
        match attached {
            Ok(problems) => problems
                .into_iter()
                .for_each(|p| fail(&id, path.clone(), format!("read around: {p}"))),
            Err(e) => {
                stream.failed(&request);
                fail(&id, path, e);
            }
        }
    }
    s.links = pending;
}

fn poll_contents(
    s: &mut TilesetStream,
    tileset: Entity,
    instances: &Query<&TileInstance>,
    assets: &ContentAssets,
    commands: &mut Commands,
    fail: &mut Fail,
) {
    let TilesetStream {
        stream: Some(stream),
        contents,
        base,
        ..
    } = s
    else {
        return;
    };
    for slot in contents.values_mut().filter(|slot| !slot.settled) {
        let RequestKind::Content(index) = slot.request.kind else {
            continue;
        };
        if let Some(e) = slot.entity {
            if instances.get(e).is_ok_and(|i| i.ready) {
                slot.settled = true;
                stream.content_loaded(
                    slot.request.tile,
                    index,
                    content_bytes(&slot.handle, assets).max(1),
                );
            }
            continue;
        }
        let path = || asset_path(base, &slot.request.uri);
        let id = || stream.tree.tiles[slot.request.tile].id.clone();
        let (untyped, gltf) = match &slot.handle {
            ContentHandle::Gltf(h) => (h.id().untyped(), Some(h.clone())),
            ContentHandle::B3dm(h) => (
                h.id().untyped(),
                assets.b3dms.get(h).map(|b| b.gltf.clone()),
            ),
        };
        if let Some(LoadState::Failed(e)) = assets.server.get_load_state(untyped) {
            let (tile, path) = (id(), path());
            stream.failed(&slot.request);
            fail(&tile, path, e.to_string());
            slot.settled = true;
            continue;
        }
        let Some(gltf) = gltf.filter(|g| assets.server.is_loaded_with_dependencies(g.id())) else {
            continue;
        };
        let scene = assets.gltfs.get(&gltf).and_then(|g| {
            g.default_scene
                .clone()
                .or_else(|| g.scenes.first().cloned())
        });
        let Some(scene) = scene else {
            let (tile, path) = (id(), path());
            stream.failed(&slot.request);
            fail(&tile, path, "the glTF has no scene".into());
            slot.settled = true;
            continue;
        };
        if let ContentHandle::B3dm(h) = &slot.handle {
            slot.rtc = assets
                .b3dms
                .get(h)
                .and_then(|b| b.rtc_center)
                .map_or(DVec3::ZERO, DVec3::from_array);
        }
        let instance = (
            WorldAssetRoot(scene),
            TileInstance { ready: false },
            Transform::default(),
        );
        slot.entity = Some(
            commands
                .spawn((instance, Visibility::Hidden, ChildOf(tileset)))
                .id(),
        );
    }
}

/// Vertex and index bytes of a loaded content's meshes.
fn content_bytes(handle: &ContentHandle, assets: &ContentAssets) -> u64 {
    let gltf = match handle {
        ContentHandle::Gltf(h) => assets.gltfs.get(h),
        ContentHandle::B3dm(h) => assets.b3dms.get(h).and_then(|b| assets.gltfs.get(&b.gltf)),
    };
    let mesh_bytes = |m: &Mesh| {
        let index_size = match m.indices() {
            Some(bevy::mesh::Indices::U16(i)) => i.len() * 2,
            Some(bevy::mesh::Indices::U32(i)) => i.len() * 4,
            None => 0,
        };
        (m.get_vertex_buffer_size() + index_size) as u64
    };
    gltf.into_iter()
        .flat_map(|g| g.meshes.iter())
        .filter_map(|h| assets.gltf_meshes.get(h))
        .flat_map(|m| m.primitives.iter())
        .filter_map(|p| assets.meshes.get(&p.mesh))
        .map(mesh_bytes)
        .sum()
}

/// Tile instances, placed and shown each frame.
type Instances<'w, 's> = Query<
    'w,
    's,
    (&'static mut Transform, &'static mut Visibility),
    (With<TileInstance>, Without<Camera>),
>;

/// The render frame and the camera tiles are selected for.
#[derive(SystemParam)]
pub(super) struct TilesView<'w, 's> {
    frame: Option<ResMut<'w, TilesFrame>>,
    cameras: CameraQuery<'w, 's>,
    movable: Query<'w, 's, (&'static mut Transform, Option<&'static mut WalkCamera>), With<Camera>>,
    shifted: MessageWriter<'w, TilesOriginShifted>,
}

impl TilesView<'_, '_> {
    /// The kernel's camera and the render frame, after moving the floating origin to the
    /// camera if it strayed farther than `recenter_distance`.
    fn update(&mut self) -> Option<(ViewCamera, RenderFrame)> {
        let frame = self.frame.as_deref_mut()?;
        let (view, camera, at) = view_camera(&self.cameras, &frame.frame)?;
        if at.length() > frame.recenter_distance {
            let by = frame.frame.recenter(at);
            if let Ok((mut t, walk)) = self.movable.get_mut(camera) {
                t.translation -= by;
                if let Some(mut walk) = walk {
                    walk.orbit.focus -= by;
                }
            }
            self.shifted.write(TilesOriginShifted { by });
        }
        Some((view, frame.frame))
    }
}

/// Traverses every tileset for the tiles camera, starts requests, evicts, and shows exactly
/// the selected tiles.
pub(super) fn select_tiles(
    mut tilesets: Query<(&Tileset, &mut TilesetStream)>,
    mut view: TilesView,
    mut instances: Instances,
    mut commands: Commands,
    server: Res<AssetServer>,
    mut stats: ResMut<TilesStats>,
) {
    let Some((view, frame)) = view.update() else {
        return;
    };
    *stats = TilesStats::default();
    for (tileset, mut s) in &mut tilesets {
        let s = &mut *s;
        let Some(stream) = &mut s.stream else {
            continue;
        };
        stream.options = tileset.options();
        let update = stream.update(&view);
        for request in update.start {
            start(s, request, &server);
        }
        for key in &update.evict {
            if let Some(e) = s.contents.remove(key).and_then(|slot| slot.entity) {
                commands.entity(e).despawn();
            }
        }
        let Some(stream) = &s.stream else { continue };
        place_and_show(s, stream, &update.selected, &frame, &mut instances);
        s.selected = update.selected;
        let counts = stream.stats();
        stats.tilesets += 1;
        stats.tiles += counts.tiles;
        stats.loaded += counts.loaded;
        stats.visible += s.selected.len();
        stats.visited += update.visited;
        stats.bytes += counts.bytes;
        stats.in_flight += counts.in_flight;
        stats.failed += counts.failed;
        stats.screen_space_error = stats
            .screen_space_error
            .max(stream.memory_adjusted_screen_space_error());
    }
}

fn start(s: &mut TilesetStream, request: Request, server: &AssetServer) {
    let path = s.path(&request.uri);
    let Some(stream) = &s.stream else { return };
    match request.kind {
        RequestKind::Link => {
            let subtree = stream.implicit_of(request.tile).is_some();
            s.links
                .push((request.clone(), read_link(server, path, subtree)));
        }
        RequestKind::Content(i) => {
            let b3dm = path
                .split(['?', '#'])
                .next()
                .is_some_and(|p| p.to_ascii_lowercase().ends_with(".b3dm"));
            let handle = match b3dm {
                true => ContentHandle::B3dm(server.load(path)),
                false => ContentHandle::Gltf(server.load(path)),
            };
            let slot = ContentSlot {
                request: request.clone(),
                handle,
                entity: None,
                settled: false,
                rtc: DVec3::ZERO,
            };
            s.contents.insert((request.tile, i), slot);
        }
    }
}

/// Every content's render transform from f64 (tile transform · RTC · y-up → z-up, relative
/// to the floating origin), shown when its tile is selected.
fn place_and_show(
    s: &TilesetStream,
    stream: &TileStream,
    selected: &[TileId],
    frame: &RenderFrame,
    instances: &mut Instances,
) {
    let selected: std::collections::HashSet<TileId> = selected.iter().copied().collect();
    for slot in s.contents.values() {
        let Some((mut t, mut v)) = slot.entity.and_then(|e| instances.get_mut(e).ok()) else {
            continue;
        };
        let tile = &stream.tree.tiles[slot.request.tile];
        let model = *tile.transform * DMat4::from_translation(slot.rtc) * Y_UP_TO_Z_UP;
        t.set_if_neq(Transform::from_matrix(frame.render_matrix(model)));
        let shown = slot.settled && selected.contains(&slot.request.tile);
        v.set_if_neq(if shown {
            Visibility::Inherited
        } else {
            Visibility::Hidden
        });
    }
}
