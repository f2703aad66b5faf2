//! Opening a shapefile from its parts: the `.shp` header, the record count (`.shx` or a walk),
//! the `.dbf` header and the text encoding, with a warning for everything recovered from.

use std::io::{Read, Seek};
use std::path::Path;

use encoding_rs::Encoding;

use super::dbf::{self, DbfTable};
use super::shp::{self, HeaderFault, RecordCursor};
use super::{
    DbfInfo, MAX_LISTED, ReadError, ReadReport, Shapefile, ShapefileInfo, Sources, encoding,
};

impl<R: Read + Seek> Shapefile<R> {
    /// Opens a shapefile from its parts: reads and checks the headers (and walks the record
    /// headers when there is no usable `.shx`).
    pub fn from_sources(sources: Sources<R>) -> Result<Self, ReadError> {
        let Sources {
            name,
            mut shp,
            shx,
            dbf,
            cpg,
            prj,
        } = sources;
        let io = |file: &str| {
            let file = file.to_string();
            move |source| ReadError::Io { file, source }
        };
        let bytes = shp::source_len(&mut shp).map_err(io(&name))?;
        let header = match shp::read_header(&mut shp, bytes).map_err(io(&name))? {
            Ok(h) => h,
            Err(fault) => return Err(header_error(&name, bytes, fault)),
        };
        let mut warnings = length_warnings(header.declared_bytes, bytes);
        let cursor = RecordCursor::new(shp, bytes, header.declared_bytes).map_err(io(&name))?;
        let (cursor, records, shx_records) =
            count_records(cursor, shx, header.declared_bytes, bytes, &mut warnings)
                .map_err(io(&name))?;
        let dbf_name = sibling_name(&name, "dbf");
        let (table, dbf_info, encoding) =
            open_dbf(dbf, cpg.as_deref(), &dbf_name, records, &mut warnings)?;
        let info = ShapefileInfo {
            file: name,
            shape_type: header.shape_type,
            bbox: header.bbox,
            z_range: header.z_range,
            m_range: header.m_range,
            bytes,
            declared_bytes: header.declared_bytes,
            records,
            shx_records,
            dbf: dbf_info,
            prj,
            cpg,
            encoding: encoding.name(),
            warnings,
        };
        let report = ReadReport {
            warnings: info.warnings.iter().take(MAX_LISTED).cloned().collect(),
            ..Default::default()
        };
        Ok(Self {
            info,
            cursor,
            dbf: table,
            dbf_name,
            report,
            done: false,
        })
    }
}

/// A `.dbf` opened: the table and its facts (none without a `.dbf`), and the text encoding.
type OpenDbf<R> = (Option<DbfTable<R>>, Option<DbfInfo>, &'static Encoding);

/// The `.dbf` table, its facts and its text encoding (from the `.cpg` alone without one).
fn open_dbf<R: Read + Seek>(
    dbf: Option<R>,
    cpg: Option<&str>,
    dbf_name: &str,
    records: usize,
    warnings: &mut Vec<String>,
) -> Result<OpenDbf<R>, ReadError> {
    let Some(src) = dbf else {
        return Ok((None, None, encoding::choose(cpg, 0).0.encoding));
    };
    let (table, info, text, more) = dbf::open(src, cpg).map_err(|reason| ReadError::Dbf {
        file: dbf_name.to_string(),
        reason,
    })?;
    warnings.extend(more);
    if info.declared_records != records {
        warnings.push(format!(
            ".dbf declares {} rows for {records} records",
            info.declared_records
        ));
    }
    Ok((Some(table), Some(info), text.encoding))
}

/// The error for a refused `.shp` header.
fn header_error(name: &str, bytes: u64, fault: HeaderFault) -> ReadError {
    let file = name.to_string();
    match fault {
        HeaderFault::TooShort(n) => ReadError::Header {
            file,
            reason: format!("{n} bytes, too short for the 100-byte shapefile header"),
        },
        HeaderFault::FileCode { code, declared } => ReadError::NotShapefile {
            file,
            code,
            declared,
            bytes,
        },
        HeaderFault::Other(reason) => ReadError::Header { file, reason },
    }
}

/// Warnings when the declared length is not the real one.
fn length_warnings(declared: u64, bytes: u64) -> Vec<String> {
    if declared < shp::HEADER_BYTES {
        vec![format!(
            "header declares {declared} bytes, less than the header itself; reading to the end \
             of the {bytes}-byte file"
        )]
    } else if declared > bytes {
        vec![format!(
            "header declares {declared} bytes but the file has {bytes}: it is cut short"
        )]
    } else if declared < bytes {
        vec![format!(
            "header declares {declared} bytes but the file has {bytes}: {} more",
            bytes - declared
        )]
    } else {
        Vec::new()
    }
}

/// The record count from the `.shx` if it fits, else from a walk (which then rewinds).
fn count_records<R: Read + Seek>(
    cursor: RecordCursor<R>,
    shx: Option<R>,
    declared: u64,
    bytes: u64,
    warnings: &mut Vec<String>,
) -> std::io::Result<(RecordCursor<R>, usize, Option<usize>)> {
    let end = if declared >= shp::HEADER_BYTES {
        declared.min(bytes)
    } else {
        bytes
    };
    let mut shx_records = None;
    if let Some(mut shx) = shx {
        match shp::shx_count(&mut shx, end)? {
            Ok((count, last_end)) => {
                if bytes > last_end {
                    warnings.push(format!(
                        "{} bytes after the last record ({count}) are not a record",
                        bytes - last_end
                    ));
                }
                return Ok((cursor, count, Some(count)));
            }
            Err(warning) => {
                warnings.push(warning);
                shx_records = Some(count_hint(&mut shx)?);
            }
        }
    }
    let mut cursor = cursor;
    let walk = shp::walk(&mut cursor)?;
    warnings.extend(walk.warnings);
    let cursor = RecordCursor::new(cursor.into_inner(), bytes, declared)?;
    Ok((cursor, walk.records, shx_records))
}

/// How many entries a `.shx` holds by its length.
fn count_hint<R: Seek>(shx: &mut R) -> std::io::Result<usize> {
    let len = shp::source_len(shx)?;
    Ok((len.saturating_sub(shp::HEADER_BYTES) / 8) as usize)
}

/// `dir/x.shp` → `dir/x.dbf` for messages.
fn sibling_name(name: &str, ext: &str) -> String {
    Path::new(name).with_extension(ext).display().to_string()
}
