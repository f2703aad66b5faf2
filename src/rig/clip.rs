//! Pure pose clips ⇄ Bevy `AnimationClip`s for a rig's animation targets.
//!
//! * [`animation_clip`]: one rotation curve per joint and a translation curve for roots and
//!   for joints whose translation leaves rest, sampled evenly (`SampleAutoCurve`: slerp for
//!   rotations, lerp for translations). Consecutive rotations are kept in one hemisphere so
//!   interpolation never takes the long way round. Roots are converted from model space to
//!   their entity's space with the rig's root spaces.
//! * [`sample_animation_clip`]: the reverse, by sampling any `AnimationClip` (a glTF clip,
//!   say) at a fixed rate, so foreign clips can join the motion library.

use bevy::animation::{AnimationTargetId, animated_field};
use bevy::math::curve::{Interval, SampleAutoCurve};
use bevy::prelude::*;

use super::character::Rig;
use super::skeleton::{PoseClip, Skeleton};

/// What an `AnimationClip` needs to know about the joints it animates.
#[derive(Debug, Clone, Copy)]
pub struct ClipTargets<'a> {
    /// The skeleton (roots in model space).
    pub skeleton: &'a Skeleton,
    /// The target of each joint.
    pub targets: &'a [AnimationTargetId],
    /// Parent-entity space → model space of each root (identity when empty or short).
    pub root_spaces: &'a [Mat4],
}

impl<'a> ClipTargets<'a> {
    /// The targets of a rig.
    pub fn of(rig: &'a Rig) -> Self {
        Self {
            skeleton: &rig.skeleton,
            targets: &rig.targets,
            root_spaces: &rig.root_spaces,
        }
    }

    fn root_space(&self, j: usize) -> Option<Mat4> {
        self.skeleton
            .parent(j)
            .is_none()
            .then(|| self.root_spaces.get(j).copied().unwrap_or(Mat4::IDENTITY))
    }
}

/// The local (entity-space) translation and rotation track of joint `j`.
fn local_tracks(to: &ClipTargets, poses: &PoseClip, j: usize) -> (Vec<Vec3>, Vec<Quat>) {
    let space = to.root_space(j);
    let (_, space_rotation, _) = space
        .unwrap_or(Mat4::IDENTITY)
        .to_scale_rotation_translation();
    let inverse = space.map(|m| m.inverse());
    let mut translations = Vec::with_capacity(poses.poses.len());
    let mut rotations: Vec<Quat> = Vec::with_capacity(poses.poses.len());
    for pose in &poses.poses {
        let local = to.skeleton.local_transform(pose, j);
        let (t, mut r) = match inverse {
            Some(inv) => (
                inv.transform_point3(local.translation),
                space_rotation.inverse() * local.rotation,
            ),
            None => (local.translation, local.rotation),
        };
        r = r.normalize();
        if rotations.last().is_some_and(|prev| prev.dot(r) < 0.0) {
            r = -r;
        }
        translations.push(t);
        rotations.push(r);
    }
    (translations, rotations)
}

/// An `AnimationClip` playing `poses` on joints with these targets.
///
/// Returns an empty clip for an empty pose list; a single pose becomes a clip of one frame
/// time holding it.
pub fn animation_clip(to: &ClipTargets, poses: &PoseClip) -> AnimationClip {
    let mut clip = AnimationClip::default();
    let frame_time = if poses.frame_time > 0.0 && poses.frame_time.is_finite() {
        poses.frame_time
    } else {
        1.0 / 30.0
    };
    let mut poses = poses.clone();
    if poses.poses.len() == 1 {
        poses.poses.push(poses.poses[0].clone());
    }
    let Ok(domain) = Interval::new(0.0, (poses.poses.len().max(1) - 1) as f32 * frame_time) else {
        return clip;
    };
    if poses.poses.len() < 2 {
        return clip;
    }
    for j in 0..to.skeleton.len().min(to.targets.len()) {
        let (translations, rotations) = local_tracks(to, &poses, j);
        let rest = to.skeleton.joints()[j].rest.translation;
        let moves = to.root_space(j).is_some()
            || translations
                .iter()
                .any(|t| t.distance(rest) > 1e-6 * rest.length().max(1.0));
        if let Ok(curve) = SampleAutoCurve::new(domain, rotations) {
            clip.add_curve_to_target(
                to.targets[j],
                AnimatableCurve::new(animated_field!(Transform::rotation), curve),
            );
        }
        if moves && let Ok(curve) = SampleAutoCurve::new(domain, translations) {
            clip.add_curve_to_target(
                to.targets[j],
                AnimatableCurve::new(animated_field!(Transform::translation), curve),
            );
        }
    }
    clip
}

/// Samples `clip` on the rig's joints at `fps` frames per second into a pose clip (joints the
/// clip does not animate keep their rest values).
pub fn sample_animation_clip(rig: &Rig, clip: &AnimationClip, fps: f32) -> PoseClip {
    let fps = if fps > 0.0 && fps.is_finite() {
        fps
    } else {
        30.0
    };
    let frames = (clip.duration() * fps).round().clamp(0.0, 1.0e6) as usize + 1;
    let rest = rig.skeleton.rest_pose();
    let poses = (0..frames)
        .map(|f| {
            let time = f as f32 / fps;
            let mut pose = rest.clone();
            for (j, &target) in rig.targets.iter().enumerate() {
                let translation =
                    clip.sample_clamped(animated_field!(Transform::translation), target, time);
                let rotation =
                    clip.sample_clamped(animated_field!(Transform::rotation), target, time);
                if translation.is_none() && rotation.is_none() {
                    continue;
                }
                let (rest_t, rest_r) = rig.to_local(j, rest.translations[j], rest.rotations[j]);
                let local = Transform {
                    translation: translation.unwrap_or(rest_t),
                    rotation: rotation.unwrap_or(rest_r),
                    ..default()
                };
                let (t, r) = rig.to_model(j, &local);
                pose.translations[j] = t;
                pose.rotations[j] = r;
            }
            pose
        })
        .collect();
    PoseClip {
        frame_time: 1.0 / fps,
        poses,
    }
}
