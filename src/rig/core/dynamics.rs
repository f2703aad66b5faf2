//! Newton–Euler inverse dynamics and ground support for the plausibility check (paper III.E).
//!
//! Stages: `Kinematics` of a pose in metres; per-segment wrenches `F = m(a − g)`,
//! `M = c × F + Iα + ω × Iω` with an axially symmetric inertia from the radii of gyration
//! (`segment_wrenches`); contacts: feet, knees and hands near the ground and slow
//! (`contact_feet`); the support polygon as a convex hull (`support_polygon`); and the split
//! of the needed ground wrench over the contacts (`distribute`). Derivatives are central
//! differences over a window of keys (`Timing`). Everything here is internal to the rig
//! module; [`check_pose`](super::plausibility::check_pose) is the entry point.

use glam::{Quat, Vec2, Vec3};

use super::limits::{DE_LEVA_MALE, Segment};
use super::plausibility::PlausibilitySettings;
use super::skeleton::{Pose, Skeleton};

/// Seconds back to the previous and ahead to the next sample used (0 where none).
#[derive(Debug, Clone, Copy)]
pub(super) struct Timing {
    pub(super) back: f32,
    pub(super) ahead: f32,
}

impl Timing {
    /// Time between the two samples of a central difference.
    pub(super) fn span(&self) -> f32 {
        (self.back + self.ahead).max(1e-9)
    }

    /// Second difference of `x` (three samples), 0 without both neighbours.
    pub(super) fn second<T>(&self, prev: T, cur: T, next: T) -> T
    where
        T: std::ops::Sub<Output = T>
            + std::ops::Div<f32, Output = T>
            + std::ops::Mul<f32, Output = T>
            + Copy
            + Default,
    {
        if self.back > 0.0 && self.ahead > 0.0 {
            ((next - cur) / self.ahead - (cur - prev) / self.back) * (2.0 / self.span())
        } else {
            T::default()
        }
    }
}

/// Positions (m), model rotations and local rotations of one pose.
pub(super) struct Kinematics {
    pub(super) pos: Vec<Vec3>,
    pub(super) world: Vec<Quat>,
    pub(super) local: Vec<Quat>,
}

impl Kinematics {
    pub(super) fn of(skeleton: &Skeleton, pose: &Pose, meters_per_unit: f32) -> Self {
        let pos = skeleton
            .model_positions(pose)
            .into_iter()
            .map(|p| p * meters_per_unit)
            .collect();
        let local = (0..skeleton.len())
            .map(|j| skeleton.local_transform(pose, j).rotation)
            .collect();
        Self {
            pos,
            world: skeleton.model_rotations(pose),
            local,
        }
    }
}

/// Rotation vector of the shortest rotation from `a` to `b` (`b = d·a` for world, `a·d` local).
pub(super) fn log(d: Quat) -> Vec3 {
    let d = if d.w < 0.0 { -d } else { d };
    d.normalize().to_scaled_axis()
}

/// Segments resolved on a skeleton, and the body parts that can touch the ground: each a
/// list of joints with the height (m) they keep above the ground when touching it (for a
/// foot, its rest height above the foot's lowest joint; for a knee or hand, a limb radius).
pub(super) struct Body {
    pub(super) segments: Vec<(usize, Option<usize>, f32, Segment)>,
    pub(super) feet: Vec<Vec<(usize, f32)>>,
    pub(super) canonical: Vec<Option<&'static str>>,
}

/// Radius of a knee or hand resting on the ground (m).
pub(super) const POINT_CONTACTS: [(&str, f32); 4] = [
    ("LeftLeg", 0.05),
    ("RightLeg", 0.05),
    ("LeftHand", 0.02),
    ("RightHand", 0.02),
];

impl Body {
    /// The body of `skeleton` whose joints have the canonical names `canonical`.
    pub(super) fn new(
        skeleton: &Skeleton,
        canonical: &[Option<&'static str>],
        settings: &PlausibilitySettings,
    ) -> Self {
        let canonical = canonical.to_vec();
        let find = |c: &str| canonical.iter().position(|&n| n == Some(c));
        let found: Vec<_> = DE_LEVA_MALE
            .iter()
            .filter_map(|s| Some((find(s.joint)?, find(s.distal), *s)))
            .collect();
        let total: f32 = found.iter().map(|(_, _, s)| s.mass).sum::<f32>().max(1e-6);
        let segments = found
            .into_iter()
            .map(|(j, d, s)| (j, d, s.mass / total * settings.body_mass, s))
            .collect();
        let rest = skeleton.model_positions(&skeleton.rest_pose());
        let feet = ["Left", "Right"]
            .iter()
            .map(|side| {
                let joints: Vec<usize> = [
                    format!("{side}Foot"),
                    format!("{side}ToeBase"),
                    format!("{side}ToeBase_End"),
                ]
                .iter()
                .filter_map(|n| find(n))
                .collect();
                let low = joints.iter().map(|&j| rest[j].y).fold(f32::MAX, f32::min);
                joints
                    .iter()
                    .map(|&j| (j, (rest[j].y - low) * settings.meters_per_unit))
                    .collect::<Vec<_>>()
            })
            .filter(|f| !f.is_empty())
            .chain(
                POINT_CONTACTS
                    .iter()
                    .filter_map(|&(n, r)| Some(vec![(find(n)?, r)])),
            )
            .collect();
        Self {
            segments,
            feet,
            canonical,
        }
    }
}

/// The wrench a segment needs, about the origin.
pub(super) struct Wrench {
    pub(super) owner: usize,
    pub(super) force: Vec3,
    pub(super) moment: Vec3,
    pub(super) com: Vec3,
    pub(super) mass: f32,
}

/// Newton–Euler wrenches of every segment.
pub(super) fn segment_wrenches(
    body: &Body,
    [prev, cur, next]: [&Kinematics; 3],
    timing: Option<Timing>,
    settings: &PlausibilitySettings,
) -> Vec<Wrench> {
    body.segments
        .iter()
        .map(|&(j, d, mass, seg)| {
            let point = |k: &Kinematics| {
                let distal = d.map_or(k.pos[j], |d| k.pos[d]);
                k.pos[j].lerp(distal, seg.com)
            };
            let c = point(cur);
            let (mut acc, mut omega, mut alpha) = (Vec3::ZERO, Vec3::ZERO, Vec3::ZERO);
            if let Some(t) = timing {
                omega = log(next.world[j] * prev.world[j].inverse()) / t.span();
                acc = t.second(point(prev), c, point(next));
                let (w0, w1) = (
                    log(cur.world[j] * prev.world[j].inverse()),
                    log(next.world[j] * cur.world[j].inverse()),
                );
                alpha = t.second(-w0, Vec3::ZERO, w1);
            }
            let axis = d.map_or(Vec3::ZERO, |d| cur.pos[d] - cur.pos[j]);
            let length = axis.length();
            let u = axis.normalize_or_zero();
            let kt = 0.5 * (seg.gyration[0] + seg.gyration[1]) * length;
            let kl = seg.gyration[2] * length;
            let inertia = |v: Vec3| mass * (kt * kt * (v - u * u.dot(v)) + kl * kl * u * u.dot(v));
            let force = mass * (acc - settings.gravity);
            let moment = c.cross(force) + inertia(alpha) + omega.cross(inertia(omega));
            Wrench {
                owner: j,
                force,
                moment,
                com: c,
                mass,
            }
        })
        .collect()
}

/// Feet, knees and hands with a joint near its contact height above the ground and slow;
/// each as its joints.
pub(super) fn contact_feet(
    body: &Body,
    [prev, cur, next]: [&Kinematics; 3],
    timing: Option<Timing>,
    s: &PlausibilitySettings,
) -> Vec<Vec<usize>> {
    body.feet
        .iter()
        .filter(|foot| {
            let clearance = |&(j, h): &(usize, f32)| cur.pos[j].y - s.ground - h;
            let Some(low) = foot
                .iter()
                .min_by(|a, b| clearance(a).total_cmp(&clearance(b)))
            else {
                return false;
            };
            let speed = timing.map_or(0.0, |t| {
                next.pos[low.0].distance(prev.pos[low.0]) / t.span()
            });
            clearance(low) < s.contact_height && speed < s.contact_speed
        })
        .map(|foot| foot.iter().map(|&(j, _)| j).collect())
        .collect()
}

/// Convex hull (x, z) of a rectangle around each contact foot (ankle to toe tip), or a
/// square around a knee or hand.
pub(super) fn support_polygon(feet: &[Vec<usize>], cur: &Kinematics, half_width: f32) -> Vec<Vec2> {
    let mut points = Vec::new();
    for foot in feet {
        let flat: Vec<Vec2> = foot
            .iter()
            .map(|&j| Vec2::new(cur.pos[j].x, cur.pos[j].z))
            .collect();
        if let [single] = flat.as_slice() {
            let (dx, dz) = (Vec2::X * half_width, Vec2::Y * half_width);
            points.extend([
                *single + dx + dz,
                *single + dx - dz,
                *single - dx + dz,
                *single - dx - dz,
            ]);
            continue;
        }
        let (heel, toe) = (flat[0], *flat.last().unwrap_or(&flat[0]));
        let dir = (toe - heel).normalize_or(Vec2::Y);
        let back = heel - dir * 0.3 * heel.distance(toe).max(half_width);
        let side = dir.perp() * half_width;
        points.extend([
            back + side,
            back - side,
            toe + dir * 0.01 + side,
            toe + dir * 0.01 - side,
        ]);
    }
    convex_hull(points)
}

/// Andrew's monotone chain; counter-clockwise in (x, z).
pub(super) fn convex_hull(mut p: Vec<Vec2>) -> Vec<Vec2> {
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: Vec2, a: Vec2, b: Vec2| (a - o).perp_dot(b - o);
    let mut hull: Vec<Vec2> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vec2>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// Point in (or within `margin` of) a counter-clockwise convex polygon.
pub(super) fn inside(poly: &[Vec2], p: Vec2, margin: f32) -> bool {
    match poly.len() {
        0 => false,
        1 => poly[0].distance(p) <= margin,
        2 => {
            let (a, b) = (poly[0], poly[1]);
            let t = ((p - a).dot(b - a) / (b - a).length_squared().max(1e-12)).clamp(0.0, 1.0);
            (a + (b - a) * t).distance(p) <= margin
        }
        n => (0..n).all(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            (b - a).perp_dot(p - a) / (b - a).length().max(1e-12) >= -margin
        }),
    }
}

/// Splits the needed ground wrench over the contacts (two: lever rule at the CoP; more:
/// by inverse distance to the CoP); each contact is (its first joint, force, free moment,
/// point).
pub(super) fn distribute(
    feet: &[Vec<usize>],
    cur: &Kinematics,
    force: Vec3,
    moment: Vec3,
    cop: Option<Vec2>,
) -> Vec<(usize, Vec3, Vec3, Vec3)> {
    let centre = |f: &[usize]| f.iter().map(|&j| cur.pos[j]).sum::<Vec3>() / f.len() as f32;
    let points: Vec<Vec3> = feet.iter().map(|f| centre(f)).collect();
    let shares: Vec<f32> = match (points.as_slice(), cop) {
        ([a, b], Some(p)) => {
            let (a2, b2) = (Vec2::new(a.x, a.z), Vec2::new(b.x, b.z));
            let t = ((p - a2).dot(b2 - a2) / (b2 - a2).length_squared().max(1e-9)).clamp(0.0, 1.0);
            vec![1.0 - t, t]
        }
        (ps, Some(p)) if ps.len() > 2 => {
            let w: Vec<f32> = ps
                .iter()
                .map(|q| 1.0 / (Vec2::new(q.x, q.z).distance(p) + 0.05))
                .collect();
            let total: f32 = w.iter().sum();
            w.iter().map(|x| x / total).collect()
        }
        (ps, _) => vec![1.0 / ps.len().max(1) as f32; ps.len()],
    };
    let forces: Vec<Vec3> = shares.iter().map(|s| force * *s).collect();
    let leftover = moment
        - points
            .iter()
            .zip(&forces)
            .map(|(q, f)| q.cross(*f))
            .sum::<Vec3>();
    feet.iter()
        .zip(points.iter().zip(forces.iter().zip(&shares)))
        .map(|(f, (&q, (&fc, &s)))| (f[0], fc, leftover * s, q))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_and_inside() {
        let hull = convex_hull(vec![
            Vec2::ZERO,
            Vec2::X,
            Vec2::ONE,
            Vec2::Y,
            Vec2::splat(0.5),
        ]);
        assert_eq!(hull.len(), 4);
        assert!(inside(&hull, Vec2::splat(0.5), 0.0));
        assert!(!inside(&hull, Vec2::new(1.2, 0.5), 0.1));
        assert!(inside(&hull, Vec2::new(1.05, 0.5), 0.1));
    }
}
