//! One checked record → a [`Footprint`]: the `shapefile` crate parses the content, the rings
//! go through [`rings`], MultiPatch triangle strips and fans become triangles.

use glam::{DVec2, DVec3};
use shapefile::{Patch, PointZ, PolygonRing, ReadableShape, Shape};

use super::report::ReadReport;
use super::rings;
use crate::gis::core::Footprint;

/// Parses the first `size` bytes of a record's content (checked by `validate::check`).
pub(crate) fn parse(content: &[u8], size: usize) -> Result<Shape, String> {
    let size = size.min(content.len());
    Shape::read_from(&mut &content[..size], size as i32).map_err(|e| e.to_string())
}

/// The footprint of record `record`; counts go to `report`.
pub(crate) fn footprint(
    record: usize,
    shape: Shape,
    report: &mut ReadReport,
) -> Result<Footprint, String> {
    let mut fp = Footprint {
        record,
        ..Default::default()
    };
    let rings: Vec<Vec<DVec2>> = match shape {
        Shape::NullShape => {
            report.records_null += 1;
            Vec::new()
        }
        Shape::Polygon(p) => xy_rings(p.into_inner(), |q| DVec2::new(q.x, q.y)),
        Shape::PolygonM(p) => xy_rings(p.into_inner(), |q| DVec2::new(q.x, q.y)),
        Shape::PolygonZ(p) => {
            let rings: Vec<Vec<PointZ>> =
                p.into_inner().into_iter().map(|r| r.into_inner()).collect();
            fp.z = z_range(rings.iter().flatten());
            rings.iter().map(|r| flat(r)).collect()
        }
        Shape::Multipatch(m) => multipatch(m.into_inner(), &mut fp, report),
        other => return Err(format!("{} records are not footprints", other.shapetype())),
    };
    for p in rings.iter().flatten() {
        report.grow_bbox(p.x, p.y);
    }
    let cleaned = rings
        .into_iter()
        .filter_map(|r| rings::clean(r, report))
        .collect();
    fp.polygons = rings::polygons(cleaned, report);
    report.net_area += fp.polygons.iter().map(rings::polygon_area).sum::<f64>();
    Ok(fp)
}

/// The rings' points in the plane.
fn xy_rings<P>(rings: Vec<PolygonRing<P>>, xy: impl Fn(&P) -> DVec2) -> Vec<Vec<DVec2>> {
    rings
        .into_iter()
        .map(|r| r.into_inner().iter().map(&xy).collect())
        .collect()
}

fn flat(points: &[PointZ]) -> Vec<DVec2> {
    points.iter().map(|q| DVec2::new(q.x, q.y)).collect()
}

/// Smallest and largest finite z.
fn z_range<'a>(points: impl Iterator<Item = &'a PointZ>) -> Option<(f64, f64)> {
    points
        .map(|p| p.z)
        .filter(|z| z.is_finite())
        .fold(None, |acc, z| match acc {
            None => Some((z, z)),
            Some((lo, hi)) => Some((f64::min(lo, z), f64::max(hi, z))),
        })
}

/// MultiPatch parts: rings are returned (outer and inner alike: winding and containment sort
/// them), strips and fans become `fp.triangles`.
fn multipatch(patches: Vec<Patch>, fp: &mut Footprint, report: &mut ReadReport) -> Vec<Vec<DVec2>> {
    let mut rings = Vec::new();
    let mut z = None;
    for patch in patches {
        let points = patch.points();
        z = merge(z, z_range(points.iter()));
        for p in points {
            report.grow_bbox(p.x, p.y);
        }
        match patch {
            Patch::TriangleStrip(p) => triangles(&p, true, fp, report),
            Patch::TriangleFan(p) => triangles(&p, false, fp, report),
            Patch::OuterRing(p) | Patch::InnerRing(p) | Patch::FirstRing(p) | Patch::Ring(p) => {
                rings.push(flat(&p))
            }
        }
    }
    fp.z = z;
    rings
}

fn merge(a: Option<(f64, f64)>, b: Option<(f64, f64)>) -> Option<(f64, f64)> {
    match (a, b) {
        (Some(a), Some(b)) => Some((a.0.min(b.0), a.1.max(b.1))),
        (a, None) => a,
        (None, b) => b,
    }
}

/// Triangles of a strip (every vertex after the first two with its two predecessors, every
/// other one flipped to keep one winding) or a fan (with its predecessor and the first).
fn triangles(points: &[PointZ], strip: bool, fp: &mut Footprint, report: &mut ReadReport) {
    let v: Vec<DVec3> = points.iter().map(|p| DVec3::new(p.x, p.y, p.z)).collect();
    for i in 2..v.len() {
        let t = match (strip, i % 2 == 0) {
            (true, true) => [v[i - 2], v[i - 1], v[i]],
            (true, false) => [v[i - 1], v[i - 2], v[i]],
            (false, _) => [v[0], v[i - 1], v[i]],
        };
        if t.iter().all(|p| p.is_finite()) {
            fp.triangles.push(t);
            report.triangles += 1;
        } else {
            report.triangles_dropped += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pz(x: f64, y: f64, z: f64) -> PointZ {
        PointZ::new(x, y, z, 0.0)
    }

    #[test]
    fn strips_and_fans_make_consistently_wound_triangles() {
        let strip = vec![
            pz(0.0, 0.0, 0.0),
            pz(1.0, 0.0, 0.0),
            pz(0.0, 1.0, 0.0),
            pz(1.0, 1.0, 0.0),
        ];
        let fan = vec![
            pz(0.0, 0.0, 5.0),
            pz(1.0, 0.0, 5.0),
            pz(1.0, 1.0, 5.0),
            pz(0.0, 1.0, 5.0),
        ];
        let mut report = ReadReport::default();
        let mut fp = Footprint::default();
        let rings = multipatch(
            vec![Patch::TriangleStrip(strip), Patch::TriangleFan(fan)],
            &mut fp,
            &mut report,
        );
        assert!(rings.is_empty());
        assert_eq!(fp.triangles.len(), 4);
        assert_eq!(report.triangles, 4);
        for t in &fp.triangles {
            let n = (t[1] - t[0]).cross(t[2] - t[0]);
            assert!(n.z > 0.0, "{t:?}");
        }
        assert_eq!(fp.z, Some((0.0, 5.0)));
        assert_eq!(report.bbox, Some([0.0, 0.0, 1.0, 1.0]));
    }

    #[test]
    fn multipatch_rings_are_footprint_rings() {
        let ring = vec![
            pz(0.0, 0.0, 1.0),
            pz(0.0, 2.0, 1.0),
            pz(2.0, 2.0, 1.0),
            pz(2.0, 0.0, 1.0),
            pz(0.0, 0.0, 1.0),
        ];
        let shape = Shape::Multipatch(shapefile::Multipatch::with_parts(vec![Patch::OuterRing(
            ring,
        )]));
        let mut report = ReadReport::default();
        let fp = footprint(3, shape, &mut report).unwrap();
        assert_eq!(fp.record, 3);
        assert_eq!(fp.polygons.len(), 1);
        assert_eq!(report.net_area, 4.0);
        assert_eq!(fp.z, Some((1.0, 1.0)));
    }

    #[test]
    fn other_shapes_are_not_footprints() {
        let mut report = ReadReport::default();
        let shape = Shape::Point(shapefile::Point::new(1.0, 2.0));
        assert!(footprint(0, shape, &mut report).is_err());
        let null = footprint(1, Shape::NullShape, &mut report).unwrap();
        assert!(null.polygons.is_empty());
        assert_eq!(report.records_null, 1);
    }
}
