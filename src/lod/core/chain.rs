//! LOD chains: a mesh and successively simpler versions of it (paper III.F, applied per level
//! so a scene can switch between them at run time).
//!
//! Stages of [`build_chain`]:
//! 1. **Level 0** is the input itself.
//! 2. **Each next level** is simplified from the previous one (not from the original), to
//!    `original triangles × level_ratioⁱ` — cheaper, and levels nest, as meshoptimizer
//!    recommends for chains. Skinning and other attributes ride along.
//! 3. **Error**: each level's quadric error is added to the previous level's (the triangle
//!    inequality makes the sum an upper bound on the distance to the original). Optionally
//!    each level is also *measured* against the original with [`super::metrics`] (symmetric
//!    Hausdorff by sampling), which is what a renderer should use to pick switch distances.
//! 4. **Stop** when the next level would have too few triangles or simplification no longer
//!    makes progress (a level keeps over 95% of the previous one's triangles).
//!
//! [`LodChain::transition_distances`] turns errors into camera distances: level `i` may show
//! once its error projects to at most `N` pixels.

use std::ops::Range;

use super::metrics::{Comparison, Reference, SampleOptions};
use super::qem::{MeshData, MeshError, SimplifyOptions, StopReason, simplify};

/// Settings of [`build_chain`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainOptions {
    /// Most levels after level 0.
    pub levels: usize,
    /// Triangle count of each level relative to the previous one (0 < ratio < 1).
    pub level_ratio: f32,
    /// No level goes below this many triangles.
    pub min_triangles: usize,
    /// Simplifier settings for every level (their target is replaced per level).
    pub simplify: SimplifyOptions,
    /// Measure every level against the original (costs a sampling pass per level).
    pub measure: Option<SampleOptions>,
}

impl Default for ChainOptions {
    fn default() -> Self {
        Self {
            levels: 4,
            level_ratio: 0.5,
            min_triangles: 64,
            simplify: SimplifyOptions::default(),
            measure: None,
        }
    }
}

/// One level of a chain.
#[derive(Debug, Clone, PartialEq)]
pub struct LodLevel {
    /// The mesh of this level.
    pub mesh: MeshData,
    /// For each vertex of `mesh`, the vertex of the *original* mesh it descends from.
    pub source_vertex: Vec<u32>,
    /// Triangles.
    pub triangles: usize,
    /// Accumulated quadric error bound in model units (0 for level 0).
    pub error: f32,
    /// `error` relative to the original's bounding-box diagonal.
    pub relative_error: f32,
    /// Measured distances to the original, when asked for.
    pub measured: Option<Comparison>,
    /// Why the simplifier stopped on this level (`None` for level 0).
    pub stop: Option<StopReason>,
}

impl LodLevel {
    /// The error to drive switching: the measured symmetric Hausdorff distance if there is
    /// one, else the accumulated bound (model units).
    pub fn switch_error(&self) -> f32 {
        self.measured.map_or(self.error, |m| m.surface.hausdorff)
    }
}

/// A mesh and its simplified levels, finest first.
#[derive(Debug, Clone, PartialEq)]
pub struct LodChain {
    /// Levels, level 0 first.
    pub levels: Vec<LodLevel>,
    /// Bounding-box diagonal of the original.
    pub diagonal: f32,
}

impl LodChain {
    /// For each level, the camera distance beyond which its error covers at most `pixels`
    /// pixels on a viewport `viewport_height` pixels high with vertical field of view `fov_y`
    /// (radians), for a perspective camera: `d = error · height / (2 · pixels · tan(fov/2))`.
    /// Level 0 gets 0. Distances never decrease along the chain.
    ///
    /// ```
    /// use bevy_walkthrough::lod::chain::{build_chain, ChainOptions};
    /// use bevy_walkthrough::lod::qem::MeshData;
    /// use glam::Vec3;
    /// let n = 17u32;
    /// let positions = (0..n * n)
    ///     .map(|i| {
    ///         let (x, y) = ((i % n) as f32, (i / n) as f32);
    ///         Vec3::new(x, y, (x * 0.4).sin() * (y * 0.3).cos())
    ///     })
    ///     .collect();
    /// let mut indices = Vec::new();
    /// for j in 0..n - 1 {
    ///     for i in 0..n - 1 {
    ///         let a = j * n + i;
    ///         indices.extend([a, a + 1, a + n + 1, a, a + n + 1, a + n]);
    ///     }
    /// }
    /// let mesh = MeshData { positions, indices, ..Default::default() };
    /// let chain = build_chain(&mesh, &ChainOptions { min_triangles: 16, ..Default::default() }).unwrap();
    /// assert!(chain.levels.len() >= 3);
    /// let d = chain.transition_distances(2.0, std::f32::consts::FRAC_PI_4, 1080.0);
    /// assert_eq!(d[0], 0.0);
    /// assert!(d.windows(2).all(|w| w[0] <= w[1]));
    /// ```
    pub fn transition_distances(&self, pixels: f32, fov_y: f32, viewport_height: f32) -> Vec<f32> {
        let scale = viewport_height / (2.0 * pixels.max(1e-3) * (fov_y * 0.5).tan().max(1e-6));
        let mut last = 0.0f32;
        self.levels
            .iter()
            .enumerate()
            .map(|(i, l)| {
                let d = if i == 0 {
                    0.0
                } else {
                    l.switch_error() * scale
                };
                last = last.max(d);
                last
            })
            .collect()
    }
}

/// Builds a chain of up to `options.levels` simplified levels after the input.
///
/// ```
/// use bevy_walkthrough::lod::chain::{build_chain, ChainOptions};
/// use bevy_walkthrough::lod::qem::MeshData;
/// use glam::Vec3;
/// // An octahedron subdivided once is too small for levels of 64+ triangles: only level 0.
/// let mesh = MeshData {
///     positions: vec![Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z],
///     indices: vec![0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5],
///     ..Default::default()
/// };
/// let chain = build_chain(&mesh, &ChainOptions::default()).unwrap();
/// assert_eq!(chain.levels.len(), 1);
/// assert_eq!(chain.levels[0].triangles, 8);
/// ```
pub fn build_chain(mesh: &MeshData, options: &ChainOptions) -> Result<LodChain, MeshError> {
    mesh.validate()?;
    let reference = options
        .measure
        .map(|o| Reference::new(&mesh.positions, &mesh.indices, o));
    let diagonal = super::metrics::diagonal(&mesh.positions, &mesh.indices);
    let mut levels = vec![LodLevel {
        mesh: mesh.clone(),
        source_vertex: (0..mesh.positions.len() as u32).collect(),
        triangles: mesh.triangle_count(),
        error: 0.0,
        relative_error: 0.0,
        measured: None,
        stop: None,
    }];
    let ratio = f64::from(options.level_ratio.clamp(0.01, 0.99));
    let original = mesh.triangle_count() as f64;
    for i in 1..=options.levels {
        let target = (original * ratio.powi(i as i32)).round() as usize;
        let prev = &levels[i - 1];
        if target < options.min_triangles.max(1) {
            break;
        }
        let step = simplify(
            &prev.mesh,
            &SimplifyOptions {
                target_triangles: target,
                ..options.simplify
            },
        )?;
        if step.triangles as f64 > 0.95 * prev.triangles as f64 {
            break;
        }
        let error = prev.error + step.error;
        let source_vertex = step
            .source_vertex
            .iter()
            .map(|&v| prev.source_vertex[v as usize])
            .collect();
        let measured = reference
            .as_ref()
            .map(|r| r.compare(&step.mesh.positions, &step.mesh.indices));
        levels.push(LodLevel {
            triangles: step.triangles,
            mesh: step.mesh,
            source_vertex,
            error,
            relative_error: if diagonal > 0.0 {
                error / diagonal
            } else {
                0.0
            },
            measured,
            stop: Some(step.stop),
        });
    }
    Ok(LodChain { levels, diagonal })
}

/// The fade-in and fade-out bands of each level switched at `distances` (camera distances,
/// as [`LodChain::transition_distances`] gives them) with a cross-fade of `fade` × the
/// distance: level `i` fades in over `[dᵢ, dᵢ(1 + fade))` and out where level `i + 1` fades
/// in; the last never fades out (`f32::MAX`). A level whose band would be shorter than its
/// fade is skipped (both bands `0..0`) and the previous level stays until the next one. The
/// LOD adapter turns each pair into a Bevy `VisibilityRange`.
///
/// ```
/// use bevy_walkthrough::lod::chain::fade_bands;
/// let b = fade_bands(&[0.0, 10.0, 10.5, 40.0], 0.1);
/// assert_eq!(b[1], (0.0..0.0, 0.0..0.0), "level 1 would end inside its own fade-in: skipped");
/// assert_eq!(b[0].1.start, 10.5, "level 0 stays until level 2");
/// assert_eq!(b[2].1, b[3].0);
/// assert_eq!(b[3].1.end, f32::MAX);
/// ```
pub fn fade_bands(distances: &[f32], fade: f32) -> Vec<(Range<f32>, Range<f32>)> {
    let fade = fade.max(0.0);
    let margin = |d: f32| -> Range<f32> { d..d * (1.0 + fade) };
    let n = distances.len();
    // Keep a level when the next kept one starts after its own fade-in has finished.
    let mut kept = vec![false; n];
    let mut next_start = f32::MAX;
    for i in (0..n).rev() {
        let start_end = if i == 0 {
            0.0
        } else {
            margin(distances[i]).end
        };
        if start_end <= next_start && (i == 0 || distances[i] < next_start) {
            kept[i] = true;
            next_start = if i == 0 { 0.0 } else { distances[i] };
        }
    }
    let mut ranges = vec![(0.0..0.0, 0.0..0.0); n];
    let mut start = 0.0..0.0;
    for i in 0..n {
        if !kept[i] {
            continue;
        }
        let end = match (i + 1..n).find(|&j| kept[j]) {
            Some(j) => margin(distances[j]),
            None => f32::MAX..f32::MAX,
        };
        ranges[i] = (start.clone(), end.clone());
        start = end;
    }
    ranges
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lod::core::qem::tests::sphere;
    use glam::Vec4;

    #[test]
    fn levels_shrink_and_errors_accumulate() {
        let mesh = sphere(24, 48);
        let options = ChainOptions {
            measure: Some(SampleOptions {
                min_samples: 2000,
                ..SampleOptions::default()
            }),
            ..ChainOptions::default()
        };
        let chain = build_chain(&mesh, &options).unwrap();
        assert!(chain.levels.len() >= 4, "{}", chain.levels.len());
        for w in chain.levels.windows(2) {
            assert!(w[1].triangles < w[0].triangles);
            assert!(w[1].error >= w[0].error);
            assert!(w[1].mesh.validate().is_ok());
        }
        let last = chain.levels.last().unwrap();
        let h = last.measured.unwrap().surface.hausdorff;
        assert!(
            h > 0.0 && h < 0.5,
            "coarsest level still looks like the sphere: {h}"
        );
    }

    #[test]
    fn source_vertices_point_into_the_original_and_skinning_survives() {
        let mut mesh = sphere(12, 24);
        let n = mesh.positions.len();
        mesh.joint_indices = (0..n).map(|i| [(i % 3) as u16, 0, 0, 0]).collect();
        mesh.joint_weights = vec![Vec4::X; n];
        let chain = build_chain(
            &mesh,
            &ChainOptions {
                min_triangles: 32,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(chain.levels.len() >= 2);
        for level in &chain.levels {
            assert_eq!(level.mesh.joint_indices.len(), level.mesh.positions.len());
            for (v, &src) in level.source_vertex.iter().enumerate() {
                assert!((src as usize) < n);
                // Joints come from one endpoint of a collapse, so they are some input
                // vertex's joints.
                assert!(level.mesh.joint_indices[v][0] < 3);
            }
        }
    }

    #[test]
    fn distances_grow_with_error_and_shrink_with_pixels() {
        let chain = build_chain(&sphere(16, 32), &ChainOptions::default()).unwrap();
        let fov = std::f32::consts::FRAC_PI_3;
        let a = chain.transition_distances(1.0, fov, 1000.0);
        let b = chain.transition_distances(4.0, fov, 1000.0);
        for (x, y) in a.iter().zip(&b).skip(1) {
            assert!(x > y, "allowing more pixels switches sooner: {x} vs {y}");
        }
    }
}
