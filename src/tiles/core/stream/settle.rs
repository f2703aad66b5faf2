//! Running a stream to a settled state without a window: requests are fetched at once by a
//! closure (files, memory, …) and content is checked (b3dm header, glTF parse), until a
//! frame starts no request and selects what the one before selected. This is what
//! `cesium-view --selected` waits for in CesiumJS, so the two selections compare.

use super::b3dm::{ContentKind, parse_b3dm, sniff};
use super::camera::ViewCamera;
use super::driver::{Request, RequestKind, TileStream};
use super::read::Refine;
use super::tree::TileId;
use crate::tiles::core::TilesError;

/// A request that failed.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// The tile's id.
    pub tile: String,
    /// The URI.
    pub uri: String,
    /// Why.
    pub error: String,
}

/// One selected tile, shaped like an entry of `cesium-view --selected`'s `selected`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SelectedTile {
    /// `file#/pointer`.
    pub tile: String,
    /// First content URI.
    pub content_uri: Option<String>,
    /// All content URIs.
    pub content_uris: Vec<String>,
    /// Depth as the oracle counts it.
    pub depth: u32,
    /// `{level, x, y[, z]}` of an implicit tile.
    pub implicit: Option<serde_json::Value>,
    /// `ADD` or `REPLACE`.
    pub refine: &'static str,
    /// Scaled geometric error.
    pub geometric_error: f64,
    /// This frame's screen-space error.
    pub screen_space_error: f64,
    /// Distance from the camera to the volume.
    pub distance_to_camera: f64,
}

/// The result of [`settle`].
#[derive(Debug, Clone, PartialEq)]
pub struct Settled {
    /// Frames run.
    pub frames: usize,
    /// Whether it settled within the frame limit.
    pub settled: bool,
    /// The final selection, sorted as the oracle sorts it.
    pub selected: Vec<SelectedTile>,
    /// Failed requests.
    pub failures: Vec<Failure>,
    /// Tiles the last frame evaluated.
    pub visited: usize,
}

/// Describes a tile for a report.
pub fn describe(stream: &TileStream, t: TileId) -> SelectedTile {
    let tile = &stream.tree.tiles[t];
    let uris: Vec<String> = tile.contents.iter().map(|c| strip_query(&c.uri)).collect();
    SelectedTile {
        tile: tile.id.clone(),
        content_uri: uris.first().cloned(),
        content_uris: uris,
        depth: tile.depth,
        implicit: tile
            .implicit
            .map(|c| serde_json::json!({"level": c.level, "x": c.x, "y": c.y, "z": c.z})),
        refine: match tile.refine {
            Refine::Add => "ADD",
            Refine::Replace => "REPLACE",
        },
        geometric_error: tile.geometric_error,
        screen_space_error: tile.now.sse,
        distance_to_camera: tile.now.distance,
    }
}

fn strip_query(uri: &str) -> String {
    uri.split(['?', '#']).next().unwrap_or(uri).to_string()
}

/// Checks a content file and returns the bytes it holds for the cache.
pub fn check_content(bytes: &[u8]) -> Result<u64, TilesError> {
    match sniff(bytes) {
        ContentKind::Glb => {
            crate::tiles::core::content::parse_gltf(bytes).map(|_| bytes.len() as u64)
        }
        ContentKind::Gltf => {
            crate::tiles::core::content::parse_gltf(bytes).map(|_| bytes.len() as u64)
        }
        ContentKind::B3dm => {
            let b = parse_b3dm(bytes)?;
            crate::tiles::core::content::parse_gltf(b.glb).map(|_| bytes.len() as u64)
        }
        ContentKind::Tileset | ContentKind::Subtree => Err(TilesError::Content(
            "a tileset or subtree where drawable content was expected".into(),
        )),
        ContentKind::Unsupported(kind) => Err(TilesError::Content(format!(
            "{kind} content is not drawn by this crate"
        ))),
    }
}

/// Fetches `request` with `fetch` and reports it to the stream.
pub fn serve(
    stream: &mut TileStream,
    request: &Request,
    fetch: &mut dyn FnMut(&str) -> Result<Vec<u8>, String>,
) -> Result<(), Failure> {
    let failure = |error: String, stream: &TileStream| Failure {
        tile: stream.tree.tiles[request.tile].id.clone(),
        uri: request.uri.clone(),
        error,
    };
    let bytes = match fetch(&request.uri) {
        Ok(b) => b,
        Err(e) => {
            stream.failed(request);
            return Err(failure(e, stream));
        }
    };
    match request.kind {
        RequestKind::Content(i) => match check_content(&bytes) {
            Ok(n) => {
                stream.content_loaded(request.tile, i, n);
                Ok(())
            }
            Err(e) => {
                stream.failed(request);
                Err(failure(e.to_string(), stream))
            }
        },
        RequestKind::Link => {
            let mut buffers = Vec::new();
            if stream.implicit_of(request.tile).is_some() {
                let external = super::implicit::SubtreeFile::parse(&bytes)
                    .map(|f| f.external_buffers())
                    .unwrap_or_default();
                let base = super::tree::folder(&request.uri).to_string();
                for (_, uri) in external {
                    buffers.push(fetch(&super::tree::resolve(&base, &uri)).unwrap_or_default());
                }
            }
            stream
                .link_loaded(request, &bytes, buffers)
                .map(|_| ())
                .map_err(|e| failure(e.to_string(), stream))
        }
    }
}

/// Runs frames for a still `camera` until the selection settles (or `max_frames`).
pub fn settle(
    stream: &mut TileStream,
    camera: &ViewCamera,
    fetch: &mut dyn FnMut(&str) -> Result<Vec<u8>, String>,
    max_frames: usize,
) -> Settled {
    let mut failures = Vec::new();
    let mut last: Option<Vec<TileId>> = None;
    let mut frames = 0;
    let mut visited = 0;
    while frames < max_frames {
        frames += 1;
        let update = stream.update(camera);
        visited = update.visited;
        let quiet = update.start.is_empty() && stream.idle();
        for request in &update.start {
            if let Err(f) = serve(stream, request, fetch) {
                failures.push(f);
            }
        }
        let same = last.as_ref() == Some(&update.selected);
        last = Some(update.selected);
        if quiet && same {
            break;
        }
    }
    let mut selected: Vec<SelectedTile> = last
        .unwrap_or_default()
        .into_iter()
        .map(|t| describe(stream, t))
        .collect();
    selected.sort_by(|a, b| {
        (a.depth, &a.content_uri, &a.tile).cmp(&(b.depth, &b.content_uri, &b.tile))
    });
    Settled {
        frames,
        settled: frames < max_frames,
        selected,
        failures,
        visited,
    }
}

/// A fetcher that reads URIs as files below `dir`, refusing anything outside it or with a
/// scheme (the headless runs are offline).
pub fn files_below(dir: &std::path::Path) -> impl FnMut(&str) -> Result<Vec<u8>, String> + use<> {
    let dir = dir.to_path_buf();
    move |uri: &str| {
        let path = uri.split(['?', '#']).next().unwrap_or(uri);
        if path.contains("://") || path.starts_with('/') || path.split('/').any(|s| s == "..") {
            return Err(format!("{uri}: outside the tileset folder (or not a file)"));
        }
        std::fs::read(dir.join(path)).map_err(|e| format!("{uri}: {e}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tiles::core::stream::StreamOptions;
    use glam::DVec3;

    /// Every byte of a tileset, a subtree and a b3dm flipped or cut, one at a time, through
    /// the whole stream: errors, never a panic or a hang.
    #[test]
    fn damaged_files_are_errors_not_panics() {
        let tileset = br#"{"asset":{"version":"1.1"},"geometricError":100,"root":{"boundingVolume":{"box":[0,0,0,4,0,0,0,4,0,0,0,1]},
            "geometricError":10,"refine":"ADD","content":{"uri":"c/{level}/{x}/{y}.glb"},
            "implicitTiling":{"subdivisionScheme":"QUADTREE","subtreeLevels":2,"availableLevels":4,"subtrees":{"uri":"s/{level}/{x}/{y}.json"}}}}"#;
        let subtree = br#"{"tileAvailability":{"constant":1},"contentAvailability":[{"constant":1}],"childSubtreeAvailability":{"constant":1}}"#;
        let mut b3dm = b"b3dm".to_vec();
        let table = br#"{"BATCH_LENGTH":0,"RTC_CENTER":[1,2,3]}"#;
        let glb = b"glTF\x02\0\0\0\x0c\0\0\0";
        for v in [
            1u32,
            (28 + table.len() + glb.len()) as u32,
            table.len() as u32,
            0,
            0,
            0,
        ] {
            b3dm.extend(v.to_le_bytes());
        }
        b3dm.extend(table);
        b3dm.extend(glb);
        let camera = ViewCamera::new(
            DVec3::new(0.0, 0.0, 20.0),
            -DVec3::Z,
            DVec3::Y,
            1.0,
            [800.0, 600.0],
        );
        let run = |t: &[u8], s: &[u8], c: &[u8]| {
            let Ok((mut stream, _)) = TileStream::new(t, "tileset.json", StreamOptions::default())
            else {
                return;
            };
            let mut fetch = |uri: &str| -> Result<Vec<u8>, String> {
                Ok(if uri.starts_with('s') {
                    s.to_vec()
                } else {
                    c.to_vec()
                })
            };
            settle(&mut stream, &camera, &mut fetch, 200);
        };
        let damaged = |bytes: &[u8], i: usize| -> [Vec<u8>; 2] {
            let mut flipped = bytes.to_vec();
            flipped[i] ^= 0x5a;
            [flipped, bytes[..i].to_vec()]
        };
        run(tileset, subtree, &b3dm);
        for i in 0..tileset.len() {
            for t in damaged(tileset, i) {
                run(&t, subtree, &b3dm);
            }
        }
        for i in 0..subtree.len() {
            for s in damaged(subtree, i) {
                run(tileset, &s, &b3dm);
            }
        }
        for i in 0..b3dm.len() {
            for c in damaged(&b3dm, i) {
                assert!(check_content(&c).is_err() || c == b3dm);
            }
        }
    }
}
