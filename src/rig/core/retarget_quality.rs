//! How well a retargeted clip keeps the source motion (paper III.D–E: a character keeps the
//! prototype's action library, so the library must look right on every body).
//!
//! Two figures, both in centimetres of the target:
//! * **Foot sliding**: stance phases are read off the *source* (a foot within 5 % of the
//!   source's leg length of its lowest height and moving slower than one leg length per
//!   second across the ground, for at least three frames); during each, the *target* foot
//!   should stay put. The figure is its travel across the ground (XZ) per stance phase, that
//!   is per stride of that foot. The source's own sliding, scaled to the target, is reported
//!   beside it: mocap feet are rarely perfectly still.
//! * **End-effector error**: each hand and foot relative to its limb's root (shoulder, hip)
//!   against the source's, scaled by the ratio of the limb lengths; the mean over frames and
//!   the four effectors. Zero means every limb points and reaches exactly as the source's
//!   does at the target's size.

use glam::Vec3;

use super::humanoid;
use super::skeleton::{PoseClip, Skeleton};

/// The retargeting figures of one clip on one rig.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RetargetQuality {
    /// Target foot travel across the ground per stance phase, cm.
    pub foot_slide_cm: Option<f32>,
    /// The source's own foot travel per stance phase, scaled to the target, cm.
    pub source_foot_slide_cm: Option<f32>,
    /// Stance phases found (both feet).
    pub stance_phases: usize,
    /// Mean hand/foot error against the scaled source limbs, cm.
    pub effector_error_cm: Option<f32>,
}

/// `(effector, limb root, limb middle)` canonical names.
const LIMBS: [[&str; 3]; 4] = [
    ["LeftHand", "LeftArm", "LeftForeArm"],
    ["RightHand", "RightArm", "RightForeArm"],
    ["LeftFoot", "LeftUpLeg", "LeftLeg"],
    ["RightFoot", "RightUpLeg", "RightLeg"],
];

/// Measures `target_clip` (the retargeting of `source_clip`) on `target`; model units of
/// the target are `meters_per_unit` metres.
pub fn measure(
    source: &Skeleton,
    source_clip: &PoseClip,
    target: &Skeleton,
    target_clip: &PoseClip,
    meters_per_unit: f32,
) -> RetargetQuality {
    let (hs, ht) = (humanoid::analyse(source), humanoid::analyse(target));
    let ps: Vec<Vec<Vec3>> = source_clip
        .poses
        .iter()
        .map(|p| source.model_positions(p))
        .collect();
    let pt: Vec<Vec<Vec3>> = target_clip
        .poses
        .iter()
        .map(|p| target.model_positions(p))
        .collect();
    let cm = 100.0 * meters_per_unit;
    let mut errors = Vec::new();
    let mut scales = Vec::new();
    for [eff, root, mid] in LIMBS {
        let ids = |h: &humanoid::Humanoid| Some((h.find(eff)?, h.find(root)?, h.find(mid)?));
        let (Some((es, rs, ms)), Some((et, rt, mt))) = (ids(&hs), ids(&ht)) else {
            continue;
        };
        let length = |s: &Skeleton, e: usize, r: usize, m: usize| {
            let p = s.model_positions(&s.rest_pose());
            p[r].distance(p[m]) + p[m].distance(p[e])
        };
        let (ls, lt) = (length(source, es, rs, ms), length(target, et, rt, mt));
        if ls <= f32::EPSILON {
            continue;
        }
        let scale = lt / ls;
        scales.push((es, et, scale));
        for (a, b) in ps.iter().zip(&pt) {
            let want = (a[es] - a[rs]) * scale;
            errors.push((b[et] - b[rt] - want).length() * cm);
        }
    }
    let mean = |v: &[f32]| (!v.is_empty()).then(|| v.iter().sum::<f32>() / v.len() as f32);
    let leg = super::retarget::leg_length(source).unwrap_or(1.0);
    let dt = source_clip.frame_time.max(1e-4);
    let (mut slides, mut source_slides) = (Vec::new(), Vec::new());
    for &(es, et, scale) in scales
        .iter()
        .filter(|(es, ..)| matches!(hs.joints[*es].canonical, Some("LeftFoot" | "RightFoot")))
    {
        let heights: Vec<f32> = ps.iter().map(|p| p[es].y).collect();
        let low = heights.iter().copied().fold(f32::MAX, f32::min);
        let planted: Vec<bool> = (0..ps.len())
            .map(|f| {
                let next = ps.get(f + 1).unwrap_or(&ps[f]);
                let prev = if f > 0 { &ps[f - 1] } else { &ps[f] };
                let speed = across(next[es] - prev[es]).length() / (2.0 * dt);
                heights[f] <= low + 0.05 * leg && speed < leg
            })
            .collect();
        for phase in runs(&planted).into_iter().filter(|r| r.len() >= 3) {
            let travel = |p: &[Vec<Vec3>], j: usize| {
                phase
                    .clone()
                    .skip(1)
                    .map(|f| across(p[f][j] - p[f - 1][j]).length())
                    .sum::<f32>()
            };
            slides.push(travel(&pt, et) * cm);
            source_slides.push(travel(&ps, es) * scale * cm);
        }
    }
    RetargetQuality {
        foot_slide_cm: mean(&slides),
        source_foot_slide_cm: mean(&source_slides),
        stance_phases: slides.len(),
        effector_error_cm: mean(&errors),
    }
}

/// The part of `v` across the ground (XZ).
fn across(v: Vec3) -> Vec3 {
    Vec3::new(v.x, 0.0, v.z)
}

/// Index ranges of the runs of `true`.
fn runs(flags: &[bool]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, &f) in flags.iter().chain([&false]).enumerate() {
        match (f, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push(s..i);
                start = None;
            }
            _ => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::prototype::{self, Proportions};
    use super::super::retarget::{BoneMap, RetargetOptions, Retargeter};
    use super::*;

    /// A clip of the prototype stepping: the left foot planted while the body moves forward.
    fn stepping() -> (Skeleton, PoseClip) {
        let s = prototype::skeleton(&Proportions::default());
        let poses = (0..30)
            .map(|f| {
                let mut p = s.rest_pose();
                p.translations[0].z += 0.01 * f as f32;
                p
            })
            .collect();
        (
            s,
            PoseClip {
                frame_time: 1.0 / 30.0,
                poses,
            },
        )
    }

    #[test]
    fn a_clip_onto_its_own_skeleton_has_no_effector_error_and_slides_as_the_source() {
        let (s, clip) = stepping();
        let r = Retargeter::new(&s, &s, BoneMap::auto(&s, &s), RetargetOptions::default());
        let q = measure(&s, &clip, &s, &r.clip(&clip), 1.0);
        assert!(q.effector_error_cm.unwrap() < 1e-3, "{q:?}");
        // Both feet "planted" (low, slower than a leg length a second) but gliding 30 cm/s.
        assert_eq!(q.stance_phases, 2);
        let (t, src) = (q.foot_slide_cm.unwrap(), q.source_foot_slide_cm.unwrap());
        assert!((t - 29.0).abs() < 0.1 && (src - t).abs() < 1e-3, "{q:?}");
    }

    #[test]
    fn longer_legs_without_root_scaling_slide_and_miss() {
        let (s, clip) = stepping();
        let tall = prototype::skeleton(&Proportions {
            leg_length: 1.3,
            ..Default::default()
        });
        let options = RetargetOptions {
            root_scale: Some(1.0),
            ..Default::default()
        };
        let r = Retargeter::new(&s, &tall, BoneMap::auto(&s, &tall), options);
        let q = measure(&s, &clip, &tall, &r.clip(&clip), 1.0);
        // Scaled to the longer legs the source would travel 1.3× as far as the target does.
        let (t, src) = (q.foot_slide_cm.unwrap(), q.source_foot_slide_cm.unwrap());
        assert!(src > 1.2 * t, "{q:?}");
        assert!(
            q.effector_error_cm.unwrap() < 1e-3,
            "rotations still carry over: {q:?}"
        );
    }
}
