//! A reference mesh prepared once (samples, BVH, border) and compared with many meshes.

use glam::Vec3;

use super::border::sample_segments;
use super::{
    Bvh, SampleOptions, SurfaceDistance, boundary_segments, combine, diagonal, one_sided, relative,
    sample_surface,
};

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
