//! Retargeting report: one JSON line per rig and clip, saying how the motion library maps
//! onto the rig (paper III.D–E) and how well the clip plays there.
//!
//! ```text
//! cargo run --release --example retarget_report -- RIG... --bvh CLIP...
//! ```
//!
//! A rig is a `.glb`/`.gltf` file (its largest skin, in metres, turned to face +Z as
//! `GltfRig` does) or `prototype` (the procedural humanoid). Each line has `rig`, `clip`,
//! `core_joints` (17), `core_mapped` (core joints of the rig driven by the clip), `unmapped`
//! (the core joints that are not, by canonical name), `foot_slide_cm` (target foot travel per
//! stance phase), `source_foot_slide_cm` (the source's own, scaled), `effector_error_cm`
//! (hands and feet against the source scaled to the rig's limbs), `structure` (null, or why
//! the rig is not read as a humanoid), `turned_deg` (the facing correction) and `error`
//! (null, or why the clip cannot play on the rig).

use bevy_walkthrough::rig::bvh::{convert::to_rig, parse};
use bevy_walkthrough::rig::humanoid::{self, CORE};
use bevy_walkthrough::rig::prototype::{self, Proportions};
use bevy_walkthrough::rig::retarget::{BoneMap, RetargetOptions, Retargeter};
use bevy_walkthrough::rig::retarget_quality::measure;
use bevy_walkthrough::rig::skeleton::{PoseClip, Skeleton};
use bevy_walkthrough::rig::{BvhLoaderSettings, gltf_skin};
use serde_json::{Value, json};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let split = args.iter().position(|a| a == "--bvh");
    let (rigs, clips) = match split {
        Some(i) if i > 0 && i + 1 < args.len() => (&args[..i], &args[i + 1..]),
        _ => {
            eprintln!(
                "usage: retarget_report RIG... --bvh CLIP...   (RIG: a .glb/.gltf or `prototype`)"
            );
            std::process::exit(2);
        }
    };
    let clips: Vec<(&String, Clip)> = clips.iter().map(|c| (c, read_clip(c))).collect();
    for rig in rigs {
        let target = read_rig(rig);
        for (clip, source) in &clips {
            println!("{}", line(rig, &target, clip, source));
        }
    }
}

/// A read clip, or why it could not be read.
type Clip = Result<(Skeleton, PoseClip), String>;

/// A BVH file as a skeleton and clip (CMU units turned into metres; retargeting does not
/// depend on the scale).
fn read_clip(path: &str) -> Clip {
    let bytes = std::fs::read(path).map_err(|e| format!("{path}: {e}"))?;
    let bvh = parse(&bytes).map_err(|e| e.to_string())?;
    let rig = to_rig(&bvh, BvhLoaderSettings::CMU_SCALE).map_err(|e| e.to_string())?;
    let clip = rig.clip(&bvh);
    Ok((rig.skeleton, clip))
}

/// A rig turned to face +Z, with the angle it was turned by.
fn read_rig(rig: &str) -> Result<(Skeleton, f32), String> {
    let skeleton = if rig == "prototype" {
        prototype::skeleton(&Proportions::default())
    } else {
        let bytes = std::fs::read(rig).map_err(|e| format!("{rig}: {e}"))?;
        let gltf = gltf::Gltf::from_slice(&bytes).map_err(|e| format!("{rig}: {e}"))?;
        gltf_skin::skeleton(&gltf.document)?
    };
    let turn = humanoid::facing_correction(&humanoid::analyse(&skeleton));
    Ok((
        humanoid::turned(&skeleton, turn),
        turn.to_axis_angle().1.to_degrees(),
    ))
}

/// The report line of one rig and clip.
fn line(rig: &str, target: &Result<(Skeleton, f32), String>, clip: &str, source: &Clip) -> Value {
    let mut out = json!({
        "rig": rig, "clip": clip, "core_joints": CORE.len(), "core_mapped": null,
        "unmapped": null, "foot_slide_cm": null, "source_foot_slide_cm": null,
        "effector_error_cm": null, "structure": null, "turned_deg": null, "error": null,
    });
    let ((target, turned), (source, poses)) = match (target, source) {
        (Ok(t), Ok(s)) => (t, s),
        (Err(e), _) | (_, Err(e)) => {
            out["error"] = json!(e);
            return out;
        }
    };
    let reading = humanoid::analyse(target);
    if let Err(e) = &reading.structure {
        out["structure"] = json!(e.to_string());
    }
    out["turned_deg"] = json!(round(*turned));
    let map = BoneMap::auto(source, target);
    let driven = |c: &&str| reading.find(c).is_some_and(|t| map.source_of(t).is_some());
    let unmapped: Vec<&str> = CORE.iter().copied().filter(|c| !driven(c)).collect();
    out["core_mapped"] = json!(CORE.len() - unmapped.len());
    out["unmapped"] = json!(unmapped);
    if map.mapped() == 0 {
        out["error"] = json!(humanoid::unplayable_reason(&reading, 0));
        return out;
    }
    let retargeted = Retargeter::new(source, target, map, RetargetOptions::default()).clip(poses);
    let q = measure(source, poses, target, &retargeted, 1.0);
    out["foot_slide_cm"] = json!(q.foot_slide_cm.map(round));
    out["source_foot_slide_cm"] = json!(q.source_foot_slide_cm.map(round));
    out["effector_error_cm"] = json!(q.effector_error_cm.map(round));
    out
}

fn round(x: f32) -> f64 {
    (f64::from(x) * 100.0).round() / 100.0
}
