//! Click-to-roam: a primary click on [`RoamGround`] sends every [`ClickToRoam`] entity
//! there (needs Bevy's picking with a backend such as `MeshPickingPlugin`; the system is
//! added by [`RoamPlugin`](super::RoamPlugin) when picking is present). A press and release
//! more than [`CLICK_SLOP`] pixels apart is a drag (reposing a bone, say), not a click.

use std::collections::HashMap;

use bevy::picking::events::{Click, Pointer, Press};
use bevy::picking::pointer::{PointerButton, PointerId};
use bevy::prelude::*;

use super::agent::Roam;
use super::map::RoamGround;

/// Clicking the ground sets this entity's [`Roam::target`] to the clicked point.
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_walkthrough::prelude::*;
///
/// fn spawn(mut commands: Commands) {
///     commands.spawn((Transform::default(), Roam::idle(), ClickToRoam));
/// }
/// App::new()
///     .add_plugins((DefaultPlugins, MeshPickingPlugin, RoamPlugin))
///     .add_systems(Startup, spawn)
///     .run();
/// ```
#[derive(Component, Debug, Default, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Component, Default, Debug, Clone, PartialEq)]
pub struct ClickToRoam;

/// The world point of a primary click on `RoamGround` (the clicked mesh or any ancestor
/// marked), if the click is one.
pub fn ground_click(
    click: &Pointer<Click>,
    grounds: &Query<(), With<RoamGround>>,
    parents: &Query<&ChildOf>,
) -> Option<Vec3> {
    if click.event.button != PointerButton::Primary {
        return None;
    }
    let point = click.event.hit.position?;
    let mut up = std::iter::once(click.entity).chain(parents.iter_ancestors(click.entity));
    up.any(|e| grounds.contains(e)).then_some(point)
}

/// How far (logical pixels) the pointer may move between press and release for a click.
pub const CLICK_SLOP: f32 = 6.0;

/// Sends every [`ClickToRoam`] entity to the latest ground click (drags aside).
pub fn roam_to_clicks(
    mut presses: MessageReader<Pointer<Press>>,
    mut clicks: MessageReader<Pointer<Click>>,
    grounds: Query<(), With<RoamGround>>,
    parents: Query<&ChildOf>,
    mut agents: Query<&mut Roam, With<ClickToRoam>>,
    mut pressed_at: Local<HashMap<PointerId, Vec2>>,
) {
    for press in presses.read() {
        if press.event.button == PointerButton::Primary {
            pressed_at.insert(press.pointer_id, press.pointer_location.position);
        }
    }
    let (mut target, mut released) = (None, Vec::new());
    for click in clicks.read() {
        let still = pressed_at
            .get(&click.pointer_id)
            .is_none_or(|p| p.distance(click.pointer_location.position) <= CLICK_SLOP);
        if let Some(point) = ground_click(click, &grounds, &parents) {
            released.push(click.pointer_id);
            if still {
                target = Some(point);
            }
        }
    }
    // A press serves the clicks of its release (touch pointers come and go).
    for pointer in released {
        pressed_at.remove(&pointer);
    }
    let Some(point) = target else {
        return;
    };
    for mut roam in &mut agents {
        roam.target = Some(point);
    }
}
