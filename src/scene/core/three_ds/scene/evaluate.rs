//! Stages 2 and 4, transforms: local transforms of the planned nodes at a frame (tracks, then
//! look-at nodes turned towards their targets), and the animation baked from them.

use glam::{Mat3, Mat4, Quat, Vec3};

use super::super::error::Warning;
use super::super::model::Keyframer;
use super::super::tracks::{RotationCurve, sample};
use super::bake::{channel, sample_frames};
use super::plan::{Plan, Source, Target};
use super::{Animation, Trs, world_matrices};

/// Evaluates node transforms at any frame.
pub(super) struct Evaluator<'a> {
    plan: &'a Plan<'a>,
    keyframer: Option<&'a Keyframer>,
    rotations: Vec<Option<RotationCurve<'a>>>,
}

impl<'a> Evaluator<'a> {
    pub(super) fn new(plan: &'a Plan<'a>) -> Self {
        let keyframer = plan.keyframer;
        let rotations = keyframer
            .map(|kf| {
                kf.nodes
                    .iter()
                    .map(|n| (!n.rotation.keys.is_empty()).then(|| RotationCurve::new(&n.rotation)))
                    .collect()
            })
            .unwrap_or_default();
        Self {
            plan,
            keyframer,
            rotations,
        }
    }

    /// Local transforms of every planned node at `frame`.
    pub(super) fn locals_at(&self, frame: f32) -> Vec<Trs> {
        let mut locals: Vec<Trs> = self
            .plan
            .nodes
            .iter()
            .map(|n| self.own_trs(n.source, frame))
            .collect();
        // Look-at nodes need world positions: a first pass places everything, a second turns
        // cameras and spots towards where their targets ended up.
        let worlds = world_matrices(
            self.plan.nodes.iter().map(|n| n.parent),
            locals.iter().map(Trs::matrix),
        );
        for (i, node) in self.plan.nodes.iter().enumerate() {
            let Source::LookAt {
                kf,
                roll_degrees,
                target,
                ..
            } = node.source
            else {
                continue;
            };
            let parent_world = node.parent.map_or(Mat4::IDENTITY, |p| worlds[p]);
            let eye = parent_world.transform_point3(locals[i].translation);
            let aim = match target {
                Target::Node(t) => worlds[t].w_axis.truncate(),
                Target::Point(p) => p,
            };
            let roll = kf
                .and_then(|k| sample(&self.keyframer?.nodes[k].roll, frame))
                .unwrap_or(roll_degrees);
            let world = Mat4::from_rotation_translation(look_at(aim - eye, roll.to_radians()), eye);
            locals[i] = Trs::from_matrix(parent_world.inverse() * world);
        }
        locals
    }

    fn own_trs(&self, source: Source, frame: f32) -> Trs {
        match source {
            Source::Fixed(trs) => trs,
            Source::Tracks { kf, rest } => self.track_trs(kf, rest, frame),
            Source::LookAt { kf, position, .. } => {
                let rest = Trs {
                    translation: position,
                    ..Trs::IDENTITY
                };
                kf.map_or(rest, |k| Trs {
                    rotation: Quat::IDENTITY,
                    scale: Vec3::ONE,
                    ..self.track_trs(k, rest, frame)
                })
            }
        }
    }

    fn track_trs(&self, k: usize, rest: Trs, frame: f32) -> Trs {
        let Some(kf) = self.keyframer else {
            return rest;
        };
        let node = &kf.nodes[k];
        let scale = sample(&node.scale, frame).unwrap_or(rest.scale);
        Trs {
            translation: sample(&node.position, frame).unwrap_or(rest.translation),
            rotation: self.rotations[k]
                .as_ref()
                .and_then(|r| r.sample(frame))
                .unwrap_or(rest.rotation),
            scale: scale.map(|s| if s == 0.0 || !s.is_finite() { 1.0 } else { s }),
        }
    }

    /// Samples every node over the animated frames; `None` when nothing moves.
    pub(super) fn bake(&self, warnings: &mut Vec<Warning>) -> Option<Animation> {
        let kf = self.keyframer?;
        let frames = sample_frames(kf, self.plan.nodes.len(), warnings)?;
        let samples: Vec<Vec<Trs>> = frames.iter().map(|&f| self.locals_at(f)).collect();
        let channels = (0..self.plan.nodes.len())
            .filter_map(|node| channel(node, &samples))
            .collect::<Vec<_>>();
        (!channels.is_empty()).then_some(Animation { frames, channels })
    }
}

/// The orientation of a camera at the origin looking along `forward` (Z-up world), rolled.
fn look_at(forward: Vec3, roll: f32) -> Quat {
    let Some(f) = forward.try_normalize() else {
        return Quat::IDENTITY;
    };
    let z = -f;
    let up = if f.cross(Vec3::Z).length_squared() > 1e-10 {
        Vec3::Z
    } else {
        Vec3::Y
    };
    let x = up.cross(z).normalize();
    let y = z.cross(x);
    Quat::from_mat3(&Mat3::from_cols(x, y, z)) * Quat::from_rotation_z(-roll)
}
