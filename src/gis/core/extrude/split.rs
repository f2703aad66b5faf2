//! Step 4: the footprint's triangles cut along the roof's creases, so each piece lies in one
//! roof plane.
//!
//! The triangles are cut by one crease line at a time, every piece by every line. A cut point
//! is made once per edge and line (keyed by the edge's two point indices and the line) and
//! shared by both pieces beside the edge, so the cut triangulation stays conforming: no
//! T-junctions, and the footprint's boundary edges are split at the same points the walls use.
//! Pieces stay convex (a triangle cut by lines), so each becomes a fan.
//!
//! Real footprints have sliver triangles (nearly collinear corners); a crease through one
//! would cut two of its edges at points a hair apart, which the `f32` mesh would merge into a
//! collapsed triangle. So a cut point within [`MERGE`] of a point already on the same crease
//! is that point, and pieces drop the repeated corners (and vanish if nothing is left).

use std::collections::HashMap;

use glam::DVec2;

use super::heights::Heights;

/// Cut points nearer than this (metres) to a point already on their crease are that point.
const MERGE: f64 = 1e-4;

/// The points on one crease line, bucketed by position for the [`MERGE`] look-up.
#[derive(Debug, Clone, PartialEq, Default)]
struct OnLine(HashMap<(i64, i64), Vec<u32>>);

impl OnLine {
    fn cell(p: DVec2) -> (i64, i64) {
        ((p.x / MERGE).floor() as i64, (p.y / MERGE).floor() as i64)
    }

    fn insert(&mut self, p: DVec2, v: u32) {
        self.0.entry(Self::cell(p)).or_default().push(v);
    }

    /// A point within [`MERGE`] of `p`.
    fn near(&self, p: DVec2, points: &[DVec2]) -> Option<u32> {
        let (x, y) = Self::cell(p);
        let cells = (x - 1..=x + 1).flat_map(|i| (y - 1..=y + 1).map(move |j| (i, j)));
        cells
            .filter_map(|c| self.0.get(&c))
            .flatten()
            .copied()
            .find(|&v| (points[v as usize] - p).length() < MERGE)
    }
}

/// The footprint's triangulation cut along the creases.
#[derive(Debug, Clone, PartialEq, Default)]
pub(super) struct Surface {
    /// The footprint's points, then the cut points.
    pub points: Vec<DVec2>,
    /// Counter-clockwise triangles, each inside one roof plane.
    pub triangles: Vec<[u32; 3]>,
    /// The roof plane of each triangle (see [`Heights::plane_at`]).
    pub planes: Vec<usize>,
    /// The point that cuts edge `(low index, high index)` by crease `c`.
    cuts: HashMap<(u32, u32, usize), u32>,
    /// Number of creases.
    creases: usize,
    /// The points on the crease being cut.
    on_line: OnLine,
}

impl Surface {
    /// Cuts `triangles` over `points` along the creases of `heights`.
    pub fn refine(points: &[DVec2], triangles: &[[u32; 3]], heights: &Heights) -> Surface {
        let mut surface = Surface {
            points: points.to_vec(),
            creases: heights.creases.len(),
            ..Default::default()
        };
        if heights.creases.is_empty() {
            surface.triangles = triangles.to_vec();
            surface.planes = vec![0; triangles.len()];
            return surface;
        }
        let mut pieces: Vec<Vec<u32>> = triangles.iter().map(|t| t.to_vec()).collect();
        for c in 0..heights.creases.len() {
            surface.on_line = OnLine::default();
            for v in 0..surface.points.len() as u32 {
                if surface.side(v, c, heights) == 0 {
                    surface.on_line.insert(surface.points[v as usize], v);
                }
            }
            let mut next = Vec::with_capacity(pieces.len() * 2);
            for piece in pieces {
                surface.cut(piece, c, heights, &mut next);
            }
            pieces = next;
        }
        for piece in &pieces {
            surface.fan(piece, heights);
        }
        surface
    }

    /// Which side of crease `c` point `v` lies on: -1, 0 (within the tolerance) or 1.
    fn side(&self, v: u32, c: usize, heights: &Heights) -> i8 {
        let g = heights.crease(c, self.points[v as usize]);
        if g > heights.tolerance {
            1
        } else if g < -heights.tolerance {
            -1
        } else {
            0
        }
    }

    /// Pushes `piece` onto `out`, in two pieces if crease `c` crosses it.
    fn cut(&mut self, piece: Vec<u32>, c: usize, heights: &Heights, out: &mut Vec<Vec<u32>>) {
        let sides: Vec<i8> = piece.iter().map(|&v| self.side(v, c, heights)).collect();
        if !(sides.contains(&1) && sides.contains(&-1)) {
            out.push(piece);
            return;
        }
        let (mut above, mut below) = (Vec::new(), Vec::new());
        for i in 0..piece.len() {
            let j = (i + 1) % piece.len();
            let (a, b) = (piece[i], piece[j]);
            if sides[i] >= 0 {
                above.push(a);
            }
            if sides[i] <= 0 {
                below.push(a);
            }
            if sides[i] * sides[j] < 0 {
                let w = self.cut_point(a, b, c, heights);
                above.push(w);
                below.push(w);
            }
        }
        for mut piece in [above, below] {
            piece.dedup();
            while piece.len() > 1 && piece.first() == piece.last() {
                piece.pop();
            }
            if piece.len() >= 3 {
                out.push(piece);
            }
        }
    }

    /// The point where crease `c` cuts edge `a b`, made once per edge, so both pieces beside
    /// the edge get the very same point; a point already on the crease within [`MERGE`].
    fn cut_point(&mut self, a: u32, b: u32, c: usize, heights: &Heights) -> u32 {
        let key = (a.min(b), a.max(b), c);
        if let Some(&w) = self.cuts.get(&key) {
            return w;
        }
        let (lo, hi) = (self.points[key.0 as usize], self.points[key.1 as usize]);
        let (g_lo, g_hi) = (heights.crease(c, lo), heights.crease(c, hi));
        let point = lo + (hi - lo) * (g_lo / (g_lo - g_hi));
        let w = match self.on_line.near(point, &self.points) {
            Some(w) => w,
            None => {
                let w = self.points.len() as u32;
                self.points.push(point);
                self.on_line.insert(point, w);
                w
            }
        };
        self.cuts.insert(key, w);
        w
    }

    /// Triangulates a convex piece as a fan, all in the roof plane over its middle.
    fn fan(&mut self, piece: &[u32], heights: &Heights) {
        if piece.len() < 3 {
            return;
        }
        let sum: DVec2 = piece.iter().map(|&v| self.points[v as usize]).sum();
        let plane = heights.plane_at(sum / piece.len() as f64);
        for k in 1..piece.len() - 1 {
            self.triangles.push([piece[0], piece[k], piece[k + 1]]);
            self.planes.push(plane);
        }
    }

    /// Pushes the points along the footprint edge `a → b` after cutting onto `out`: the cut
    /// points in order, then `b` (not `a`).
    pub fn edge_points(&self, a: u32, b: u32, out: &mut Vec<u32>) {
        self.walk(a, b, 0, out);
    }

    /// [`Self::edge_points`] for a piece of an edge already cut by the creases before `from`.
    fn walk(&self, a: u32, b: u32, from: usize, out: &mut Vec<u32>) {
        for c in from..self.creases {
            if let Some(&w) = self.cuts.get(&(a.min(b), a.max(b), c)) {
                self.walk(a, w, c + 1, out);
                self.walk(w, b, c + 1, out);
                return;
            }
        }
        out.push(b);
    }
}
