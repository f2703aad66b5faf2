//! Stage 2, nearest point: a bounding-volume hierarchy over triangles, searched by branch and
//! bound.

use glam::Vec3;

use super::closest::closest_on_triangle;

/// A triangle soup with a BVH for closest-point queries.
#[derive(Debug, Clone)]
pub struct Bvh {
    nodes: Vec<Node>,
    tris: Vec<[Vec3; 3]>,
}

#[derive(Debug, Clone, Copy)]
struct Node {
    min: Vec3,
    max: Vec3,
    /// Leaf: first triangle. Inner: left child (the right child follows it).
    first: u32,
    /// Triangles in a leaf; 0 for an inner node.
    count: u32,
}

const LEAF_SIZE: usize = 4;

impl Bvh {
    /// Builds the hierarchy over indexed triangles (indices out of range are skipped).
    ///
    /// ```
    /// use bevy_walkthrough::lod::metrics::Bvh;
    /// use glam::Vec3;
    /// let bvh = Bvh::new(&[Vec3::ZERO, Vec3::X, Vec3::Y], &[0, 1, 2]);
    /// let (d2, p) = bvh.nearest(Vec3::new(0.25, 0.25, 2.0)).unwrap();
    /// assert!((d2 - 4.0).abs() < 1e-6 && (p - Vec3::new(0.25, 0.25, 0.0)).length() < 1e-6);
    /// ```
    pub fn new(positions: &[Vec3], indices: &[u32]) -> Self {
        let tris: Vec<[Vec3; 3]> = indices
            .chunks_exact(3)
            .filter(|t| t.iter().all(|&i| (i as usize) < positions.len()))
            .map(|t| [0, 1, 2].map(|c| positions[t[c] as usize]))
            .collect();
        Self::from_triangles(tris)
    }

    /// Builds the hierarchy over triangles given by their corners. A segment can be given as
    /// a triangle with a repeated corner.
    pub fn from_triangles(mut tris: Vec<[Vec3; 3]>) -> Self {
        let mut nodes = Vec::with_capacity(2 * tris.len() / LEAF_SIZE + 1);
        if !tris.is_empty() {
            nodes.push(Node {
                min: Vec3::ZERO,
                max: Vec3::ZERO,
                first: 0,
                count: 0,
            });
            let n = tris.len();
            build(&mut nodes, &mut tris, 0, 0, n);
        }
        Self { nodes, tris }
    }

    /// Whether there are no triangles.
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// Triangle `i` in the hierarchy's own order (the one [`Bvh::nearest_from`] leaves in
    /// its hint).
    pub fn triangle(&self, i: usize) -> Option<&[Vec3; 3]> {
        self.tris.get(i)
    }

    /// Squared distance and closest point on the surface, or `None` for an empty BVH.
    pub fn nearest(&self, p: Vec3) -> Option<(f32, Vec3)> {
        let mut hint = 0;
        self.nearest_from(p, &mut hint)
    }

    /// Like [`Bvh::nearest`], starting the search bound from triangle `*hint` and leaving the
    /// winning triangle there.
    pub fn nearest_from(&self, p: Vec3, hint: &mut usize) -> Option<(f32, Vec3)> {
        let start = self.tris.get(*hint).or(self.tris.first())?;
        let q = closest_on_triangle(p, start);
        let mut best = (p.distance_squared(q), q);
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = self.nodes[stack[top] as usize];
            if box_distance2(p, node.min, node.max) >= best.0 {
                continue;
            }
            if node.count > 0 {
                let first = node.first as usize;
                for (i, t) in self.tris[first..first + node.count as usize]
                    .iter()
                    .enumerate()
                {
                    let q = closest_on_triangle(p, t);
                    let d = p.distance_squared(q);
                    if d < best.0 {
                        best = (d, q);
                        *hint = first + i;
                    }
                }
                continue;
            }
            let (l, r) = (node.first, node.first + 1);
            let dl = self.box_d2(p, l);
            let dr = self.box_d2(p, r);
            let (near, far) = if dl <= dr { (l, r) } else { (r, l) };
            if top + 2 <= stack.len() {
                stack[top] = far;
                stack[top + 1] = near;
                top += 2;
            }
        }
        Some(best)
    }

    fn box_d2(&self, p: Vec3, i: u32) -> f32 {
        let n = &self.nodes[i as usize];
        box_distance2(p, n.min, n.max)
    }
}

/// Recursively builds node `at` over `tris[lo..hi]` (median split on the widest centroid axis).
fn build(nodes: &mut Vec<Node>, tris: &mut [[Vec3; 3]], at: usize, lo: usize, hi: usize) {
    let (mut min, mut max) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    let (mut cmin, mut cmax) = (min, max);
    for t in &tris[lo..hi] {
        for v in t {
            min = min.min(*v);
            max = max.max(*v);
        }
        let c = (t[0] + t[1] + t[2]) / 3.0;
        cmin = cmin.min(c);
        cmax = cmax.max(c);
    }
    nodes[at].min = min;
    nodes[at].max = max;
    let extent = cmax - cmin;
    // Depth stays below the 64-entry query stack: median splits halve the range.
    if hi - lo <= LEAF_SIZE || extent.max_element() <= 0.0 {
        nodes[at].first = lo as u32;
        nodes[at].count = (hi - lo) as u32;
        return;
    }
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = lo + (hi - lo) / 2;
    let key = |t: &[Vec3; 3]| t[0][axis] + t[1][axis] + t[2][axis];
    tris[lo..hi].select_nth_unstable_by(mid - lo, |a, b| key(a).total_cmp(&key(b)));
    let left = nodes.len();
    let blank = Node {
        min: Vec3::ZERO,
        max: Vec3::ZERO,
        first: 0,
        count: 0,
    };
    nodes.push(blank);
    nodes.push(blank);
    nodes[at].first = left as u32;
    nodes[at].count = 0;
    build(nodes, tris, left, lo, mid);
    build(nodes, tris, left + 1, mid, hi);
}

fn box_distance2(p: Vec3, min: Vec3, max: Vec3) -> f32 {
    let d = (min - p).max(p - max).max(Vec3::ZERO);
    d.length_squared()
}
