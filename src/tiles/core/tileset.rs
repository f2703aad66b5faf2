//! Step 5, the tileset JSON: 3D Tiles 1.1 `tileset.json` types (what this crate writes and
//! reads back), with boxes in the z-up tile frame.

use glam::{DVec3, Vec3};
use serde::{Deserialize, Serialize};

use crate::gis::core::crs::y_up_to_enu;

/// A `tileset.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Tileset {
    /// `asset`.
    pub asset: Asset,
    /// The error of showing nothing: when the root's screen-space error is below the
    /// threshold with this error, a viewer draws nothing.
    pub geometric_error: f64,
    /// The root tile.
    pub root: Tile,
}

/// `asset`: the version and who wrote it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Asset {
    /// "1.1".
    pub version: String,
    /// The writer.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generator: Option<String>,
}

/// One tile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Tile {
    /// Contains the content and every child.
    pub bounding_volume: BoundingVolume,
    /// The error, in metres, of drawing this tile instead of refining it (0 for a leaf).
    pub geometric_error: f64,
    /// `REPLACE` or `ADD` (written on the root, inherited below).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refine: Option<String>,
    /// The content file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub content: Option<Content>,
    /// The root's ENU → ECEF transform (column-major) for a georeferenced scene.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transform: Option<[f64; 16]>,
    /// Children.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub children: Vec<Tile>,
    /// What the exporter measured (see [`TileExtras`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extras: Option<TileExtras>,
}

/// A tile's `extras`: the measured distance behind its geometric error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct TileExtras {
    /// A distance (metres) from the full detail below to the content that some point has.
    pub hausdorff_lower: f64,
    /// No point of the full detail below is farther than this from the content.
    pub hausdorff_upper: f64,
    /// Triangles of the content.
    pub triangles: usize,
}

/// `content`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Content {
    /// Relative to the tileset JSON.
    pub uri: String,
}

/// `boundingVolume`: an oriented box (centre, then x, y, z half axes) in the tile frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoundingVolume {
    /// The 12 numbers.
    #[serde(rename = "box")]
    pub values: [f64; 12],
}

impl BoundingVolume {
    /// The axis-aligned box of y-up scene bounds `lo..hi` in the z-up tile frame, padded by
    /// `pad` metres on every side.
    ///
    /// ```
    /// use bevy_walkthrough::tiles::tileset::BoundingVolume;
    /// use glam::Vec3;
    /// // y-up (x east, y up, z south) → z-up (x east, y north, z up).
    /// let b = BoundingVolume::from_y_up(Vec3::new(0.0, 0.0, -4.0), Vec3::new(2.0, 10.0, 0.0), 0.0);
    /// assert_eq!(b.values, [1.0, 2.0, 5.0, 1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 5.0]);
    /// assert!(b.contains_y_up(Vec3::new(1.0, 5.0, -1.0)) && !b.contains_y_up(Vec3::new(1.0, 5.0, 1.0)));
    /// ```
    pub fn from_y_up(lo: Vec3, hi: Vec3, pad: f64) -> Self {
        let (a, b) = (y_up_to_enu(lo), y_up_to_enu(hi));
        let (lo, hi) = (a.min(b), a.max(b));
        let c = (lo + hi) * 0.5;
        let h = (hi - lo) * 0.5 + DVec3::splat(pad);
        Self {
            values: [c.x, c.y, c.z, h.x, 0.0, 0.0, 0.0, h.y, 0.0, 0.0, 0.0, h.z],
        }
    }

    /// The centre and half extents, assuming the box is axis-aligned (as written here).
    pub fn centre_half(&self) -> (DVec3, DVec3) {
        let v = &self.values;
        (DVec3::new(v[0], v[1], v[2]), DVec3::new(v[3], v[7], v[11]))
    }

    /// Whether a y-up scene point is inside the (axis-aligned) box.
    pub fn contains_y_up(&self, p: Vec3) -> bool {
        let (c, h) = self.centre_half();
        ((y_up_to_enu(p) - c).abs() - h).max_element() <= 1e-9
    }
}
