//! The pure kernel of `rig`: plain Rust and glam, no Bevy (the architecture test checks).

pub mod bvh;
pub(super) mod dynamics;
pub mod euler;
pub mod gltf_skin;
pub mod humanoid;
pub mod limits;
pub mod plausibility;
pub mod pose_edit;
pub mod prototype;
pub mod retarget;
pub mod retarget_quality;
pub mod skeleton;
pub mod tube;
