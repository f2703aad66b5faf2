//! The `.shp` header and its record envelopes, every length checked against the bytes that
//! are really there before anything is read or allocated.
//!
//! The header is parsed by the `shapefile` crate; this module adds what that crate trusts: the
//! declared file length (bad.shp declares 2.18 GB in 12.6 KB), each record's content length,
//! and the `.shx` record count.

use std::io::{self, Read, Seek, SeekFrom};

use super::shape_type::ShapeType;

/// Bytes of the main file header (the `.shx` header is the same).
pub(crate) const HEADER_BYTES: u64 = 100;
const FILE_CODE: i32 = 9994;

/// The `.shp` header facts.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ShpHeader {
    pub shape_type: ShapeType,
    pub bbox: [f64; 4],
    pub z_range: [f64; 2],
    pub m_range: [f64; 2],
    pub declared_bytes: u64,
}

/// Why a header is refused.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum HeaderFault {
    TooShort(u64),
    FileCode { code: i32, declared: i64 },
    Other(String),
}

fn be_i32(b: &[u8], at: usize) -> i32 {
    i32::from_be_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn le_i32(b: &[u8], at: usize) -> i32 {
    i32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// The length of a source (its position is left at the start).
pub(crate) fn source_len<R: Seek>(src: &mut R) -> io::Result<u64> {
    let len = src.seek(SeekFrom::End(0))?;
    src.seek(SeekFrom::Start(0))?;
    Ok(len)
}

/// Reads the 100-byte header of a `.shp` (or `.shx`) of `len` bytes.
pub(crate) fn read_header<R: Read>(
    src: &mut R,
    len: u64,
) -> io::Result<Result<ShpHeader, HeaderFault>> {
    if len < HEADER_BYTES {
        return Ok(Err(HeaderFault::TooShort(len)));
    }
    let mut bytes = [0u8; HEADER_BYTES as usize];
    src.read_exact(&mut bytes)?;
    let declared = i64::from(be_i32(&bytes, 24)) * 2;
    let code = be_i32(&bytes, 0);
    if code != FILE_CODE {
        return Ok(Err(HeaderFault::FileCode { code, declared }));
    }
    let header = match shapefile::header::Header::read_from(&mut &bytes[..]) {
        Ok(h) => h,
        Err(e) => return Ok(Err(HeaderFault::Other(e.to_string()))),
    };
    let shape_type = ShapeType::from_code(le_i32(&bytes, 32))
        .ok_or_else(|| HeaderFault::Other(format!("unknown shape type {}", le_i32(&bytes, 32))));
    Ok(shape_type.map(|shape_type| {
        let b = header.bbox;
        ShpHeader {
            shape_type,
            bbox: [b.min.x, b.min.y, b.max.x, b.max.y],
            z_range: [b.min.z, b.max.z],
            m_range: [b.min.m, b.max.m],
            declared_bytes: declared.max(0) as u64,
        }
    }))
}

/// One step of a walk over the record envelopes.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Step {
    /// A complete record: its number in the file and its content (in the cursor's buffer
    /// when read).
    Record { number: i32, offset: u64 },
    /// No more complete records; `trailing` bytes follow the last one.
    End { trailing: u64 },
    /// A record header that cannot be right: the walk cannot go on.
    Broken(String),
}

/// Reads record envelopes in order, never past `end` (the smaller of the declared and the
/// real length) and never allocating more than the bytes that remain.
pub(crate) struct RecordCursor<R> {
    src: R,
    pos: u64,
    end: u64,
    len: u64,
    index: usize,
    /// The content of the last record read.
    pub content: Vec<u8>,
}

impl<R: Read + Seek> RecordCursor<R> {
    /// A cursor after the header of a file of `len` bytes whose header declares `declared`.
    pub fn new(mut src: R, len: u64, declared: u64) -> io::Result<Self> {
        src.seek(SeekFrom::Start(HEADER_BYTES))?;
        let end = if declared >= HEADER_BYTES {
            declared.min(len)
        } else {
            len
        };
        Ok(Self {
            src,
            pos: HEADER_BYTES,
            end,
            len,
            index: 0,
            content: Vec::new(),
        })
    }

    /// The source, to walk it again.
    pub fn into_inner(self) -> R {
        self.src
    }

    /// Index (0-based) of the record the next step reads.
    pub fn index(&self) -> usize {
        self.index
    }

    /// The next record; with `read_content` its content is in [`Self::content`], else it is
    /// skipped.
    pub fn step(&mut self, read_content: bool) -> io::Result<Step> {
        let remaining = self.end - self.pos;
        if remaining < 8 {
            return Ok(Step::End {
                trailing: self.len - self.pos,
            });
        }
        let mut head = [0u8; 8];
        self.src.read_exact(&mut head)?;
        let number = be_i32(&head, 0);
        let content = i64::from(be_i32(&head, 4)) * 2;
        let (offset, index) = (self.pos, self.index);
        if content < 4 {
            return Ok(Step::Broken(format!(
                "record header at byte {offset} (record index {index}) declares {content} \
                 content bytes; a record needs at least 4"
            )));
        }
        let content = content as u64;
        if content > remaining - 8 {
            return Ok(Step::Broken(format!(
                "record index {index} at byte {offset} declares {content} content bytes; only {} \
                 remain in the file",
                remaining - 8
            )));
        }
        if read_content {
            self.content.resize(content as usize, 0);
            self.src.read_exact(&mut self.content)?;
        } else {
            let skipped = io::copy(&mut (&mut self.src).take(content), &mut io::sink())?;
            if skipped != content {
                return Err(io::ErrorKind::UnexpectedEof.into());
            }
        }
        self.pos += 8 + content;
        self.index += 1;
        Ok(Step::Record { number, offset })
    }
}

/// What a walk over all record envelopes found.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Walk {
    pub records: usize,
    pub warnings: Vec<String>,
}

/// Counts the complete records, noting trailing bytes, a broken header and numbering out of
/// sequence.
pub(crate) fn walk<R: Read + Seek>(cursor: &mut RecordCursor<R>) -> io::Result<Walk> {
    let mut out = Walk::default();
    let mut misnumbered = None;
    loop {
        match cursor.step(false)? {
            Step::Record { number, .. } => {
                out.records += 1;
                if misnumbered.is_none() && i64::from(number) != out.records as i64 {
                    misnumbered = Some((out.records, number));
                }
            }
            Step::End { trailing } => {
                if trailing > 0 {
                    out.warnings.push(format!(
                        "{trailing} bytes after the last complete record ({}) are not a record",
                        out.records
                    ));
                }
                break;
            }
            Step::Broken(reason) => {
                out.warnings.push(reason);
                break;
            }
        }
    }
    if let Some((expected, found)) = misnumbered {
        out.warnings.push(format!(
            "records are numbered out of sequence (record {expected} is numbered {found})"
        ));
    }
    Ok(out)
}

/// The record count a `.shx` lists and where its last record ends, checked against the
/// `.shp`: `Ok` when that end is inside the `.shp`'s `shp_end` bytes, else a warning.
pub(crate) fn shx_count<R: Read + Seek>(
    shx: &mut R,
    shp_end: u64,
) -> io::Result<Result<(usize, u64), String>> {
    let len = source_len(shx)?;
    match read_header(shx, len)? {
        Ok(_) => {}
        Err(HeaderFault::TooShort(n)) => return Ok(Err(format!(".shx is only {n} bytes long"))),
        Err(_) => return Ok(Err(".shx header is not a shapefile index header".into())),
    }
    let count = ((len - HEADER_BYTES) / 8) as usize;
    if count == 0 {
        return Ok(Ok((0, HEADER_BYTES)));
    }
    shx.seek(SeekFrom::Start(HEADER_BYTES + (count as u64 - 1) * 8))?;
    let mut entry = [0u8; 8];
    shx.read_exact(&mut entry)?;
    let start = i64::from(be_i32(&entry, 0)) * 2;
    let last_end = start + 8 + i64::from(be_i32(&entry, 4)) * 2;
    if start < HEADER_BYTES as i64 || last_end > shp_end as i64 {
        return Ok(Err(format!(
            ".shx lists {count} records but its last one (bytes {start}..{last_end}) is not \
             inside the .shp's {shp_end} bytes"
        )));
    }
    Ok(Ok((count, last_end as u64)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    /// A header of `shape_type` declaring `declared` bytes, then `body`.
    fn file(code: i32, shape_type: i32, declared: u64, body: &[u8]) -> Vec<u8> {
        let mut b = vec![0u8; 100];
        b[..4].copy_from_slice(&code.to_be_bytes());
        b[24..28].copy_from_slice(&((declared / 2) as i32).to_be_bytes());
        b[28..32].copy_from_slice(&1000i32.to_le_bytes());
        b[32..36].copy_from_slice(&shape_type.to_le_bytes());
        b.extend_from_slice(body);
        b
    }

    fn null_record(number: i32) -> Vec<u8> {
        let mut r = number.to_be_bytes().to_vec();
        r.extend_from_slice(&2i32.to_be_bytes());
        r.extend_from_slice(&0i32.to_le_bytes());
        r
    }

    fn walk_bytes(bytes: Vec<u8>, declared: u64) -> Walk {
        let len = bytes.len() as u64;
        let mut cursor = RecordCursor::new(Cursor::new(bytes), len, declared).unwrap();
        walk(&mut cursor).unwrap()
    }

    #[test]
    fn header_facts_and_refusals() {
        let bytes = file(9994, 5, 100, &[]);
        let h = read_header(&mut &bytes[..], 100).unwrap().unwrap();
        assert_eq!(h.shape_type, ShapeType::Polygon);
        assert_eq!(h.declared_bytes, 100);
        let bad = file(57_739_530, 0, 2_181_195_778, &[]);
        assert_eq!(
            read_header(&mut &bad[..], 100).unwrap(),
            Err(HeaderFault::FileCode {
                code: 57_739_530,
                declared: 2_181_195_778
            })
        );
        assert_eq!(
            read_header(&mut &bytes[..50], 50).unwrap(),
            Err(HeaderFault::TooShort(50))
        );
        let odd = file(9994, 7, 100, &[]);
        assert!(matches!(
            read_header(&mut &odd[..], 100).unwrap(),
            Err(HeaderFault::Other(_))
        ));
    }

    #[test]
    fn walks_count_records_and_stop_at_the_real_end() {
        let body: Vec<u8> = (1..=3).flat_map(null_record).collect();
        let bytes = file(9994, 5, 136, &body);
        assert_eq!(walk_bytes(bytes.clone(), 136).records, 3);
        // A header claiming gigabytes reads what is there.
        assert_eq!(walk_bytes(bytes.clone(), 4_000_000_000).records, 3);
        // Trailing junk is noticed.
        let mut junk = bytes.clone();
        junk.extend_from_slice(b"12345");
        let w = walk_bytes(junk, 141);
        assert_eq!(w.records, 3);
        assert!(w.warnings[0].contains("5 bytes"), "{:?}", w.warnings);
        // A record cut in half stops the walk with a reason.
        let w = walk_bytes(bytes[..133].to_vec(), 136);
        assert_eq!(w.records, 2);
        assert!(w.warnings[0].contains("record index 2"), "{:?}", w.warnings);
    }

    #[test]
    fn huge_or_negative_content_lengths_are_refused_without_allocating() {
        for words in [i32::MAX, -7, 0, 1] {
            let mut rec = 1i32.to_be_bytes().to_vec();
            rec.extend_from_slice(&words.to_be_bytes());
            rec.extend_from_slice(&[0u8; 12]);
            let len = 120;
            let mut cursor =
                RecordCursor::new(Cursor::new(file(9994, 5, 120, &rec)), len, 120).unwrap();
            assert!(
                matches!(cursor.step(true).unwrap(), Step::Broken(_)),
                "{words}"
            );
            assert!(cursor.content.capacity() < 64);
        }
    }

    #[test]
    fn numbering_out_of_sequence_is_a_warning() {
        let body: Vec<u8> = [1, 0, 3].into_iter().flat_map(null_record).collect();
        let w = walk_bytes(file(9994, 5, 136, &body), 136);
        assert_eq!(w.records, 3);
        assert!(w.warnings[0].contains("record 2 is numbered 0"));
    }

    #[test]
    fn shx_counts_are_checked_against_the_shp() {
        let mut shx = file(9994, 5, 116, &[]);
        shx.extend_from_slice(&50i32.to_be_bytes());
        shx.extend_from_slice(&2i32.to_be_bytes());
        shx.extend_from_slice(&56i32.to_be_bytes());
        shx.extend_from_slice(&2i32.to_be_bytes());
        assert_eq!(
            shx_count(&mut Cursor::new(shx.clone()), 124).unwrap(),
            Ok((2, 124))
        );
        assert!(shx_count(&mut Cursor::new(shx), 120).unwrap().is_err());
        assert!(
            shx_count(&mut Cursor::new(vec![1u8; 40]), 124)
                .unwrap()
                .is_err()
        );
    }
}
