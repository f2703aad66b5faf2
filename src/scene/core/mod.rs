//! The pure kernel of `scene`: plain Rust and glam, no Bevy (the architecture test checks).

pub mod texture_lookup;
pub mod three_ds;
