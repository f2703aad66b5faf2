//! Stage 4, animation: which frames to sample, and one channel per node that moves.

use super::super::error::Warning;
use super::super::model::Keyframer;
use super::{Channel, Trs};

/// Most node × sample values baked into an animation.
const SAMPLE_BUDGET: usize = 2_000_000;

/// Frames to sample: every key frame, plus steps between keys, within [`SAMPLE_BUDGET`].
pub(super) fn sample_frames(
    kf: &Keyframer,
    node_count: usize,
    warnings: &mut Vec<Warning>,
) -> Option<Vec<f32>> {
    let animated = kf.nodes.iter().any(|n| {
        n.position.keys.len() > 1
            || n.rotation.keys.len() > 1
            || n.scale.keys.len() > 1
            || n.roll.keys.len() > 1
    });
    if !animated {
        return None;
    }
    let keys = key_steps(kf);
    let budget = (SAMPLE_BUDGET / node_count.max(1)).max(2);
    let mut frames = Vec::new();
    for pair in keys.windows(2) {
        let (a, steps) = pair[0];
        let span = pair[1].0 - a;
        let n = span.min(steps).max(1);
        frames.extend((0..n).map(|s| a as f32 + span as f32 * s as f32 / n as f32));
    }
    frames.push(keys.last()?.0 as f32);
    if frames.len() > budget {
        warnings.push(Warning {
            offset: 0,
            message: format!(
                "animation has {} samples for {node_count} nodes; resampled to {budget}",
                frames.len()
            ),
        });
        let step = frames.len() as f64 / budget as f64;
        frames = (0..budget)
            .map(|i| frames[((i as f64 * step) as usize).min(frames.len() - 1)])
            .collect();
        frames.dedup();
    }
    Some(frames)
}

/// Every key frame of every track with the steps to sample up to the next key, one entry per
/// frame (the most steps asked for there).
fn key_steps(kf: &Keyframer) -> Vec<(u32, u32)> {
    // (frame, steps to the next key) for every key of every track.
    let mut marks: Vec<(u32, u32)> = Vec::new();
    for n in &kf.nodes {
        marks.extend(n.position.keys.iter().map(|k| (k.frame, 8)));
        marks.extend(n.scale.keys.iter().map(|k| (k.frame, 8)));
        marks.extend(n.roll.keys.iter().map(|k| (k.frame, 8)));
        marks.extend(n.rotation.keys.iter().map(|k| (k.frame, 8)));
        // A big turn between two keys needs a sample every 45 degrees so that interpolating
        // between samples keeps its direction.
        for pair in n.rotation.keys.windows(2) {
            let turns = (pair[1].value.angle.abs() / core::f32::consts::FRAC_PI_4).ceil();
            marks.push((pair[0].frame, (turns as u32).clamp(8, 64)));
        }
    }
    marks.sort_unstable();
    let mut keys: Vec<(u32, u32)> = Vec::new();
    for (frame, steps) in marks {
        match keys.last_mut() {
            Some(last) if last.0 == frame => last.1 = last.1.max(steps),
            _ => keys.push((frame, steps)),
        }
    }
    keys
}

/// The channel of `node` over `samples`, keeping only properties that change.
pub(super) fn channel(node: usize, samples: &[Vec<Trs>]) -> Option<Channel> {
    let values: Vec<Trs> = samples.iter().map(|s| s[node]).collect();
    let first = values[0];
    let moves = |f: &dyn Fn(&Trs) -> bool| values.iter().any(f);
    let translation = moves(&|t| {
        !t.translation.abs_diff_eq(
            first.translation,
            1e-6 * (1.0 + first.translation.abs().max_element()),
        )
    })
    .then(|| values.iter().map(|t| t.translation).collect());
    let scale = moves(&|t| !t.scale.abs_diff_eq(first.scale, 1e-6))
        .then(|| values.iter().map(|t| t.scale).collect());
    let rotation = moves(&|t| t.rotation.angle_between(first.rotation) > 1e-5).then(|| {
        let mut prev = first.rotation;
        values
            .iter()
            .map(|t| {
                let q = if t.rotation.dot(prev) < 0.0 {
                    -t.rotation
                } else {
                    t.rotation
                };
                prev = q;
                q
            })
            .collect()
    });
    (translation.is_some() || rotation.is_some() || scale.is_some()).then_some(Channel {
        node,
        translation,
        rotation,
        scale,
    })
}
