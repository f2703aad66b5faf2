//! The Bevy adapter of `film`: camera paths as assets, a camera following one, and a
//! recorder making one from a camera's motion.

use std::path::PathBuf;

use bevy::asset::io::Reader;
use bevy::asset::{AssetLoader, LoadContext};
use bevy::prelude::*;
use bevy::transform::TransformSystems;

use super::movie::{MovieFinished, MovieRecorder, abandon_movie, drive_movies, start_movie};
use super::path::{Aim, CameraPath, PathError, PathKey, Tcb, Timing};
use super::stereo_rig::{StereoEye, StereoRig, toggle_stereo, update_stereo_rigs};
use crate::rig::RigSystems;
use crate::scene::SceneSystems;
use crate::tiles::TilesSystems;

/// Camera paths, the camera following one, and the path recorder.
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_walkthrough::film::{FilmPlugin, FollowPath};
///
/// fn shoot(mut commands: Commands, assets: Res<AssetServer>) {
///     commands.spawn((Camera3d::default(), FollowPath::new(assets.load("paths/meadow.campath.ron"))));
/// }
/// App::new().add_plugins((DefaultPlugins, FilmPlugin)).add_systems(Startup, shoot).run();
/// ```
#[derive(Debug, Default, Clone, Copy)]
pub struct FilmPlugin;

/// The film systems, in `PostUpdate` after placement and the pose check, before the tiles
/// camera is read and transforms propagate (a path overrides what steered the camera during
/// `Update`).
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FilmSystems {
    /// [`FollowPath`] cameras are placed.
    Follow,
    /// [`PathRecorder`]s take keys.
    Record,
    /// [`StereoRig`](super::StereoRig)s switch and place their eye cameras (after
    /// `Follow` set the rig camera's field of view).
    Stereo,
    /// [`MovieRecorder`](super::MovieRecorder)s settle, ask for this frame's pictures and
    /// collect the written ones (after every camera is placed).
    Movie,
}

impl Plugin for FilmPlugin {
    fn build(&self, app: &mut App) {
        app.init_asset::<CameraPathAsset>()
            .init_asset_loader::<CameraPathLoader>()
            .add_message::<PathRecorded>()
            .add_message::<MovieFinished>()
            .add_observer(start_movie)
            .add_observer(abandon_movie)
            .add_systems(PostUpdate, drive_movies.in_set(FilmSystems::Movie))
            .configure_sets(
                PostUpdate,
                (
                    FilmSystems::Follow,
                    FilmSystems::Record,
                    FilmSystems::Stereo,
                    FilmSystems::Movie,
                )
                    .chain()
                    .after(SceneSystems::Place)
                    .after(RigSystems::Check)
                    .before(TilesSystems::Load)
                    .before(TransformSystems::Propagate),
            )
            .configure_sets(
                PostUpdate,
                FilmSystems::Stereo.before(bevy::camera::CameraUpdateSystems),
            )
            .add_systems(
                PostUpdate,
                (toggle_stereo, update_stereo_rigs)
                    .chain()
                    .in_set(FilmSystems::Stereo),
            )
            .add_systems(
                PostUpdate,
                (follow_paths, follow_chases)
                    .chain()
                    .in_set(FilmSystems::Follow),
            )
            .add_systems(PostUpdate, record_paths.in_set(FilmSystems::Record))
            .register_type::<FollowPath>()
            .register_type::<PathRecorder>()
            .register_type::<Chase>()
            .register_type::<StereoRig>()
            .register_type::<StereoEye>()
            .register_type::<MovieRecorder>();
    }
}

/// A [`CameraPath`] as an asset (files ending `.campath.ron`).
#[derive(Asset, TypePath, Debug, Clone, PartialEq)]
pub struct CameraPathAsset(pub CameraPath);

/// Reads `.campath.ron` files: `(timing: Keys, keys: [(time: 0.0, position: (0, 1.7, 8), aim:
/// LookAt(target: (0, 1, 0), roll: 0.0), fov_y: 0.8), …])`.
#[derive(Debug, Default, Clone, Copy, TypePath)]
pub struct CameraPathLoader;

/// Why a camera path file did not load.
#[derive(Debug, thiserror::Error)]
pub enum CameraPathLoadError {
    /// The bytes could not be read.
    #[error("could not read the file: {0}")]
    Io(#[from] std::io::Error),
    /// Not a RON camera path, or keys that make no path.
    #[error("not a camera path: {0}")]
    Ron(#[from] ron::error::SpannedError),
}

impl AssetLoader for CameraPathLoader {
    type Asset = CameraPathAsset;
    type Settings = ();
    type Error = CameraPathLoadError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        _load_context: &mut LoadContext<'_>,
    ) -> Result<CameraPathAsset, CameraPathLoadError> {
        let mut bytes = Vec::new();
        reader.read_to_end(&mut bytes).await?;
        Ok(CameraPathAsset(ron::de::from_bytes(&bytes)?))
    }

    fn extensions(&self) -> &[&str] {
        &["campath.ron"]
    }
}

/// Moves this camera along a path by virtual time (position, rotation and, for a perspective
/// projection, the field of view).
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(Component, Debug, Clone)]
pub struct FollowPath {
    /// The path.
    pub path: Handle<CameraPathAsset>,
    /// Seconds into the path.
    pub time: f32,
    /// Advance `time` by the virtual clock.
    pub playing: bool,
    /// Start again at the end.
    pub looped: bool,
}

impl FollowPath {
    /// Plays `path` from its start, once.
    pub fn new(path: Handle<CameraPathAsset>) -> Self {
        Self {
            path,
            time: 0.0,
            playing: true,
            looped: false,
        }
    }
}

/// Places every [`FollowPath`] camera.
pub fn follow_paths(
    time: Res<Time>,
    paths: Res<Assets<CameraPathAsset>>,
    mut cameras: Query<(&mut FollowPath, &mut Transform, Option<&mut Projection>)>,
) {
    for (mut follow, mut transform, projection) in &mut cameras {
        let Some(CameraPathAsset(path)) = paths.get(&follow.path) else {
            continue;
        };
        if follow.playing {
            follow.time += time.delta_secs();
            let d = path.duration();
            if follow.looped && d > 0.0 {
                follow.time = follow.time.rem_euclid(d);
            }
        }
        let start = path.keys()[0].time;
        let pose = path.sample(start + follow.time);
        transform.translation = pose.position;
        transform.rotation = pose.rotation;
        if let Some(mut projection) = projection
            && let Projection::Perspective(p) = projection.as_mut()
        {
            p.fov = pose.fov_y;
        }
    }
}

/// Records this camera's motion as a [`CameraPath`] (or, with [`Chase`], a chase path behind
/// another entity): `toggle` starts and stops, a key is taken every `interval` seconds of
/// virtual time (and at the stop), and at the stop the path is written to `file` (RON, when
/// set) and announced as [`PathRecorded`].
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(Component, Debug, Clone)]
pub struct PathRecorder {
    /// The key that starts and stops recording.
    pub toggle: KeyCode,
    /// Seconds between keys.
    pub interval: f32,
    /// Where to save the path (`.campath.ron`), if anywhere.
    pub file: Option<PathBuf>,
    /// Recording now.
    pub recording: bool,
    /// Keys so far.
    #[reflect(ignore)]
    pub keys: Vec<PathKey>,
    /// Seconds since recording started.
    pub elapsed: f32,
    /// Record a chase path behind another entity instead of this camera's own motion.
    pub chase: Option<Chase>,
}

/// A chase camera: `distance` behind `subject` along its direction of travel (its motion
/// across the ground, eased over `lag` seconds; −Z of the subject before it moves), `height`
/// above it, looking at the point `look_height` above it.
///
/// On a camera it follows live (in [`FilmSystems::Follow`], by virtual time, so a
/// [`MovieRecorder`](super::MovieRecorder) films it frame-exactly); in
/// [`PathRecorder::chase`] it is recorded as look-at keys, so the path keeps the subject in
/// view between them.
#[derive(Component, Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Component, Debug, Clone, PartialEq)]
pub struct Chase {
    /// The entity followed (a roaming character, say).
    pub subject: Entity,
    /// Distance behind it.
    pub distance: f32,
    /// Camera height above it.
    pub height: f32,
    /// Height above it of the point looked at.
    pub look_height: f32,
    /// Seconds over which the camera swings round behind a turning subject (0: at once).
    pub lag: f32,
    /// Where the subject was last, and the heading followed.
    #[reflect(ignore)]
    pub last: Option<(Vec3, Vec3)>,
}

impl Chase {
    /// Follows `subject` 6 m behind, 2.5 m up, looking at a point 1 m above it, swinging
    /// round over 1 s.
    pub fn new(subject: Entity) -> Self {
        Self {
            subject,
            distance: 6.0,
            height: 2.5,
            look_height: 1.0,
            lag: 1.0,
            last: None,
        }
    }

    /// The camera position and look-at target for the subject at `at` with forward
    /// `fallback`, `dt` seconds after the last call.
    fn place(&mut self, at: Vec3, fallback: Vec3, dt: f32) -> (Vec3, Vec3) {
        let across = |v: Vec3| Vec3::new(v.x, 0.0, v.z);
        let heading = match self.last {
            Some((before, heading)) => match across(at - before).try_normalize() {
                Some(travel) => {
                    let k = if self.lag > 0.0 {
                        1.0 - (-dt / self.lag).exp()
                    } else {
                        1.0
                    };
                    heading.lerp(travel, k).try_normalize().unwrap_or(travel)
                }
                None => heading,
            },
            None => across(fallback).try_normalize().unwrap_or(Vec3::NEG_Z),
        };
        self.last = Some((at, heading));
        (
            at - heading * self.distance + Vec3::Y * self.height,
            at + Vec3::Y * self.look_height,
        )
    }
}

/// Where a chased subject is: drawn, set, and whether it has a parent.
type Subject = (
    &'static GlobalTransform,
    Option<&'static Transform>,
    Has<ChildOf>,
);

/// Places every [`Chase`] camera behind its subject (where it is this frame when it is a
/// root entity, else where it was drawn last frame).
pub fn follow_chases(
    time: Res<Time>,
    mut cameras: Query<(&mut Chase, &mut Transform), Without<FollowPath>>,
    subjects: Query<Subject, Without<Chase>>,
) {
    for (mut chase, mut transform) in &mut cameras {
        let Ok((global, local, child)) = subjects.get(chase.subject) else {
            continue;
        };
        let at = match local {
            Some(t) if !child => *t,
            _ => global.compute_transform(),
        };
        let (eye, target) = chase.place(at.translation, at.forward().into(), time.delta_secs());
        *transform = Transform::from_translation(eye).looking_at(target, Vec3::Y);
    }
}

impl Default for PathRecorder {
    fn default() -> Self {
        Self {
            toggle: KeyCode::F9,
            interval: 0.5,
            file: None,
            recording: false,
            keys: Vec::new(),
            elapsed: 0.0,
            chase: None,
        }
    }
}

/// A [`PathRecorder`] stopped: its path (or why the keys make none), and where it was saved.
#[derive(Message, Debug, Clone)]
pub struct PathRecorded {
    /// The recording camera.
    pub camera: Entity,
    /// The path, or why the keys make none.
    pub path: Result<CameraPath, PathError>,
    /// The file written, or why writing failed (`None` when no file was asked for).
    pub saved: Option<Result<PathBuf, String>>,
}

/// Starts, feeds and stops every [`PathRecorder`].
pub fn record_paths(
    time: Res<Time>,
    keyboard: Option<Res<ButtonInput<KeyCode>>>,
    mut recorders: Query<(
        Entity,
        &mut PathRecorder,
        &GlobalTransform,
        Option<&Projection>,
    )>,
    subjects: Query<&GlobalTransform>,
    mut recorded: MessageWriter<PathRecorded>,
) {
    for (camera, mut rec, global, projection) in &mut recorders {
        let pressed = keyboard
            .as_ref()
            .is_some_and(|k| k.just_pressed(rec.toggle));
        let (_, rotation, position) = global.to_scale_rotation_translation();
        let fov_y = match projection {
            Some(Projection::Perspective(p)) => p.fov,
            _ => PerspectiveProjection::default().fov,
        };
        let subject = rec
            .chase
            .and_then(|c| subjects.get(c.subject).ok().copied());
        let interval = rec.interval;
        let key = |rec: &mut PathRecorder, time: f32| {
            let (position, aim) = match (rec.chase.as_mut(), subject) {
                (Some(chase), Some(s)) => {
                    let (eye, target) = chase.place(s.translation(), s.forward().into(), interval);
                    (eye, Aim::LookAt { target, roll: 0.0 })
                }
                _ => (position, Aim::Rotation(rotation)),
            };
            PathKey {
                time,
                position,
                aim,
                fov_y,
                tcb: Tcb::default(),
            }
        };
        if !rec.recording {
            if pressed {
                rec.recording = true;
                rec.elapsed = 0.0;
                if let Some(chase) = rec.chase.as_mut() {
                    chase.last = None;
                }
                let first = key(&mut rec, 0.0);
                rec.keys = vec![first];
            }
            continue;
        }
        rec.elapsed += time.delta_secs();
        let last = rec.keys.last().map_or(f32::MIN, |k| k.time);
        // Keys on multiples of the interval (not drifting with the frame times).
        let due = rec.interval.max(1e-3) * rec.keys.len() as f32;
        if pressed || rec.elapsed + 1e-4 >= due {
            let t = rec.elapsed.max(last + 1e-3);
            let next = key(&mut rec, t);
            rec.keys.push(next);
        }
        if pressed {
            rec.recording = false;
            let path = CameraPath::new(std::mem::take(&mut rec.keys), Timing::Keys);
            let saved = rec.file.clone().map(|file| save(&path, file));
            if let Some(Err(e)) = &saved {
                warn!("PathRecorder on {camera}: {e}");
            }
            recorded.write(PathRecorded {
                camera,
                path,
                saved,
            });
        }
    }
}

/// Writes `path` as RON to `file`.
fn save(path: &Result<CameraPath, PathError>, file: PathBuf) -> Result<PathBuf, String> {
    let path = path.as_ref().map_err(ToString::to_string)?;
    let text = ron::ser::to_string_pretty(path, ron::ser::PrettyConfig::default())
        .map_err(|e| e.to_string())?;
    std::fs::write(&file, text).map_err(|e| format!("{}: {e}", file.display()))?;
    Ok(file)
}
