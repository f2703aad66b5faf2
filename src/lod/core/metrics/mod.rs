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
//! 5. **Bound** ([`hausdorff_bound`]): the one-sided Hausdorff distance bounded from both
//!    sides, to a chosen tolerance, by branch and bound over the triangles instead of samples.
//!
//! Every distance is also given relative to the bounding-box diagonal of the reference mesh.

mod border;
mod bound;
mod bvh;
mod closest;
mod reduce;
mod reference;
mod sample;
#[cfg(test)]
mod tests;

use glam::Vec3;

pub use border::{boundary_hausdorff, boundary_segments};
pub use bound::{HausdorffBound, hausdorff_bound};
pub use bvh::Bvh;
pub use closest::{closest_on_triangle, point_triangle_distance2};
pub use reduce::one_sided;
pub use reference::{Comparison, Reference};
pub use sample::{Rng, sample_surface};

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
