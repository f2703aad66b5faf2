//! The Bevy adapter of `walk`: [`WalkPlugin`] and its [`WalkSystems`].

use bevy::prelude::*;

use crate::rig::RigSystems;
use crate::roam::RoamSystems;

use super::camera;
use super::{WalkCamera, WalkSettings, steer_first_person, steer_orbit, toggle_view};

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
