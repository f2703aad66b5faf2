//! The `.dbf` attribute table, read row by row with the `dbase` crate (through `shapefile`).
//!
//! What dbase would trust is checked first, from the header bytes: the header length against
//! the field descriptors (dbase computes the field count from it and asserts the terminator),
//! the record length against the fields, the row count against the bytes present (it stops
//! silently at a short row), and each field's type and length (it indexes fixed-size binary
//! fields and slices dates without checking). dbase then reads a corrected view of the file,
//! [`DbfSource`]: the language driver byte cleared (the reader sets the encoding itself, and
//! dbase refuses DOS code pages it cannot map), date, memo and unknown fields presented as
//! text, and deletion flags presented as live rows (dbase would skip a deleted row and shift
//! every later one onto the wrong shape) while counting them.

use std::io::{Read, Seek, SeekFrom};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use shapefile::dbase;

use super::dbf_source::DbfSource;
use super::encoding::{self, TextEncoding};
use super::shp::source_len;
use crate::gis::core::{Attributes, Value};

/// One `.dbf` field.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Field {
    /// Field name, as stored (dBase names are at most 10 characters).
    pub name: String,
    /// dBase type letter: `C` text, `N` / `F` number, `L` logical, `D` date, `I`, `B`, `O`,
    /// `Y` binary numbers, others (`M`, `T`, …) are kept as null values.
    pub kind: char,
    /// Field width in bytes.
    pub length: u8,
    /// Decimal places.
    pub decimals: u8,
}

/// What a `.dbf` header says, checked against the file.
#[derive(Debug, Clone, PartialEq)]
pub struct DbfInfo {
    /// First header byte (3 for dBase III).
    pub version: u8,
    /// Language driver byte (29 of the header).
    pub language_driver: u8,
    /// Rows the header declares.
    pub declared_records: usize,
    /// Complete rows the file holds (at most the declared ones).
    pub complete_records: usize,
    /// Header length in bytes.
    pub header_bytes: usize,
    /// Row length in bytes (deletion flag included).
    pub record_bytes: usize,
    /// File length.
    pub bytes: u64,
    /// The fields, in order.
    pub fields: Vec<Field>,
}

/// How a field's values are turned into [`Value`]s.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Decode {
    Text,
    Number,
    Bool,
    Date,
    Binary,
    Unsupported,
}

/// The type letter dBase is shown for a field, and how its value is decoded.
fn presented(kind: char, length: u8) -> (u8, Decode) {
    match (kind, length) {
        ('C', _) => (b'C', Decode::Text),
        ('N' | 'F', _) => (b'N', Decode::Number),
        ('L', 1..) => (b'L', Decode::Bool),
        ('D', _) => (b'C', Decode::Date),
        ('I', 4..) => (b'I', Decode::Binary),
        ('B' | 'O', 8..) => (b'B', Decode::Binary),
        ('Y', 8..) => (b'Y', Decode::Binary),
        ('M' | 'T' | '@' | 'G' | 'P' | 'L' | 'I' | 'B' | 'O' | 'Y', _) => {
            (b'C', Decode::Unsupported)
        }
        _ => (b'C', Decode::Text),
    }
}

fn le_u16(b: &[u8], at: usize) -> usize {
    usize::from(u16::from_le_bytes([b[at], b[at + 1]]))
}

/// A `.dbf` header parsed and checked: the facts, the corrected header bytes and decoders.
struct Checked {
    info: DbfInfo,
    header: Vec<u8>,
    decode: Vec<Decode>,
}

/// Parses and checks the header of a `.dbf` of `len` bytes; field names are decoded with
/// `text`.
fn check_header<R: Read>(src: &mut R, len: u64, text: TextEncoding) -> Result<Checked, String> {
    if len < 32 {
        return Err(format!(
            "{len} bytes, too short for the 32-byte dBase header"
        ));
    }
    let mut head = [0u8; 32];
    src.read_exact(&mut head).map_err(|e| e.to_string())?;
    let header_bytes = le_u16(&head, 8);
    let record_bytes = le_u16(&head, 10);
    if header_bytes < 33 || header_bytes as u64 > len {
        return Err(format!(
            "header length {header_bytes} does not fit (at least 33, at most the file's {len} bytes)"
        ));
    }
    let mut header = head.to_vec();
    header.resize(header_bytes, 0);
    src.read_exact(&mut header[32..])
        .map_err(|e| e.to_string())?;
    let (fields, decode) = fields(&header, text.encoding)?;
    let visual_fox_pro = (0x30..=0x32).contains(&head[0]);
    let backlink = if visual_fox_pro { 263 } else { 0 };
    let dbase_count = header_bytes.checked_sub(33 + backlink).map(|n| n / 32);
    if dbase_count != Some(fields.len()) {
        return Err(format!(
            "header length {header_bytes} does not match its {} field descriptors",
            fields.len()
        ));
    }
    let sum: usize = fields.iter().map(|f| usize::from(f.length)).sum();
    if record_bytes != sum + 1 {
        return Err(format!(
            "row length {record_bytes} is not 1 + the {sum} bytes of the fields"
        ));
    }
    let declared = u32::from_le_bytes([head[4], head[5], head[6], head[7]]) as usize;
    let present = ((len - header_bytes as u64) / record_bytes as u64) as usize;
    for (k, f) in fields.iter().enumerate() {
        header[32 + 32 * k + 11] = presented(f.kind, f.length).0;
    }
    header[29] = 0;
    let info = DbfInfo {
        version: head[0],
        language_driver: head[29],
        declared_records: declared,
        complete_records: declared.min(present),
        header_bytes,
        record_bytes,
        bytes: len,
        fields,
    };
    Ok(Checked {
        info,
        header,
        decode,
    })
}

/// The field descriptors up to the 0x0D terminator.
fn fields(
    header: &[u8],
    text: &'static encoding_rs::Encoding,
) -> Result<(Vec<Field>, Vec<Decode>), String> {
    let mut out = Vec::new();
    let mut decode = Vec::new();
    let mut at = 32;
    while header.get(at) != Some(&0x0D) {
        let Some(d) = header.get(at..at + 32) else {
            return Err(format!(
                "field descriptor {} runs past the {}-byte header (no 0x0D terminator)",
                out.len(),
                header.len()
            ));
        };
        let name_len = d[..11].iter().position(|&b| b == 0).unwrap_or(11);
        let (name, _) = text.decode_without_bom_handling(&d[..name_len]);
        let field = Field {
            name: name.trim().to_string(),
            kind: char::from(d[11]),
            length: d[16],
            decimals: d[17],
        };
        decode.push(presented(field.kind, field.length).1);
        out.push(field);
        at += 32;
    }
    Ok((out, decode))
}

/// One row as dBase decoded it: a value per field, `None` where it could not.
struct RawRow(Vec<Option<dbase::FieldValue>>);

impl dbase::ReadableRecord for RawRow {
    fn read_using<S: Read + Seek, M: Read + Seek>(
        fields: &mut dbase::FieldIterator<S, M>,
    ) -> Result<Self, dbase::FieldIOError> {
        let mut values = Vec::new();
        loop {
            match fields.read_next_field() {
                Ok(named) => values.push(Some(named.value)),
                Err(e) if matches!(e.kind(), dbase::ErrorKind::EndOfRecord) => break,
                Err(_) => values.push(None),
            }
        }
        Ok(Self(values))
    }
}

/// One row read: its attributes, whether it was marked deleted, and how many of its values
/// could not be read.
pub(crate) struct Row {
    pub attributes: Attributes,
    pub deleted: bool,
    pub unreadable: usize,
}

/// A `.dbf` open for reading its rows in order.
pub(crate) struct DbfTable<R: Read + Seek> {
    reader: dbase::Reader<DbfSource<R>>,
    decode: Vec<Decode>,
    names: Vec<String>,
    next: usize,
    complete: usize,
    deleted: Arc<AtomicUsize>,
}

/// Opens a `.dbf`: its checked facts, the encoding chosen (`cpg` text first), warnings.
pub(crate) fn open<R: Read + Seek>(
    mut src: R,
    cpg: Option<&str>,
) -> Result<(DbfTable<R>, DbfInfo, TextEncoding, Vec<String>), String> {
    let len = source_len(&mut src).map_err(|e| e.to_string())?;
    let mut driver = [0u8; 30];
    let got = src.read(&mut driver).map_err(|e| e.to_string())?;
    let (text, warning) = encoding::choose(cpg, if got == 30 { driver[29] } else { 0 });
    src.seek(SeekFrom::Start(0)).map_err(|e| e.to_string())?;
    let checked = check_header(&mut src, len, text)?;
    let mut warnings: Vec<String> = warning.into_iter().collect();
    warnings.extend(table_warnings(&checked.info));
    let deleted = Arc::new(AtomicUsize::new(0));
    let source = DbfSource::new(
        checked.header,
        src,
        len,
        (
            checked.info.record_bytes as u64,
            checked.info.declared_records as u64,
        ),
        deleted.clone(),
    );
    let mut reader = dbase::Reader::new(source).map_err(|e| e.to_string())?;
    reader.set_encoding(dbase::encoding::EncodingRs::from(text.encoding));
    let table = DbfTable {
        reader,
        decode: checked.decode,
        names: checked.info.fields.iter().map(|f| f.name.clone()).collect(),
        next: 0,
        complete: checked.info.complete_records,
        deleted,
    };
    Ok((table, checked.info, text, warnings))
}

/// Warnings about rows missing, bytes left over and fields not decoded.
fn table_warnings(info: &DbfInfo) -> Vec<String> {
    let mut out = Vec::new();
    if info.complete_records < info.declared_records {
        out.push(format!(
            ".dbf declares {} rows but holds {} complete ones (it ends at byte {}); records \
             from index {} on have no attributes",
            info.declared_records, info.complete_records, info.bytes, info.complete_records
        ));
    }
    let used = info.header_bytes as u64 + (info.declared_records * info.record_bytes) as u64;
    // One 0x1A end-of-file byte is normal.
    if info.bytes > used + 1 {
        out.push(format!(
            ".dbf has {} bytes after its last row",
            info.bytes - used
        ));
    }
    for f in &info.fields {
        if presented(f.kind, f.length).1 == Decode::Unsupported {
            out.push(format!(
                ".dbf field {} of type {} (width {}) is not decoded; its values are null",
                f.name, f.kind, f.length
            ));
        }
    }
    out
}

impl<R: Read + Seek> DbfTable<R> {
    /// The next row, `None` past the last complete one.
    pub fn next_row(&mut self) -> Option<Result<Row, String>> {
        if self.next >= self.complete {
            return None;
        }
        let index = self.next;
        self.next += 1;
        let before = self.deleted.load(Ordering::Relaxed);
        let raw = match self.reader.iter_records_as::<RawRow>().next() {
            Some(Ok(raw)) => raw,
            Some(Err(e)) => return Some(Err(format!("row {index}: {e}"))),
            None => return Some(Err(format!("row {index} could not be read"))),
        };
        let deleted = self.deleted.load(Ordering::Relaxed) > before;
        let mut unreadable = 0;
        let values = self
            .names
            .iter()
            .zip(&self.decode)
            .enumerate()
            .map(|(k, (name, &d))| {
                let value = raw.0.get(k).cloned().flatten();
                let v = convert(value, d);
                unreadable += usize::from(v.is_none());
                (name.clone(), v.unwrap_or(Value::Null))
            });
        let attributes = Attributes(values.collect());
        Some(Ok(Row {
            attributes,
            deleted,
            unreadable,
        }))
    }
}

/// A dBase value as a [`Value`]; `None` when it could not be read as its type.
fn convert(value: Option<dbase::FieldValue>, decode: Decode) -> Option<Value> {
    use dbase::FieldValue as F;
    let value = value?;
    Some(match (decode, value) {
        (Decode::Unsupported, _) => Value::Null,
        (_, F::Character(None) | F::Numeric(None) | F::Logical(None)) => Value::Null,
        (Decode::Date, F::Character(Some(s))) => return date(&s),
        (Decode::Text, F::Character(Some(s))) => Value::Text(s),
        (Decode::Number, F::Numeric(Some(x))) => Value::Number(x),
        (Decode::Bool, F::Logical(Some(b))) => Value::Bool(b),
        (Decode::Binary, F::Integer(i)) => Value::Number(f64::from(i)),
        (Decode::Binary, F::Double(x) | F::Currency(x)) => Value::Number(x),
        _ => return None,
    })
}

/// `YYYYMMDD` → `YYYY-MM-DD`; all zeros is no date.
fn date(s: &str) -> Option<Value> {
    let s = s.trim();
    if s.bytes().all(|b| b == b'0') {
        return Some(Value::Null);
    }
    let ok = s.len() == 8 && s.bytes().all(|b| b.is_ascii_digit());
    let (month, day) = if ok {
        (s[4..6].parse::<u32>().ok()?, s[6..8].parse::<u32>().ok()?)
    } else {
        return None;
    };
    ((1..=12).contains(&month) && (1..=31).contains(&day))
        .then(|| Value::Date(format!("{}-{}-{}", &s[..4], &s[4..6], &s[6..])))
}

#[cfg(test)]
#[path = "dbf_tests.rs"]
mod tests;
