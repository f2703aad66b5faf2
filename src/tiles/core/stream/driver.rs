//! The streaming state machine, shared by the Bevy adapter, the headless `tiles_select`
//! example and the benchmark: each frame it traverses, starts the most wanted requests up to
//! a concurrency cap, and evicts the least recently used contents out of view while the
//! bytes held exceed the budget. Loading itself is the caller's: it reports each request
//! back as loaded (with its size) or failed.

use super::camera::ViewCamera;
use super::implicit::SubtreeFile;
use super::read::{ImplicitJson, TilesetJson, parse_tileset};
use super::traverse::{Selection, select};
use super::tree::{Link, LoadState, TileId, Tree};
use crate::tiles::core::TilesError;

/// Streaming settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StreamOptions {
    /// Refine while a tile's screen-space error is above this many pixels (Cesium: 16).
    pub maximum_screen_space_error: f64,
    /// Requests in flight at most.
    pub max_requests: usize,
    /// Content bytes to hold at most; tiles out of view are evicted beyond it (Cesium's
    /// `cacheBytes`, 512 MiB).
    pub cache_bytes: u64,
    /// External tilesets nested deeper than this are refused.
    pub max_external_depth: usize,
}

impl Default for StreamOptions {
    fn default() -> Self {
        Self {
            maximum_screen_space_error: 16.0,
            max_requests: 18,
            cache_bytes: 512 << 20,
            max_external_depth: 32,
        }
    }
}

/// What to fetch.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RequestKind {
    /// Content `index` of the tile.
    Content(usize),
    /// The tile's link (external tileset or subtree).
    Link,
}

/// One request to start.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Request {
    /// The tile.
    pub tile: TileId,
    /// What of it.
    pub kind: RequestKind,
    /// URI relative to the root tileset's folder.
    pub uri: String,
}

/// What one frame decided.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Update {
    /// Tiles to draw.
    pub selected: Vec<TileId>,
    /// Requests to start now.
    pub start: Vec<Request>,
    /// Contents to drop now: (tile, content index).
    pub evict: Vec<(TileId, usize)>,
    /// Tiles the traversal evaluated.
    pub visited: usize,
}

/// A streamed tileset.
#[derive(Debug, Clone)]
pub struct TileStream {
    /// The tree so far.
    pub tree: Tree,
    /// Settings.
    pub options: StreamOptions,
    frame: u64,
    in_flight: usize,
    bytes: u64,
    held: Vec<TileId>,
    loaded: usize,
    failed: usize,
    adjusted_sse: f64,
    adjusted_base: f64,
}

/// Counts for a panel or a log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StreamStats {
    /// Tiles known.
    pub tiles: usize,
    /// Contents held.
    pub loaded: usize,
    /// Bytes held.
    pub bytes: u64,
    /// Requests in flight.
    pub in_flight: usize,
    /// Contents or links that failed.
    pub failed: usize,
}

impl TileStream {
    /// A stream from the root tileset JSON read from `uri` (the name relative to the root
    /// folder, e.g. `tileset.json`). Returns the spec problems read around, too.
    pub fn new(
        bytes: &[u8],
        uri: &str,
        options: StreamOptions,
    ) -> Result<(Self, Vec<String>), TilesError> {
        let json = parse_tileset(bytes)?;
        let stream = Self {
            tree: Tree::new(&json, uri),
            options,
            frame: 0,
            in_flight: 0,
            bytes: 0,
            held: Vec::new(),
            loaded: 0,
            failed: 0,
            adjusted_sse: options.maximum_screen_space_error,
            adjusted_base: options.maximum_screen_space_error,
        };
        Ok((stream, json.problems))
    }

    /// Traverses for `camera`, picks what to request and what to evict.
    pub fn update(&mut self, camera: &ViewCamera) -> Update {
        self.frame += 1;
        let Selection {
            selected,
            requests,
            visited,
        } = select(&mut self.tree, camera, self.adjusted_sse, self.frame);
        let mut start = Vec::new();
        for t in requests {
            if self.in_flight >= self.options.max_requests {
                break;
            }
            let tile = &mut self.tree.tiles[t];
            if let Some(link) = &mut tile.link {
                if link.state == LoadState::Unloaded {
                    link.state = LoadState::Loading;
                    start.push(Request {
                        tile: t,
                        kind: RequestKind::Link,
                        uri: link.uri.clone(),
                    });
                    self.in_flight += 1;
                }
                continue;
            }
            for (i, c) in tile.contents.iter_mut().enumerate() {
                if c.state == LoadState::Unloaded && self.in_flight < self.options.max_requests {
                    c.state = LoadState::Loading;
                    start.push(Request {
                        tile: t,
                        kind: RequestKind::Content(i),
                        uri: c.uri.clone(),
                    });
                    self.in_flight += 1;
                }
            }
        }
        let evict = self.evict();
        self.adjust_sse();
        Update {
            selected,
            start,
            evict,
            visited,
        }
    }

    /// Cesium's `memoryAdjustedScreenSpaceError`: while what the view needs exceeds the
    /// budget even after eviction, the threshold rises 2 % a frame (coarser tiles, fewer
    /// bytes); it falls back towards the set threshold once under 90 % of the budget.
    fn adjust_sse(&mut self) {
        let base = self.options.maximum_screen_space_error;
        if self.adjusted_base != base {
            (self.adjusted_base, self.adjusted_sse) = (base, base);
        }
        if self.bytes > self.options.cache_bytes {
            self.adjusted_sse = (self.adjusted_sse * 1.02).min(base.max(1.0) * 1024.0);
        } else if self.bytes < self.options.cache_bytes / 10 * 9 {
            self.adjusted_sse = (self.adjusted_sse / 1.02).max(base);
        }
    }

    /// The threshold the traversal compares against now (see [`TileStream::update`]).
    pub fn memory_adjusted_screen_space_error(&self) -> f64 {
        self.adjusted_sse
    }

    fn evict(&mut self) -> Vec<(TileId, usize)> {
        if self.bytes <= self.options.cache_bytes {
            return Vec::new();
        }
        let tiles = &self.tree.tiles;
        self.held.retain(|t| {
            tiles[*t]
                .contents
                .iter()
                .any(|c| c.state == LoadState::Ready)
        });
        self.held.sort_unstable();
        self.held.dedup();
        let mut held: Vec<(u64, TileId)> = self
            .held
            .iter()
            .filter(|t| tiles[**t].now.touched < self.frame)
            .map(|t| (tiles[*t].now.touched, *t))
            .collect();
        held.sort_unstable();
        let mut out = Vec::new();
        for (_, t) in held {
            if self.bytes <= self.options.cache_bytes {
                break;
            }
            for (i, c) in self.tree.tiles[t].contents.iter_mut().enumerate() {
                if c.state == LoadState::Ready {
                    self.bytes -= c.bytes;
                    self.loaded -= 1;
                    c.state = LoadState::Unloaded;
                    c.bytes = 0;
                    out.push((t, i));
                }
            }
        }
        out
    }

    /// A content request came back with `bytes` of drawable data.
    pub fn content_loaded(&mut self, tile: TileId, index: usize, bytes: u64) {
        let Some(t) = self.tree.tiles.get_mut(tile) else {
            return;
        };
        let first = !t.contents.iter().any(|c| c.state == LoadState::Ready);
        if let Some(c) = t.contents.get_mut(index)
            && c.state == LoadState::Loading
        {
            c.state = LoadState::Ready;
            c.bytes = bytes;
            self.bytes += bytes;
            self.loaded += 1;
            self.in_flight -= 1;
            if first {
                self.held.push(tile);
            }
        }
    }

    /// A request failed; the tile keeps its state `Failed` and is not asked for again.
    pub fn failed(&mut self, request: &Request) {
        let Some(tile) = self.tree.tiles.get_mut(request.tile) else {
            return;
        };
        let state = match request.kind {
            RequestKind::Link => tile.link.as_mut().map(|l| &mut l.state),
            RequestKind::Content(i) => tile.contents.get_mut(i).map(|c| &mut c.state),
        };
        if let Some(s) = state
            && *s == LoadState::Loading
        {
            *s = LoadState::Failed;
            self.in_flight -= 1;
            self.failed += 1;
        }
    }

    /// The implicit tiling a subtree request belongs to (to parse the subtree with).
    pub fn implicit_of(&self, tile: TileId) -> Option<&ImplicitJson> {
        match &self.tree.tiles.get(tile)?.link.as_ref()?.link {
            Link::Subtree { tiling, .. } => Some(&self.tree.implicit[*tiling].json),
            Link::External => None,
        }
    }

    /// A link request came back: an external tileset JSON or a subtree file (its external
    /// buffers already fetched). On an error the link is marked failed and the error
    /// returned for the caller's event.
    pub fn link_loaded(
        &mut self,
        request: &Request,
        bytes: &[u8],
        buffers: Vec<Vec<u8>>,
    ) -> Result<Vec<String>, TilesError> {
        let result = self.attach(request, bytes, buffers);
        let Some(link) = self
            .tree
            .tiles
            .get_mut(request.tile)
            .and_then(|t| t.link.as_mut())
        else {
            return result;
        };
        if link.state != LoadState::Loading {
            return result;
        }
        self.in_flight -= 1;
        link.state = if result.is_ok() {
            LoadState::Ready
        } else {
            self.failed += 1;
            LoadState::Failed
        };
        result
    }

    fn attach(
        &mut self,
        request: &Request,
        bytes: &[u8],
        buffers: Vec<Vec<u8>>,
    ) -> Result<Vec<String>, TilesError> {
        let t = request.tile;
        match self
            .tree
            .tiles
            .get(t)
            .and_then(|x| x.link.as_ref())
            .map(|l| l.link.clone())
        {
            Some(Link::External) => {
                self.check_chain(t, &request.uri)?;
                let json: TilesetJson = parse_tileset(bytes)?;
                self.tree.attach_external(t, &json, &request.uri);
                Ok(json.problems)
            }
            Some(Link::Subtree { tiling, .. }) => {
                let json = self.tree.implicit[tiling].json.clone();
                let subtree = SubtreeFile::parse(bytes)?.finish(&json, buffers)?;
                self.tree.attach_subtree(t, &subtree)?;
                Ok(Vec::new())
            }
            None => Err(TilesError::Json(format!("{}: not a link", request.uri))),
        }
    }

    fn check_chain(&self, t: TileId, uri: &str) -> Result<(), TilesError> {
        let mut depth = 0;
        let mut at = self.tree.tiles[t].parent;
        let root_file = self.tree.tiles[0].id.split('#').next().unwrap_or_default();
        if uri == root_file {
            return Err(TilesError::Json(format!(
                "{uri}: external tilesets form a cycle"
            )));
        }
        while let Some(p) = at {
            let tile = &self.tree.tiles[p];
            if let Some(l) = &tile.link
                && matches!(l.link, Link::External)
            {
                depth += 1;
                if l.uri == uri {
                    return Err(TilesError::Json(format!(
                        "{uri}: external tilesets form a cycle"
                    )));
                }
            }
            at = tile.parent;
        }
        if depth >= self.options.max_external_depth {
            return Err(TilesError::Json(format!(
                "{uri}: external tilesets nested deeper than {depth}"
            )));
        }
        Ok(())
    }

    /// Counts (kept as requests come and go, so reading them costs nothing).
    pub fn stats(&self) -> StreamStats {
        StreamStats {
            tiles: self.tree.tiles.len(),
            loaded: self.loaded,
            bytes: self.bytes,
            in_flight: self.in_flight,
            failed: self.failed,
        }
    }

    /// Whether nothing is in flight.
    pub fn idle(&self) -> bool {
        self.in_flight == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    /// A root with four ADD children, each 1 000 bytes once loaded, seen from above.
    fn four_children(budget: u64) -> (TileStream, ViewCamera) {
        let child = |x: f64| {
            format!(
                r#"{{"boundingVolume":{{"box":[{x},0,0,1,0,0,0,1,0,0,0,1]}},"geometricError":0,"content":{{"uri":"c{x}.glb"}}}}"#
            )
        };
        let json = format!(
            r#"{{"asset":{{"version":"1.1"}},"geometricError":1000,"root":{{"boundingVolume":{{"box":[0,0,0,10,0,0,0,10,0,0,0,10]}},
            "geometricError":100,"refine":"ADD","children":[{},{},{},{}]}}}}"#,
            child(-6.0),
            child(-2.0),
            child(2.0),
            child(6.0)
        );
        let options = StreamOptions {
            cache_bytes: budget,
            max_requests: 2,
            ..Default::default()
        };
        let (stream, problems) = TileStream::new(json.as_bytes(), "tileset.json", options).unwrap();
        assert!(problems.is_empty());
        let camera = ViewCamera::new(
            DVec3::new(0.0, 0.0, 30.0),
            -DVec3::Z,
            DVec3::Y,
            1.2,
            [800.0, 600.0],
        );
        (stream, camera)
    }

    fn serve_all(stream: &mut TileStream, update: &Update) {
        for r in &update.start {
            if let RequestKind::Content(i) = r.kind {
                stream.content_loaded(r.tile, i, 1000);
            }
        }
    }

    #[test]
    fn requests_stay_under_the_cap_nearest_first() {
        let (mut stream, camera) = four_children(u64::MAX);
        let first = stream.update(&camera);
        assert_eq!(first.start.len(), 2, "at most two in flight");
        let mut nearest: Vec<&str> = first.start.iter().map(|r| r.uri.as_str()).collect();
        nearest.sort_unstable();
        assert_eq!(nearest, ["c-2.glb", "c2.glb"], "the nearest first");
        assert_eq!(
            stream.update(&camera).start.len(),
            0,
            "none more while two are out"
        );
        serve_all(&mut stream, &first);
        let second = stream.update(&camera);
        assert_eq!(second.start.len(), 2);
        serve_all(&mut stream, &second);
        assert_eq!(stream.update(&camera).selected.len(), 4);
        assert_eq!(stream.stats().loaded, 4);
    }

    #[test]
    fn the_budget_evicts_what_is_out_of_view_least_recent_first() {
        let (mut stream, camera) = four_children(2500);
        for _ in 0..4 {
            let u = stream.update(&camera);
            serve_all(&mut stream, &u);
        }
        // All four are in view: nothing can go, so the threshold rises instead.
        assert_eq!(stream.stats().bytes, 4000);
        assert!(stream.memory_adjusted_screen_space_error() > 16.0);
        // A new threshold from the user replaces the adjusted one at once.
        stream.options.maximum_screen_space_error = 40.0;
        stream.update(&camera);
        assert!(stream.memory_adjusted_screen_space_error() >= 40.0);
        // Looking away: the children leave the view and are evicted down to the budget.
        let away = ViewCamera::new(
            DVec3::new(0.0, 0.0, 30.0),
            DVec3::Z,
            DVec3::Y,
            1.2,
            [800.0, 600.0],
        );
        let u = stream.update(&away);
        assert_eq!(u.evict.len(), 2);
        assert!(stream.stats().bytes <= 2500);
        assert_eq!(stream.stats().loaded, 2, "the counts follow the evictions");
    }

    #[test]
    fn a_cycle_of_external_tilesets_is_an_error() {
        let json = br#"{"asset":{"version":"1.0"},"geometricError":100,"root":{"boundingVolume":{"sphere":[0,0,0,10]},
            "geometricError":10,"refine":"ADD","content":{"uri":"tileset.json"}}}"#;
        let (mut stream, _) =
            TileStream::new(json, "tileset.json", StreamOptions::default()).unwrap();
        let camera = ViewCamera::new(
            DVec3::new(0.0, 0.0, 50.0),
            -DVec3::Z,
            DVec3::Y,
            1.0,
            [800.0, 600.0],
        );
        let u = stream.update(&camera);
        assert_eq!(u.start[0].kind, RequestKind::Link);
        let err = stream
            .link_loaded(&u.start[0], json, Vec::new())
            .unwrap_err();
        assert!(err.to_string().contains("cycle"), "{err}");
        assert_eq!(stream.stats().failed, 1);
        assert!(
            stream.update(&camera).start.is_empty(),
            "a failed link is not asked for again"
        );
    }
}
