//! Step 5b: the roof planes and the floor over the cut triangulation.
//!
//! Roof vertices are shared within one plane and never with the walls or the floor. A flat
//! roof's UVs are the planar `(x, −y) / storey height` (east right, north up the image); a
//! sloped plane's run along its eave (`u`, the same way as the wall below it) and up the
//! slope (`v`, in metres along the slope, decreasing upward like the walls'). The floor is
//! the same triangulation at the base, reversed, facing down, with the planar UVs.

use glam::{DVec2, DVec3, DVec4};

use super::builder::{DMesh, Frame};
use super::heights::Heights;
use super::split::Surface;
use super::triangulate::doubled_area;
use super::{BuildingShape, Part};

/// The texture frame of roof plane `k` of `heights`, and the UV of a point `p` on it.
fn plane(heights: &Heights, k: usize, storey: f64) -> (Frame, impl Fn(DVec2) -> DVec2) {
    let (normal2, slope) = match heights.plane_side(k) {
        Some(side) => (side.normal, heights.slope),
        None => (DVec2::ZERO, 0.0),
    };
    let along = if slope == 0.0 {
        DVec2::X
    } else {
        normal2.perp()
    };
    let across = if slope == 0.0 { -DVec2::Y } else { normal2 };
    let stretch = (1.0 + slope * slope).sqrt();
    let frame = Frame {
        normal: (normal2 * slope).extend(1.0).normalize(),
        du: along.extend(0.0),
        dv: (across * (1.0 / stretch)).extend(-slope / stretch),
    };
    let uv = move |p: DVec2| DVec2::new(p.dot(along), p.dot(across) * stretch) / storey;
    (frame, uv)
}

/// Emits the roof over `surface`, its heights from `heights`; returns its horizontal area.
pub(super) fn emit_roof(
    surface: &Surface,
    heights: &Heights,
    storey: f64,
    mesh: &mut DMesh,
) -> f64 {
    let n = surface.points.len();
    let planes: Vec<_> = (0..heights.sides.len().max(1))
        .map(|k| {
            let (frame, uv) = plane(heights, k, storey);
            (frame.normal, frame.tangent(), uv)
        })
        .collect();
    let mut vertex_of = vec![u32::MAX; planes.len() * n];
    let mut area = 0.0;
    for (triangle, &k) in surface.triangles.iter().zip(&surface.planes) {
        let (normal, tangent, uv) = &planes[k];
        let mut corners = [0; 3];
        for (corner, &v) in corners.iter_mut().zip(triangle) {
            let slot = &mut vertex_of[k * n + v as usize];
            if *slot == u32::MAX {
                let p = surface.points[v as usize];
                *slot = mesh.vertex(p.extend(heights.at(p)), uv(p), *normal, *tangent);
            }
            *corner = *slot;
        }
        mesh.triangle(corners, Part::Roof);
        let [a, b, c] = triangle.map(|v| surface.points[v as usize]);
        area += doubled_area(a, b, c) / 2.0;
    }
    area
}

/// Emits the floor: the triangles of `surface` at `shape.base`, reversed, facing down.
pub(super) fn emit_floor(surface: &Surface, shape: &BuildingShape, mesh: &mut DMesh) {
    let storey = shape.storey_height;
    let frame = Frame {
        normal: DVec3::NEG_Z,
        du: DVec3::X,
        dv: DVec3::NEG_Y,
    };
    let tangent: DVec4 = frame.tangent();
    let mut vertex_of = vec![u32::MAX; surface.points.len()];
    for triangle in &surface.triangles {
        let mut corners = [0; 3];
        for (corner, &v) in corners.iter_mut().zip(triangle) {
            let slot = &mut vertex_of[v as usize];
            if *slot == u32::MAX {
                let p = surface.points[v as usize];
                let uv = DVec2::new(p.x, -p.y) / storey;
                *slot = mesh.vertex(p.extend(shape.base), uv, frame.normal, tangent);
            }
            *corner = *slot;
        }
        mesh.triangle([corners[0], corners[2], corners[1]], Part::Floor);
    }
}
