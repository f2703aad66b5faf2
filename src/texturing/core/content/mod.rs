//! Procedural scene pieces for the walkthrough (paper IV, Fig. 5): trees, flowers, vases,
//! pillars and grass as plain mesh data, and [`meadow`], the whole scene laid out.
//!
//! Trunks, crowns, stems, petals, flower centres, vases and pillars are
//! [`lathe`](super::lathe) surfaces of B-spline contours
//! ([`BSpline::interpolate`](super::bspline::BSpline::interpolate)), so each piece is a handful
//! of contour points. Stages: the builders ([`tree`], [`flower`], [`vase`], [`pillar`],
//! [`grass_tuft`]) return [`MeshData`](crate::mesh::MeshData); [`meadow`] takes the terrain and
//! pond of [`super::terrain`] and scatters trees, flower beds, grass tufts and stone pieces over
//! it by dart throwing from a seed, returning mesh variants plus placements. Textures for them
//! come from [`super::textures`]. All output depends only on the arguments.
//!
//! Units are metres; y is up. Pure: std, glam, thiserror.

mod flowers;
mod grass;
mod meadow;
mod revolve;
mod stones;
#[cfg(test)]
mod tests;
mod trees;

use thiserror::Error;

use super::bspline::BSplineError;
use super::lathe::LatheError;

pub use flowers::{FlowerParams, flower};
pub use grass::{GRASS_PATCH, GrassPatch, SWAY_TARGETS, grass_sway, grass_tuft};
pub use meadow::{BACKDROP_REACH, BACKDROP_RISE, Meadow, Placement, meadow};
pub(super) use revolve::{contour, positive};
pub use stones::{pillar, vase};
pub use trees::{Tree, TreeKind, TreeParams, tree};

/// Why a scene piece could not be built.
/// ```
/// use bevy_walkthrough::texturing::content::{vase, ContentError};
/// assert!(matches!(vase(-1.0), Err(ContentError::Setting(_))));
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ContentError {
    /// A contour was rejected.
    #[error(transparent)]
    Spline(#[from] BSplineError),
    /// A lathe was rejected.
    #[error(transparent)]
    Lathe(#[from] LatheError),
    /// A parameter is out of range.
    #[error("invalid content parameter: {0}")]
    Setting(&'static str),
}

/// SplitMix64: a small seeded generator for layouts.
#[derive(Debug, Clone)]
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * ((self.next_u64() >> 40) as f32 / (1u64 << 24) as f32)
    }
}
