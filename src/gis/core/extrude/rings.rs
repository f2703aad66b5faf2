//! Step 1: the footprint's rings checked, moved to the anchor, cleaned and wound; and the
//! footprint's [`centroid`].

use std::ops::Range;

use glam::DVec2;

use super::ExtrudeError;
use crate::gis::core::Polygon;

/// More points than this in one footprint is an error: its mesh (about 10 vertices per point)
/// would near what 32-bit indices address.
const MAX_POINTS: usize = 1 << 24;

/// A ring whose area is at most this times its bounding box diagonal squared has none.
const ZERO_AREA: f64 = 1e-12;

/// A ring thinner than this on average (area over half the perimeter), in metres, is a sliver
/// and counts as having no area: its `f32` mesh could not keep its two sides apart.
const MIN_WIDTH: f64 = 1e-3;

/// The rings of one footprint, ready to triangulate: relative to the anchor, without repeated
/// or collinear points, the outer ring counter-clockwise and the holes clockwise.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Rings {
    /// Every ring's points, outer ring first.
    pub points: Vec<DVec2>,
    /// Where each ring starts in `points`, and the end: `rings + 1` entries.
    pub starts: Vec<usize>,
    /// Net area: the outer ring's minus the holes', m².
    pub area: f64,
}

impl Rings {
    /// Number of rings, the outer one included.
    pub fn count(&self) -> usize {
        self.starts.len() - 1
    }

    /// The indices of `ring`'s points in `points`.
    pub fn range(&self, ring: usize) -> Range<usize> {
        self.starts[ring]..self.starts[ring + 1]
    }

    /// Whether there is any hole.
    pub fn has_holes(&self) -> bool {
        self.count() > 1
    }

    /// The outer ring.
    pub fn outer(&self) -> &[DVec2] {
        &self.points[self.range(0)]
    }

    /// Where each hole starts in `points` (earcut's hole indices).
    pub fn hole_starts(&self) -> &[usize] {
        &self.starts[1..self.count()]
    }
}

/// Checks, anchors, cleans and winds every ring of `polygon`.
pub(super) fn prepare(polygon: &Polygon, anchor: DVec2) -> Result<Rings, ExtrudeError> {
    if !anchor.is_finite() {
        return Err(ExtrudeError::NonFiniteAnchor);
    }
    let total: usize = rings_of(polygon).map(<[DVec2]>::len).sum();
    if total > MAX_POINTS {
        return Err(ExtrudeError::TooManyPoints(total));
    }
    let mut rings = Rings {
        points: Vec::with_capacity(total),
        starts: vec![0],
        area: 0.0,
    };
    for (r, ring) in rings_of(polygon).enumerate() {
        let (points, area) = prepare_ring(r, ring, anchor)?;
        rings.points.extend(points);
        rings.starts.push(rings.points.len());
        rings.area += area;
    }
    if rings.area <= ZERO_AREA * extent_squared(rings.outer()) {
        return Err(ExtrudeError::NoNetArea { area: rings.area });
    }
    Ok(rings)
}

/// The outer ring, then the holes.
fn rings_of(polygon: &Polygon) -> impl Iterator<Item = &[DVec2]> {
    std::iter::once(polygon.outer.as_slice()).chain(polygon.holes.iter().map(Vec::as_slice))
}

/// One ring relative to the anchor, cleaned and wound, with its signed area (positive for the
/// outer ring, negative for a hole).
fn prepare_ring(
    ring: usize,
    points: &[DVec2],
    anchor: DVec2,
) -> Result<(Vec<DVec2>, f64), ExtrudeError> {
    if points.len() < 3 {
        return Err(ExtrudeError::TooFewPoints {
            ring,
            points: points.len(),
        });
    }
    let mut local: Vec<DVec2> = points.iter().map(|p| *p - anchor).collect();
    if let Some(index) = local.iter().position(|p| !p.is_finite()) {
        return Err(ExtrudeError::NonFinitePoint { ring, index });
    }
    clean(&mut local);
    let area = signed_area(&local);
    if local.len() < 3 || is_sliver(&local, area.abs()) {
        return Err(ExtrudeError::ZeroArea { ring });
    }
    let sign = if ring == 0 { 1.0 } else { -1.0 };
    if area * sign < 0.0 {
        local.reverse();
    }
    Ok((local, area.abs() * sign))
}

/// Earcut's own collinearity test (twice the signed area of `p q r`, in the same operation
/// order), so that a point this keeps is one earcut keeps too.
fn earcut_area(p: DVec2, q: DVec2, r: DVec2) -> f64 {
    (q.y - p.y) * (r.x - q.x) - (q.x - p.x) * (r.y - q.y)
}

/// Removes repeated points, spikes and exactly collinear points, in linear time: a stack that
/// drops its middle-but-last point while the last three are collinear, then the seam.
fn clean(points: &mut Vec<DVec2>) {
    let mut out: Vec<DVec2> = Vec::with_capacity(points.len());
    for &p in points.iter() {
        out.push(p);
        while let [.., a, b, c] = out[..] {
            if earcut_area(a, b, c) != 0.0 {
                break;
            }
            let last = out.len() - 1;
            out.remove(last - 1);
        }
    }
    let mut start = 0;
    while out.len() - start >= 3 {
        let n = out.len();
        let (a, b, c, d) = (out[n - 2], out[n - 1], out[start], out[start + 1]);
        if earcut_area(a, b, c) == 0.0 {
            out.pop();
        } else if earcut_area(b, c, d) == 0.0 {
            start += 1;
        } else {
            break;
        }
    }
    out.drain(..start);
    *points = out;
}

/// The shoelace area, positive for a counter-clockwise ring.
pub(super) fn signed_area(ring: &[DVec2]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|i| ring[i].perp_dot(ring[(i + 1) % n]))
        .sum::<f64>()
        / 2.0
}

/// Whether a ring of area `area` has none to speak of, relative to its size or in absolute
/// width (see [`MIN_WIDTH`]).
fn is_sliver(ring: &[DVec2], area: f64) -> bool {
    let n = ring.len();
    let half_perimeter: f64 = (0..n)
        .map(|i| (ring[(i + 1) % n] - ring[i]).length())
        .sum::<f64>()
        / 2.0;
    area <= ZERO_AREA * extent_squared(ring) || area < MIN_WIDTH * half_perimeter
}

/// The squared diagonal of the ring's bounding box.
fn extent_squared(ring: &[DVec2]) -> f64 {
    let (lo, hi) = ring.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    (hi - lo).length_squared()
}

/// The area centroid of `polygon` (holes subtracted, whichever way the rings are wound), in
/// its coordinates; `None` without a positive finite net area. Computed relative to the
/// first point, so it stays exact for projected coordinates in the millions.
///
/// ```
/// use bevy_walkthrough::gis::Polygon;
/// use bevy_walkthrough::gis::extrude::centroid;
/// use glam::DVec2;
/// let square = |x: f64, y: f64, s: f64| vec![
///     DVec2::new(x, y), DVec2::new(x + s, y), DVec2::new(x + s, y + s), DVec2::new(x, y + s),
/// ];
/// let plain = Polygon { outer: square(500_000.0, 4_000_000.0, 4.0), holes: vec![] };
/// assert_eq!(centroid(&plain), Some(DVec2::new(500_002.0, 4_000_002.0)));
/// // A 2 m hole in the right half pulls the centroid left: (16·2 − 4·3) / 12 = 5/3.
/// let holed = Polygon { outer: square(0.0, 0.0, 4.0), holes: vec![square(2.0, 1.0, 2.0)] };
/// let c = centroid(&holed).unwrap();
/// assert!((c.x - 5.0 / 3.0).abs() < 1e-12 && (c.y - 2.0).abs() < 1e-12);
/// assert_eq!(centroid(&Polygon::default()), None);
/// ```
pub fn centroid(polygon: &Polygon) -> Option<DVec2> {
    let origin = *polygon.outer.first()?;
    let (mut area, mut moment) = (0.0, DVec2::ZERO);
    for (r, ring) in rings_of(polygon).enumerate() {
        let (a, m) = ring_moments(ring, origin);
        // Counter-clockwise for the sum's sign, then outer adds and holes subtract.
        let sign = a.signum() * if r == 0 { 1.0 } else { -1.0 };
        area += a * sign;
        moment += m * sign;
    }
    let c = origin + moment / area;
    (area > 0.0 && c.is_finite()).then_some(c)
}

/// The signed area and first moment (area × centroid) of one ring relative to `origin`.
fn ring_moments(ring: &[DVec2], origin: DVec2) -> (f64, DVec2) {
    let n = ring.len();
    (0..n).fold((0.0, DVec2::ZERO), |(a, m), i| {
        let (p, q) = (ring[i] - origin, ring[(i + 1) % n] - origin);
        let cross = p.perp_dot(q);
        (a + cross / 2.0, m + (p + q) * cross / 6.0)
    })
}
