//! The exporter: tile the scene ([`super::tiling`]), build and measure every tile's content
//! bottom-up ([`super::hlod`]), write each as it is done ([`super::content`]) and the
//! `tileset.json` last ([`super::tileset`]). Memory holds the scene and, at any time, the
//! contents of the tiles on the path being built.

use std::path::{Path, PathBuf};

use glam::Vec3;

use super::TilesError;
use super::content::{ContentStats, write_glb};
use super::hlod::{self, HlodOptions};
use super::metadata::Schema;
use super::scene::TileScene;
use super::tileset::{Asset, BoundingVolume, Content, Tile, TileExtras, Tileset};
use super::tiling::{self, TileTree, TilingOptions};
use crate::gis::core::crs::enu_to_y_up;
use crate::lod::core::metrics::HausdorffBound;
use crate::mesh::core::MeshData;

/// The `asset.generator` this exporter writes; a folder whose tileset has it may be
/// overwritten.
pub const GENERATOR: &str = concat!("bevy_walkthrough ", env!("CARGO_PKG_VERSION"));

/// Bounding boxes are padded by this much (metres) for `f32` rounding of the content.
const PAD: f64 = 0.01;

/// How to export.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExportOptions {
    /// The tile budgets; `hlod.max_triangles` and `max_bytes` follow them.
    pub tiling: TilingOptions,
    /// How inner tiles are simplified and measured.
    pub hlod: HlodOptions,
}

/// What an export reports as it goes.
#[derive(Debug, Clone, PartialEq)]
pub enum Progress {
    /// The tree is made.
    Tiled {
        /// Tiles.
        tiles: usize,
        /// Levels below the root.
        depth: u32,
    },
    /// One more tile is written.
    Tile {
        /// Tiles written so far.
        done: usize,
        /// All tiles.
        total: usize,
    },
}

/// One written tile.
#[derive(Debug, Clone, PartialEq)]
pub struct TileReport {
    /// Its name (the content file is `tiles/{name}.glb`).
    pub name: String,
    /// Level (root 0).
    pub depth: u32,
    /// Whether it is a leaf (full detail).
    pub leaf: bool,
    /// Bounds on the distance from the full detail below to its content (0 for a leaf).
    pub measured: HausdorffBound,
    /// The geometric error written.
    pub geometric_error: f64,
    /// What its `.glb` holds.
    pub content: ContentStats,
}

/// What an export wrote.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ExportReport {
    /// Every tile, parents after their children.
    pub tiles: Vec<TileReport>,
    /// Pieces items over the budget were cut into.
    pub pieces: usize,
    /// Triangles of the full detail.
    pub triangles: usize,
    /// Features.
    pub features: usize,
    /// Bytes of all files.
    pub bytes: usize,
    /// The `tileset.json`.
    pub tileset: PathBuf,
}

/// Exports `scene` as a 3D Tiles 1.1 tileset in `out` (created if missing; a folder with a
/// tileset this exporter wrote is replaced; any other non-empty folder is refused).
pub fn export(
    mut scene: TileScene,
    options: &ExportOptions,
    out: &Path,
    progress: &mut dyn FnMut(&Progress),
) -> Result<ExportReport, TilesError> {
    scene.validate()?;
    prepare(out)?;
    let mut hlod = options.hlod;
    hlod.max_triangles = options.tiling.max_triangles;
    hlod.max_bytes = options.tiling.max_bytes;
    let pieces = tiling::split_items(&mut scene, &options.tiling);
    let tree = tiling::build_tree(&scene, &options.tiling);
    progress(&Progress::Tiled {
        tiles: tree.nodes.len(),
        depth: tree.depth(),
    });
    let mut run = Run {
        scene: &scene,
        tree: &tree,
        schema: Schema::infer(&scene.class, &scene.features),
        hlod,
        out,
        report: ExportReport {
            pieces,
            triangles: scene.triangle_count(),
            features: scene.features.len(),
            ..ExportReport::default()
        },
        progress,
    };
    let (_, mut root) = run.tile(0)?;
    root.refine = Some("REPLACE".into());
    root.transform = scene.frame.map(|f| f.enu_to_ecef().to_cols_array());
    // The error of drawing nothing at all: the root box's diagonal.
    let (_, half) = root.bounding_volume.centre_half();
    let tileset = Tileset {
        asset: Asset {
            version: "1.1".into(),
            generator: Some(GENERATOR.into()),
        },
        geometric_error: (2.0 * half.length()).max(root.geometric_error),
        root,
    };
    let json = serde_json::to_vec_pretty(&tileset).map_err(|e| TilesError::Json(e.to_string()))?;
    let mut report = run.report;
    report.tileset = out.join("tileset.json");
    let staged = out.join("tileset.json.part");
    std::fs::write(&staged, &json).map_err(|e| TilesError::io(&staged, e))?;
    std::fs::rename(&staged, &report.tileset).map_err(|e| TilesError::io(&report.tileset, e))?;
    report.bytes += json.len();
    Ok(report)
}

/// Makes `out` ready: created, or emptied of an earlier export of ours.
fn prepare(out: &Path) -> Result<(), TilesError> {
    let io = |e| TilesError::io(out, e);
    if out.exists() {
        let mut entries = std::fs::read_dir(out).map_err(io)?;
        if entries.next().is_some() {
            if !written_by_us(&out.join("tileset.json")) {
                return Err(TilesError::NotOurs(out.display().to_string()));
            }
            let tiles = out.join("tiles");
            if tiles.exists() {
                std::fs::remove_dir_all(&tiles).map_err(|e| TilesError::io(&tiles, e))?;
            }
        }
    }
    let tiles = out.join("tiles");
    std::fs::create_dir_all(&tiles).map_err(|e| TilesError::io(&tiles, e))
}

fn written_by_us(tileset: &Path) -> bool {
    std::fs::read(tileset)
        .ok()
        .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
        .is_some_and(|t| {
            t["asset"]["generator"]
                .as_str()
                .is_some_and(|g| g.starts_with("bevy_walkthrough"))
        })
}

/// One export in progress.
struct Run<'a> {
    scene: &'a TileScene,
    tree: &'a TileTree,
    schema: Schema,
    hlod: HlodOptions,
    out: &'a Path,
    report: ExportReport,
    progress: &'a mut dyn FnMut(&Progress),
}

impl Run<'_> {
    /// Builds, measures and writes tile `n` and everything below it; returns its content
    /// (for its parent) and its JSON.
    fn tile(&mut self, n: usize) -> Result<(MeshData, Tile), TilesError> {
        let node = &self.tree.nodes[n];
        let mut children = Vec::new();
        let mut contents = Vec::new();
        for &c in &node.children {
            let (content, tile) = self.tile(c as usize)?;
            contents.push(content);
            children.push(tile);
        }
        let (content, measured) = if children.is_empty() {
            (
                hlod::leaf_content(self.scene, &node.items),
                Default::default(),
            )
        } else {
            let refs: Vec<&MeshData> = contents.iter().collect();
            let content = hlod::inner_content(&refs, &self.hlod);
            drop(contents);
            let items = self.tree.items_below(n);
            let d = hlod::full_detail_distance(self.scene, &items, &content, &self.hlod);
            (content, d)
        };
        let geometric_error =
            hlod::geometric_error(measured.upper, children.iter().map(|c| c.geometric_error));
        let (lo, hi) = content.bounds().unwrap_or_default();
        let (lo, hi) = children.iter().fold((lo, hi), |(lo, hi), c| {
            let (cl, ch) = y_up_bounds(&c.bounding_volume);
            (lo.min(cl), hi.max(ch))
        });
        let uri = format!("tiles/{}.glb", node.name);
        let (bytes, stats) = write_glb(&content, (lo + hi) * 0.5, self.scene, &self.schema)?;
        let path = self.out.join(&uri);
        std::fs::write(&path, &bytes).map_err(|e| TilesError::io(&path, e))?;
        self.report.bytes += bytes.len();
        self.report.tiles.push(TileReport {
            name: node.name.clone(),
            depth: node.depth,
            leaf: children.is_empty(),
            measured,
            geometric_error,
            content: stats,
        });
        (self.progress)(&Progress::Tile {
            done: self.report.tiles.len(),
            total: self.tree.nodes.len(),
        });
        let tile = Tile {
            bounding_volume: BoundingVolume::from_y_up(lo, hi, PAD),
            geometric_error,
            refine: None,
            content: Some(Content { uri }),
            transform: None,
            children,
            extras: Some(TileExtras {
                hausdorff_lower: f64::from(measured.lower),
                hausdorff_upper: f64::from(measured.upper),
                triangles: stats.triangles,
            }),
        };
        Ok((content, tile))
    }
}

/// The y-up scene bounds of a box written by [`BoundingVolume::from_y_up`] (padding kept).
fn y_up_bounds(b: &BoundingVolume) -> (Vec3, Vec3) {
    let (c, h) = b.centre_half();
    let (a, b) = (enu_to_y_up(c - h), enu_to_y_up(c + h));
    (a.min(b), a.max(b))
}
