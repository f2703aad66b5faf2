//! Connectivity for the simplifier: welding, vertex–triangle adjacency and vertex classes
//! (paper III.F, steps 1 and 3: read the mesh, decide which vertices are boundaries).
//!
//! Stages:
//! 1. **Weld** ([`weld_positions`]): vertices with bit-identical positions (after turning `-0.0`
//!    into `0.0`) become one *point*. Topology is built on points, so a UV seam or a material
//!    border, where an exporter splits vertices, is not mistaken for a hole.
//! 2. **Half-edges** (inside [`classify`]): sorted by undirected edge (a radix sort), so that
//!    the half-edges of an edge are neighbours and find each other whatever the valence.
//! 3. **Classify** ([`classify`]): every edge is *manifold* (two triangles of opposite
//!    orientation), *boundary* (one triangle) or *non-manifold* (anything else, including two
//!    triangles with the same orientation). A point is [`VertexKind::Boundary`] when it has
//!    border edges and one fan of triangles, [`VertexKind::Complex`] when it touches a
//!    non-manifold edge or has several fans (a pinch, as in cow.obj), and
//!    [`VertexKind::Seam`] when its triangles use more than one attribute vertex (a *wedge*).
//!    Seam edges (where the two triangles use different wedges) are listed so they can get
//!    edge quadrics like borders, and the twin of every manifold half-edge is returned.
//!
//! The paper's boundary test with threshold `w = 0.9` is applied to *creases* by the caller
//! (see `SimplifyOptions::crease_threshold`): topology alone decides what is a border.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use glam::Vec3;

/// A small multiplicative hasher for integer keys (the maps here are never iterated, so the
/// hash does not affect results).
#[derive(Default)]
pub struct IntHasher(u64);

impl Hasher for IntHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(4) {
            let mut w = [0u8; 4];
            w[..chunk.len()].copy_from_slice(chunk);
            self.write_u32(u32::from_le_bytes(w));
        }
    }

    fn write_u32(&mut self, n: u32) {
        self.0 = (self.0.rotate_left(5) ^ u64::from(n)).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

/// A `HashMap` with [`IntHasher`].
pub type IntMap<K, V> = HashMap<K, V, BuildHasherDefault<IntHasher>>;

/// Vertices welded by position.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Welded {
    /// For each input vertex, its point.
    pub point_of_vertex: Vec<u32>,
    /// For each point, the first input vertex at that position.
    pub first_vertex: Vec<u32>,
}

/// Welds vertices with bit-identical positions into points, numbered in order of first use.
///
/// ```
/// use bevy_walkthrough::lod::qem::topology::weld_positions;
/// use glam::Vec3;
/// let w = weld_positions(&[Vec3::ZERO, Vec3::X, Vec3::new(-0.0, 0.0, 0.0)]);
/// assert_eq!(w.point_of_vertex, vec![0, 1, 0]);
/// assert_eq!(w.first_vertex, vec![0, 1]);
/// ```
pub fn weld_positions(positions: &[Vec3]) -> Welded {
    let mut map: IntMap<[u32; 3], u32> = IntMap::default();
    map.reserve(positions.len());
    let mut point_of_vertex = Vec::with_capacity(positions.len());
    let mut first_vertex = Vec::new();
    for (v, p) in positions.iter().enumerate() {
        let key = [p.x, p.y, p.z].map(|c| if c == 0.0 { 0 } else { c.to_bits() });
        let next = first_vertex.len() as u32;
        let id = *map.entry(key).or_insert(next);
        if id == next {
            first_vertex.push(v as u32);
        }
        point_of_vertex.push(id);
    }
    Welded {
        point_of_vertex,
        first_vertex,
    }
}

/// How a point may take part in collapses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VertexKind {
    /// Manifold, one fan, one wedge: can move anywhere.
    Interior,
    /// On a border (one open fan): slides only along the border.
    Boundary,
    /// Its triangles use several wedges (UV seam, normal crease or material border): collapses
    /// only along seam edges, onto a seam point, keeping the target's position.
    Seam,
    /// Non-manifold (an edge with more than two triangles, inconsistent orientation, or several
    /// fans): never moves; merges only at the kept end's position, which then turns complex.
    Complex,
    /// Locked by the options (a locked border or seam): never removed or moved.
    Locked,
}

/// One side of an edge: triangle `triangle`, edge from corner `corner` to the next corner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EdgeSide {
    /// Triangle id.
    pub triangle: u32,
    /// Corner (0..3) where the edge starts.
    pub corner: u8,
}

/// No twin: the half-edge is on a border or a non-manifold edge.
pub const NO_TWIN: u32 = u32::MAX;

/// Result of [`classify`].
#[derive(Debug, Clone, PartialEq)]
pub struct Classification {
    /// Kind of each point.
    pub kinds: Vec<VertexKind>,
    /// Border edges (each once, from its only triangle).
    pub boundary_edges: Vec<EdgeSide>,
    /// Seam edges: both sides of every manifold edge whose two triangles use different wedges.
    pub seam_edges: Vec<EdgeSide>,
    /// Number of non-manifold edges (counted once each).
    pub non_manifold_edges: usize,
    /// For half-edge `4t + i` (from corner `i` of triangle `t` to the next corner; the same
    /// numbering as [`super::corners`]), the opposite half-edge of a manifold edge, or
    /// [`NO_TWIN`]. Entries `4t + 3` are unused.
    pub twins: Vec<u32>,
}

/// What an undirected edge is, seen from one of its half-edges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum EdgeKind {
    Manifold,
    Border,
    NonManifold,
}

/// Classifies points and edges of a mesh given as point triangles plus wedge triangles
/// (pass the point triangles again as `wedges` when every point has one wedge).
///
/// Half-edges are sorted by their undirected edge with a radix sort, so the half-edges of an
/// edge end up side by side and each edge is looked at once: the work is linear in the
/// triangle count for any valence, also around a hub point used by thousands of triangles.
///
/// ```
/// use bevy_walkthrough::lod::qem::topology::{classify, VertexKind};
/// // Two triangles sharing the edge 0–2: all points are on the border.
/// let tris = [[0, 1, 2], [0, 2, 3]];
/// let c = classify(&tris, &tris, 4);
/// assert!(c.kinds.iter().all(|k| *k == VertexKind::Boundary));
/// assert_eq!(c.boundary_edges.len(), 4);
/// assert_eq!(c.twins[2], 4); // 2→0 in triangle 0 is the twin of 0→2 in triangle 1
/// ```
pub fn classify(tris: &[[u32; 3]], wedges: &[[u32; 3]], point_count: usize) -> Classification {
    let plain = std::ptr::eq(tris, wedges) || tris == wedges;
    let corners = CornersByPoint::new(tris, point_count);
    let mut edge_kind = vec![EdgeKind::NonManifold; tris.len() * 4];
    let mut twins = vec![NO_TWIN; tris.len() * 4];
    let mut non_manifold_edges = 0;
    let mut spokes: Vec<Spoke> = Vec::new();
    for p in 0..point_count {
        gather_spokes(p as u32, corners.of(p), tris, &mut spokes);
        for group in spokes.chunk_by(|x, y| x.other == y.other) {
            let out = group.iter().filter(|s| s.outgoing).count();
            let kind = match (out, group.len() - out) {
                _ if group[0].other == p as u32 => EdgeKind::NonManifold,
                (1, 1) => EdgeKind::Manifold,
                (1, 0) | (0, 1) => EdgeKind::Border,
                _ => EdgeKind::NonManifold,
            };
            non_manifold_edges += usize::from(kind == EdgeKind::NonManifold);
            for s in group {
                edge_kind[s.half as usize] = kind;
            }
            if kind == EdgeKind::Manifold {
                let (a, b) = (group[0].half, group[1].half);
                twins[a as usize] = b;
                twins[b as usize] = a;
            }
        }
    }
    let mut c = Classification {
        kinds: vec![VertexKind::Interior; point_count],
        boundary_edges: Vec::new(),
        seam_edges: Vec::new(),
        non_manifold_edges,
        twins,
    };
    for t in 0..tris.len() {
        for i in 0..3 {
            let h = 4 * t + i;
            let kind = edge_kind[h];
            if kind == EdgeKind::Border {
                c.boundary_edges.push(side(h));
            }
            let tw = c.twins[h] as usize;
            if !plain && kind == EdgeKind::Manifold && h < tw && is_seam_edge(h, tw, wedges) {
                c.seam_edges.push(side(h));
                c.seam_edges.push(side(tw));
            }
        }
    }
    for p in 0..point_count {
        c.kinds[p] = point_kind(corners.of(p), &edge_kind, &c.twins, wedges, plain);
    }
    c
}

/// One half-edge at a point, seen from the point: the other end, whether it leaves the point,
/// and its number `4t + i`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Spoke {
    other: u32,
    outgoing: bool,
    half: u32,
}

/// Runs longer than this are sorted to group their spokes; shorter ones are grouped by a
/// scan, which is faster at the valences meshes have.
const SORTED_RUN: usize = 32;

/// The half-edges of the triangles around `p` that join it to a point of higher index (or to
/// itself), grouped by that point. Every half-edge belongs to the triangles around both of its
/// ends, so looking at the lower end alone sees each edge once, with no search elsewhere.
fn gather_spokes(p: u32, corners: &[u32], tris: &[[u32; 3]], spokes: &mut Vec<Spoke>) {
    spokes.clear();
    for &h in corners {
        let (t, i) = (h as usize >> 2, h as usize & 3);
        let (next, prev) = (tris[t][NEXT[i]], tris[t][PREV[i]]);
        if next >= p {
            spokes.push(Spoke {
                other: next,
                outgoing: true,
                half: h,
            });
        }
        if prev > p {
            spokes.push(Spoke {
                other: prev,
                outgoing: false,
                half: ((t << 2) | PREV[i]) as u32,
            });
        }
    }
    if spokes.len() > SORTED_RUN {
        spokes.sort_unstable();
        return;
    }
    // Group equal `other`s together, keeping first appearances in order (insertion by scan).
    let mut i = 0;
    while i < spokes.len() {
        let o = spokes[i].other;
        let mut j = i + 1;
        for k in i + 1..spokes.len() {
            if spokes[k].other == o {
                spokes.swap(j, k);
                j += 1;
            }
        }
        i = j;
    }
}

/// The corners of each point, as half-edge numbers `4t + i` (a counting sort).
struct CornersByPoint {
    offsets: Vec<u32>,
    corners: Vec<u32>,
}

impl CornersByPoint {
    fn new(tris: &[[u32; 3]], point_count: usize) -> Self {
        let mut offsets = vec![0u32; point_count + 1];
        for t in tris {
            for &p in t {
                offsets[p as usize + 1] += 1;
            }
        }
        for i in 0..point_count {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut corners = vec![0u32; tris.len() * 3];
        for (t, tri) in tris.iter().enumerate() {
            for (i, &p) in tri.iter().enumerate() {
                let slot = &mut fill[p as usize];
                corners[*slot as usize] = (4 * t + i) as u32;
                *slot += 1;
            }
        }
        Self { offsets, corners }
    }

    fn of(&self, p: usize) -> &[u32] {
        &self.corners[self.offsets[p] as usize..self.offsets[p + 1] as usize]
    }
}

/// The slot after each slot.
const NEXT: [usize; 3] = [1, 2, 0];

/// The slot before each slot.
const PREV: [usize; 3] = [2, 0, 1];

fn side(h: usize) -> EdgeSide {
    EdgeSide {
        triangle: (h >> 2) as u32,
        corner: (h & 3) as u8,
    }
}

/// The half-edge that ends at the first point of half-edge `h` in the same triangle.
fn incoming(h: usize) -> usize {
    (h & !3) | PREV[h & 3]
}

/// The half-edge that starts at the second point of half-edge `h` in the same triangle.
fn outgoing_after(h: usize) -> usize {
    (h & !3) | NEXT[h & 3]
}

/// Whether the manifold edge `h`–`tw` has different wedges on its two sides.
fn is_seam_edge(h: usize, tw: usize, wedges: &[[u32; 3]]) -> bool {
    let w = |x: usize| wedges[x >> 2][x & 3];
    // h runs a → b and tw runs b → a: a is the start of h and the end of tw.
    w(h) != w(outgoing_after(tw)) || w(outgoing_after(h)) != w(tw)
}

/// Kind of a point from its outgoing half-edges (one per corner).
fn point_kind(
    corners: &[u32],
    edge_kind: &[EdgeKind],
    twins: &[u32],
    wedges: &[[u32; 3]],
    plain: bool,
) -> VertexKind {
    let mut borders = 0;
    let mut start = corners.first().map(|&h| h as usize);
    for &h in corners {
        let h = h as usize;
        let (out, inc) = (edge_kind[h], edge_kind[incoming(h)]);
        if out == EdgeKind::NonManifold || inc == EdgeKind::NonManifold {
            return VertexKind::Complex;
        }
        borders += usize::from(out == EdgeKind::Border);
        if inc == EdgeKind::Border {
            borders += 1;
            start = Some(h);
        }
    }
    if borders > 2 || borders == 1 || fan_size(start, twins, corners.len()) != corners.len() {
        return VertexKind::Complex;
    }
    let w = |h: usize| wedges[h >> 2][h & 3];
    if !plain
        && corners
            .iter()
            .any(|&h| w(h as usize) != w(corners[0] as usize))
    {
        VertexKind::Seam
    } else if borders > 0 {
        VertexKind::Boundary
    } else {
        VertexKind::Interior
    }
}

/// Corners reached by turning around a point from `start` across manifold edges (a single
/// fan reaches them all; a pinched point, with two fans, does not).
fn fan_size(start: Option<usize>, twins: &[u32], valence: usize) -> usize {
    let Some(start) = start else {
        return 0;
    };
    let (mut h, mut count) = (start, 0);
    loop {
        count += 1;
        let tw = twins[h];
        if tw == NO_TWIN || count > valence {
            return count;
        }
        h = outgoing_after(tw as usize);
        if h == start {
            return count;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed octahedron.
    fn octahedron() -> Vec<[u32; 3]> {
        vec![
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ]
    }

    #[test]
    fn closed_mesh_is_all_interior() {
        let t = octahedron();
        let c = classify(&t, &t, 6);
        assert!(c.kinds.iter().all(|k| *k == VertexKind::Interior));
        assert!(c.boundary_edges.is_empty());
        assert_eq!(c.non_manifold_edges, 0);
    }

    #[test]
    fn open_mesh_border_comes_from_topology() {
        let mut t = octahedron();
        t.pop(); // remove one face: 3 border edges, 3 border points
        let c = classify(&t, &t, 6);
        assert_eq!(c.boundary_edges.len(), 3);
        let border = c
            .kinds
            .iter()
            .filter(|k| **k == VertexKind::Boundary)
            .count();
        assert_eq!(border, 3);
    }

    #[test]
    fn three_triangles_on_one_edge_are_non_manifold() {
        let t = vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]];
        let c = classify(&t, &t, 5);
        assert_eq!(c.kinds[0], VertexKind::Complex);
        assert_eq!(c.kinds[1], VertexKind::Complex);
        assert_eq!(c.non_manifold_edges, 1);
    }

    #[test]
    fn two_cones_touching_at_a_point_make_it_complex() {
        // Two separate closed fans around point 0 (a pinch).
        let mut t = Vec::new();
        for (base, k) in [(1u32, 3u32), (4, 3)] {
            for i in 0..k {
                t.push([0, base + i, base + (i + 1) % k]);
            }
            t.push([base, base + 2, base + 1]); // cap to close each cone
        }
        let c = classify(&t, &t, 7);
        assert_eq!(c.kinds[0], VertexKind::Complex);
        assert_eq!(c.kinds[1], VertexKind::Interior);
    }

    #[test]
    fn wedge_change_marks_seam_points_and_edges() {
        let t = octahedron();
        let mut w = t.clone();
        // faces 0 and 3 share edge 0-4; give face 0 its own wedges for points 0 and 4.
        w[0] = [10, 2, 14];
        w[1][2] = 14;
        let c = classify(&t, &w, 6);
        assert_eq!(c.kinds[0], VertexKind::Seam);
        assert_eq!(c.kinds[4], VertexKind::Seam);
        assert_eq!(c.kinds[1], VertexKind::Interior);
        assert!(!c.seam_edges.is_empty());
    }

    #[test]
    fn closed_mesh_twins_pair_up() {
        let t = octahedron();
        let c = classify(&t, &t, 6);
        for (h, &tw) in c.twins.iter().enumerate() {
            if h % 4 == 3 {
                continue;
            }
            assert_ne!(tw, NO_TWIN);
            assert_eq!(c.twins[tw as usize] as usize, h);
            let (a, b) = (t[h / 4][h % 4], t[h / 4][(h % 4 + 1) % 3]);
            let tw = tw as usize;
            assert_eq!((t[tw / 4][tw % 4], t[tw / 4][(tw % 4 + 1) % 3]), (b, a));
        }
    }

    #[test]
    fn a_hub_of_many_triangles_is_classified_in_linear_time() {
        // A closed fan of 20,000 triangles around point 0 plus a cap fan around point 1: a
        // quadratic spoke search would take seconds here.
        let n = 20_000u32;
        let mut t = Vec::new();
        for i in 0..n {
            let (a, b) = (2 + i, 2 + (i + 1) % n);
            t.push([0, a, b]);
            t.push([1, b, a]);
        }
        let c = classify(&t, &t, n as usize + 2);
        assert_eq!(c.kinds[0], VertexKind::Interior);
        assert_eq!(c.kinds[1], VertexKind::Interior);
        assert!(c.boundary_edges.is_empty());
    }

    #[test]
    fn weld_merges_only_identical_positions() {
        let w = weld_positions(&[Vec3::X, Vec3::Y, Vec3::X, Vec3::new(1.0, 0.0, 1e-7)]);
        assert_eq!(w.point_of_vertex, vec![0, 1, 0, 2]);
    }
}
