//! Frame-exact movie recording: a [`MovieRecorder`] camera renders, offscreen at the chosen
//! size, one frame per `1 / fps` seconds of virtual time whatever the wall clock, in mono or
//! stereo ([`StereoLayout`]), to a numbered PNG sequence and, through `ffmpeg`, a video.
//!
//! While it runs the app's clock is Bevy's `TimeUpdateStrategy::ManualDuration(1 / fps)`
//! and [`FrameExact`] is present, which makes the crate's plugins finish background work
//! (roaming plans, map and LOD builds) in the frame that starts it. Before the first frame,
//! virtual time stands still until the scene has settled: every `WorldAssetRoot` spawned,
//! no LOD chain pending, [`MovieRecorder::hold`] off and `settle_frames` identical pictures
//! in a row. Frames come back from the GPU with Bevy's `Screenshot`, a few frames late and
//! in any order; the writer thread puts them in order.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Duration;

use bevy::asset::RenderAssetUsages;
use bevy::camera::RenderTarget;
use bevy::image::Image;
use bevy::prelude::*;
use bevy::render::render_resource::{TextureFormat, TextureUsages};
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::time::TimeUpdateStrategy;
use bevy::world_serialization::WorldInstance;

use super::frames::{Picture, StereoLayout, frame_count};
use super::stereo::Eye;
use super::stereo_rig::{copy_look, eye_camera, far_of, stereo_of};
use super::writer::{Plan, VideoFormat, Writer, Written};
use crate::lod::LodStats;

/// Present while a [`MovieRecorder`] runs: work a plugin would move to a task pool is
/// finished in the frame that starts it, so that what a frame shows does not depend on how
/// fast the machine is. Insert it yourself for the same in your own systems' tests.
#[derive(Resource, Debug, Default, Clone, Copy)]
pub struct FrameExact;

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
    Settling {
        probes: u32,
        last: u64,
        same: u32,
    },
    /// The next frame to render.
    Recording(u32),
    Writing,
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

/// Whether the scene is still arriving: a world asset not yet spawned, LOD chains pending.
fn scene_busy(
    roots: &Query<(&WorldAssetRoot, Has<WorldInstance>)>,
    assets: &AssetServer,
    lod: Option<&LodStats>,
) -> bool {
    lod.is_some_and(|s| s.pending > 0)
        || roots
            .iter()
            .any(|(root, spawned)| !spawned && !assets.load_state(&root.0).is_failed())
}

/// Probes while settling, renders frames while recording, and finishes.
#[allow(clippy::too_many_arguments)]
pub(crate) fn drive_movies(
    mut commands: Commands,
    mut recorders: Query<(Entity, &mut MovieRecorder, &mut MovieRun)>,
    roots: Query<(&WorldAssetRoot, Has<WorldInstance>)>,
    assets: Res<AssetServer>,
    lod: Option<Res<LodStats>>,
    mut virtual_time: ResMut<Time<Virtual>>,
    mut finished: MessageWriter<MovieFinished>,
) {
    for (camera, mut recorder, mut run) in &mut recorders {
        let mut end = None;
        let news: Vec<Written> = match run.writer.news.lock() {
            Ok(news) => news.try_iter().collect(),
            Err(_) => vec![Written::Failed("the writer thread panicked".into())],
        };
        for news in news {
            match news {
                Written::Frame { seconds } => {
                    recorder.progress.written += 1;
                    run.seconds = seconds;
                }
                Written::Failed(e) => end = Some(Err(e)),
                Written::Done(videos) => {
                    end = Some(Ok(MovieSummary {
                        dir: recorder.dir.clone(),
                        frames: recorder.progress.written,
                        videos,
                        seconds_per_frame: per_frame(run.seconds, recorder.progress.written),
                    }))
                }
            }
        }
        recorder.progress.seconds_per_frame = per_frame(run.seconds, recorder.progress.written);
        if let Some(result) = end {
            recorder.progress.phase = if result.is_ok() {
                MoviePhase::Done
            } else {
                MoviePhase::Failed
            };
            if let Err(e) = &result {
                warn!("MovieRecorder on {camera}: {e} (frames written so far are kept)");
            }
            print_progress(&recorder, &mut run.shown, true);
            finished.write(MovieFinished { camera, result });
            stop(&mut commands, camera, &run);
            continue;
        }
        match run.step {
            Step::Settling { probes, same, .. } => {
                let busy = recorder.hold || scene_busy(&roots, &assets, lod.as_deref());
                if busy && let Step::Settling { same, .. } = &mut run.step {
                    *same = 0;
                }
                let settled = !busy && same >= recorder.settle_frames;
                if settled || probes >= recorder.max_settle_frames {
                    if !settled {
                        warn!(
                            "MovieRecorder on {camera}: the scene did not settle in {probes} frames; recording anyway"
                        );
                    }
                    run.step = Step::Recording(0);
                    recorder.progress.phase = MoviePhase::Recording;
                } else {
                    probe(&mut commands, camera, &run.targets[0]);
                    if let Step::Settling { probes, .. } = &mut run.step {
                        *probes += 1;
                    }
                    continue;
                }
            }
            Step::Writing => {
                print_progress(&recorder, &mut run.shown, false);
                continue;
            }
            Step::Recording(_) => {}
        }
        let Step::Recording(index) = run.step else {
            continue;
        };
        // Frame `index` is this update's state: time runs from the first frame on.
        virtual_time.unpause();
        for (eye, target) in run.targets.iter().enumerate() {
            capture(&mut commands, camera, target, index, eye);
        }
        run.step = if index + 1 >= recorder.frames {
            virtual_time.pause();
            recorder.progress.phase = MoviePhase::Writing;
            Step::Writing
        } else {
            Step::Recording(index + 1)
        };
        print_progress(&recorder, &mut run.shown, false);
    }
}

/// Asks for a picture of frame `index`, eye `eye`, to go to the writer.
fn capture(
    commands: &mut Commands,
    camera: Entity,
    target: &Handle<Image>,
    index: u32,
    eye: usize,
) {
    commands.spawn(Screenshot::image(target.clone())).observe(
        move |shot: On<ScreenshotCaptured>, runs: Query<&MovieRun>| {
            let Ok(run) = runs.get(camera) else { return };
            match picture(&shot.image) {
                // Waits while the writer is a few frames behind.
                Ok(p) => drop(run.writer.frames.send((index, eye, p))),
                Err(e) => error!("MovieRecorder on {camera}: frame {index}: {e}"),
            }
        },
    );
}

/// Asks for a settling probe: its picture's hash is compared with the last one.
fn probe(commands: &mut Commands, camera: Entity, target: &Handle<Image>) {
    commands.spawn(Screenshot::image(target.clone())).observe(
        move |shot: On<ScreenshotCaptured>, mut runs: Query<&mut MovieRun>| {
            let Ok(mut run) = runs.get_mut(camera) else {
                return;
            };
            let hash = shot.image.data.as_deref().map_or(0, fnv1a);
            if let Step::Settling { last, same, .. } = &mut run.step {
                *same = if hash == *last { *same + 1 } else { 0 };
                *last = hash;
            }
        },
    );
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// A read-back image as an RGBA picture.
fn picture(image: &Image) -> Result<Picture, String> {
    let (w, h) = (image.width(), image.height());
    match (image.texture_descriptor.format, &image.data) {
        (TextureFormat::Rgba8UnormSrgb | TextureFormat::Rgba8Unorm, Some(data)) => {
            Picture::new(w, h, data.clone()).map_err(|e| e.to_string())
        }
        _ => {
            let rgba = image
                .clone()
                .try_into_dynamic()
                .map_err(|e| e.to_string())?
                .to_rgba8();
            Picture::new(w, h, rgba.into_raw()).map_err(|e| e.to_string())
        }
    }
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

/// The terminal progress bar (a line per 10 % when standard error is not a terminal).
fn print_progress(recorder: &MovieRecorder, shown: &mut Option<u32>, last: bool) {
    let p = &recorder.progress;
    if !recorder.progress_bar || (*shown == Some(p.written) && !last) {
        return;
    }
    *shown = Some(p.written);
    let tty = std::io::stderr().is_terminal();
    let tenth = |n: u32| n * 10 / p.total.max(1);
    let step_done = p.written > 0 && tenth(p.written) != tenth(p.written - 1);
    if !(tty || last || step_done) {
        return;
    }
    let filled = (p.written as usize * 30) / p.total.max(1) as usize;
    let bar = format!("{}{}", "#".repeat(filled), ".".repeat(30 - filled.min(30)));
    let line = format!(
        "movie {} [{bar}] {}/{} frames, {:.2} s/frame",
        recorder.dir.display(),
        p.written,
        p.total,
        p.seconds_per_frame
    );
    if tty && !last {
        eprint!("\r{line}");
    } else {
        eprintln!("\r{line}");
    }
}
