//! The motion of a file's cameras (paper Fig. 1: shots for film output): each camera node's
//! world position, orientation and field of view over the keyframer's segment, sampled every
//! frame, for a camera path to replay.

use glam::{Quat, Vec3};

use super::super::model::{ObjectKind, ThreeDsFile};
use super::super::tracks::sample;
use super::evaluate::Evaluator;
use super::plan::{Plan, Source};
use super::{NodeContent, world_matrices};

/// Most samples taken of one camera: a longer segment is sampled at even steps.
pub const MAX_CAMERA_SAMPLES: usize = 4096;

/// One sample of a camera's motion, in 3D Studio's Z-up world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraSample {
    /// Keyframer frame.
    pub frame: f32,
    /// Eye position.
    pub position: Vec3,
    /// Orientation: the camera looks along its −Z with +Y up.
    pub rotation: Quat,
    /// Horizontal field of view in radians (the FOV track, else the lens; 36 mm film).
    pub horizontal_fov: f32,
}

/// A camera node's motion over the keyframer segment.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraMotion {
    /// The node's name.
    pub name: String,
    /// Samples in frame order (one when nothing moves).
    pub samples: Vec<CameraSample>,
}

/// Samples every camera node of `file` at every frame of the keyframer segment (or of the
/// span its keys cover), at most [`MAX_CAMERA_SAMPLES`] each; cameras with no keyframer node
/// get one sample. Samples whose pose is not finite are left out.
///
/// ```
/// use bevy_walkthrough::scene::three_ds::{camera_motions, parse};
/// # let bytes = bevy_walkthrough::scene::three_ds::test_file::cube_file();
/// let file = parse(&bytes).unwrap();
/// assert!(camera_motions(&file).is_empty()); // the cube has no camera
/// ```
pub fn camera_motions(file: &ThreeDsFile) -> Vec<CameraMotion> {
    let mut warnings = Vec::new();
    let plan = Plan::new(file, &mut warnings);
    let cameras: Vec<usize> = (0..plan.nodes.len())
        .filter(|&i| matches!(plan.nodes[i].content, NodeContent::Camera { .. }))
        .collect();
    if cameras.is_empty() {
        return Vec::new();
    }
    let frames = segment_frames(&plan);
    let eval = Evaluator::new(&plan);
    let mut motions: Vec<CameraMotion> = cameras
        .iter()
        .map(|&i| CameraMotion {
            name: plan.nodes[i].name.clone(),
            samples: Vec::with_capacity(frames.len()),
        })
        .collect();
    for &frame in &frames {
        let locals = eval.locals_at(frame);
        let worlds = world_matrices(
            plan.nodes.iter().map(|n| n.parent),
            locals.iter().map(|t| t.matrix()),
        );
        for (motion, &i) in motions.iter_mut().zip(&cameras) {
            let (_, rotation, position) = worlds[i].to_scale_rotation_translation();
            let horizontal_fov = fov_at(file, &plan, i, frame);
            if position.is_finite() && rotation.is_finite() && horizontal_fov.is_finite() {
                motion.samples.push(CameraSample {
                    frame,
                    position,
                    rotation: rotation.normalize(),
                    horizontal_fov,
                });
            }
        }
    }
    motions.retain(|m| !m.samples.is_empty());
    motions
}

/// Every frame from the segment's start to its end (the keys' span when the file sets no
/// segment), evenly thinned to [`MAX_CAMERA_SAMPLES`].
fn segment_frames(plan: &Plan) -> Vec<f32> {
    let Some(kf) = plan.keyframer else {
        return vec![0.0];
    };
    let span = kf.segment.or_else(|| {
        let frames = kf.nodes.iter().flat_map(|n| {
            let p = n.position.keys.iter().map(|k| k.frame);
            let r = n.rotation.keys.iter().map(|k| k.frame);
            let f = n.fov.keys.iter().chain(&n.roll.keys).map(|k| k.frame);
            p.chain(r).chain(f)
        });
        let (lo, hi) = frames.fold((u32::MAX, 0), |(lo, hi), f| (lo.min(f), hi.max(f)));
        (lo <= hi).then_some((lo, hi))
    });
    let Some((start, end)) = span.filter(|(s, e)| s <= e) else {
        return vec![0.0];
    };
    let count = (end - start) as usize + 1;
    let n = count.min(MAX_CAMERA_SAMPLES);
    (0..n)
        .map(|i| {
            let t = if n == 1 {
                0.0
            } else {
                i as f64 / (n - 1) as f64
            };
            (f64::from(start) + t * f64::from(end - start)) as f32
        })
        .collect()
}

/// The camera's horizontal field of view at `frame`: its FOV track, else its lens.
fn fov_at(file: &ThreeDsFile, plan: &Plan, node: usize, frame: f32) -> f32 {
    let kf = match plan.nodes[node].source {
        Source::LookAt { kf, .. } => kf,
        Source::Tracks { kf, .. } => Some(kf),
        Source::Fixed(_) => None,
    };
    let track = kf
        .and_then(|k| plan.keyframer.map(|kfr| &kfr.nodes[k].fov))
        .and_then(|t| sample(t, frame));
    if let Some(degrees) = track.filter(|d| *d > 0.0 && *d < 180.0) {
        return degrees.to_radians();
    }
    let NodeContent::Camera { object } = plan.nodes[node].content else {
        return std::f32::consts::FRAC_PI_4;
    };
    match object.map(|o| &file.objects[o].kind) {
        Some(ObjectKind::Camera(c)) => c.horizontal_fov(),
        _ => std::f32::consts::FRAC_PI_4,
    }
}
