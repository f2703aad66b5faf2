//! Renders the walkthrough's meadow as a film (paper Fig. 1, "3D film and television
//! animation"): a chase camera follows the roaming fox, frame-exact, offscreen (no window),
//! mono or stereo 3D, to a PNG sequence and, when `ffmpeg` is on the PATH, an MP4.
//!
//! ```text
//! cargo run --release --example render_movie -- --out DIR [--stereo sbs|sbs-half|tb|tb-half|separate|anaglyph]
//!     [--seconds S] [--fps F] [--size WxH] [--video mp4|webm|none] [--seed N]
//!     [--contact-sheet FILE.png [--every N]]
//! ```
//!
//! Defaults: 6 s at 30 fps, 1280×720 per eye, mono, MP4 when ffmpeg runs. At the end it
//! prints one JSON line (`frames`, `seconds_per_frame`, `videos`, …) and exits 1 if the
//! recording failed (the frames written are kept). Runs the same on every machine: the same
//! command gives byte-identical frames (on the same renderer).

use std::path::PathBuf;
use std::time::Duration;

use bevy::app::ScheduleRunnerPlugin;
use bevy::prelude::*;
use bevy::render::RenderPlugin;
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use bevy_walkthrough::film::frames::{Picture, contact_sheet};
use bevy_walkthrough::film::{
    Chase, FilmSystems, MovieFinished, MovieRecorder, MovieStereo, StereoLayout, VideoFormat,
};
use bevy_walkthrough::prelude::*;

#[path = "support/meadow.rs"]
mod meadow;

/// The command line.
#[derive(Resource, Debug, Clone)]
struct Options {
    out: PathBuf,
    stereo: Option<StereoLayout>,
    seconds: f64,
    fps: u32,
    size: UVec2,
    video: Option<VideoFormat>,
    seed: u64,
    contact_sheet: Option<PathBuf>,
    every: usize,
}

fn parse() -> Result<Options, String> {
    let ffmpeg = std::process::Command::new("ffmpeg")
        .arg("-version")
        .output()
        .is_ok_and(|o| o.status.success());
    let mut o = Options {
        out: PathBuf::new(),
        stereo: None,
        seconds: 6.0,
        fps: 30,
        size: UVec2::new(1280, 720),
        video: ffmpeg.then_some(VideoFormat::Mp4),
        seed: 1,
        contact_sheet: None,
        every: 0,
    };
    let mut args = std::env::args().skip(1);
    let mut out = None;
    while let Some(arg) = args.next() {
        let mut value = || args.next().ok_or(format!("{arg} needs a value"));
        match arg.as_str() {
            "--out" => out = Some(PathBuf::from(value()?)),
            "--stereo" => o.stereo = Some(value()?.parse()?),
            "--seconds" => o.seconds = value()?.parse().map_err(|e| format!("--seconds: {e}"))?,
            "--fps" => o.fps = value()?.parse().map_err(|e| format!("--fps: {e}"))?,
            "--seed" => o.seed = value()?.parse().map_err(|e| format!("--seed: {e}"))?,
            "--every" => o.every = value()?.parse().map_err(|e| format!("--every: {e}"))?,
            "--contact-sheet" => o.contact_sheet = Some(PathBuf::from(value()?)),
            "--size" => {
                let v = value()?;
                let (w, h) = v.split_once('x').ok_or(format!("--size {v}: not WxH"))?;
                let n = |s: &str| s.parse::<u32>().map_err(|e| format!("--size {v}: {e}"));
                o.size = UVec2::new(n(w)?, n(h)?);
            }
            "--video" => {
                o.video = match value()?.as_str() {
                    "mp4" => Some(VideoFormat::Mp4),
                    "webm" => Some(VideoFormat::WebM),
                    "none" => None,
                    v => return Err(format!("--video {v}: one of mp4, webm, none")),
                }
            }
            other => return Err(format!("unknown argument {other}")),
        }
    }
    o.out = out.ok_or("--out DIR is required")?;
    Ok(o)
}

fn main() -> AppExit {
    let options = parse().unwrap_or_else(|e| {
        eprintln!(
            "{e}\nusage: render_movie --out DIR [--stereo sbs|sbs-half|tb|tb-half|separate|anaglyph] \
             [--seconds S] [--fps F] [--size WxH] [--video mp4|webm|none] [--seed N] \
             [--contact-sheet FILE.png [--every N]]"
        );
        std::process::exit(2);
    });
    App::new()
        .add_plugins((
            DefaultPlugins
                .set(WindowPlugin {
                    primary_window: None,
                    exit_condition: ExitCondition::DontExit,
                    ..default()
                })
                // Every pipeline is ready the frame it is first needed: no frame misses a mesh.
                .set(RenderPlugin {
                    synchronous_pipeline_compilation: true,
                    ..default()
                })
                .disable::<WinitPlugin>(),
            ScheduleRunnerPlugin::run_loop(Duration::ZERO),
            WalkthroughPlugins,
        ))
        .add_plugins(meadow::plugin(options.seed))
        .insert_resource(options)
        .add_systems(Startup, setup)
        .add_systems(Update, chase_fox)
        .add_systems(PostUpdate, finish.after(FilmSystems::Movie))
        .run()
}

/// The recording camera, from the first frame (virtual time stands still until it starts).
/// It holds until the meadow is furnished: both characters rigged, the rocks and the fox
/// placed, LODs built.
fn setup(mut commands: Commands, options: Res<Options>, mut gizmos: ResMut<GizmoConfigStore>) {
    // A film shows the scene, not the balance and path overlays.
    for (_, config, _) in gizmos.iter_mut() {
        config.enabled = false;
    }
    let mut recorder =
        match MovieRecorder::new(&options.out, options.seconds, options.fps, options.size) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("render_movie: {e}");
                std::process::exit(2);
            }
        };
    recorder.video = options.video;
    recorder.hold = true;
    if let Some(layout) = options.stereo {
        // The fox on the screen plane: the meadow behind it recedes, grass in front pops out.
        recorder = recorder.with_stereo(MovieStereo {
            convergence: CHASE_DISTANCE,
            ..MovieStereo::new(layout)
        });
    }
    commands.spawn((
        Name::new("Film camera"),
        Camera3d::default(),
        Transform::from_xyz(0.0, 2.0, 8.0),
        ProceduralSky::default(),
        ProceduralSky::haze(),
        recorder,
    ));
}

/// How far behind the fox the camera flies.
const CHASE_DISTANCE: f32 = 3.2;

/// Puts the camera behind the fox once it exists, and lets the recorder go once the meadow
/// is furnished.
fn chase_fox(
    mut commands: Commands,
    mut camera: Query<(Entity, &mut MovieRecorder, Has<Chase>)>,
    fox: Query<Entity, With<meadow::Fox>>,
    rigs: Query<(), With<Rig>>,
    placed: Query<(), With<Placed>>,
    lod: Res<LodStats>,
) {
    let (Ok((entity, mut recorder, chasing)), Ok(fox)) = (camera.single_mut(), fox.single()) else {
        return;
    };
    if !chasing {
        commands.entity(entity).insert(Chase {
            distance: CHASE_DISTANCE,
            height: 1.3,
            look_height: 0.45,
            lag: 1.5,
            ..Chase::new(fox)
        });
    }
    let furnished = rigs.iter().count() >= 2 && placed.iter().count() >= 3;
    let hold = !(furnished && lod.pending == 0 && lod.generated > 0);
    if recorder.hold != hold {
        recorder.hold = hold;
    }
}

/// Prints the summary, writes the contact sheet and exits at once (the frame after the
/// recording has nothing left to show).
fn finish(mut done: MessageReader<MovieFinished>, options: Res<Options>) {
    if let Some(finished) = done.read().next() {
        match &finished.result {
            Ok(summary) => {
                println!(
                    "{{\"dir\": {:?}, \"frames\": {}, \"fps\": {}, \"size\": \"{}x{}\", \"stereo\": {:?}, \"seconds_per_frame\": {:.3}, \"videos\": {:?}}}",
                    summary.dir.display().to_string(),
                    summary.frames,
                    options.fps,
                    options.size.x,
                    options.size.y,
                    options.stereo.map(|s| s.to_string()),
                    summary.seconds_per_frame,
                    summary.videos
                );
                let sheet = options
                    .contact_sheet
                    .as_ref()
                    .map(|file| write_sheet(&summary.dir, file, summary.frames, &options));
                if let Some(Err(e)) = sheet {
                    eprintln!("render_movie: contact sheet: {e}");
                    std::process::exit(1);
                }
                std::process::exit(0);
            }
            Err(e) => {
                eprintln!("render_movie: {e}");
                std::process::exit(1);
            }
        }
    }
}

/// Every `every`-th frame (default: 12 frames in all) shrunk into rows of four.
fn write_sheet(
    dir: &std::path::Path,
    file: &std::path::Path,
    frames: u32,
    options: &Options,
) -> Result<(), String> {
    let prefix = match options.stereo {
        Some(StereoLayout::Separate) => "left",
        _ => "frame",
    };
    let every = match options.every {
        0 => (frames as usize).div_ceil(12).max(1),
        n => n,
    };
    let mut pictures = Vec::new();
    for i in (0..frames as usize).step_by(every) {
        let path = dir.join(format!("{prefix}_{i:05}.png"));
        let image = image::open(&path)
            .map_err(|e| format!("{}: {e}", path.display()))?
            .to_rgba8();
        let (w, h) = image.dimensions();
        pictures.push(Picture::new(w, h, image.into_raw()).map_err(|e| e.to_string())?);
    }
    let sheet = contact_sheet(&pictures, 4, 320).ok_or("no frames")?;
    image::save_buffer(
        file,
        &sheet.rgb(),
        sheet.width,
        sheet.height,
        image::ColorType::Rgb8,
    )
    .map_err(|e| format!("{}: {e}", file.display()))
}
