//! The rings must be simple and apart: no edge may cross, overlap or touch another edge, and
//! no two rings (or two stretches of one ring) may share a point. Earcut triangulates crossing
//! rings without complaint, into triangles that overlap where the ring winds twice; rings
//! that touch at a point would make the vertical edge there a wall corner of four walls, so
//! the building would not be a 2-manifold.

use glam::DVec2;

use super::ExtrudeError;
use super::rings::Rings;

/// One ring edge for the sweep.
#[derive(Debug, Clone, Copy)]
struct Edge {
    a: DVec2,
    b: DVec2,
    ring: usize,
    /// Its index in the ring, and the ring's length.
    index: usize,
    len: usize,
}

impl Edge {
    /// Whether `other` follows or precedes this edge in the same ring.
    fn adjacent(&self, other: &Edge) -> bool {
        self.ring == other.ring
            && ((self.index + 1) % self.len == other.index
                || (other.index + 1) % self.len == self.index)
    }

    fn min_x(&self) -> f64 {
        self.a.x.min(self.b.x)
    }

    fn max_x(&self) -> f64 {
        self.a.x.max(self.b.x)
    }

    fn y_overlaps(&self, other: &Edge) -> bool {
        let (lo, hi) = (self.a.y.min(self.b.y), self.a.y.max(self.b.y));
        other.a.y.min(other.b.y) <= hi && other.a.y.max(other.b.y) >= lo
    }
}

/// Fails with the two rings (the same twice for a ring crossing itself) of the first pair of
/// conflicting edges found: a sweep over the edges sorted by their west end, near-linear for
/// footprints.
pub(super) fn check_simple(rings: &Rings) -> Result<(), ExtrudeError> {
    let mut edges: Vec<Edge> = (0..rings.count())
        .flat_map(|ring| {
            let ps = &rings.points[rings.range(ring)];
            (0..ps.len()).map(move |i| Edge {
                a: ps[i],
                b: ps[(i + 1) % ps.len()],
                ring,
                index: i,
                len: ps.len(),
            })
        })
        .collect();
    edges.sort_by(|e, f| e.min_x().total_cmp(&f.min_x()));
    for (i, e) in edges.iter().enumerate() {
        let near = edges[i + 1..].iter().take_while(|f| f.min_x() <= e.max_x());
        let Some((f, touch)) = near
            .filter(|f| e.y_overlaps(f))
            .find_map(|f| conflict(e, f).map(|touch| (f, touch)))
        else {
            continue;
        };
        let (first, second) = (e.ring.min(f.ring), e.ring.max(f.ring));
        return Err(match touch {
            true => ExtrudeError::RingsTouch { first, second },
            false => ExtrudeError::RingsCross { first, second },
        });
    }
    Ok(())
}

/// Twice the signed area of `p q r`.
fn orient(p: DVec2, q: DVec2, r: DVec2) -> f64 {
    (q - p).perp_dot(r - p)
}

/// Whether `r`, collinear with `p q`, lies strictly between them.
fn inside(p: DVec2, q: DVec2, r: DVec2) -> bool {
    r != p && r != q && (r - p).dot(q - p) > 0.0 && (r - q).dot(p - q) > 0.0
}

/// How two edges conflict: `Some(false)` when they cross or overlap, `Some(true)` when they
/// only touch (a corner of one on the other, or a corner both have that is not the joint of
/// two neighbouring edges), `None` when they are apart.
fn conflict(e: &Edge, f: &Edge) -> Option<bool> {
    let ends = [
        (e.a, e.b, f.a, f.b),
        (e.a, e.b, f.b, f.a),
        (e.b, e.a, f.a, f.b),
        (e.b, e.a, f.b, f.a),
    ];
    if let Some((s, u, _, v)) = ends.into_iter().find(|(s, _, t, _)| s == t) {
        // Lying along each other (or being the same edge) is an overlap; neighbours in a ring
        // share their joint, other edges must not share a corner.
        let along = u == v || (orient(s, u, v) == 0.0 && (u - s).dot(v - s) > 0.0);
        return match (along, e.adjacent(f)) {
            (true, _) => Some(false),
            (false, true) => None,
            (false, false) => Some(true),
        };
    }
    let (o1, o2) = (orient(e.a, e.b, f.a), orient(e.a, e.b, f.b));
    let (o3, o4) = (orient(f.a, f.b, e.a), orient(f.a, f.b, e.b));
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return Some(false);
    }
    let touches = (o1 == 0.0 && inside(e.a, e.b, f.a))
        || (o2 == 0.0 && inside(e.a, e.b, f.b))
        || (o3 == 0.0 && inside(f.a, f.b, e.a))
        || (o4 == 0.0 && inside(f.a, f.b, e.b));
    touches.then_some(true)
}
