//! [`ScenePlugin`]: registers the `.3ds` loader and the placement systems.

use bevy::mesh::mark_3d_meshes_as_changed_if_their_assets_changed;
use bevy::prelude::*;

use super::loader::{EXTENSIONS, ThreeDs, ThreeDsAutoplay, ThreeDsCamera, ThreeDsLoader};
use super::placement::{self, Anchor, Fit, Placed, Placement};

/// Loads `.3ds` files like glTF and places spawned scenes by their bounding box.
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_walkthrough::prelude::*;
///
/// fn spawn(mut commands: Commands, assets: Res<AssetServer>) {
///     commands.spawn((
///         WorldAssetRoot(assets.load("models/jeep.3ds#Scene0")),
///         Placement::new(Fit::Height(1.5)).at(Vec3::new(2.0, 0.0, 0.0)),
///     ));
/// }
///
/// App::new().add_plugins((DefaultPlugins, ScenePlugin)).add_systems(Startup, spawn).run();
/// ```
#[derive(Debug, Default, Clone, Copy)]
pub struct ScenePlugin;

/// System sets of [`ScenePlugin`].
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SceneSystems {
    /// Starts the keyframer animation of `.3ds` scenes that ask for it ([`Update`], before
    /// [`RigSystems::Prepare`](crate::rig::RigSystems::Prepare): both drive players).
    Autoplay,
    /// Applies pending placements, in [`PostUpdate`] before transform propagation.
    Place,
}

impl Plugin for ScenePlugin {
    fn build(&self, app: &mut App) {
        app.init_asset::<ThreeDs>()
            .preregister_asset_loader::<ThreeDsLoader>(EXTENSIONS)
            .register_type::<ThreeDsCamera>()
            .register_type::<ThreeDsAutoplay>()
            .register_type::<Placement>()
            .register_type::<Placed>()
            .register_type::<Fit>()
            .register_type::<Anchor>()
            .configure_sets(
                Update,
                SceneSystems::Autoplay.before(crate::rig::RigSystems::Prepare),
            )
            .configure_sets(
                PostUpdate,
                SceneSystems::Place.before(TransformSystems::Propagate),
            )
            .add_systems(
                PostUpdate,
                (
                    placement::mark_changed,
                    // Reads mesh handles only, as Bevy's `calculate_bounds` does.
                    placement::apply_placements
                        .ambiguous_with(mark_3d_meshes_as_changed_if_their_assets_changed),
                )
                    .chain()
                    .in_set(SceneSystems::Place),
            )
            .add_systems(Update, start_autoplay.in_set(SceneSystems::Autoplay))
            .add_observer(placement::mark_ready);
    }

    fn finish(&self, app: &mut App) {
        app.init_asset_loader::<ThreeDsLoader>();
    }
}

/// Starts the keyframer animation of scenes loaded with `autoplay`.
fn start_autoplay(
    mut players: Query<(&mut AnimationPlayer, &ThreeDsAutoplay), Added<ThreeDsAutoplay>>,
) {
    for (mut player, autoplay) in &mut players {
        player.play(autoplay.0).repeat();
    }
}
