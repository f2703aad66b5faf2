//! Stored placements: what the editor chunk's mesh matrix says, when a `Trs` can say it.

use glam::{Mat4, Vec3};

use super::super::model::ObjectKind;
use super::Trs;

/// Where the editor chunk places an object; what a root node's missing tracks default to, so a
/// node without a rotation or scale track still lands where the mesh matrix says.
pub(super) fn stored_placement(kind: &ObjectKind) -> Trs {
    match kind {
        ObjectKind::Mesh(mesh) if decomposes(mesh.matrix) => {
            Trs::from_matrix(mirror_free(mesh.matrix))
        }
        ObjectKind::Light(light) => Trs {
            translation: light.position,
            ..Trs::IDENTITY
        },
        _ => Trs::IDENTITY,
    }
}

/// A matrix that `Trs` can represent (orthogonal axes, non-zero scale), up to an x mirror.
pub(super) fn decomposes(m: Mat4) -> bool {
    let m = mirror_free(m);
    if !m.is_finite() || m.determinant().abs() <= 1e-12 {
        return false;
    }
    Trs::from_matrix(m).matrix().abs_diff_eq(
        m,
        1e-4 * m
            .abs()
            .to_cols_array()
            .iter()
            .fold(1.0f32, |a, &b| a.max(b)),
    )
}

/// The matrix with a mirror removed along x, matching the flip applied to mirrored meshes.
fn mirror_free(m: Mat4) -> Mat4 {
    if m.determinant() < 0.0 {
        m * Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0))
    } else {
        m
    }
}
