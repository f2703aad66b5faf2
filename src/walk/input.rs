//! Who owns this frame's mouse and keys: the egui panel or the scene (paper IV: the viewer
//! walks with mouse and keys while the panel edits poses and settings).
//!
//! One rule for every system that reads input ([`InputOwner`]): the pointer belongs to the
//! panel while egui wants it (over a window, or dragging one of its widgets), the keys to a
//! focused egui text field; otherwise both belong to the scene (camera, picking, shortcuts).
//! Built without the `panel` feature there is no egui, and the scene owns everything.

use bevy::ecs::system::SystemParam;
#[cfg(feature = "panel")]
use bevy::prelude::Res;
#[cfg(feature = "panel")]
use bevy_egui::input::EguiWantsInput;

/// Reads who owns this frame's input.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_walkthrough::walk::InputOwner;
///
/// fn shortcuts(owner: InputOwner, keys: Res<ButtonInput<KeyCode>>) {
///     if !owner.panel_owns_keyboard() && keys.just_pressed(KeyCode::KeyR) {
///         // reset something
///     }
/// }
/// # App::new().add_systems(Update, shortcuts);
/// // Without the panel (or while it is not hovered or typed into) the scene owns the input.
/// let mut world = World::new();
/// let owns = world.run_system_cached(|o: InputOwner| o.panel_owns_keyboard() || o.panel_owns_pointer());
/// assert_eq!(owns.unwrap(), false);
/// ```
#[derive(SystemParam)]
pub struct InputOwner<'w> {
    #[cfg(feature = "panel")]
    egui: Option<Res<'w, EguiWantsInput>>,
    #[cfg(not(feature = "panel"))]
    none: std::marker::PhantomData<&'w ()>,
}

impl InputOwner<'_> {
    /// Whether the panel owns the pointer (egui wants it).
    pub fn panel_owns_pointer(&self) -> bool {
        #[cfg(feature = "panel")]
        return self
            .egui
            .as_deref()
            .is_some_and(EguiWantsInput::wants_any_pointer_input);
        #[cfg(not(feature = "panel"))]
        return false;
    }

    /// Whether the panel owns the keys (an egui text field has focus).
    pub fn panel_owns_keyboard(&self) -> bool {
        #[cfg(feature = "panel")]
        return self
            .egui
            .as_deref()
            .is_some_and(EguiWantsInput::wants_any_keyboard_input);
        #[cfg(not(feature = "panel"))]
        return false;
    }
}

/// Run condition: true unless the panel owns the pointer.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_walkthrough::walk::pointer_free;
/// fn orbit() {}
/// App::new().add_systems(Update, orbit.run_if(pointer_free));
/// assert!(World::new().run_system_cached(pointer_free).unwrap(), "no panel: the pointer is free");
/// ```
pub fn pointer_free(owner: InputOwner) -> bool {
    !owner.panel_owns_pointer()
}

/// Run condition: true unless the panel owns the keys.
pub fn keyboard_free(owner: InputOwner) -> bool {
    !owner.panel_owns_keyboard()
}
