//! The walkthrough camera (paper IV: the viewer walks through the scene or looks at it from
//! outside): a first-person head that walks on the nav grid at eye height, and an orbit view.
//!
//! Each frame, in [`WalkSystems::Steer`](super::WalkSystems::Steer) after roaming moved its
//! entities:
//! 1. [`toggle_view`]: the view key swaps first-person and orbit;
//! 2. [`steer_first_person`]: mouse look while the look button is held, WASD walking slid
//!    along obstacles of the nav grid ([`RoamMap`]), eye height above its ground; a roam in
//!    progress turns the head the way it walks, and walking keys take over from it;
//! 3. [`steer_orbit`]: the look button drags the view round the focus, the wheel zooms, WASD
//!    pans the focus.
//!
//! The pointer and keys may belong to the panel instead: this module asks [`InputOwner`] and
//! nowhere else.

use bevy::ecs::system::SystemParam;
use bevy::input::mouse::{AccumulatedMouseMotion, AccumulatedMouseScroll, MouseScrollUnit};
use bevy::prelude::*;

use super::input::InputOwner;
use super::steer::{Look, MoveKeys, Orbit, slide, wish_direction, wrap_angle};
use crate::roam::{Roam, RoamMap};

/// Which view a [`WalkCamera`] shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Reflect)]
pub enum View {
    /// Walking at eye height.
    #[default]
    FirstPerson,
    /// Looking at a focus point from outside.
    Orbit,
}

/// A camera the walkthrough steers. Put it on the `Camera3d` entity (with a [`Roam`] and
/// `ClickToRoam` to let clicks on the ground send it walking).
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_walkthrough::prelude::*;
///
/// fn spawn(mut commands: Commands) {
///     commands.spawn((
///         Camera3d::default(),
///         Transform::from_xyz(0.0, 1.7, 8.0),
///         WalkCamera::default(),
///         Roam::idle().with_ground_offset(1.7),
///         ClickToRoam,
///     ));
/// }
/// App::new()
///     .add_plugins((DefaultPlugins, MeshPickingPlugin, WalkthroughPlugins))
///     .add_systems(Startup, spawn)
///     .run();
/// ```
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(Component, Default, Debug, Clone)]
#[require(Transform)]
pub struct WalkCamera {
    /// The view shown.
    pub view: View,
    /// Eye height above the ground (world units).
    pub eye_height: f32,
    /// Walking speed (world units per second); the sprint key doubles it.
    pub speed: f32,
    /// Clearance from obstacles: the nav grid of this radius blocks walking.
    pub radius: f32,
    /// Head direction in first-person view.
    #[reflect(ignore)]
    pub look: Look,
    /// The outside view's state.
    #[reflect(ignore)]
    pub orbit: Orbit,
}

impl Default for WalkCamera {
    fn default() -> Self {
        Self {
            view: View::FirstPerson,
            eye_height: 1.7,
            speed: 3.0,
            radius: 0.3,
            look: Look::default(),
            orbit: Orbit::default(),
        }
    }
}

/// Keys and sensitivities of the walkthrough camera.
#[derive(Resource, Debug, Clone, Reflect)]
#[reflect(Resource, Default, Debug, Clone)]
pub struct WalkSettings {
    /// Walk forward.
    pub forward: KeyCode,
    /// Walk back.
    pub back: KeyCode,
    /// Step left.
    pub left: KeyCode,
    /// Step right.
    pub right: KeyCode,
    /// Held: double speed.
    pub sprint: KeyCode,
    /// Swap first-person and orbit view.
    pub toggle_view: KeyCode,
    /// Held: mouse motion turns the head (or drags the orbit).
    pub look_button: MouseButton,
    /// Radians per pixel of mouse motion.
    pub sensitivity: f32,
    /// Orbit distance factor per wheel line (< 1 zooms in on wheel up).
    pub zoom_factor: f32,
    /// Orbit distance limits.
    pub orbit_distance: (f32, f32),
    /// How fast (1/s) the head turns to face the way a roam walks.
    pub roam_turn_rate: f32,
}

impl Default for WalkSettings {
    fn default() -> Self {
        Self {
            forward: KeyCode::KeyW,
            back: KeyCode::KeyS,
            left: KeyCode::KeyA,
            right: KeyCode::KeyD,
            sprint: KeyCode::ShiftLeft,
            toggle_view: KeyCode::Tab,
            look_button: MouseButton::Right,
            sensitivity: 0.004,
            zoom_factor: 0.9,
            orbit_distance: (1.0, 500.0),
            roam_turn_rate: 6.0,
        }
    }
}

impl WalkSettings {
    /// The walking keys held now.
    fn move_keys(&self, keys: &ButtonInput<KeyCode>) -> MoveKeys {
        let axis = |plus: KeyCode, minus: KeyCode| {
            f32::from(u8::from(keys.pressed(plus))) - f32::from(u8::from(keys.pressed(minus)))
        };
        MoveKeys {
            forward: axis(self.forward, self.back),
            right: axis(self.right, self.left),
        }
    }
}

/// The user's input this frame, already filtered by who owns the pointer and keyboard.
#[derive(Debug, Default)]
struct Gesture {
    keys: MoveKeys,
    sprint: bool,
    look: Vec2,
    zoom: f32,
}

/// What the camera systems read their [`Gesture`] from.
#[derive(SystemParam)]
pub struct GestureInput<'w> {
    settings: Res<'w, WalkSettings>,
    keys: Res<'w, ButtonInput<KeyCode>>,
    buttons: Res<'w, ButtonInput<MouseButton>>,
    motion: Res<'w, AccumulatedMouseMotion>,
    scroll: Res<'w, AccumulatedMouseScroll>,
    owner: InputOwner<'w>,
}

impl GestureInput<'_> {
    /// This frame's gesture: keys unless a text field has them, mouse unless the panel has it.
    fn read(&self) -> Gesture {
        let mut gesture = Gesture::default();
        if !self.owner.panel_owns_keyboard() {
            gesture.keys = self.settings.move_keys(&self.keys);
            gesture.sprint = self.keys.pressed(self.settings.sprint);
        }
        if !self.owner.panel_owns_pointer() {
            if self.buttons.pressed(self.settings.look_button) {
                gesture.look = self.motion.delta;
            }
            gesture.zoom = match self.scroll.unit {
                MouseScrollUnit::Line => self.scroll.delta.y,
                MouseScrollUnit::Pixel => self.scroll.delta.y / 40.0,
            };
        }
        gesture
    }
}

/// Swaps the view of every [`WalkCamera`] when the view key is pressed: the orbit starts
/// looking at what the head looked at, and the head comes back where it was.
pub fn toggle_view(
    settings: Res<WalkSettings>,
    keys: Res<ButtonInput<KeyCode>>,
    owner: InputOwner,
    mut cameras: Query<(&mut WalkCamera, &Transform)>,
) {
    if owner.panel_owns_keyboard() || !keys.just_pressed(settings.toggle_view) {
        return;
    }
    for (mut camera, transform) in &mut cameras {
        camera.view = match camera.view {
            View::FirstPerson => {
                let distance = camera.orbit.distance;
                camera.orbit = Orbit::from_eye(transform.translation, transform.rotation, distance);
                View::Orbit
            }
            View::Orbit => View::FirstPerson,
        };
    }
}

/// Walks and turns first-person cameras; see the module docs.
pub fn steer_first_person(
    time: Res<Time>,
    input: GestureInput,
    map: Option<Res<RoamMap>>,
    mut cameras: Query<(&mut WalkCamera, &mut Transform, Option<&mut Roam>)>,
) {
    let (gesture, settings) = (input.read(), &input.settings);
    let dt = time.delta_secs();
    for (mut camera, mut transform, roam) in &mut cameras {
        if camera.view != View::FirstPerson {
            continue;
        }
        let roaming = roam.as_ref().is_some_and(|r| r.target.is_some());
        if roaming && gesture.look == Vec2::ZERO {
            face_the_way_roamed(
                &mut camera.look,
                transform.rotation,
                settings.roam_turn_rate * dt,
            );
        }
        camera.look.turn(gesture.look, settings.sensitivity);
        let wish = wish_direction(camera.look, gesture.keys);
        if wish != Vec3::ZERO {
            if let Some(mut roam) = roam {
                roam.target = None; // the user takes over from a roam in progress
            }
            let speed = camera.speed * if gesture.sprint { 2.0 } else { 1.0 };
            let walkable = |p: Vec3| {
                map.as_ref()
                    .and_then(|m| m.layer_for(camera.radius))
                    .is_none_or(|layer| layer.is_free_at(p))
            };
            transform.translation = slide(transform.translation, wish * speed * dt, walkable);
            if let Some(ground) = map
                .as_ref()
                .and_then(|m| ground_below(m, camera.radius, transform.translation))
            {
                transform.translation.y = ground + camera.eye_height;
            }
        }
        transform.rotation = camera.look.rotation();
    }
}

/// Eases the head's yaw towards the yaw of `rotation` (which the roam set to face its way).
fn face_the_way_roamed(look: &mut Look, rotation: Quat, amount: f32) {
    let delta = wrap_angle(Look::from_rotation(rotation).yaw - look.yaw);
    look.yaw += delta * amount.clamp(0.0, 1.0);
}

/// The ground height under `p` on the nav grid of `radius`, if the map covers it.
fn ground_below(map: &RoamMap, radius: f32, p: Vec3) -> Option<f32> {
    let nav = map.layer_for(radius)?.nav();
    nav.ground_at(nav.to_grid(p))
}

/// Turns, zooms and pans orbit cameras; see the module docs.
pub fn steer_orbit(
    time: Res<Time>,
    input: GestureInput,
    mut cameras: Query<(&mut WalkCamera, &mut Transform)>,
) {
    let (gesture, settings) = (input.read(), &input.settings);
    let (min, max) = settings.orbit_distance;
    for (mut camera, mut transform) in &mut cameras {
        if camera.view != View::Orbit {
            continue;
        }
        let orbit = &mut camera.orbit;
        orbit.look.turn(gesture.look, settings.sensitivity);
        orbit.zoom(gesture.zoom, settings.zoom_factor, min, max);
        let pan = wish_direction(orbit.look, gesture.keys) * orbit.distance * time.delta_secs();
        orbit.focus += pan * if gesture.sprint { 2.0 } else { 1.0 };
        *transform = Transform::from_translation(orbit.eye()).with_rotation(orbit.look.rotation());
    }
}

/// Starts new [`WalkCamera`]s looking the way their `Transform` looks.
pub(super) fn adopt_new_cameras(
    mut cameras: Query<(&mut WalkCamera, &Transform), Added<WalkCamera>>,
) {
    for (mut camera, transform) in &mut cameras {
        camera.look = Look::from_rotation(transform.rotation);
    }
}
