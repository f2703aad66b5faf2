//! Which text encoding a `.dbf` is decoded with: the `.cpg` code page label, else the dBase
//! language driver byte, else UTF-8.
//!
//! `.cpg` files hold free text written by many tools: `UTF-8`, `1252`, `ANSI 1252`, `CP936`,
//! `GBK`, `ISO 88591` (gothenburg), `8859_1`, `LATIN1`, and sometimes no label at all (an HTML
//! page saved by a browser). [`for_label`] normalises the label and asks `encoding_rs` for it;
//! what it cannot name falls back to UTF-8 with a warning.

use encoding_rs::Encoding;

/// The encoding chosen for a `.dbf`, and why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextEncoding {
    /// The encoding (`encoding_rs`' WHATWG names: `windows-1252` also stands for Latin-1).
    pub encoding: &'static Encoding,
    /// What chose it.
    pub source: EncodingSource,
}

/// What chose a `.dbf`'s text encoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EncodingSource {
    /// The `.cpg` label.
    Cpg,
    /// The `.dbf` header's language driver byte (there is no `.cpg`).
    LanguageDriver,
    /// Neither said anything usable: UTF-8.
    Default,
}

/// Code page numbers `encoding_rs` knows, as Windows and `.cpg` files write them.
const CODE_PAGES: &[(u32, &str)] = &[
    (65001, "utf-8"),
    (936, "gbk"),
    (54936, "gb18030"),
    (950, "big5"),
    (932, "shift_jis"),
    (949, "euc-kr"),
    (874, "windows-874"),
    (866, "ibm866"),
    (20866, "koi8-r"),
    (21866, "koi8-u"),
    (10000, "macintosh"),
    (20932, "euc-jp"),
];

/// The encoding a `.cpg` text names, or `None` when it names none `encoding_rs` knows.
///
/// ```
/// use bevy_walkthrough::gis::read::encoding::for_label;
/// assert_eq!(for_label("ISO 88591").unwrap().name(), "windows-1252");
/// assert_eq!(for_label("936").unwrap().name(), "GBK");
/// assert_eq!(for_label(" ANSI 1251\r\n").unwrap().name(), "windows-1251");
/// assert!(for_label("<!DOCTYPE html><html>").is_none());
/// ```
pub fn for_label(text: &str) -> Option<&'static Encoding> {
    let label = text.trim_start_matches('\u{feff}').trim();
    let label = label
        .lines()
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase();
    if label.is_empty() || label.len() > 40 {
        return None;
    }
    let compact: String = label
        .chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .collect();
    let dashed = label.replace([' ', '_'], "-");
    [label.as_str(), dashed.as_str(), compact.as_str()]
        .into_iter()
        .find_map(|l| Encoding::for_label_no_replacement(l.as_bytes()))
        .or_else(|| by_number(&compact))
}

/// `1252`, `cp1252`, `ansi1252`, `windows1252`, `88591`, `iso885915`, `28591`, … (separators
/// already removed).
fn by_number(compact: &str) -> Option<&'static Encoding> {
    let digits = [
        "windows", "ansi", "win", "cp", "ms", "ibm", "oem", "iso", "x",
    ]
    .into_iter()
    .find_map(|p| compact.strip_prefix(p))
    .unwrap_or(compact);
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let iso_part = digits
        .strip_prefix("8859")
        .or_else(|| digits.strip_prefix("2859"))
        .filter(|part| !part.is_empty() && part.len() <= 2);
    if let Some(part) = iso_part {
        return Encoding::for_label_no_replacement(format!("iso-8859-{part}").as_bytes());
    }
    let number: u32 = digits.parse().ok()?;
    if (1250..=1258).contains(&number) {
        return Encoding::for_label_no_replacement(format!("windows-{number}").as_bytes());
    }
    CODE_PAGES
        .iter()
        .find(|(n, _)| *n == number)
        .and_then(|(_, name)| Encoding::for_label_no_replacement(name.as_bytes()))
}

/// The encoding a dBase language driver byte names, if `encoding_rs` has it (0 means "not
/// set"; DOS code pages 437 and 850 are not in `encoding_rs`).
pub fn for_language_driver(byte: u8) -> Option<&'static Encoding> {
    let label = match byte {
        0x03 | 0x57 | 0x58 | 0x59 => "windows-1252",
        0x4D | 0x7A => "gbk",
        0x4E | 0x79 => "euc-kr",
        0x4F | 0x78 => "big5",
        0x13 | 0x7B => "shift_jis",
        0x65 | 0x26 => "ibm866",
        0x7C => "windows-874",
        0x7D => "windows-1255",
        0x7E => "windows-1256",
        0xC8 => "windows-1250",
        0xC9 => "windows-1251",
        0xCA => "windows-1254",
        0xCB => "windows-1253",
        0xF0 => "utf-8",
        _ => return None,
    };
    Encoding::for_label_no_replacement(label.as_bytes())
}

/// Chooses the encoding for a `.dbf` from its `.cpg` text and header language driver byte;
/// a warning says what was not understood.
pub fn choose(cpg: Option<&str>, language_driver: u8) -> (TextEncoding, Option<String>) {
    let utf8 = TextEncoding {
        encoding: encoding_rs::UTF_8,
        source: EncodingSource::Default,
    };
    if let Some(text) = cpg {
        return match for_label(text) {
            Some(encoding) => (
                TextEncoding {
                    encoding,
                    source: EncodingSource::Cpg,
                },
                None,
            ),
            None => (
                utf8,
                Some(format!(
                    ".cpg holds no code page name ({:?}); text decoded as UTF-8",
                    preview(text)
                )),
            ),
        };
    }
    match (language_driver, for_language_driver(language_driver)) {
        (0, _) => (utf8, None),
        (_, Some(encoding)) => (
            TextEncoding {
                encoding,
                source: EncodingSource::LanguageDriver,
            },
            None,
        ),
        (byte, None) => (
            utf8,
            Some(format!(
                ".dbf language driver 0x{byte:02X} names a code page this reader does not \
                 decode; text decoded as UTF-8"
            )),
        ),
    }
}

/// The first 40 characters of `text`, for messages.
pub(crate) fn preview(text: &str) -> String {
    let mut out: String = text.chars().take(40).collect();
    if text.chars().nth(40).is_some() {
        out.push('…');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_seen_in_cpg_files_are_understood() {
        let cases = [
            ("UTF-8", "UTF-8"),
            ("utf8", "UTF-8"),
            ("65001", "UTF-8"),
            ("1252", "windows-1252"),
            ("ANSI 1252", "windows-1252"),
            ("CP1250", "windows-1250"),
            ("ISO 88591", "windows-1252"),
            ("ISO-8859-1", "windows-1252"),
            ("8859_1", "windows-1252"),
            ("88591", "windows-1252"),
            ("28591", "windows-1252"),
            ("ISO 8859-15", "ISO-8859-15"),
            ("LATIN1", "windows-1252"),
            ("936", "GBK"),
            ("cp936", "GBK"),
            ("GBK", "GBK"),
            ("GB2312", "GBK"),
            ("Big5", "Big5"),
            ("SJIS", "Shift_JIS"),
            ("\u{feff}UTF-8\r\n", "UTF-8"),
        ];
        for (label, name) in cases {
            assert_eq!(for_label(label).map(|e| e.name()), Some(name), "{label}");
        }
    }

    #[test]
    fn non_labels_fall_back_to_utf8_with_a_warning() {
        for text in [
            "",
            "   ",
            "<!DOCTYPE html><html><head>",
            "OEM",
            "437",
            "zzz",
        ] {
            assert!(for_label(text).is_none(), "{text:?}");
            let (chosen, warning) = choose(Some(text), 0);
            assert_eq!(chosen.encoding, encoding_rs::UTF_8);
            assert!(warning.unwrap().contains("UTF-8"));
        }
    }

    #[test]
    fn without_cpg_the_language_driver_decides() {
        assert_eq!(choose(None, 0).0.source, EncodingSource::Default);
        let (chosen, warning) = choose(None, 0x57);
        assert_eq!(chosen.encoding.name(), "windows-1252");
        assert!(warning.is_none());
        let (chosen, warning) = choose(None, 0x01);
        assert_eq!(chosen.encoding, encoding_rs::UTF_8);
        assert!(warning.unwrap().contains("0x01"));
        // A .cpg wins over the header byte.
        assert_eq!(choose(Some("936"), 0x01).0.encoding.name(), "GBK");
    }
}
