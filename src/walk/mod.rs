//! Walking through the scene (paper III.G and IV): the viewer's camera, first-person at eye
//! height on the nav grid or orbiting a focus point, and the keys that drive it.
//!
//! | Part | What it does |
//! |---|---|
//! | [`WalkPlugin`] | steers every [`WalkCamera`] after roaming moved it |
//! | [`steer`] | pure maths: head look, walking direction, sliding along walls, orbit |
//! | [`WalkSettings`] | key bindings and sensitivities (the panel's help lists them) |
//! | [`InputOwner`] | whether the panel or the scene owns this frame's mouse and keys |
//!
//! Clicking the ground to roam is the roam module's `ClickToRoam`; put it and a `Roam` on
//! the same camera entity and the head turns the way the roam walks until a walking key
//! takes over.

pub(crate) mod core;

pub use self::core::steer;

mod camera;
mod input;
mod plugin;

pub use camera::{View, WalkCamera, WalkSettings, steer_first_person, steer_orbit, toggle_view};
pub use input::{InputOwner, keyboard_free, pointer_free};
pub use plugin::{WalkPlugin, WalkSystems};
