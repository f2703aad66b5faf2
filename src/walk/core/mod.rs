//! The pure kernel of `walk`: plain Rust and glam, no Bevy (the architecture test checks).

pub mod steer;
