//! Physical plausibility of poses and motions (paper III.E: "the Newtonian Euler motion model
//! is used to verify whether the new action studied is reasonable").
//!
//! Stages, per frame:
//! 1. **Kinematics**: forward kinematics in metres (`meters_per_unit`); joint speeds and
//!    accelerations by central differences of the shortest rotation between keys
//!    `derivative_window` apart (default 1/30 s, i.e. 4 frames at 120 fps, against marker
//!    noise); zero for a single pose.
//! 2. **Range of motion**: each joint's rotation relative to rest, as Euler angles in the
//!    table's order, against the table's box ([`JointLimit`](super::pose_edit::JointLimit)).
//! 3. **Newton–Euler inverse dynamics**: body segments get masses, centres of mass and radii
//!    of gyration from de Leva (1996), *Adjustments to Zatsiorsky–Seluyanov's segment inertia
//!    parameters*, J. Biomech. 29(9):1223–1230, Table 4 (male); mass fractions are renormalised
//!    over the segments the skeleton has. Each segment needs the wrench
//!    `F = m(a − g)`, `M = c × F + Iα + ω × Iω`. The ground supplies the total through the
//!    feet in contact (low and slow foot joints), split between two feet by the lever rule at
//!    the centre of pressure. A joint's torque is the moment, about the joint, of the wrenches
//!    of all segments below it minus the contact wrenches below it; it is compared with the
//!    table's limit scaled by `body_mass / 75 kg`. Knees and hands near the ground count as
//!    contacts too (kneeling, falling on the hands).
//! 4. **Balance**: the centre of pressure (equal to the centre of mass's ground projection
//!    when static) must lie in the support polygon (convex hull of foot rectangles), unless
//!    the body is ballistic (needs under a quarter of its weight from outside).
//! 5. **Ground**: no joint below the ground.
//!
//! The default table ([`HUMANOID_TABLE`]) assumes a rest pose that is the anatomical neutral
//! of the [prototype](super::prototype) (T-pose, Y up, facing +Z, identity rest rotations);
//! retarget other rigs onto a prototype before checking, or load a table made for them.
//! Its ranges were set from anatomy, then widened until the corpus clips (CMU `01_01`,
//! `Boxing_Toes`, `test_mocapbank`, retargeted onto the prototype) pass, because published
//! ROM tables misfire on real mocap (IsshikiHugh/HSMR#51).

use glam::{Vec2, Vec3};

use super::dynamics::{
    Body, Kinematics, Timing, Wrench, contact_feet, distribute, inside, log, segment_wrenches,
    support_polygon,
};
pub use super::limits::{
    DE_LEVA_MALE, HUMANOID_TABLE, JointRule, LimitTable, PlausibilityError, Segment,
};
use super::retarget::canonical_names;
use super::skeleton::{Pose, PoseClip, Skeleton};

/// Physical settings of a check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlausibilitySettings {
    /// Metres per skeleton unit.
    pub meters_per_unit: f32,
    /// Body mass in kg.
    pub body_mass: f32,
    /// Gravity (m/s²), model space.
    pub gravity: Vec3,
    /// Ground height (m, model y).
    pub ground: f32,
    /// How far below the ground a joint may go (m).
    pub ground_tolerance: f32,
    /// A foot (or knee, or hand) touches the ground when one of its joints is at most this
    /// much above its contact height (m; generous, since retargeted rigs keep the source's
    /// ankle height rather than its sole)...
    pub contact_height: f32,
    /// ...and moves slower than this (m/s).
    pub contact_speed: f32,
    /// Half width of a foot's support rectangle (m).
    pub foot_half_width: f32,
    /// How far outside the support polygon the centre of pressure may be (m).
    pub balance_margin: f32,
    /// Time between the samples of a central difference (s): keys this far apart are used,
    /// which low-passes marker noise (at 120 fps, 1 mm of noise is ~3 g in one-frame steps).
    pub derivative_window: f32,
}

impl Default for PlausibilitySettings {
    fn default() -> Self {
        Self {
            meters_per_unit: 1.0,
            body_mass: 75.0,
            gravity: Vec3::new(0.0, -9.81, 0.0),
            ground: 0.0,
            ground_tolerance: 0.02,
            contact_height: 0.08,
            contact_speed: 0.5,
            foot_half_width: 0.045,
            balance_margin: 0.02,
            derivative_window: 1.0 / 30.0,
        }
    }
}

/// One finding about a joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Issue {
    /// Degrees outside the range, per angle in the rule's order (0 inside).
    RangeOfMotion {
        /// Excess per angle.
        excess_degrees: Vec3,
    },
    /// Joint turns too fast (rad/s).
    Speed {
        /// Measured.
        value: f32,
        /// Allowed.
        limit: f32,
    },
    /// Joint accelerates too fast (rad/s²).
    Acceleration {
        /// Measured.
        value: f32,
        /// Allowed.
        limit: f32,
    },
    /// Joint torque above the limit (N·m).
    Torque {
        /// Measured.
        value: f32,
        /// Allowed.
        limit: f32,
    },
    /// Joint below the ground (m).
    BelowGround {
        /// Depth.
        depth: f32,
    },
}

/// What was measured at one joint, and what is wrong there.
#[derive(Debug, Clone, PartialEq)]
pub struct JointReport {
    /// Joint index.
    pub joint: usize,
    /// Canonical name, if known.
    pub canonical: Option<&'static str>,
    /// Euler angles (degrees) relative to rest in the rule's order, if it has a range.
    pub angles_degrees: Option<Vec3>,
    /// Speed (rad/s).
    pub speed: f32,
    /// Angular acceleration (rad/s²).
    pub acceleration: f32,
    /// Joint torque (N·m).
    pub torque: f32,
    /// Findings.
    pub issues: Vec<Issue>,
}

/// The result of a check.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// One report per joint.
    pub joints: Vec<JointReport>,
    /// Whole-body centre of mass (m).
    pub center_of_mass: Vec3,
    /// Centre of pressure on the ground (x, z), when the ground pushes.
    pub center_of_pressure: Option<Vec2>,
    /// Support polygon (x, z), counter-clockwise.
    pub support: Vec<Vec2>,
    /// Feet in contact.
    pub contacts: usize,
    /// Net external force the motion needs (N).
    pub external_force: Vec3,
    /// Balance holds (see the module docs).
    pub balanced: bool,
}

impl Report {
    /// No joint has an issue and the body is balanced.
    pub fn is_plausible(&self) -> bool {
        self.balanced && self.joints.iter().all(|j| j.issues.is_empty())
    }

    /// Joints with at least one issue.
    pub fn offending(&self) -> Vec<usize> {
        self.joints
            .iter()
            .filter(|j| !j.issues.is_empty())
            .map(|j| j.joint)
            .collect()
    }
}

/// Checks one static pose.
///
/// ```
/// use bevy_walkthrough::rig::plausibility::{check_pose, LimitTable, PlausibilitySettings};
/// use bevy_walkthrough::rig::prototype::{skeleton, Proportions};
/// use glam::Quat;
/// let s = skeleton(&Proportions::default());
/// let table = LimitTable::humanoid();
/// let settings = PlausibilitySettings::default();
/// assert!(check_pose(&s, &s.rest_pose(), &table, &settings).is_plausible());
/// let mut pose = s.rest_pose();
/// let knee = s.find("LeftLeg").unwrap();
/// pose.rotations[knee] = Quat::from_rotation_x(-30f32.to_radians()); // hyper-extended
/// assert_eq!(check_pose(&s, &pose, &table, &settings).offending(), vec![knee]);
/// ```
pub fn check_pose(
    skeleton: &Skeleton,
    pose: &Pose,
    table: &LimitTable,
    settings: &PlausibilitySettings,
) -> Report {
    check_pose_named(skeleton, &canonical_names(skeleton), pose, table, settings)
}

/// [`check_pose`] with each joint's canonical name given (a [`Rig`](crate::rig::Rig) keeps
/// them, so a per-frame check need not read the skeleton again).
pub fn check_pose_named(
    skeleton: &Skeleton,
    canonical: &[Option<&'static str>],
    pose: &Pose,
    table: &LimitTable,
    settings: &PlausibilitySettings,
) -> Report {
    let body = Body::new(skeleton, canonical, settings);
    let frame = Kinematics::of(skeleton, pose, settings.meters_per_unit);
    evaluate(
        skeleton,
        &body,
        [&frame, &frame, &frame],
        None,
        table,
        settings,
    )
}

/// Checks every frame of a clip (velocities and accelerations from neighbouring keys).
pub fn check_clip(
    skeleton: &Skeleton,
    clip: &PoseClip,
    table: &LimitTable,
    settings: &PlausibilitySettings,
) -> Vec<Report> {
    let body = Body::new(skeleton, &canonical_names(skeleton), settings);
    let frames: Vec<Kinematics> = clip
        .poses
        .iter()
        .map(|p| Kinematics::of(skeleton, p, settings.meters_per_unit))
        .collect();
    let dt = (clip.frame_time > 0.0).then_some(clip.frame_time);
    let step = dt.map_or(1, |dt| {
        ((settings.derivative_window / dt).round() as usize).max(1)
    });
    (0..frames.len())
        .map(|i| {
            let (prev, next) = (i.saturating_sub(step), (i + step).min(frames.len() - 1));
            let timing = dt.map(|dt| Timing {
                back: (i - prev) as f32 * dt,
                ahead: (next - i) as f32 * dt,
            });
            evaluate(
                skeleton,
                &body,
                [&frames[prev], &frames[i], &frames[next]],
                timing,
                table,
                settings,
            )
        })
        .collect()
}

/// One frame's report from its neighbours.
fn evaluate(
    skeleton: &Skeleton,
    body: &Body,
    [prev, cur, next]: [&Kinematics; 3],
    timing: Option<Timing>,
    table: &LimitTable,
    settings: &PlausibilitySettings,
) -> Report {
    let wrenches = segment_wrenches(body, [prev, cur, next], timing, settings);
    let force: Vec3 = wrenches.iter().map(|w| w.force).sum();
    let moment: Vec3 = wrenches.iter().map(|w| w.moment).sum();
    let mass: f32 = wrenches.iter().map(|w| w.mass).sum::<f32>().max(1e-6);
    let com = wrenches.iter().map(|w| w.com * w.mass).sum::<Vec3>() / mass;
    let feet = contact_feet(body, [prev, cur, next], timing, settings);
    let support = support_polygon(&feet, cur, settings.foot_half_width);
    let cop = (force.y > 1e-3).then(|| {
        let y = settings.ground;
        Vec2::new(
            (moment.z + y * force.x) / force.y,
            (y * force.z - moment.x) / force.y,
        )
    });
    let contacts = distribute(&feet, cur, force, moment, cop);
    let weight = (mass * settings.gravity.length()).max(1e-6);
    let balanced = if force.length() < 0.25 * weight {
        true
    } else {
        !feet.is_empty() && cop.is_some_and(|p| inside(&support, p, settings.balance_margin))
    };
    let joints = (0..skeleton.len())
        .map(|j| {
            joint_report(
                skeleton,
                body,
                j,
                [prev, cur, next],
                timing,
                &wrenches,
                &contacts,
                table,
                settings,
            )
        })
        .collect();
    Report {
        joints,
        center_of_mass: com,
        center_of_pressure: cop,
        support,
        contacts: feet.len(),
        external_force: force,
        balanced,
    }
}

/// Measurements and findings at one joint.
#[allow(clippy::too_many_arguments)]
fn joint_report(
    skeleton: &Skeleton,
    body: &Body,
    j: usize,
    [prev, cur, next]: [&Kinematics; 3],
    timing: Option<Timing>,
    wrenches: &[Wrench],
    contacts: &[(usize, Vec3, Vec3, Vec3)],
    table: &LimitTable,
    settings: &PlausibilitySettings,
) -> JointReport {
    let canonical = body.canonical[j];
    let rule = canonical.and_then(|c| table.rule(c));
    let rest = skeleton.joints()[j].rest.rotation;
    let mut issues = Vec::new();
    let angles_degrees = rule.and_then(|r| r.limit).map(|limit| {
        let excess = limit.excess(rest, cur.local[j]);
        if excess.abs().max_element() > 1e-4 {
            issues.push(Issue::RangeOfMotion {
                excess_degrees: excess.map(f32::to_degrees),
            });
        }
        (limit.order.to_euler_near(
            (rest.inverse() * cur.local[j]).normalize(),
            (limit.min + limit.max) * 0.5,
        ))
        .map(f32::to_degrees)
    });
    let (mut speed, mut acceleration) = (0.0, 0.0);
    if let Some(t) = timing {
        speed = log(prev.local[j].inverse() * next.local[j]).length() / t.span();
        let (a, b) = (
            log(prev.local[j].inverse() * cur.local[j]),
            log(cur.local[j].inverse() * next.local[j]),
        );
        acceleration = t.second(-a, Vec3::ZERO, b).length();
    }
    let p = cur.pos[j];
    let mut moment = Vec3::ZERO;
    for w in wrenches.iter().filter(|w| skeleton.is_ancestor(j, w.owner)) {
        moment += w.moment - p.cross(w.force);
    }
    for (foot, f, free, q) in contacts.iter().filter(|c| skeleton.is_ancestor(j, c.0)) {
        let _ = foot;
        moment -= (*q - p).cross(*f) + *free;
    }
    let torque = if skeleton.parent(j).is_some() {
        moment.length()
    } else {
        0.0
    };
    if let Some(r) = rule {
        if speed > r.max_speed {
            issues.push(Issue::Speed {
                value: speed,
                limit: r.max_speed,
            });
        }
        if acceleration > r.max_acceleration {
            issues.push(Issue::Acceleration {
                value: acceleration,
                limit: r.max_acceleration,
            });
        }
        if let Some(limit) = r
            .max_torque
            .map(|t| t * settings.body_mass / 75.0)
            .filter(|&l| torque > l)
        {
            issues.push(Issue::Torque {
                value: torque,
                limit,
            });
        }
    }
    let depth = settings.ground - p.y;
    if depth > settings.ground_tolerance {
        issues.push(Issue::BelowGround { depth });
    }
    JointReport {
        joint: j,
        canonical,
        angles_degrees,
        speed,
        acceleration,
        torque,
        issues,
    }
}

#[cfg(test)]
mod tests {
    use super::super::prototype::{Proportions, skeleton};
    use super::*;
    use glam::Quat;

    fn proto() -> Skeleton {
        skeleton(&Proportions::default())
    }

    #[test]
    fn rest_pose_is_balanced_with_modest_torques() {
        let s = proto();
        let r = check_pose(
            &s,
            &s.rest_pose(),
            &LimitTable::humanoid(),
            &PlausibilitySettings::default(),
        );
        assert!(
            r.is_plausible(),
            "{:?}",
            r.joints
                .iter()
                .filter(|j| !j.issues.is_empty())
                .collect::<Vec<_>>()
        );
        assert_eq!(r.contacts, 2);
        assert!((r.external_force.y - 75.0 * 9.81).abs() < 1e-2);
        // Holding an arm out sideways: about its weight times half its length.
        let shoulder = r.joints[s.find("LeftArm").unwrap()].torque;
        assert!(shoulder > 5.0 && shoulder < 20.0, "{shoulder}");
        let com = r.center_of_mass;
        assert!(com.x.abs() < 1e-3 && com.y > 0.8 && com.y < 1.1, "{com}");
    }

    #[test]
    fn lifting_a_foot_without_shifting_weight_loses_balance() {
        let s = proto();
        let mut pose = s.rest_pose();
        pose.rotations[s.find("LeftUpLeg").unwrap()] = Quat::from_rotation_x(-1.4);
        pose.rotations[s.find("LeftLeg").unwrap()] = Quat::from_rotation_x(1.4);
        let r = check_pose(
            &s,
            &pose,
            &LimitTable::humanoid(),
            &PlausibilitySettings::default(),
        );
        assert_eq!(r.contacts, 1);
        assert!(
            !r.balanced,
            "COM {} support {:?}",
            r.center_of_mass, r.support
        );
        // Bringing the standing foot under the body (hip adduction) restores balance.
        pose.rotations[s.find("RightUpLeg").unwrap()] = Quat::from_rotation_z(0.1);
        pose.rotations[s.find("RightFoot").unwrap()] = Quat::from_rotation_z(-0.1);
        let r = check_pose(
            &s,
            &pose,
            &LimitTable::humanoid(),
            &PlausibilitySettings::default(),
        );
        assert!(r.balanced && r.is_plausible(), "{:?}", r.offending());
        let stance_hip = r.joints[s.find("RightUpLeg").unwrap()].torque;
        assert!(
            stance_hip > 5.0,
            "the stance hip carries the lifted leg: {stance_hip}"
        );
    }

    #[test]
    fn feet_below_ground_and_airborne_poses_are_flagged() {
        let s = proto();
        let mut pose = s.rest_pose();
        pose.translations[0].y -= 0.1;
        let r = check_pose(
            &s,
            &pose,
            &LimitTable::humanoid(),
            &PlausibilitySettings::default(),
        );
        let toe = s.find("LeftToeBase").unwrap();
        assert!(
            r.joints[toe]
                .issues
                .iter()
                .any(|i| matches!(i, Issue::BelowGround { .. }))
        );
        pose.translations[0].y += 0.5;
        let r = check_pose(
            &s,
            &pose,
            &LimitTable::humanoid(),
            &PlausibilitySettings::default(),
        );
        assert_eq!(r.contacts, 0);
        assert!(!r.balanced);
    }

    #[test]
    fn a_sudden_snap_between_keys_is_too_fast() {
        let s = proto();
        let elbow = s.find("LeftForeArm").unwrap();
        let mut bent = s.rest_pose();
        bent.rotations[elbow] = Quat::from_rotation_y(-2.0);
        let clip = PoseClip {
            frame_time: 1.0 / 120.0,
            poses: vec![s.rest_pose(), bent.clone(), bent],
        };
        let reports = check_clip(
            &s,
            &clip,
            &LimitTable::humanoid(),
            &PlausibilitySettings::default(),
        );
        let flagged = |r: &Report| {
            r.joints[elbow]
                .issues
                .iter()
                .any(|i| matches!(i, Issue::Speed { .. }))
        };
        assert!(flagged(&reports[0]) && flagged(&reports[1]));
        assert!(reports[1].joints[elbow].acceleration > 1e4);
    }
}
