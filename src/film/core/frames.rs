//! Film frames (paper Fig. 1, the "audio-visual presentation" end): how many frames a shot
//! has, and how the two eyes of a stereo frame are laid out in the pictures written —
//! side by side or top-bottom (full or squeezed to half), separate left/right pictures, or a
//! red-cyan anaglyph — plus a contact sheet of a sequence.
//!
//! Pictures are 8-bit sRGB RGBA rows, top row first ([`Picture`]). Squeezing averages the
//! covered source pixels (a box filter with fractional coverage), so an odd width squeezes
//! without dropping a column.

use std::fmt;
use std::str::FromStr;

/// The most frames one shot may have (at 60 fps, 46 hours): a count past it is a typo.
pub const MAX_FRAMES: u32 = 10_000_000;

/// An 8-bit RGBA picture, rows top to bottom.
#[derive(Clone, PartialEq, Eq)]
pub struct Picture {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height × 4` bytes.
    pub rgba: Vec<u8>,
}

impl fmt::Debug for Picture {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Picture({}×{})", self.width, self.height)
    }
}

/// Why pictures could not be laid out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameError {
    /// A picture's byte count is not `width × height × 4`.
    #[error("a {width}×{height} picture needs {} bytes, it has {len}", *width as usize * *height as usize * 4)]
    BadLength {
        /// Width.
        width: u32,
        /// Height.
        height: u32,
        /// Bytes given.
        len: usize,
    },
    /// The two eyes' pictures differ in size.
    #[error("the left eye is {0}×{1} and the right {2}×{3}")]
    EyesDiffer(u32, u32, u32, u32),
    /// Seconds × fps is no usable frame count.
    #[error("{seconds} s at {fps} fps is no frame count between 1 and {MAX_FRAMES}")]
    BadDuration {
        /// Seconds asked for.
        seconds: f64,
        /// Frames per second.
        fps: u32,
    },
}

impl Picture {
    /// A picture of one colour.
    pub fn filled(width: u32, height: u32, rgba: [u8; 4]) -> Self {
        let n = width as usize * height as usize;
        Self {
            width,
            height,
            rgba: rgba.repeat(n),
        }
    }

    /// Checks that the bytes fit the size.
    pub fn new(width: u32, height: u32, rgba: Vec<u8>) -> Result<Self, FrameError> {
        if rgba.len() != width as usize * height as usize * 4 {
            return Err(FrameError::BadLength {
                width,
                height,
                len: rgba.len(),
            });
        }
        Ok(Self {
            width,
            height,
            rgba,
        })
    }

    /// The pixel at column `x`, row `y`.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }

    /// The RGB bytes (alpha dropped), as written to PNG and video.
    pub fn rgb(&self) -> Vec<u8> {
        self.rgba
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect()
    }

    /// Copies `other` in with its top-left corner at (`x`, `y`) (clipped to this picture).
    fn blit(&mut self, other: &Picture, x: u32, y: u32) {
        let w = other.width.min(self.width.saturating_sub(x)) as usize * 4;
        for row in 0..other.height.min(self.height.saturating_sub(y)) {
            let src = row as usize * other.width as usize * 4;
            let dst = ((y + row) as usize * self.width as usize + x as usize) * 4;
            self.rgba[dst..dst + w].copy_from_slice(&other.rgba[src..src + w]);
        }
    }

    /// This picture resampled to `width × height` by area averaging (for shrinking; it
    /// also enlarges, by nearest pixel).
    pub fn resized(&self, width: u32, height: u32) -> Picture {
        let (width, height) = (width.max(1), height.max(1));
        let columns = spans(self.width, width);
        let rows = spans(self.height, height);
        let mut out = Vec::with_capacity(width as usize * height as usize * 4);
        for row in &rows {
            for column in &columns {
                let mut sum = [0.0f32; 4];
                let mut weight = 0.0;
                for &(y, wy) in row {
                    for &(x, wx) in column {
                        let p = self.pixel(x, y);
                        let w = wx * wy;
                        for c in 0..4 {
                            sum[c] += f32::from(p[c]) * w;
                        }
                        weight += w;
                    }
                }
                out.extend(sum.map(|s| (s / weight).round().clamp(0.0, 255.0) as u8));
            }
        }
        Picture {
            width,
            height,
            rgba: out,
        }
    }
}

/// For each of `n` output pixels along an axis of `len` source pixels, the source pixels it
/// covers and how much of each.
fn spans(len: u32, n: u32) -> Vec<Vec<(u32, f32)>> {
    let len = len.max(1);
    let scale = len as f64 / n as f64;
    (0..n)
        .map(|i| {
            let (a, b) = (i as f64 * scale, (i + 1) as f64 * scale);
            let first = (a.floor() as u32).min(len - 1);
            let last = ((b.ceil() as u32).max(first + 1)).min(len);
            let mut cover: Vec<(u32, f32)> = (first..last)
                .map(|p| {
                    let w = (b.min(f64::from(p) + 1.0) - a.max(f64::from(p))).max(0.0);
                    (p, w as f32)
                })
                .filter(|&(_, w)| w > 0.0)
                .collect();
            if cover.is_empty() {
                cover.push((first, 1.0));
            }
            cover
        })
        .collect()
}

/// How a stereo frame's two eyes are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum StereoLayout {
    /// Left eye left, right eye right, each at full size (`2W × H`).
    #[default]
    SideBySide,
    /// Side by side, each eye squeezed to half width (`W × H`, for 3D TVs' half-SBS mode).
    SideBySideHalf,
    /// Left eye on top, each at full size (`W × 2H`).
    TopBottom,
    /// Top-bottom, each eye squeezed to half height (`W × H`).
    TopBottomHalf,
    /// Two pictures per frame, `left` and `right` (`W × H` each).
    Separate,
    /// One red-cyan picture: red from the left eye's luminance, green and blue from the
    /// right eye ("half-colour" anaglyph, which spares the eyes the rivalry of saturated
    /// reds), `W × H`.
    Anaglyph,
}

impl StereoLayout {
    /// Every layout, with its command-line name.
    pub const ALL: [(StereoLayout, &'static str); 6] = [
        (StereoLayout::SideBySide, "sbs"),
        (StereoLayout::SideBySideHalf, "sbs-half"),
        (StereoLayout::TopBottom, "tb"),
        (StereoLayout::TopBottomHalf, "tb-half"),
        (StereoLayout::Separate, "separate"),
        (StereoLayout::Anaglyph, "anaglyph"),
    ];

    /// The pictures written per frame, by name (the name prefixes their files).
    pub fn streams(self) -> &'static [&'static str] {
        match self {
            StereoLayout::Separate => &["left", "right"],
            _ => &["frame"],
        }
    }

    /// The size of each written picture for eyes of `width × height`.
    pub fn output_size(self, width: u32, height: u32) -> (u32, u32) {
        match self {
            StereoLayout::SideBySide => (width * 2, height),
            StereoLayout::TopBottom => (width, height * 2),
            StereoLayout::SideBySideHalf => ((width / 2).max(1) * 2, height),
            StereoLayout::TopBottomHalf => (width, (height / 2).max(1) * 2),
            StereoLayout::Separate | StereoLayout::Anaglyph => (width, height),
        }
    }

    /// Lays out one stereo frame: one picture per [`streams`](Self::streams) entry.
    ///
    /// ```
    /// use bevy_walkthrough::film::frames::{Picture, StereoLayout};
    /// let left = Picture::filled(4, 2, [200, 0, 0, 255]);
    /// let right = Picture::filled(4, 2, [0, 0, 200, 255]);
    /// let [sbs] = &StereoLayout::SideBySideHalf.compose(&left, &right).unwrap()[..] else { panic!() };
    /// assert_eq!((sbs.width, sbs.height), (4, 2));
    /// assert_eq!((sbs.pixel(0, 0), sbs.pixel(3, 1)), ([200, 0, 0, 255], [0, 0, 200, 255]));
    /// ```
    pub fn compose(self, left: &Picture, right: &Picture) -> Result<Vec<Picture>, FrameError> {
        for p in [left, right] {
            if p.rgba.len() != p.width as usize * p.height as usize * 4 {
                return Err(FrameError::BadLength {
                    width: p.width,
                    height: p.height,
                    len: p.rgba.len(),
                });
            }
        }
        if (left.width, left.height) != (right.width, right.height) {
            return Err(FrameError::EyesDiffer(
                left.width,
                left.height,
                right.width,
                right.height,
            ));
        }
        let (w, h) = (left.width, left.height);
        let (ow, oh) = self.output_size(w, h);
        let pair = |a: &Picture, b: &Picture, across: bool| {
            let mut out = Picture::filled(ow, oh, [0, 0, 0, 255]);
            out.blit(a, 0, 0);
            let (x, y) = if across { (a.width, 0) } else { (0, a.height) };
            out.blit(b, x, y);
            out
        };
        Ok(match self {
            StereoLayout::SideBySide => vec![pair(left, right, true)],
            StereoLayout::TopBottom => vec![pair(left, right, false)],
            StereoLayout::SideBySideHalf => {
                let half = |p: &Picture| p.resized(ow / 2, h);
                vec![pair(&half(left), &half(right), true)]
            }
            StereoLayout::TopBottomHalf => {
                let half = |p: &Picture| p.resized(w, oh / 2);
                vec![pair(&half(left), &half(right), false)]
            }
            StereoLayout::Separate => vec![left.clone(), right.clone()],
            StereoLayout::Anaglyph => vec![anaglyph(left, right)],
        })
    }
}

impl fmt::Display for StereoLayout {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = Self::ALL
            .iter()
            .find(|(l, _)| l == self)
            .map_or("?", |l| l.1);
        f.write_str(name)
    }
}

impl FromStr for StereoLayout {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .iter()
            .find(|(_, name)| *name == s)
            .map(|(l, _)| *l)
            .ok_or_else(|| {
                let names: Vec<_> = Self::ALL.iter().map(|l| l.1).collect();
                format!("unknown stereo layout {s:?} (one of {})", names.join(", "))
            })
    }
}

/// The half-colour red-cyan anaglyph of a pair of the same size.
fn anaglyph(left: &Picture, right: &Picture) -> Picture {
    let rgba = left
        .rgba
        .chunks_exact(4)
        .zip(right.rgba.chunks_exact(4))
        .flat_map(|(l, r)| {
            let luma = 0.299 * f32::from(l[0]) + 0.587 * f32::from(l[1]) + 0.114 * f32::from(l[2]);
            [luma.round().min(255.0) as u8, r[1], r[2], 255]
        })
        .collect();
    Picture {
        width: left.width,
        height: left.height,
        rgba,
    }
}

/// The frames of a shot of `seconds` at `fps`: `seconds × fps` rounded to the nearest frame
/// (so 2.5 s at 24 fps is 60 frames, frame `k` shows time `k / fps`).
///
/// ```
/// use bevy_walkthrough::film::frames::frame_count;
/// assert_eq!(frame_count(2.5, 24), Ok(60));
/// assert!(frame_count(0.0, 30).is_err() && frame_count(f64::NAN, 30).is_err());
/// ```
pub fn frame_count(seconds: f64, fps: u32) -> Result<u32, FrameError> {
    let frames = seconds * f64::from(fps);
    if !frames.is_finite() || frames.round() < 1.0 || frames.round() > f64::from(MAX_FRAMES) {
        return Err(FrameError::BadDuration { seconds, fps });
    }
    Ok(frames.round() as u32)
}

/// A contact sheet: the pictures shrunk to `thumb_width` (keeping their aspect) in rows of
/// `columns`, 4-pixel dark gutters between them.
pub fn contact_sheet(pictures: &[Picture], columns: u32, thumb_width: u32) -> Option<Picture> {
    let first = pictures.first()?;
    let columns = columns.clamp(1, pictures.len() as u32);
    let tw = thumb_width.max(1);
    let th =
        ((u64::from(first.height) * u64::from(tw)) / u64::from(first.width.max(1))).max(1) as u32;
    let rows = (pictures.len() as u32).div_ceil(columns);
    let gap = 4;
    let mut sheet = Picture::filled(
        columns * (tw + gap) + gap,
        rows * (th + gap) + gap,
        [24, 24, 28, 255],
    );
    for (i, p) in pictures.iter().enumerate() {
        let (c, r) = (i as u32 % columns, i as u32 / columns);
        sheet.blit(
            &p.resized(tw, th),
            gap + c * (tw + gap),
            gap + r * (th + gap),
        );
    }
    Some(sheet)
}
