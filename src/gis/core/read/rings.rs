//! Rings as a shapefile stores them → [`Polygon`]s in the kernel's winding.
//!
//! The ESRI spec winds outer rings clockwise and holes counter-clockwise (x east, y north);
//! the kernel winds outers counter-clockwise and holes clockwise. Each ring is cleaned first
//! (closing point dropped, repeated points and spikes removed) and skipped when it encloses
//! no area, has a non-finite coordinate or crosses itself. The rest are sorted into outers
//! and holes:
//!
//! - a record wound both ways trusts the winding and puts each hole in the smallest outer
//!   that contains it; a hole no outer contains becomes an outer;
//! - a record wound all one way (several rings) is sorted by containment alone: a ring inside
//!   an odd number of others is a hole of the smallest one around it.
//!
//! Every repair and skip is counted in the [`ReadReport`].

use glam::DVec2;

use super::report::ReadReport;
use crate::gis::core::Polygon;

/// Segment pairs one ring's self-intersection check may test before it gives up (the ring is
/// then kept and counted as unchecked).
const CROSSING_BUDGET: u64 = 20_000_000;

/// Signed shoelace area of a ring, open or closed: positive counter-clockwise (x east,
/// y north).
///
/// ```
/// use bevy_walkthrough::gis::read::signed_area;
/// use glam::DVec2;
/// let square = [DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y];
/// assert_eq!(signed_area(&square), 1.0);
/// let mut clockwise = square.to_vec();
/// clockwise.reverse();
/// assert_eq!(signed_area(&clockwise), -1.0);
/// ```
pub fn signed_area(ring: &[DVec2]) -> f64 {
    let Some(&first) = ring.first() else {
        return 0.0;
    };
    // Relative to the first point, so large map coordinates keep their precision.
    let mut twice = 0.0;
    for w in ring.windows(2) {
        twice += (w[0] - first).perp_dot(w[1] - first);
    }
    twice / 2.0
}

/// Area of a polygon: its outer ring's minus its holes' (file units squared).
///
/// ```
/// use bevy_walkthrough::gis::{Polygon, read::polygon_area};
/// use glam::DVec2;
/// let outer = vec![DVec2::ZERO, DVec2::new(4.0, 0.0), DVec2::new(4.0, 4.0), DVec2::new(0.0, 4.0)];
/// let hole = vec![DVec2::ONE, DVec2::new(1.0, 2.0), DVec2::new(2.0, 2.0), DVec2::new(2.0, 1.0)];
/// assert_eq!(polygon_area(&Polygon { outer, holes: vec![hole] }), 15.0);
/// ```
pub fn polygon_area(polygon: &Polygon) -> f64 {
    signed_area(&polygon.outer).abs()
        - polygon
            .holes
            .iter()
            .map(|h| signed_area(h).abs())
            .sum::<f64>()
}

/// A cleaned ring: open, at least 3 points, non-zero area.
#[derive(Debug, Clone)]
pub(crate) struct Ring {
    points: Vec<DVec2>,
    area: f64,
    min: DVec2,
    max: DVec2,
}

impl Ring {
    /// Whether the file winds this ring as an outer (clockwise).
    fn file_outer(&self) -> bool {
        self.area < 0.0
    }
}

/// Cleans one ring as read from the file; `None` (and counted) when it must be skipped.
pub(crate) fn clean(mut points: Vec<DVec2>, report: &mut ReadReport) -> Option<Ring> {
    if points.iter().any(|p| !p.is_finite()) {
        report.rings_non_finite += 1;
        return None;
    }
    if points.len() >= 2 && points.first() == points.last() {
        points.pop();
    } else if !points.is_empty() {
        report.rings_unclosed += 1;
    }
    drop_repeats_and_spikes(&mut points, report);
    let (min, max) = bounds(&points);
    let area = signed_area(&points);
    if points.len() < 3 || area.abs() <= zero_area_limit(points.len(), min, max) {
        report.rings_zero_area += 1;
        return None;
    }
    let mut budget = CROSSING_BUDGET;
    match self_intersects(&points, &mut budget) {
        Some(true) => {
            report.rings_self_intersecting += 1;
            return None;
        }
        Some(false) => {}
        None => report.rings_unchecked += 1,
    }
    Some(Ring {
        points,
        area,
        min,
        max,
    })
}

/// The area at or below which a ring of `n` points within `min..max` counts as enclosing
/// none: a millionth of a millionth of its bounding square, or what the shoelace sum over its
/// absolute coordinates cannot resolve (about `2 ε √n |x| |y|`: a few cm² at UTM or degree
/// magnitudes), whichever is larger. Slivers below it would have a winding, and so a role,
/// decided by rounding.
fn zero_area_limit(n: usize, min: DVec2, max: DVec2) -> f64 {
    let extent = (max - min).max_element();
    let magnitude = min.abs().max(max.abs());
    let resolution = 2.0 * f64::EPSILON * (n as f64).sqrt() * magnitude.x * magnitude.y;
    (1e-12 * extent * extent).max(resolution)
}

/// Drops repeated consecutive points and spikes (an edge turning straight back), around the
/// ring's end too.
fn drop_repeats_and_spikes(points: &mut Vec<DVec2>, report: &mut ReadReport) {
    let mut kept: Vec<DVec2> = Vec::with_capacity(points.len());
    for &p in points.iter() {
        push_cleanly(&mut kept, p, report);
    }
    // Close the loop: the last points against the first.
    loop {
        let n = kept.len();
        if n >= 2 && kept[0] == kept[n - 1] {
            kept.pop();
            report.points_duplicate += 1;
        } else if n >= 3 && is_spike(kept[n - 2], kept[n - 1], kept[0]) {
            kept.pop();
            report.points_spike += 1;
        } else if n >= 3 && is_spike(kept[n - 1], kept[0], kept[1]) {
            kept.remove(0);
            report.points_spike += 1;
        } else {
            break;
        }
    }
    *points = kept;
}

/// Appends `p`, dropping it if it repeats the last point and popping points it makes spikes.
fn push_cleanly(kept: &mut Vec<DVec2>, p: DVec2, report: &mut ReadReport) {
    loop {
        match kept.as_slice() {
            [.., last] if *last == p => {
                report.points_duplicate += 1;
                return;
            }
            [.., a, b] if is_spike(*a, *b, p) => {
                kept.pop();
                report.points_spike += 1;
            }
            _ => break,
        }
    }
    kept.push(p);
}

/// Whether `b` is the tip of a spike: `a → b → c` on one line, turning back.
fn is_spike(a: DVec2, b: DVec2, c: DVec2) -> bool {
    let (u, v) = (b - a, c - b);
    u.perp_dot(v) == 0.0 && u.dot(v) < 0.0
}

fn bounds(points: &[DVec2]) -> (DVec2, DVec2) {
    points.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    )
}

/// Whether two non-adjacent edges of the (open) ring cross or overlap along a line; touching
/// at a point is allowed. A sweep over x keeps it near `n log n` on real rings; `None` when
/// `budget` segment pairs were not enough.
fn self_intersects(points: &[DVec2], budget: &mut u64) -> Option<bool> {
    let n = points.len();
    let edge = |i: usize| (points[i], points[(i + 1) % n]);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| {
        let (a, b) = (edge(i), edge(j));
        a.0.x.min(a.1.x).total_cmp(&b.0.x.min(b.1.x))
    });
    let mut active: Vec<usize> = Vec::new();
    for &i in &order {
        let (p, q) = edge(i);
        let left = p.x.min(q.x);
        active.retain(|&j| {
            let (a, b) = edge(j);
            a.x.max(b.x) >= left
        });
        for &j in &active {
            let adjacent = (i + 1) % n == j || (j + 1) % n == i;
            if adjacent {
                continue;
            }
            *budget = budget.checked_sub(1)?;
            let (a, b) = edge(j);
            if edges_cross(p, q, a, b) {
                return Some(true);
            }
        }
        active.push(i);
    }
    Some(false)
}

/// Whether segments `pq` and `ab` cross at a point inside both, or overlap along a line.
fn edges_cross(p: DVec2, q: DVec2, a: DVec2, b: DVec2) -> bool {
    let orient = |o: DVec2, s: DVec2, t: DVec2| (s - o).perp_dot(t - o);
    let (d1, d2) = (orient(a, b, p), orient(a, b, q));
    let (d3, d4) = (orient(p, q, a), orient(p, q, b));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return true;
    }
    if d1 == 0.0 && d2 == 0.0 && d3 == 0.0 && d4 == 0.0 {
        // Collinear: overlap of positive length along the longer axis.
        let axis = if (q - p).x.abs() >= (q - p).y.abs() {
            DVec2::X
        } else {
            DVec2::Y
        };
        let (s0, s1) = (p.dot(axis), q.dot(axis));
        let (t0, t1) = (a.dot(axis), b.dot(axis));
        return s0.max(s1).min(t0.max(t1)) > s0.min(s1).max(t0.min(t1));
    }
    false
}

/// Where a point lies against a ring: `Some(true)` inside, `Some(false)` outside, `None` on
/// its boundary.
fn point_in_ring(p: DVec2, ring: &[DVec2]) -> Option<bool> {
    let n = ring.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        if (b - a).perp_dot(p - a) == 0.0
            && p.x >= a.x.min(b.x)
            && p.x <= a.x.max(b.x)
            && p.y >= a.y.min(b.y)
            && p.y <= a.y.max(b.y)
        {
            return None;
        }
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
            inside = !inside;
        }
    }
    Some(inside)
}

/// Whether `inner` lies inside `outer`: its first vertex off `outer`'s boundary decides.
fn contains(outer: &Ring, inner: &Ring) -> bool {
    if inner.min.cmplt(outer.min).any() || inner.max.cmpgt(outer.max).any() {
        return false;
    }
    inner
        .points
        .iter()
        .find_map(|&p| point_in_ring(p, &outer.points))
        .unwrap_or(false)
}

/// The smallest ring among `candidates` that contains ring `i`.
fn smallest_container(rings: &[Ring], i: usize, candidates: &[usize]) -> Option<usize> {
    candidates
        .iter()
        .copied()
        .filter(|&j| j != i && contains(&rings[j], &rings[i]))
        .min_by(|&a, &b| rings[a].area.abs().total_cmp(&rings[b].area.abs()))
}

/// For each ring, the outer it is a hole of (`None`: it is an outer), trusting the winding.
fn by_winding(rings: &[Ring]) -> Vec<Option<usize>> {
    let outers: Vec<usize> = (0..rings.len())
        .filter(|&i| rings[i].file_outer())
        .collect();
    (0..rings.len())
        .map(|i| {
            if rings[i].file_outer() {
                None
            } else {
                smallest_container(rings, i, &outers)
            }
        })
        .collect()
}

/// For each ring, the outer it is a hole of, by containment depth alone (odd depth: a hole of
/// the smallest ring around it).
fn by_containment(rings: &[Ring]) -> Vec<Option<usize>> {
    let mut order: Vec<usize> = (0..rings.len()).collect();
    order.sort_by(|&a, &b| rings[b].area.abs().total_cmp(&rings[a].area.abs()));
    let mut depth = vec![0usize; rings.len()];
    let mut hole_of = vec![None; rings.len()];
    for (k, &i) in order.iter().enumerate() {
        if let Some(parent) = smallest_container(rings, i, &order[..k]) {
            depth[i] = depth[parent] + 1;
            if depth[i] % 2 == 1 {
                hole_of[i] = Some(parent);
            }
        }
    }
    hole_of
}

/// Sorts a record's cleaned rings into polygons (outer counter-clockwise, holes clockwise),
/// counting outers, holes and rewound rings.
pub(crate) fn polygons(rings: Vec<Ring>, report: &mut ReadReport) -> Vec<Polygon> {
    let one_way = rings.len() > 1
        && rings
            .iter()
            .all(|r| r.file_outer() == rings[0].file_outer());
    let hole_of = if one_way {
        by_containment(&rings)
    } else {
        by_winding(&rings)
    };
    let mut slot = vec![usize::MAX; rings.len()];
    let mut out: Vec<Polygon> = Vec::new();
    for (i, ring) in rings.iter().enumerate() {
        if hole_of[i].is_none() {
            slot[i] = out.len();
            out.push(Polygon {
                outer: wound(&ring.points, ring.area, true),
                holes: Vec::new(),
            });
            report.rings_outer += 1;
            report.rings_rewound += usize::from(!ring.file_outer());
        }
    }
    for (i, ring) in rings.iter().enumerate() {
        if let Some(outer) = hole_of[i] {
            out[slot[outer]]
                .holes
                .push(wound(&ring.points, ring.area, false));
            report.rings_hole += 1;
            report.rings_rewound += usize::from(ring.file_outer());
        }
    }
    out
}

/// The ring's points wound counter-clockwise (`ccw`) or clockwise.
fn wound(points: &[DVec2], area: f64, ccw: bool) -> Vec<DVec2> {
    let mut p = points.to_vec();
    if (area > 0.0) != ccw {
        p.reverse();
    }
    p
}

#[cfg(test)]
#[path = "rings_tests.rs"]
mod tests;
