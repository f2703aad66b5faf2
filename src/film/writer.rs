//! The movie writer: a thread that takes each eye's picture of each frame in whatever order
//! the GPU read-backs arrive, lays frames out in order ([`StereoLayout`]), writes numbered
//! PNGs and, when asked, pipes the same frames into `ffmpeg`. Errors (a full disk, ffmpeg
//! gone) stop it with a message; the frames already written stay.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, Sender, SyncSender, sync_channel};
use std::thread::JoinHandle;
use std::time::Instant;

use super::frames::{Picture, StereoLayout};

/// A video file beside the PNG sequence, encoded by `ffmpeg` (which must be on the `PATH`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, bevy::reflect::Reflect)]
pub enum VideoFormat {
    /// H.264 in MP4 (`libx264`, yuv420p, CRF 18), plays everywhere.
    Mp4,
    /// VP9 in WebM (`libvpx-vp9`, CRF 32), for the web.
    WebM,
}

impl VideoFormat {
    fn extension(self) -> &'static str {
        match self {
            VideoFormat::Mp4 => "mp4",
            VideoFormat::WebM => "webm",
        }
    }

    fn codec(self) -> &'static [&'static str] {
        match self {
            VideoFormat::Mp4 => &["-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "18"],
            VideoFormat::WebM => &["-c:v", "libvpx-vp9", "-b:v", "0", "-crf", "32"],
        }
    }
}

/// What the writer is asked to do.
pub(crate) struct Plan {
    pub dir: PathBuf,
    pub fps: u32,
    /// Eyes per frame (1 or 2).
    pub eyes: usize,
    /// How two eyes are laid out (ignored for one).
    pub layout: StereoLayout,
    pub video: Option<VideoFormat>,
}

/// What the writer tells the recorder.
#[derive(Debug)]
pub(crate) enum Written {
    /// A frame is on disk (and in the video), `seconds` after the first one was.
    Frame { seconds: f32 },
    /// It stopped: why.
    Failed(String),
    /// All frames asked for are written and the videos closed: the video files.
    Done(Vec<PathBuf>),
}

/// Handle on the writer thread.
pub(crate) struct Writer {
    pub frames: SyncSender<(u32, usize, Picture)>,
    pub news: std::sync::Mutex<Receiver<Written>>,
    thread: Option<JoinHandle<()>>,
}

impl Writer {
    /// Starts writing `total` frames to `plan.dir` (created).
    pub fn start(plan: Plan, total: u32) -> Result<Self, String> {
        std::fs::create_dir_all(&plan.dir)
            .map_err(|e| format!("cannot create {}: {e}", plan.dir.display()))?;
        // A few frames in flight: the recorder waits when the disk is slower than the GPU.
        let (frames, inbox) = sync_channel(4);
        let (tell, news) = std::sync::mpsc::channel();
        let thread = std::thread::Builder::new()
            .name("movie writer".into())
            .spawn(move || {
                let last = match run(&plan, total, &inbox, &tell) {
                    Ok(files) => Written::Done(files),
                    Err(e) => Written::Failed(e),
                };
                let _ = tell.send(last);
            })
            .map_err(|e| format!("cannot start the writer thread: {e}"))?;
        Ok(Self {
            frames,
            news: news.into(),
            thread: Some(thread),
        })
    }
}

impl Drop for Writer {
    fn drop(&mut self) {
        // Closing the channel ends the thread; it closes the videos with what it has.
        let (dead, _) = sync_channel(1);
        drop(std::mem::replace(&mut self.frames, dead));
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// An output stream: its PNG name prefix and its ffmpeg, if any.
struct Stream {
    name: &'static str,
    video: Option<(Child, ChildStdin, PathBuf)>,
}

fn run(
    plan: &Plan,
    total: u32,
    inbox: &Receiver<(u32, usize, Picture)>,
    tell: &Sender<Written>,
) -> Result<Vec<PathBuf>, String> {
    let names = if plan.eyes == 2 {
        plan.layout.streams()
    } else {
        &["frame"]
    };
    let mut streams: Vec<Stream> = names
        .iter()
        .map(|&name| Stream { name, video: None })
        .collect();
    let mut pending: BTreeMap<u32, Vec<Option<Picture>>> = BTreeMap::new();
    let mut files = Vec::new();
    let mut next = 0;
    let mut first = None;
    while next < total {
        let Ok((index, eye, picture)) = inbox.recv() else {
            break;
        };
        if index < next || index >= total || eye >= plan.eyes {
            continue;
        }
        pending
            .entry(index)
            .or_insert_with(|| vec![None; plan.eyes])[eye] = Some(picture);
        while let Some(eyes) = pending.get(&next).filter(|e| e.iter().all(Option::is_some)) {
            let eyes: Vec<&Picture> = eyes.iter().flatten().collect();
            let pictures = if let [left, right] = eyes[..] {
                plan.layout
                    .compose(left, right)
                    .map_err(|e| e.to_string())?
            } else {
                vec![eyes[0].clone()]
            };
            for (stream, picture) in streams.iter_mut().zip(&pictures) {
                let png = plan.dir.join(format!("{}_{next:05}.png", stream.name));
                write_png(&png, picture)?;
                if let Some(format) = plan.video {
                    feed(stream, plan, format, picture)?;
                }
            }
            pending.remove(&next);
            let seconds = first
                .get_or_insert_with(Instant::now)
                .elapsed()
                .as_secs_f32();
            let _ = tell.send(Written::Frame { seconds });
            next += 1;
        }
    }
    for stream in streams {
        if let Some(file) = finish(stream)? {
            files.push(file);
        }
    }
    if next < total {
        return Err(format!(
            "the recording stopped after {next} of {total} frames"
        ));
    }
    Ok(files)
}

fn write_png(path: &Path, picture: &Picture) -> Result<(), String> {
    image::save_buffer(
        path,
        &picture.rgb(),
        picture.width,
        picture.height,
        image::ColorType::Rgb8,
    )
    .map_err(|e| format!("writing {}: {e}", path.display()))
}

/// Sends one picture to the stream's ffmpeg, starting it on the first.
fn feed(
    stream: &mut Stream,
    plan: &Plan,
    format: VideoFormat,
    picture: &Picture,
) -> Result<(), String> {
    if stream.video.is_none() {
        let file = plan
            .dir
            .join(format!("{}.{}", stream.name, format.extension()));
        stream.video = Some(ffmpeg(&file, picture, plan.fps, format)?);
    }
    let (child, stdin, file) = stream.video.as_mut().expect("started above");
    stdin.write_all(&picture.rgb()).map_err(|e| {
        let status = child.try_wait().ok().flatten();
        format!(
            "ffmpeg stopped taking frames for {} ({e}; exit {status:?}): see {}",
            file.display(),
            log_of(file).display()
        )
    })
}

/// Starts `ffmpeg` reading raw RGB frames of the picture's size from its standard input.
fn ffmpeg(
    file: &Path,
    picture: &Picture,
    fps: u32,
    format: VideoFormat,
) -> Result<(Child, ChildStdin, PathBuf), String> {
    let log = std::fs::File::create(log_of(file))
        .map_err(|e| format!("cannot create {}: {e}", log_of(file).display()))?;
    let size = format!("{}x{}", picture.width, picture.height);
    let mut child = Command::new("ffmpeg")
        .args(["-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo"])
        .args([
            "-pix_fmt",
            "rgb24",
            "-s",
            &size,
            "-framerate",
            &fps.to_string(),
        ])
        .args(["-i", "-", "-an"])
        // 4:2:0 video needs even sizes.
        .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
        .args(format.codec())
        .arg(file)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(log)
        .spawn()
        .map_err(|e| format!("cannot run ffmpeg ({e}): is it on the PATH? (apt install ffmpeg)"))?;
    let stdin = child.stdin.take().ok_or("ffmpeg has no standard input")?;
    Ok((child, stdin, file.to_path_buf()))
}

fn log_of(video: &Path) -> PathBuf {
    video.with_extension(format!(
        "{}.log",
        video.extension().unwrap_or_default().to_string_lossy()
    ))
}

/// Closes a stream's ffmpeg and waits for it: the video file, or why it failed.
fn finish(stream: Stream) -> Result<Option<PathBuf>, String> {
    let Some((mut child, stdin, file)) = stream.video else {
        return Ok(None);
    };
    drop(stdin);
    let status = child
        .wait()
        .map_err(|e| format!("waiting for ffmpeg: {e}"))?;
    if !status.success() {
        let log = std::fs::read_to_string(log_of(&file)).unwrap_or_default();
        return Err(format!(
            "ffmpeg failed on {} ({status}): {}",
            file.display(),
            log.lines().last().unwrap_or("no message")
        ));
    }
    Ok(Some(file))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("bevy_walkthrough_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    fn plan(dir: &Path, eyes: usize, layout: StereoLayout) -> Plan {
        Plan {
            dir: dir.to_path_buf(),
            fps: 10,
            eyes,
            layout,
            video: None,
        }
    }

    fn wait_done(writer: &Writer) -> Result<Vec<PathBuf>, String> {
        let news = writer.news.lock().unwrap();
        loop {
            match news.recv().expect("the writer reports") {
                Written::Frame { .. } => {}
                Written::Done(files) => return Ok(files),
                Written::Failed(e) => return Err(e),
            }
        }
    }

    #[test]
    fn frames_arriving_out_of_order_are_written_in_order() {
        let dir = temp("writer_order");
        let writer = Writer::start(plan(&dir, 2, StereoLayout::Separate), 3).unwrap();
        // Frame i's left eye is grey 10·i, its right eye 100 + 10·i; sent scrambled.
        for (i, eye) in [(2, 1), (0, 1), (1, 0), (2, 0), (0, 0), (1, 1)] {
            let v = 10 * i as u8 + 100 * eye as u8;
            writer
                .frames
                .send((i, eye, Picture::filled(4, 3, [v, v, v, 255])))
                .unwrap();
        }
        assert_eq!(wait_done(&writer), Ok(vec![]));
        for i in 0..3u8 {
            for (eye, name) in ["left", "right"].iter().enumerate() {
                let png = image::open(dir.join(format!("{name}_{i:05}.png")))
                    .unwrap()
                    .to_rgb8();
                assert_eq!(png.dimensions(), (4, 3));
                assert_eq!(png.get_pixel(3, 2).0, [10 * i + 100 * eye as u8; 3]);
            }
        }
        drop(writer);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_folder_that_cannot_be_made_is_an_error_and_a_cut_recording_keeps_its_frames() {
        let dir = temp("writer_cut");
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("not_a_folder");
        std::fs::write(&file, b"x").unwrap();
        let err = Writer::start(plan(&file.join("movie"), 1, StereoLayout::default()), 2)
            .err()
            .expect("a folder under a file cannot be made");
        assert!(err.contains("not_a_folder"), "{err}");

        let out = dir.join("movie");
        let mut writer = Writer::start(plan(&out, 1, StereoLayout::default()), 5).unwrap();
        for i in 0..2 {
            writer
                .frames
                .send((i, 0, Picture::filled(2, 2, [9; 4])))
                .unwrap();
        }
        // The recorder goes away after two of five frames.
        let (dead, _) = sync_channel(1);
        drop(std::mem::replace(&mut writer.frames, dead));
        let err = wait_done(&writer).unwrap_err();
        assert!(err.contains("after 2 of 5"), "{err}");
        assert!(out.join("frame_00001.png").exists() && !out.join("frame_00002.png").exists());
        drop(writer);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_failing_ffmpeg_is_an_error_and_the_frames_stay() {
        // A folder where the video should go: ffmpeg cannot write it (or is not installed;
        // either way the error names ffmpeg).
        let dir = temp("writer_ffmpeg");
        std::fs::create_dir_all(dir.join("frame.mp4")).unwrap();
        let plan = Plan {
            video: Some(VideoFormat::Mp4),
            ..plan(&dir, 1, StereoLayout::default())
        };
        let writer = Writer::start(plan, 30).unwrap();
        let mut sent = 0;
        for i in 0..30 {
            if writer
                .frames
                .send((i, 0, Picture::filled(64, 48, [50; 4])))
                .is_err()
            {
                break;
            }
            sent += 1;
        }
        let err = wait_done(&writer).unwrap_err();
        assert!(err.contains("ffmpeg"), "{err}");
        assert!(sent > 0 && dir.join("frame_00000.png").exists());
        drop(writer);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
