//! Geometric error between two meshes, measured the way Metro does it (paper III.F's "overall
//! similarity between the simplified mesh and the model", made a number).
//!
//! Stages:
//! 1. **Sample** ([`sample_surface`]): points spread over a mesh in proportion to area
//!    (systematic sampling over the triangles in order, random barycentric position inside
//!    each, fixed seed), plus every vertex.
//! 2. **Nearest point** ([`Bvh`]): a bounding-volume hierarchy over the other mesh's triangles
//!    answers "closest point on the surface" by branch and bound, starting from the previous
//!    answer because consecutive samples are neighbours.
//! 3. **Reduce** ([`surface_distance`]): one-sided maximum (Hausdorff), mean and RMS distance,
//!    in both directions; the symmetric Hausdorff is the larger maximum. Work is split into
//!    fixed chunks (so results do not depend on the thread count) and run on scoped threads.
//! 4. **Borders** ([`boundary_hausdorff`]): the same, between the border polylines (edges used
//!    by one triangle after welding by position), sampled along their length.
//!
//! Every distance is also given relative to the bounding-box diagonal of the reference mesh.

use glam::Vec3;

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

/// Closest point to `p` on the triangle `t` (Ericson, Real-Time Collision Detection 5.1.5);
/// degenerate triangles fall back to their edges. The one point-to-triangle routine of the
/// crate: the simplifier's footprint searches use it too ([`point_triangle_distance2`]).
///
/// ```
/// use bevy_walkthrough::lod::metrics::closest_on_triangle;
/// use glam::Vec3;
/// let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
/// assert_eq!(closest_on_triangle(Vec3::new(2.0, -1.0, 0.0), &t), Vec3::X);
/// // A segment given as a triangle with a repeated corner:
/// let s = [Vec3::ZERO, Vec3::X, Vec3::X];
/// assert_eq!(closest_on_triangle(Vec3::new(0.5, 1.0, 0.0), &s), Vec3::new(0.5, 0.0, 0.0));
/// ```
#[inline]
pub fn closest_on_triangle(p: Vec3, t: &[Vec3; 3]) -> Vec3 {
    let [a, b, c] = *t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    // The sum is |ab × ac|²: a (nearly) degenerate triangle has no inside to project onto.
    let sum = va + vb + vc;
    if sum <= 1e-12 * (ab.length_squared() * ac.length_squared()).max(f32::MIN_POSITIVE) {
        return [(a, b), (b, c), (c, a)]
            .into_iter()
            .map(|(s, e)| closest_on_segment(p, s, e))
            .min_by(|x, y| p.distance_squared(*x).total_cmp(&p.distance_squared(*y)))
            .unwrap_or(a);
    }
    a + ab * (vb / sum) + ac * (vc / sum)
}

/// Squared distance from `p` to the triangle `t` (see [`closest_on_triangle`]).
///
/// ```
/// use bevy_walkthrough::lod::metrics::point_triangle_distance2;
/// use glam::Vec3;
/// let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
/// assert!((point_triangle_distance2(Vec3::new(0.2, 0.2, 3.0), &t) - 9.0).abs() < 1e-5);
/// assert!((point_triangle_distance2(Vec3::new(-1.0, -1.0, 0.0), &t) - 2.0).abs() < 1e-6);
/// ```
#[inline]
pub fn point_triangle_distance2(p: Vec3, t: &[Vec3; 3]) -> f32 {
    p.distance_squared(closest_on_triangle(p, t))
}

fn closest_on_segment(p: Vec3, a: Vec3, b: Vec3) -> Vec3 {
    let d = b - a;
    let l2 = d.length_squared();
    if l2 <= 0.0 {
        return a;
    }
    a + d * ((p - a).dot(d) / l2).clamp(0.0, 1.0)
}

/// A small deterministic generator (SplitMix64).
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next value in `[0, 1)`.
    pub fn next_f32(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// How densely to sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleOptions {
    /// Samples per triangle of the sampled mesh (Metro uses 10).
    pub per_triangle: f32,
    /// At least this many area samples per direction.
    pub min_samples: usize,
    /// At most this many area samples per direction.
    pub max_samples: usize,
    /// Seed of the sampler.
    pub seed: u64,
    /// Worker threads (0: as many as the machine has, at most 8).
    pub threads: usize,
}

impl Default for SampleOptions {
    fn default() -> Self {
        Self {
            per_triangle: 10.0,
            min_samples: 20_000,
            max_samples: 1_000_000,
            seed: 0x5eed_1234,
            threads: 0,
        }
    }
}

/// `count` area-weighted points on the mesh, then every referenced vertex.
///
/// ```
/// use bevy_walkthrough::lod::metrics::sample_surface;
/// use glam::Vec3;
/// let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(10.0, 0.0, 0.0)];
/// let s = sample_surface(&p, &[0, 1, 2], 100, 7);
/// assert_eq!(s.len(), 103);
/// assert!(s.iter().all(|q| q.x >= 0.0 && q.y >= 0.0 && q.x + q.y <= 1.0 + 1e-6));
/// ```
pub fn sample_surface(positions: &[Vec3], indices: &[u32], count: usize, seed: u64) -> Vec<Vec3> {
    let tris: Vec<[Vec3; 3]> = indices
        .chunks_exact(3)
        .filter(|t| t.iter().all(|&i| (i as usize) < positions.len()))
        .map(|t| [0, 1, 2].map(|c| positions[t[c] as usize]))
        .collect();
    let area = |t: &[Vec3; 3]| f64::from((t[1] - t[0]).cross(t[2] - t[0]).length());
    let total: f64 = tris.iter().map(area).sum();
    let mut rng = Rng::new(seed);
    let mut out = Vec::with_capacity(count + positions.len());
    if total > 0.0 && count > 0 {
        let step = total / count as f64;
        let mut next = f64::from(rng.next_f32()) * step;
        let mut acc = 0.0;
        for t in &tris {
            acc += area(t);
            while next < acc && out.len() < count {
                out.push(random_point(t, &mut rng));
                next += step;
            }
        }
    }
    let mut used = vec![false; positions.len()];
    for &i in indices {
        if let Some(u) = used.get_mut(i as usize) {
            *u = true;
        }
    }
    out.extend(
        positions
            .iter()
            .zip(&used)
            .filter(|(_, u)| **u)
            .map(|(p, _)| *p),
    );
    out
}

fn random_point(t: &[Vec3; 3], rng: &mut Rng) -> Vec3 {
    let (r1, r2) = (rng.next_f32().sqrt(), rng.next_f32());
    t[0] * (1.0 - r1) + t[1] * (r1 * (1.0 - r2)) + t[2] * (r1 * r2)
}

/// Distances from the samples of one mesh to the other surface.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OneSided {
    /// Largest distance (one-sided Hausdorff).
    pub max: f32,
    /// Mean distance.
    pub mean: f32,
    /// Root mean squared distance.
    pub rms: f32,
    /// Number of samples.
    pub samples: usize,
}

/// Symmetric distances between a reference mesh `a` and a mesh `b`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SurfaceDistance {
    /// From samples of `a` to `b`.
    pub a_to_b: OneSided,
    /// From samples of `b` to `a`.
    pub b_to_a: OneSided,
    /// Symmetric Hausdorff distance (the larger maximum).
    pub hausdorff: f32,
    /// Mean of the two directions' means.
    pub mean: f32,
    /// RMS over the samples of both directions.
    pub rms: f32,
    /// Bounding-box diagonal of `a`, the normaliser.
    pub diagonal: f32,
}

impl SurfaceDistance {
    /// Hausdorff distance divided by the diagonal.
    pub fn relative_hausdorff(&self) -> f32 {
        relative(self.hausdorff, self.diagonal)
    }

    /// RMS distance divided by the diagonal.
    pub fn relative_rms(&self) -> f32 {
        relative(self.rms, self.diagonal)
    }

    /// Mean distance divided by the diagonal.
    pub fn relative_mean(&self) -> f32 {
        relative(self.mean, self.diagonal)
    }
}

fn relative(d: f32, diagonal: f32) -> f32 {
    if diagonal > 0.0 { d / diagonal } else { d }
}

/// Bounding-box diagonal of the referenced vertices.
pub fn diagonal(positions: &[Vec3], indices: &[u32]) -> f32 {
    let (lo, hi) = indices
        .iter()
        .filter_map(|&i| positions.get(i as usize))
        .fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(l, h), p| (l.min(*p), h.max(*p)),
        );
    if lo.x <= hi.x {
        (hi - lo).length()
    } else {
        0.0
    }
}

/// Metro-style symmetric distance between meshes `a` (reference) and `b`.
///
/// An empty mesh is infinitely far from a non-empty one.
///
/// ```
/// use bevy_walkthrough::lod::metrics::{surface_distance, SampleOptions};
/// use glam::Vec3;
/// let square = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
/// let lifted: Vec<Vec3> = square.iter().map(|p| *p + Vec3::Z * 0.1).collect();
/// let idx = [0, 1, 2, 0, 2, 3];
/// let d = surface_distance((&square, &idx), (&lifted, &idx), &SampleOptions::default());
/// assert!((d.hausdorff - 0.1).abs() < 1e-5 && (d.rms - 0.1).abs() < 1e-5);
/// ```
pub fn surface_distance(
    a: (&[Vec3], &[u32]),
    b: (&[Vec3], &[u32]),
    options: &SampleOptions,
) -> SurfaceDistance {
    Reference::new(a.0, a.1, *options).compare(b.0, b.1).surface
}

fn combine(a_to_b: OneSided, b_to_a: OneSided, diagonal: f32) -> SurfaceDistance {
    let n = (a_to_b.samples + b_to_a.samples).max(1) as f64;
    let sq = |s: &OneSided| f64::from(s.rms).powi(2) * s.samples as f64;
    SurfaceDistance {
        a_to_b,
        b_to_a,
        hausdorff: a_to_b.max.max(b_to_a.max),
        mean: 0.5 * (a_to_b.mean + b_to_a.mean),
        rms: ((sq(&a_to_b) + sq(&b_to_a)) / n).sqrt() as f32,
        diagonal,
    }
}

/// Distances from `samples` to the surface in `bvh`, in fixed chunks over scoped threads.
pub fn one_sided(samples: &[Vec3], bvh: &Bvh, threads: usize) -> OneSided {
    if samples.is_empty() {
        return OneSided::default();
    }
    if bvh.is_empty() {
        return OneSided {
            max: f32::INFINITY,
            mean: f32::INFINITY,
            rms: f32::INFINITY,
            samples: samples.len(),
        };
    }
    const CHUNK: usize = 4096;
    let chunks: Vec<&[Vec3]> = samples.chunks(CHUNK).collect();
    let workers = match threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get().min(8)),
        n => n,
    }
    .min(chunks.len());
    let mut partial = vec![(0.0f32, 0.0f64, 0.0f64); chunks.len()];
    let per = chunks.len().div_ceil(workers);
    std::thread::scope(|s| {
        for (slots, work) in partial.chunks_mut(per).zip(chunks.chunks(per)) {
            s.spawn(move || {
                for (slot, chunk) in slots.iter_mut().zip(work) {
                    *slot = chunk_distances(chunk, bvh);
                }
            });
        }
    });
    let (max, sum, sum2) = partial
        .iter()
        .fold((0.0f32, 0.0f64, 0.0f64), |(m, s, q), p| {
            (m.max(p.0), s + p.1, q + p.2)
        });
    let n = samples.len() as f64;
    OneSided {
        max,
        mean: (sum / n) as f32,
        rms: (sum2 / n).sqrt() as f32,
        samples: samples.len(),
    }
}

fn chunk_distances(chunk: &[Vec3], bvh: &Bvh) -> (f32, f64, f64) {
    let mut hint = 0;
    let mut out = (0.0f32, 0.0f64, 0.0f64);
    for p in chunk {
        let d2 = bvh
            .nearest_from(*p, &mut hint)
            .map_or(f32::INFINITY, |(d, _)| d);
        let d = d2.sqrt();
        out.0 = out.0.max(d);
        out.1 += f64::from(d);
        out.2 += f64::from(d2);
    }
    out
}

/// A reference mesh prepared once (samples, BVH, border) to compare many meshes against, as
/// a benchmark or a LOD chain does.
#[derive(Debug, Clone)]
pub struct Reference {
    bvh: Bvh,
    samples: Vec<Vec3>,
    border: Vec<[Vec3; 2]>,
    border_bvh: Bvh,
    border_samples: Vec<Vec3>,
    diagonal: f32,
    options: SampleOptions,
}

/// Distances of one mesh from a [`Reference`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Comparison {
    /// Surface distances (symmetric).
    pub surface: SurfaceDistance,
    /// Symmetric Hausdorff distance between the border polylines (0 when neither has a
    /// border, infinite when only one has).
    pub boundary_hausdorff: f32,
}

impl Comparison {
    /// Border Hausdorff distance divided by the reference's diagonal.
    pub fn relative_boundary_hausdorff(&self) -> f32 {
        relative(self.boundary_hausdorff, self.surface.diagonal)
    }
}

impl Reference {
    /// Samples and indexes the reference mesh.
    ///
    /// ```
    /// use bevy_walkthrough::lod::metrics::{Reference, SampleOptions};
    /// use glam::Vec3;
    /// let p = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
    /// let r = Reference::new(&p, &[0, 1, 2, 0, 2, 3], SampleOptions::default());
    /// let c = r.compare(&p, &[0, 1, 3, 1, 2, 3]);
    /// assert!(c.surface.hausdorff < 1e-6 && c.boundary_hausdorff < 1e-6);
    /// ```
    pub fn new(positions: &[Vec3], indices: &[u32], options: SampleOptions) -> Self {
        let n = sample_count(indices, &options);
        let border = boundary_segments(positions, indices);
        let step = border_step(&border, &options);
        Self {
            bvh: Bvh::new(positions, indices),
            samples: sample_surface(positions, indices, n, options.seed),
            border_bvh: Bvh::from_triangles(segment_triangles(&border)),
            border_samples: sample_segments(&border, step),
            border,
            diagonal: diagonal(positions, indices),
            options,
        }
    }

    /// The reference's bounding-box diagonal.
    pub fn diagonal(&self) -> f32 {
        self.diagonal
    }

    /// Surface and border distances of `positions`/`indices` from the reference.
    pub fn compare(&self, positions: &[Vec3], indices: &[u32]) -> Comparison {
        let o = &self.options;
        let bvh = Bvh::new(positions, indices);
        let samples = sample_surface(
            positions,
            indices,
            sample_count(indices, o),
            o.seed ^ 0x9e37,
        );
        let surface = combine(
            one_sided(&self.samples, &bvh, o.threads),
            one_sided(&samples, &self.bvh, o.threads),
            self.diagonal,
        );
        let border = boundary_segments(positions, indices);
        let boundary_hausdorff = match (self.border.is_empty(), border.is_empty()) {
            (true, true) => 0.0,
            (true, false) | (false, true) => f32::INFINITY,
            (false, false) => {
                let bvh = Bvh::from_triangles(segment_triangles(&border));
                let mine = sample_segments(&border, border_step(&self.border, o));
                let ab = one_sided(&self.border_samples, &bvh, o.threads);
                let ba = one_sided(&mine, &self.border_bvh, o.threads);
                ab.max.max(ba.max)
            }
        };
        Comparison {
            surface,
            boundary_hausdorff,
        }
    }
}

fn sample_count(indices: &[u32], o: &SampleOptions) -> usize {
    (((indices.len() / 3) as f32 * o.per_triangle) as usize)
        .clamp(o.min_samples, o.max_samples.max(o.min_samples).max(1))
}

fn border_step(border: &[[Vec3; 2]], o: &SampleOptions) -> f32 {
    let total: f32 = border.iter().map(|[p, q]| p.distance(*q)).sum();
    total / o.min_samples.max(1) as f32
}

fn segment_triangles(s: &[[Vec3; 2]]) -> Vec<[Vec3; 3]> {
    s.iter().map(|[p, q]| [*p, *q, *q]).collect()
}

/// Border edges (used by exactly one triangle, after welding by position) as segments.
///
/// ```
/// use bevy_walkthrough::lod::metrics::boundary_segments;
/// use glam::Vec3;
/// let p = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
/// assert_eq!(boundary_segments(&p, &[0, 1, 2, 0, 2, 3]).len(), 4);
/// ```
pub fn boundary_segments(positions: &[Vec3], indices: &[u32]) -> Vec<[Vec3; 2]> {
    let key = |p: Vec3| p.to_array().map(|c| if c == 0.0 { 0 } else { c.to_bits() });
    let mut edges: Vec<([u32; 3], [u32; 3], usize)> = Vec::new();
    for t in indices.chunks_exact(3) {
        if t.iter().any(|&i| i as usize >= positions.len()) {
            continue;
        }
        for c in 0..3 {
            let (a, b) = (positions[t[c] as usize], positions[t[(c + 1) % 3] as usize]);
            let (ka, kb) = (key(a), key(b));
            if ka != kb {
                edges.push((ka.min(kb), ka.max(kb), edges.len()));
            }
        }
    }
    edges.sort_unstable();
    let mut out = Vec::new();
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j].0 == edges[i].0 && edges[j].1 == edges[i].1 {
            j += 1;
        }
        if j - i == 1 {
            let f = |k: [u32; 3]| Vec3::from_array(k.map(f32::from_bits));
            out.push([f(edges[i].0), f(edges[i].1)]);
        }
        i = j;
    }
    out
}

/// Points every `step` along the segments, plus their endpoints.
fn sample_segments(segments: &[[Vec3; 2]], step: f32) -> Vec<Vec3> {
    let mut out = Vec::new();
    for [a, b] in segments {
        out.push(*a);
        let n = if step > 0.0 {
            ((a.distance(*b) / step) as usize).min(10_000)
        } else {
            0
        };
        for i in 1..=n {
            out.push(a.lerp(*b, i as f32 / (n + 1) as f32));
        }
        out.push(*b);
    }
    out
}

/// Symmetric Hausdorff distance between the border polylines of `a` (reference) and `b`:
/// 0 when neither has a border, infinite when only one has. Returns (distance, relative to
/// `a`'s diagonal).
///
/// ```
/// use bevy_walkthrough::lod::metrics::{boundary_hausdorff, SampleOptions};
/// use glam::Vec3;
/// let p = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
/// let (d, _) = boundary_hausdorff((&p, &[0, 1, 2, 0, 2, 3]), (&p, &[0, 1, 3, 1, 2, 3]), &SampleOptions::default());
/// assert!(d < 1e-6, "same square, other diagonal: same border");
/// ```
pub fn boundary_hausdorff(
    a: (&[Vec3], &[u32]),
    b: (&[Vec3], &[u32]),
    options: &SampleOptions,
) -> (f32, f32) {
    let options = SampleOptions {
        per_triangle: 0.0,
        min_samples: options.min_samples.max(1),
        max_samples: 1,
        ..*options
    };
    let c = Reference::new(a.0, a.1, options).compare(b.0, b.1);
    (c.boundary_hausdorff, c.relative_boundary_hausdorff())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute_nearest(p: Vec3, tris: &[[Vec3; 3]]) -> f32 {
        tris.iter()
            .map(|t| point_triangle_distance2(p, t))
            .fold(f32::INFINITY, f32::min)
    }

    #[test]
    fn bvh_agrees_with_brute_force() {
        let mut rng = Rng::new(3);
        let mut r = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 10.0;
        let tris: Vec<[Vec3; 3]> = (0..300).map(|_| [r(), r(), r()]).collect();
        let bvh = Bvh::from_triangles(tris.clone());
        for _ in 0..200 {
            let p = r() * 1.5 - Vec3::splat(2.0);
            let (d, q) = bvh.nearest(p).unwrap();
            let want = brute_nearest(p, &tris);
            assert!((d - want).abs() <= 1e-4 * want.max(1.0), "{d} vs {want}");
            assert!((p.distance_squared(q) - d).abs() < 1e-3);
        }
    }

    #[test]
    fn closest_point_regions() {
        let t = [
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
        ];
        assert_eq!(
            closest_on_triangle(Vec3::new(-1.0, -1.0, 3.0), &t),
            Vec3::ZERO
        );
        assert_eq!(closest_on_triangle(Vec3::new(1.0, -3.0, 0.0), &t), Vec3::X);
        let q = closest_on_triangle(Vec3::new(2.0, 2.0, 0.0), &t);
        assert!((q - Vec3::new(1.0, 1.0, 0.0)).length() < 1e-6, "{q}");
        let q = closest_on_triangle(Vec3::new(0.5, 0.5, -4.0), &t);
        assert!((q - Vec3::new(0.5, 0.5, 0.0)).length() < 1e-6);
        // Degenerate triangles: three points on a line, and one point three times.
        let line = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
        let q = closest_on_triangle(Vec3::new(1.5, 1.0, 0.0), &line);
        assert!((q - Vec3::new(1.5, 0.0, 0.0)).length() < 1e-6, "{q}");
        let dot = [Vec3::ONE; 3];
        assert_eq!(
            point_triangle_distance2(Vec3::new(1.0, 1.0, 3.0), &dot),
            4.0
        );
    }

    #[test]
    fn identical_meshes_have_zero_distance_and_sampling_is_deterministic() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
        let idx = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
        let o = SampleOptions::default();
        let d = surface_distance((&p, &idx), (&p, &idx), &o);
        assert!(d.hausdorff < 1e-6, "{d:?}");
        assert_eq!(
            sample_surface(&p, &idx, 500, 1),
            sample_surface(&p, &idx, 500, 1)
        );
        let one = SampleOptions { threads: 1, ..o };
        let shifted: Vec<Vec3> = p.iter().map(|v| *v * 1.1).collect();
        let d1 = surface_distance((&p, &idx), (&shifted, &idx), &one);
        let d2 = surface_distance(
            (&p, &idx),
            (&shifted, &idx),
            &SampleOptions { threads: 3, ..o },
        );
        assert_eq!(d1, d2, "thread count must not change the result");
    }

    #[test]
    fn sampling_is_area_weighted() {
        // A big and a small triangle: samples land in proportion to area.
        let p = [
            Vec3::ZERO,
            Vec3::new(10.0, 0.0, 0.0),
            Vec3::new(0.0, 10.0, 0.0),
            Vec3::new(20.0, 0.0, 0.0),
            Vec3::new(21.0, 0.0, 0.0),
            Vec3::new(20.0, 1.0, 0.0),
        ];
        let s = sample_surface(&p, &[0, 1, 2, 3, 4, 5], 10_100, 9);
        let small = s[..10_100].iter().filter(|q| q.x >= 20.0).count();
        assert!((90..=110).contains(&small), "{small}");
    }

    #[test]
    fn missing_border_is_infinitely_far() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
        let closed = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
        let open = [0, 2, 1];
        let o = SampleOptions::default();
        assert_eq!(boundary_hausdorff((&p, &closed), (&p, &closed), &o).0, 0.0);
        assert!(
            boundary_hausdorff((&p, &open), (&p, &closed), &o)
                .0
                .is_infinite()
        );
    }
}
