//! Deterministic synthetic cities for benchmarks and tests: city blocks of footprints in
//! local metres (rectangles, L shapes, and courtyard buildings with a hole), each with a
//! `height` (metres), `storeys` and `type` attribute, and a writer that stores them as an
//! ESRI Polygon shapefile (with `.shx` and `.dbf`) through the `shapefile` crate.

use std::path::Path;

use glam::DVec2;
use shapefile::dbase::{FieldName, FieldValue, Record, TableWriterBuilder};
use shapefile::{Point, PolygonRing};

use super::{Attributes, Footprint, Polygon, Value};

/// Metres between block corners (block plus street).
pub const BLOCK: f64 = 100.0;
/// Footprints per block.
pub const PER_BLOCK: usize = 16;

/// A small xorshift generator, so the same seed gives the same city everywhere.
#[derive(Debug, Clone)]
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` footprints, block by block in a square-ish grid of blocks around the origin; the same
/// `seed` gives the same footprints. Every 7th is a courtyard building (one hole), every 5th
/// an L shape, the rest rectangles; heights 6–60 m.
///
/// ```
/// use bevy_walkthrough::gis::synthetic::footprints;
/// let city: Vec<_> = footprints(100, 7).collect();
/// assert_eq!(city.len(), 100);
/// assert_eq!(city[7].polygons[0].holes.len(), 1, "every 7th has a courtyard");
/// assert_eq!(footprints(100, 7).collect::<Vec<_>>(), city, "deterministic");
/// ```
pub fn footprints(n: usize, seed: u64) -> impl Iterator<Item = Footprint> {
    let blocks_per_row = ((n as f64 / PER_BLOCK as f64).sqrt().ceil() as usize).max(1);
    let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    (0..n).map(move |i| {
        let block = i / PER_BLOCK;
        let (bx, by) = (block % blocks_per_row, block / blocks_per_row);
        let centre_offset = blocks_per_row as f64 * BLOCK / 2.0;
        let slot = i % PER_BLOCK;
        // 4×4 lots of 20 m in an 80 m block, leaving 20 m streets.
        let lot = DVec2::new(
            bx as f64 * BLOCK + (slot % 4) as f64 * 20.0 - centre_offset,
            by as f64 * BLOCK + (slot / 4) as f64 * 20.0 - centre_offset,
        );
        let size = DVec2::new(10.0 + 8.0 * rng.unit(), 10.0 + 8.0 * rng.unit());
        let height = 6.0 + 54.0 * rng.unit();
        let polygon = if i % 7 == 0 {
            courtyard(lot + DVec2::ONE, DVec2::splat(18.0))
        } else if i % 5 == 0 {
            l_shape(lot + DVec2::ONE, size)
        } else {
            Polygon {
                outer: rectangle(lot + DVec2::ONE, size),
                holes: Vec::new(),
            }
        };
        Footprint {
            record: i,
            polygons: vec![polygon],
            z: None,
            attributes: Attributes(vec![
                (
                    "height".into(),
                    Value::Number((height * 10.0).round() / 10.0),
                ),
                ("storeys".into(), Value::Number((height / 3.0).floor())),
                ("type".into(), Value::Text("building".into())),
            ]),
            ..Default::default()
        }
    })
}

/// A counter-clockwise rectangle from `min` of `size`.
fn rectangle(min: DVec2, size: DVec2) -> Vec<DVec2> {
    vec![
        min,
        min + DVec2::new(size.x, 0.0),
        min + size,
        min + DVec2::new(0.0, size.y),
    ]
}

fn l_shape(min: DVec2, size: DVec2) -> Polygon {
    let (w, h) = (size.x, size.y);
    let outer = [
        (0.0, 0.0),
        (w, 0.0),
        (w, h * 0.5),
        (w * 0.5, h * 0.5),
        (w * 0.5, h),
        (0.0, h),
    ]
    .map(|(x, y)| min + DVec2::new(x, y))
    .to_vec();
    Polygon {
        outer,
        holes: Vec::new(),
    }
}

fn courtyard(min: DVec2, size: DVec2) -> Polygon {
    let mut hole = rectangle(min + size * 0.3, size * 0.4);
    hole.reverse();
    Polygon {
        outer: rectangle(min, size),
        holes: vec![hole],
    }
}

/// Why a synthetic city could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The shapefile or dBase writer failed.
    #[error("writing the shapefile: {0}")]
    Shapefile(#[from] shapefile::Error),
}

/// Writes `footprints` to `path` (`.shp`, with `.shx` and `.dbf` beside it) as ESRI Polygons
/// with the spec's winding (outer rings clockwise), streaming one record at a time.
pub fn write_shapefile(
    path: &Path,
    footprints: impl Iterator<Item = Footprint>,
) -> Result<usize, WriteError> {
    let field = |name: &str| FieldName::try_from(name).expect("a short ASCII field name");
    let table = TableWriterBuilder::new()
        .add_numeric_field(field("height"), 10, 1)
        .add_numeric_field(field("storeys"), 4, 0)
        .add_character_field(field("type"), 16);
    let mut writer = shapefile::Writer::from_path(path, table)?;
    let mut written = 0;
    for f in footprints {
        let mut rings = Vec::new();
        for p in &f.polygons {
            // The spec winds outer rings clockwise and holes counter-clockwise.
            rings.push(PolygonRing::Outer(ring_points(p.outer.iter().rev())));
            for hole in &p.holes {
                rings.push(PolygonRing::Inner(ring_points(hole.iter().rev())));
            }
        }
        let mut record = Record::default();
        for (name, value) in &f.attributes.0 {
            let v = match value {
                Value::Number(x) => FieldValue::Numeric(Some(*x)),
                Value::Text(s) => FieldValue::Character(Some(s.clone())),
                _ => FieldValue::Character(None),
            };
            record.insert(name.clone(), v);
        }
        writer.write_shape_and_record(&shapefile::Polygon::with_rings(rings), &record)?;
        written += 1;
    }
    Ok(written)
}

/// A closed ring of shapefile points.
fn ring_points<'a>(points: impl Iterator<Item = &'a DVec2>) -> Vec<Point> {
    let mut out: Vec<Point> = points.map(|p| Point::new(p.x, p.y)).collect();
    if let Some(&first) = out.first() {
        out.push(first);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn signed_area(ring: &[DVec2]) -> f64 {
        let n = ring.len();
        (0..n)
            .map(|i| ring[i].perp_dot(ring[(i + 1) % n]))
            .sum::<f64>()
            / 2.0
    }

    #[test]
    fn footprints_follow_the_kernel_winding_and_stay_in_their_lots() {
        for f in footprints(500, 3) {
            let p = &f.polygons[0];
            assert!(signed_area(&p.outer) > 0.0, "outer counter-clockwise");
            for hole in &p.holes {
                assert!(signed_area(hole) < 0.0, "holes clockwise");
            }
            let (lo, hi) = p
                .outer
                .iter()
                .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(*v), hi.max(*v))
                });
            assert!((hi - lo).max_element() < 20.0, "fits its 20 m lot");
            let h = f.attributes.get("height").and_then(Value::as_f64).unwrap();
            assert!((6.0..=60.0).contains(&h));
        }
    }
}
