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

pub mod steer;

mod camera;
mod input;

pub use camera::{View, WalkCamera, WalkSettings, steer_first_person, steer_orbit, toggle_view};
pub use input::{InputOwner, keyboard_free, pointer_free};

use bevy::prelude::*;

use crate::rig::RigSystems;
use crate::roam::RoamSystems;

/// System sets of [`WalkPlugin`].
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum WalkSystems {
    /// Adopts new cameras, swaps views, walks and orbits ([`Update`], after
    /// [`RoamSystems::Move`] moved the roaming cameras and [`RigSystems::Pointer`] read the
    /// pointer against the camera the frame was drawn with).
    Steer,
}

/// Steers [`WalkCamera`]s: see the module docs.
#[derive(Debug, Default, Clone, Copy)]
pub struct WalkPlugin;

impl Plugin for WalkPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<WalkSettings>()
            .register_type::<WalkCamera>()
            .register_type::<WalkSettings>()
            .configure_sets(
                Update,
                WalkSystems::Steer
                    .after(RoamSystems::Move)
                    .after(RigSystems::Pointer),
            )
            .add_systems(
                Update,
                (
                    camera::adopt_new_cameras,
                    toggle_view,
                    steer_first_person,
                    steer_orbit,
                )
                    .chain()
                    .in_set(WalkSystems::Steer),
            );
    }
}
