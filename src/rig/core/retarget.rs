//! Retargeting clips between skeletons (paper III.D: a target character keeps the prototype's
//! action library; Bevy has no retargeting: Bevy issue 15612).
//!
//! Stages:
//! 1. **Joint map** ([`BoneMap::auto`]): each skeleton's joints get canonical CMU names
//!    (which the [prototype](super::prototype) uses) from their humanoid shape
//!    ([`humanoid::analyse`]), confirmed by names, and joints with equal canonical names pair
//!    up. Joints the shape does not place (fingers, thumbs) and skeletons that are not
//!    humanoid use names: the convention is detected ([`NameConvention`]: CMU/cgspeed as in
//!    `01_01.bvh`, Mixamo, or the Biovision "Collar" names of `Boxing_Toes.bvh`) and the
//!    names mapped. Note that `LeftShoulder` is the clavicle for CMU and Mixamo but the upper
//!    arm for "Collar" files, which is why conventions are detected per skeleton.
//! 2. **Rest alignment** (optional, on by default): for each mapped target joint, the
//!    rotation `C` that turns its rest bone direction (towards its first mapped descendant at
//!    non-zero distance) onto the source's. This absorbs T-pose/A-pose and splayed-leg rest
//!    differences. Directions within `align_threshold` (15°) of each other get `C = 1` (so a
//!    foot keeps standing flat when only its height-to-length ratio differs); joints without
//!    a direction inherit their nearest mapped ancestor's `C`; roots keep `C = 1` (both
//!    skeletons must face the same way, Y up).
//! 3. **Rotations**: model-space deltas relative to rest carry over,
//!    `W_t = (W_s · W_s,rest⁻¹) · C · W_t,rest`; unmapped target joints keep their rest local
//!    rotation; locals follow as `W_parent⁻¹ · W`.
//! 4. **Root motion**: the midpoint of the target's hip joints goes to the source's, scaled by
//!    `s = target leg length / source leg length` (thigh + shin; falls back to rest heights);
//!    the root follows. Matching the hip joints rather than the roots matters because rigs
//!    place the root differently above the hips (the prototype 0.045 H, `Boxing_Toes` level
//!    with them). A target joint without a canonical name of its own takes the canonical name
//!    of the source joint mapped onto it ([`mapped_canonical_names`]), so explicit maps onto
//!    rigs with arbitrary names measure legs and hips too. Without hip joints the roots are
//!    matched. A longer-legged character
//!    thus takes longer strides and keeps its feet on the ground. Both model spaces are assumed
//!    to have the ground at y = 0. Target bone lengths stay the target's own (only rotations
//!    transfer).

use glam::{Quat, Vec3};

use super::humanoid;
use super::prototype::JOINT_NAMES;
use super::skeleton::{Pose, PoseClip, Skeleton};

/// A family of joint names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NameConvention {
    /// CMU / cgspeed BVH names (`LHipJoint`, `LeftUpLeg`, `LowerBack`, `Spine1`, `LThumb`): canonical.
    Cmu,
    /// Mixamo names, with or without a `mixamorig:` prefix (`Spine2`, `HeadTop_End`).
    Mixamo,
    /// Biovision/MotionBuilder names (`LeftCollar`, `LeftShoulder` = upper arm, `LeftKnee`).
    Collar,
}

/// (Mixamo name, canonical name) pairs; left side only, right side is derived.
const MIXAMO: &[(&str, &str)] = &[
    ("Hips", "Hips"),
    ("Spine", "LowerBack"),
    ("Spine1", "Spine"),
    ("Spine2", "Spine1"),
    ("Neck", "Neck"),
    ("Head", "Head"),
    ("HeadTop_End", "Head_End"),
    ("LeftShoulder", "LeftShoulder"),
    ("LeftArm", "LeftArm"),
    ("LeftForeArm", "LeftForeArm"),
    ("LeftHand", "LeftHand"),
    ("LeftHandMiddle1", "LeftFingerBase"),
    ("LeftHandMiddle2", "LFingers"),
    ("LeftHandThumb1", "LThumb"),
    ("LeftUpLeg", "LeftUpLeg"),
    ("LeftLeg", "LeftLeg"),
    ("LeftFoot", "LeftFoot"),
    ("LeftToeBase", "LeftToeBase"),
    ("LeftToe_End", "LeftToeBase_End"),
];

/// (Collar-convention name, canonical name) pairs; left side only.
const COLLAR: &[(&str, &str)] = &[
    ("Hips", "Hips"),
    ("Ab", "LowerBack"),
    ("Chest", "Spine"),
    ("Chest2", "Spine1"),
    ("Neck", "Neck"),
    ("Head", "Head"),
    ("Head_End", "Head_End"),
    ("LeftCollar", "LeftShoulder"),
    ("LeftShoulder", "LeftArm"),
    ("LeftElbow", "LeftForeArm"),
    ("LeftWrist", "LeftHand"),
    ("LeftHip", "LeftUpLeg"),
    ("LeftKnee", "LeftLeg"),
    ("LeftAnkle", "LeftFoot"),
    ("LeftToes", "LeftToeBase"),
    ("LeftToes_End", "LeftToeBase_End"),
    ("LeftAnkle_End", "LeftToeBase_End"),
    ("LeftWrist_End", "LFingers_End"),
];

/// The canonical (CMU) joint names, as the prototype uses them.
pub const CANONICAL: &[&str] = &JOINT_NAMES;

/// A name without a namespace prefix such as `mixamorig:` or `Armature|`.
fn strip_prefix(name: &str) -> &str {
    name.rsplit([':', '|']).next().unwrap_or(name)
}

/// Guesses a skeleton's naming convention from its joint names: any of `LeftCollar`,
/// `LeftElbow`, `LeftWrist`, `LeftHip`, `LeftKnee`, `LeftAnkle` (either side), `Chest` or
/// `Ab` means "Collar"; a `mixamorig` prefix, `Spine2` or `HeadTop_End` means Mixamo; else CMU.
///
/// ```
/// use bevy_walkthrough::rig::retarget::{detect_convention, NameConvention};
/// assert_eq!(detect_convention(&["Hips", "LeftCollar", "LeftShoulder"]), NameConvention::Collar);
/// assert_eq!(detect_convention(&["mixamorig:Hips", "mixamorig:Spine2"]), NameConvention::Mixamo);
/// assert_eq!(detect_convention(&["Hips", "LHipJoint"]), NameConvention::Cmu);
/// ```
pub fn detect_convention(names: &[&str]) -> NameConvention {
    let has = |n: &str| {
        names
            .iter()
            .any(|x| strip_prefix(x).eq_ignore_ascii_case(n))
    };
    const COLLAR_ONLY: [&str; 8] = [
        "Collar", "Elbow", "Wrist", "Knee", "Ankle", "Hip", "Chest", "Ab",
    ];
    let collar = COLLAR_ONLY.iter().any(|part| {
        ["Left", "Right", ""]
            .iter()
            .any(|side| has(&format!("{side}{part}")))
    });
    if collar {
        NameConvention::Collar
    } else if names
        .iter()
        .any(|n| n.to_ascii_lowercase().starts_with("mixamorig"))
        || has("Spine2")
        || has("HeadTop_End")
    {
        NameConvention::Mixamo
    } else {
        NameConvention::Cmu
    }
}

/// The canonical name of `name` under `convention`, if it is a known humanoid joint.
///
/// ```
/// use bevy_walkthrough::rig::retarget::{canonical_name, NameConvention};
/// assert_eq!(canonical_name(NameConvention::Collar, "RightKnee"), Some("RightLeg"));
/// assert_eq!(canonical_name(NameConvention::Mixamo, "mixamorig:RightHandThumb1"), Some("RThumb"));
/// assert_eq!(canonical_name(NameConvention::Cmu, "LeftToeBase_End"), Some("LeftToeBase_End"));
/// assert_eq!(canonical_name(NameConvention::Cmu, "Tail"), None);
/// ```
pub fn canonical_name(convention: NameConvention, name: &str) -> Option<&'static str> {
    let name = strip_prefix(name);
    let table = match convention {
        NameConvention::Cmu => {
            return CANONICAL
                .iter()
                .copied()
                .find(|c| c.eq_ignore_ascii_case(name));
        }
        NameConvention::Mixamo => MIXAMO,
        NameConvention::Collar => COLLAR,
    };
    let find = |n: &str| {
        table
            .iter()
            .find(|(from, _)| from.eq_ignore_ascii_case(n))
            .map(|&(_, to)| to)
    };
    if let Some(c) = find(name) {
        return Some(c);
    }
    let left = name
        .strip_prefix("Right")
        .map(|rest| format!("Left{rest}"))?;
    let c = find(&left)?;
    CANONICAL
        .iter()
        .copied()
        .find(|k| *k == mirror_canonical(c))
}

/// The right-side canonical name of a left-side one.
fn mirror_canonical(left: &str) -> String {
    match left {
        "LFingers" | "LFingers_End" | "LThumb" | "LThumb_End" => left.replacen('L', "R", 1),
        _ => left.replacen("Left", "Right", 1),
    }
}

/// Canonical names of every joint of a skeleton: by its humanoid shape, confirmed by names,
/// and by names alone where the shape says nothing ([`humanoid::analyse`]).
pub fn canonical_names(skeleton: &Skeleton) -> Vec<Option<&'static str>> {
    humanoid::analyse(skeleton).canonical()
}

/// Which source joint drives each target joint.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BoneMap {
    source_of: Vec<Option<usize>>,
}

impl BoneMap {
    /// Pairs joints by canonical names, falling back to equal names for unknown joints.
    ///
    /// ```
    /// use bevy_walkthrough::rig::retarget::BoneMap;
    /// use bevy_walkthrough::rig::skeleton::{Joint, JointTransform, Skeleton};
    /// let j = |n: &str, p| Joint::new(n, p, JointTransform::IDENTITY);
    /// let collar = Skeleton::new(vec![j("Hips", None), j("LeftHip", Some(0)), j("LeftKnee", Some(1))]).unwrap();
    /// let cmu = Skeleton::new(vec![j("Hips", None), j("LeftUpLeg", Some(0)), j("LeftLeg", Some(1))]).unwrap();
    /// let map = BoneMap::auto(&collar, &cmu);
    /// assert_eq!(map.source_of(2), Some(2));
    /// ```
    pub fn auto(source: &Skeleton, target: &Skeleton) -> Self {
        let (cs, ct) = (canonical_names(source), canonical_names(target));
        let source_of = (0..target.len())
            .map(|t| match ct[t] {
                Some(c) => cs.iter().position(|&s| s == Some(c)),
                None => source
                    .find(&target.joints()[t].name)
                    .filter(|&s| cs[s].is_none()),
            })
            .collect();
        Self { source_of }
    }

    /// Pairs joints by explicit `(source name, target name)` pairs; unknown names are skipped.
    pub fn from_names(source: &Skeleton, target: &Skeleton, pairs: &[(&str, &str)]) -> Self {
        let mut source_of = vec![None; target.len()];
        for (s, t) in pairs {
            if let (Some(s), Some(t)) = (source.find(s), target.find(t)) {
                source_of[t] = Some(s);
            }
        }
        Self { source_of }
    }

    /// The source joint driving target joint `target`.
    pub fn source_of(&self, target: usize) -> Option<usize> {
        self.source_of.get(target).copied().flatten()
    }

    /// Number of mapped target joints.
    pub fn mapped(&self) -> usize {
        self.source_of.iter().flatten().count()
    }
}

/// How to retarget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RetargetOptions {
    /// Root-motion scale; `None` uses the leg-length ratio.
    pub root_scale: Option<f32>,
    /// Align rest bone directions (stage 2).
    pub align_rest: bool,
    /// Rest directions closer than this (radians) count as the same pose: the difference is
    /// bone geometry (a foot's height against its length), not a T- against an A-pose.
    pub align_threshold: f32,
    /// Carry the root translation over (scaled); otherwise the target root stays at rest.
    pub root_motion: bool,
}

impl Default for RetargetOptions {
    fn default() -> Self {
        Self {
            root_scale: None,
            align_rest: true,
            align_threshold: 15f32.to_radians(),
            root_motion: true,
        }
    }
}

/// A prepared source → target retargeting.
#[derive(Debug, Clone)]
pub struct Retargeter {
    source: Skeleton,
    target: Skeleton,
    map: BoneMap,
    source_rest: Vec<Quat>,
    target_rest: Vec<Quat>,
    correction: Vec<Quat>,
    root: Option<(usize, usize)>,
    pelvis: Option<PelvisPoints>,
    scale: f32,
    options: RetargetOptions,
}

impl Retargeter {
    /// Prepares retargeting from `source` to `target` with `map`.
    pub fn new(
        source: &Skeleton,
        target: &Skeleton,
        map: BoneMap,
        options: RetargetOptions,
    ) -> Self {
        let (sp, tp) = (source.rest_pose(), target.rest_pose());
        let source_rest = source.model_rotations(&sp);
        let target_rest = target.model_rotations(&tp);
        let correction = if options.align_rest {
            rest_corrections(source, target, &map, options.align_threshold)
        } else {
            vec![Quat::IDENTITY; target.len()]
        };
        let root = target
            .evaluation_order()
            .iter()
            .find_map(|&t| map.source_of(t).map(|s| (s, t)));
        let scale = options
            .root_scale
            .unwrap_or_else(|| auto_scale(source, target, &map));
        let pelvis = PelvisPoints::find(source, target, &map);
        let (source, target) = (source.clone(), target.clone());
        Self {
            source,
            target,
            map,
            source_rest,
            target_rest,
            correction,
            root,
            pelvis,
            scale,
            options,
        }
    }

    /// The root-motion scale in use.
    pub fn root_scale(&self) -> f32 {
        self.scale
    }

    /// The target pose for a source pose.
    pub fn pose(&self, source_pose: &Pose) -> Pose {
        let ws = self.source.model_rotations(source_pose);
        let mut pose = self.target.rest_pose();
        let mut wt = vec![Quat::IDENTITY; self.target.len()];
        for &t in self.target.evaluation_order() {
            let parent = self.target.parent(t).map_or(Quat::IDENTITY, |p| wt[p]);
            wt[t] = match self.map.source_of(t) {
                Some(s) => (ws[s]
                    * self.source_rest[s].inverse()
                    * self.correction[t]
                    * self.target_rest[t])
                    .normalize(),
                None => (parent * self.target.joints()[t].rest.rotation).normalize(),
            };
            pose.rotations[t] = (parent.inverse() * wt[t]).normalize();
        }
        if let (Some((s, t)), true) = (self.root, self.options.root_motion) {
            self.place_root(source_pose, s, t, &mut pose);
        }
        pose
    }

    /// Moves the target root so that its pelvis point lands on the source's, scaled.
    fn place_root(&self, source_pose: &Pose, s: usize, t: usize, pose: &mut Pose) {
        let source_at = self.source.model_positions(source_pose);
        let wanted = self
            .pelvis
            .map_or(source_at[s], |p| p.source.point(&source_at))
            * self.scale;
        let target_at = self.target.model_positions(pose);
        let current = self
            .pelvis
            .map_or(target_at[t], |p| p.target.point(&target_at));
        let root_now = target_at[t] + (wanted - current);
        let parent = self
            .target
            .parent(t)
            .map(|p| self.target.model_transforms(pose)[p]);
        pose.translations[t] = parent.map_or(root_now, |m| m.inverse().transform_point3(root_now));
    }

    /// Retargets every pose of a clip.
    pub fn clip(&self, clip: &PoseClip) -> PoseClip {
        PoseClip {
            frame_time: clip.frame_time,
            poses: clip.poses.iter().map(|p| self.pose(p)).collect(),
        }
    }
}

/// The midpoint of two joints (the hip joint centres).
#[derive(Debug, Clone, Copy)]
struct Midpoint(usize, usize);

impl Midpoint {
    fn point(&self, positions: &[Vec3]) -> Vec3 {
        (positions[self.0] + positions[self.1]) * 0.5
    }
}

/// The hip-joint midpoints of both skeletons, when both have canonical hip joints.
#[derive(Debug, Clone, Copy)]
struct PelvisPoints {
    source: Midpoint,
    target: Midpoint,
}

impl PelvisPoints {
    fn find(source: &Skeleton, target: &Skeleton, map: &BoneMap) -> Option<Self> {
        let hips = |names: &[Option<&'static str>]| {
            let find = |c: &str| names.iter().position(|&n| n == Some(c));
            Some(Midpoint(find("LeftUpLeg")?, find("RightUpLeg")?))
        };
        Some(Self {
            source: hips(&canonical_names(source))?,
            target: hips(&mapped_canonical_names(source, target, map))?,
        })
    }
}

/// Canonical names of the target's joints: their own, else those of the source joints mapped
/// onto them (so an explicit map lets a rig with arbitrary names be measured like a humanoid).
///
/// ```
/// use bevy_walkthrough::rig::retarget::{mapped_canonical_names, BoneMap};
/// use bevy_walkthrough::rig::skeleton::{Joint, JointTransform, Skeleton};
/// let j = |n: &str, p| Joint::new(n, p, JointTransform::IDENTITY);
/// let cmu = Skeleton::new(vec![j("Hips", None), j("LeftUpLeg", Some(0))]).unwrap();
/// let odd = Skeleton::new(vec![j("root", None), j("thigh_l", Some(0))]).unwrap();
/// let map = BoneMap::from_names(&cmu, &odd, &[("Hips", "root"), ("LeftUpLeg", "thigh_l")]);
/// assert_eq!(mapped_canonical_names(&cmu, &odd, &map), vec![Some("Hips"), Some("LeftUpLeg")]);
/// ```
pub fn mapped_canonical_names(
    source: &Skeleton,
    target: &Skeleton,
    map: &BoneMap,
) -> Vec<Option<&'static str>> {
    let (cs, ct) = (canonical_names(source), canonical_names(target));
    (0..target.len())
        .map(|t| ct[t].or_else(|| map.source_of(t).and_then(|s| cs.get(s).copied().flatten())))
        .collect()
}

/// Per-target-joint rotations aligning rest bone directions to the source's.
fn rest_corrections(
    source: &Skeleton,
    target: &Skeleton,
    map: &BoneMap,
    threshold: f32,
) -> Vec<Quat> {
    let ps = source.model_positions(&source.rest_pose());
    let pt = target.model_positions(&target.rest_pose());
    let mut out = vec![Quat::IDENTITY; target.len()];
    for &t in target.evaluation_order() {
        let inherited = ancestors(target, t)
            .find(|&a| map.source_of(a).is_some())
            .map_or(Quat::IDENTITY, |a| out[a]);
        out[t] = match (map.source_of(t), target.parent(t)) {
            (Some(s), Some(_)) => bone_direction(target, map, t, &pt)
                .and_then(|(c, dt)| {
                    let ds = ps[map.source_of(c)?] - ps[s];
                    (ds.length() > 1e-6 && source.is_ancestor(s, map.source_of(c)?)).then(|| {
                        let (dt, ds) = (dt.normalize(), ds.normalize());
                        if dt.angle_between(ds) < threshold {
                            Quat::IDENTITY
                        } else {
                            Quat::from_rotation_arc(dt, ds)
                        }
                    })
                })
                .unwrap_or(inherited),
            (Some(_), None) => Quat::IDENTITY,
            (None, _) => inherited,
        };
    }
    out
}

/// Strict ancestors of `joint`, nearest first.
fn ancestors(skeleton: &Skeleton, joint: usize) -> impl Iterator<Item = usize> + '_ {
    std::iter::successors(skeleton.parent(joint), move |&j| skeleton.parent(j))
}

/// The first mapped descendant (depth-first) at non-zero distance, and the direction to it.
fn bone_direction(
    target: &Skeleton,
    map: &BoneMap,
    joint: usize,
    rest: &[Vec3],
) -> Option<(usize, Vec3)> {
    let mut stack: Vec<usize> = target.children(joint).into_iter().rev().collect();
    while let Some(c) = stack.pop() {
        let d = rest[c] - rest[joint];
        if map.source_of(c).is_some() && d.length() > 1e-6 {
            return Some((c, d));
        }
        stack.extend(target.children(c).into_iter().rev());
    }
    None
}

/// Mean thigh + shin length over the legs found by canonical name.
pub fn leg_length(skeleton: &Skeleton) -> Option<f32> {
    leg_length_named(skeleton, &canonical_names(skeleton))
}

/// [`leg_length`] with the canonical name of each joint given.
fn leg_length_named(skeleton: &Skeleton, names: &[Option<&'static str>]) -> Option<f32> {
    let find = |c: &str| names.iter().position(|&n| n == Some(c));
    let rest = skeleton.model_positions(&skeleton.rest_pose());
    let legs: Vec<f32> = [
        ["LeftUpLeg", "LeftLeg", "LeftFoot"],
        ["RightUpLeg", "RightLeg", "RightFoot"],
    ]
    .iter()
    .filter_map(|[hip, knee, ankle]| {
        let (h, k, a) = (find(hip)?, find(knee)?, find(ankle)?);
        Some(rest[h].distance(rest[k]) + rest[k].distance(rest[a]))
    })
    .collect();
    (!legs.is_empty())
        .then(|| legs.iter().sum::<f32>() / legs.len() as f32)
        .filter(|&l| l > 0.0)
}

/// Leg-length ratio (the target's legs found by name or through the map), else the ratio of
/// rest-pose heights, else 1.
fn auto_scale(source: &Skeleton, target: &Skeleton, map: &BoneMap) -> f32 {
    let target_names = mapped_canonical_names(source, target, map);
    if let (Some(s), Some(t)) = (leg_length(source), leg_length_named(target, &target_names)) {
        return t / s;
    }
    let height = |sk: &Skeleton| {
        let p = sk.model_positions(&sk.rest_pose());
        let (lo, hi) = p.iter().fold((f32::MAX, f32::MIN), |(lo, hi), v| {
            (lo.min(v.y), hi.max(v.y))
        });
        hi - lo
    };
    let (hs, ht) = (height(source), height(target));
    if hs > 1e-6 && ht > 1e-6 { ht / hs } else { 1.0 }
}

#[cfg(test)]
mod tests {
    use super::super::skeleton::{Joint, JointTransform};
    use super::*;

    fn leg(names: [&str; 4], thigh: Vec3, shin: f32) -> Skeleton {
        let t = JointTransform::from_translation;
        Skeleton::new(vec![
            Joint::new(names[0], None, t(Vec3::new(0.0, 2.0 * shin, 0.0))),
            Joint::new(names[1], Some(0), t(Vec3::new(0.2, 0.0, 0.0))),
            Joint::new(names[2], Some(1), t(thigh)),
            Joint::new(names[3], Some(2), t(Vec3::new(0.0, -shin, 0.0))),
        ])
        .unwrap()
    }

    #[test]
    fn right_side_names_mirror_the_left_tables() {
        assert_eq!(
            canonical_name(NameConvention::Collar, "RightCollar"),
            Some("RightShoulder")
        );
        assert_eq!(
            canonical_name(NameConvention::Collar, "RightShoulder"),
            Some("RightArm")
        );
        assert_eq!(
            canonical_name(NameConvention::Mixamo, "mixamorig:RightToe_End"),
            Some("RightToeBase_End")
        );
        assert_eq!(
            canonical_name(NameConvention::Cmu, "RThumb"),
            Some("RThumb")
        );
    }

    #[test]
    fn splayed_rest_legs_are_aligned_and_root_motion_scales() {
        // Source rest leg splays outwards; target hangs straight and is twice as long.
        let src = leg(
            ["Hips", "LeftHip", "LeftKnee", "LeftAnkle"],
            Vec3::new(0.5, -1.0, 0.0).normalize(),
            1.0,
        );
        let tgt = leg(
            ["Hips", "LeftUpLeg", "LeftLeg", "LeftFoot"],
            Vec3::new(0.0, -2.0, 0.0),
            2.0,
        );
        let map = BoneMap::auto(&src, &tgt);
        assert_eq!(map.mapped(), 4);
        let r = Retargeter::new(&src, &tgt, map, RetargetOptions::default());
        assert!((r.root_scale() - 2.0).abs() < 1e-5);
        // At the source's rest pose the target thigh points where the source thigh points.
        let rest = r.pose(&src.rest_pose());
        let p = tgt.model_positions(&rest);
        let dir = (p[3] - p[2]).normalize();
        let src_p = src.model_positions(&src.rest_pose());
        assert!(dir.dot((src_p[3] - src_p[2]).normalize()) > 0.9999, "{dir}");
        // Root translation is scaled.
        let mut moved = src.rest_pose();
        moved.translations[0] = Vec3::new(1.0, 2.0, 3.0);
        assert!((r.pose(&moved).translations[0] - Vec3::new(2.0, 4.0, 6.0)).length() < 1e-5);
    }

    #[test]
    fn rotation_deltas_transfer_in_model_space() {
        let src = leg(
            ["Hips", "LHipJoint", "LeftUpLeg", "LeftLeg"],
            Vec3::new(0.0, -1.0, 0.0),
            1.0,
        );
        let mut tgt_joints = src.joints().to_vec();
        tgt_joints[1].rest.rotation = Quat::from_rotation_y(0.8); // different rest frame
        let tgt = Skeleton::new(tgt_joints).unwrap();
        let r = Retargeter::new(
            &src,
            &tgt,
            BoneMap::auto(&src, &tgt),
            RetargetOptions::default(),
        );
        let mut pose = src.rest_pose();
        pose.rotations[2] = Quat::from_rotation_x(0.6);
        let out = r.pose(&pose);
        let (ps, pt) = (src.model_positions(&pose), tgt.model_positions(&out));
        let d = |p: &[Vec3]| (p[3] - p[2]).normalize();
        assert!(d(&ps).dot(d(&pt)) > 0.9999);
    }

    #[test]
    fn mixamo_names_map_onto_the_cmu_prototype() {
        let proto = super::super::prototype::skeleton(&Default::default());
        let names = [
            "Hips",
            "Spine",
            "Spine1",
            "Spine2",
            "Neck",
            "Head",
            "HeadTop_End",
            "LeftShoulder",
            "LeftArm",
            "LeftForeArm",
            "LeftHand",
            "RightShoulder",
            "RightArm",
            "RightForeArm",
            "RightHand",
            "LeftUpLeg",
            "LeftLeg",
            "LeftFoot",
            "LeftToeBase",
            "LeftToe_End",
            "RightUpLeg",
            "RightLeg",
            "RightFoot",
        ];
        let parents = [
            usize::MAX,
            0,
            1,
            2,
            3,
            4,
            5,
            3,
            7,
            8,
            9,
            3,
            11,
            12,
            13,
            0,
            15,
            16,
            17,
            18,
            0,
            20,
            21,
        ];
        let joints = names
            .iter()
            .zip(parents)
            .map(|(n, p)| {
                Joint::new(
                    format!("mixamorig:{n}"),
                    (p != usize::MAX).then_some(p),
                    JointTransform::IDENTITY,
                )
            })
            .collect();
        let mixamo = Skeleton::new(joints).unwrap();
        let map = BoneMap::auto(&mixamo, &proto);
        assert_eq!(map.mapped(), names.len());
        let source = |t: &str| map.source_of(proto.find(t).unwrap()).map(|s| names[s]);
        assert_eq!(source("LowerBack"), Some("Spine"));
        assert_eq!(source("Spine1"), Some("Spine2"));
        assert_eq!(
            source("LeftShoulder"),
            Some("LeftShoulder"),
            "clavicle to clavicle"
        );
        assert_eq!(source("RightToeBase_End"), None);
        assert_eq!(source("LHipJoint"), None);
    }

    #[test]
    fn explicit_maps_skip_unknown_names() {
        let src = leg(["a", "b", "c", "d"], Vec3::NEG_Y, 1.0);
        let map = BoneMap::from_names(&src, &src, &[("a", "a"), ("zz", "b")]);
        assert_eq!(
            (map.source_of(0), map.source_of(1), map.mapped()),
            (Some(0), None, 1)
        );
    }
}
