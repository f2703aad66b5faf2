//! `--input-report DIR`: what an example prints and saves for the real-input check of
//! `.ci/run` (`.ci/real_input`), which drives the window with the OS pointer and keys
//! (`xdotool` under Xvfb) the way a user does.
//!
//! One JSON object a line on stdout:
//! 1. `{"event": "ready"}` once the example says its scene is ready ([`InputReport::ready`]);
//! 2. when the [`Reported`] character is paused for editing (the user pressed the pause key),
//!    `DIR/before.png` is saved and `{"event": "paused", "press", "to", ...}` printed: where
//!    the forearm (left or right, whichever is longer on screen) shows (a point the ray cast
//!    finds it at) and a point to drag it to (300 px across the bone, upwards);
//!    When neither forearm shows (the upper arm or the hand hides it), `{"event": "retry"}`
//!    asks for a resume (`{"event": "resumed"}` once seen) and a new pause instead;
//! 3. a few frames after a bone drag ends, `DIR/after.png` is saved and
//!    `{"event": "dragged", "selected", "euler_before", "euler_after", "turned_degrees",
//!    "drag_px", "eq10_degrees", "eq10_axis_agreement" (cosine between the joint's turn in
//!    the world and the one eq. 10 gives for the drag from "press" to "to"),
//!    "paused", "hand_before", "hand_after", "still" (the head), ...}` printed, and the app
//!    exits.
//!
//! Nothing here moves the pointer or edits the pose: the OS input does.

use std::path::PathBuf;

use bevy::camera::NormalizedRenderTarget;
use bevy::picking::pointer::Location;
use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::window::{PrimaryWindow, WindowRef};
use bevy_walkthrough::rig::{BoneRayCast, PoseEditing, PoseEditor, Rig};

/// The character whose forearm the check drags.
#[derive(Component, Debug, Default)]
pub struct Reported;

/// State of the report.
#[derive(Resource, Debug)]
pub struct InputReport {
    /// Where the screenshots go.
    pub dir: PathBuf,
    /// Set by the example once its scene is loaded.
    pub ready: bool,
    stage: Stage,
    before: Option<Before>,
    /// The drag the check is asked to make (`to − press`).
    drag: Vec2,
    /// "Left" or "Right": the forearm that shows longer on screen when paused.
    side: Option<&'static str>,
    /// Where on it to press.
    press: Vec2,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Stage {
    Loading,
    Ready,
    Settling(u32),
    Retry,
    Armed,
    Dragging,
    Released(u32),
    Done,
}

/// What the check compares against, taken when the character was paused.
#[derive(Debug, Clone, Copy)]
struct Before {
    rotation: Quat,
    world: Quat,
    hand: Vec2,
}

impl InputReport {
    /// A report saving its pictures in `dir` (created).
    pub fn new(dir: PathBuf) -> Self {
        if let Err(e) = std::fs::create_dir_all(&dir) {
            eprintln!("cannot create {}: {e}", dir.display());
        }
        Self {
            dir,
            ready: false,
            stage: Stage::Loading,
            before: None,
            drag: Vec2::ZERO,
            side: None,
            press: Vec2::ZERO,
        }
    }
}

/// Adds the report's system when the app has an [`InputReport`].
pub fn plugin(app: &mut App) {
    app.add_systems(
        Update,
        report
            .run_if(resource_exists::<InputReport>)
            .after(bevy_walkthrough::rig::RigSystems::Pointer),
    );
}

/// Frames to wait after a pause or a release before the picture (the pose and the
/// highlight settle, the frame is presented).
const SETTLE: u32 = 8;

/// Screen positions of the forearm's ends and of the head (which the drag leaves alone).
struct Limb {
    elbow: Vec2,
    hand: Vec2,
    head: Vec2,
}

#[allow(clippy::too_many_arguments)]
fn report(
    mut report: ResMut<InputReport>,
    editor: Res<PoseEditor>,
    characters: Query<(&Rig, Has<PoseEditing>), With<Reported>>,
    globals: Query<&GlobalTransform>,
    transforms: Query<&Transform>,
    cameras: Query<(&Camera, &GlobalTransform)>,
    windows: Query<(Entity, &Window), With<PrimaryWindow>>,
    mut bones: BoneRayCast,
    mut commands: Commands,
) {
    let Ok((window_entity, window)) = windows.single() else {
        return;
    };
    let window = window.size();
    let Ok((rig, editing)) = characters.single() else {
        return;
    };
    let on_screen = |joint: usize| {
        let (camera, eye) = cameras.iter().find(|(c, _)| c.is_active)?;
        let at = globals.get(rig.joints[joint]).ok()?.translation();
        camera.world_to_viewport(eye, at).ok()
    };
    let find = |name: &str| rig.skeleton.find(name);
    let forearm = |side: &str| {
        Some((
            find(&format!("{side}ForeArm"))?,
            find(&format!("{side}Hand"))?,
        ))
    };
    let side = report.side.unwrap_or("Left");
    let (Some((elbow, hand)), Some(head)) = (forearm(side), find("Head")) else {
        return;
    };
    let limb = || {
        Some(Limb {
            elbow: on_screen(elbow)?,
            hand: on_screen(hand)?,
            head: on_screen(head)?,
        })
    };
    let rotation = transforms
        .get(rig.joints[elbow])
        .map_or(Quat::IDENTITY, |t| t.rotation);
    let world_rotation = globals
        .get(rig.joints[elbow])
        .map_or(Quat::IDENTITY, |g| g.rotation());
    let camera_rotation = cameras
        .iter()
        .find(|(c, _)| c.is_active)
        .map_or(Quat::IDENTITY, |(_, g)| g.rotation());
    report.stage = match report.stage {
        Stage::Loading if report.ready => {
            println!("{{\"event\": \"ready\"}}");
            Stage::Ready
        }
        Stage::Ready if editing => Stage::Settling(0),
        Stage::Settling(n) if n < SETTLE => Stage::Settling(n + 1),
        Stage::Settling(_) if report.side.is_none() => {
            // The forearm the check presses: of those the ray cast finds somewhere along the
            // bone (not hidden by the upper arm or the hand), the longer on screen.
            let Some(target) = WindowRef::Primary.normalize(Some(window_entity)) else {
                return;
            };
            let mut best: Option<(f32, &'static str, Vec2)> = None;
            for side in ["Left", "Right"] {
                let Some((e, h)) = forearm(side) else {
                    continue;
                };
                let (Some(a), Some(b)) = (on_screen(e), on_screen(h)) else {
                    continue;
                };
                let mut hits = |p: Vec2| {
                    let location = Location {
                        target: NormalizedRenderTarget::Window(target),
                        position: p,
                    };
                    bones
                        .bone_at(&location)
                        .is_some_and(|hit| hit.bone.joint == e)
                };
                // A point where the forearm is hit 2 px round it too (a press a pixel off
                // still lands on it).
                let along = [0.7, 0.8, 0.6, 0.9, 0.5, 0.4, 0.95, 0.3].map(|t| a.lerp(b, t));
                let round = [Vec2::ZERO, Vec2::X, -Vec2::X, Vec2::Y, -Vec2::Y].map(|d| d * 2.0);
                let press = along
                    .into_iter()
                    .find(|&p| round.iter().all(|&d| hits(p + d)));
                if let Some(press) = press
                    && best.is_none_or(|(length, ..)| a.distance(b) > length)
                {
                    best = Some((a.distance(b), side, press));
                }
            }
            match best {
                Some((_, side, press)) => {
                    report.side = Some(side);
                    report.press = press;
                    Stage::Settling(SETTLE)
                }
                None => {
                    // Both forearms hidden in this pose: the user resumes and pauses again.
                    println!("{{\"event\": \"retry\"}}");
                    Stage::Retry
                }
            }
        }
        Stage::Retry if !editing => {
            println!("{{\"event\": \"resumed\"}}");
            Stage::Ready
        }
        Stage::Settling(_) => {
            let Some(limb) = limb() else {
                return;
            };
            report.before = Some(Before {
                rotation,
                world: world_rotation,
                hand: limb.hand,
            });
            let press = report.press;
            let across = (limb.hand - limb.elbow).perp().normalize_or(Vec2::Y);
            let across = if across.y > 0.0 { -across } else { across };
            // Eq. (10) turns a joint 90° for a drag across the whole window: 300 px is about
            // 20° in a 1280 × 720 window.
            let to = (press + across * 300.0).clamp(Vec2::splat(20.0), window - 20.0);
            report.drag = to.round() - press.round();
            let line = format!(
                "{{\"event\": \"paused\", \"joint\": \"{side}ForeArm\", \"press\": {}, \"to\": {}, \"elbow\": {}, \"hand\": {}, \"still\": {}, \"euler\": {}}}",
                json(press),
                json(to),
                json(limb.elbow),
                json(limb.hand),
                json(limb.head),
                euler(&editor, rotation),
            );
            shoot(&mut commands, report.dir.join("before.png"), line, false);
            Stage::Armed
        }
        Stage::Armed if editor.drag.is_some() => Stage::Dragging,
        Stage::Dragging if editor.drag.is_none() => Stage::Released(0),
        Stage::Released(n) if n < SETTLE => Stage::Released(n + 1),
        Stage::Released(_) => {
            let (Some(limb), Some(before)) = (limb(), report.before) else {
                return;
            };
            let selected = editor.selected.map(|s| rig.joint_name(s.joint).to_owned());
            // The turn in the world against eq. (10)'s for the drag asked for.
            let turn = world_rotation * before.world.inverse();
            let wanted = editor.eq10(window).rotation(report.drag, camera_rotation);
            let line = format!(
                "{{\"event\": \"dragged\", \"selected\": {:?}, \"euler_before\": {}, \"euler_after\": {}, \"turned_degrees\": {:.2}, \"drag_px\": {}, \"eq10_degrees\": {:.2}, \"eq10_axis_agreement\": {:.3}, \"paused\": {editing}, \"hand_before\": {}, \"hand_after\": {}, \"elbow\": {}, \"still\": {}}}",
                selected.unwrap_or_default(),
                euler(&editor, before.rotation),
                euler(&editor, rotation),
                before.rotation.angle_between(rotation).to_degrees(),
                json(report.drag),
                wanted.angle_between(Quat::IDENTITY).to_degrees(),
                axis(turn).dot(axis(wanted)),
                json(before.hand),
                json(limb.hand),
                json(limb.elbow),
                json(limb.head),
            );
            shoot(&mut commands, report.dir.join("after.png"), line, true);
            Stage::Done
        }
        stage => stage,
    };
}

/// The unit axis of a rotation (its angle taken in [0, π]), zero for none.
fn axis(q: Quat) -> Vec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let (axis, angle) = q.to_axis_angle();
    if angle.abs() < 1e-6 {
        Vec3::ZERO
    } else {
        axis * angle.signum()
    }
}

fn json(p: Vec2) -> String {
    format!("[{:.1}, {:.1}]", p.x, p.y)
}

/// A rotation's Euler angles in the editor's order, degrees, as JSON.
fn euler(editor: &PoseEditor, rotation: Quat) -> String {
    let e = editor.order.to_euler(rotation).map(f32::to_degrees);
    format!("[{:.2}, {:.2}, {:.2}]", e[0], e[1], e[2])
}

/// Saves the window to `path`, then prints `line` (and exits when `last`).
fn shoot(commands: &mut Commands, path: PathBuf, line: String, last: bool) {
    commands.spawn(Screenshot::primary_window()).observe(
        move |shot: On<ScreenshotCaptured>, mut exit: MessageWriter<AppExit>| {
            let saved = shot
                .image
                .clone()
                .try_into_dynamic()
                .map_err(|e| e.to_string())
                .and_then(|image| image.to_rgb8().save(&path).map_err(|e| e.to_string()));
            if let Err(e) = saved {
                eprintln!("cannot save {}: {e}", path.display());
                exit.write(AppExit::error());
                return;
            }
            println!("{line}");
            if last {
                exit.write(AppExit::Success);
            }
        },
    );
}
