//! What the reader repaired, skipped and counted in one shapefile.

/// At most this many skipped records and warnings are kept with their reasons (the counts
/// go on).
pub const MAX_LISTED: usize = 100;

/// One record the reader did not turn into a footprint, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SkippedRecord {
    /// Record index, 0-based.
    pub record: usize,
    /// Why it was skipped.
    pub reason: String,
}

/// The per-file report of a footprint read: every repair and every skip is counted here.
///
/// Ring counts are of the rings kept in the output. A ring is *rewound* when its role in the
/// output (outer or hole, decided by winding and containment) is not the one its winding in
/// the file says; the output winding itself (outer counter-clockwise, holes clockwise) is
/// always the kernel's.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReadReport {
    /// Records read (footprints given out, null shapes included).
    pub records: usize,
    /// Null-shape records (footprints without polygons).
    pub records_null: usize,
    /// Outer rings kept.
    pub rings_outer: usize,
    /// Holes kept, each inside the outer ring of its polygon.
    pub rings_hole: usize,
    /// Rings skipped because they enclose no area (fewer than 3 distinct points, or all on a
    /// line).
    pub rings_zero_area: usize,
    /// Rings kept in the role their file winding does not say (orphan holes made outers,
    /// records wound all one way sorted by containment).
    pub rings_rewound: usize,
    /// Rings whose last point did not repeat the first (closed by the reader).
    pub rings_unclosed: usize,
    /// Rings skipped because two of their edges cross.
    pub rings_self_intersecting: usize,
    /// Rings skipped because a coordinate is NaN or infinite.
    pub rings_non_finite: usize,
    /// Rings too large to check for self-intersection within the work budget (kept).
    pub rings_unchecked: usize,
    /// Repeated consecutive points dropped.
    pub points_duplicate: usize,
    /// Spike points dropped (an edge that turns straight back on the previous one).
    pub points_spike: usize,
    /// MultiPatch triangles (from triangle strips and fans).
    pub triangles: usize,
    /// MultiPatch triangles dropped for a non-finite coordinate.
    pub triangles_dropped: usize,
    /// Records not given out as footprints (errors and skips).
    pub records_skipped: usize,
    /// The first [`MAX_LISTED`] skipped records with their reasons.
    pub skipped: Vec<SkippedRecord>,
    /// Footprints given out without attributes (no `.dbf` row for them, or an unreadable one).
    pub records_without_attributes: usize,
    /// `.dbf` values that could not be read as their field type (given as `Value::Null`).
    pub values_unreadable: usize,
    /// Sum over the footprints of outer areas minus hole areas, in file units squared.
    pub net_area: f64,
    /// Bounding box of all points read, `[min x, min y, max x, max y]`; `None` before any.
    pub bbox: Option<[f64; 4]>,
    /// What the reader noticed and recovered from (the header warnings first).
    pub warnings: Vec<String>,
}

impl ReadReport {
    /// Counts a skipped record and keeps its reason while the list is short.
    pub fn skip(&mut self, record: usize, reason: impl Into<String>) {
        self.records_skipped += 1;
        if self.skipped.len() < MAX_LISTED {
            self.skipped.push(SkippedRecord {
                record,
                reason: reason.into(),
            });
        }
    }

    /// Keeps a warning while the list is short.
    pub fn warn(&mut self, warning: impl Into<String>) {
        if self.warnings.len() < MAX_LISTED {
            self.warnings.push(warning.into());
        }
    }

    /// Grows the bounding box by a point.
    pub fn grow_bbox(&mut self, x: f64, y: f64) {
        if !(x.is_finite() && y.is_finite()) {
            return;
        }
        let b = self.bbox.get_or_insert([x, y, x, y]);
        b[0] = b[0].min(x);
        b[1] = b[1].min(y);
        b[2] = b[2].max(x);
        b[3] = b[3].max(y);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_are_capped_but_counts_go_on() {
        let mut report = ReadReport::default();
        for i in 0..MAX_LISTED + 5 {
            report.skip(i, "bad");
            report.warn("w");
        }
        assert_eq!(report.records_skipped, MAX_LISTED + 5);
        assert_eq!(report.skipped.len(), MAX_LISTED);
        assert_eq!(report.warnings.len(), MAX_LISTED);
    }

    #[test]
    fn bbox_grows_and_ignores_non_finite_points() {
        let mut report = ReadReport::default();
        report.grow_bbox(f64::NAN, 1.0);
        assert_eq!(report.bbox, None);
        report.grow_bbox(1.0, 2.0);
        report.grow_bbox(-1.0, 5.0);
        assert_eq!(report.bbox, Some([-1.0, 2.0, 1.0, 5.0]));
    }
}
