//! Many buildings in one mesh, each with its triangle range so a picked triangle maps back.

use std::ops::Range;

use glam::DVec2;

use super::{BuildingShape, BuildingSummary, ExtrudeError, RoofKind, extrude};
use crate::gis::core::Polygon;
use crate::mesh::core::MeshData;

/// One building pushed to a [`Batch`].
#[derive(Debug, Clone, PartialEq)]
pub struct BatchEntry {
    /// Its triangles in the batch mesh (empty when it failed).
    pub triangles: Range<u32>,
    /// What was built, or why nothing was.
    pub result: Result<BuildingSummary, ExtrudeError>,
}

/// Buildings extruded into one [`MeshData`] around one anchor (a block's or tile's centre),
/// one [`BatchEntry`] per pushed footprint, in push order. Push each polygon of a
/// multi-polygon record; its entries follow each other.
///
/// ```
/// use bevy_walkthrough::gis::Polygon;
/// use bevy_walkthrough::gis::extrude::{Batch, BuildingShape};
/// use glam::DVec2;
/// let square = |x: f64| Polygon {
///     outer: vec![DVec2::new(x, 0.0), DVec2::new(x + 8.0, 0.0), DVec2::new(x + 8.0, 8.0), DVec2::new(x, 8.0)],
///     holes: vec![],
/// };
/// let shape = BuildingShape::new(0.0, 6.0);
/// let mut block = Batch::new(DVec2::new(10.0, 4.0));
/// block.push(&square(0.0), &shape);
/// block.push(&Polygon::default(), &shape); // fails: no points
/// block.push(&square(12.0), &shape);
/// assert_eq!((block.built(), block.failed()), (2, 1));
/// let last = block.entries[2].triangles.end - 1;
/// assert_eq!(block.building_of_triangle(last), Some(2));
/// assert_eq!(block.mesh.triangle_count() as u32, block.entries[2].triangles.end);
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Batch {
    /// The anchor every building is relative to.
    pub anchor: DVec2,
    /// All buildings' triangles.
    pub mesh: MeshData,
    /// One entry per pushed footprint.
    pub entries: Vec<BatchEntry>,
}

impl Batch {
    /// An empty batch around `anchor`.
    pub fn new(anchor: DVec2) -> Self {
        Batch {
            anchor,
            ..Default::default()
        }
    }

    /// Extrudes every `(polygon, shape)` into one batch around `anchor`.
    pub fn extrude_all<'a>(
        anchor: DVec2,
        buildings: impl IntoIterator<Item = (&'a Polygon, &'a BuildingShape)>,
    ) -> Self {
        let mut batch = Batch::new(anchor);
        for (polygon, shape) in buildings {
            batch.push(polygon, shape);
        }
        batch
    }

    /// Extrudes one footprint and appends it; returns its entry.
    pub fn push(&mut self, polygon: &Polygon, shape: &BuildingShape) -> &BatchEntry {
        let start = self.mesh.triangle_count() as u32;
        let result = extrude(polygon, self.anchor, shape).and_then(|building| {
            let vertices = self.mesh.vertex_count() + building.mesh.vertex_count();
            if vertices > u32::MAX as usize / 2 {
                return Err(ExtrudeError::TooManyVertices(vertices));
            }
            self.mesh.append(&building.mesh);
            Ok(building.summary)
        });
        let end = self.mesh.triangle_count() as u32;
        self.entries.push(BatchEntry {
            triangles: start..end,
            result,
        });
        &self.entries[self.entries.len() - 1]
    }

    /// The entry whose building holds triangle `triangle` of the batch mesh.
    pub fn building_of_triangle(&self, triangle: u32) -> Option<usize> {
        let i = self
            .entries
            .partition_point(|e| e.triangles.end <= triangle);
        let entry = self.entries.get(i)?;
        entry.triangles.contains(&triangle).then_some(i)
    }

    /// How many footprints were built.
    pub fn built(&self) -> usize {
        self.entries.iter().filter(|e| e.result.is_ok()).count()
    }

    /// How many footprints failed.
    pub fn failed(&self) -> usize {
        self.entries.len() - self.built()
    }

    /// How many buildings got another roof than asked for (see
    /// [`BuildingSummary::fallback`]).
    pub fn fallbacks(&self) -> usize {
        let fell_back = |e: &BatchEntry| matches!(&e.result, Ok(s) if s.fallback.is_some());
        self.entries.iter().filter(|e| fell_back(e)).count()
    }

    /// How many buildings got each roof kind.
    pub fn roof_count(&self, kind: RoofKind) -> usize {
        let is = |e: &BatchEntry| matches!(&e.result, Ok(s) if s.roof == kind);
        self.entries.iter().filter(|e| is(e)).count()
    }
}
