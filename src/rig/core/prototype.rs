//! Procedural humanoid prototypes (paper III.D): a virtual skeleton, a skinned mesh and
//! controllers, adapted by height and body proportions.
//!
//! Stages:
//! 1. **Skeleton** ([`skeleton`]): the 31-joint CMU layout of `01_01.bvh` plus its seven End
//!    Site leaves, in the same order and with the same names as
//!    [`to_rig`](super::bvh::convert::to_rig) gives for that file, so CMU clips need no name
//!    map. Rest pose: T-pose, Y up, facing +Z, the character's left on +X, soles at y = 0,
//!    every rest rotation the identity (the neutral that the plausibility limits assume).
//!    Segment lengths are fractions of the height after Drillis & Contini (1966), as
//!    tabulated by Winter, *Biomechanics and Motor Control of Human Movement*: thigh 0.245 H,
//!    shank 0.246 H, ankle height 0.039 H, upper arm 0.186 H, forearm 0.146 H, hand 0.108 H.
//! 2. **Skin** ([`build`]): closed tubes swept along joint chains (torso, neck, head, arms,
//!    hands, thumbs, legs, feet) with elliptical cross sections whose radii ease smoothly
//!    between knots, hemispherical caps, per-vertex normals from the surface's tangents, and
//!    up to two influences per vertex, blended over a zone around each joint.
//! 3. **Controllers**: named handles for the root, spine, head and each limb.
//!
//! Every [`Proportions`] value gives a character with the same joint layout, so clips
//! retarget onto it with [`Retargeter`](super::retarget::Retargeter) (root motion scales
//! with leg length).

use crate::mesh::core::MeshData;
use glam::{Mat4, Vec2, Vec3};
use thiserror::Error;

use super::skeleton::{Controller, ControllerTarget, Joint, JointTransform, Skeleton, Skin};
use super::tube::{At, Knot, Tube, sweep};

/// Height and body proportions of a prototype. Multipliers are relative to the default body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proportions {
    /// Standing height in metres at default proportions.
    pub height: f32,
    /// Multiplier on thigh and shank length.
    pub leg_length: f32,
    /// Multiplier on upper arm, forearm and hand length.
    pub arm_length: f32,
    /// Multiplier on the pelvis-to-neck length.
    pub torso_length: f32,
    /// Multiplier on the distance between the shoulder joints (and the chest width).
    pub shoulder_width: f32,
    /// Multiplier on the distance between the hip joints (and the pelvis width).
    pub hip_width: f32,
    /// Multiplier on the head's height and radii.
    pub head_size: f32,
    /// Multiplier on every limb and torso radius.
    pub girth: f32,
}

impl Default for Proportions {
    fn default() -> Self {
        Self {
            height: 1.75,
            leg_length: 1.0,
            arm_length: 1.0,
            torso_length: 1.0,
            shoulder_width: 1.0,
            hip_width: 1.0,
            head_size: 1.0,
            girth: 1.0,
        }
    }
}

/// Invalid prototype parameters.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PrototypeError {
    /// A parameter outside its range.
    #[error("{name} = {value} is outside {min}..={max}")]
    OutOfRange {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f32,
        /// Smallest allowed.
        min: f32,
        /// Largest allowed.
        max: f32,
    },
}

impl Proportions {
    /// Checks every parameter: height in 0.3..=3 m, multipliers in 0.25..=4.
    ///
    /// ```
    /// use bevy_walkthrough::rig::prototype::Proportions;
    /// assert!(Proportions::default().validate().is_ok());
    /// assert!(Proportions { head_size: 0.0, ..Default::default() }.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<(), PrototypeError> {
        let check = |name, value: f32, min, max| {
            if value.is_finite() && (min..=max).contains(&value) {
                Ok(())
            } else {
                Err(PrototypeError::OutOfRange {
                    name,
                    value,
                    min,
                    max,
                })
            }
        };
        check("height", self.height, 0.3, 3.0)?;
        for (name, v) in [
            ("leg_length", self.leg_length),
            ("arm_length", self.arm_length),
            ("torso_length", self.torso_length),
            ("shoulder_width", self.shoulder_width),
            ("hip_width", self.hip_width),
            ("head_size", self.head_size),
            ("girth", self.girth),
        ] {
            check(name, v, 0.25, 4.0)?;
        }
        Ok(())
    }
}

/// A complete prototype character.
#[derive(Debug, Clone, PartialEq)]
pub struct Prototype {
    /// The proportions it was built from.
    pub proportions: Proportions,
    /// The skeleton (CMU layout).
    pub skeleton: Skeleton,
    /// The skinned mesh: positions, normals, UVs (u around each tube, v along it), up to
    /// four joint influences per vertex summing to one, outward counter-clockwise triangles.
    pub mesh: MeshData,
    /// Inverse bind matrices (bound at rest).
    pub inverse_bind: Vec<Mat4>,
    /// Named handles.
    pub controllers: Vec<Controller>,
}

impl Prototype {
    /// The skin (inverse binds plus the mesh's influences).
    pub fn skin(&self) -> Skin {
        Skin {
            inverse_bind: self.inverse_bind.clone(),
            joints: self.mesh.joint_indices.clone(),
            weights: self
                .mesh
                .joint_weights
                .iter()
                .map(|w| w.to_array())
                .collect(),
        }
    }
}

/// Joint names of the layout, in order; parents follow in [`PARENTS`].
pub const JOINT_NAMES: [&str; 38] = [
    "Hips",
    "LHipJoint",
    "LeftUpLeg",
    "LeftLeg",
    "LeftFoot",
    "LeftToeBase",
    "LeftToeBase_End",
    "RHipJoint",
    "RightUpLeg",
    "RightLeg",
    "RightFoot",
    "RightToeBase",
    "RightToeBase_End",
    "LowerBack",
    "Spine",
    "Spine1",
    "Neck",
    "Neck1",
    "Head",
    "Head_End",
    "LeftShoulder",
    "LeftArm",
    "LeftForeArm",
    "LeftHand",
    "LeftFingerBase",
    "LFingers",
    "LFingers_End",
    "LThumb",
    "LThumb_End",
    "RightShoulder",
    "RightArm",
    "RightForeArm",
    "RightHand",
    "RightFingerBase",
    "RFingers",
    "RFingers_End",
    "RThumb",
    "RThumb_End",
];

/// Parent index of each joint in [`JOINT_NAMES`] (`usize::MAX` for the root).
pub const PARENTS: [usize; 38] = [
    usize::MAX,
    0,
    1,
    2,
    3,
    4,
    5,
    0,
    7,
    8,
    9,
    10,
    11,
    0,
    13,
    14,
    15,
    16,
    17,
    18,
    15,
    20,
    21,
    22,
    23,
    24,
    25,
    23,
    27,
    15,
    29,
    30,
    31,
    32,
    33,
    34,
    32,
    36,
];

/// Rest offsets (parent space) of the left side and the centre, in units of height.
fn rest_offsets(p: &Proportions) -> [Vec3; 38] {
    let h = p.height;
    let (leg, arm, torso, head) = (p.leg_length, p.arm_length, p.torso_length, p.head_size);
    let hand = 0.108 * arm;
    let hip = Vec3::new(0.05 * p.hip_width, -0.045, 0.0);
    let shoulder = Vec3::new(0.11 * p.shoulder_width, 0.044, 0.0);
    let root_y = 0.039 + 0.246 * leg + 0.245 * leg + 0.045;
    let mirror = |v: Vec3| Vec3::new(-v.x, v.y, v.z);
    let leg_chain = [
        Vec3::ZERO,
        hip,
        Vec3::new(0.0, -0.245 * leg, 0.0),
        Vec3::new(0.0, -0.246 * leg, 0.0),
        Vec3::new(0.0, -0.024, 0.08),
        Vec3::new(0.0, 0.0, 0.037),
    ];
    let arm_chain = [
        Vec3::ZERO,
        shoulder,
        Vec3::new(0.186 * arm, 0.0, 0.0),
        Vec3::new(0.146 * arm, 0.0, 0.0),
        Vec3::new(0.4 * hand, 0.0, 0.0),
        Vec3::new(0.25 * hand, 0.0, 0.0),
        Vec3::new(0.35 * hand, 0.0, 0.0),
        Vec3::new(0.12 * hand, 0.0, 0.12 * hand),
        Vec3::new(0.2 * hand, 0.0, 0.2 * hand),
    ];
    let mut o = [Vec3::ZERO; 38];
    o[0] = Vec3::new(0.0, root_y, 0.0);
    for k in 0..6 {
        o[1 + k] = leg_chain[k];
        o[7 + k] = mirror(leg_chain[k]);
    }
    o[14] = Vec3::new(0.0, 0.1 * torso, 0.0);
    o[15] = Vec3::new(0.0, 0.1 * torso, 0.0);
    o[17] = Vec3::new(0.0, 0.045, 0.0);
    o[18] = Vec3::new(0.0, 0.045, 0.0);
    o[19] = Vec3::new(0.0, 0.136 * head, 0.0);
    for k in 0..9 {
        o[20 + k] = arm_chain[k];
        o[29 + k] = mirror(arm_chain[k]);
    }
    o.map(|v| v * h)
}

/// The prototype skeleton for `proportions` (not validated; see [`build`]).
///
/// ```
/// use bevy_walkthrough::rig::prototype::{skeleton, Proportions};
/// let s = skeleton(&Proportions::default());
/// assert_eq!(s.len(), 38);
/// let top = s.model_positions(&s.rest_pose())[s.find("Head_End").unwrap()];
/// assert!((top.y - 1.75).abs() < 0.01);
/// ```
pub fn skeleton(proportions: &Proportions) -> Skeleton {
    let offsets = rest_offsets(proportions);
    let joints = (0..38)
        .map(|j| {
            let parent = (PARENTS[j] != usize::MAX).then_some(PARENTS[j]);
            Joint::new(
                JOINT_NAMES[j],
                parent,
                JointTransform::from_translation(offsets[j]),
            )
        })
        .collect();
    Skeleton::new(joints).unwrap_or_else(|_| unreachable!("the fixed layout is a tree"))
}

/// Named handles: root, spine, head, and each limb as a chain plus its end joint.
pub fn controllers(skeleton: &Skeleton) -> Vec<Controller> {
    let j = |n: &str| skeleton.find(n).unwrap_or(0);
    let chain = |name: &str, root: &str, tip: &str| Controller {
        name: name.into(),
        target: ControllerTarget::Chain {
            root: j(root),
            tip: j(tip),
        },
    };
    let joint = |name: &str, n: &str| Controller {
        name: name.into(),
        target: ControllerTarget::Joint(j(n)),
    };
    vec![
        joint("root", "Hips"),
        chain("spine", "LowerBack", "Spine1"),
        chain("neck", "Neck", "Neck1"),
        joint("head", "Head"),
        chain("left_arm", "LeftShoulder", "LeftHand"),
        chain("right_arm", "RightShoulder", "RightHand"),
        joint("left_hand", "LeftHand"),
        joint("right_hand", "RightHand"),
        chain("left_leg", "LeftUpLeg", "LeftFoot"),
        chain("right_leg", "RightUpLeg", "RightFoot"),
        joint("left_foot", "LeftFoot"),
        joint("right_foot", "RightFoot"),
    ]
}

/// Builds the skeleton, skinned mesh and controllers for `proportions`.
///
/// ```
/// use bevy_walkthrough::rig::prototype::{build, Proportions};
/// let tall = build(&Proportions { height: 1.9, leg_length: 1.2, ..Default::default() }).unwrap();
/// let short = build(&Proportions::default()).unwrap();
/// let names = |p: &bevy_walkthrough::rig::prototype::Prototype| {
///     p.skeleton.joints().iter().map(|j| (j.name.clone(), j.parent)).collect::<Vec<_>>()
/// };
/// assert_eq!(names(&tall), names(&short));
/// assert!(tall.mesh.indices.len() % 3 == 0 && !tall.mesh.positions.is_empty());
/// ```
pub fn build(proportions: &Proportions) -> Result<Prototype, PrototypeError> {
    proportions.validate()?;
    let skeleton = skeleton(proportions);
    let rest = skeleton.model_positions(&skeleton.rest_pose());
    let mut mesh = MeshData::default();
    for tube in body_tubes(proportions) {
        sweep(&tube, &rest, proportions.height, &mut mesh);
    }
    let inverse_bind = skeleton
        .model_transforms(&skeleton.rest_pose())
        .iter()
        .map(Mat4::inverse)
        .collect();
    let controllers = controllers(&skeleton);
    Ok(Prototype {
        proportions: *proportions,
        skeleton,
        mesh,
        inverse_bind,
        controllers,
    })
}

/// The body's tubes for the fixed joint layout.
fn body_tubes(p: &Proportions) -> Vec<Tube> {
    let g = p.girth;
    let k = |at, drive, r1: f32, r2: f32| Knot {
        at,
        drive,
        radii: Vec2::new(r1, r2) * g,
    };
    let (hw, sw, hs) = (p.hip_width, p.shoulder_width, p.head_size);
    let mut tubes = vec![
        Tube {
            knots: vec![
                k(
                    At::Offset(0, Vec3::new(0.0, -0.035, 0.0)),
                    0,
                    0.085 * hw,
                    0.06,
                ),
                k(At::Joint(0), 0, 0.095 * hw, 0.065),
                k(At::Lerp(0, 14, 0.45), 13, 0.08, 0.055),
                k(At::Joint(14), 14, 0.09 * sw, 0.06),
                k(At::Lerp(14, 15, 0.55), 14, 0.1 * sw, 0.062),
                k(At::Joint(15), 15, 0.095 * sw, 0.055),
            ],
            reference: Vec3::X,
            caps: (0.05, 0.035),
        },
        Tube {
            knots: vec![
                k(At::Joint(16), 16, 0.03, 0.03),
                k(At::Joint(17), 17, 0.026, 0.026),
                k(At::Joint(18), 18, 0.027, 0.027),
            ],
            reference: Vec3::X,
            caps: (0.01, 0.01),
        },
        Tube {
            knots: vec![
                k(
                    At::Offset(18, Vec3::new(0.0, -0.01, 0.012)),
                    18,
                    0.042 * hs,
                    0.045 * hs,
                ),
                k(At::Lerp(18, 19, 0.4), 18, 0.058 * hs, 0.063 * hs),
                k(At::Lerp(18, 19, 0.75), 18, 0.052 * hs, 0.056 * hs),
            ],
            reference: Vec3::X,
            caps: (0.03 * hs, 0.034 * hs),
        },
    ];
    for side in [0usize, 9] {
        let a = |i: usize| 20 + side + i;
        tubes.push(Tube {
            knots: vec![
                k(At::Lerp(a(0), a(1), 0.55), a(0), 0.034, 0.036),
                k(At::Joint(a(1)), a(1), 0.032, 0.034),
                k(At::Lerp(a(1), a(2), 0.45), a(1), 0.028, 0.029),
                k(At::Joint(a(2)), a(2), 0.021, 0.022),
                k(At::Lerp(a(2), a(3), 0.35), a(2), 0.024, 0.024),
                k(At::Joint(a(3)), a(3), 0.015, 0.019),
            ],
            reference: Vec3::Y,
            caps: (0.015, 0.012),
        });
        tubes.push(Tube {
            knots: vec![
                k(At::Lerp(a(3), a(4), 0.3), a(3), 0.012, 0.024),
                k(At::Joint(a(5)), a(5), 0.01, 0.023),
                k(At::Joint(a(6)), a(5), 0.007, 0.018),
            ],
            reference: Vec3::Y,
            caps: (0.02, 0.012),
        });
        tubes.push(Tube {
            knots: vec![
                k(At::Joint(a(7)), a(7), 0.007, 0.007),
                k(At::Joint(a(8)), a(7), 0.006, 0.006),
            ],
            reference: Vec3::Y,
            caps: (0.004, 0.005),
        });
    }
    for side in [0usize, 6] {
        let l = |i: usize| 1 + side + i;
        tubes.push(Tube {
            knots: vec![
                k(At::Joint(l(1)), l(1), 0.058 * hw.sqrt(), 0.06),
                k(At::Lerp(l(1), l(2), 0.45), l(1), 0.047, 0.05),
                k(At::Joint(l(2)), l(2), 0.035, 0.036),
                k(At::Lerp(l(2), l(3), 0.3), l(2), 0.037, 0.041),
                k(At::Joint(l(3)), l(3), 0.022, 0.024),
            ],
            reference: Vec3::X,
            caps: (0.04, 0.015),
        });
        tubes.push(Tube {
            knots: vec![
                k(
                    At::Offset(l(3), Vec3::new(0.0, -0.02, -0.035)),
                    l(3),
                    0.022,
                    0.017,
                ),
                k(
                    At::Offset(l(3), Vec3::new(0.0, -0.016, 0.03)),
                    l(3),
                    0.028,
                    0.016,
                ),
                k(
                    At::Offset(l(4), Vec3::new(0.0, -0.001, 0.0)),
                    l(4),
                    0.029,
                    0.012,
                ),
                k(
                    At::Offset(l(5), Vec3::new(0.0, -0.002, -0.004)),
                    l(4),
                    0.02,
                    0.009,
                ),
            ],
            reference: Vec3::X,
            caps: (0.015, 0.01),
        });
    }
    tubes
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    #[test]
    fn layout_matches_the_parent_table_and_stands_on_the_ground() {
        let s = skeleton(&Proportions::default());
        for (j, joint) in s.joints().iter().enumerate() {
            assert_eq!(joint.name, JOINT_NAMES[j]);
            assert_eq!(
                joint.parent,
                (PARENTS[j] != usize::MAX).then_some(PARENTS[j])
            );
        }
        let p = s.model_positions(&s.rest_pose());
        let lowest = p.iter().map(|v| v.y).fold(f32::MAX, f32::min);
        assert!(
            lowest > 0.0 && lowest < 0.05,
            "toes just above the sole: {lowest}"
        );
        assert!((p[4].y - 0.039 * 1.75).abs() < 1e-5, "ankle height");
        assert!(p[2].x > 0.0 && p[21].x > 0.0, "left side is +X");
    }

    #[test]
    fn proportions_change_lengths_not_layout() {
        let base = skeleton(&Proportions::default());
        let long = skeleton(&Proportions {
            leg_length: 1.3,
            arm_length: 0.8,
            ..Default::default()
        });
        let (lb, ll) = (base.bone_lengths(), long.bone_lengths());
        assert!((ll[3] / lb[3] - 1.3).abs() < 1e-5, "thigh");
        assert!((ll[22] / lb[22] - 0.8).abs() < 1e-5, "upper arm");
        assert_eq!(lb[17], ll[17], "neck unchanged");
    }

    #[test]
    fn mesh_is_closed_weighted_and_outward() {
        let proto = build(&Proportions::default()).unwrap();
        let m = &proto.mesh;
        let n = m.positions.len();
        assert!(n > 1000);
        assert_eq!(
            (
                m.normals.len(),
                m.uvs.len(),
                m.joint_indices.len(),
                m.joint_weights.len()
            ),
            (n, n, n, n)
        );
        assert!(m.indices.iter().all(|&i| (i as usize) < n));
        for (w, j) in m.joint_weights.iter().zip(&m.joint_indices) {
            assert!((w.element_sum() - 1.0).abs() < 1e-5);
            assert!(j.iter().all(|&j| (j as usize) < proto.skeleton.len()));
        }
        // Signed volume of the closed tubes is positive (outward winding) and plausible.
        let volume: f32 = m
            .indices
            .chunks(3)
            .map(|t| {
                let p = |i: u32| m.positions[i as usize];
                p(t[0]).dot(p(t[1]).cross(p(t[2]))) / 6.0
            })
            .sum();
        assert!(volume > 0.03 && volume < 0.15, "body volume {volume} m³");
        assert!(m.normals.iter().all(|v| (v.length() - 1.0).abs() < 1e-4));
    }

    #[test]
    fn skinning_follows_a_bent_elbow() {
        let proto = build(&Proportions::default()).unwrap();
        let s = &proto.skeleton;
        let mut pose = s.rest_pose();
        pose.rotations[22] = Quat::from_rotation_y(-std::f32::consts::FRAC_PI_2);
        let skin = proto.skin();
        let m = skin.joint_matrices(&s.model_transforms(&pose));
        let bind: Vec<Vec3> = proto.mesh.positions.clone();
        let posed = skin.deform(&bind, &m);
        let hand = s.model_positions(&pose)[23];
        // Vertices bound only to the forearm moved with it; those near the hand stay near it.
        let fore: Vec<usize> = (0..bind.len())
            .filter(|&v| {
                proto.mesh.joint_indices[v][0] == 22 && proto.mesh.joint_weights[v][0] == 1.0
            })
            .collect();
        assert!(!fore.is_empty());
        assert!(fore.iter().all(|&v| posed[v].z > bind[v].z - 0.05));
        let near_hand = fore
            .iter()
            .map(|&v| posed[v].distance(hand))
            .fold(f32::MAX, f32::min);
        assert!(near_hand < 0.05, "{near_hand}");
    }
}
