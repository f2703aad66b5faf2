//! The tile tree the traversal walks: an arena of tiles in ECEF (volumes, scaled geometric
//! errors, world transforms), grown lazily as external tilesets and implicit subtrees load.
//! A tile that links to more tree (an external tileset, a subtree) is Cesium's placeholder:
//! it holds one child once loaded and is never drawn.

use std::sync::Arc;

use glam::DMat4;

use super::implicit::{self, Coord, Subtree};
use super::read::{ImplicitJson, Refine, TileJson, TilesetJson, VolumeJson};
use super::volume::{Obb, Region, Sphere, Volume, max_scale};
use crate::tiles::core::TilesError;

/// Index of a tile in its [`Tree`].
pub type TileId = usize;

/// Load state of a content or a link.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadState {
    /// Not requested.
    Unloaded,
    /// Requested, not back.
    Loading,
    /// Loaded (content: held in memory).
    Ready,
    /// Failed (an event was sent; not retried).
    Failed,
}

/// One content of a tile.
#[derive(Debug, Clone, PartialEq)]
pub struct Content {
    /// URI relative to the root tileset's folder.
    pub uri: String,
    /// State.
    pub state: LoadState,
    /// Bytes held while loaded.
    pub bytes: u64,
    /// `content.boundingVolume`, ECEF.
    pub volume: Option<Box<Volume>>,
}

/// What more tree a tile links to.
#[derive(Debug, Clone, PartialEq)]
pub enum Link {
    /// An external tileset JSON.
    External,
    /// An implicit subtree rooted at `coord`.
    Subtree {
        /// Index into [`Tree::implicit`].
        tiling: usize,
        /// The subtree root.
        coord: Coord,
    },
}

/// A link's URI and load state.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkSlot {
    /// What it links to.
    pub link: Link,
    /// URI relative to the root tileset's folder.
    pub uri: String,
    /// State.
    pub state: LoadState,
}

/// An implicit tiling in the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Implicit {
    /// As written.
    pub json: ImplicitJson,
    /// The root's volume as written (before the transform).
    pub root_volume: VolumeJson,
    /// The root's geometric error as written.
    pub geometric_error: f64,
    /// The world transform of the tile holding it (shared by its tiles).
    pub transform: Arc<DMat4>,
    /// Refinement of its tiles.
    pub refine: Refine,
    /// Content URI templates, resolved against the folder of its tileset JSON.
    pub content_templates: Vec<String>,
    /// Subtree URI template, resolved.
    pub subtree_template: String,
    /// `file#/pointer` of the tile holding it.
    pub id: String,
    /// Depth of the tile holding it.
    pub depth: u32,
}

/// Per-frame values of a tile (Cesium's `_distanceToCamera`, `_screenSpaceError`, …).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TileFrame {
    /// Frame these were computed in.
    pub frame: u64,
    /// Distance from the camera to the volume.
    pub distance: f64,
    /// The volume's centre along the view direction.
    pub center_z: f64,
    /// Screen-space error with its own geometric error.
    pub sse: f64,
    /// Culling plane mask: 0 inside all, `u32::MAX` outside, else bits of crossed planes.
    pub mask: u32,
    /// Visible this frame (after the early culls).
    pub visible: bool,
    /// Camera inside the viewer request volume.
    pub in_request_volume: bool,
    /// Refines this frame.
    pub refines: bool,
    /// Last frame this tile was touched (kept in the cache).
    pub touched: u64,
}

/// One tile.
#[derive(Debug, Clone, PartialEq)]
pub struct Tile {
    /// `file#/json/pointer`, or `file#/pointer@level/x/y[/z]` for an implicit tile.
    pub id: String,
    /// The parent.
    pub parent: Option<TileId>,
    /// The children.
    pub children: Vec<TileId>,
    /// Ancestors, counted as the oracle counts them.
    pub depth: u32,
    /// ADD or REPLACE.
    pub refine: Refine,
    /// World (ECEF) transform of the tile, shared with its parent when it has none of its own.
    pub transform: Arc<DMat4>,
    /// Bounding volume, ECEF.
    pub volume: Volume,
    /// Viewer request volume, ECEF.
    pub request_volume: Option<Box<Volume>>,
    /// Geometric error scaled by the transform's largest axis scale.
    pub geometric_error: f64,
    /// Renderable contents.
    pub contents: Vec<Content>,
    /// A link to more tree.
    pub link: Option<Box<LinkSlot>>,
    /// Implicit coordinates.
    pub implicit: Option<Coord>,
    /// This frame's values.
    pub now: TileFrame,
}

impl Tile {
    /// Cesium's `hasRenderableContent`: contents, or a link not loaded yet.
    pub fn has_renderable_content(&self) -> bool {
        match &self.link {
            Some(l) => l.state != LoadState::Ready,
            None => !self.contents.is_empty(),
        }
    }

    /// Cesium's `hasEmptyContent`.
    pub fn has_empty_content(&self) -> bool {
        self.link.is_none() && self.contents.is_empty()
    }

    /// Whether a link has loaded (Cesium's `hasTilesetContent || hasImplicitContent`).
    pub fn is_loaded_link(&self) -> bool {
        self.link
            .as_ref()
            .is_some_and(|l| l.state == LoadState::Ready)
    }

    /// Cesium's `contentAvailable`: every content back, at least one of them loaded.
    pub fn content_available(&self) -> bool {
        if self.link.is_some() || self.contents.is_empty() {
            return false;
        }
        let settled = self
            .contents
            .iter()
            .all(|c| matches!(c.state, LoadState::Ready | LoadState::Failed));
        settled && self.contents.iter().any(|c| c.state == LoadState::Ready)
    }

    /// Cesium's `hasUnloadedRenderableContent`.
    pub fn has_unloaded_content(&self) -> bool {
        match &self.link {
            Some(l) => l.state == LoadState::Unloaded,
            None => self.contents.iter().any(|c| c.state == LoadState::Unloaded),
        }
    }
}

/// The tree.
#[derive(Debug, Clone, Default)]
pub struct Tree {
    /// Tiles; 0 is the root.
    pub tiles: Vec<Tile>,
    /// The implicit tilings met so far.
    pub implicit: Vec<Implicit>,
    /// The root tileset's `geometricError`, scaled like the root's.
    pub geometric_error: f64,
}

/// The folder part of a URI (`a/b/tileset.json` → `a/b/`).
pub fn folder(uri: &str) -> &str {
    let path = uri.split(['?', '#']).next().unwrap_or(uri);
    match path.rfind('/') {
        Some(i) => &uri[..=i],
        None => "",
    }
}

/// `uri` resolved against `base` (a folder ending in `/`, or empty): `..` and `.` segments
/// folded, absolute URIs (with a scheme or a leading `/`) kept.
///
/// ```
/// use bevy_walkthrough::tiles::stream::tree::resolve;
/// assert_eq!(resolve("tileset3/", "ll.b3dm"), "tileset3/ll.b3dm");
/// assert_eq!(resolve("a/b/", "../c.glb?v=1"), "a/c.glb?v=1");
/// assert_eq!(resolve("a/", "https://x.org/t.glb"), "https://x.org/t.glb");
/// ```
pub fn resolve(base: &str, uri: &str) -> String {
    if uri.contains("://") || uri.starts_with('/') || uri.starts_with("data:") {
        return uri.to_string();
    }
    let (path, rest) = match uri.find(['?', '#']) {
        Some(i) => (&uri[..i], &uri[i..]),
        None => (uri, ""),
    };
    let mut parts: Vec<&str> = base.split('/').filter(|s| !s.is_empty()).collect();
    let prefix = if base.contains("://") {
        let keep = parts.len().min(2);
        let head = parts[..keep].join("/").replacen(":", ":/", 1);
        parts.drain(..keep);
        format!("{head}/")
    } else {
        String::new()
    };
    let leading_up = parts.iter().take_while(|p| **p == "..").count();
    for seg in path.split('/') {
        match seg {
            "" | "." => {}
            ".." if parts.len() > leading_up => {
                parts.pop();
            }
            s => parts.push(s),
        }
    }
    format!("{prefix}{}{rest}", parts.join("/"))
}

fn volume(v: &VolumeJson, transform: &DMat4) -> Volume {
    match v {
        VolumeJson::Box(b) => Volume::Box(Obb::from_box(b, transform)),
        VolumeJson::Sphere(s) => Volume::Sphere(Sphere::from_sphere(s, transform)),
        VolumeJson::Region(r) => Volume::Region(Box::new(Region::new(r))),
    }
}

fn is_json(uri: &str) -> bool {
    uri.split(['?', '#'])
        .next()
        .unwrap_or(uri)
        .to_ascii_lowercase()
        .ends_with(".json")
}

impl Tree {
    /// A tree from the root tileset JSON at `uri` (relative to the root folder, e.g.
    /// `tileset.json`).
    pub fn new(tileset: &TilesetJson, uri: &str) -> Self {
        let mut tree = Tree::default();
        let scale = max_scale(&tileset.root.transform.unwrap_or(DMat4::IDENTITY));
        tree.geometric_error = tileset.geometric_error * scale;
        let identity = Arc::new(DMat4::IDENTITY);
        tree.add_tile(&tileset.root, None, identity, Refine::Replace, uri, 0);
        tree
    }

    /// Hangs an external tileset under the link tile `at`, whose URI is `uri`.
    pub fn attach_external(&mut self, at: TileId, tileset: &TilesetJson, uri: &str) {
        let (transform, refine, depth) = {
            let t = &self.tiles[at];
            (t.transform.clone(), t.refine, t.depth + 1)
        };
        self.add_tile(&tileset.root, Some(at), transform, refine, uri, depth);
    }

    fn push(&mut self, tile: Tile) -> TileId {
        let id = self.tiles.len();
        if let Some(p) = tile.parent {
            self.tiles[p].children.push(id);
        }
        self.tiles.push(tile);
        id
    }

    fn add_tile(
        &mut self,
        json: &TileJson,
        parent: Option<TileId>,
        parent_transform: Arc<DMat4>,
        parent_refine: Refine,
        file: &str,
        depth: u32,
    ) -> TileId {
        let transform = match json.transform {
            Some(m) => Arc::new(*parent_transform * m),
            None => parent_transform,
        };
        let refine = json.refine.unwrap_or(parent_refine);
        let base = folder(file);
        let id = format!("{file}#{}", json.pointer);
        let mut contents = Vec::new();
        let mut link = None;
        if let Some(imp) = &json.implicit {
            let tiling = self.implicit.len();
            self.implicit.push(Implicit {
                json: imp.clone(),
                root_volume: json.bounding_volume,
                geometric_error: json.geometric_error,
                transform: transform.clone(),
                refine,
                content_templates: json
                    .contents
                    .iter()
                    .map(|c| resolve(base, &c.uri))
                    .collect(),
                subtree_template: resolve(base, &imp.subtrees_uri),
                id: id.clone(),
                depth,
            });
            let uri = Coord::ROOT.expand(&self.implicit[tiling].subtree_template);
            let link_kind = Link::Subtree {
                tiling,
                coord: Coord::ROOT,
            };
            link = Some(Box::new(LinkSlot {
                link: link_kind,
                uri,
                state: LoadState::Unloaded,
            }));
        } else if json.contents.len() == 1 && is_json(&json.contents[0].uri) {
            let uri = resolve(base, &json.contents[0].uri);
            link = Some(Box::new(LinkSlot {
                link: Link::External,
                uri,
                state: LoadState::Unloaded,
            }));
        } else {
            contents = json
                .contents
                .iter()
                .map(|c| Content {
                    uri: resolve(base, &c.uri),
                    state: LoadState::Unloaded,
                    bytes: 0,
                    volume: c
                        .bounding_volume
                        .as_ref()
                        .map(|v| Box::new(volume(v, &transform))),
                })
                .collect();
        }
        let tile = Tile {
            id,
            parent,
            children: Vec::new(),
            depth,
            refine,
            transform: transform.clone(),
            volume: volume(&json.bounding_volume, &transform),
            request_volume: json
                .viewer_request_volume
                .as_ref()
                .map(|v| Box::new(volume(v, &transform))),
            geometric_error: json.geometric_error * max_scale(&transform),
            contents,
            link,
            implicit: None,
            now: TileFrame::default(),
        };
        let me = self.push(tile);
        for child in &json.children {
            self.add_tile(child, Some(me), transform.clone(), refine, file, depth + 1);
        }
        me
    }

    fn implicit_tile(
        &mut self,
        tiling: usize,
        coord: Coord,
        parent: TileId,
        subtree: Option<(&Subtree, usize)>,
    ) -> Result<TileId, TilesError> {
        let imp = &self.implicit[tiling];
        let v = implicit::tile_volume(&imp.root_volume, &coord, imp.json.subdivision)?;
        let octree = imp.json.subdivision == super::read::Subdivision::Octree;
        let contents = match subtree {
            Some((s, bit)) => imp
                .content_templates
                .iter()
                .enumerate()
                .filter(|(k, _)| s.content(bit, *k))
                .map(|(_, t)| Content {
                    uri: coord.expand(t),
                    state: LoadState::Unloaded,
                    bytes: 0,
                    volume: None,
                })
                .collect(),
            None => Vec::new(),
        };
        let link = subtree.is_none().then(|| {
            Box::new(LinkSlot {
                link: Link::Subtree { tiling, coord },
                uri: coord.expand(&imp.subtree_template),
                state: LoadState::Unloaded,
            })
        });
        let tile = Tile {
            id: format!("{}@{}", imp.id, coord.path(octree)),
            parent: Some(parent),
            children: Vec::new(),
            depth: imp.depth + coord.level,
            refine: imp.refine,
            transform: imp.transform.clone(),
            volume: volume(&v, &imp.transform),
            request_volume: None,
            geometric_error: imp.geometric_error / f64::from(1u32 << coord.level.min(31))
                * max_scale(&imp.transform),
            contents,
            link,
            implicit: Some(coord),
            now: TileFrame::default(),
        };
        Ok(self.push(tile))
    }

    /// Expands a loaded subtree under its placeholder tile `at`: the subtree's tiles, and a
    /// placeholder for each available child subtree below its bottom row. A subtree that
    /// would add more than [`MAX_SUBTREE_TILES`] tiles is refused before anything is made.
    pub fn attach_subtree(&mut self, at: TileId, subtree: &Subtree) -> Result<(), TilesError> {
        let Some(LinkSlot {
            link: Link::Subtree { tiling, coord },
            ..
        }) = self.tiles[at].link.as_deref().cloned()
        else {
            return Err(TilesError::Json("not a subtree placeholder".into()));
        };
        let json = self.implicit[tiling].json.clone();
        let b = json.subdivision.branching();
        let levels = json
            .subtree_levels
            .min(json.available_levels.saturating_sub(coord.level))
            .max(1);
        let count = subtree.count_tiles(b, levels);
        if count > MAX_SUBTREE_TILES {
            return Err(TilesError::Json(format!(
                "subtree {}: {count} tiles, more than the {MAX_SUBTREE_TILES} one subtree may add",
                coord.path(b == 8)
            )));
        }
        if !subtree.tile(0) {
            return Ok(());
        }
        let root = self.implicit_tile(tiling, coord, at, Some((subtree, 0)))?;
        // Each row holds the available tiles of one level with their Morton index.
        let mut row = vec![(0usize, root)];
        for depth in 1..levels {
            let mut next = Vec::new();
            for &(m, parent) in &row {
                for j in 0..b {
                    let child_m = m * b + j;
                    let bit = implicit::bit_index(b, depth, child_m);
                    if subtree.tile(bit) {
                        let c = self.tiles[parent].implicit.unwrap_or(coord).child(j);
                        next.push((
                            child_m,
                            self.implicit_tile(tiling, c, parent, Some((subtree, bit)))?,
                        ));
                    }
                }
            }
            row = next;
        }
        if coord.level + json.subtree_levels >= json.available_levels {
            return Ok(());
        }
        for (m, leaf) in row {
            for j in 0..b {
                if subtree.child_subtree(m * b + j) {
                    let c = self.tiles[leaf].implicit.unwrap_or(coord).child(j);
                    self.implicit_tile(tiling, c, leaf, None)?;
                }
            }
        }
        Ok(())
    }
}

/// Most tiles one subtree file may add to the tree (a guard against a few bytes of constant
/// availability asking for billions).
pub const MAX_SUBTREE_TILES: usize = 1 << 20;
