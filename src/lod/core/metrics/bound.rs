//! Stage 5, bound: the one-sided Hausdorff distance from a mesh to a surface, bounded from
//! below and above by branch and bound over the mesh's triangles, so the answer is a
//! guarantee, not a sample.
//!
//! For a triangle `T` of the mesh and any one triangle `C` of the surface, the distance to
//! `C` is convex, so its largest value over `T` is at a corner of `T`; the distance to the
//! surface is at most that. So `upper(T) = min over candidate C of max over corners of
//! dist(corner, C)`, with candidates the surface triangles nearest to the corners and the
//! centre of `T`; `lower(T)` is the largest distance of those points. Triangles are taken
//! largest `upper` first; one whose `upper` is within the tolerance of the best `lower`
//! so far is done, any other is cut into four. The result: `lower ≤ true ≤ upper ≤
//! lower · (1 + tolerance) + slack`.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use glam::Vec3;

use super::{Bvh, point_triangle_distance2};

/// Bounds on a one-sided Hausdorff distance.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HausdorffBound {
    /// A distance some point of the mesh has (≤ the true maximum), or the `floor` given
    /// when that is larger.
    pub lower: f32,
    /// No point of the mesh is farther than this from the surface.
    pub upper: f32,
    /// Triangles (pieces) looked at.
    pub pieces: usize,
}

/// A piece of a mesh triangle waiting in the queue, with the surface triangle nearest to
/// each corner.
struct Piece {
    corners: [Vec3; 3],
    nearest: [usize; 3],
    upper: f32,
    level: u8,
}

impl PartialEq for Piece {
    fn eq(&self, other: &Self) -> bool {
        self.upper == other.upper
    }
}
impl Eq for Piece {}
impl PartialOrd for Piece {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Piece {
    fn cmp(&self, other: &Self) -> Ordering {
        self.upper.total_cmp(&other.upper)
    }
}

/// Pieces are cut at most this many times (4^16 pieces per triangle); a piece that deep
/// keeps its upper bound, which stays valid.
const MAX_LEVEL: u8 = 16;

/// Bounds the one-sided Hausdorff distance from the triangles `positions`/`indices` to the
/// surface in `to`, until `upper ≤ max(lower, floor) · (1 + tolerance) + slack`, or until
/// `max_pieces` pieces were looked at (then `upper` is still a bound, only a looser one).
/// `floor` is a distance already known (e.g. from other meshes measured against the same
/// surface); a triangle that cannot pass it is not cut. An empty surface gives infinity.
///
/// ```
/// use bevy_walkthrough::lod::metrics::{Bvh, hausdorff_bound};
/// use glam::Vec3;
/// // A unit square, and a surface of one triangle over half of it 0.5 higher.
/// let square = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 0.0, 1.0), Vec3::Z];
/// let lid = Bvh::from_triangles(vec![[Vec3::Y * 0.5, Vec3::new(1.0, 0.5, 0.0), Vec3::new(0.0, 0.5, 1.0)]]);
/// let b = hausdorff_bound(&square, &[0, 2, 1, 0, 3, 2], &lid, 0.01, 0.0, 0.0, usize::MAX);
/// // The far corner (1, 0, 1) is 0.5 below and √½ across from the lid's diagonal edge.
/// let exact = (0.25f32 + 0.5).sqrt();
/// assert!(b.lower <= exact + 1e-5 && exact <= b.upper + 1e-5 && b.upper <= b.lower * 1.01 + 1e-5);
/// ```
pub fn hausdorff_bound(
    positions: &[Vec3],
    indices: &[u32],
    to: &Bvh,
    tolerance: f32,
    slack: f32,
    floor: f32,
    max_pieces: usize,
) -> HausdorffBound {
    if to.is_empty() {
        let any = indices.len() >= 3;
        let d = if any { f32::INFINITY } else { 0.0 };
        return HausdorffBound {
            lower: d,
            upper: d,
            pieces: 0,
        };
    }
    let mut search = Search {
        to,
        hint: 0,
        lower: floor.max(0.0),
        pieces: 0,
    };
    let mut heap = BinaryHeap::new();
    for t in indices.chunks_exact(3) {
        let Some(corners) = corner_positions(positions, t) else {
            continue;
        };
        let nearest = corners.map(|c| search.nearest(c));
        heap.push(search.piece(corners, nearest, 0));
    }
    let done = |upper: f32, lower: f32| upper <= lower * (1.0 + tolerance) + slack;
    let mut upper = 0.0f32;
    while let Some(piece) = heap.pop() {
        if done(piece.upper, search.lower) {
            // Every piece left has a smaller upper bound: all are done.
            upper = upper.max(piece.upper);
            break;
        }
        if piece.level >= MAX_LEVEL || search.pieces >= max_pieces {
            upper = upper.max(piece.upper);
            continue;
        }
        let [a, b, c] = piece.corners;
        let [na, nb, nc] = piece.nearest;
        let (ab, bc, ca) = ((a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5);
        let [nab, nbc, nca] = [ab, bc, ca].map(|p| search.nearest(p));
        let level = piece.level + 1;
        for (corners, nearest) in [
            ([a, ab, ca], [na, nab, nca]),
            ([ab, b, bc], [nab, nb, nbc]),
            ([ca, bc, c], [nca, nbc, nc]),
            ([ab, bc, ca], [nab, nbc, nca]),
        ] {
            heap.push(search.piece(corners, nearest, level));
        }
    }
    HausdorffBound {
        lower: search.lower,
        upper: upper.max(search.lower),
        pieces: search.pieces,
    }
}

struct Search<'a> {
    to: &'a Bvh,
    hint: usize,
    lower: f32,
    pieces: usize,
}

impl Search<'_> {
    /// The surface triangle nearest to `p`; its distance raises the lower bound.
    fn nearest(&mut self, p: Vec3) -> usize {
        if let Some((d2, _)) = self.to.nearest_from(p, &mut self.hint) {
            if self.to.triangle(self.hint).is_none() {
                // The hint was out of range, so the search started at the first triangle.
                self.hint = 0;
                return self.nearest(p);
            }
            self.lower = self.lower.max(d2.sqrt());
        }
        self.hint
    }

    /// A piece with the nearest triangles of its corners: the one of its centre is looked
    /// up, and the upper bound is the best of those four triangles'.
    fn piece(&mut self, corners: [Vec3; 3], nearest: [usize; 3], level: u8) -> Piece {
        self.pieces += 1;
        let centre = self.nearest((corners[0] + corners[1] + corners[2]) / 3.0);
        let upper = [centre, nearest[0], nearest[1], nearest[2]]
            .iter()
            .filter_map(|&t| self.to.triangle(t))
            .map(|t| {
                corners
                    .iter()
                    .map(|c| point_triangle_distance2(*c, t))
                    .fold(0.0f32, f32::max)
            })
            .fold(f32::INFINITY, f32::min)
            .sqrt();
        Piece {
            corners,
            nearest,
            upper,
            level,
        }
    }
}

fn corner_positions(positions: &[Vec3], t: &[u32]) -> Option<[Vec3; 3]> {
    Some([
        *positions.get(t[0] as usize)?,
        *positions.get(t[1] as usize)?,
        *positions.get(t[2] as usize)?,
    ])
}
