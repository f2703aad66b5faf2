//! Pulling footprints up into white-model buildings (paper III.B, "use the pull white mold
//! method"): one [`Polygon`] becomes walls, a roof and an optional floor in one
//! [`MeshData`].
//!
//! # Frames and axes
//!
//! All geometry is built in `f64` east-north-up metres relative to an `anchor` (the
//! building's own origin, e.g. its [`centroid`], or a block's centre for a [`Batch`]), so a
//! footprint 20 km from the scene origin loses nothing. Only the finished mesh is turned into
//! `MeshData`'s `f32`, in Bevy's y-up axes: `(x, y, z) = (east, up, −north)` (see
//! `enu_to_y_up`). That map is a proper rotation (determinant +1), so the faces that are
//! counter-clockwise seen from outside in east-north-up stay counter-clockwise, and the
//! outward normals stay outward.
//!
//! # Steps
//!
//! 1. **Rings** (`rings`): each ring is checked (at least 3 finite points), moved to the
//!    anchor, cleaned of repeated points, spikes and exactly collinear points (the ones earcut
//!    would drop, which would leave a wall edge no cap triangle meets), and wound outer
//!    counter-clockwise, holes clockwise (rings wound the other way are reversed). A ring
//!    without area, or thinner than a millimetre on average (a sliver), is an error.
//! 2. **Triangulation** (`simple`, `triangulate`): rings that cross, overlap or touch are an
//!    error (a touching point would join four walls at one edge); earcut triangulates with
//!    holes; the triangles must cover exactly the net footprint area (else a hole lies
//!    outside) and meet every ring edge (they are split where earcut dropped a point that
//!    became collinear when it bridged a hole).
//! 3. **Roof choice** (`heights`): the roof is a height function over the footprint,
//!    `eave + tan(pitch) · min_k d_k(p)`, with `d_k` the distance inside from the sides of the
//!    footprint's minimum-area bounding rectangle: no sides for [`Roof::Flat`], the two long
//!    sides for [`Roof::Gable`] (a ridge along the long axis), all four for [`Roof::Hip`] (a
//!    ridge shorter by the width, a point over a square). A gable or hip roof needs a
//!    footprint without holes whose area is at least [`MIN_RECTANGULARITY`] of its bounding
//!    rectangle's; otherwise the roof is flat and [`BuildingSummary::fallback`] says why.
//! 4. **Creases** (`split`): the triangles are cut along the ridge and hip lines, so each
//!    piece lies in one roof plane; cut points are shared by edge, so the result has no
//!    T-junctions and the wall tops follow the roof exactly. Points within a millimetre of a
//!    crease count as on it and cut points within 0.1 mm of one already on it are that one,
//!    so no two points are close enough for the `f32` mesh to merge them.
//! 5. **Emission** (`walls`, `roof`): walls (one quad strip per ring edge, own vertices,
//!    outward normals), the roof planes and the floor, then the axis change (`builder`).
//!    Textures repeat once per storey: on the walls `u` runs along the ring and `v` is minus
//!    the height above the base, both over the storey height (`v` decreases upward because
//!    `MeshData` UVs follow images, whose rows grow downward: an upright facade image stands
//!    upright); the flat roof and floor use `(x, −y) / storey height`. Tangents carry the
//!    crate's handedness (`w · (N × T)` points to decreasing `v`, see `texturing`).
//!
//! # Why earcut
//!
//! Building footprints are small simple polygons, often with holes (courtyards). Earcut
//! (`earcutr`, the Rust port of Mapbox's earcut) triangulates them with holes directly, never
//! fails on the small defects real data has (repeated or collinear points), needs no Steiner
//! points, and runs in close to linear time for the tens to hundreds of points a footprint
//! has (z-order hashing above 80 points), which matters at a million footprints. A
//! constrained Delaunay triangulation (`spade`) would add well-shaped triangles (no slivers)
//! and exact predicates that keep every input edge; a flat roof cap is drawn once and never
//! deformed, so triangle shape does not matter here, and the rest is checked instead: the
//! rings must be simple before, and the triangles must cover the net area and meet every
//! ring edge after.
//!
//! ```
//! use bevy_walkthrough::gis::Polygon;
//! use bevy_walkthrough::gis::extrude::{BuildingShape, Roof, RoofKind, centroid, extrude};
//! use glam::DVec2;
//! let square = Polygon {
//!     outer: vec![DVec2::new(0.0, 0.0), DVec2::new(10.0, 0.0), DVec2::new(10.0, 10.0), DVec2::new(0.0, 10.0)],
//!     holes: vec![],
//! };
//! let shape = BuildingShape { roof: Roof::Hip { pitch: 30.0 }, floor: true, ..BuildingShape::new(0.0, 9.0) };
//! let house = extrude(&square, centroid(&square).unwrap(), &shape).unwrap();
//! assert_eq!(house.summary.roof, RoofKind::Hip);
//! assert!((house.summary.cap_area - 100.0).abs() < 1e-9);
//! assert!(house.mesh.is_surface());
//! ```

mod batch;
mod builder;
mod error;
mod heights;
mod obb;
mod rings;
mod roof;
mod simple;
mod split;
mod triangulate;
mod walls;

#[cfg(test)]
mod tests;

use glam::DVec2;

use super::Polygon;
use crate::mesh::core::MeshData;

pub use batch::{Batch, BatchEntry};
pub use error::ExtrudeError;
pub use rings::centroid;

/// The smallest ratio of footprint area to the area of its minimum-area bounding rectangle
/// for which a gable or hip roof is built; below it the roof falls back to flat.
pub const MIN_RECTANGULARITY: f64 = 0.9;

/// Metres per storey when nothing else says: [`BuildingShape::new`] uses it.
pub const DEFAULT_STOREY_HEIGHT: f64 = 3.0;

/// The roof to build on top of the walls. Pitches are in degrees from the horizontal, in
/// `(0, 90)`; every sloped plane has the same pitch, so a gable or hip roof on a footprint of
/// width `w` (the short side of its bounding rectangle) has its ridge `tan(pitch) · w / 2`
/// above the eaves.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Roof {
    /// A flat roof at the eaves.
    #[default]
    Flat,
    /// Two planes meeting at a ridge along the long axis; the walls of the short sides rise
    /// into triangular gables.
    Gable {
        /// Pitch in degrees.
        pitch: f64,
    },
    /// Four planes: two from the long sides meeting a ridge shorter than the building by its
    /// width, two from the short sides (a pyramid over a square).
    Hip {
        /// Pitch in degrees.
        pitch: f64,
    },
}

/// Which roof was built, without its pitch: what callers count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RoofKind {
    /// [`Roof::Flat`].
    Flat,
    /// [`Roof::Gable`].
    Gable,
    /// [`Roof::Hip`].
    Hip,
}

/// Why a gable or hip roof was built flat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RoofFallback {
    /// The footprint has holes.
    Holes,
    /// The footprint is too far from a rectangle: its area over its minimum-area bounding
    /// rectangle's is below [`MIN_RECTANGULARITY`].
    NotRectangular {
        /// The ratio found.
        rectangularity: f64,
    },
}

/// How to pull one footprint up. Heights are metres in the anchor's up axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BuildingShape {
    /// Height of the bottom of the walls (the ground, or a PolygonZ's z).
    pub base: f64,
    /// Height of the eaves: the top of the walls, the flat roof, or where a sloped roof starts.
    pub top: f64,
    /// The roof.
    pub roof: Roof,
    /// Whether to close the bottom with a floor facing down (a closed solid).
    pub floor: bool,
    /// Metres per storey: the facade texture repeats once per storey in both directions, and
    /// roof and floor textures once per `storey_height` metres.
    pub storey_height: f64,
}

impl BuildingShape {
    /// A flat-roofed shape from `base` to `top`, no floor, [`DEFAULT_STOREY_HEIGHT`].
    pub fn new(base: f64, top: f64) -> Self {
        BuildingShape {
            base,
            top,
            roof: Roof::Flat,
            floor: false,
            storey_height: DEFAULT_STOREY_HEIGHT,
        }
    }

    /// Checks the numbers: finite, `top > base`, a positive storey height, pitches in `(0, 90)`.
    pub fn validate(&self) -> Result<(), ExtrudeError> {
        let (base, top) = (self.base, self.top);
        if !(base.is_finite() && top.is_finite() && top > base) {
            return Err(ExtrudeError::BadHeights { base, top });
        }
        if !(self.storey_height.is_finite() && self.storey_height > 0.0) {
            return Err(ExtrudeError::BadStoreyHeight(self.storey_height));
        }
        match self.roof {
            Roof::Gable { pitch } | Roof::Hip { pitch } if !(pitch > 0.0 && pitch < 90.0) => {
                Err(ExtrudeError::BadPitch(pitch))
            }
            _ => Ok(()),
        }
    }
}

/// The part of a building a triangle belongs to, stored as
/// [`MeshData::triangle_materials`] so an adapter can give walls and roofs their own material.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum Part {
    /// A wall (including the gables).
    Wall = 0,
    /// The roof.
    Roof = 1,
    /// The floor.
    Floor = 2,
}

/// What was built, besides the mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BuildingSummary {
    /// The roof actually built.
    pub roof: RoofKind,
    /// Why a requested gable or hip roof was built flat, `None` when it was not.
    pub fallback: Option<RoofFallback>,
    /// Height of the ridge (or apex) above the eaves; 0 for a flat roof.
    pub ridge_height: f64,
    /// Horizontal area of the roof triangles in `f64` (before the `f32` conversion), m².
    pub cap_area: f64,
    /// Net area of the cleaned footprint rings by the shoelace formula (outer minus holes), m².
    pub footprint_area: f64,
    /// Enclosed volume of the `f64` mesh by the divergence theorem, m³ (counting the open
    /// bottom as closed at `base`, so it is the same with or without a floor).
    pub volume: f64,
}

/// One extruded building: its mesh, relative to the anchor in y-up axes, and its summary.
#[derive(Debug, Clone, PartialEq)]
pub struct Building {
    /// Walls, roof and floor; every triangle's [`Part`] in `triangle_materials`.
    pub mesh: MeshData,
    /// What was built.
    pub summary: BuildingSummary,
}

/// Pulls `polygon` up into a building shaped by `shape`, with its vertices relative to
/// `anchor` (in the polygon's coordinates, metres east and north).
///
/// Bad input (a ring with fewer than 3 points, non-finite coordinates, zero area, overlapping
/// rings, `top <= base`, …) is an [`ExtrudeError`]; a gable or hip roof that does not fit
/// the footprint is built flat and reported in [`BuildingSummary::fallback`].
pub fn extrude(
    polygon: &Polygon,
    anchor: DVec2,
    shape: &BuildingShape,
) -> Result<Building, ExtrudeError> {
    shape.validate()?;
    let rings = rings::prepare(polygon, anchor)?;
    simple::check_simple(&rings)?;
    let triangles = triangulate::triangulate(&rings)?;
    let choice = heights::choose(&rings, shape);
    let surface = split::Surface::refine(&rings.points, &triangles, &choice.heights);
    // Walls: 4 vertices and 2 triangles per edge; roof and floor: a vertex per point each
    // and a triangle per point each, about (more under a sloped roof).
    let n = surface.points.len();
    let mut mesh = builder::DMesh::with_capacity(6 * n, 4 * n);
    walls::emit_walls(&rings, &surface, &choice.heights, shape, &mut mesh);
    let cap_area = roof::emit_roof(&surface, &choice.heights, shape.storey_height, &mut mesh);
    let volume = mesh.volume_above(shape.base);
    if shape.floor {
        roof::emit_floor(&surface, shape, &mut mesh);
    }
    let summary = BuildingSummary {
        roof: choice.kind,
        fallback: choice.fallback,
        ridge_height: choice.heights.ridge_height(),
        cap_area,
        footprint_area: rings.area,
        volume,
    };
    Ok(Building {
        mesh: mesh.into_mesh_data(),
        summary,
    })
}
