//! Validity checks and the deviation bound of one collapse (paper III.F, step 5: "judge
//! whether the edge can be folded").
//!
//! Stages, cheapest first, each able to reject the collapse `r → k`:
//! 1. **Edge** (`Collapser::topology_ok`): gather `r`'s corners and find the edge's
//!    triangles: one or two, and one only when both ends are on a border (an interior edge
//!    between two border points would pinch the surface); the collapse must not remove a
//!    whole component or overshoot the target count.
//! 2. **Link condition**: gather `k`'s corners; the points adjacent to both ends must be
//!    exactly the opposite corners of the edge's triangles (otherwise an edge would get three
//!    triangles), and no triangle of `r` may become a copy of one of `k`'s.
//! 3. **Seams** (`map_wedges`): every wedge of `r` must have exactly one counterpart at `k`
//!    across the edge's triangles, so that seams slide along themselves and never tear.
//! 4. **Geometry** (`flips`): every triangle that moves keeps its orientation within
//!    [`FLIP_COS`], does not turn against its input normal and does not become degenerate.
//! 5. **Deviation** (`Collapser::deviation_bound`): an estimate of how far the new fan lies
//!    from the surface the two points already stand for.
//!
//! The scratch space ([`Scratch`]) is reused by every collapse; marks use epochs, so nothing is
//! cleared between collapses.

use glam::Vec3;

use super::collapse::{Candidate, Collapser};
use super::corners::{Corners, NEXT, PREV, slot_of, tri_of};
use super::topology::VertexKind;

/// Most triangles one collapsed edge may have: more than two only on a non-manifold edge
/// between complex points, which may shorten along itself.
pub const MAX_SHARED: usize = 8;

/// A moved triangle whose normal turns further than this cosine (about 78°) is a flip.
pub const FLIP_COS: f32 = 0.2;

/// A triangle whose doubled area is below this fraction of its squared edge lengths is
/// degenerate.
pub const DEGENERATE_RATIO: f32 = 1e-6;

/// Buffers shared by the checks of every collapse.
#[derive(Debug, Clone)]
pub(super) struct Scratch {
    /// Live corners of the kept point.
    pub(super) ck: Vec<u32>,
    /// Live corners of the removed point.
    pub(super) cr: Vec<u32>,
    /// Triangles of the edge.
    pub(super) shared: [u32; MAX_SHARED],
    /// How many of `shared` are used.
    pub(super) shared_len: usize,
    /// Per-point marks, compared against `epoch`.
    pub(super) mark: Vec<u32>,
    epoch: u32,
    /// Wedge of the removed point → wedge of the kept point.
    pub(super) wmap: Vec<(u32, u32)>,
    fan: Vec<FanTriangle>,
}

impl Scratch {
    /// Scratch space for `points` points.
    pub(super) fn new(points: usize) -> Self {
        Self {
            ck: Vec::new(),
            cr: Vec::new(),
            shared: [0; MAX_SHARED],
            shared_len: 0,
            mark: vec![0; points],
            epoch: 0,
            wmap: Vec::new(),
            fan: Vec::new(),
        }
    }

    /// Three fresh mark values (`e`, `e + 1` and `e + 2`), never used before.
    pub(super) fn next_epoch(&mut self) -> u32 {
        if self.epoch >= u32::MAX - 6 {
            self.mark.fill(0);
            self.epoch = 0;
        }
        self.epoch += 3;
        self.epoch
    }

    /// The edge's triangles.
    pub(super) fn shared(&self) -> &[u32] {
        &self.shared[..self.shared_len]
    }
}

impl Collapser<'_> {
    /// Stages 1–2: edge multiplicity, border pinching, component removal, target overshoot
    /// and the link condition. Leaves both points' corners in the scratch space.
    pub(super) fn topology_ok(&mut self, k: u32, r: u32) -> bool {
        let mut cr = std::mem::take(&mut self.s.cr);
        self.m.corners.gather(r, &mut cr);
        self.s.shared_len = 0;
        let mut ok = true;
        for &x in &cr {
            let t = tri_of(x);
            if self.m.corners.tris[t].contains(&k) {
                if self.s.shared_len == MAX_SHARED {
                    ok = false;
                    break;
                }
                self.s.shared[self.s.shared_len] = t as u32;
                self.s.shared_len += 1;
            }
        }
        self.s.cr = cr;
        let e = self.s.shared_len;
        let v = &self.m.verts;
        let both_border = v[r as usize].border && v[k as usize].border;
        let both_complex =
            v[r as usize].kind == VertexKind::Complex && v[k as usize].kind == VertexKind::Complex;
        let multiplicity_ok = match e {
            0 => false,
            1 => both_border,
            2 => true,
            _ => both_complex,
        };
        if !ok || !multiplicity_ok || self.live - e < self.goal.target_triangles {
            return false;
        }
        let mut ck = std::mem::take(&mut self.s.ck);
        self.m.corners.gather(k, &mut ck);
        self.s.ck = ck;
        self.s.cr.len() + self.s.ck.len() != 2 * e && self.link_condition(k, r)
    }

    /// The common neighbours of `k` and `r` must be the opposite corners of the edge's
    /// triangles, or points where a border edge of `k` and a border edge of `r` zip into one
    /// manifold edge; and no triangle of `r` may turn into a copy of a triangle of `k`.
    fn link_condition(&mut self, k: u32, r: u32) -> bool {
        let near = self.s.next_epoch();
        let (common, seen) = (near + 1, near + 2);
        let c = &self.m.corners;
        for &x in &self.s.ck {
            for o in c.others(x) {
                self.s.mark[o as usize] = near;
            }
        }
        let mut count = 0;
        for &x in &self.s.cr {
            for o in c.others(x) {
                if o != k && self.s.mark[o as usize] == near {
                    self.s.mark[o as usize] = common;
                    count += 1;
                }
            }
        }
        if count > self.s.shared_len && !self.extra_neighbours_zip(k, r, common, seen) {
            return false;
        }
        let c = &self.m.corners;
        let mark = &self.s.mark;
        self.s.cr.iter().all(|&x| {
            let [a, b] = c.others(x);
            let both = |m: u32| m == common || m == seen;
            if a == k || b == k || !both(mark[a as usize]) || !both(mark[b as usize]) {
                return true;
            }
            !self.s.ck.iter().any(|&y| {
                let o = c.tris[tri_of(y)];
                o.contains(&a) && o.contains(&b)
            })
        })
    }

    /// Whether every common neighbour of `k` and `r` that is not an opposite corner of the
    /// edge joins each of them by a single border edge, the two running opposite ways (they
    /// zip into one manifold edge). Marks each common neighbour `seen` once looked at.
    fn extra_neighbours_zip(&mut self, k: u32, r: u32, common: u32, seen: u32) -> bool {
        let c = &self.m.corners;
        let shared = &self.s.shared[..self.s.shared_len];
        for &x in &self.s.cr {
            for o in c.others(x) {
                if o == k || self.s.mark[o as usize] != common {
                    continue;
                }
                self.s.mark[o as usize] = seen;
                let opposite = shared.iter().any(|&t| c.tris[t as usize].contains(&o));
                if !opposite && !zips(c, &self.s.ck, &self.s.cr, k, r, o) {
                    return false;
                }
            }
        }
        true
    }
    /// Stages 3–4: wedges map across the edge, and no moved triangle flips or degenerates.
    pub(super) fn geometry_ok(&mut self, c: &Candidate) -> bool {
        let (k, r) = (c.keep, c.remove);
        let kpos = self.m.verts[k as usize].pos;
        (self.m.plain || self.map_wedges(k, r))
            && !self.flips(&self.s.cr, r, k, c.pos)
            && (c.pos == kpos || !self.flips(&self.s.ck, k, r, c.pos))
    }

    /// Maps each wedge of `r` to a wedge of `k` through the edge's triangles; every wedge of
    /// `r` still in use must get exactly one image.
    fn map_wedges(&mut self, k: u32, r: u32) -> bool {
        self.s.wmap.clear();
        for i in 0..self.s.shared_len {
            let t = self.s.shared[i] as usize;
            let (tri, w) = (self.m.corners.tris[t], self.m.wedges[t]);
            let at = |p: u32| tri.iter().position(|&x| x == p).unwrap_or(0);
            let (wr, wk) = (w[at(r)], w[at(k)]);
            match self.s.wmap.iter().find(|(from, _)| *from == wr) {
                Some((_, to)) if *to != wk => return false,
                Some(_) => {}
                None => self.s.wmap.push((wr, wk)),
            }
        }
        self.s.cr.iter().all(|&x| {
            let wr = self.m.wedges[tri_of(x)][slot_of(x)];
            self.s.wmap.iter().any(|(from, _)| *from == wr)
        })
    }

    /// Whether moving point `moving` to `p` flips or degenerates one of the triangles at
    /// `corners` that survive (those without `other`).
    fn flips(&self, corners: &[u32], moving: u32, other: u32, p: Vec3) -> bool {
        let v = &self.m.verts;
        let old = v[moving as usize].pos;
        corners.iter().any(|&x| {
            let t = tri_of(x);
            let tri = self.m.corners.tris[t];
            if tri.contains(&other) {
                return false;
            }
            let s = slot_of(x);
            let (a, b) = (v[tri[NEXT[s]] as usize].pos, v[tri[PREV[s]] as usize].pos);
            bad_move(a, b, old, p, self.normal0[t])
        })
    }

    /// An estimate of how far the collapsed surface can be from the original one: the
    /// deviation the two points already carry plus how far the surface moves here, measured
    /// both ways: the moved points' old positions to the new triangles, and each new
    /// triangle's centroid to the old triangles that share one of its other corners (the
    /// nearest old surface in practice, at a third of the cost of all of them). Only the
    /// triangles that move are compared: in endpoint placement, the removed point's fan.
    pub(super) fn deviation_bound(&mut self, c: &Candidate) -> f32 {
        let (k, r) = (c.keep, c.remove);
        let v = &self.m.verts;
        let (pk, pr) = (v[k as usize].pos, v[r as usize].pos);
        let k_moves = c.pos != pk;
        let mut fan = std::mem::take(&mut self.s.fan);
        fan.clear();
        let moving: [&[u32]; 2] = [&self.s.cr, if k_moves { &self.s.ck } else { &[] }];
        for &x in moving.iter().flat_map(|f| f.iter()) {
            let ids = self.m.corners.tris[tri_of(x)];
            let old = ids.map(|i| v[i as usize].pos);
            let dies = ids.contains(&k) && ids.contains(&r);
            let new = if dies {
                None
            } else {
                let mut t = old;
                for (i, p) in ids.iter().zip(t.iter_mut()) {
                    if *i == k || *i == r {
                        *p = c.pos;
                    }
                }
                Some(t)
            };
            fan.push(FanTriangle { ids, old, new });
        }
        let to_new =
            |p: Vec3, off: f32, beat: f32| nearest(p, fan.iter().filter_map(|t| t.new), off, beat);
        let (br, bk) = (self.bound[r as usize], self.bound[k as usize]);
        let carried = br.max(bk);
        // Every term below is at least `carried` (each new triangle's centroid term is), so
        // starting from it changes no result and lets the first search stop early too.
        let mut out = carried;
        out = out.max(br + to_new(pr, br, out));
        out = out.max(if k_moves {
            bk + to_new(pk, bk, out)
        } else {
            bk
        });
        for t in &fan {
            let Some(new) = t.new else { continue };
            let centroid = (new[0] + new[1] + new[2]) / 3.0;
            // The corners of `t` other than the collapsed edge's ends.
            let [a, b, c] = t.ids.map(|p| if p == k || p == r { u32::MAX } else { p });
            // `t` itself before the move comes first: it is the likeliest to settle the
            // search at once (the minimum does not depend on the order).
            let near = nearest(
                centroid,
                std::iter::once(t.old).chain(
                    fan.iter()
                        .filter(|o| {
                            o.ids
                                .iter()
                                .any(|&p| p != u32::MAX && (p == a || p == b || p == c))
                        })
                        .map(|o| o.old),
                ),
                carried,
                out,
            );
            out = out.max(near + carried);
        }
        self.s.fan = fan;
        if out.is_finite() { out } else { carried }
    }
}

/// The distance from `p` to the nearest of `tris`, or, once `off` plus the distance so far is
/// known not to exceed `beat`, that distance so far: either way `beat.max(off + result)` is
/// what the full minimum gives, and the remaining triangles are skipped.
#[inline]
fn nearest(p: Vec3, tris: impl Iterator<Item = [Vec3; 3]>, off: f32, beat: f32) -> f32 {
    let mut m = f32::INFINITY;
    for t in tris {
        m = m.min(point_triangle_distance2(p, t));
        if off + m.sqrt() <= beat {
            break;
        }
    }
    m.sqrt()
}

/// A triangle around a collapse: its points, corners before, and corners after (`None` when
/// the collapse removes it).
#[derive(Debug, Clone, Copy)]
pub(super) struct FanTriangle {
    ids: [u32; 3],
    old: [Vec3; 3],
    new: Option<[Vec3; 3]>,
}

/// Whether the edges `k`–`x` and `r`–`x` each have one triangle (among the corners `ck` of
/// `k` and `cr` of `r`) and run opposite ways once `r` is `k`, so that they merge into one
/// manifold edge.
fn zips(c: &Corners, ck: &[u32], cr: &[u32], k: u32, r: u32, x: u32) -> bool {
    // +1: the triangle runs p → x (x follows p); -1: x → p.
    let direction = |corners: &[u32], p: u32| -> Option<i32> {
        let mut found = None;
        for &y in corners {
            let [next, prev] = c.others(y);
            let d = if next == x {
                1
            } else if prev == x {
                -1
            } else {
                continue;
            };
            if found.is_some() {
                return None;
            }
            found = Some(d);
        }
        debug_assert!(c.tris.iter().any(|t| t.contains(&p)));
        found
    };
    matches!((direction(ck, k), direction(cr, r)), (Some(a), Some(b)) if a == -b)
}

/// Whether moving corner `old` of the triangle (`old`, `a`, `b`) to `new` flips or
/// degenerates it: its normal turns past [`FLIP_COS`] in one step, or ends up facing against
/// the triangle's input normal `first` (so that a series of small turns cannot flip it
/// either). A triangle that was already degenerate may move anywhere. No square roots.
pub fn bad_move(a: Vec3, b: Vec3, old: Vec3, new: Vec3, first: Vec3) -> bool {
    let ab = b - a;
    let (ao, an) = (old - a, new - a);
    let (n0, n1) = (ab.cross(ao), ab.cross(an));
    let (l0, l1) = (n0.length_squared(), n1.length_squared());
    let span = |x: Vec3, y: Vec3| {
        let s = ab.length_squared() + x.length_squared() + y.length_squared();
        DEGENERATE_RATIO * DEGENERATE_RATIO * s * s
    };
    if l0 <= span(ao, old - b) {
        return false;
    }
    if l1 <= span(an, new - b) {
        return true;
    }
    let d = n0.dot(n1);
    d <= 0.0 || d * d <= FLIP_COS * FLIP_COS * l0 * l1 || n1.dot(first) < 0.0
}

/// Squared distance from `p` to the triangle `t` (Ericson, Real-Time Collision Detection
/// 5.1.5).
pub fn point_triangle_distance2(p: Vec3, t: [Vec3; 3]) -> f32 {
    let [a, b, c] = t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length_squared();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length_squared();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return p.distance_squared(a + ab * (d1 / (d1 - d3)));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length_squared();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return p.distance_squared(a + ac * (d2 / (d2 - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return p.distance_squared(b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))));
    }
    let sum = va + vb + vc;
    if sum.abs() <= f32::MIN_POSITIVE {
        return ap
            .length_squared()
            .min(bp.length_squared())
            .min(cp.length_squared());
    }
    p.distance_squared(a + ab * (vb / sum) + ac * (vc / sum))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moving_a_corner_across_the_opposite_edge_is_a_flip() {
        let (a, b) = (Vec3::ZERO, Vec3::X);
        let old = Vec3::new(0.5, 1.0, 0.0);
        let first = Vec3::Z; // (old, a, b) winds counter-clockwise seen from +z
        assert!(!bad_move(a, b, old, Vec3::new(0.3, 0.8, 0.1), first));
        assert!(bad_move(a, b, old, Vec3::new(0.5, -1.0, 0.0), first));
        assert!(
            bad_move(a, b, old, Vec3::new(2.0, 0.0, 0.0), first),
            "degenerate"
        );
    }

    #[test]
    fn point_triangle_distance_covers_regions() {
        let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
        assert!((point_triangle_distance2(Vec3::new(0.2, 0.2, 3.0), t) - 9.0).abs() < 1e-5);
        assert!((point_triangle_distance2(Vec3::new(-1.0, -1.0, 0.0), t) - 2.0).abs() < 1e-6);
        assert!((point_triangle_distance2(Vec3::new(1.0, 1.0, 0.0), t) - 0.5).abs() < 1e-6);
    }
}
