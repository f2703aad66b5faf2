//! Headless Bevy apps for tests: assets from a directory, no window, no renderer.

use std::path::Path;
use std::time::Duration;

use bevy::animation::AnimationPlugin;
use bevy::app::Plugins;
use bevy::asset::AssetPlugin;
use bevy::gltf::GltfPlugin;
use bevy::image::ImagePlugin;
use bevy::input::ButtonState;
use bevy::input::InputPlugin;
use bevy::input::keyboard::{Key, KeyboardInput, NativeKey};
use bevy::mesh::MeshPlugin;
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy::world_serialization::WorldSerializationPlugin;

/// A headless app with what `DefaultPlugins` gives a game less the window and the renderer
/// (time, transforms, input, assets read from `dir`, images, meshes, animation, scenes,
/// glTF, `StandardMaterial` assets), 60 fps of manual time, and `plugins`; finished.
pub fn headless_with<M>(dir: &Path, plugins: impl Plugins<M>) -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        TransformPlugin,
        InputPlugin,
        AssetPlugin {
            file_path: dir.to_string_lossy().into_owned(),
            ..default()
        },
        ImagePlugin::default(),
        MeshPlugin,
        AnimationPlugin,
        WorldSerializationPlugin,
        GltfPlugin::default(),
    ))
    .init_asset::<StandardMaterial>()
    // bevy_egui's plugin registers its shaders even where nothing renders.
    .init_asset::<bevy::shader::Shader>()
    .register_type::<MeshMaterial3d<StandardMaterial>>()
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f32(
        1.0 / 60.0,
    )))
    .add_plugins(plugins);
    app.finish();
    app.cleanup();
    app
}

/// [`headless_with`] the crate's `ScenePlugin`.
pub fn headless(dir: &Path) -> App {
    headless_with(dir, bevy_walkthrough::scene::ScenePlugin)
}

/// Updates until `done` holds, panicking after `max` frames.
pub fn run_until(app: &mut App, max: usize, mut done: impl FnMut(&mut World) -> bool) {
    for _ in 0..max {
        app.update();
        if done(app.world_mut()) {
            return;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    panic!("condition not reached in {max} frames");
}

/// A fresh directory under the target dir for one test.
pub fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create test dir");
    dir
}

/// The size of the window-less render target of [`headless_camera`].
pub const VIEW: UVec2 = UVec2::new(800, 600);

/// Makes `camera` (a `Camera`) render to a window-less [`VIEW`]-sized target and fills in
/// what Bevy's renderer would compute for it (target size, projection), so that viewport ↔
/// world conversions and pointer ray casts work in a headless app.
pub fn headless_camera(app: &mut App, camera: Entity) {
    use bevy::camera::{RenderTarget, RenderTargetInfo};
    let world = app.world_mut();
    let projection = world.get::<Projection>(camera).cloned().unwrap_or_default();
    let mut entity = world.entity_mut(camera);
    entity.insert(RenderTarget::None { size: VIEW });
    let mut cam = entity.get_mut::<Camera>().expect("a camera");
    let mut projection = projection;
    projection.update(VIEW.x as f32, VIEW.y as f32);
    cam.computed.clip_from_view = projection.get_clip_from_view();
    cam.computed.target_info = Some(RenderTargetInfo {
        physical_size: VIEW,
        scale_factor: 1.0,
    });
}

/// Lets bone ray casts see entities a headless app never marks visible in a view.
pub fn ray_casts_ignore_visibility(app: &mut App) {
    use bevy::picking::mesh_picking::MeshPickingSettings;
    use bevy::picking::mesh_picking::ray_cast::RayCastVisibility;
    app.insert_resource(MeshPickingSettings {
        require_markers: false,
        ray_cast_visibility: RayCastVisibility::Any,
    });
}

/// Where `point` is seen by `camera`, in pixels of its [`VIEW`].
pub fn on_screen(app: &App, camera: Entity, point: Vec3) -> Vec2 {
    let cam = app.world().get::<Camera>(camera).expect("a camera");
    let global = app.world().get::<GlobalTransform>(camera).expect("placed");
    let p = cam
        .world_to_viewport(global, point)
        .expect("in front of the camera");
    assert!(
        p.cmpge(Vec2::ZERO).all() && p.cmplt(VIEW.as_vec2()).all(),
        "{point} is off screen at {p}"
    );
    p
}

/// Sends the mouse's [`PointerInput`](bevy::picking::pointer::PointerInput) stream as the OS
/// would: the pointer starts at `from`; each entry of `frames` is what arrives in one frame
/// (`Move` deltas move the pointer) and is followed by one update.
pub fn pointer_frames(
    app: &mut App,
    from: Vec2,
    frames: &[&[bevy::picking::pointer::PointerAction]],
) {
    use bevy::camera::NormalizedRenderTarget;
    use bevy::picking::pointer::{Location, PointerAction, PointerId, PointerInput};
    let mut position = from;
    for actions in frames {
        for action in *actions {
            if let PointerAction::Move { delta } = action {
                position += *delta;
            }
            let location = Location {
                target: NormalizedRenderTarget::None {
                    width: VIEW.x,
                    height: VIEW.y,
                },
                position,
            };
            app.world_mut()
                .write_message(PointerInput::new(PointerId::Mouse, location, *action));
        }
        app.update();
    }
}

/// A primary-button drag at `at` by `deltas`: the pointer arrives and presses in one frame,
/// then moves by one delta a frame and is released in a frame of its own.
pub fn drag_at(app: &mut App, at: Vec2, deltas: &[Vec2]) {
    use bevy::picking::pointer::{PointerAction, PointerButton};
    let moves: Vec<[PointerAction; 1]> = deltas
        .iter()
        .map(|&delta| [PointerAction::Move { delta }])
        .collect();
    let mut frames: Vec<&[PointerAction]> = vec![&[
        PointerAction::Move { delta: Vec2::ZERO },
        PointerAction::Press(PointerButton::Primary),
    ]];
    frames.extend(moves.iter().map(|m| &m[..]));
    frames.push(&[PointerAction::Release(PointerButton::Primary)]);
    pointer_frames(app, at, &frames);
}

/// A primary or secondary `Pointer<Click>` on `entity` from the mouse, hit at `point` (if
/// any), as bevy_picking would send it; tests write it as a message to drive click handlers
/// without a window.
pub fn click(
    entity: Entity,
    button: bevy::picking::pointer::PointerButton,
    point: Option<Vec3>,
) -> bevy::picking::events::Pointer<bevy::picking::events::Click> {
    use bevy::camera::NormalizedRenderTarget;
    use bevy::picking::backend::HitData;
    use bevy::picking::events::{Click, Pointer};
    use bevy::picking::pointer::{Location, PointerId};
    let location = Location {
        target: NormalizedRenderTarget::None {
            width: 1,
            height: 1,
        },
        position: Vec2::ZERO,
    };
    let hit = HitData::new(Entity::PLACEHOLDER, 1.0, point, None);
    let event = Click {
        button,
        hit,
        duration: Duration::ZERO,
        count: 1,
    };
    Pointer::new(PointerId::Mouse, location, event, entity)
}

/// Sends a key press or release as the window backend would.
pub fn key(app: &mut App, code: KeyCode, state: ButtonState) {
    app.world_mut().write_message(KeyboardInput {
        key_code: code,
        logical_key: Key::Unidentified(NativeKey::Unidentified),
        state,
        text: None,
        repeat: false,
        window: Entity::PLACEHOLDER,
    });
}
