//! examples/quickstart.rs: the README's "add to your game" (kept identical by a test).
use bevy::prelude::*;
use bevy_walkthrough::prelude::*;

fn spawn(mut commands: Commands, assets: Res<AssetServer>) {
    // A .3ds scene (any scene: glTF works the same), fitted to 1.5 m, standing at the origin.
    commands.spawn((
        WorldAssetRoot(assets.load("models/fels.3ds#Scene0")),
        Placement::new(Fit::Height(1.5)).at(Vec3::ZERO),
    ));
    // The plugins add no camera or light of their own: a game has its own. Here, a camera
    // you walk with (WASD, right-drag to look, Tab for the orbit view) and a sun.
    commands.spawn((
        Camera3d::default(),
        WalkCamera::default(),
        Transform::from_xyz(0.0, 1.7, 5.0).looking_at(Vec3::new(0.0, 0.75, 0.0), Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight {
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(4.0, 8.0, 3.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
}

fn main() {
    App::new()
        .add_plugins((DefaultPlugins, WalkthroughPlugins))
        .add_systems(Startup, spawn)
        .run();
}
