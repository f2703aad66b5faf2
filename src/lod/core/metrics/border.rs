//! Stage 4, borders: the border polylines of a mesh, sampled along their length, and the
//! Hausdorff distance between two meshes' borders.

use glam::Vec3;

use super::{Reference, SampleOptions};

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
pub(super) fn sample_segments(segments: &[[Vec3; 2]], step: f32) -> Vec<Vec3> {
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
