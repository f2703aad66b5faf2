//! BVH parser (paper III.E's motion library reads motion-capture clips in this format).
//!
//! Stages:
//! 1. **Lexing**: whitespace-separated tokens over raw bytes (spaces, tabs, CR/LF, form
//!    feeds), each with its line number; a UTF-8 byte-order mark is skipped.
//! 2. **Hierarchy**: one or more `ROOT` blocks, read with an explicit stack (no recursion, so
//!    deep nesting cannot overflow). Keywords ignore ASCII case; a joint name is every token on
//!    the keyword's line before `{` (names with spaces survive). `OFFSET` is required exactly
//!    once per joint and End Site; `CHANNELS n` must be followed by `n` channel names, in any
//!    order, on any joint (position channels included).
//! 3. **Motion**: `Frames:` and `Frame Time:` (also glued, as in `Frames:12`), then every
//!    remaining token is a value. Frames are the complete rows present: a declared count
//!    that disagrees becomes a [`BvhWarning`], an incomplete last frame is an error.
//!
//! Numbers use Rust's float grammar (`.5`, `5.`, `-0`, `1e-3`); `nan`/`inf` are rejected.
//! Nothing is allocated from a count in the file: the frame buffer's reservation is capped by
//! the bytes left (each value needs at least two bytes).

use glam::Vec3;

use super::error::{BvhError, BvhWarning, shown};
use super::model::{Bvh, BvhJoint, Channel};

/// Parses a BVH file, dropping warnings.
///
/// ```
/// let text = b"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n\
///     End Site\n {\n OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: .5\n1 2 3\n";
/// let bvh = bevy_walkthrough::rig::bvh::parse(text).unwrap();
/// assert_eq!(bvh.joints[0].name, "Hips");
/// assert_eq!((bvh.frame_count, bvh.frame_time, bvh.end_site_count()), (1, 0.5, 1));
/// assert!(bevy_walkthrough::rig::bvh::parse(&text[..40]).is_err());
/// ```
pub fn parse(input: &[u8]) -> Result<Bvh, BvhError> {
    parse_with_warnings(input).map(|(bvh, _)| bvh)
}

/// Parses a BVH file and reports recoverable oddities.
///
/// ```
/// use bevy_walkthrough::rig::bvh::{error::BvhWarning, parse::parse_with_warnings};
/// let text = b"HIERARCHY ROOT a { OFFSET 0 0 0 CHANNELS 1 Zrotation } \
///     MOTION Frames: 3 Frame Time: 0.1 10 20";
/// let (bvh, warnings) = parse_with_warnings(text).unwrap();
/// assert_eq!(bvh.frame_count, 2);
/// assert_eq!(warnings, vec![BvhWarning::FrameCountMismatch { declared: 3, read: 2 }]);
/// ```
pub fn parse_with_warnings(input: &[u8]) -> Result<(Bvh, Vec<BvhWarning>), BvhError> {
    let input = input.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(input);
    let mut lx = Lexer {
        src: input,
        pos: 0,
        line: 1,
    };
    let first = lx.expect("HIERARCHY")?;
    if !first.is("HIERARCHY") {
        return Err(unexpected(first, "HIERARCHY"));
    }
    let mut joints = Vec::new();
    loop {
        let tok = lx.expect("ROOT or MOTION")?;
        if tok.is("ROOT") {
            parse_root(&mut lx, tok.line, &mut joints)?;
        } else if tok.is("MOTION") && !joints.is_empty() {
            break;
        } else {
            return Err(unexpected(
                tok,
                if joints.is_empty() {
                    "ROOT"
                } else {
                    "ROOT or MOTION"
                },
            ));
        }
    }
    let mut warnings = duplicate_names(&joints);
    let channels = joints.iter().map(|j: &BvhJoint| j.channels.len()).sum();
    let motion = parse_motion(&mut lx, channels)?;
    if motion.declared != motion.frame_count as u64 {
        warnings.push(BvhWarning::FrameCountMismatch {
            declared: motion.declared,
            read: motion.frame_count,
        });
    }
    let bvh = Bvh {
        joints,
        frame_time: motion.frame_time,
        frame_count: motion.frame_count,
        frames: motion.values,
    };
    Ok((bvh, warnings))
}

/// A token and the line it starts on.
#[derive(Debug, Clone, Copy)]
struct Token<'a> {
    text: &'a [u8],
    line: usize,
}

impl Token<'_> {
    /// Equal to a keyword, ignoring ASCII case.
    fn is(&self, keyword: &str) -> bool {
        self.text.eq_ignore_ascii_case(keyword.as_bytes())
    }
}

/// Splits bytes into whitespace-separated tokens.
#[derive(Debug, Clone)]
struct Lexer<'a> {
    src: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Lexer<'a> {
    fn next(&mut self) -> Option<Token<'a>> {
        while let Some(&b) = self.src.get(self.pos) {
            if !is_space(b) {
                break;
            }
            self.line += usize::from(b == b'\n');
            self.pos += 1;
        }
        let start = self.pos;
        while self.src.get(self.pos).is_some_and(|&b| !is_space(b)) {
            self.pos += 1;
        }
        (self.pos > start).then(|| Token {
            text: &self.src[start..self.pos],
            line: self.line,
        })
    }

    fn peek(&self) -> Option<Token<'a>> {
        self.clone().next()
    }

    /// The next token, or an end-of-file error naming what was expected.
    fn expect(&mut self, expected: &'static str) -> Result<Token<'a>, BvhError> {
        self.next().ok_or(BvhError::UnexpectedEof {
            line: self.line,
            expected,
        })
    }

    /// Bytes not yet read.
    fn remaining(&self) -> usize {
        self.src.len() - self.pos
    }
}

fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\n' | 0x0b | 0x0c)
}

fn unexpected(tok: Token, expected: &'static str) -> BvhError {
    BvhError::Unexpected {
        line: tok.line,
        expected,
        found: shown(tok.text),
    }
}

/// A finite `f32` token.
fn number(tok: Token) -> Result<f32, BvhError> {
    std::str::from_utf8(tok.text)
        .ok()
        .and_then(|s| s.parse::<f32>().ok())
        .filter(|v| v.is_finite())
        .ok_or_else(|| BvhError::InvalidNumber {
            line: tok.line,
            text: shown(tok.text),
        })
}

/// A non-negative integer token.
fn count(tok: Token) -> Result<u64, BvhError> {
    std::str::from_utf8(tok.text)
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
        .ok_or_else(|| BvhError::InvalidNumber {
            line: tok.line,
            text: shown(tok.text),
        })
}

fn read_vec3(lx: &mut Lexer) -> Result<Vec3, BvhError> {
    let mut v = [0.0; 3];
    for c in &mut v {
        *c = number(lx.expect("a number")?)?;
    }
    Ok(Vec3::from_array(v))
}

/// What the hierarchy reader is inside of.
#[derive(Debug, Clone, Copy)]
enum Open {
    Joint {
        index: usize,
        has_offset: bool,
    },
    EndSite {
        joint: usize,
        offset: Option<Vec3>,
        line: usize,
    },
}

/// Reads one `ROOT` block (the `ROOT` token already consumed).
fn parse_root(lx: &mut Lexer, line: usize, joints: &mut Vec<BvhJoint>) -> Result<(), BvhError> {
    let mut stack = vec![open_joint(lx, line, None, joints)?];
    while let Some(&top) = stack.last() {
        let tok = lx.expect("OFFSET, CHANNELS, JOINT, End Site or }")?;
        let depth = stack.len() - 1;
        match top {
            Open::Joint { index, has_offset } => {
                if tok.is("OFFSET") {
                    if has_offset {
                        return Err(offset_error(tok.line, &joints[index].name));
                    }
                    joints[index].offset = read_vec3(lx)?;
                    stack[depth] = Open::Joint {
                        index,
                        has_offset: true,
                    };
                } else if tok.is("CHANNELS") {
                    if !joints[index].channels.is_empty() {
                        return Err(unexpected(tok, "one CHANNELS line per joint"));
                    }
                    joints[index].channels = read_channels(lx)?;
                } else if tok.is("JOINT") {
                    stack.push(open_joint(lx, tok.line, Some(index), joints)?);
                } else if tok.is("End") {
                    let site = lx.expect("Site")?;
                    if !site.is("Site") {
                        return Err(unexpected(site, "Site"));
                    }
                    expect_brace(lx)?;
                    stack.push(Open::EndSite {
                        joint: index,
                        offset: None,
                        line: tok.line,
                    });
                } else if tok.is("}") {
                    if !has_offset {
                        return Err(offset_error(tok.line, &joints[index].name));
                    }
                    stack.pop();
                } else {
                    return Err(unexpected(tok, "OFFSET, CHANNELS, JOINT, End Site or }"));
                }
            }
            Open::EndSite {
                joint,
                offset,
                line,
            } => {
                if tok.is("OFFSET") && offset.is_none() {
                    stack[depth] = Open::EndSite {
                        joint,
                        offset: Some(read_vec3(lx)?),
                        line,
                    };
                } else if tok.is("}") {
                    let offset = offset.ok_or(BvhError::Offset {
                        line,
                        what: "End Site".into(),
                    })?;
                    joints[joint].end_sites.push(offset);
                    stack.pop();
                } else {
                    return Err(unexpected(tok, "OFFSET or } in End Site"));
                }
            }
        }
    }
    Ok(())
}

fn offset_error(line: usize, name: &str) -> BvhError {
    BvhError::Offset {
        line,
        what: format!("joint {name:?}"),
    }
}

/// Reads a joint's name and opening brace and appends the joint.
fn open_joint(
    lx: &mut Lexer,
    line: usize,
    parent: Option<usize>,
    joints: &mut Vec<BvhJoint>,
) -> Result<Open, BvhError> {
    let mut parts: Vec<&[u8]> = Vec::new();
    let mut brace = false;
    while let Some(tok) = lx.peek().filter(|t| t.line == line && t.text != b"{") {
        lx.next();
        if let Some(stem) = tok.text.strip_suffix(b"{") {
            parts.push(stem);
            brace = true;
            break;
        }
        parts.push(tok.text);
    }
    let name = parts
        .iter()
        .map(|p| String::from_utf8_lossy(p))
        .collect::<Vec<_>>()
        .join(" ");
    if name.is_empty() {
        return Err(BvhError::MissingName { line });
    }
    if !brace {
        expect_brace(lx)?;
    }
    joints.push(BvhJoint {
        name,
        parent,
        offset: Vec3::ZERO,
        channels: Vec::new(),
        end_sites: Vec::new(),
    });
    Ok(Open::Joint {
        index: joints.len() - 1,
        has_offset: false,
    })
}

fn expect_brace(lx: &mut Lexer) -> Result<(), BvhError> {
    let tok = lx.expect("{")?;
    if tok.text == b"{" {
        Ok(())
    } else {
        Err(unexpected(tok, "{"))
    }
}

/// `CHANNELS n name...` after the keyword; the list grows only with names actually present.
fn read_channels(lx: &mut Lexer) -> Result<Vec<Channel>, BvhError> {
    let n = count(lx.expect("a channel count")?)?;
    let mut channels = Vec::new();
    for _ in 0..n {
        let tok = lx.expect("a channel name")?;
        let channel = std::str::from_utf8(tok.text)
            .ok()
            .and_then(Channel::from_name);
        channels.push(channel.ok_or_else(|| BvhError::UnknownChannel {
            line: tok.line,
            name: shown(tok.text),
        })?);
    }
    Ok(channels)
}

/// The `MOTION` section's contents.
struct Motion {
    declared: u64,
    frame_time: f32,
    frame_count: usize,
    values: Vec<f32>,
}

/// Reads `Frames:`, `Frame Time:` and the values after `MOTION`.
fn parse_motion(lx: &mut Lexer, channels: usize) -> Result<Motion, BvhError> {
    let declared = count(labelled(lx, None, "Frames:")?)?;
    let time_tok = labelled(lx, Some("Frame"), "Time:")?;
    let frame_time = number(time_tok)?;
    if frame_time <= 0.0 {
        return Err(BvhError::InvalidFrameTime {
            line: time_tok.line,
            value: frame_time,
        });
    }
    let cap = usize::try_from(declared)
        .unwrap_or(usize::MAX)
        .saturating_mul(channels)
        .min(lx.remaining() / 2 + 1);
    let mut values = Vec::with_capacity(cap);
    while let Some(tok) = lx.next() {
        if channels == 0 {
            return Err(unexpected(tok, "end of file (no joint has channels)"));
        }
        values.push(number(tok)?);
    }
    let frame_count = values.len().checked_div(channels).unwrap_or(0);
    let got = values.len() - frame_count * channels;
    if got != 0 {
        return Err(BvhError::TruncatedFrame {
            frame: frame_count,
            got,
            expected: channels,
        });
    }
    Ok(Motion {
        declared,
        frame_time,
        frame_count,
        values,
    })
}

/// The value token after `[first] label`, where the value may be glued to the label.
fn labelled<'a>(
    lx: &mut Lexer<'a>,
    first: Option<&'static str>,
    label: &'static str,
) -> Result<Token<'a>, BvhError> {
    if let Some(word) = first {
        let tok = lx.expect(word)?;
        if !tok.is(word) {
            return Err(unexpected(tok, word));
        }
    }
    let tok = lx.expect(label)?;
    if tok.is(label) {
        return lx.expect("a number");
    }
    match tok.text.split_at_checked(label.len()) {
        Some((head, value)) if head.eq_ignore_ascii_case(label.as_bytes()) => Ok(Token {
            text: value,
            line: tok.line,
        }),
        _ => Err(unexpected(tok, label)),
    }
}

/// A warning per name used by more than one joint, in first-use order.
fn duplicate_names(joints: &[BvhJoint]) -> Vec<BvhWarning> {
    let mut seen = std::collections::BTreeMap::new();
    let mut out = Vec::new();
    for j in joints {
        let n = seen.entry(j.name.as_str()).or_insert(0usize);
        *n += 1;
        if *n == 2 {
            out.push(BvhWarning::DuplicateJointName {
                name: j.name.clone(),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::model::Axis;
    use super::*;

    const TWO_JOINTS: &str = "HIERARCHY\r\nROOT\tHips\r\n{\r\n\tOFFSET 1 2 3\r\n\tCHANNELS 6 Xposition Yposition \
        Zposition Yrotation Xrotation Zrotation\r\n\tJOINT Left Arm\r\n\t{\r\n\t\tOFFSET .5 -0 1e1\r\n\t\tCHANNELS 3 \
        Xposition Zrotation Xrotation\r\n\t\tEnd Site\r\n\t\t{\r\n\t\t\tOFFSET 0 0 1\r\n\t\t}\r\n\t}\r\n}\r\n\
        MOTION\r\nFrames:    2\r\nFrame Time:\t.0083333\r\n0 1 2 3 4 5 6 7 8\r\n9 10 11\r\n12 13 14 15 16 17\r\n";

    #[test]
    fn reads_crlf_tabs_names_with_spaces_and_any_channels() {
        let (bvh, warnings) = parse_with_warnings(TWO_JOINTS.as_bytes()).unwrap();
        assert!(warnings.is_empty());
        assert_eq!(bvh.joints.len(), 2);
        assert_eq!(bvh.joints[1].name, "Left Arm");
        assert_eq!(bvh.joints[1].parent, Some(0));
        assert_eq!(bvh.joints[1].offset, Vec3::new(0.5, 0.0, 10.0));
        assert_eq!(
            bvh.joints[1].channels,
            vec![
                Channel::Position(Axis::X),
                Channel::Rotation(Axis::Z),
                Channel::Rotation(Axis::X)
            ]
        );
        assert_eq!(bvh.joints[0].channels[3], Channel::Rotation(Axis::Y));
        assert_eq!(bvh.joints[1].end_sites, vec![Vec3::Z]);
        assert_eq!(bvh.frame_time, 0.0083333);
        // Rows wrapped over lines still form frames of nine values.
        assert_eq!(bvh.frame_count, 2);
        assert_eq!(bvh.frame(1).unwrap()[0], 9.0);
    }

    #[test]
    fn disagreeing_frame_count_warns_and_uses_the_data() {
        let text = TWO_JOINTS.replace("Frames:    2", "Frames: 1");
        let (bvh, warnings) = parse_with_warnings(text.as_bytes()).unwrap();
        assert_eq!(bvh.frame_count, 2);
        assert_eq!(
            warnings,
            vec![BvhWarning::FrameCountMismatch {
                declared: 1,
                read: 2
            }]
        );
        let huge = TWO_JOINTS.replace("Frames:    2", "Frames: 18446744073709551615");
        assert_eq!(parse(huge.as_bytes()).unwrap().frame_count, 2);
    }

    #[test]
    fn multiple_roots_and_glued_labels() {
        let text = "HIERARCHY ROOT a{ OFFSET 0 0 0 CHANNELS 1 Zrotation } ROOT b { OFFSET 1 0 0 \
            CHANNELS 1 Xrotation } MOTION Frames:2 Frame Time:0.5 1 2 3 4";
        let bvh = parse(text.as_bytes()).unwrap();
        assert_eq!(bvh.roots(), vec![0, 1]);
        assert_eq!(bvh.frames, vec![1.0, 2.0, 3.0, 4.0]);
        assert_eq!(bvh.frame_time, 0.5);
    }

    #[test]
    fn bad_input_gives_clear_errors() {
        type Check = fn(&BvhError) -> bool;
        let cases: [(&str, Check); 8] = [
            ("", |e| matches!(e, BvhError::UnexpectedEof { .. })),
            ("HIERARCHY MOTION", |e| {
                matches!(
                    e,
                    BvhError::Unexpected {
                        expected: "ROOT",
                        ..
                    }
                )
            }),
            ("HIERARCHY ROOT a { CHANNELS 1 Wrotation", |e| {
                matches!(e, BvhError::UnknownChannel { .. })
            }),
            ("HIERARCHY ROOT a { OFFSET 0 0 x", |e| {
                matches!(e, BvhError::InvalidNumber { .. })
            }),
            ("HIERARCHY ROOT a { }", |e| {
                matches!(e, BvhError::Offset { .. })
            }),
            ("HIERARCHY ROOT a { OFFSET 0 0 0 End Site { } }", |e| {
                matches!(e, BvhError::Offset { .. })
            }),
            (
                "HIERARCHY ROOT a { OFFSET 0 0 0 } MOTION Frames: 0 Frame Time: 0",
                |e| matches!(e, BvhError::InvalidFrameTime { .. }),
            ),
            ("HIERARCHY ROOT a { OFFSET 0 0 nan }", |e| {
                matches!(e, BvhError::InvalidNumber { .. })
            }),
        ];
        for (text, check) in cases {
            let err = parse(text.as_bytes()).unwrap_err();
            assert!(check(&err), "{text:?} gave {err}");
        }
        let cut = TWO_JOINTS.trim_end().strip_suffix(" 17").unwrap();
        assert_eq!(
            parse(cut.as_bytes()).unwrap_err(),
            BvhError::TruncatedFrame {
                frame: 1,
                got: 8,
                expected: 9
            }
        );
    }

    #[test]
    fn channels_count_larger_than_input_is_an_error_not_an_allocation() {
        let text = "HIERARCHY ROOT a { OFFSET 0 0 0 CHANNELS 4000000000 Xrotation";
        assert!(matches!(
            parse(text.as_bytes()),
            Err(BvhError::UnexpectedEof { .. })
        ));
    }

    #[test]
    fn deep_nesting_does_not_recurse() {
        let depth = 20_000;
        let mut text = String::from("HIERARCHY ROOT r { OFFSET 0 0 0 ");
        for _ in 0..depth {
            text.push_str("JOINT j { OFFSET 0 0 1 ");
        }
        text.push_str(&"} ".repeat(depth + 1));
        text.push_str("MOTION Frames: 0 Frame Time: 1");
        let (bvh, warnings) = parse_with_warnings(text.as_bytes()).unwrap();
        assert_eq!(bvh.joints.len(), depth + 1);
        assert_eq!(
            warnings,
            vec![BvhWarning::DuplicateJointName { name: "j".into() }]
        );
    }

    #[test]
    fn every_prefix_fails_cleanly() {
        let full = parse(TWO_JOINTS.as_bytes()).unwrap();
        let motion = TWO_JOINTS.find("Frame Time").unwrap();
        for cut in 0..TWO_JOINTS.len() {
            match parse(&TWO_JOINTS.as_bytes()[..cut]) {
                // A cut file is an error that says where it stopped (a line, or a frame)...
                Err(e) => {
                    let message = e.to_string();
                    let located = message.contains("line") || message.contains("frame");
                    assert!(located, "cut at {cut}: {message:?}");
                }
                // ...or, cut inside the frames, the whole hierarchy with the frames before
                // the cut (a short last row is dropped).
                Ok(bvh) => {
                    assert!(cut > motion, "cut at {cut} parsed");
                    assert_eq!(bvh.joints, full.joints, "cut at {cut}");
                    assert!(bvh.frame_count <= full.frame_count, "cut at {cut}");
                }
            }
        }
    }
}
