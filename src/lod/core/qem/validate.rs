//! Validity checks and the deviation of one collapse (paper III.F, step 5: "judge whether the
//! edge can be folded").
//!
//! Stages, cheapest first, each able to reject the collapse `r → k`:
//! 1. **Edge** (`Collapser::topology_ok`): gather `r`'s corners and find the edge's
//!    triangles: one or two, and one only when both ends are on a border (an interior edge
//!    between two border points would pinch the surface); the collapse must not remove a
//!    whole component or overshoot the target count.
//! 2. **Link condition**: gather `k`'s corners; the points adjacent to both ends must be
//!    exactly the opposite corners of the edge's triangles (otherwise an edge would get three
//!    triangles), and no triangle of `r` may become a copy of one of `k`'s, except where the
//!    collapse folds a *bubble* (a tetrahedron glued onto non-manifold edges) flat: then one
//!    of the two copies dies with the edge's triangles (`Collapser::fold_copy`).
//! 3. **Seams** (`map_wedges`): every wedge of `r` must have exactly one counterpart at `k`
//!    across the edge's triangles, so that seams slide along themselves and never tear.
//! 4. **Geometry** (`flips`): every triangle that moves keeps its orientation within
//!    [`FLIP_COS`], does not turn against its input normal and does not become degenerate.
//! 5. **Deviation** (`Collapser::deviation`): how far the star the collapse leaves lies from
//!    the input surface both points stand for, both ways ([`super::footprint`]).
//!
//! The scratch space (`Scratch`) is reused by every collapse; marks use epochs, so nothing is
//! cleared between collapses.

use glam::Vec3;

use super::Placement;
use super::collapse::{Candidate, Collapser};
use super::corners::{Corners, NEXT, PREV, slot_of, tri_of};
use super::footprint::Star;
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
    /// Live corners of a third point (see `Collapser::fold_copy`).
    around: Vec<u32>,
    /// A triangle that dies with the edge's: one of two copies the collapse makes (see
    /// `Collapser::fold_copy`).
    pub(super) fold: Option<u32>,
    /// Triangles of the edge.
    pub(super) shared: [u32; MAX_SHARED],
    /// How many of `shared` are used.
    pub(super) shared_len: usize,
    /// Per-point marks, compared against `epoch`.
    pub(super) mark: Vec<u32>,
    epoch: u32,
    /// Wedge of the removed point → wedge of the kept point.
    pub(super) wmap: Vec<(u32, u32)>,
    /// The star a collapse would leave: each triangle's corners after it...
    star: Star,
    /// ...and its points before it.
    star_ids: Vec<[u32; 3]>,
    /// Per star triangle, an input triangle near it (see [`super::footprint`]).
    near: Vec<u32>,
}

impl Scratch {
    /// Scratch space for `points` points.
    pub(super) fn new(points: usize) -> Self {
        Self {
            ck: Vec::new(),
            cr: Vec::new(),
            around: Vec::new(),
            fold: None,
            shared: [0; MAX_SHARED],
            shared_len: 0,
            mark: vec![0; points],
            epoch: 0,
            wmap: Vec::new(),
            star: Star::default(),
            star_ids: Vec::new(),
            near: Vec::new(),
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
        self.s.fold = None;
        self.s.cr.len() + self.s.ck.len() != 2 * e
            && self.link_condition(k, r)
            && self.live - e - usize::from(self.s.fold.is_some()) >= self.goal.target_triangles
    }

    /// The common neighbours of `k` and `r` must be the opposite corners of the edge's
    /// triangles, or points where a border edge of `k` and a border edge of `r` zip into one
    /// manifold edge; and no triangle of `r` may turn into a copy of a triangle of `k`
    /// (unless it folds a bubble, see [`Collapser::fold_copy`]).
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
        let cr = std::mem::take(&mut self.s.cr);
        let ok = cr.iter().all(|&x| {
            let [a, b] = self.m.corners.others(x);
            let both = |m: u32| m == common || m == seen;
            let mark = &self.s.mark;
            a == k || b == k || !both(mark[a as usize]) || !both(mark[b as usize]) || {
                self.fold_copy(k, r, &cr, x)
            }
        });
        self.s.cr = cr;
        ok
    }

    /// Whether the triangle (`r`, `a`, `b`) of `r`'s corner `x` (one of `cr`) may turn into
    /// (`k`, `a`, `b`): always, unless `k` has a triangle on `a` and `b` already, which the
    /// collapse would double.
    ///
    /// Such a copy arises where a closed tetrahedron (`k`, `r`, `a`, `b`) sits on a surface
    /// whose own triangles also meet at the edges of (`k`, `a`, `b`): a *bubble* glued onto
    /// non-manifold edges (beetle.obj has them, and simplifying its fins makes more). The
    /// collapse folds the bubble flat, and one of the two copies, which cover the same points,
    /// is removed with the edge's triangles ([`Scratch::fold`]): the one whose winding on
    /// `a`–`b` agrees less with the surface's triangles there. Allowed only when each edge
    /// of the copy keeps at least two triangles, so a lone tetrahedron never flattens (its
    /// edges would become borders); at most one copy per collapse.
    fn fold_copy(&mut self, k: u32, r: u32, cr: &[u32], x: u32) -> bool {
        let c = &self.m.corners;
        let [a, b] = c.others(x);
        let Some(y) = self.s.ck.iter().copied().find(|&y| {
            let o = c.others(y);
            o.contains(&a) && o.contains(&b)
        }) else {
            return true;
        };
        // Triangles left on k–p: k's own without r and r's without k (which include both
        // copies, one of which goes).
        let on_spoke = |p: u32| {
            let with = |corners: &[u32], not: u32| {
                corners
                    .iter()
                    .filter(|&&z| {
                        let o = c.others(z);
                        o.contains(&p) && !o.contains(&not)
                    })
                    .count()
            };
            with(&self.s.ck, r) + with(cr, k)
        };
        if self.s.fold.is_some() || on_spoke(a) < 3 || on_spoke(b) < 3 {
            return false;
        }
        // The other triangles on a–b, and how many of them run a → b, the way x does.
        let mut around = std::mem::take(&mut self.s.around);
        self.m.corners.gather(a, &mut around);
        let c = &self.m.corners;
        let (mut others, mut along_x) = (0, 0);
        for &z in &around {
            let t = tri_of(z);
            if t == tri_of(x) || t == tri_of(y) {
                continue;
            }
            match c.others(z) {
                [n, _] if n == b => along_x += 1,
                [_, p] if p == b => {}
                _ => continue,
            }
            others += 1;
        }
        self.s.around = around;
        if others == 0 {
            return false;
        }
        // y runs b → a when it is the reverse of x's copy, a → b when it is the same.
        let along_y = if c.others(y) == [b, a] {
            others - along_x
        } else {
            along_x
        };
        // A copy agrees with a triangle on a–b that runs the other way: keep the one more
        // triangles agree with (y, which does not move, on a tie).
        let keep_x = along_y > along_x;
        self.s.fold = Some(tri_of(if keep_x { y } else { x }) as u32);
        true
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
            if tri.contains(&other) || self.s.fold == Some(t as u32) {
                return false;
            }
            let s = slot_of(x);
            let (a, b) = (v[tri[NEXT[s]] as usize].pos, v[tri[PREV[s]] as usize].pos);
            bad_move(a, b, old, p, self.normal0[t])
        })
    }

    /// How far collapse `c` moves the surface from the input, measured both ways between the
    /// footprints of both points and the star the collapse leaves (see [`super::footprint`]).
    pub(super) fn deviation(&mut self, c: &Candidate) -> f32 {
        let (k, r) = (c.keep, c.remove);
        let k_moves = c.pos != self.m.verts[k as usize].pos;
        let (mut star, mut corners) = (
            std::mem::take(&mut self.s.star),
            std::mem::take(&mut self.s.star_ids),
        );
        star.clear();
        corners.clear();
        // The removed point's triangles come first: they all move; the kept point's move only
        // with it.
        let mut moved = 0;
        for (i, &x) in self.s.cr.iter().chain(&self.s.ck).enumerate() {
            let ids = self.m.corners.tris[tri_of(x)];
            if (ids.contains(&k) && ids.contains(&r)) || self.s.fold == Some(tri_of(x) as u32) {
                continue;
            }
            let at = |p: u32| {
                if p == k || p == r {
                    c.pos
                } else {
                    self.m.verts[p as usize].pos
                }
            };
            star.push(ids.map(at));
            corners.push(ids);
            if i < self.s.cr.len() || k_moves {
                moved += 1;
            }
        }
        let fp = &self.footprint;
        // Only a deviation beyond the quadric's own estimate changes what happens to the
        // collapse: probes nearer than that need no exact distance.
        let beat = c.cost.max(0.0).sqrt().min(self.goal.max_error as f32);
        let mut worst = fp.input_to_star(&[r, k], &star, beat, &mut self.s.near);
        // With endpoint placement every corner stays on the input, so a moved triangle strays
        // furthest inside or along its new spokes: probe the middle of each spoke as well
        // (each spoke runs from the kept point to the next corner of one triangle).
        let spokes = self.goal.placement == Placement::Endpoints;
        for (t, (ids, &first)) in corners.iter().zip(&self.s.near).enumerate().take(moved) {
            let owners = ids.map(|p| if p == r { k } else { p });
            let owners = [r, owners[0], owners[1], owners[2]];
            worst = worst.max(fp.star_to_input(star.centroid(t), &owners, first, worst));
            if spokes {
                let s = ids.iter().position(|&p| p == k || p == r).unwrap_or(0);
                let tri = star.corners(t);
                let mid = (tri[s] + tri[NEXT[s]]) * 0.5;
                worst = worst.max(fp.star_to_input(mid, &owners, first, worst));
            }
        }
        (self.s.star, self.s.star_ids) = (star, corners);
        if worst.is_finite() {
            worst
        } else {
            // Nothing to measure against (never seen on real meshes): how far the removed
            // point travels, a finite stand-in, so that the queue cannot spin on it.
            c.pos.distance(self.m.verts[r as usize].pos)
        }
    }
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
}
