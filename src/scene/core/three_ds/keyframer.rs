//! Reads the keyframer chunk (0xB000): node hierarchy, pivots and animation tracks.
//!
//! Every node chunk (0xB001–0xB007) holds a node id (0xB030, else its position in the file),
//! a header with the animated object's name and the parent's id (0xB010), optional instance
//! name (0xB011), pivot (0xB013) and bounding box (0xB014), then tracks (0xB020–0xB029).
//! A track is a `u16` flags word, 8 reserved bytes and a `u32` key count; each key is a `u32`
//! frame, a `u16` mask saying which of tension, continuity, bias, ease-to and ease-from follow
//! as `f32`, then the value. The key count is checked against the bytes present before any key
//! is stored.

use glam::Vec3;

use super::chunk::{Chunk, Reader};
use super::error::ThreeDsError;
use super::ids;
use super::model::*;
use super::parse::{Ctx, collect_children};

/// Parent id meaning "no parent".
const NO_PARENT: u16 = 0xFFFF;

pub(super) fn parse_keyframer(chunk: &Chunk, ctx: &mut Ctx) -> Result<Keyframer, ThreeDsError> {
    let mut kf = Keyframer::default();
    for child in collect_children(chunk, 0, ctx) {
        let mut r = child.reader();
        let kind = match child.id {
            ids::KFSEG => {
                kf.segment = Some((r.u32()?, r.u32()?));
                continue;
            }
            ids::KFCURTIME => {
                kf.current_time = Some(r.u32()?);
                continue;
            }
            ids::AMBIENT_NODE => NodeKind::Ambient,
            ids::OBJECT_NODE => NodeKind::Object,
            ids::CAMERA_NODE => NodeKind::Camera,
            ids::TARGET_NODE => NodeKind::CameraTarget,
            ids::LIGHT_NODE => NodeKind::Light,
            ids::L_TARGET_NODE => NodeKind::LightTarget,
            ids::SPOTLIGHT_NODE => NodeKind::Spot,
            _ => continue,
        };
        let position = kf.nodes.len().min(usize::from(u16::MAX - 1)) as u16;
        kf.nodes.push(parse_node(&child, kind, position, ctx)?);
    }
    Ok(kf)
}

fn parse_node(
    chunk: &Chunk,
    kind: NodeKind,
    position: u16,
    ctx: &mut Ctx,
) -> Result<Node, ThreeDsError> {
    let mut node = Node::new(position, kind, "");
    for child in collect_children(chunk, 0, ctx) {
        let mut r = child.reader();
        match child.id {
            ids::NODE_ID => node.id = r.u16()?,
            ids::NODE_HDR => {
                node.name = r.cstring(&mut ctx.warnings);
                node.flags = [r.u16()?, r.u16()?];
                let parent = r.u16()?;
                node.parent = (parent != NO_PARENT).then_some(parent);
            }
            ids::INSTANCE_NAME => node.instance_name = Some(r.cstring(&mut ctx.warnings)),
            ids::PIVOT => node.pivot = finite_vec3(r.vec3()?, Vec3::ZERO, &child, ctx),
            ids::BOUNDBOX => node.bounds = Some((r.vec3()?, r.vec3()?)),
            ids::POS_TRACK_TAG => node.position = read_track(&child, 12, ctx, |r| r.vec3())?,
            ids::SCL_TRACK_TAG => node.scale = read_track(&child, 12, ctx, |r| r.vec3())?,
            ids::ROT_TRACK_TAG => {
                node.rotation = read_track(&child, 16, ctx, |r| {
                    Ok(AxisAngle {
                        angle: r.f32()?,
                        axis: r.vec3()?,
                    })
                })?;
            }
            ids::ROLL_TRACK_TAG => node.roll = read_track(&child, 4, ctx, |r| r.f32())?,
            ids::FOV_TRACK_TAG => node.fov = read_track(&child, 4, ctx, |r| r.f32())?,
            ids::HIDE_TRACK_TAG => node.hide = read_track(&child, 0, ctx, |_| Ok(()))?,
            _ => {}
        }
    }
    Ok(node)
}

fn finite_vec3(v: Vec3, default: Vec3, chunk: &Chunk, ctx: &mut Ctx) -> Vec3 {
    if v.is_finite() {
        v
    } else {
        ctx.warn(chunk.offset, "non-finite vector replaced by zero");
        default
    }
}

/// Bits of a key's flags word saying which spline parameters follow.
const TCB_BITS: [u16; 5] = [0x01, 0x02, 0x04, 0x08, 0x10];

/// Reads a track whose key values are `value_size` bytes.
///
/// The key count is untrusted: it is checked against the smallest size a key can have before
/// anything is reserved, and keys are read one at a time, each bounds-checked.
fn read_track<T>(
    chunk: &Chunk,
    value_size: usize,
    ctx: &mut Ctx,
    mut read_value: impl FnMut(&mut Reader) -> Result<T, ThreeDsError>,
) -> Result<Track<T>, ThreeDsError> {
    let mut r = chunk.reader();
    let flags = r.u16()?;
    r.bytes(8)?;
    let count = r.u32()? as usize;
    r.check_count(count, 6 + value_size)?;
    let mut keys = Vec::with_capacity(count);
    for _ in 0..count {
        let frame = r.u32()?;
        let mask = r.u16()?;
        let mut params = [0.0f32; 5];
        for (param, bit) in params.iter_mut().zip(TCB_BITS) {
            if mask & bit != 0 {
                *param = r.f32()?;
            }
        }
        let value = read_value(&mut r)?;
        let [tension, continuity, bias, ease_to, ease_from] =
            params.map(|p| if p.is_finite() { p } else { 0.0 });
        keys.push(Key {
            frame,
            tcb: Tcb {
                tension,
                continuity,
                bias,
                ease_to,
                ease_from,
            },
            value,
        });
    }
    sort_keys(&mut keys, chunk, ctx);
    Ok(Track { flags, keys })
}

/// Keys out of order are sorted (stable) and duplicate frames keep the last key, as assimp does.
fn sort_keys<T>(keys: &mut Vec<Key<T>>, chunk: &Chunk, ctx: &mut Ctx) {
    if keys.windows(2).all(|w| w[0].frame < w[1].frame) {
        return;
    }
    ctx.warn(
        chunk.offset,
        format!(
            "track 0x{:04X}: keys out of order or repeated; sorted",
            chunk.id
        ),
    );
    keys.sort_by_key(|k| k.frame);
    // `dedup_by_key` keeps the first of a run; reverse around it to keep the last.
    keys.reverse();
    keys.dedup_by_key(|k| k.frame);
    keys.reverse();
}
