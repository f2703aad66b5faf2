//! Closed, skinned tubes swept along joint chains: the skin of the
//! [prototype](super::prototype) characters (paper III.D).
//!
//! A tube is a list of knots (a point on the rest skeleton, the joint that drives the span
//! after it, and two cross-section radii). Stages: rings along each span with radii eased
//! by smoothstep between knots; hemispherical caps closing both ends at a pole; vertices
//! around each ring on an ellipse in a frame whose first axis is as close as possible to the
//! tube's reference axis; normals from the surface's tangents (so tapering is accounted
//! for); outward counter-clockwise triangles; and up to two influences per vertex, blended
//! half-and-half at each knot where the driving joint changes, over 30 % of the shortest
//! span on either side.

use glam::{Vec2, Vec3, Vec4};

use crate::mesh::core::MeshData;

/// Where a tube knot lies.
#[derive(Debug, Clone, Copy)]
pub(super) enum At {
    /// A joint's rest position.
    Joint(usize),
    /// Between two joints.
    Lerp(usize, usize, f32),
    /// A joint's position plus an offset (in heights).
    Offset(usize, Vec3),
}

/// A cross section along a tube: where, which joint drives what follows, radii (in heights).
#[derive(Debug, Clone, Copy)]
pub(super) struct Knot {
    pub(super) at: At,
    pub(super) drive: usize,
    pub(super) radii: Vec2,
}

/// A closed tube: knots along a chain, the axis the first radius lies along, cap lengths.
#[derive(Debug, Clone)]
pub(super) struct Tube {
    pub(super) knots: Vec<Knot>,
    pub(super) reference: Vec3,
    pub(super) caps: (f32, f32),
}

const AROUND: usize = 16;
const RINGS_PER_SPAN: usize = 5;
const CAP_RINGS: usize = 5;

/// One ring of a tube before meshing.
struct Ring {
    centre: Vec3,
    tangent: Vec3,
    e1: Vec3,
    e2: Vec3,
    radii: Vec2,
    influences: [(u16, f32); 2],
    v: f32,
}

/// Sweeps a tube into the mesh.
pub(super) fn sweep(tube: &Tube, rest: &[Vec3], height: f32, mesh: &mut MeshData) {
    if tube.knots.len() < 2 {
        return;
    }
    let (rings, start_pole, end_pole) = tube_rings(tube, rest, height);
    let base = mesh.positions.len() as u32;
    let first = &rings[0];
    push_vertex(
        mesh,
        start_pole,
        -first.tangent,
        [0.5, 0.0],
        first.influences,
    );
    for ring in &rings {
        for i in 0..=AROUND {
            let theta = i as f32 / AROUND as f32 * std::f32::consts::TAU;
            let (s, c) = theta.sin_cos();
            let p = ring.centre + ring.e1 * (ring.radii.x * c) + ring.e2 * (ring.radii.y * s);
            let n = (ring.e1 * (c / ring.radii.x.max(1e-6))
                + ring.e2 * (s / ring.radii.y.max(1e-6)))
            .normalize_or_zero();
            push_vertex(
                mesh,
                p,
                n,
                [i as f32 / AROUND as f32, ring.v],
                ring.influences,
            );
        }
    }
    let last = &rings[rings.len() - 1];
    push_vertex(mesh, end_pole, last.tangent, [0.5, 1.0], last.influences);
    fix_normals(mesh, base, rings.len());
    triangulate(mesh, base, rings.len());
}

fn push_vertex(mesh: &mut MeshData, p: Vec3, n: Vec3, uv: [f32; 2], influences: [(u16, f32); 2]) {
    mesh.positions.push(p);
    mesh.normals.push(n);
    mesh.uvs.push(Vec2::from(uv));
    mesh.joint_indices
        .push([influences[0].0, influences[1].0, 0, 0]);
    mesh.joint_weights
        .push(Vec4::new(influences[0].1, influences[1].1, 0.0, 0.0));
}

/// Replaces ring normals by the surface normal from neighbouring vertices (accounts for taper).
fn fix_normals(mesh: &mut MeshData, base: u32, ring_count: usize) {
    let row = AROUND + 1;
    let at = |r: usize, i: usize| base as usize + 1 + r * row + i;
    let p = |idx: usize, m: &MeshData| m.positions[idx];
    let start_pole = base as usize;
    let end_pole = at(ring_count, 0);
    for r in 0..ring_count {
        for i in 0..row {
            let (prev_i, next_i) = ((i + AROUND - 1) % AROUND, (i + 1) % AROUND);
            let along_prev = if r == 0 {
                p(start_pole, mesh)
            } else {
                p(at(r - 1, i), mesh)
            };
            let along_next = if r + 1 == ring_count {
                p(end_pole, mesh)
            } else {
                p(at(r + 1, i), mesh)
            };
            let around = p(at(r, next_i), mesh) - p(at(r, prev_i), mesh);
            let n = around.cross(along_next - along_prev).normalize_or_zero();
            let old = mesh.normals[at(r, i)];
            if n != Vec3::ZERO {
                mesh.normals[at(r, i)] = if n.dot(old) < 0.0 { -n } else { n };
            }
        }
    }
}

/// Triangles between consecutive rings and the two poles, outward-facing.
fn triangulate(mesh: &mut MeshData, base: u32, ring_count: usize) {
    let row = (AROUND + 1) as u32;
    let at = |r: usize, i: usize| base + 1 + r as u32 * row + i as u32;
    let end_pole = at(ring_count, 0);
    for i in 0..AROUND {
        mesh.indices.extend([base, at(0, i + 1), at(0, i)]);
        mesh.indices
            .extend([end_pole, at(ring_count - 1, i), at(ring_count - 1, i + 1)]);
    }
    for r in 0..ring_count - 1 {
        for i in 0..AROUND {
            let (a, b, c, d) = (at(r, i), at(r, i + 1), at(r + 1, i), at(r + 1, i + 1));
            mesh.indices.extend([a, b, d, a, d, c]);
        }
    }
}

/// Rings along a tube (caps, spans between knots with radii eased, influences blended at
/// knots) and the two pole points closing the caps.
fn tube_rings(tube: &Tube, rest: &[Vec3], height: f32) -> (Vec<Ring>, Vec3, Vec3) {
    let pos = |at: At| match at {
        At::Joint(j) => rest[j],
        At::Lerp(a, b, t) => rest[a].lerp(rest[b], t),
        At::Offset(j, o) => rest[j] + o * height,
    };
    let points: Vec<Vec3> = tube.knots.iter().map(|k| pos(k.at)).collect();
    let lengths: Vec<f32> = points.windows(2).map(|w| w[0].distance(w[1])).collect();
    let total: f32 = lengths.iter().sum::<f32>().max(1e-6);
    let blend = 0.3 * lengths.iter().copied().fold(f32::MAX, f32::min);
    let mut rings = Vec::new();
    let cap_ring = |k: &Knot, centre: Vec3, t: Vec3, phi: f32, v: f32| {
        let (e1, e2) = frame(t, tube.reference);
        Ring {
            centre,
            tangent: t,
            e1,
            e2,
            radii: k.radii * height * phi.cos().max(0.05),
            influences: [(k.drive as u16, 1.0), (0, 0.0)],
            v,
        }
    };
    let dir = |i: usize| {
        (points[(i + 1).min(points.len() - 1)] - points[i.saturating_sub(1)]).normalize_or(Vec3::Y)
    };
    let (first, last) = (&tube.knots[0], &tube.knots[tube.knots.len() - 1]);
    for c in (1..CAP_RINGS).rev() {
        let phi = c as f32 / CAP_RINGS as f32 * std::f32::consts::FRAC_PI_2;
        let t = dir(0);
        rings.push(cap_ring(
            first,
            points[0] - t * (tube.caps.0 * height * phi.sin()),
            t,
            phi,
            0.0,
        ));
    }
    let mut s0 = 0.0;
    for span in 0..lengths.len() {
        let (ka, kb) = (&tube.knots[span], &tube.knots[span + 1]);
        let t = (points[span + 1] - points[span]).normalize_or(Vec3::Y);
        let last_span = span + 1 == lengths.len();
        for r in 0..RINGS_PER_SPAN + usize::from(last_span) {
            let u = r as f32 / RINGS_PER_SPAN as f32;
            let eased = u * u * (3.0 - 2.0 * u);
            let s = s0 + u * lengths[span];
            let tangent = if r == 0 {
                dir(span)
            } else if r == RINGS_PER_SPAN {
                dir(span + 1)
            } else {
                t
            };
            let (e1, e2) = frame(tangent, tube.reference);
            let influences = blend_weights(tube, span, s - s0, lengths[span], blend);
            let radii = ka.radii.lerp(kb.radii, eased) * height;
            rings.push(Ring {
                centre: points[span].lerp(points[span + 1], u),
                tangent,
                e1,
                e2,
                radii,
                influences,
                v: s / total,
            });
        }
        s0 += lengths[span];
    }
    let n = points.len() - 1;
    for c in 1..CAP_RINGS {
        let phi = c as f32 / CAP_RINGS as f32 * std::f32::consts::FRAC_PI_2;
        let t = dir(n);
        rings.push(cap_ring(
            last,
            points[n] + t * (tube.caps.1 * height * phi.sin()),
            t,
            phi,
            1.0,
        ));
    }
    let start_pole = points[0] - dir(0) * tube.caps.0 * height;
    let end_pole = points[n] + dir(n) * tube.caps.1 * height;
    (rings, start_pole, end_pole)
}

/// An orthonormal cross-section frame: `e1` as close to `reference` as possible.
fn frame(tangent: Vec3, reference: Vec3) -> (Vec3, Vec3) {
    let mut e1 = reference - tangent * reference.dot(tangent);
    if e1.length_squared() < 1e-8 {
        e1 = tangent.any_orthonormal_vector();
    }
    let e1 = e1.normalize();
    (e1, tangent.cross(e1))
}

/// Influences at distance `d` into span `span` of length `len`: the span's driver, blended
/// half-and-half with the neighbouring driver at each knot over `blend` on either side.
fn blend_weights(tube: &Tube, span: usize, d: f32, len: f32, blend: f32) -> [(u16, f32); 2] {
    let me = tube.knots[span].drive;
    let near_start = span > 0 && d < blend && tube.knots[span - 1].drive != me;
    let next = tube.knots[span + 1].drive;
    let near_end = len - d < blend && next != me;
    let (other, x) = if near_start {
        (tube.knots[span - 1].drive, d)
    } else if near_end {
        (next, len - d)
    } else {
        return [(me as u16, 1.0), (0, 0.0)];
    };
    let w = 0.5 + 0.5 * (x / blend).clamp(0.0, 1.0);
    [(me as u16, w), (other as u16, 1.0 - w)]
}
