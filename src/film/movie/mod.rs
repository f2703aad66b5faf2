//! Frame-exact movie recording: a [`MovieRecorder`] camera renders, offscreen at the chosen
//! size, one frame per `1 / fps` seconds of virtual time whatever the wall clock, in mono or
//! stereo ([`StereoLayout`]), to a numbered PNG sequence and, through `ffmpeg`, a video.
//!
//! While it runs the app's clock is Bevy's `TimeUpdateStrategy::ManualDuration(1 / fps)`
//! and [`FrameExact`] is present, which makes the crate's plugins finish background work
//! (roaming plans, map and LOD builds) in the frame that starts it. Before the first frame,
//! virtual time stands still until the scene has settled: every `WorldAssetRoot` spawned,
//! no LOD chain pending, no 3D Tiles request in flight, [`MovieRecorder::hold`] off and
//! `settle_frames` identical pictures in a row. While recording, a frame whose content is
//! still arriving by those checks (a tile streamed in, a scene spawned) waits for it with
//! virtual time standing still, so what streams in shows in the same frame on every machine.
//! Frames come back from the GPU with Bevy's `Screenshot`, a few frames late and in any
//! order; the writer thread puts them in order. `drive` is the per-update work.

use std::path::PathBuf;
use std::time::Duration;

use bevy::asset::RenderAssetUsages;
use bevy::camera::RenderTarget;
use bevy::image::Image;
use bevy::prelude::*;
use bevy::render::render_resource::{TextureFormat, TextureUsages};
use bevy::time::TimeUpdateStrategy;

mod drive;

pub(crate) use drive::drive_movies;

use super::frames::{StereoLayout, frame_count};
use super::stereo::Eye;
use super::stereo_rig::{copy_look, eye_camera, far_of, stereo_of};
use super::writer::{Plan, VideoFormat, Writer};

/// Present while a [`MovieRecorder`] runs: work a plugin would move to a task pool is
/// finished in the frame that starts it, so that what a frame shows does not depend on how
/// fast the machine is. Insert it yourself for the same in your own systems' tests.
#[derive(Resource, Debug, Default, Clone, Copy)]
pub struct FrameExact;

impl FrameExact {
    /// A background task's result: waited for while `exact` (a [`FrameExact`] exists), so
    /// it lands in a frame that does not depend on the machine's speed; else only if done.
    pub fn poll<T>(exact: bool, task: &mut bevy::tasks::Task<T>) -> Option<T> {
        if exact {
            Some(bevy::tasks::block_on(task))
        } else {
            bevy::tasks::block_on(bevy::tasks::futures_lite::future::poll_once(task))
        }
    }
}

/// Stereo 3D for a [`MovieRecorder`]: two off-axis eyes (as [`StereoRig`](super::StereoRig)),
/// each rendered at the recorder's size, laid out by `layout`.
#[derive(Debug, Clone, Copy, PartialEq, Reflect)]
#[reflect(Debug, Clone, PartialEq)]
pub struct MovieStereo {
    /// Distance between the eyes (scene units).
    pub interocular: f32,
    /// Distance to the zero-disparity plane.
    pub convergence: f32,
    /// How the eyes are written.
    #[reflect(ignore)]
    pub layout: StereoLayout,
}

impl MovieStereo {
    /// A person's eyes (6.5 cm) converging at 5 m, laid out by `layout`.
    pub fn new(layout: StereoLayout) -> Self {
        Self {
            interocular: 0.065,
            convergence: 5.0,
            layout,
        }
    }
}

/// Records this camera as a film: `frames` frames at `fps` frames per virtual second, each
/// `size` pixels (per eye), into `dir` as `frame_00000.png`… (stereo [`StereoLayout::Separate`]:
/// `left_…`, `right_…`) and, with `video`, `frame.mp4` or `.webm`. It starts once the scene
/// has settled (see the module docs) and ends with [`MovieFinished`]; [`progress`](Self::progress)
/// says how far it is.
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_walkthrough::film::{MovieRecorder, VideoFormat};
///
/// fn shoot(mut commands: Commands) {
///     let recorder = MovieRecorder::new("out/movie", 4.0, 30, UVec2::new(1280, 720))
///         .unwrap()
///         .with_video(VideoFormat::Mp4);
///     commands.spawn((Camera3d::default(), Transform::from_xyz(0.0, 2.0, 8.0), recorder));
/// }
/// ```
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(Component, Debug, Clone)]
pub struct MovieRecorder {
    /// Folder written (created).
    pub dir: PathBuf,
    /// Frames per second of virtual time.
    pub fps: u32,
    /// Frames to record.
    pub frames: u32,
    /// Pixels per eye.
    pub size: UVec2,
    /// Stereo 3D, or mono.
    pub stereo: Option<MovieStereo>,
    /// A video beside the PNGs.
    pub video: Option<VideoFormat>,
    /// Identical pictures in a row that count as a settled scene (0: start at once).
    pub settle_frames: u32,
    /// Frames to wait for the scene to settle before recording anyway (with a warning).
    pub max_settle_frames: u32,
    /// Keep waiting while set (for content of your own still arriving).
    pub hold: bool,
    /// Print a progress bar on standard error.
    pub progress_bar: bool,
    /// How far it is.
    pub progress: MovieProgress,
}

/// How far a [`MovieRecorder`] is.
#[derive(Debug, Clone, Default, PartialEq, Reflect)]
#[reflect(Debug, Clone, Default, PartialEq)]
pub struct MovieProgress {
    /// What it is doing.
    pub phase: MoviePhase,
    /// Frames on disk.
    pub written: u32,
    /// Frames asked for.
    pub total: u32,
    /// Wall-clock seconds per frame written, averaged.
    pub seconds_per_frame: f32,
}

/// A [`MovieRecorder`]'s phase.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Reflect)]
#[reflect(Debug, Clone, Default, PartialEq)]
pub enum MoviePhase {
    /// Waiting for the scene to settle (virtual time stands still).
    #[default]
    Settling,
    /// Frames are being rendered.
    Recording,
    /// All frames rendered, the last ones being written.
    Writing,
    /// Finished (see [`MovieFinished`]).
    Done,
    /// Stopped by an error (see [`MovieFinished`]); the frames written are kept.
    Failed,
}

impl MovieRecorder {
    /// `seconds × fps` frames (rounded) of `size` pixels into `dir`, mono, PNG only.
    pub fn new(
        dir: impl Into<PathBuf>,
        seconds: f64,
        fps: u32,
        size: UVec2,
    ) -> Result<Self, String> {
        let frames = frame_count(seconds, fps).map_err(|e| e.to_string())?;
        Ok(Self {
            dir: dir.into(),
            fps,
            frames,
            size,
            stereo: None,
            video: None,
            settle_frames: 3,
            max_settle_frames: 1200,
            hold: false,
            progress_bar: true,
            progress: MovieProgress {
                total: frames,
                ..default()
            },
        })
    }

    /// Records in stereo.
    pub fn with_stereo(mut self, stereo: MovieStereo) -> Self {
        self.stereo = Some(stereo);
        self
    }

    /// Also encodes a video with `ffmpeg`.
    pub fn with_video(mut self, video: VideoFormat) -> Self {
        self.video = Some(video);
        self
    }

    fn check(&self) -> Result<(), String> {
        if self.fps == 0 || self.fps > 1000 {
            return Err(format!("{} fps is not between 1 and 1000", self.fps));
        }
        let ok = 1..=16384;
        if !ok.contains(&self.size.x) || !ok.contains(&self.size.y) {
            return Err(format!(
                "a {}×{} frame is not between 1 and 16384 pixels a side",
                self.size.x, self.size.y
            ));
        }
        if self.frames == 0 {
            return Err("no frames to record".into());
        }
        Ok(())
    }
}

/// A [`MovieRecorder`] finished: the folder and videos written, or why it stopped (its
/// frames written so far are kept).
#[derive(Message, Debug, Clone)]
pub struct MovieFinished {
    /// The recording camera.
    pub camera: Entity,
    /// The folder, the frames written and the video files, or the error.
    pub result: Result<MovieSummary, String>,
}

/// What a finished [`MovieRecorder`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct MovieSummary {
    /// The folder.
    pub dir: PathBuf,
    /// Frames written.
    pub frames: u32,
    /// Video files written.
    pub videos: Vec<PathBuf>,
    /// Wall-clock seconds per frame, averaged.
    pub seconds_per_frame: f32,
}

/// A running recording (beside its [`MovieRecorder`]).
#[derive(Component)]
pub(crate) struct MovieRun {
    writer: Writer,
    /// One render target per eye.
    targets: Vec<Handle<Image>>,
    eyes: Vec<Entity>,
    step: Step,
    /// The camera's own target and activity, put back at the end.
    own_target: RenderTarget,
    was_active: bool,
    /// Seconds from the first frame written to the last.
    seconds: f32,
    /// Frames written when the progress bar was last drawn.
    shown: Option<u32>,
}

/// Seconds per frame from the time between the first and the `written`-th frame.
fn per_frame(seconds: f32, written: u32) -> f32 {
    seconds / written.saturating_sub(1).max(1) as f32
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Step {
    /// Probes so far, the last probe's hash and how many in a row matched it.
    Settling { probes: u32, last: u64, same: u32 },
    /// The next frame to render, and updates it has waited for the scene.
    Recording { next: u32, waited: u32 },
    /// Every frame asked for; the cameras rest once the last one has rendered.
    Writing { resting: bool },
}

/// The app's clock before the first recorder took it.
#[derive(Resource)]
pub(crate) struct SavedClock(TimeUpdateStrategy);

/// Starts a recorder when one is added: render targets, eye cameras, the writer, the clock.
pub(crate) fn start_movie(
    add: On<Add, MovieRecorder>,
    mut commands: Commands,
    mut cameras: Query<(
        &mut MovieRecorder,
        &Camera,
        &RenderTarget,
        Option<&Projection>,
    )>,
    running: Query<(), With<MovieRun>>,
    mut images: ResMut<Assets<Image>>,
    mut finished: MessageWriter<MovieFinished>,
) {
    let camera = add.entity;
    let Ok((mut recorder, cam, target, projection)) = cameras.get_mut(camera) else {
        return;
    };
    let fail =
        |recorder: &mut MovieRecorder, finished: &mut MessageWriter<MovieFinished>, e: String| {
            warn!("MovieRecorder on {camera}: {e}");
            recorder.progress.phase = MoviePhase::Failed;
            finished.write(MovieFinished {
                camera,
                result: Err(e),
            });
        };
    if let Err(e) = recorder.check() {
        return fail(&mut recorder, &mut finished, e);
    }
    if !running.is_empty() {
        let e = "another MovieRecorder is running (one film at a time)".to_string();
        return fail(&mut recorder, &mut finished, e);
    }
    let eyes = if recorder.stereo.is_some() { 2 } else { 1 };
    let plan = Plan {
        dir: recorder.dir.clone(),
        fps: recorder.fps,
        eyes,
        layout: recorder.stereo.map(|s| s.layout).unwrap_or_default(),
        video: recorder.video,
    };
    let writer = match Writer::start(plan, recorder.frames) {
        Ok(w) => w,
        Err(e) => return fail(&mut recorder, &mut finished, e),
    };
    let targets: Vec<_> = (0..eyes)
        .map(|_| images.add(target_image(recorder.size)))
        .collect();
    let mut eye_cameras = Vec::new();
    if let Some(stereo) = recorder.stereo {
        let projection = projection.cloned().unwrap_or_default();
        for (i, side) in [Eye::Left, Eye::Right].into_iter().enumerate() {
            let eye = spawn_eye(
                &mut commands,
                camera,
                cam,
                &projection,
                stereo,
                recorder.size,
                side,
                &targets[i],
            );
            eye_cameras.push(eye);
        }
        commands.entity(camera).insert(Camera {
            is_active: false,
            ..cam.clone()
        });
    } else {
        commands
            .entity(camera)
            .insert(RenderTarget::Image(targets[0].clone().into()));
    }
    commands.entity(camera).insert(MovieRun {
        writer,
        targets,
        eyes: eye_cameras,
        step: Step::Settling {
            probes: 0,
            last: 0,
            same: 0,
        },
        own_target: target.clone(),
        was_active: cam.is_active,
        seconds: 0.0,
        shown: None,
    });
    recorder.progress = MovieProgress {
        total: recorder.frames,
        ..default()
    };
    let step = Duration::from_nanos((1e9 / f64::from(recorder.fps)).round() as u64);
    commands.queue(move |world: &mut World| {
        let manual = TimeUpdateStrategy::ManualDuration(step);
        let before = std::mem::replace(&mut *world.resource_mut::<TimeUpdateStrategy>(), manual);
        if !world.contains_resource::<SavedClock>() {
            world.insert_resource(SavedClock(before));
        }
        world.resource_mut::<Time<Virtual>>().pause();
        world.insert_resource(FrameExact);
    });
}

/// An offscreen sRGB colour target the screenshot can read back.
fn target_image(size: UVec2) -> Image {
    let mut image = Image::new_target_texture(size.x, size.y, TextureFormat::Rgba8UnormSrgb, None);
    image.texture_descriptor.usage |= TextureUsages::COPY_SRC;
    image.asset_usage = RenderAssetUsages::RENDER_WORLD;
    image
}

/// An eye camera of a stereo recording, a child of the camera, rendering to `target`.
#[allow(clippy::too_many_arguments)]
fn spawn_eye(
    commands: &mut Commands,
    camera: Entity,
    cam: &Camera,
    projection: &Projection,
    stereo: MovieStereo,
    size: UVec2,
    side: Eye,
    target: &Handle<Image>,
) -> Entity {
    let pair = stereo_of((stereo.interocular, stereo.convergence), projection, size);
    let (sub, perspective, place) = eye_camera(pair, side, size, far_of(projection));
    let eye = commands
        .spawn((
            Camera3d::default(),
            Camera {
                is_active: true,
                order: cam.order + 1 + isize::from(side == Eye::Right),
                viewport: None,
                sub_camera_view: Some(sub),
                ..cam.clone()
            },
            RenderTarget::Image(target.clone().into()),
            Projection::Perspective(perspective),
            place,
            Name::new(if side == Eye::Right {
                "right eye (movie)"
            } else {
                "left eye (movie)"
            }),
            ChildOf(camera),
        ))
        .id();
    copy_look(commands, camera, eye);
    eye
}

/// Puts the camera back as it was, frees the eyes and, after the last recorder, the clock.
fn stop(commands: &mut Commands, camera: Entity, run: &MovieRun) {
    let (eyes, target, active) = (run.eyes.clone(), run.own_target.clone(), run.was_active);
    commands.queue(move |world: &mut World| {
        for eye in eyes {
            if let Ok(e) = world.get_entity_mut(eye) {
                e.despawn();
            }
        }
        if let Ok(mut e) = world.get_entity_mut(camera) {
            e.remove::<MovieRun>().insert(target);
            if let Some(mut cam) = e.get_mut::<Camera>() {
                cam.is_active = active;
            }
        }
        let others = world
            .query_filtered::<(), With<MovieRun>>()
            .iter(world)
            .count();
        if others == 0 {
            world.remove_resource::<FrameExact>();
            if let Some(SavedClock(before)) = world.remove_resource::<SavedClock>() {
                world.insert_resource(before);
            }
            world.resource_mut::<Time<Virtual>>().unpause();
        }
    });
}

/// A recorder removed (or its camera despawned) while running: the clock is given back and
/// the writer closes the videos with the frames it has.
pub(crate) fn abandon_movie(
    remove: On<Remove, MovieRecorder>,
    mut commands: Commands,
    runs: Query<&MovieRun>,
) {
    if let Ok(run) = runs.get(remove.entity) {
        stop(&mut commands, remove.entity, run);
    }
}
