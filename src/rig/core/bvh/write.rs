//! Writes a [`Bvh`] back to BVH text, so that edits made in the pose editor are never lost.
//!
//! Round trip: `parse(write(x)) == x` for every clip that passes [`Bvh::validate`]. Numbers
//! are printed with Rust's shortest representation that reads back to the same `f32` (never
//! in exponent form), names verbatim, tabs for indentation and one frame per line. End Sites
//! are written after a joint's child joints; only their offsets are data, so this keeps
//! equality.

use std::fmt::Write as _;

use super::error::BvhError;
use super::model::Bvh;

/// The BVH text of a clip.
///
/// ```
/// use bevy_walkthrough::rig::bvh::{parse, write};
/// let text = b"HIERARCHY ROOT a { OFFSET 0 0.1 0 CHANNELS 2 Zrotation Xposition \
///     End Site { OFFSET 0 1 0 } } MOTION Frames: 2 Frame Time: 0.0333 0.3 -1e-3 1 2";
/// let bvh = parse(text).unwrap();
/// let again = parse(write(&bvh).unwrap().as_bytes()).unwrap();
/// assert_eq!(again, bvh);
/// ```
pub fn write(bvh: &Bvh) -> Result<String, BvhError> {
    bvh.validate()?;
    let mut out = String::with_capacity(64 * bvh.joints.len() + 12 * bvh.frames.len());
    out.push_str("HIERARCHY\n");
    for root in bvh.roots() {
        write_joint(bvh, root, 0, &mut out);
    }
    let _ = write!(
        out,
        "MOTION\nFrames: {}\nFrame Time: {}\n",
        bvh.frame_count, bvh.frame_time
    );
    for frame in 0..bvh.frame_count {
        let values = bvh.frame(frame).unwrap_or_default();
        for (i, v) in values.iter().enumerate() {
            let sep = if i == 0 { "" } else { " " };
            let _ = write!(out, "{sep}{v}");
        }
        out.push('\n');
    }
    Ok(out)
}

/// Writes joint `index` and its subtree, iteratively (deep hierarchies cannot overflow).
fn write_joint(bvh: &Bvh, root: usize, depth: usize, out: &mut String) {
    enum Step {
        Open(usize, usize),
        Close(usize, usize),
    }
    let mut stack = vec![Step::Open(root, depth)];
    while let Some(step) = stack.pop() {
        match step {
            Step::Open(j, d) => {
                let joint = &bvh.joints[j];
                let keyword = if joint.parent.is_none() {
                    "ROOT"
                } else {
                    "JOINT"
                };
                let tabs = "\t".repeat(d);
                let o = joint.offset;
                let _ = write!(
                    out,
                    "{tabs}{keyword} {}\n{tabs}{{\n{tabs}\tOFFSET {} {} {}\n",
                    joint.name, o.x, o.y, o.z
                );
                if !joint.channels.is_empty() {
                    let _ = write!(out, "{tabs}\tCHANNELS {}", joint.channels.len());
                    for c in &joint.channels {
                        let _ = write!(out, " {}", c.name());
                    }
                    out.push('\n');
                }
                stack.push(Step::Close(j, d));
                let children: Vec<usize> = (j + 1..bvh.joints.len())
                    .filter(|&c| bvh.joints[c].parent == Some(j))
                    .collect();
                stack.extend(children.into_iter().rev().map(|c| Step::Open(c, d + 1)));
            }
            Step::Close(j, d) => {
                let tabs = "\t".repeat(d);
                for e in &bvh.joints[j].end_sites {
                    let _ = write!(
                        out,
                        "{tabs}\tEnd Site\n{tabs}\t{{\n{tabs}\t\tOFFSET {} {} {}\n{tabs}\t}}\n",
                        e.x, e.y, e.z
                    );
                }
                let _ = writeln!(out, "{tabs}}}");
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::model::{Axis, BvhJoint, Channel};
    use super::super::parse::parse;
    use super::*;
    use glam::Vec3;

    /// A deterministic generator of awkward floats.
    fn awkward(i: u32) -> f32 {
        let bits = i.wrapping_mul(2_654_435_761).rotate_left(7) ^ 0x3f00_0000;
        let v = f32::from_bits(bits & 0xbfff_ffff);
        if v.is_finite() { v } else { -0.0 }
    }

    fn sample() -> Bvh {
        let joint = |name: &str, parent, channels: Vec<Channel>, end: bool| BvhJoint {
            name: name.into(),
            parent,
            offset: Vec3::new(awkward(1), 1e-30, -123456.79),
            channels,
            end_sites: if end {
                vec![Vec3::new(0.1, f32::MIN_POSITIVE, 3e38)]
            } else {
                vec![]
            },
        };
        let rot = |a| Channel::Rotation(a);
        let joints = vec![
            joint(
                "Root",
                None,
                vec![Channel::Position(Axis::X), rot(Axis::Z), rot(Axis::Y)],
                false,
            ),
            joint("Left Leg", Some(0), vec![rot(Axis::X)], true),
            joint("Spine", Some(0), vec![], false),
            joint(
                "Head",
                Some(2),
                vec![Channel::Position(Axis::Y), rot(Axis::X)],
                true,
            ),
            joint("Second", None, vec![rot(Axis::Y)], true),
        ];
        let frames: Vec<f32> = (0..7 * 4).map(awkward).collect();
        Bvh {
            joints,
            frame_time: 1.0 / 120.0,
            frame_count: 4,
            frames,
        }
    }

    #[test]
    fn round_trip_is_exact_bit_for_bit() {
        let bvh = sample();
        let text = write(&bvh).unwrap();
        let again = parse(text.as_bytes()).unwrap();
        assert_eq!(again, bvh);
        let bits = |b: &Bvh| b.frames.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&again), bits(&bvh));
        assert_eq!(write(&again).unwrap(), text);
    }

    #[test]
    fn invalid_clips_are_refused() {
        let mut bvh = sample();
        bvh.frames.pop();
        assert!(matches!(write(&bvh), Err(BvhError::InvalidClip(_))));
        let mut bvh = sample();
        bvh.frames[3] = f32::NAN;
        assert!(write(&bvh).is_err());
        let mut bvh = sample();
        bvh.joints.swap(1, 2);
        bvh.joints[2].parent = Some(0);
        bvh.joints[3].parent = Some(1);
        assert!(
            write(&bvh).is_err(),
            "Head's parent Spine is closed once Left Leg opens"
        );
    }
}
