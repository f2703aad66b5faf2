//! The pure kernel of `lod`: plain Rust and glam, no Bevy (the architecture test checks).

pub mod chain;
pub mod metrics;
pub mod qem;
