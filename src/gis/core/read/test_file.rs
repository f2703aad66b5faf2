//! Writes small `.shp`, `.shx` and `.dbf` files in memory, for tests, examples and fuzzing
//! seeds: byte for byte as the spec lays them out, so tests can also wind, cut and damage them
//! at will.

/// One record to write.
#[derive(Debug, Clone)]
pub enum Rec {
    /// A null shape.
    Null,
    /// Rings of `(x, y)` points, written in the given order and winding.
    Rings(Vec<Vec<(f64, f64)>>),
    /// Rings of `(x, y, z)` points (PolygonZ), with M values.
    RingsZ(Vec<Vec<(f64, f64, f64)>>),
}

/// A clockwise (spec outer) square, closed.
pub fn square(x: f64, y: f64, size: f64) -> Vec<(f64, f64)> {
    vec![
        (x, y),
        (x, y + size),
        (x + size, y + size),
        (x + size, y),
        (x, y),
    ]
}

/// The same ring wound the other way.
pub fn reversed(mut ring: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    ring.reverse();
    ring
}

fn f64s(out: &mut Vec<u8>, values: impl IntoIterator<Item = f64>) {
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
}

fn i32s(out: &mut Vec<u8>, values: impl IntoIterator<Item = i32>) {
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
}

/// The content of one record (shape type included).
fn content(rec: &Rec, shape_type: i32) -> Vec<u8> {
    let mut out = Vec::new();
    let xy: Vec<Vec<(f64, f64)>> = match rec {
        Rec::Null => {
            i32s(&mut out, [0]);
            return out;
        }
        Rec::Rings(r) => r.clone(),
        Rec::RingsZ(r) => r
            .iter()
            .map(|ring| ring.iter().map(|p| (p.0, p.1)).collect())
            .collect(),
    };
    let points: Vec<(f64, f64)> = xy.iter().flatten().copied().collect();
    let (lo, hi) = extent(points.iter().copied());
    i32s(&mut out, [shape_type]);
    f64s(&mut out, [lo.0, lo.1, hi.0, hi.1]);
    i32s(&mut out, [xy.len() as i32, points.len() as i32]);
    let mut start = 0;
    for ring in &xy {
        i32s(&mut out, [start]);
        start += ring.len() as i32;
    }
    f64s(&mut out, points.iter().flat_map(|p| [p.0, p.1]));
    if let Rec::RingsZ(r) = rec {
        let z: Vec<f64> = r.iter().flatten().map(|p| p.2).collect();
        let zlo = z.iter().copied().fold(f64::INFINITY, f64::min);
        let zhi = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        f64s(&mut out, [zlo, zhi]);
        f64s(&mut out, z.iter().copied());
        f64s(&mut out, [0.0, 0.0]);
        f64s(&mut out, z.iter().map(|_| 0.0));
    }
    out
}

fn extent(points: impl Iterator<Item = (f64, f64)>) -> ((f64, f64), (f64, f64)) {
    points.fold(
        (
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        ),
        |(lo, hi), p| {
            (
                (lo.0.min(p.0), lo.1.min(p.1)),
                (hi.0.max(p.0), hi.1.max(p.1)),
            )
        },
    )
}

/// A 100-byte main or index header.
fn header(shape_type: i32, bytes: usize, bbox: [f64; 4]) -> Vec<u8> {
    let mut h = 9994i32.to_be_bytes().to_vec();
    h.extend_from_slice(&[0u8; 20]);
    h.extend_from_slice(&((bytes / 2) as i32).to_be_bytes());
    i32s(&mut h, [1000, shape_type]);
    f64s(&mut h, bbox);
    f64s(&mut h, [0.0; 4]);
    h
}

/// A `.shp` and its `.shx` holding `records` of `shape_type`.
pub fn shp(shape_type: i32, records: &[Rec]) -> (Vec<u8>, Vec<u8>) {
    let mut body = Vec::new();
    let mut index = Vec::new();
    for (i, rec) in records.iter().enumerate() {
        let c = content(rec, shape_type);
        index.extend_from_slice(&(((100 + body.len()) / 2) as i32).to_be_bytes());
        index.extend_from_slice(&((c.len() / 2) as i32).to_be_bytes());
        body.extend_from_slice(&(i as i32 + 1).to_be_bytes());
        body.extend_from_slice(&((c.len() / 2) as i32).to_be_bytes());
        body.extend_from_slice(&c);
    }
    let all = records.iter().flat_map(|r| match r {
        Rec::Null => Vec::new(),
        Rec::Rings(r) => r.iter().flatten().copied().collect(),
        Rec::RingsZ(r) => r.iter().flatten().map(|p| (p.0, p.1)).collect(),
    });
    let (lo, hi) = extent(all);
    let bbox = [lo.0, lo.1, hi.0, hi.1];
    let mut shp = header(shape_type, 100 + body.len(), bbox);
    shp.extend_from_slice(&body);
    let mut shx = header(shape_type, 100 + index.len(), bbox);
    shx.extend_from_slice(&index);
    (shp, shx)
}

/// A dBase III `.dbf`: fields `(name, type, width, decimals)`, rows of raw field bytes
/// (padded with spaces to the width), a deletion mark per row, language driver `ldid`.
pub fn dbf(fields: &[(&str, char, u8, u8)], rows: &[(bool, Vec<&[u8]>)], ldid: u8) -> Vec<u8> {
    let header_len = 32 + 32 * fields.len() + 1;
    let record_len = 1 + fields.iter().map(|f| usize::from(f.2)).sum::<usize>();
    let mut out = vec![3u8, 125, 1, 1];
    out.extend_from_slice(&(rows.len() as u32).to_le_bytes());
    out.extend_from_slice(&(header_len as u16).to_le_bytes());
    out.extend_from_slice(&(record_len as u16).to_le_bytes());
    out.extend_from_slice(&[0u8; 17]);
    out.push(ldid);
    out.extend_from_slice(&[0u8; 2]);
    for (name, kind, width, decimals) in fields {
        let mut d = [0u8; 32];
        d[..name.len()].copy_from_slice(name.as_bytes());
        d[11] = *kind as u8;
        d[16] = *width;
        d[17] = *decimals;
        out.extend_from_slice(&d);
    }
    out.push(0x0D);
    for (deleted, values) in rows {
        out.push(if *deleted { b'*' } else { b' ' });
        for (f, v) in fields.iter().zip(values) {
            let mut cell = v.to_vec();
            cell.resize(usize::from(f.2), b' ');
            out.extend_from_slice(&cell);
        }
    }
    out.push(0x1A);
    out
}
