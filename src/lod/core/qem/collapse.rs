//! Greedy edge collapse off a priority queue (paper III.F, steps 4–6).
//!
//! Stages:
//! 1. **Seed** (`Collapser::seed`): every edge is evaluated once — which endpoint is kept,
//!    where the merged vertex goes and what it costs — and goes on the queue ([`super::heap`]),
//!    cheapest first.
//! 2. **Pop** (`Collapser::run`): the cheapest candidate comes off. Candidates are never
//!    removed from the queue; each remembers the *stamps* of its two points, and a point's
//!    stamp changes whenever a collapse touches it, so a stale candidate is recognised and
//!    dropped when it surfaces (lazy invalidation). Stamps live in their own small array, so
//!    dropping a stale candidate costs no cache miss on the point data. Keys only grow, so the
//!    first candidate over the error limit ends the loop.
//! 3. **Validate** (`Collapser::try_collapse`, checks in [`super::validate`]), cheapest test
//!    first: the edge must have one or two triangles (and two unless both ends are on the
//!    border), must not remove a whole component or overshoot the target, must satisfy the
//!    link condition (no non-manifold edge, no duplicate triangle: a bubble glued onto
//!    non-manifold edges folds into one face), must map the removed point's wedges onto the
//!    kept point's (seams stay closed), and no moved triangle may flip or become degenerate.
//!    Then the collapse's deviation from the input surface (measured against the footprints
//!    of [`super::footprint`]) is compared with the quadric cost; a collapse that would move
//!    the surface further than its quadric says goes back on the queue at the larger cost.
//! 4. **Collapse and re-cost** (`Collapser::perform`): the edge's triangles (and a folded
//!    bubble's spare face) die, the removed point's corners move to the kept point (one
//!    relink of the corner lists of [`super::corners`]), the quadrics and footprints merge,
//!    both stamps change, and each edge around the kept point is evaluated once and queued.
//!    A rejected edge comes back this way when one of its points changes; edges rejected
//!    because of a neighbour are retried by a fresh seed when the queue runs dry short of
//!    the target.
//!
//! Placement: with [`Placement::Optimal`] a free edge (both ends interior, or both on the
//! border) goes to the minimiser of the summed quadric, falling back to the best of the two
//! endpoints and the midpoint when the 3×3 system is ill-conditioned or its solution lies far
//! from the edge; otherwise, and always with [`Placement::Endpoints`], the merged point keeps
//! one endpoint's position. The queue is ordered by the summed quadric error (√area-weighted
//! squared distance to the planes merged so far, times the curvature weight) per unit of
//! weight; the reported error is its square root, a distance.
//!
//! Per-point data that every step touches (quadric around the point, position, weight, kind
//! and flags) is packed into one 64-byte `Vert`, a single cache line, in `f32`: quadrics kept
//! around their own point lose nothing to rounding (see [`super::quadric::LocalQuadric`]).
//! The loop allocates nothing: every buffer is scratch space reused from one collapse to the
//! next.

use glam::Vec3;

use super::attributes::WedgeAttributes;
use super::corners::{Corners, DEAD, NEXT, PREV, slot_of, tri_of};
use super::footprint::Footprint;
use super::heap::{Entry, Heap};
use super::quadric::LocalQuadric;
use super::topology::{NO_TWIN, VertexKind};
use super::validate::Scratch;
use super::{Placement, StopReason};

/// A collapse goes back on the queue when its squared deviation exceeds its key by more
/// than this factor (about one queue bin, so rounding never re-queues).
pub const REQUEUE_MARGIN: f32 = 1.02;

/// How many times the queue is re-seeded when it runs dry short of the target.
pub const MAX_RESEEDS: usize = 8;

/// The hot data of one point, in one cache line.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub(super) struct Vert {
    /// Accumulated quadric, around `pos`.
    pub(super) q: LocalQuadric,
    /// Position (unit frame).
    pub(super) pos: Vec3,
    /// Total weight of the face planes merged in, before curvature weighting: the normaliser
    /// that turns the summed error into a mean squared distance.
    pub(super) area: f32,
    /// How it may take part in collapses.
    pub(super) kind: VertexKind,
    /// Whether it lies on a border.
    pub(super) border: bool,
    /// Whether a collapse moved it off its input position.
    pub(super) moved: bool,
}

/// The mutable mesh the collapser works on.
#[derive(Debug, Clone)]
pub(super) struct WorkMesh {
    /// Points.
    pub(super) verts: Vec<Vert>,
    /// Triangles and per-point corner runs.
    pub(super) corners: Corners,
    /// Triangles as wedges (empty when `plain`).
    pub(super) wedges: Vec<[u32; 3]>,
    /// True when every point has one wedge and no materials split it (no seams to keep).
    pub(super) plain: bool,
}

/// What the collapse loop aims for.
#[derive(Debug, Clone, Copy)]
pub(super) struct Goal {
    /// Stop once this many triangles (or fewer) are left.
    pub(super) target_triangles: usize,
    /// Skip collapses whose error (unit frame) exceeds this.
    pub(super) max_error: f64,
    /// Where merged points go.
    pub(super) placement: Placement,
}

/// How the loop ended.
#[derive(Debug, Clone, Copy)]
pub(super) struct Outcome {
    /// Why it stopped.
    pub(super) stop: StopReason,
    /// Largest error of a performed collapse (unit frame).
    pub(super) error: f64,
    /// Collapses performed.
    pub(super) collapses: usize,
}

/// A possible collapse: `remove` merges into `keep`, which moves to `pos`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Candidate {
    /// Queue cost (mean squared distance, unit frame).
    pub(super) cost: f32,
    /// The point that stays.
    pub(super) keep: u32,
    /// The point that goes.
    pub(super) remove: u32,
    /// Where the kept point goes.
    pub(super) pos: Vec3,
    /// Whether the merged point moves off the kept point (attributes are then
    /// interpolated).
    pub(super) free: bool,
}

/// The collapse loop and its scratch space.
pub(super) struct Collapser<'a> {
    pub(super) m: &'a mut WorkMesh,
    attrs: &'a mut WedgeAttributes,
    pub(super) goal: Goal,
    pub(super) live: usize,
    heap: Heap,
    stamp: Vec<u32>,
    /// The input surface each point stands for.
    pub(super) footprint: Footprint,
    /// Each triangle's input normal (unnormalised), against which flips are judged.
    pub(super) normal0: Vec<Vec3>,
    pub(super) s: Scratch,
    error: f64,
    over_limit: bool,
    collapses: usize,
}

/// `CAN_REMOVE[r][k]`: whether a point of class `r` may merge into one of class `k`, where a
/// class is `kind << 1 | border` (see [`class_of`]).
const CAN_REMOVE: [[bool; 10]; 10] = can_remove_table();

/// The class index of a point.
#[inline]
fn class_of(v: &Vert) -> usize {
    ((v.kind as usize) << 1) | usize::from(v.border)
}

/// Builds [`CAN_REMOVE`]: a border point only merges onto another border point; interior and
/// boundary points merge onto anything, seam points onto seam, complex or locked points,
/// complex points onto anything but a seam point (the kept point turns complex: it inherits
/// the non-manifold edges), and locked points never.
const fn can_remove_table() -> [[bool; 10]; 10] {
    let kinds = [
        VertexKind::Interior,
        VertexKind::Boundary,
        VertexKind::Seam,
        VertexKind::Complex,
        VertexKind::Locked,
    ];
    let mut t = [[false; 10]; 10];
    let mut r = 0;
    while r < 10 {
        let mut k = 0;
        while k < 10 {
            let (rk, kk) = (kinds[r >> 1], kinds[k >> 1]);
            let onto_border = r & 1 == 0 || k & 1 == 1;
            let target_ok = match rk {
                VertexKind::Locked => false,
                VertexKind::Complex => !matches!(kk, VertexKind::Seam),
                VertexKind::Seam => matches!(
                    kk,
                    VertexKind::Seam | VertexKind::Locked | VertexKind::Complex
                ),
                VertexKind::Interior | VertexKind::Boundary => true,
            };
            t[r][k] = onto_border && target_ok;
            k += 1;
        }
        r += 1;
    }
    t
}

/// Whether a point may move off its position (interior or boundary).
#[inline]
fn movable(x: &Vert) -> bool {
    matches!(x.kind, VertexKind::Interior | VertexKind::Boundary)
}

/// The removed point's planes at `p`, per unit of its weight (meshoptimizer's ranking of an
/// endpoint collapse).
#[inline]
fn removal_cost(x: &Vert, p: Vec3) -> f32 {
    let e = x.q.error(p - x.pos);
    if x.area > 0.0 { e / x.area } else { e }
}

/// Both quadrics of an edge summed around `a`'s position.
#[inline]
fn edge_quadric(a: &Vert, b: &Vert) -> LocalQuadric {
    let mut q = b.q.shifted(a.pos - b.pos);
    q.add(&a.q);
    q
}

/// The optimal placement of edge `a`–`b` as an offset from `a`, and its cost per unit of
/// weight.
#[inline]
fn optimal_offset(a: &Vert, b: &Vert) -> (Vec3, f32) {
    let q = edge_quadric(a, b);
    let (d, e) = optimal_position(&q, b.pos - a.pos);
    let norm = a.area + b.area;
    (d, if norm > 0.0 { e / norm } else { e })
}

impl<'a> Collapser<'a> {
    /// Sets up the loop over `m`.
    pub(super) fn new(m: &'a mut WorkMesh, attrs: &'a mut WedgeAttributes, goal: Goal) -> Self {
        let n = m.verts.len();
        let normal0 = m
            .corners
            .tris
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| m.verts[i as usize].pos);
                (b - a).cross(c - a)
            })
            .collect();
        Self {
            live: m.corners.tris.len(),
            heap: Heap::default(),
            stamp: vec![0; n],
            footprint: Footprint::new(m.verts.iter().map(|v| v.pos).collect(), &m.corners.tris),
            normal0,
            s: Scratch::new(n),
            error: 0.0,
            over_limit: false,
            collapses: 0,
            m,
            attrs,
            goal,
        }
    }

    /// Seeds the queue from the twins of the classification (each edge once) and collapses
    /// until the goal is met or nothing valid is left.
    pub(super) fn run(mut self, twins: &[u32]) -> Outcome {
        self.seed_edges(twins);
        let (mut reseeds, mut seeded_at) = (0, 0);
        let limit = Entry::key_of(self.goal.max_error * self.goal.max_error);
        // On a closed mesh every collapse removes two triangles: one above an odd target is
        // as close as it gets.
        let closed = !self.m.verts.iter().any(|v| v.border);
        let stop = loop {
            let target = self.goal.target_triangles;
            if self.live <= target || (closed && self.live == target + 1) {
                break StopReason::ReachedTarget;
            }
            let Some(e) = self.heap.pop() else {
                if self.over_limit {
                    break StopReason::ErrorLimit;
                }
                if self.collapses > seeded_at && reseeds < MAX_RESEEDS {
                    (reseeds, seeded_at) = (reseeds + 1, self.collapses);
                    self.heap = Heap::default();
                    self.seed_points();
                    continue;
                }
                break StopReason::NoCollapse;
            };
            if self.stamps(e.keep, e.remove) != e.stamp {
                continue;
            }
            if e.key > limit {
                self.over_limit = true;
                break StopReason::ErrorLimit;
            }
            let c = self.candidate(&e);
            self.try_collapse(&c, e);
        };
        Outcome {
            stop,
            error: self.error,
            collapses: self.collapses,
        }
    }

    /// Queues every edge once: half-edge `4t + i` stands for its edge when it has no twin or
    /// comes before its twin.
    fn seed_edges(&mut self, twins: &[u32]) {
        let tris = self.m.corners.tris.len();
        let mut batch = Vec::with_capacity(3 * tris / 2 + 16);
        for t in 0..tris {
            let v = self.m.corners.tris[t];
            for i in 0..3 {
                let h = 4 * t + i;
                let tw = twins.get(h).copied().unwrap_or(NO_TWIN);
                if tw == NO_TWIN || h < tw as usize {
                    batch.extend(self.entry(v[i], v[NEXT[i]]));
                }
            }
        }
        self.heap.extend_sized(&batch);
    }

    /// Queues every edge once by walking each point's corners (after collapses, when the
    /// twins of the input no longer apply).
    fn seed_points(&mut self) {
        let mut ring = std::mem::take(&mut self.s.ck);
        for u in 0..self.m.verts.len() as u32 {
            let epoch = self.s.next_epoch();
            self.m.corners.gather(u, &mut ring);
            for &c in &ring {
                for v in self.m.corners.others(c) {
                    if v > u && self.s.mark[v as usize] != epoch {
                        self.s.mark[v as usize] = epoch;
                        self.queue(u, v);
                    }
                }
            }
        }
        self.s.ck = ring;
    }

    /// Evaluates edge `u`–`v` and queues its best collapse, if it has one.
    #[inline]
    fn queue(&mut self, u: u32, v: u32) {
        if let Some(e) = self.entry(u, v) {
            self.heap.push(e);
        }
    }

    /// The queue entry of edge `u`–`v`'s best collapse, if it has one.
    #[inline]
    fn entry(&self, u: u32, v: u32) -> Option<Entry> {
        let (cost, keep, remove) = self.evaluate(u, v)?;
        Some(Entry {
            key: Entry::key_of_f32(cost),
            keep,
            remove,
            stamp: self.stamps(keep, remove),
        })
    }

    /// Both points' stamps, 16 bits each.
    #[inline]
    pub(super) fn stamps(&self, keep: u32, remove: u32) -> u32 {
        (self.stamp[keep as usize] & 0xffff) | (self.stamp[remove as usize] << 16)
    }

    /// The cost and direction (kept point, removed point) of the best collapse of edge
    /// `u`–`v`, if any direction is allowed.
    #[inline]
    pub(super) fn evaluate(&self, u: u32, v: u32) -> Option<(f32, u32, u32)> {
        let (a, b) = (&self.m.verts[u as usize], &self.m.verts[v as usize]);
        let (ca, cb) = (class_of(a), class_of(b));
        let (ru, rv) = (CAN_REMOVE[ca][cb], CAN_REMOVE[cb][ca]);
        if !ru && !rv {
            return None;
        }
        if ru && rv && self.goal.placement == Placement::Optimal && movable(a) && movable(b) {
            let (d, cost) = optimal_offset(a, b);
            let keep_u = d.length_squared() <= (d - (b.pos - a.pos)).length_squared();
            return Some(if keep_u { (cost, u, v) } else { (cost, v, u) });
        }
        let keep_u = if rv {
            removal_cost(b, a.pos)
        } else {
            f32::INFINITY
        };
        let keep_v = if ru {
            removal_cost(a, b.pos)
        } else {
            f32::INFINITY
        };
        Some(if keep_u <= keep_v {
            (keep_u, u, v)
        } else {
            (keep_v, v, u)
        })
    }

    /// The collapse a fresh queue entry stands for: its position is the kept point's or,
    /// for an optimal placement, the summed quadric's minimiser found again.
    fn candidate(&self, e: &Entry) -> Candidate {
        let (a, b) = (
            &self.m.verts[e.keep as usize],
            &self.m.verts[e.remove as usize],
        );
        let (ca, cb) = (class_of(a), class_of(b));
        let optimal = self.goal.placement == Placement::Optimal
            && CAN_REMOVE[ca][cb]
            && CAN_REMOVE[cb][ca]
            && movable(a)
            && movable(b);
        let (pos, cost) = if optimal {
            let (d, cost) = optimal_offset(a, b);
            (a.pos + d, cost)
        } else {
            (a.pos, removal_cost(b, a.pos))
        };
        Candidate {
            cost,
            keep: e.keep,
            remove: e.remove,
            pos,
            free: optimal,
        }
    }

    /// Validates and, if valid, performs the collapse.
    fn try_collapse(&mut self, c: &Candidate, popped: Entry) {
        if !self.topology_ok(c.keep, c.remove) || !self.geometry_ok(c) {
            return;
        }
        // Measured afresh even for a re-queued entry: its neighbours may have moved since.
        let bound = self.deviation(c);
        let need = bound * bound;
        if f64::from(bound) > self.goal.max_error {
            self.over_limit = true;
        } else if need > REQUEUE_MARGIN * f32::from_bits(popped.key).max(c.cost) {
            // The surface would move further than the quadric says: queue it at that cost.
            let e = Entry {
                key: Entry::key_of_f32(need),
                ..popped
            };
            self.heap.push(e);
        } else {
            self.error = self.error.max(f64::from(bound.max(c.cost.sqrt())));
            self.perform(c);
        }
    }

    /// Applies a validated collapse (the scratch space holds both points' corners, the
    /// edge's triangles and the wedge map).
    fn perform(&mut self, c: &Candidate) {
        let (k, r) = (c.keep, c.remove);
        if c.free && !self.attrs.is_empty() {
            self.blend_attributes(c);
        }
        for &t in self.s.shared().iter().chain(&self.s.fold) {
            self.m.corners.tris[t as usize][0] = DEAD;
        }
        self.live -= self.s.shared_len + usize::from(self.s.fold.is_some());
        let (ck, cr) = (
            std::mem::take(&mut self.s.ck),
            std::mem::take(&mut self.s.cr),
        );
        for &x in &cr {
            let (t, slot) = (tri_of(x), slot_of(x));
            if self.m.corners.tris[t][0] == DEAD {
                continue;
            }
            self.m.corners.tris[t][slot] = k;
            if !self.m.plain {
                let w = &mut self.m.wedges[t][slot];
                if let Some((_, to)) = self.s.wmap.iter().find(|(from, _)| from == w) {
                    *w = *to;
                }
            }
        }
        self.m.corners.relink(k, ck.iter().chain(&cr).copied());
        self.m.corners.clear(r);
        let pinch = self.s.shared_len == 2
            && self.m.verts[k as usize].border
            && self.m.verts[r as usize].border;
        let complex = self.m.verts[r as usize].kind == VertexKind::Complex;
        self.merge_points(k, r, c.pos);
        if (pinch || complex) && self.m.verts[k as usize].kind != VertexKind::Locked {
            // Two border points joined across the surface (the point now has two fans), or a
            // complex point's non-manifold edges passed on to it.
            self.m.verts[k as usize].kind = VertexKind::Complex;
        }
        self.collapses += 1;
        self.recost(k, &ck, &cr);
        (self.s.ck, self.s.cr) = (ck, cr);
    }

    /// Sums `r`'s quadric and footprint into `k`'s around `k`'s new position `pos`, and changes
    /// both stamps.
    fn merge_points(&mut self, k: u32, r: u32, pos: Vec3) {
        let removed = self.m.verts[r as usize];
        let kept = &mut self.m.verts[k as usize];
        if pos != kept.pos {
            kept.q = kept.q.shifted(pos - kept.pos);
            kept.moved = true;
        }
        kept.q.add(&removed.q.shifted(pos - removed.pos));
        kept.pos = pos;
        kept.area += removed.area;
        kept.border |= removed.border;
        self.footprint.merge(k, r);
        self.stamp[k as usize] = self.stamp[k as usize].wrapping_add(1);
        self.stamp[r as usize] = self.stamp[r as usize].wrapping_add(1);
    }

    /// Interpolates the kept wedge's attributes to the new position along the edge.
    fn blend_attributes(&mut self, c: &Candidate) {
        let (k, r) = (c.keep, c.remove);
        let (pk, pr) = (self.m.verts[k as usize].pos, self.m.verts[r as usize].pos);
        let d = pr - pk;
        let len2 = d.length_squared();
        let t = if len2 > 0.0 {
            ((c.pos - pk).dot(d) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let s = self.s.shared[0] as usize;
        let (tri, w) = (self.m.corners.tris[s], self.m.wedges[s]);
        let at = |p: u32| tri.iter().position(|&x| x == p).unwrap_or(0);
        self.attrs.blend(w[at(k)], w[at(r)], t);
    }

    /// Queues a fresh candidate for every edge around `k`, whose corners are the live ones
    /// of `ck` and `cr`.
    fn recost(&mut self, k: u32, ck: &[u32], cr: &[u32]) {
        let epoch = self.s.next_epoch();
        self.s.mark[k as usize] = epoch;
        for &x in ck.iter().chain(cr) {
            let tri = self.m.corners.tris[tri_of(x)];
            if tri[0] == DEAD {
                continue;
            }
            let s = slot_of(x);
            for v in [tri[NEXT[s]], tri[PREV[s]]] {
                if self.s.mark[v as usize] != epoch {
                    self.s.mark[v as usize] = epoch;
                    self.queue(k, v);
                }
            }
        }
    }
}

/// The minimiser of `q` (an offset from its centre, the edge's first point) near the edge
/// from the centre to offset `b`, or the best of the two ends and the midpoint when the solve
/// fails or lands more than two edge lengths from the midpoint; with its error.
fn optimal_position(q: &LocalQuadric, b: Vec3) -> (Vec3, f32) {
    let mid = b * 0.5;
    if let Some(d) = q.optimal()
        && d.distance_squared(mid) <= 4.0 * b.length_squared()
    {
        return (d, q.error(d));
    }
    [Vec3::ZERO, b, mid]
        .into_iter()
        .map(|d| (d, q.error(d)))
        .fold((Vec3::ZERO, f32::INFINITY), |best, c| {
            if c.1 < best.1 { c } else { best }
        })
}
