//! Checks one record's content before the `shapefile` crate parses it.
//!
//! The crate sizes its vectors by the record's part and point counts and walks the part index
//! array as given; a negative count, a count larger than the record, or a part index running
//! backwards would make it allocate wildly or panic. [`check`] proves the counts against the
//! content's real length first and says how many bytes the crate is to read (a record may
//! carry padding, and the M values of a Z or M record are optional).

use super::shape_type::ShapeType;

/// Bytes before the part index array: shape type, bounding box, part and point counts.
const FIXED: u64 = 4 + 32 + 4 + 4;

fn le_i32(b: &[u8], at: usize) -> i32 {
    i32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// The record's shape type and the number of content bytes to parse, or why it cannot be
/// parsed. `file_type` is the header's type; records may also be null shapes.
pub(crate) fn check(content: &[u8], file_type: ShapeType) -> Result<(ShapeType, usize), String> {
    if content.len() < 4 {
        return Err(format!(
            "{} content bytes hold no shape type",
            content.len()
        ));
    }
    let code = le_i32(content, 0);
    let shape_type =
        ShapeType::from_code(code).ok_or_else(|| format!("unknown shape type code {code}"))?;
    if shape_type == ShapeType::Null {
        return Ok((shape_type, 4));
    }
    if shape_type != file_type {
        return Err(format!(
            "a {} record in a {} file",
            shape_type.name(),
            file_type.name()
        ));
    }
    if !matches!(
        shape_type,
        ShapeType::Polygon | ShapeType::PolygonZ | ShapeType::PolygonM | ShapeType::MultiPatch
    ) {
        return Err(format!("{} records are not footprints", shape_type.name()));
    }
    let size = multipart_size(content, shape_type)?;
    check_parts(content, shape_type)?;
    if size > i32::MAX as u64 {
        return Err(format!("a record of {size} bytes is too large"));
    }
    Ok((shape_type, size as usize))
}

/// The exact size the counts call for, with M values when the content holds them.
fn multipart_size(content: &[u8], shape_type: ShapeType) -> Result<u64, String> {
    let len = content.len() as u64;
    if len < FIXED {
        return Err(format!(
            "{len} content bytes are too short for a {} record ({FIXED} bytes before the parts)",
            shape_type.name()
        ));
    }
    let (parts, points) = (le_i32(content, 36), le_i32(content, 40));
    if parts < 0 || points < 0 {
        return Err(format!("negative counts: {parts} parts, {points} points"));
    }
    let (parts, points) = (parts as u64, points as u64);
    let per_part = if shape_type == ShapeType::MultiPatch {
        8
    } else {
        4
    };
    let mut without_m = FIXED + per_part * parts + 16 * points;
    if matches!(shape_type, ShapeType::PolygonZ | ShapeType::MultiPatch) {
        without_m += 16 + 8 * points;
    }
    let with_m = without_m + 16 + 8 * points;
    let size = match shape_type {
        ShapeType::Polygon => without_m,
        _ if len >= with_m => with_m,
        _ => without_m,
    };
    if len < size {
        return Err(format!(
            "{parts} parts and {points} points need {size} content bytes; the record has {len}"
        ));
    }
    Ok(size)
}

/// Part starts run from 0, never backwards, never past the point count; MultiPatch part types
/// are known ones. Call after [`multipart_size`] proved the arrays are there.
fn check_parts(content: &[u8], shape_type: ShapeType) -> Result<(), String> {
    let (parts, points) = (le_i32(content, 36), le_i32(content, 40));
    let mut previous = 0;
    for k in 0..parts as usize {
        let start = le_i32(content, FIXED as usize + 4 * k);
        if (k == 0 && start != 0) || start < previous || start > points {
            return Err(format!(
                "part {k} starts at point {start} (previous part at {previous}, {points} points)"
            ));
        }
        previous = start;
    }
    if shape_type == ShapeType::MultiPatch {
        let types = FIXED as usize + 4 * parts as usize;
        for k in 0..parts as usize {
            let t = le_i32(content, types + 4 * k);
            if !(0..=5).contains(&t) {
                return Err(format!("part {k} has patch type {t} (0 to 5 are known)"));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A polygon record: `parts` starts, `points` xy pairs, then `extra` bytes.
    fn polygon(code: i32, starts: &[i32], points: i32, extra: usize) -> Vec<u8> {
        let mut b = code.to_le_bytes().to_vec();
        b.extend_from_slice(&[0u8; 32]);
        b.extend_from_slice(&(starts.len() as i32).to_le_bytes());
        b.extend_from_slice(&points.to_le_bytes());
        for s in starts {
            b.extend_from_slice(&s.to_le_bytes());
        }
        b.extend(std::iter::repeat_n(
            0u8,
            16 * points.max(0) as usize + extra,
        ));
        b
    }

    #[test]
    fn exact_and_padded_records_pass() {
        let r = polygon(5, &[0, 4], 8, 0);
        assert_eq!(
            check(&r, ShapeType::Polygon),
            Ok((ShapeType::Polygon, r.len()))
        );
        let padded = polygon(5, &[0], 4, 6);
        assert_eq!(
            check(&padded, ShapeType::Polygon).unwrap().1,
            padded.len() - 6
        );
        assert_eq!(
            check(&0i32.to_le_bytes(), ShapeType::Polygon),
            Ok((ShapeType::Null, 4))
        );
    }

    #[test]
    fn z_and_m_sections_are_optional_where_the_spec_allows() {
        // PolygonZ with 4 points: z range + 4 z, then optionally m range + 4 m.
        let without_m = polygon(15, &[0], 4, 16 + 32);
        assert_eq!(
            check(&without_m, ShapeType::PolygonZ).unwrap().1,
            without_m.len()
        );
        let with_m = polygon(15, &[0], 4, 2 * (16 + 32));
        assert_eq!(check(&with_m, ShapeType::PolygonZ).unwrap().1, with_m.len());
        let no_z = polygon(15, &[0], 4, 0);
        assert!(check(&no_z, ShapeType::PolygonZ).is_err());
        let m_absent = polygon(25, &[0], 4, 0);
        assert_eq!(
            check(&m_absent, ShapeType::PolygonM).unwrap().1,
            m_absent.len()
        );
    }

    #[test]
    fn counts_the_content_cannot_hold_are_refused() {
        let mut huge = polygon(5, &[0], 4, 0);
        huge[40..44].copy_from_slice(&i32::MAX.to_le_bytes());
        let cases = [
            huge,
            polygon(5, &[0], -1, 0),
            polygon(5, &[1], 4, 0),
            polygon(5, &[0, 3, 2], 4, 0),
            polygon(5, &[0, 9], 4, 0),
            polygon(3, &[0], 4, 0),
            polygon(99, &[0], 4, 0),
            vec![5, 0, 0, 0, 1, 2],
            vec![1, 2],
        ];
        for (i, c) in cases.iter().enumerate() {
            assert!(check(c, ShapeType::Polygon).is_err(), "case {i}");
        }
        // Parts claiming more bytes than are there.
        let mut many_parts = polygon(5, &[], 0, 0);
        many_parts[36..40].copy_from_slice(&i32::MAX.to_le_bytes());
        let reason = check(&many_parts, ShapeType::Polygon).unwrap_err();
        assert!(reason.contains("need"), "{reason}");
    }

    #[test]
    fn multipatch_part_types_are_checked() {
        let mut b = 31i32.to_le_bytes().to_vec();
        b.extend_from_slice(&[0u8; 32]);
        b.extend_from_slice(&1i32.to_le_bytes());
        b.extend_from_slice(&3i32.to_le_bytes());
        b.extend_from_slice(&0i32.to_le_bytes());
        b.extend_from_slice(&7i32.to_le_bytes());
        b.extend(std::iter::repeat_n(0u8, 48 + 16 + 24));
        assert!(
            check(&b, ShapeType::MultiPatch)
                .unwrap_err()
                .contains("patch type 7")
        );
        let at = b.len() - 48 - 16 - 24 - 4;
        b[at..at + 4].copy_from_slice(&1i32.to_le_bytes());
        assert_eq!(
            check(&b, ShapeType::MultiPatch),
            Ok((ShapeType::MultiPatch, b.len()))
        );
    }
}
