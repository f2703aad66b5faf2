//! Data tables of the plausibility check (paper III.E): body segment parameters and per-joint
//! limits.
//!
//! * [`DE_LEVA_MALE`]: segment masses, centres of mass and radii of gyration from de Leva
//!   (1996), *Adjustments to Zatsiorsky–Seluyanov's segment inertia parameters*, J. Biomech.
//!   29(9):1223–1230, Table 4 (male), mapped onto the canonical (CMU) joint names.
//! * [`HUMANOID_TABLE`]: range of motion, torque, speed and acceleration limits per joint as
//!   plain text, read by [`LimitTable::parse`], so a project can ship and tune its own.
//!
//! The ranges are relative to the rest pose of the [prototype](super::prototype) (its
//! anatomical neutral). They started from anatomy and were widened until real mocap (the
//! corpus clips retargeted onto the prototype) passes: fixed published tables misfire on
//! real data (IsshikiHugh/HSMR#51). The torque limits are order-of-magnitude peak joint
//! strengths of an adult; speeds and accelerations bound what mocap of fast actions shows.

use glam::Vec3;
use thiserror::Error;

use super::euler::EulerOrder;
use super::pose_edit::JointLimit;

/// One body segment of an anthropometric table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Canonical joint at the segment's proximal end (the joint that moves it).
    pub joint: &'static str,
    /// Canonical joint at its distal end.
    pub distal: &'static str,
    /// Fraction of body mass.
    pub mass: f32,
    /// Centre of mass as a fraction of the length from `joint` to `distal`.
    pub com: f32,
    /// Radii of gyration (sagittal, transverse, longitudinal) as fractions of the length.
    pub gyration: [f32; 3],
}

const fn seg(
    joint: &'static str,
    distal: &'static str,
    mass: f32,
    com: f32,
    gyration: [f32; 3],
) -> Segment {
    Segment {
        joint,
        distal,
        mass,
        com,
        gyration,
    }
}

/// de Leva (1996) Table 4, male, mapped onto the canonical (CMU) layout. The head segment
/// (vertex–C7 in the paper) spans `Head`–`Head_End`; the lower, middle and upper trunk go on
/// `Hips`, `LowerBack` and `Spine`; the foot (heel–toe tip) spans ankle–ball.
pub const DE_LEVA_MALE: [Segment; 16] = [
    seg("Head", "Head_End", 0.0694, 0.5002, [0.303, 0.315, 0.261]),
    seg("Spine", "Spine1", 0.1596, 0.5066, [0.505, 0.320, 0.465]),
    seg("LowerBack", "Spine", 0.1633, 0.5498, [0.482, 0.383, 0.468]),
    seg("Hips", "Spine", 0.1117, 0.0, [0.615, 0.551, 0.587]),
    seg(
        "LeftArm",
        "LeftForeArm",
        0.0271,
        0.5772,
        [0.285, 0.269, 0.158],
    ),
    seg(
        "LeftForeArm",
        "LeftHand",
        0.0162,
        0.4574,
        [0.276, 0.265, 0.121],
    ),
    seg(
        "LeftHand",
        "LFingers",
        0.0061,
        0.7900,
        [0.628, 0.513, 0.401],
    ),
    seg(
        "RightArm",
        "RightForeArm",
        0.0271,
        0.5772,
        [0.285, 0.269, 0.158],
    ),
    seg(
        "RightForeArm",
        "RightHand",
        0.0162,
        0.4574,
        [0.276, 0.265, 0.121],
    ),
    seg(
        "RightHand",
        "RFingers",
        0.0061,
        0.7900,
        [0.628, 0.513, 0.401],
    ),
    seg(
        "LeftUpLeg",
        "LeftLeg",
        0.1416,
        0.4095,
        [0.329, 0.329, 0.149],
    ),
    seg("LeftLeg", "LeftFoot", 0.0433, 0.4459, [0.255, 0.249, 0.103]),
    seg(
        "LeftFoot",
        "LeftToeBase",
        0.0137,
        0.4415,
        [0.257, 0.245, 0.124],
    ),
    seg(
        "RightUpLeg",
        "RightLeg",
        0.1416,
        0.4095,
        [0.329, 0.329, 0.149],
    ),
    seg(
        "RightLeg",
        "RightFoot",
        0.0433,
        0.4459,
        [0.255, 0.249, 0.103],
    ),
    seg(
        "RightFoot",
        "RightToeBase",
        0.0137,
        0.4415,
        [0.257, 0.245, 0.124],
    ),
];

/// The default limit table. Columns: canonical joint, Euler order (`-`: no range limit), three
/// minimum and three maximum angles in degrees (in the order's angle order), maximum torque
/// in N·m for a 75 kg adult (`-`: none), maximum speed (rad/s), maximum acceleration (rad/s²).
pub const HUMANOID_TABLE: &str = "\
# joint        order  min1  min2  min3  max1 max2 max3  torque speed accel
Hips           -      0 0 0     0 0 0        -     40  3000
LHipJoint      -      0 0 0     0 0 0      350     40  3000
RHipJoint      -      0 0 0     0 0 0      350     40  3000
LowerBack      XZY   -40  -45  -50   70   45   50   400    40  3000
Spine          XZY   -40  -45  -50   70   45   50   400    40  3000
Spine1         XZY   -40  -45  -50   70   45   50   250    40  3000
Neck           XZY   -60  -60  -70   70   60   70    60    40  3000
Neck1          XZY   -60  -60  -70   70   60   70    60    40  3000
Head           XZY   -80  -45  -70   60   45   70    40    40  3000
LeftUpLeg      XZY  -150  -45  -60   45   70   60   300    40  3000
RightUpLeg     XZY  -150  -70  -60   45   45   60   300    40  3000
LeftLeg        XZY   -10  -35  -45  170   35   45   300    40  3000
RightLeg       XZY   -10  -35  -45  170   35   45   300    40  3000
LeftFoot       XZY   -60  -50  -50   60   50   50   250    40  3000
RightFoot      XZY   -60  -50  -50   60   50   50   250    40  3000
LeftToeBase    XZY   -90  -30  -30   60   30   30    80    60  5000
RightToeBase   XZY   -90  -30  -30   60   30   30    80    60  5000
LeftShoulder   ZXY   -50  -40  -50   50   40   50   150    40  3000
RightShoulder  ZXY   -50  -40  -50   50   40   50   150    40  3000
LeftArm        ZXY  -120 -110 -140  120  110   80   120    40  3000
RightArm       ZXY  -120 -110  -80  120  110  140   120    40  3000
LeftForeArm    ZXY   -30 -100 -165  100  100   15    90    40  3000
RightForeArm   ZXY  -100 -100  -15   30  100  165    90    40  3000
LeftHand       ZXY  -110 -100  -90  110  100   90    30    60  5000
RightHand      ZXY  -110 -100  -90  110  100   90    30    60  5000
";

/// A malformed limit table.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlausibilityError {
    /// A line of the table could not be read.
    #[error("limit table line {line}: {reason}")]
    Table {
        /// 1-based line.
        line: usize,
        /// What is wrong.
        reason: String,
    },
}

/// Limits of one joint.
#[derive(Debug, Clone, PartialEq)]
pub struct JointRule {
    /// Canonical joint name.
    pub joint: String,
    /// Range of motion relative to rest; `None` for no limit.
    pub limit: Option<JointLimit>,
    /// Maximum torque in N·m for a 75 kg body; `None` for no check.
    pub max_torque: Option<f32>,
    /// Maximum speed (rad/s).
    pub max_speed: f32,
    /// Maximum angular acceleration (rad/s²).
    pub max_acceleration: f32,
}

/// Per-joint limits keyed by canonical joint name.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitTable {
    /// The rules, in table order.
    pub rules: Vec<JointRule>,
}

impl LimitTable {
    /// The defaults of [`HUMANOID_TABLE`].
    pub fn humanoid() -> Self {
        Self::parse(HUMANOID_TABLE).unwrap_or(Self { rules: Vec::new() })
    }

    /// Reads a table in the format of [`HUMANOID_TABLE`] (`#` starts a comment line).
    ///
    /// ```
    /// use bevy_walkthrough::rig::plausibility::LimitTable;
    /// let t = LimitTable::parse("LeftLeg XZY -10 -5 -5 150 5 5 300 40 3000").unwrap();
    /// assert_eq!(t.rule("LeftLeg").unwrap().max_torque, Some(300.0));
    /// assert!(LimitTable::parse("LeftLeg XZY 1 2").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Self, PlausibilityError> {
        let mut rules = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let fields: Vec<&str> = line.split_whitespace().collect();
            if fields.is_empty() || fields[0].starts_with('#') {
                continue;
            }
            let err = |reason: String| PlausibilityError::Table {
                line: i + 1,
                reason,
            };
            if fields.len() != 11 {
                return Err(err(format!("expected 11 columns, found {}", fields.len())));
            }
            let num = |k: usize| {
                fields[k]
                    .parse::<f32>()
                    .map_err(|_| err(format!("{:?} is not a number", fields[k])))
            };
            let order = match fields[1] {
                "-" => None,
                o => Some(
                    EulerOrder::ALL
                        .into_iter()
                        .find(|e| e.name() == o)
                        .ok_or_else(|| err(format!("unknown order {o:?}")))?,
                ),
            };
            let v = |k: usize| -> Result<Vec3, PlausibilityError> {
                Ok(Vec3::new(num(k)?, num(k + 1)?, num(k + 2)?))
            };
            let limit = order
                .map(|o| Ok::<_, PlausibilityError>(JointLimit::from_degrees(o, v(2)?, v(5)?)))
                .transpose()?;
            let max_torque = if fields[8] == "-" {
                None
            } else {
                Some(num(8)?)
            };
            rules.push(JointRule {
                joint: fields[0].into(),
                limit,
                max_torque,
                max_speed: num(9)?,
                max_acceleration: num(10)?,
            });
        }
        Ok(Self { rules })
    }

    /// The rule for a canonical joint name.
    pub fn rule(&self, joint: &str) -> Option<&JointRule> {
        self.rules.iter().find(|r| r.joint == joint)
    }

    /// The rule for a canonical joint name, mutably (to tune it).
    pub fn rule_mut(&mut self, joint: &str) -> Option<&mut JointRule> {
        self.rules.iter_mut().find(|r| r.joint == joint)
    }

    /// A copy with every range widened by `degrees` on both sides.
    pub fn widened(&self, degrees: f32) -> Self {
        let mut out = self.clone();
        let d = Vec3::splat(degrees.to_radians());
        for l in out.rules.iter_mut().filter_map(|r| r.limit.as_mut()) {
            l.min -= d;
            l.max += d;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_table_parses_and_segments_sum_to_one() {
        let t = LimitTable::humanoid();
        assert_eq!(
            t.rules.len(),
            HUMANOID_TABLE
                .lines()
                .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
                .count()
        );
        let total: f32 = DE_LEVA_MALE.iter().map(|s| s.mass).sum();
        assert!((total - 1.0).abs() < 1e-3, "{total}");
    }

    #[test]
    fn bad_rows_name_their_line() {
        let err = LimitTable::parse("# comment\nKnee QQQ 0 0 0 1 1 1 - 1 1").unwrap_err();
        assert_eq!(
            err,
            PlausibilityError::Table {
                line: 2,
                reason: "unknown order \"QQQ\"".into()
            }
        );
        let wide = LimitTable::humanoid().widened(10.0);
        let (a, b) = (LimitTable::humanoid(), wide);
        let knee = |t: &LimitTable| t.rule("LeftLeg").unwrap().limit.unwrap().min.x.to_degrees();
        assert!((knee(&a) - knee(&b) - 10.0).abs() < 1e-4);
    }
}
