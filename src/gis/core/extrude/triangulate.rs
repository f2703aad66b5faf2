//! Step 2: the footprint triangulated with its holes by earcut, oriented counter-clockwise,
//! checked to cover exactly the net area, and made to conform to the rings.
//!
//! Earcut drops points that are collinear with their neighbours on the ring it clips, and
//! after it bridges a hole to the outer ring, points of different rings become neighbours: a
//! triangle edge can then span several ring edges (two holes' edges and the bridge between
//! them on one line). The walls meet the cap along the ring edges, so such triangles are
//! split at the ring points on their edge; afterwards every ring edge is a triangle edge and
//! every triangle edge without a twin is a ring edge, or the building is an error.

use glam::DVec2;

use std::collections::BTreeSet;

use super::ExtrudeError;
use super::rings::Rings;

/// How far (relative) the triangles' area may stray from the rings' net area before the
/// rings count as crossing. Valid footprints agree to rounding, about 1e-14.
const COVERAGE_TOLERANCE: f64 = 1e-7;

/// Twice the signed area of a triangle, positive counter-clockwise.
pub(super) fn doubled_area(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

/// Triangulates `rings` (indices into `rings.points`), every triangle counter-clockwise.
/// The rings are simple and apart ([`check_simple`](super::simple::check_simple)), so no two
/// points coincide and each point index names one place.
pub(super) fn triangulate(rings: &Rings) -> Result<Vec<[u32; 3]>, ExtrudeError> {
    let coords: Vec<f64> = rings.points.iter().flat_map(|p| [p.x, p.y]).collect();
    let flat = earcutr::earcut(&coords, rings.hole_starts(), 2)
        .map_err(|e| ExtrudeError::Triangulation(e.to_string()))?;
    let mut triangles = to_triangles(&flat, rings.points.len())?;
    orient(&mut triangles, &rings.points);
    check_coverage(&triangles, rings)?;
    conform(&mut triangles, rings)?;
    Ok(triangles)
}

/// Earcut's flat index list as triangles, refusing a malformed one.
fn to_triangles(flat: &[usize], points: usize) -> Result<Vec<[u32; 3]>, ExtrudeError> {
    if flat.is_empty() || !flat.len().is_multiple_of(3) {
        let why = format!("earcut returned {} indices", flat.len());
        return Err(ExtrudeError::Triangulation(why));
    }
    if let Some(bad) = flat.iter().find(|&&i| i >= points) {
        let why = format!("earcut returned index {bad} for {points} points");
        return Err(ExtrudeError::Triangulation(why));
    }
    Ok(flat
        .chunks_exact(3)
        .map(|t| [t[0] as u32, t[1] as u32, t[2] as u32])
        .collect())
}

/// Earcut winds all its triangles one way; turns them all counter-clockwise together (not one
/// by one, so a zero-area triangle keeps the orientation of its neighbours).
fn orient(triangles: &mut [[u32; 3]], points: &[DVec2]) {
    let total: f64 = triangles
        .iter()
        .map(|t| {
            doubled_area(
                points[t[0] as usize],
                points[t[1] as usize],
                points[t[2] as usize],
            )
        })
        .sum();
    if total < 0.0 {
        for t in triangles {
            t.swap(1, 2);
        }
    }
}

/// The triangles must cover the net area once: any triangle wound against the others, or a
/// sum off the shoelace area, means crossing or overlapping rings.
fn check_coverage(triangles: &[[u32; 3]], rings: &Rings) -> Result<(), ExtrudeError> {
    let p = &rings.points;
    let covered: f64 = triangles
        .iter()
        .map(|t| doubled_area(p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]).abs())
        .sum::<f64>()
        / 2.0;
    let expected = rings.area;
    if (covered - expected).abs() > COVERAGE_TOLERANCE * expected {
        return Err(ExtrudeError::Coverage { covered, expected });
    }
    Ok(())
}

/// The directed ring edges, sorted.
fn ring_edges(rings: &Rings) -> Vec<(u32, u32)> {
    let mut edges: Vec<(u32, u32)> = (0..rings.count())
        .flat_map(|r| {
            let range = rings.range(r);
            range.clone().map(move |i| {
                let j = if i + 1 == range.end {
                    range.start
                } else {
                    i + 1
                };
                (i as u32, j as u32)
            })
        })
        .collect();
    edges.sort_unstable();
    edges
}

/// The directed triangle edges whose reverse no triangle has, sorted.
fn open_edges(triangles: &[[u32; 3]]) -> Vec<(u32, u32)> {
    let mut edges: Vec<(u32, u32)> = triangles
        .iter()
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .collect();
    edges.sort_unstable();
    let has = |e: (u32, u32)| edges.binary_search(&e).is_ok();
    edges
        .iter()
        .copied()
        .filter(|&(a, b)| !has((b, a)))
        .collect()
}

/// Splits the triangles whose open edge spans ring points (see the module docs).
fn conform(triangles: &mut Vec<[u32; 3]>, rings: &Rings) -> Result<(), ExtrudeError> {
    let ring = ring_edges(rings);
    let open = open_edges(triangles);
    if open == ring {
        return Ok(());
    }
    let spanning: BTreeSet<(u32, u32)> = open
        .iter()
        .filter(|e| ring.binary_search(e).is_err())
        .copied()
        .collect();
    // The points that may lie on a spanning edge: ends of edges without a match.
    let loose: BTreeSet<u32> = ring
        .iter()
        .filter(|e| open.binary_search(e).is_err())
        .chain(&spanning)
        .flat_map(|&(a, b)| [a, b])
        .collect();
    let mut i = 0;
    while i < triangles.len() {
        match split_spanning(triangles[i], &spanning, &loose, &rings.points) {
            Some(fan) => {
                triangles[i] = fan[0];
                triangles.extend_from_slice(&fan[1..]);
            }
            None => i += 1,
        }
    }
    if open_edges(triangles) != ring {
        let why = "the triangles do not meet the rings' edges".to_string();
        return Err(ExtrudeError::Triangulation(why));
    }
    Ok(())
}

/// `t` as a fan from its third corner when one of its edges is spanning and has loose points
/// on it, `None` when it has no such edge.
fn split_spanning(
    t: [u32; 3],
    spanning: &BTreeSet<(u32, u32)>,
    loose: &BTreeSet<u32>,
    points: &[DVec2],
) -> Option<Vec<[u32; 3]>> {
    (0..3).find_map(|k| {
        let (p, q, r) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
        if !spanning.contains(&(p, q)) {
            return None;
        }
        let on = points_on(points[p as usize], points[q as usize], loose, points);
        if on.is_empty() {
            return None;
        }
        let chain: Vec<u32> = std::iter::once(p).chain(on).chain([q]).collect();
        Some(chain.windows(2).map(|w| [w[0], w[1], r]).collect())
    })
}

/// The points of `candidates` strictly inside segment `a b` (within rounding), from `a` on.
fn points_on(a: DVec2, b: DVec2, candidates: &BTreeSet<u32>, points: &[DVec2]) -> Vec<u32> {
    let ab = b - a;
    let len2 = ab.length_squared();
    let mut on: Vec<(f64, u32)> = candidates
        .iter()
        .filter_map(|&v| {
            let av = points[v as usize] - a;
            let t = av.dot(ab) / len2;
            let off = ab.perp_dot(av).abs();
            (t > 0.0 && t < 1.0 && off <= 1e-9 * len2).then_some((t, v))
        })
        .collect();
    on.sort_by(|x, y| x.0.total_cmp(&y.0));
    on.into_iter().map(|(_, v)| v).collect()
}
