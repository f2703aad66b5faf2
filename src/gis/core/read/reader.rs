//! Streaming a shapefile's records as footprints, or its `.dbf` rows.

use std::io::{Read, Seek};

use super::shp::Step;
use super::{ReadError, Shapefile, record, validate};
use crate::gis::core::{Attributes, Footprint};

/// The records of a [`Shapefile`] as footprints, in file order.
///
/// A record that cannot be read is an `Err` naming it, and reading goes on with the next one
/// when the record's length was sound; a record header that cannot be right (a length running
/// past the file) ends the iteration after its error. Records marked deleted in the `.dbf`
/// are skipped (counted in the report).
pub struct Footprints<'a, R: Read + Seek> {
    file: &'a mut Shapefile<R>,
}

impl<R: Read + Seek> Iterator for Footprints<'_, R> {
    type Item = Result<Footprint, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        self.file.next_footprint()
    }
}

/// The `.dbf` rows of a [`Shapefile`] as attributes, without reading any geometry (for point
/// and line files too). Empty without a `.dbf`.
pub struct Rows<'a, R: Read + Seek> {
    file: &'a mut Shapefile<R>,
}

impl<R: Read + Seek> Iterator for Rows<'_, R> {
    type Item = Result<Attributes, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        let file = &mut *self.file;
        let row = file.dbf.as_mut()?.next_row()?;
        Some(match row {
            Ok(row) => {
                file.report.values_unreadable += row.unreadable;
                Ok(row.attributes)
            }
            Err(reason) => Err(ReadError::Dbf {
                file: file.dbf_name.clone(),
                reason,
            }),
        })
    }
}

impl<R: Read + Seek> Shapefile<R> {
    /// The records as footprints; an error for files of other shape types (points, lines).
    pub fn footprints(&mut self) -> Result<Footprints<'_, R>, ReadError> {
        if !self.info.shape_type.is_footprint() {
            return Err(ReadError::UnsupportedShapeType {
                file: self.info.file.clone(),
                shape_type: self.info.shape_type,
            });
        }
        Ok(Footprints { file: self })
    }

    /// The `.dbf` rows as attributes. Do not mix with [`Self::footprints`] on one file: both
    /// read the table in order.
    pub fn rows(&mut self) -> Rows<'_, R> {
        Rows { file: self }
    }

    fn record_error(&mut self, record: usize, reason: String) -> ReadError {
        self.report.skip(record, reason.clone());
        ReadError::Record {
            file: self.info.file.clone(),
            record,
            reason,
        }
    }

    fn next_footprint(&mut self) -> Option<Result<Footprint, ReadError>> {
        loop {
            if self.done {
                return None;
            }
            let index = self.cursor.index();
            let step = match self.cursor.step(true) {
                Ok(step) => step,
                Err(source) => {
                    self.done = true;
                    let file = self.info.file.clone();
                    return Some(Err(ReadError::Io { file, source }));
                }
            };
            match step {
                Step::Record { .. } => {}
                Step::End { .. } => {
                    self.done = true;
                    return None;
                }
                Step::Broken(reason) => {
                    self.done = true;
                    return Some(Err(self.record_error(index, reason)));
                }
            }
            let (attributes, deleted) = self.attributes_for(index);
            if deleted {
                self.report.skip(index, "marked deleted in the .dbf");
                continue;
            }
            let file_type = self.info.shape_type;
            let content = &self.cursor.content;
            let footprint = validate::check(content, file_type)
                .and_then(|(_, size)| record::parse(content, size))
                .and_then(|shape| record::footprint(index, shape, &mut self.report));
            return Some(match footprint {
                Ok(mut fp) => {
                    fp.attributes = attributes;
                    self.report.records += 1;
                    Ok(fp)
                }
                Err(reason) => Err(self.record_error(index, reason)),
            });
        }
    }

    /// The attributes of record `index` and whether its row is marked deleted; empty (and
    /// counted) when the `.dbf` has no readable row for it.
    fn attributes_for(&mut self, index: usize) -> (Attributes, bool) {
        let Some(table) = self.dbf.as_mut() else {
            return (Attributes::default(), false);
        };
        match table.next_row() {
            Some(Ok(row)) => {
                self.report.values_unreadable += row.unreadable;
                (row.attributes, row.deleted)
            }
            Some(Err(reason)) => {
                self.report.records_without_attributes += 1;
                self.report
                    .warn(format!("{}: record index {index}: {reason}", self.dbf_name));
                (Attributes::default(), false)
            }
            None => {
                self.report.records_without_attributes += 1;
                (Attributes::default(), false)
            }
        }
    }
}
