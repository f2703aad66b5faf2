//! How the motion library maps onto each character: the [`BoneMapReport`] component, the
//! [`BoneMapReported`] message when it changes, and [`MotionUnplayable`] (with one warning)
//! when a library clip cannot be played on a character.
//!
//! The report is built where clips are retargeted ([`sync_character_motions`]): the rig's
//! [humanoid reading](super::humanoid) (each joint's canonical name, how it was found and how
//! sure), and per library clip each library joint's rig joint or none.
//!
//! [`sync_character_motions`]: super::playback::sync_character_motions

use bevy::prelude::*;

use super::character::{BoneMapSpec, Rig};
use super::humanoid::{CORE, Humanoid, analyse, unplayable_reason};
use super::retarget::BoneMap;
use super::skeleton::Skeleton;

/// One rig joint as the humanoid reading sees it.
#[derive(Debug, Clone, PartialEq, Reflect)]
#[reflect(Debug, Clone, PartialEq)]
pub struct JointMatch {
    /// The joint's name.
    pub joint: String,
    /// Its canonical (CMU) name, if found.
    pub canonical: Option<String>,
    /// How: `name+structure`, `structure`, `name` or `explicit` (a [`BoneMapSpec::Pairs`]).
    pub how: Option<String>,
    /// 0–1.
    pub confidence: f32,
}

/// One library joint and the rig joint it drives.
#[derive(Debug, Clone, PartialEq, Reflect)]
#[reflect(Debug, Clone, PartialEq)]
pub struct JointPair {
    /// The library (clip skeleton) joint.
    pub library_joint: String,
    /// The rig joint it drives, if any.
    pub rig_joint: Option<String>,
    /// How the pair was made (the weaker of the two sides' readings).
    pub how: Option<String>,
    /// 0–1: the lower of the two sides' confidences.
    pub confidence: f32,
}

/// One library clip on one character.
#[derive(Debug, Clone, PartialEq, Reflect)]
#[reflect(Debug, Clone, PartialEq)]
pub struct ClipMapping {
    /// Library clip name.
    pub clip: String,
    /// Library revision this was made from.
    pub revision: u64,
    /// Every library joint, in clip-skeleton order.
    pub pairs: Vec<JointPair>,
    /// Core joints of the rig driven by the clip (of [`CORE`]'s 17).
    pub core_mapped: usize,
    /// Core joints (canonical names) the clip does not drive.
    pub core_unmapped: Vec<String>,
    /// Why the clip cannot play on this character, or `None`.
    pub error: Option<String>,
}

/// How the motion library maps onto this character (on the entity with the [`Rig`]).
#[derive(Component, Debug, Clone, PartialEq, Default, Reflect)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct BoneMapReport {
    /// Why the rig is not read as a humanoid (it is then mapped by names only), or `None`.
    pub not_humanoid: Option<String>,
    /// Every rig joint's reading.
    pub joints: Vec<JointMatch>,
    /// Core joints found in the rig (of [`CORE`]'s 17).
    pub core_found: usize,
    /// One entry per library clip tried, in library order.
    pub clips: Vec<ClipMapping>,
}

impl BoneMapReport {
    /// The entry of library clip `clip`.
    pub fn clip(&self, clip: &str) -> Option<&ClipMapping> {
        self.clips.iter().find(|c| c.clip == clip)
    }

    /// A report of `rig` read as `reading` (its [`analyse`]), with no clips yet.
    pub fn of_rig(rig: &Rig, reading: &Humanoid) -> Self {
        let joints = rig
            .skeleton
            .joints()
            .iter()
            .zip(&reading.joints)
            .map(|(j, r)| JointMatch {
                joint: j.name.clone(),
                canonical: r.canonical.map(str::to_owned),
                how: r.how.map(|h| h.label().to_owned()),
                confidence: r.confidence,
            })
            .collect();
        Self {
            not_humanoid: reading.structure.as_ref().err().map(ToString::to_string),
            joints,
            core_found: reading.core_mapped(),
            clips: Vec::new(),
        }
    }

    /// Puts `mapping` in place of the clip's previous entry.
    pub fn set_clip(&mut self, mapping: ClipMapping) {
        match self.clips.iter_mut().find(|c| c.clip == mapping.clip) {
            Some(old) => *old = mapping,
            None => self.clips.push(mapping),
        }
    }
}

/// A character's [`BoneMapReport`] changed for library clip `clip`.
#[derive(Message, Debug, Clone, PartialEq, Eq)]
pub struct BoneMapReported {
    /// The character (the entity with the [`Rig`]).
    pub character: Entity,
    /// Library clip name.
    pub clip: String,
}

/// A library clip cannot be played on a character; written once per clip revision.
#[derive(Message, Debug, Clone, PartialEq, Eq)]
pub struct MotionUnplayable {
    /// The character (the entity with the [`Rig`]).
    pub character: Entity,
    /// Library clip name.
    pub clip: String,
    /// Why.
    pub reason: String,
}

/// The mapping of one clip skeleton onto a rig read as `ht` (its [`analyse`]), with `map`
/// the joint map in use.
pub fn clip_mapping(
    clip: &str,
    revision: u64,
    source: &Skeleton,
    rig: &Rig,
    ht: &Humanoid,
    map: &BoneMap,
) -> ClipMapping {
    let hs = analyse(source);
    let explicit = matches!(rig.bone_map, BoneMapSpec::Pairs(_));
    let mut pairs: Vec<JointPair> = source
        .joints()
        .iter()
        .map(|j| JointPair {
            library_joint: j.name.clone(),
            rig_joint: None,
            how: None,
            confidence: 0.0,
        })
        .collect();
    for t in 0..rig.skeleton.len() {
        let Some(s) = map.source_of(t) else { continue };
        let (rs, rt) = (hs.joints[s], ht.joints[t]);
        let weaker = [rs, rt]
            .into_iter()
            .min_by(|a, b| a.confidence.total_cmp(&b.confidence))
            .unwrap_or(rt);
        pairs[s] = JointPair {
            library_joint: source.joints()[s].name.clone(),
            rig_joint: Some(rig.joint_name(t).to_owned()),
            how: Some(if explicit {
                "explicit".to_owned()
            } else {
                weaker.how.map_or("name", |h| h.label()).to_owned()
            }),
            confidence: if explicit { 1.0 } else { weaker.confidence },
        };
    }
    let core_unmapped = core_unmapped(ht, source, rig, map);
    ClipMapping {
        clip: clip.to_owned(),
        revision,
        pairs,
        core_mapped: CORE.len() - core_unmapped.len(),
        error: if explicit && map.mapped() == 0 {
            Some("no pair of BoneMapSpec::Pairs names exists in both skeletons".to_owned())
        } else {
            unplayable_reason(ht, map.mapped())
        },
        core_unmapped,
    }
}

/// Core joints of the rig the map leaves undriven (by the rig's canonical names, else the
/// names of the library joints mapped onto it).
fn core_unmapped(
    rig_reading: &Humanoid,
    source: &Skeleton,
    rig: &Rig,
    map: &BoneMap,
) -> Vec<String> {
    let names = super::retarget::mapped_canonical_names(source, &rig.skeleton, map);
    CORE.iter()
        .filter(|c| {
            let found = rig_reading
                .find(c)
                .or_else(|| names.iter().position(|n| n == &Some(**c)));
            found.is_none_or(|t| map.source_of(t).is_none())
        })
        .map(|c| (*c).to_owned())
        .collect()
}
