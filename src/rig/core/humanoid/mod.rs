//! Mapping any humanoid skeleton onto the canonical (CMU) joints by its shape, with names
//! only to confirm or break ties (paper III.D: a character keeps the prototype's action
//! library whatever rig it comes with; Unity's Humanoid avatar does this by names and
//! hierarchy, nothing in Bevy does).
//!
//! [`analyse`] reads a skeleton in three steps:
//! 1. Structure (`structure.rs`): hips and chest as the joints carrying two mirrored pairs of limb chains,
//!    the legs reaching down from the spine, the head as the chest's branch reaching
//!    highest, sides by the rest pose seen from the character's facing (its toes).
//! 2. Labels (`label.rs`): the joints along each chain by position (upper/lower/end of a limb by bone
//!    lengths, spine and neck slots by height).
//! 3. Names: each joint's [`names::hint`] (side and part, in CMU, Mixamo, VRM, Blender, 3ds
//!    Max Biped, Unreal or Biovision style) confirms a structural label or, where it says
//!    otherwise, lowers its confidence; joints the structure leaves unlabelled (fingers,
//!    thumbs, ends) keep the canonical name their convention table gives
//!    ([`canonical_name`]). A skeleton that is not humanoid is mapped by names alone, and the
//!    reason is kept ([`Humanoid::structure`]).
//!
//! ```
//! use bevy_walkthrough::rig::humanoid::{analyse, MatchKind};
//! use bevy_walkthrough::rig::prototype::{skeleton, Proportions};
//! use bevy_walkthrough::rig::skeleton::Skeleton;
//! // The prototype with every name erased still maps: by its shape alone.
//! let named = skeleton(&Proportions::default());
//! let mut joints = named.joints().to_vec();
//! for (i, j) in joints.iter_mut().enumerate() {
//!     j.name = format!("GltfNode{i}");
//! }
//! let unnamed = analyse(&Skeleton::new(joints).unwrap());
//! assert!(unnamed.structure.is_ok());
//! let j = named.find("LeftForeArm").unwrap();
//! assert_eq!(unnamed.joints[j].canonical, Some("LeftForeArm"));
//! assert_eq!(unnamed.joints[j].how, Some(MatchKind::Structure));
//! assert_eq!(unnamed.core_mapped(), 17);
//! ```

mod label;
pub mod names;
mod structure;
#[cfg(test)]
mod tests;

pub use structure::{MAX_JOINTS, NotHumanoid};

use super::retarget::{canonical_name, detect_convention};
use super::skeleton::Skeleton;
use names::{Hint, Part, Side, hint};
use structure::Tree;

/// The core humanoid joints (canonical names): hips, spine, chest, neck, head, and the three
/// main joints of each limb. [`Humanoid::core_mapped`] counts how many a skeleton has.
pub const CORE: [&str; 17] = [
    "Hips",
    "Spine",
    "Spine1",
    "Neck",
    "Head",
    "LeftArm",
    "LeftForeArm",
    "LeftHand",
    "RightArm",
    "RightForeArm",
    "RightHand",
    "LeftUpLeg",
    "LeftLeg",
    "LeftFoot",
    "RightUpLeg",
    "RightLeg",
    "RightFoot",
];

/// How a joint got its canonical name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MatchKind {
    /// Its place in the skeleton, and its name agrees.
    NameAndStructure,
    /// Its place in the skeleton (no usable name, or a name saying otherwise).
    Structure,
    /// Its name only (a joint the structure does not label, or a skeleton not read as a
    /// humanoid).
    Name,
}

impl MatchKind {
    /// A short label for reports (`name+structure`, `structure`, `name`).
    pub fn label(self) -> &'static str {
        match self {
            Self::NameAndStructure => "name+structure",
            Self::Structure => "structure",
            Self::Name => "name",
        }
    }
}

/// One joint's reading.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointReading {
    /// Canonical (CMU) name, if any.
    pub canonical: Option<&'static str>,
    /// How it was found.
    pub how: Option<MatchKind>,
    /// 0–1: 1 when name and structure agree; lower for structure alone (by the limbs'
    /// symmetry), names alone, or a name contradicting the structure.
    pub confidence: f32,
    /// The name said another part or side than the structure found.
    pub name_disagrees: bool,
}

/// A skeleton read as a humanoid.
#[derive(Debug, Clone, PartialEq)]
pub struct Humanoid {
    /// One reading per joint, in skeleton order.
    pub joints: Vec<JointReading>,
    /// `Ok` when the body was found by shape; else why not (names alone were used).
    pub structure: Result<(), NotHumanoid>,
    /// The character's forward direction in model space, from its toes (or +Z).
    pub forward: glam::Vec3,
}

impl Humanoid {
    /// Canonical name of each joint.
    pub fn canonical(&self) -> Vec<Option<&'static str>> {
        self.joints.iter().map(|j| j.canonical).collect()
    }

    /// The joint with canonical name `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.canonical == Some(name))
    }

    /// How many of the [`CORE`] joints were found.
    pub fn core_mapped(&self) -> usize {
        CORE.iter().filter(|c| self.find(c).is_some()).count()
    }

    /// The [`CORE`] joints not found.
    pub fn core_missing(&self) -> Vec<&'static str> {
        CORE.iter()
            .copied()
            .filter(|c| self.find(c).is_none())
            .collect()
    }
}

/// Reads `skeleton` as a humanoid (see the module docs).
pub fn analyse(skeleton: &Skeleton) -> Humanoid {
    let names: Vec<&str> = skeleton.joints().iter().map(|j| j.name.as_str()).collect();
    let convention = detect_convention(&names);
    let tables: Vec<Option<&'static str>> = names
        .iter()
        .map(|n| canonical_name(convention, n))
        .collect();
    // A name its convention's table knows speaks through the table (Biovision's
    // "LeftShoulder" is the upper arm); other names through their words.
    let hints: Vec<Hint> = names
        .iter()
        .zip(&tables)
        .map(|(n, t)| match t.and_then(label::part_of) {
            Some(part) => Hint {
                part: Some(part),
                side: side_of_canonical(t.unwrap_or_default()).or(hint(n).side),
            },
            None => hint(n),
        })
        .collect();
    let tree = Tree::new(skeleton);
    let mut joints = vec![JointReading::default(); skeleton.len()];
    let (structure, forward) = match structural(&tree, &hints) {
        Ok((labels, symmetry, forward)) => {
            for (j, canonical) in labels {
                joints[j] = confirm(canonical, hints[j], tables[j], symmetry);
            }
            (Ok(()), forward)
        }
        Err(e) => (Err(e), glam::Vec3::Z),
    };
    let mut used: std::collections::HashSet<&str> =
        joints.iter().filter_map(|r| r.canonical).collect();
    for (j, table) in tables.iter().enumerate() {
        let Some(c) = table else { continue };
        if joints[j].canonical.is_none() && used.insert(c) {
            joints[j] = JointReading {
                canonical: Some(c),
                how: Some(MatchKind::Name),
                confidence: 0.6,
                name_disagrees: false,
            };
        }
    }
    Humanoid {
        joints,
        structure,
        forward,
    }
}

/// The side a canonical name is on.
fn side_of_canonical(c: &str) -> Option<Side> {
    let sided = |long: &str, short: &str| {
        c.starts_with(long)
            || ["Hip", "F", "T"]
                .iter()
                .any(|p| c.starts_with(&format!("{short}{p}")))
    };
    if sided("Left", "L") {
        Some(Side::Left)
    } else if sided("Right", "R") {
        Some(Side::Right)
    } else {
        None
    }
}

/// Structural labels `(joint, canonical)`, the mean limb symmetry and the forward direction.
type Labels = (Vec<(usize, &'static str)>, f32, glam::Vec3);

fn structural(tree: &Tree, hints: &[Hint]) -> Result<Labels, NotHumanoid> {
    let body = structure::find(tree)?;
    let legs = body
        .legs
        .clone()
        .map(|c| label::limb(tree, &c, true, body.up, hints));
    let forward = structure::forward(tree, body.up, &label::toes(&legs));
    let left = label::cross_or(body.up, forward, glam::Vec3::X);
    let legs = structure::by_side(tree, body.legs.clone(), left);
    let arms = structure::by_side(tree, body.arms.clone(), left);
    let mut labels = label::torso(tree, &body, hints);
    for (chains, arm) in [(&legs, false), (&arms, true)] {
        for (chain, is_left) in chains.iter().zip([true, false]) {
            let limb = label::limb(tree, chain, !arm, body.up, hints);
            labels.extend(label::limb_names(&limb, arm, is_left));
        }
    }
    Ok((labels, body.symmetry, forward))
}

/// A structural label checked against the joint's name.
fn confirm(
    canonical: &'static str,
    hint: Hint,
    table: Option<&'static str>,
    symmetry: f32,
) -> JointReading {
    let expected = label::part_of(canonical);
    let side = side_of_canonical(canonical);
    let part_agrees = table == Some(canonical) || (hint.part.is_some() && hint.part == expected);
    let side_agrees = side.is_none() || hint.side.is_none() || hint.side == side;
    let named = hint.part.is_some() && hint.part != Some(Part::Helper);
    let (how, confidence, disagrees) = if part_agrees && side_agrees {
        (MatchKind::NameAndStructure, 1.0, false)
    } else if named || hint.side.is_some() && !side_agrees {
        (MatchKind::Structure, 0.5, true)
    } else {
        (MatchKind::Structure, 0.6 + 0.3 * symmetry, false)
    };
    JointReading {
        canonical: Some(canonical),
        how: Some(how),
        confidence,
        name_disagrees: disagrees,
    }
}

/// The turn about +Y that makes a humanoid face +Z (the retargeter's convention): identity
/// when the skeleton is not read as a humanoid or already faces within 1° of +Z.
///
/// ```
/// use bevy_walkthrough::rig::humanoid::{analyse, facing_correction};
/// use bevy_walkthrough::rig::prototype::{skeleton, Proportions};
/// let upright = analyse(&skeleton(&Proportions::default()));
/// assert_eq!(facing_correction(&upright), glam::Quat::IDENTITY);
/// ```
pub fn facing_correction(humanoid: &Humanoid) -> glam::Quat {
    let f = glam::Vec3::new(humanoid.forward.x, 0.0, humanoid.forward.z);
    match (humanoid.structure.is_ok(), f.try_normalize()) {
        (true, Some(f)) if f.angle_between(glam::Vec3::Z) > 1f32.to_radians() => {
            glam::Quat::from_rotation_y(-f.x.atan2(f.z))
        }
        _ => glam::Quat::IDENTITY,
    }
}

/// `skeleton` with its roots turned by `rotation` about the model origin.
pub fn turned(skeleton: &Skeleton, rotation: glam::Quat) -> Skeleton {
    let mut joints = skeleton.joints().to_vec();
    for joint in joints.iter_mut().filter(|j| j.parent.is_none()) {
        joint.rest.translation = rotation * joint.rest.translation;
        joint.rest.rotation = (rotation * joint.rest.rotation).normalize();
    }
    Skeleton::new(joints).unwrap_or_else(|_| skeleton.clone())
}

/// Why a clip mapping `mapped` joints cannot play on a rig read as `humanoid`, or `None`
/// when it can (at least one joint is driven).
///
/// ```
/// use bevy_walkthrough::rig::humanoid::{analyse, unplayable_reason};
/// use bevy_walkthrough::rig::skeleton::{Joint, JointTransform, Skeleton};
/// let bone = Skeleton::new(vec![Joint::new("Bone", None, JointTransform::IDENTITY)]).unwrap();
/// let why = unplayable_reason(&analyse(&bone), 0).unwrap();
/// assert!(why.contains("not read as a humanoid"), "{why}");
/// ```
pub fn unplayable_reason(humanoid: &Humanoid, mapped: usize) -> Option<String> {
    if mapped > 0 {
        return None;
    }
    Some(match &humanoid.structure {
        Err(e) => format!(
            "no joint of the clip maps onto this rig: it is not read as a humanoid ({e}) and none of its joint names is a known humanoid name"
        ),
        Ok(()) => "no joint of the clip maps onto this rig: the clip's skeleton is not read as a humanoid and its joint names match none of the rig's".to_owned(),
    })
}
