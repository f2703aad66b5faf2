//! Stone pieces: a vase and a pillar, lathes of their contours.

use core::f32::consts::TAU;

use glam::Vec2;

use super::ContentError;
use super::revolve::{evenly_spaced, positive, revolve};
use crate::mesh::core::MeshData;

/// An amphora-like vase of the given height, base at the origin (a lathe; stone texture).
/// ```
/// let v = bevy_walkthrough::texturing::content::vase(0.6).unwrap();
/// assert!(v.is_surface() && v.triangle_count() > 100);
/// ```
pub fn vase(height: f32) -> Result<MeshData, ContentError> {
    let h = positive(height, "vase height must be positive")?;
    // Outside from the foot up to the lip, then the inside back down to the axis.
    let p = [
        (0.0, 0.0),
        (0.16, 0.0),
        (0.2, 0.06),
        (0.32, 0.35),
        (0.28, 0.6),
        (0.14, 0.82),
        (0.12, 0.92),
        (0.18, 1.0),
        (0.16, 1.0),
        (0.105, 0.93),
        (0.11, 0.84),
        (0.0, 0.7),
    ];
    let pts: Vec<(f32, f32)> = p.iter().map(|(x, y)| (x * h, y * h)).collect();
    revolve(&pts, Some((Vec2::X, Vec2::NEG_X)), 32, 0.001 * h, false)
}

/// A column with base moulding, tapered shaft and capital, base at the origin.
/// ```
/// let p = bevy_walkthrough::texturing::content::pillar(3.0, 0.25).unwrap();
/// let top = p.positions.iter().map(|v| v.y).fold(0.0, f32::max);
/// assert!((top - 3.0).abs() < 1e-3);
/// ```
pub fn pillar(height: f32, radius: f32) -> Result<MeshData, ContentError> {
    let (h, r) = (
        positive(height, "pillar height must be positive")?,
        positive(radius, "pillar radius must be positive")?,
    );
    // Mouldings are short and the shaft is long: evening out the spacing keeps the uniform
    // spline from overshooting into loops at the joints.
    let p = [
        (1.45, 0.0),
        (1.45, 0.05),
        (1.3, 0.07),
        (1.25, 0.09),
        (1.05, 0.11),
        (1.0, 0.2),
        (0.9, 0.86),
        (0.95, 0.89),
        (1.3, 0.94),
        (1.45, 0.96),
        (1.45, 1.0),
    ];
    let pts = evenly_spaced(&p.map(|(x, y)| (x * r, y * h)));
    let mut m = revolve(&pts, None, 28, 0.002 * r, true)?;
    for uv in &mut m.uvs {
        uv.y *= h / (TAU * r);
    }
    Ok(m)
}
