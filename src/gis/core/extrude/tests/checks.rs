//! Checks the tests share: closedness, orientation, volume, areas and texture frames, all
//! computed here from the mesh and the polygon, not taken from the code under test.

use std::collections::HashMap;

use glam::{DVec2, DVec3, Vec3};

use crate::gis::core::Polygon;
use crate::mesh::core::MeshData;

/// Net area of `polygon` by the shoelace formula: outer minus holes, whatever the winding
/// (relative to the first point, so projected coordinates keep their digits).
pub fn shoelace(polygon: &Polygon) -> f64 {
    let o = polygon.outer[0];
    let ring = |r: &[DVec2]| {
        let n = r.len();
        let cross = |i: usize| (r[i] - o).perp_dot(r[(i + 1) % n] - o);
        ((0..n).map(cross).sum::<f64>() / 2.0).abs()
    };
    ring(&polygon.outer) - polygon.holes.iter().map(|h| ring(h)).sum::<f64>()
}

/// The length of every ring of `polygon`.
pub fn perimeters(polygon: &Polygon) -> Vec<f64> {
    let ring = |r: &[DVec2]| {
        (0..r.len())
            .map(|i| (r[(i + 1) % r.len()] - r[i]).length())
            .sum()
    };
    std::iter::once(&polygon.outer)
        .chain(&polygon.holes)
        .map(|r| ring(r))
        .collect()
}

fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// The corners of triangle `t` in `f64`.
pub fn corners(mesh: &MeshData, t: usize) -> [DVec3; 3] {
    [0, 1, 2].map(|k| d(mesh.positions[mesh.indices[3 * t + k] as usize]))
}

/// Signed volume of the mesh by the divergence theorem, in `f64` from its `f32` positions.
pub fn signed_volume(mesh: &MeshData) -> f64 {
    (0..mesh.triangle_count())
        .map(|t| {
            let [a, b, c] = corners(mesh, t);
            a.dot(b.cross(c))
        })
        .sum::<f64>()
        / 6.0
}

/// Every undirected edge, after welding equal positions, lies in exactly two triangles, once
/// each way round (a closed, consistently oriented 2-manifold).
pub fn assert_closed_manifold(mesh: &MeshData) {
    let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
    let mut at: Vec<Vec3> = Vec::new();
    let welded: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            let next = ids.len() as u32;
            if !ids.contains_key(&p.to_array().map(f32::to_bits)) {
                at.push(*p);
            }
            *ids.entry(p.to_array().map(f32::to_bits)).or_insert(next)
        })
        .collect();
    let mut edges: HashMap<(u32, u32), usize> = HashMap::new();
    for t in mesh.indices.chunks_exact(3) {
        let w = [0, 1, 2].map(|k| welded[t[k] as usize]);
        assert!(
            w[0] != w[1] && w[1] != w[2] && w[0] != w[2],
            "a triangle collapses when welded: {t:?}"
        );
        for k in 0..3 {
            *edges.entry((w[k], w[(k + 1) % 3])).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &edges {
        assert_eq!(n, 1, "directed edge {a}→{b} is in {n} triangles");
        assert_eq!(
            edges.get(&(b, a)),
            Some(&1),
            "edge {}–{} has no opposite triangle",
            at[a as usize],
            at[b as usize]
        );
    }
}

/// Whether a triangle is a sliver (its smallest angle under about 0.001°), whose geometric
/// normal says nothing.
pub fn is_sliver([a, b, c]: [DVec3; 3]) -> bool {
    let longest = [b - a, c - b, a - c]
        .map(DVec3::length_squared)
        .into_iter()
        .fold(0.0, f64::max);
    (b - a).cross(c - a).length() < 2e-5 * longest
}

/// Every triangle but slivers faces the way its vertex normals say, and the mesh encloses a
/// positive volume (so the faces point out).
pub fn assert_faces_outward(mesh: &MeshData) {
    assert!(signed_volume(mesh) > 0.0, "the faces point inward");
    for t in 0..mesh.triangle_count() {
        let [a, b, c] = corners(mesh, t);
        let face = (b - a).cross(c - a);
        if is_sliver([a, b, c]) {
            continue;
        }
        for k in 0..3 {
            let n = d(mesh.normals[mesh.indices[3 * t + k] as usize]);
            let agree = face.normalize().dot(n);
            assert!(
                agree > 0.9999,
                "triangle {t} faces {face} but its normal is {n}"
            );
        }
    }
}

/// Unit normals, unit tangents normal to them along `dP/du`, and the crate's handedness:
/// `w · (N × T)` points to decreasing `v` (as `texturing::core::lathe` checks it).
pub fn assert_frames(mesh: &MeshData) {
    assert!(
        mesh.is_surface(),
        "normals, UVs and tangents for every vertex"
    );
    for t in 0..mesh.triangle_count() {
        let idx = [0, 1, 2].map(|k| mesh.indices[3 * t + k] as usize);
        let [a, b, c] = corners(mesh, t);
        let (e1, e2) = (b - a, c - a);
        let uv = idx.map(|i| mesh.uvs[i].as_dvec2());
        let (d1, d2) = (uv[1] - uv[0], uv[2] - uv[0]);
        let det = d1.perp_dot(d2);
        if det.abs() < 1e-9 || is_sliver([a, b, c]) {
            continue;
        }
        let dp_du = (e1 * d2.y - e2 * d1.y) / det;
        let dp_dv = (e2 * d1.x - e1 * d2.x) / det;
        for i in idx {
            let (n, tan) = (d(mesh.normals[i]), mesh.tangents[i].as_dvec4());
            let t3 = tan.truncate();
            assert!((n.length() - 1.0).abs() < 1e-5 && (t3.length() - 1.0).abs() < 1e-5);
            assert!(
                n.dot(t3).abs() < 1e-5,
                "tangent not normal to the normal at {i}"
            );
            assert!(
                t3.dot(dp_du.normalize()) > 0.999,
                "tangent off dP/du at {i}"
            );
            let bitangent = n.cross(t3) * tan.w;
            assert!(bitangent.dot(-dp_dv) > 0.0, "handedness at {i}");
        }
    }
}

/// All of the checks a closed building passes.
pub fn assert_closed_building(mesh: &MeshData) {
    assert_eq!(mesh.validate(), Ok(()));
    assert_closed_manifold(mesh);
    assert_faces_outward(mesh);
    assert_frames(mesh);
}

/// Whether `a` and `b` agree within `rel` of `b`.
pub fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}
