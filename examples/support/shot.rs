//! What the picture-taking examples share: `--screenshot FILE.png [--frames N] [--seed S]`,
//! a window sized for it, and saving the primary window as PNG, then exiting with an error if
//! the picture is blank or uniform (so CI can fail on a broken render).

use std::path::PathBuf;

use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::window::WindowResolution;

/// Options of an example that can take a screenshot.
#[derive(Resource, Debug, Clone)]
pub struct ShotOptions {
    /// Where to save the picture; `None` runs interactively.
    pub screenshot: Option<PathBuf>,
    /// Frames to render before the picture is taken.
    pub frames: u32,
    /// Layout seed of the scene.
    pub seed: u64,
    /// `--input-report DIR`: report for the real-input check (see `input_report.rs`); the
    /// screenshot, if any, no longer ends the run.
    pub input_report: Option<PathBuf>,
    /// A file or folder named without a flag (examples that take one).
    pub input: Option<PathBuf>,
}

impl ShotOptions {
    /// Reads the command line; `frames` is the default of `--frames`.
    pub fn from_args(frames: u32) -> Result<Self, String> {
        let mut out = Self {
            screenshot: None,
            frames,
            seed: 1,
            input_report: None,
            input: None,
        };
        let mut args = std::env::args().skip(1);
        while let Some(arg) = args.next() {
            let mut value = |name: &str| args.next().ok_or(format!("{name} needs a value"));
            match arg.as_str() {
                "--screenshot" => out.screenshot = Some(PathBuf::from(value("--screenshot")?)),
                "--frames" => {
                    out.frames = value("--frames")?
                        .parse()
                        .map_err(|e| format!("--frames: {e}"))?
                }
                "--input-report" => {
                    out.input_report = Some(PathBuf::from(value("--input-report")?))
                }
                "--seed" => {
                    out.seed = value("--seed")?
                        .parse()
                        .map_err(|e| format!("--seed: {e}"))?
                }
                other if !other.starts_with("--") && out.input.is_none() => {
                    out.input = Some(PathBuf::from(other))
                }
                other => return Err(format!("unknown argument {other}")),
            }
        }
        Ok(out)
    }

    /// The options, or the usage line and exit code 2.
    pub fn or_exit(frames: u32, name: &str) -> Self {
        Self::from_args(frames).unwrap_or_else(|e| {
            eprintln!(
                "{e}\nusage: {name} [--screenshot FILE.png [--frames N]] [--seed S] [--input-report DIR]"
            );
            std::process::exit(2);
        })
    }

    /// The primary window: 960 × 540 at scale 1 for a screenshot alone, else 1280 × 720.
    pub fn window(&self, title: &str) -> Window {
        Window {
            title: title.into(),
            resolution: if self.screenshot.is_some() && self.input_report.is_none() {
                WindowResolution::new(960, 540).with_scale_factor_override(1.0)
            } else {
                WindowResolution::new(1280, 720)
            },
            ..default()
        }
    }
}

/// Captures the primary window to `path`; when saved, prints
/// `{"screenshot", "width", "height", "luma_stddev", "saved"}` and exits with an error if it
/// could not be saved or is uniform, else successfully when `then_exit`.
pub fn save_and_exit(commands: &mut Commands, path: PathBuf, then_exit: bool) {
    commands.spawn(Screenshot::primary_window()).observe(
        move |shot: On<ScreenshotCaptured>, mut exit: MessageWriter<AppExit>| {
            let image = match shot.image.clone().try_into_dynamic() {
                Ok(image) => image.to_rgb8(),
                Err(e) => {
                    eprintln!("cannot read the screenshot: {e}");
                    exit.write(AppExit::error());
                    return;
                }
            };
            let spread = luma_spread(&image);
            let saved = image.save(&path);
            println!(
                "{{\"screenshot\": {:?}, \"width\": {}, \"height\": {}, \"luma_stddev\": {spread:.2}, \"saved\": {}}}",
                path.display().to_string(),
                image.width(),
                image.height(),
                saved.is_ok()
            );
            if let Err(e) = &saved {
                eprintln!("cannot save {}: {e}", path.display());
            }
            let uniform = spread < 4.0;
            if uniform {
                eprintln!("the screenshot is blank or uniform");
            }
            if saved.is_err() || uniform {
                exit.write(AppExit::error());
            } else if then_exit {
                exit.write(AppExit::Success);
            }
        },
    );
}

/// Standard deviation of the luma (0–255) of an image: near 0 for a blank or uniform one.
fn luma_spread(image: &image::RgbImage) -> f64 {
    let luma: Vec<f64> = image
        .pixels()
        .map(|p| 0.299 * f64::from(p[0]) + 0.587 * f64::from(p[1]) + 0.114 * f64::from(p[2]))
        .collect();
    let n = luma.len().max(1) as f64;
    let mean = luma.iter().sum::<f64>() / n;
    (luma.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / n).sqrt()
}
