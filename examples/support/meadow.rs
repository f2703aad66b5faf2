//! The demo meadow the walkthrough and render_movie share: the procedural meadow of Fig. 5
//! with two `.3ds` rocks, a rigged glTF fox roaming a route and the prototype character
//! playing motion capture, every mesh with generated LODs.

use std::f32::consts::PI;

use bevy::prelude::*;
use bevy_walkthrough::prelude::*;
use bevy_walkthrough::rig::AutoplayMotion;

/// The motion-capture clip the prototype plays (CMU 01_01, see assets/README.md).
const MOCAP: &str = "mocap/cmu_01_01_jumps.bvh";
/// The `.3ds` rock (assimp's fels.3ds) and the glTF fox.
const ROCK: &str = "models/fels.3ds";
const FOX: &str = "models/Fox.glb";
/// Where the fox walks, in turn (landscape space, metres).
const FOX_ROUTE: [Vec2; 4] = [
    Vec2::new(-8.0, 6.0),
    Vec2::new(6.0, 9.0),
    Vec2::new(10.0, -4.0),
    Vec2::new(-6.0, -9.0),
];

/// Spawns the meadow (layout `seed`) and furnishes it once it stands.
pub fn plugin(seed: u64) -> impl Fn(&mut App) {
    move |app: &mut App| {
        app.add_systems(Startup, move |mut commands: Commands| {
            commands.spawn((
                Name::new("Meadow"),
                // Marks the terrain as ground and trunks, stones and water as obstacles.
                Landscape { seed, ..default() },
                AutoLod::default(),
            ));
        })
        .add_systems(Startup, load_motions)
        .add_systems(Update, sample_fox_walk)
        .add_observer(furnish_landscape)
        .add_observer(fox_walks_on);
    }
}

/// The fox (its root walks; the glTF scene is a child turned to face the way it walks).
#[derive(Component)]
pub struct Fox;

/// Once the meadow stands: places the rock, the fox and the prototype on the ground.
fn furnish_landscape(
    spawned: On<LandscapeSpawned>,
    mut commands: Commands,
    assets: Res<AssetServer>,
    grounds: Query<&LandscapeGround>,
    mut editor: ResMut<PoseEditor>,
) {
    let meadow = spawned.entity;
    let Ok(ground) = grounds.get(meadow) else {
        return;
    };
    let on_ground = |x: f32, z: f32| Vec3::new(x, ground.height_at(x, z), z);
    for (x, z, size, turn) in [(5.0, 5.0, 2.4, 0.3), (-9.0, -2.0, 1.6, 2.0)] {
        commands.spawn((
            Name::new("Rock (fels.3ds)"),
            WorldAssetRoot(assets.load(ThreeDsAssetLabel::Scene(0).from_asset(ROCK))),
            Placement::new(Fit::Height(size))
                .rotated(Quat::from_rotation_y(turn))
                .at(on_ground(x, z)),
            RoamObstacle,
            AutoLod::default(),
        ));
    }
    let start = FOX_ROUTE[0];
    commands
        .spawn((
            Name::new("Fox"),
            Fox,
            Transform::from_translation(on_ground(start.x, start.y)),
            Visibility::default(),
            Roam::to(on_ground(FOX_ROUTE[1].x, FOX_ROUTE[1].y)).with_speed(1.1),
        ))
        .with_child((
            WorldAssetRoot(assets.load(GltfAssetLabel::Scene(0).from_asset(FOX))),
            GltfRig {
                meters_per_unit: 0.01,
                ..default()
            },
            Placement::new(Fit::Height(0.75)).rotated(Quat::from_rotation_y(PI)),
            AutoplayMotion::looped("fox walk"),
            // Skinned bodies get LODs too (skinning is kept); bone proxies opt out.
            AutoLod::default(),
        ));
    // The panel and its keys edit the prototype (not the fox) until a bone is picked.
    editor.focus = Some(
        commands
            .spawn((
                Name::new("Prototype"),
                PrototypeCharacter::default(),
                AutoplayMotion::looped("jumps"),
                AutoLod::default(),
                Transform::from_translation(on_ground(0.0, 11.0))
                    .looking_at(on_ground(-3.0, 15.0), Vec3::Y),
            ))
            .id(),
    );
}

/// When the fox arrives, it walks on to the next point of its route.
fn fox_walks_on(
    arrived: On<Arrived>,
    mut foxes: Query<&mut Roam, With<Fox>>,
    mut leg: Local<usize>,
) {
    let Ok(mut roam) = foxes.get_mut(arrived.entity) else {
        return;
    };
    *leg = (*leg + 1) % FOX_ROUTE.len();
    let next = FOX_ROUTE[(*leg + 1) % FOX_ROUTE.len()];
    roam.target = Some(Vec3::new(next.x, arrived.position.y, next.y));
}

fn load_motions(assets: Res<AssetServer>, mut library: ResMut<MotionLibrary>) {
    library.load("jumps", assets.load(MOCAP));
}

/// Samples the fox's own glTF "Walk" animation into the library once its rig exists (the
/// fox's `AutoplayMotion` starts it when it is ready).
fn sample_fox_walk(
    rigs: Query<&Rig, With<GltfRig>>,
    gltfs: Res<Assets<Gltf>>,
    clips: Res<Assets<AnimationClip>>,
    assets: Res<AssetServer>,
    mut library: ResMut<MotionLibrary>,
) {
    let (Some(rig), None) = (rigs.iter().next(), library.get("fox walk")) else {
        return;
    };
    let walk = gltfs
        .get(&assets.load::<Gltf>(FOX))
        .and_then(|g| g.named_animations.get("Walk"))
        .and_then(|h| clips.get(h));
    if let Some(walk) = walk {
        library.insert_sampled("fox walk", rig, walk, 30.0);
    }
}
