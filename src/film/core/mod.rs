//! The pure kernel of `film`: plain Rust and glam, no Bevy (the architecture test checks).

pub mod frames;
pub mod path;
pub mod stereo;

#[cfg(test)]
mod tests;
