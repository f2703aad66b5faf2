//! Trees: a flared trunk and a broadleaf or conifer crown, all lathes.

use core::f32::consts::{PI, TAU};

use glam::{Affine3A, Quat, Vec3};

use super::revolve::{POLE_TO_POLE, positive, revolve};
use super::{ContentError, Rng};
use crate::mesh::core::MeshData;

/// The shape of a tree's crown.
/// ```
/// use bevy_walkthrough::texturing::content::{tree, TreeKind, TreeParams};
/// let fir = tree(&TreeParams { kind: TreeKind::Conifer, ..Default::default() }).unwrap();
/// assert!(fir.canopy.triangle_count() > 0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TreeKind {
    /// Several overlapping round crowns.
    Broadleaf,
    /// Three stacked cones.
    Conifer,
}

/// Parameters of [`tree`].
/// ```
/// use bevy_walkthrough::texturing::content::TreeParams;
/// let tall = TreeParams { height: 8.0, trunk_radius: 0.3, ..Default::default() };
/// assert_eq!(tall.seed, 1);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreeParams {
    /// Crown shape.
    pub kind: TreeKind,
    /// Total height, metres.
    pub height: f32,
    /// Trunk radius at breast height, metres.
    pub trunk_radius: f32,
    /// Seed of the crown's variation.
    pub seed: u64,
}

impl Default for TreeParams {
    fn default() -> Self {
        Self {
            kind: TreeKind::Broadleaf,
            height: 5.0,
            trunk_radius: 0.18,
            seed: 1,
        }
    }
}

/// A tree as two meshes: the trunk (for the bark texture) and the crown (leaves texture).
/// ```
/// use bevy_walkthrough::texturing::content::{tree, TreeParams};
/// let t = tree(&TreeParams::default()).unwrap();
/// assert!(t.trunk.vertex_count() < t.canopy.vertex_count());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Tree {
    /// Trunk, base at the origin.
    pub trunk: MeshData,
    /// Crown.
    pub canopy: MeshData,
}

/// A tree whose trunk and crown are lathes of B-spline contours.
/// ```
/// use bevy_walkthrough::texturing::content::{tree, TreeParams};
/// let t = tree(&TreeParams::default()).unwrap();
/// assert!(t.trunk.is_surface() && t.canopy.is_surface());
/// let top = t.canopy.positions.iter().map(|p| p.y).fold(0.0, f32::max);
/// assert!((top - 5.0).abs() < 0.5);
/// ```
pub fn tree(params: &TreeParams) -> Result<Tree, ContentError> {
    let h = positive(params.height, "tree height must be positive")?;
    let r = positive(params.trunk_radius, "trunk radius must be positive")?;
    let trunk_top = match params.kind {
        TreeKind::Broadleaf => 0.55 * h,
        TreeKind::Conifer => 0.35 * h,
    };
    let flare = [
        (1.7 * r, 0.0),
        (1.15 * r, 0.06 * h),
        (r, 0.2 * h),
        (0.75 * r, trunk_top),
        (0.45 * r, trunk_top + 0.1 * h),
    ];
    let mut trunk = revolve(&flare, None, 12, 0.004, true)?;
    // Bark texels roughly square: two repeats around, one per circumference along.
    for uv in &mut trunk.uvs {
        uv.x *= 2.0;
        uv.y *= (trunk_top + 0.1 * h) / (PI * r);
    }
    let mut rng = Rng(params.seed);
    let canopy = match params.kind {
        TreeKind::Broadleaf => broadleaf_crown(h, trunk_top, &mut rng)?,
        TreeKind::Conifer => conifer_crown(h, trunk_top, r)?,
    };
    Ok(Tree { trunk, canopy })
}

fn broadleaf_crown(h: f32, base: f32, rng: &mut Rng) -> Result<MeshData, ContentError> {
    let size = h - base;
    let mut crown = MeshData::default();
    for k in 0..4 {
        let rad = size * if k == 0 { 0.5 } else { rng.range(0.3, 0.4) };
        let blob = [
            (0.0, -rad),
            (0.8 * rad, -0.7 * rad),
            (rad, 0.0),
            (0.75 * rad, 0.65 * rad),
            (0.0, rad),
        ];
        let mut part = revolve(&blob, POLE_TO_POLE, 16, 0.01 * rad, false)?;
        let centre = if k == 0 {
            Vec3::new(0.0, h - 0.5 * size, 0.0)
        } else {
            let a = k as f32 * TAU / 3.0 + rng.range(-0.4, 0.4);
            Vec3::new(
                a.sin() * 0.45 * size,
                base + rng.range(0.35, 0.55) * size,
                a.cos() * 0.45 * size,
            )
        };
        let squash = Vec3::new(1.0, rng.range(0.75, 0.9), 1.0);
        part.transform(Affine3A::from_scale_rotation_translation(
            squash,
            Quat::from_rotation_y(rng.range(0.0, TAU)),
            centre,
        ));
        crown.append(&part);
    }
    Ok(crown)
}

fn conifer_crown(h: f32, base: f32, trunk_r: f32) -> Result<MeshData, ContentError> {
    let size = h - base;
    let mut crown = MeshData::default();
    for k in 0..3 {
        let (b, top) = (
            base + k as f32 * 0.25 * size,
            base + (0.5 + k as f32 * 0.25) * size,
        );
        let w = (0.42 - 0.1 * k as f32) * size;
        // A drooping cone: the rim hangs a little below the tier's base.
        let tier = [
            (trunk_r, b + 0.05 * size),
            (w, b - 0.03 * size),
            (0.55 * w, b + 0.25 * (top - b)),
            (0.0, top),
        ];
        crown.append(&revolve(&tier, None, 14, 0.01 * size, false)?);
    }
    Ok(crown)
}
