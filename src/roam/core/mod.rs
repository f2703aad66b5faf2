//! The pure kernel of `roam`: plain Rust and glam, no Bevy (the architecture test checks).

pub mod astar;
pub mod follow;
pub mod grid;
pub mod hierarchy;
pub mod layers;
pub mod movingai;
pub mod navgrid;
pub(crate) mod query;
pub mod route;
pub mod smoothing;
pub mod table;
