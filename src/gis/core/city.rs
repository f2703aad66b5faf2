//! From a shapefile to white-model buildings (paper III.B, the whole pipeline): read each
//! footprint, place it in the local east-north-up frame, let the rule file decide its base,
//! height, class and roof ("select the elevation", "pull the white mold"), and extrude it.
//! [`for_each_building`] streams: it hands each building to a closure and keeps nothing,
//! so a million footprints need no more memory than one.
//!
//! The frame is a tangent plane at the origin: buildings keep their east and north offsets
//! and stand on the base the rules give (the earth's curvature, 8 cm at 1 km, is not bent
//! into the local scene; `LocalFrame::enu_to_ecef` places the frame on the globe).

use std::io::{Read, Seek};

use glam::{DVec2, DVec3};

use super::crs::{Crs, CrsError, Geodetic, LocalFrame};
use super::extrude::{self, BuildingShape, BuildingSummary, ExtrudeError};
use super::read::{ReadError, ReadReport, Shapefile};
use super::rules::{Building as Decision, Decision as Outcome, HeightSource, Rules};
use super::{Attributes, Footprint, Polygon};
use crate::mesh::core::MeshData;

/// How to build a city.
#[derive(Debug, Clone, Default)]
pub struct CityOptions {
    /// The rule file.
    pub rules: Rules,
    /// The coordinate system of a shapefile without a `.prj` (a `.prj` wins when present).
    pub crs: Option<Crs>,
    /// The frame's origin; by default the centre of the file's bounding box.
    pub origin: Option<Geodetic>,
    /// Close every building with a floor (a closed solid).
    pub floor: bool,
}

/// One building, ready to draw: its mesh in y-up metres around `anchor`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedBuilding {
    /// Record number in the shapefile.
    pub record: usize,
    /// Where the mesh's origin is, in ENU metres (x east, y north, z up).
    pub anchor: DVec3,
    /// Walls, roofs and floors of every polygon of the record.
    pub mesh: MeshData,
    /// What each polygon's extrusion built.
    pub summaries: Vec<BuildingSummary>,
    /// What the rules decided.
    pub decision: Decision,
    /// The record's attributes.
    pub attributes: Attributes,
}

/// What building a city counted.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CityReport {
    /// What reading repaired and skipped.
    pub read: ReadReport,
    /// Buildings handed out.
    pub built: usize,
    /// Records a skip rule left out.
    pub skipped_by_rule: usize,
    /// Records without polygons (null shapes).
    pub empty: usize,
    /// Records that could not be read (counted; reading went on).
    pub unreadable: usize,
    /// Polygons the extruder rejected (degenerate or self-overlapping).
    pub extrude_failed: usize,
    /// Heights from the height field, from storeys, and defaulted.
    pub heights: [usize; 3],
    /// Gable and hip roofs built flat because the footprint did not suit them.
    pub roof_fallbacks: usize,
    /// Triangles of all buildings.
    pub triangles: usize,
    /// The first few messages of unreadable records and rejected polygons.
    pub messages: Vec<String>,
}

/// Why a city could not be built at all.
#[derive(Debug, thiserror::Error)]
pub enum CityError {
    /// The shapefile could not be read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// Its coordinate system is not understood.
    #[error("{file}: {source}")]
    Crs {
        /// The `.shp`.
        file: String,
        /// Why.
        source: CrsError,
    },
    /// No `.prj` and no coordinate system given.
    #[error("{0} has no .prj: say its coordinate system (CityOptions::crs)")]
    NoCrs(String),
}

/// How many messages a [`CityReport`] keeps.
const MESSAGES: usize = 20;

/// Reads every footprint of `file`, builds it as `options` say and hands each building to
/// `sink`; returns the frame the buildings are placed in and what was counted. `ground`
/// gives the terrain height (metres) at an ENU east-north position, for bases no field or z
/// gives.
pub fn for_each_building<R: Read + Seek>(
    file: &mut Shapefile<R>,
    options: &CityOptions,
    ground: &dyn Fn(DVec2) -> Option<f64>,
    mut sink: impl FnMut(PlacedBuilding),
) -> Result<(LocalFrame, CityReport), CityError> {
    let (crs, frame) = frame_of(file, options)?;
    let mut report = CityReport::default();
    for footprint in file.footprints()? {
        match footprint {
            Ok(f) => {
                if let Some(b) = build_one(f, &crs, &frame, options, ground, &mut report) {
                    report.built += 1;
                    report.triangles += b.mesh.triangle_count();
                    sink(b);
                }
            }
            Err(e) => {
                report.unreadable += 1;
                note(&mut report, e.to_string());
            }
        }
    }
    report.read = file.report().clone();
    Ok((frame, report))
}

/// The file's coordinate system and the local frame.
fn frame_of<R: Read + Seek>(
    file: &Shapefile<R>,
    options: &CityOptions,
) -> Result<(Crs, LocalFrame), CityError> {
    let info = file.info();
    let crs_error = |source| CityError::Crs {
        file: info.file.clone(),
        source,
    };
    let crs = match (&info.prj, &options.crs) {
        (Some(prj), _) => Crs::from_wkt(prj).map_err(crs_error)?,
        (None, Some(crs)) => crs.clone(),
        (None, None) => return Err(CityError::NoCrs(info.file.clone())),
    };
    let frame = match options.origin {
        Some(origin) => LocalFrame::new(origin),
        None => LocalFrame::from_bbox(&crs, info.bbox),
    }
    .map_err(crs_error)?;
    Ok((crs, frame))
}

/// Places, decides and extrudes one footprint; `None` when nothing is built.
fn build_one(
    footprint: Footprint,
    crs: &Crs,
    frame: &LocalFrame,
    options: &CityOptions,
    ground: &dyn Fn(DVec2) -> Option<f64>,
    report: &mut CityReport,
) -> Option<PlacedBuilding> {
    if footprint.polygons.is_empty() {
        report.empty += 1;
        return None;
    }
    let polygons = match place(&footprint.polygons, crs, frame) {
        Ok(p) => p,
        Err(e) => {
            report.unreadable += 1;
            note(report, format!("record {}: {e}", footprint.record));
            return None;
        }
    };
    // What the rules read: the attributes (moved, not copied) and z in metres.
    let probe = Footprint {
        record: footprint.record,
        z: footprint
            .z
            .map(|(lo, hi)| (lo * crs.z_unit(), hi * crs.z_unit())),
        attributes: footprint.attributes,
        ..Footprint::default()
    };
    let ground_z = super::elevation::ground_under(&polygons, ground);
    let decision = match options.rules.decide(&probe, ground_z) {
        Outcome::Build(d) => d,
        Outcome::Skip(_) => {
            report.skipped_by_rule += 1;
            return None;
        }
    };
    report.heights[height_index(decision.height_source)] += 1;
    let anchor = extrude::centroid(&polygons[0])?;
    let shape = BuildingShape {
        base: decision.base,
        top: decision.top,
        roof: decision.roof,
        floor: options.floor,
        storey_height: options.rules.storey_height,
    };
    let (mesh, summaries) = extrude_all(&polygons, anchor, &shape, footprint.record, report)?;
    Some(PlacedBuilding {
        record: footprint.record,
        anchor: anchor.extend(0.0),
        mesh,
        summaries,
        decision,
        attributes: probe.attributes,
    })
}

/// Each polygon's rings from file coordinates to ENU east-north metres.
fn place(polygons: &[Polygon], crs: &Crs, frame: &LocalFrame) -> Result<Vec<Polygon>, CrsError> {
    let ring = |r: &[DVec2]| -> Result<Vec<DVec2>, CrsError> {
        let mut points: Vec<DVec3> = r.iter().map(|p| p.extend(0.0)).collect();
        frame.file_to_enu_in_place(crs, &mut points)?;
        Ok(points.iter().map(|p| p.truncate()).collect())
    };
    polygons
        .iter()
        .map(|p| {
            Ok(Polygon {
                outer: ring(&p.outer)?,
                holes: p.holes.iter().map(|h| ring(h)).collect::<Result<_, _>>()?,
            })
        })
        .collect()
}

/// Extrudes every polygon around one anchor into one mesh; `None` when none could be built.
fn extrude_all(
    polygons: &[Polygon],
    anchor: DVec2,
    shape: &BuildingShape,
    record: usize,
    report: &mut CityReport,
) -> Option<(MeshData, Vec<BuildingSummary>)> {
    let mut mesh = MeshData::default();
    let mut summaries = Vec::new();
    for polygon in polygons {
        match extrude::extrude(polygon, anchor, shape) {
            Ok(b) => {
                report.roof_fallbacks += usize::from(b.summary.fallback.is_some());
                mesh.append(&b.mesh);
                summaries.push(b.summary);
            }
            Err(e) => rejected(report, record, &e),
        }
    }
    (!summaries.is_empty()).then_some((mesh, summaries))
}

fn rejected(report: &mut CityReport, record: usize, e: &ExtrudeError) {
    report.extrude_failed += 1;
    note(report, format!("record {record}: {e}"));
}

fn note(report: &mut CityReport, message: String) {
    if report.messages.len() < MESSAGES {
        report.messages.push(message);
    }
}

fn height_index(source: HeightSource) -> usize {
    match source {
        HeightSource::Attribute => 0,
        HeightSource::Storeys => 1,
        HeightSource::Default => 2,
    }
}
