//! Mesh file reading for the LOD benchmark and corpus tests (not part of the library).
//!
//! OBJ goes through `tobj`, PLY through `ply-rs` (faces from a `face` element or, as in
//! igea.ply, a `tristrips` element with `-1` restarts), and OFF through the small bounded
//! reader below (ASCII and "OFF BINARY"). Before any allocation, the OFF reader checks the
//! declared counts against what the file can hold, so a file like OutOfMemory.off, which
//! declares 353,535,235,358 vertices in 309 bytes, is rejected without allocating.
//! Polygons are fan-triangulated. Every file ends in `MeshData::validate`, so out-of-range
//! indices are an error rather than a panic later.

#![allow(dead_code)]

use std::io::Cursor;
use std::path::Path;

use bevy_walkthrough::lod::qem::{MeshData, MeshError};
use glam::{Vec2, Vec3};

/// Why a mesh file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum MeshIoError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The extension is not .obj, .ply or .off.
    #[error("{0}: unknown mesh format")]
    UnknownFormat(String),
    /// tobj rejected the OBJ file.
    #[error("OBJ: {0}")]
    Obj(#[from] tobj::LoadError),
    /// ply-rs rejected the PLY file, or it lacks the expected elements.
    #[error("PLY: {0}")]
    Ply(String),
    /// The OFF file is malformed.
    #[error("OFF: {0}")]
    Off(String),
    /// The file has no triangles.
    #[error("the file has no triangles")]
    Empty,
    /// The mesh read is inconsistent (e.g. an index past the vertices).
    #[error("invalid mesh: {0}")]
    Invalid(#[from] MeshError),
}

/// Reads an .obj, .ply or .off file (positions, and UV0/normals where the format has them).
pub fn load(path: &Path) -> Result<MeshData, MeshIoError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let mesh = match ext.as_str() {
        "obj" => read_obj(path)?,
        "ply" => read_ply(&read_bytes(path)?)?,
        "off" => read_off(&read_bytes(path)?)?,
        _ => return Err(MeshIoError::UnknownFormat(path.display().to_string())),
    };
    if mesh.indices.is_empty() {
        return Err(MeshIoError::Empty);
    }
    mesh.validate()?;
    Ok(mesh)
}

fn read_bytes(path: &Path) -> Result<Vec<u8>, MeshIoError> {
    std::fs::read(path).map_err(|source| MeshIoError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// The same mesh with attributes dropped and vertices welded by position (what both
/// simplifiers get in the benchmark).
pub fn positions_only(mesh: &MeshData) -> MeshData {
    let welded = bevy_walkthrough::lod::qem::topology::weld_positions(&mesh.positions);
    MeshData {
        positions: welded
            .first_vertex
            .iter()
            .map(|&v| mesh.positions[v as usize])
            .collect(),
        indices: mesh
            .indices
            .iter()
            .map(|&i| welded.point_of_vertex[i as usize])
            .collect(),
        ..Default::default()
    }
}

/// Reads an OBJ file with tobj (all models, triangulated, one index per vertex).
pub fn read_obj(path: &Path) -> Result<MeshData, MeshIoError> {
    // One index per vertex, triangulated, points and lines skipped.
    let options = tobj::GPU_LOAD_OPTIONS;
    let (models, _materials) = tobj::load_obj(path, &options)?;
    let mut out = MeshData::default();
    let with_uv = models
        .iter()
        .all(|m| !m.mesh.texcoords.is_empty() || m.mesh.positions.is_empty());
    let with_normals = models
        .iter()
        .all(|m| !m.mesh.normals.is_empty() || m.mesh.positions.is_empty());
    for m in &models {
        let base = out.positions.len() as u32;
        let count = m.mesh.positions.len() / 3;
        out.positions.extend(
            m.mesh
                .positions
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0], p[1], p[2])),
        );
        if with_uv {
            out.uvs.extend(
                m.mesh
                    .texcoords
                    .chunks_exact(2)
                    .map(|t| Vec2::new(t[0], 1.0 - t[1])),
            );
        }
        if with_normals {
            out.normals.extend(
                m.mesh
                    .normals
                    .chunks_exact(3)
                    .map(|n| Vec3::new(n[0], n[1], n[2])),
            );
        }
        for &i in &m.mesh.indices {
            if i as usize >= count {
                return Err(MeshIoError::Invalid(MeshError::IndexOutOfRange {
                    at: out.indices.len(),
                    index: i,
                    vertices: count,
                }));
            }
            out.indices.push(base + i);
        }
    }
    Ok(out)
}

/// Reads a PLY file (ASCII or binary) with ply-rs. A header with CRLF line ends or a leading
/// blank line is normalised first.
pub fn read_ply(bytes: &[u8]) -> Result<MeshData, MeshIoError> {
    use ply_rs::parser::Parser;
    use ply_rs::ply::DefaultElement;
    let fixed = normalise_ply_header(bytes);
    let parser = Parser::<DefaultElement>::new();
    let ply = parser
        .read_ply(&mut Cursor::new(fixed))
        .map_err(|e| MeshIoError::Ply(e.to_string()))?;
    let vertices = ply
        .payload
        .get("vertex")
        .ok_or_else(|| MeshIoError::Ply("no vertex element".into()))?;
    let mut out = MeshData::default();
    for v in vertices {
        let c = |k: &str| v.get(k).and_then(scalar).unwrap_or(0.0);
        out.positions.push(Vec3::new(c("x"), c("y"), c("z")));
    }
    if let Some(faces) = ply.payload.get("face") {
        for f in faces {
            let list = f.get("vertex_indices").or_else(|| f.get("vertex_index"));
            fan(&list.map(list_of).unwrap_or_default(), &mut out.indices);
        }
    }
    if let Some(strips) = ply.payload.get("tristrips") {
        for s in strips {
            let list = s.get("vertex_indices").map(list_of).unwrap_or_default();
            strip(&list, &mut out.indices);
        }
    }
    Ok(out)
}

/// Drops blank lines before `ply` and turns CRLF into LF inside the header.
fn normalise_ply_header(bytes: &[u8]) -> Vec<u8> {
    let start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(bytes.len());
    let body = &bytes[start..];
    let end = body
        .windows(10)
        .position(|w| w == b"end_header")
        .map_or(body.len(), |p| {
            let after = p + 10;
            match body.get(after..after + 2) {
                Some(b"\r\n") => after + 2,
                _ => (after + 1).min(body.len()),
            }
        });
    let mut out: Vec<u8> = body[..end]
        .iter()
        .copied()
        .filter(|&b| b != b'\r')
        .collect();
    if !out.ends_with(b"\n") {
        out.push(b'\n');
    }
    out.extend_from_slice(&body[end..]);
    out
}

fn scalar(p: &ply_rs::ply::Property) -> Option<f32> {
    use ply_rs::ply::Property as P;
    Some(match *p {
        P::Float(x) => x,
        P::Double(x) => x as f32,
        P::Int(x) => x as f32,
        P::UInt(x) => x as f32,
        P::Short(x) => f32::from(x),
        P::UShort(x) => f32::from(x),
        P::Char(x) => f32::from(x),
        P::UChar(x) => f32::from(x),
        _ => return None,
    })
}

fn list_of(p: &ply_rs::ply::Property) -> Vec<i64> {
    use ply_rs::ply::Property as P;
    match p {
        P::ListInt(v) => v.iter().map(|&x| i64::from(x)).collect(),
        P::ListUInt(v) => v.iter().map(|&x| i64::from(x)).collect(),
        P::ListShort(v) => v.iter().map(|&x| i64::from(x)).collect(),
        P::ListUShort(v) => v.iter().map(|&x| i64::from(x)).collect(),
        P::ListChar(v) => v.iter().map(|&x| i64::from(x)).collect(),
        P::ListUChar(v) => v.iter().map(|&x| i64::from(x)).collect(),
        _ => Vec::new(),
    }
}

/// Index as `u32`; negative ones (not restarts) become `u32::MAX`, which validation rejects.
fn index(i: i64) -> u32 {
    u32::try_from(i).unwrap_or(u32::MAX)
}

/// Fan-triangulates a polygon.
fn fan(poly: &[i64], out: &mut Vec<u32>) {
    for i in 1..poly.len().saturating_sub(1) {
        out.extend([index(poly[0]), index(poly[i]), index(poly[i + 1])]);
    }
}

/// Triangles of a strip with `-1` restarts, alternating winding.
fn strip(list: &[i64], out: &mut Vec<u32>) {
    for run in list.split(|&i| i < 0) {
        for i in 2..run.len() {
            let (a, b, c) = (run[i - 2], run[i - 1], run[i]);
            if a == b || b == c || a == c {
                continue;
            }
            let t = if i % 2 == 0 { [a, b, c] } else { [b, a, c] };
            out.extend(t.map(index));
        }
    }
}

/// Reads an ASCII or "OFF BINARY" file.
pub fn read_off(bytes: &[u8]) -> Result<MeshData, MeshIoError> {
    const BINARY: &[u8] = b"OFF BINARY";
    let trimmed = &bytes[bytes.iter().take_while(|b| b.is_ascii_whitespace()).count()..];
    if trimmed.starts_with(BINARY) {
        let header_end = trimmed
            .iter()
            .position(|&b| b == b'\n')
            .ok_or_else(|| MeshIoError::Off("no data after the header".into()))?;
        return read_off_binary(&trimmed[header_end + 1..]);
    }
    let text = std::str::from_utf8(bytes)
        .map_err(|_| MeshIoError::Off("ASCII OFF file is not valid UTF-8".into()))?;
    read_off_ascii(text)
}

fn off_error(line: usize, message: impl std::fmt::Display) -> MeshIoError {
    MeshIoError::Off(format!("line {line}: {message}"))
}

fn read_off_ascii(text: &str) -> Result<MeshData, MeshIoError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split('#').next().unwrap_or("").trim()))
        .filter(|(_, l)| !l.is_empty());
    let (n, first) = lines.next().ok_or(MeshIoError::Empty)?;
    let mut head = first.split_whitespace();
    let magic = head.next().unwrap_or("");
    if !magic.ends_with("OFF") || magic.len() > 6 {
        return Err(off_error(
            n,
            format!("expected an OFF header, found {magic:?}"),
        ));
    }
    let mut counts: Vec<&str> = head.collect();
    let mut at = n;
    if counts.is_empty() {
        let (n, l) = lines.next().ok_or_else(|| off_error(n, "no counts line"))?;
        counts = l.split_whitespace().collect();
        at = n;
    }
    let parse = |s: Option<&&str>, what: &str| -> Result<u64, MeshIoError> {
        s.and_then(|x| x.parse::<u64>().ok())
            .ok_or_else(|| off_error(at, format!("bad {what} count")))
    };
    let (nv, nf) = (
        parse(counts.first(), "vertex")?,
        parse(counts.get(1), "face")?,
    );
    // One line per vertex and per face: the file must have that many lines left.
    let available = text.lines().count().saturating_sub(at) as u64;
    if nv.saturating_add(nf) > available {
        return Err(off_error(
            at,
            format!("declares {nv} vertices and {nf} faces but only {available} lines follow"),
        ));
    }
    let mut mesh = MeshData {
        positions: Vec::with_capacity(nv as usize),
        ..Default::default()
    };
    for _ in 0..nv {
        let (n, l) = lines
            .next()
            .ok_or_else(|| off_error(at, "missing vertex line"))?;
        let v: Vec<f32> = l
            .split_whitespace()
            .take(3)
            .map(|x| x.parse::<f32>().map_err(|_| off_error(n, "bad coordinate")))
            .collect::<Result<_, _>>()?;
        if v.len() < 3 {
            return Err(off_error(n, "vertex needs 3 coordinates"));
        }
        mesh.positions.push(Vec3::new(v[0], v[1], v[2]));
    }
    for _ in 0..nf {
        let (n, l) = lines
            .next()
            .ok_or_else(|| off_error(at, "missing face line"))?;
        let mut it = l.split_whitespace();
        let k: usize = it
            .next()
            .and_then(|x| x.parse().ok())
            .ok_or_else(|| off_error(n, "bad face size"))?;
        let poly: Vec<i64> = it
            .take(k)
            .map(|x| x.parse::<i64>().map_err(|_| off_error(n, "bad index")))
            .collect::<Result<_, _>>()?;
        if poly.len() != k {
            return Err(off_error(
                n,
                format!("face declares {k} indices, has {}", poly.len()),
            ));
        }
        fan(&poly, &mut mesh.indices);
    }
    Ok(mesh)
}

/// Little-endian unless the counts only make sense big-endian.
fn read_off_binary(data: &[u8]) -> Result<MeshData, MeshIoError> {
    let word = |at: usize, big: bool| -> Option<[u8; 4]> {
        let b: [u8; 4] = data.get(at..at + 4)?.try_into().ok()?;
        Some(if big { [b[3], b[2], b[1], b[0]] } else { b })
    };
    let fits = |big: bool| -> Option<(u64, u64)> {
        let nv = u64::from(u32::from_le_bytes(word(0, big)?));
        let nf = u64::from(u32::from_le_bytes(word(4, big)?));
        // 12 bytes per vertex, at least 16 per triangle (count + 3 indices).
        let need = 12u64.checked_mul(nv)?.checked_add(16u64.checked_mul(nf)?)?;
        (need + 12 <= data.len() as u64).then_some((nv, nf))
    };
    let big = fits(false).is_none();
    let (nv, nf) =
        fits(big).ok_or_else(|| MeshIoError::Off("binary counts do not fit in the file".into()))?;
    let mut pos = 12usize;
    let mut next = || -> Result<[u8; 4], MeshIoError> {
        let w = word(pos, big).ok_or_else(|| MeshIoError::Off("binary data ends early".into()))?;
        pos += 4;
        Ok(w)
    };
    let mut mesh = MeshData {
        positions: Vec::with_capacity(nv as usize),
        ..Default::default()
    };
    for _ in 0..nv {
        let v = [next()?, next()?, next()?].map(f32::from_le_bytes);
        mesh.positions.push(Vec3::from_array(v));
    }
    // Geomview puts a colour count after each face's indices; some writers (beetle.off)
    // leave it out. Take the layout that consumes the file exactly.
    let faces_at = pos;
    let with_colours = read_binary_faces(data, faces_at, nf, big, false)
        .filter(|(_, end)| *end == data.len())
        .is_none();
    let (indices, _) = read_binary_faces(data, faces_at, nf, big, with_colours)
        .ok_or_else(|| MeshIoError::Off("binary faces run past the end of the file".into()))?;
    mesh.indices = indices;
    Ok(mesh)
}

/// Reads `nf` binary faces from `at`; returns the triangles and where reading stopped, or
/// `None` if the data ends early or a face is implausible.
fn read_binary_faces(
    data: &[u8],
    mut at: usize,
    nf: u64,
    big: bool,
    colours: bool,
) -> Option<(Vec<u32>, usize)> {
    let mut word = || -> Option<u32> {
        let b: [u8; 4] = data.get(at..at + 4)?.try_into().ok()?;
        at += 4;
        Some(if big {
            u32::from_be_bytes(b)
        } else {
            u32::from_le_bytes(b)
        })
    };
    let mut out = Vec::new();
    let mut poly = Vec::new();
    for _ in 0..nf {
        let k = word()? as usize;
        if k > data.len() / 4 {
            return None;
        }
        poly.clear();
        for _ in 0..k {
            poly.push(i64::from(word()? as i32));
        }
        if colours {
            let c = word()? as usize;
            if c > 4 {
                return None;
            }
            for _ in 0..c {
                word()?;
            }
        }
        fan(&poly, &mut out);
    }
    Some((out, at))
}
