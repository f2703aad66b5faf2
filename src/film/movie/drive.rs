//! The recorder's per-update work: settling, frame requests, the writer's news, and the
//! progress bar.

use std::io::IsTerminal;

use bevy::image::Image;
use bevy::prelude::*;
use bevy::render::render_resource::TextureFormat;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::world_serialization::WorldInstance;

use super::super::frames::Picture;
use super::super::writer::Written;
use super::{
    MovieFinished, MoviePhase, MovieRecorder, MovieRun, MovieSummary, Step, per_frame, stop,
};
use crate::lod::LodStats;
use crate::tiles::TilesStats;

/// Whether the scene is still arriving: a world asset not yet spawned, LOD chains pending,
/// 3D Tiles requests in flight.
fn scene_busy(
    roots: &Query<(&WorldAssetRoot, Has<WorldInstance>)>,
    assets: &AssetServer,
    lod: Option<&LodStats>,
    tiles: Option<&TilesStats>,
) -> bool {
    lod.is_some_and(|s| s.pending > 0)
        || tiles.is_some_and(|s| s.in_flight > 0)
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
    tiles: Option<Res<TilesStats>>,
    mut virtual_time: ResMut<Time<Virtual>>,
    mut finished: MessageWriter<MovieFinished>,
) {
    for (camera, mut recorder, mut run) in &mut recorders {
        if let Some(result) = collect_written(&mut recorder, &mut run) {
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
        let busy = recorder.hold || scene_busy(&roots, &assets, lod.as_deref(), tiles.as_deref());
        if let Step::Settling { .. } = run.step {
            settle(&mut commands, camera, &mut recorder, &mut run, busy);
        }
        if let Step::Recording { .. } = run.step {
            record(
                &mut commands,
                camera,
                &mut recorder,
                &mut run,
                busy,
                &mut virtual_time,
            );
        } else if let Step::Writing { resting: false } = run.step {
            // The last frame rendered in the update before: nothing is left to show while
            // the last pictures come back and are written.
            run.step = Step::Writing { resting: true };
            for e in run.eyes.iter().copied().chain([camera]) {
                commands.queue(move |world: &mut World| {
                    if let Some(mut cam) = world.get_mut::<Camera>(e) {
                        cam.is_active = false;
                    }
                });
            }
        }
        print_progress(&recorder, &mut run.shown, false);
    }
}

/// Takes the writer's news: frames written, and the end (the summary or the error).
fn collect_written(
    recorder: &mut MovieRecorder,
    run: &mut MovieRun,
) -> Option<Result<MovieSummary, String>> {
    let news: Vec<Written> = match run.writer.news.lock() {
        Ok(news) => news.try_iter().collect(),
        Err(_) => vec![Written::Failed("the writer thread panicked".into())],
    };
    let mut end = None;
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
    end
}

/// Before the first frame: a probe picture per update until the scene is not busy and
/// `settle_frames` probes in a row were identical (or `max_settle_frames` went by).
fn settle(
    commands: &mut Commands,
    camera: Entity,
    recorder: &mut MovieRecorder,
    run: &mut MovieRun,
    busy: bool,
) {
    let Step::Settling { probes, same, .. } = &mut run.step else {
        return;
    };
    if busy {
        *same = 0;
    }
    let settled = !busy && *same >= recorder.settle_frames;
    if settled || *probes >= recorder.max_settle_frames {
        if !settled {
            warn!(
                "MovieRecorder on {camera}: the scene did not settle in {probes} frames; recording anyway"
            );
        }
        run.step = Step::Recording { next: 0, waited: 0 };
        recorder.progress.phase = MoviePhase::Recording;
    } else {
        *probes += 1;
        probe(commands, camera, &run.targets[0]);
    }
}

/// Asks for this update's frame, unless the scene is busy (then time stands still until it
/// is not, for at most `max_settle_frames` updates), and lets time run to the next.
fn record(
    commands: &mut Commands,
    camera: Entity,
    recorder: &mut MovieRecorder,
    run: &mut MovieRun,
    busy: bool,
    virtual_time: &mut Time<Virtual>,
) {
    let Step::Recording { next, waited } = &mut run.step else {
        return;
    };
    if busy && *waited < recorder.max_settle_frames {
        // Content still arriving for this frame: the frame waits for it, not the clock.
        virtual_time.pause();
        *waited += 1;
        if *waited == recorder.max_settle_frames {
            warn!("MovieRecorder on {camera}: frame {next} waited {waited} updates; taking it");
        }
        return;
    }
    let index = *next;
    // Frame `index` is this update's state; time runs one step before the next.
    virtual_time.unpause();
    for (eye, target) in run.targets.iter().enumerate() {
        capture(commands, camera, target, index, eye);
    }
    run.step = if index + 1 >= recorder.frames {
        virtual_time.pause();
        recorder.progress.phase = MoviePhase::Writing;
        Step::Writing { resting: false }
    } else {
        Step::Recording {
            next: index + 1,
            waited: 0,
        }
    };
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
