//! Stage 4: the grid of vertices and triangles, and the flat caps of open ends.

use glam::{Vec2, Vec3};

use super::LatheSettings;
use super::sample::RowSample;
use crate::mesh::core::MeshData;

/// Bevy's tangent handedness: `w · (N × T)` points to decreasing `v` (`-dP/dv`).
fn handedness(n: Vec3, t: Vec3, dp_dv: Vec3) -> f32 {
    if n.cross(t).dot(-dp_dv) >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

pub(super) fn emit_surface(rows: &[RowSample], s: &LatheSettings, mesh: &mut MeshData) {
    let seg = s.segments;
    let dir = s.sweep.signum();
    for row in rows {
        for j in 0..=seg {
            // Pole vertices sit at mid-segment so each triangle of the fan gets its own u.
            let frac = if row.on_axis {
                (j as f32 + 0.5).min(seg as f32)
            } else {
                j as f32
            } / seg as f32;
            let phi = s.start_angle + s.sweep * frac;
            let (sin, cos) = phi.sin_cos();
            let revolve = |v: Vec2| Vec3::new(v.x * sin, v.y, v.x * cos);
            let normal = revolve(row.n).normalize_or(Vec3::new(0.0, row.n.y.signum(), 0.0));
            let tangent = Vec3::new(cos, 0.0, -sin) * dir;
            let w = handedness(normal, tangent, -revolve(row.t));
            mesh.positions.push(revolve(row.p));
            mesh.normals.push(normal);
            mesh.uvs.push(Vec2::new(frac * s.u_repeats, row.v));
            mesh.tangents.push(tangent.extend(w));
        }
    }
    let cols = seg + 1;
    for (i, pair) in rows.windows(2).enumerate() {
        let r0 = i as u32 * cols;
        let r1 = r0 + cols;
        for j in 0..seg {
            let (a, b, c, d) = (r0 + j, r0 + j + 1, r1 + j, r1 + j + 1);
            let mut tris = Vec::with_capacity(2);
            if !pair[0].on_axis {
                tris.push([a, b, c]);
            }
            if !pair[1].on_axis {
                tris.push([b, d, c]);
            }
            for [x, y, z] in tris {
                if dir > 0.0 {
                    mesh.indices.extend([x, y, z])
                } else {
                    mesh.indices.extend([x, z, y])
                }
            }
        }
    }
}

/// The outward normal of the cap at the start or end of the contour.
pub(super) fn cap_normal(rows: &[RowSample], at_start: bool) -> Vec3 {
    let row = if at_start {
        rows[0]
    } else {
        rows[rows.len() - 1]
    };
    let rise = rows[rows.len() - 1].p.y - rows[0].p.y;
    let along = if row.t.y.abs() > 1e-3 { row.t.y } else { rise };
    let up = if along != 0.0 { along.signum() } else { 1.0 };
    Vec3::Y * if at_start { -up } else { up }
}

pub(super) fn emit_cap(row: &RowSample, normal: Vec3, s: &LatheSettings, mesh: &mut MeshData) {
    let base = mesh.positions.len() as u32;
    let r = row.p.x;
    // v = 0.5 + z/2r on top, 0.5 - z/2r below: the frame (T, w·N×T, N) is right-handed there.
    let vsign = normal.y.signum();
    let mut push = |p: Vec3| {
        let uv = Vec2::new(0.5 + p.x / (2.0 * r), 0.5 + vsign * p.z / (2.0 * r));
        let dp_dv = Vec3::Z * vsign;
        mesh.positions.push(p);
        mesh.normals.push(normal);
        mesh.uvs.push(uv);
        mesh.tangents
            .push(Vec3::X.extend(handedness(normal, Vec3::X, dp_dv)));
    };
    push(Vec3::new(0.0, row.p.y, 0.0));
    for j in 0..=s.segments {
        let phi = s.start_angle + s.sweep * j as f32 / s.segments as f32;
        push(Vec3::new(r * phi.sin(), row.p.y, r * phi.cos()));
    }
    for j in 0..s.segments {
        let (c, a, b) = (base, base + 1 + j, base + 2 + j);
        let facing = (mesh.positions[a as usize] - mesh.positions[c as usize])
            .cross(mesh.positions[b as usize] - mesh.positions[c as usize]);
        if facing.dot(normal) >= 0.0 {
            mesh.indices.extend([c, a, b]);
        } else {
            mesh.indices.extend([c, b, a]);
        }
    }
}
