//! Tests of the `.dbf` reader on small tables written by `test_file`.

use std::io::Cursor;

use super::*;
use crate::gis::core::read::test_file::dbf;

type Table = DbfTable<Cursor<Vec<u8>>>;

fn open_bytes(
    bytes: Vec<u8>,
    cpg: Option<&str>,
) -> Result<(Table, DbfInfo, TextEncoding, Vec<String>), String> {
    open(Cursor::new(bytes), cpg)
}

fn rows(table: &mut Table) -> Vec<Row> {
    std::iter::from_fn(|| table.next_row())
        .map(|r| r.unwrap())
        .collect()
}

const FIELDS: &[(&str, char, u8, u8)] = &[
    ("NAME", 'C', 12, 0),
    ("HEIGHT", 'N', 8, 2),
    ("OK", 'L', 1, 0),
    ("BUILT", 'D', 8, 0),
];

#[test]
fn values_are_typed_and_rows_stay_aligned_across_deleted_ones() {
    let bytes = dbf(
        FIELDS,
        &[
            (false, vec![b"tower", b"  123.50", b"T", b"19990521"]),
            (true, vec![b"gone", b"1", b"F", b"00000000"]),
            (false, vec![b"", b"", b"?", b"2024"]),
        ],
        0,
    );
    let (mut table, info, text, warnings) = open_bytes(bytes, None).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(text.encoding, encoding_rs::UTF_8);
    assert_eq!((info.declared_records, info.complete_records), (3, 3));
    let names: Vec<&str> = info.fields.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["NAME", "HEIGHT", "OK", "BUILT"]);
    let rows = rows(&mut table);
    assert_eq!(rows.len(), 3);
    let a = &rows[0].attributes;
    assert_eq!(a.get("name"), Some(&Value::Text("tower".into())));
    assert_eq!(a.get("height"), Some(&Value::Number(123.5)));
    assert_eq!(a.get("ok"), Some(&Value::Bool(true)));
    assert_eq!(a.get("built"), Some(&Value::Date("1999-05-21".into())));
    assert!(rows[1].deleted && !rows[0].deleted && !rows[2].deleted);
    assert_eq!(
        rows[1].attributes.get("name"),
        Some(&Value::Text("gone".into()))
    );
    let c = &rows[2].attributes;
    assert_eq!(c.get("name"), Some(&Value::Null));
    assert_eq!(c.get("ok"), Some(&Value::Null));
    // "2024" is no date: unreadable, null.
    assert_eq!(c.get("built"), Some(&Value::Null));
    assert_eq!(rows[2].unreadable, 1);
}

#[test]
fn text_is_decoded_by_the_cpg_or_the_language_driver() {
    let latin1 = dbf(&[("T", 'C', 8, 0)], &[(false, vec![b"HUS\xD6VR"])], 0);
    let (mut t, _, text, _) = open_bytes(latin1.clone(), Some("ISO 88591")).unwrap();
    assert_eq!(text.encoding.name(), "windows-1252");
    assert_eq!(
        rows(&mut t)[0].attributes.0[0].1,
        Value::Text("HUSÖVR".into())
    );
    let (mut t, _, _, _) = open_bytes(latin1.clone(), None).unwrap();
    assert_eq!(
        rows(&mut t)[0].attributes.0[0].1,
        Value::Text("HUS\u{FFFD}VR".into())
    );
    let mut ansi = latin1;
    ansi[29] = 0x57;
    let (mut t, _, text, _) = open_bytes(ansi, None).unwrap();
    assert_eq!(text.source, encoding::EncodingSource::LanguageDriver);
    assert_eq!(
        rows(&mut t)[0].attributes.0[0].1,
        Value::Text("HUSÖVR".into())
    );
    // GBK under a DOS code page mark dBase itself would refuse.
    let gbk = dbf(
        &[("T", 'C', 8, 0)],
        &[(false, vec![b"\xB2\xE2\xCA\xD4"])],
        0x01,
    );
    let (mut t, _, _, _) = open_bytes(gbk, Some("936")).unwrap();
    assert_eq!(
        rows(&mut t)[0].attributes.0[0].1,
        Value::Text("测试".into())
    );
}

#[test]
fn a_truncated_table_gives_its_complete_rows_and_says_so() {
    let full = dbf(
        &[("N", 'N', 4, 0)],
        &(0..10)
            .map(|_| (false, vec![&b"7"[..]]))
            .collect::<Vec<_>>(),
        0,
    );
    let cut = full[..full.len() - 13].to_vec();
    let (mut t, info, _, warnings) = open_bytes(cut, None).unwrap();
    assert_eq!((info.declared_records, info.complete_records), (10, 7));
    assert!(warnings[0].contains("holds 7 complete"), "{warnings:?}");
    assert_eq!(rows(&mut t).len(), 7);
    // Trailing junk is noticed.
    let mut long = full.clone();
    long.extend_from_slice(b"12345");
    let (_, _, _, warnings) = open_bytes(long, None).unwrap();
    assert!(warnings[0].contains("6 bytes after"), "{warnings:?}");
}

#[test]
fn unsafe_field_layouts_are_shown_to_dbase_as_text() {
    // An integer field 2 bytes wide and a 0-wide logical would make dbase index out of range.
    let bytes = dbf(
        &[
            ("I", 'I', 2, 0),
            ("L", 'L', 0, 0),
            ("M", 'M', 10, 0),
            ("X", 'Q', 3, 0),
        ],
        &[(false, vec![b"ab", b"", b"12", b"xyz"])],
        0,
    );
    let (mut t, info, _, warnings) = open_bytes(bytes, None).unwrap();
    assert_eq!(info.fields[0].kind, 'I');
    assert_eq!(warnings.len(), 3, "{warnings:?}");
    let row = &rows(&mut t)[0];
    assert_eq!(row.attributes.0[0].1, Value::Null);
    assert_eq!(row.attributes.0[3].1, Value::Text("xyz".into()));
    assert_eq!(row.unreadable, 0);
}

#[test]
fn broken_headers_are_errors() {
    let good = dbf(FIELDS, &[(false, vec![b"a", b"1", b"T", b"20000101"])], 0);
    let mut no_terminator = good.clone();
    no_terminator[32 + 32 * 4] = b'X';
    let mut short_header = good.clone();
    short_header[8..10].copy_from_slice(&20u16.to_le_bytes());
    let mut wrong_row = good.clone();
    wrong_row[10..12].copy_from_slice(&99u16.to_le_bytes());
    let mut huge_header = good.clone();
    huge_header[8..10].copy_from_slice(&u16::MAX.to_le_bytes());
    let mut fox_pro = good.clone();
    fox_pro[0] = 0x30;
    for (name, bytes) in [
        ("terminator", no_terminator),
        ("short", short_header),
        ("row", wrong_row),
        ("huge", huge_header),
        ("fox pro", fox_pro),
        ("tiny", good[..20].to_vec()),
    ] {
        assert!(open_bytes(bytes, None).is_err(), "{name}");
    }
}

#[test]
fn numbers_that_do_not_parse_are_null_and_counted() {
    let bytes = dbf(
        &[("N", 'N', 6, 0), ("F", 'F', 6, 2)],
        &[(false, vec![b"1,5", b"2.25"])],
        0,
    );
    let (mut t, _, _, _) = open_bytes(bytes, None).unwrap();
    let row = &rows(&mut t)[0];
    assert_eq!(row.attributes.0[0].1, Value::Null);
    assert_eq!(row.attributes.0[1].1, Value::Number(2.25));
    assert_eq!(row.unreadable, 1);
}
