//! What a joint's name says about it, in any common convention: the side and the body part.
//!
//! Names are split into lowercase words at separators (`_ . : | - space`), at camel-case
//! humps (`UpperArmL` → `upper arm l`, `LHipJoint` → `l hip joint`) and at digits, after
//! namespace prefixes (`mixamorig:`, `Armature|`) and rig prefixes (`DEF-`, `ORG-`, `J_Bip_`,
//! `Bip01`, `Bip001`) are dropped. A side is a word `l`/`left` or `r`/`right`; the part is read
//! from the other words. This covers CMU, Mixamo, VRM (`J_Bip_L_UpperArm`, `leftUpperArm`),
//! Blender (`upper_arm.L`, `thigh.L`), 3ds Max Biped (`Bip01 L UpperArm`), Unreal
//! (`upperarm_l`, `calf_l`) and Biovision names. Hints only confirm or break ties in the
//! structural mapping ([`super::analyse`]); a name alone never overrides the skeleton's shape.

/// A body side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// The character's left.
    Left,
    /// The character's right.
    Right,
}

/// The body part a name speaks of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Part {
    /// Pelvis / hips.
    Hips,
    /// A spine, chest or abdomen joint.
    Spine,
    /// A neck joint.
    Neck,
    /// The head.
    Head,
    /// The end of the head (top of the skull).
    HeadEnd,
    /// Clavicle (`shoulder` in most conventions).
    Clavicle,
    /// Upper arm.
    UpperArm,
    /// Forearm.
    ForeArm,
    /// Hand / wrist.
    Hand,
    /// A finger or thumb joint.
    Finger,
    /// The CMU joint between the hips and a thigh (`LHipJoint`).
    HipJoint,
    /// Thigh.
    UpperLeg,
    /// Shin / calf.
    LowerLeg,
    /// Foot / ankle.
    Foot,
    /// Toes / ball of the foot.
    Toe,
    /// A helper that is not a body joint (twist, roll, IK, pole, end, nub, target).
    Helper,
}

/// What a name says: side (if any) and part (if recognised).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Hint {
    /// The side, when the name has one.
    pub side: Option<Side>,
    /// The part, when recognised.
    pub part: Option<Part>,
}

/// Rig-specific prefixes removed before reading a name.
const PREFIXES: [&str; 6] = ["def-", "org-", "mch-", "j_bip_", "bip001", "bip01"];

/// Lowercase words of a name (see the module docs).
///
/// ```
/// use bevy_walkthrough::rig::humanoid::names::words;
/// assert_eq!(words("mixamorig:LeftUpLeg"), ["left", "up", "leg"]);
/// assert_eq!(words("DEF-upper_arm.L"), ["upper", "arm", "l"]);
/// assert_eq!(words("Bip01 R Calf"), ["r", "calf"]);
/// assert_eq!(words("J_Bip_L_UpperArm"), ["l", "upper", "arm"]);
/// assert_eq!(words("LHipJoint"), ["l", "hip", "joint"]);
/// assert_eq!(words("spine_03"), ["spine"]);
/// ```
pub fn words(name: &str) -> Vec<String> {
    let name = name.rsplit([':', '|']).next().unwrap_or(name);
    let mut rest = name;
    for prefix in PREFIXES {
        if rest.len() >= prefix.len() && rest[..prefix.len()].eq_ignore_ascii_case(prefix) {
            rest = &rest[prefix.len()..];
        }
    }
    let chars: Vec<char> = rest.chars().collect();
    let mut out = Vec::new();
    let mut word = String::new();
    for (i, &c) in chars.iter().enumerate() {
        if !c.is_ascii_alphabetic() {
            flush(&mut word, &mut out);
            continue;
        }
        let prev = i.checked_sub(1).map(|p| chars[p]);
        let next = chars.get(i + 1);
        let hump = c.is_ascii_uppercase()
            && prev.is_some_and(|p| {
                p.is_ascii_lowercase()
                    || (p.is_ascii_uppercase() && next.is_some_and(|n| n.is_ascii_lowercase()))
            });
        if hump {
            flush(&mut word, &mut out);
        }
        word.push(c.to_ascii_lowercase());
    }
    flush(&mut word, &mut out);
    out
}

fn flush(word: &mut String, out: &mut Vec<String>) {
    if !word.is_empty() {
        out.push(std::mem::take(word));
    }
}

/// Whole words marking a helper joint.
const HELPERS: [&str; 10] = [
    "twist", "roll", "ik", "pole", "target", "nub", "end", "helper", "socket", "weapon",
];

/// Word sequences naming each part, most specific first (matched against the joined words).
const PARTS: &[(&str, Part)] = &[
    ("thumb", Part::Finger),
    ("index", Part::Finger),
    ("middle", Part::Finger),
    ("ring", Part::Finger),
    ("pinky", Part::Finger),
    ("little", Part::Finger),
    ("finger", Part::Finger),
    ("upperchest", Part::Spine),
    ("lowerback", Part::Spine),
    ("forearm", Part::ForeArm),
    ("lowerarm", Part::ForeArm),
    ("elbow", Part::ForeArm),
    ("upperarm", Part::UpperArm),
    ("humerus", Part::UpperArm),
    ("upleg", Part::UpperLeg),
    ("upperleg", Part::UpperLeg),
    ("thigh", Part::UpperLeg),
    ("lowerleg", Part::LowerLeg),
    ("calf", Part::LowerLeg),
    ("shin", Part::LowerLeg),
    ("knee", Part::LowerLeg),
    ("clavicle", Part::Clavicle),
    ("collar", Part::Clavicle),
    ("shoulder", Part::Clavicle),
    ("hand", Part::Hand),
    ("wrist", Part::Hand),
    ("foot", Part::Foot),
    ("ankle", Part::Foot),
    ("toe", Part::Toe),
    ("ball", Part::Toe),
    ("pelvis", Part::Hips),
    ("hips", Part::Hips),
    ("neck", Part::Neck),
    ("head", Part::Head),
    ("spine", Part::Spine),
    ("chest", Part::Spine),
    ("abdomen", Part::Spine),
    ("torso", Part::Spine),
    ("waist", Part::Spine),
    ("arm", Part::UpperArm),
    ("leg", Part::LowerLeg),
];

/// The hint of a joint name.
///
/// ```
/// use bevy_walkthrough::rig::humanoid::names::{hint, Part, Side};
/// let h = hint("Bip01 L Forearm");
/// assert_eq!((h.side, h.part), (Some(Side::Left), Some(Part::ForeArm)));
/// assert_eq!(hint("upperarm_twist_01_r").part, Some(Part::Helper));
/// assert_eq!(hint("J_Bip_C_UpperChest").part, Some(Part::Spine));
/// assert_eq!(hint("RightUpLeg").part, Some(Part::UpperLeg));
/// assert_eq!(hint("GltfNode7"), Default::default());
/// ```
pub fn hint(name: &str) -> Hint {
    let words = words(name);
    let side = words.iter().find_map(|w| match w.as_str() {
        "l" | "left" => Some(Side::Left),
        "r" | "right" => Some(Side::Right),
        _ => None,
    });
    let body: String = words
        .iter()
        .filter(|w| !matches!(w.as_str(), "l" | "left" | "r" | "right" | "c" | "joint"))
        .map(String::as_str)
        .collect();
    // "LeftHip" (Biovision) is the thigh, "LHipJoint" (CMU) the joint before it, "Hip" the pelvis.
    let part = match body.as_str() {
        "hip" if words.iter().any(|w| w == "joint") => Some(Part::HipJoint),
        "hip" if side.is_some() => Some(Part::UpperLeg),
        "hip" => Some(Part::Hips),
        _ if body.contains("headtop") || body.contains("headend") || body.contains("headnub") => {
            Some(Part::HeadEnd)
        }
        _ if words.iter().any(|w| HELPERS.contains(&w.as_str())) => Some(Part::Helper),
        _ => PARTS
            .iter()
            .find(|(key, _)| body.contains(key))
            .map(|&(_, part)| part),
    };
    Hint { side, part }
}
