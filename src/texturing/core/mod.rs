//! The pure kernel of `texturing`: plain Rust and glam, no Bevy (the architecture test checks).

pub mod bspline;
pub mod content;
pub mod lathe;
pub mod projection;
pub mod projective_uv;
pub mod terrain;
pub mod textures;
pub mod wind;
