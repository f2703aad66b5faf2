//! Step 5a: the walls, one strip of quads per footprint edge.
//!
//! Each edge gets its own vertices (flat shading) with the outward normal: right of the edge's
//! direction, which is outward for the counter-clockwise outer ring and into the hole for a
//! clockwise hole. A wall's top follows the roof, so under a gable or hip roof it is cut at
//! the creases (the gables rise to the ridge). Facade UVs repeat once per storey:
//! `u` = distance along the ring / storey height, growing to the right seen from outside;
//! `v` = −(height above base) / storey height, decreasing upward because image rows grow
//! downward, so a facade image stands upright and each storey shows it once.

use glam::{DVec2, DVec3};

use super::builder::{DMesh, Frame};
use super::heights::Heights;
use super::rings::Rings;
use super::split::Surface;
use super::{BuildingShape, Part};

/// Emits the walls of every ring of `rings`, their tops on `heights`, cut where `surface`
/// cut the footprint's edges.
pub(super) fn emit_walls(
    rings: &Rings,
    surface: &Surface,
    heights: &Heights,
    shape: &BuildingShape,
    mesh: &mut DMesh,
) {
    let mut chain = Vec::new();
    for r in 0..rings.count() {
        let range = rings.range(r);
        let mut along = 0.0;
        for i in range.clone() {
            let j = if i + 1 == range.end {
                range.start
            } else {
                i + 1
            };
            let (a, b) = (i as u32, j as u32);
            chain.clear();
            chain.push(a);
            surface.edge_points(a, b, &mut chain);
            along = emit_wall(&chain, along, &surface.points, heights, shape, mesh);
        }
    }
}

/// One wall: the quads under the points `chain` of one footprint edge, starting `along`
/// metres along its ring. Returns the distance along the ring at the wall's end.
fn emit_wall(
    chain: &[u32],
    along: f64,
    points: &[DVec2],
    heights: &Heights,
    shape: &BuildingShape,
    mesh: &mut DMesh,
) -> f64 {
    let at = |v: u32| points[v as usize];
    let (a, b) = (at(chain[0]), at(chain[chain.len() - 1]));
    let length = (b - a).length();
    let dir = (b - a) / length;
    let frame = Frame {
        normal: DVec3::new(dir.y, -dir.x, 0.0),
        du: dir.extend(0.0),
        dv: DVec3::NEG_Z,
    };
    let (normal, tangent) = (frame.normal, frame.tangent());
    let storey = shape.storey_height;
    let mut previous: Option<(u32, u32)> = None;
    for &v in chain {
        let p = at(v);
        let (u, h) = ((along + (p - a).length()) / storey, heights.at(p));
        let bottom_uv = DVec2::new(u, 0.0);
        let top_uv = DVec2::new(u, -(h - shape.base) / storey);
        let bottom = mesh.vertex(p.extend(shape.base), bottom_uv, normal, tangent);
        let top = mesh.vertex(p.extend(h), top_uv, normal, tangent);
        if let Some((bottom0, top0)) = previous {
            mesh.triangle([bottom0, bottom, top], Part::Wall);
            mesh.triangle([bottom0, top, top0], Part::Wall);
        }
        previous = Some((bottom, top));
    }
    along + length
}
