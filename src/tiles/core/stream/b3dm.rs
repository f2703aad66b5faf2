//! Tile content formats: the legacy Batched 3D Model (`b3dm`: a 28-byte header, a feature
//! table whose `RTC_CENTER` moves the model, a batch table, then a GLB) and telling content
//! apart by its first bytes, as CesiumJS does.

use glam::DVec3;
use serde_json::Value;

use crate::tiles::core::TilesError;

/// What a content file holds, from its magic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContentKind {
    /// glTF binary.
    Glb,
    /// glTF JSON.
    Gltf,
    /// Batched 3D Model.
    B3dm,
    /// A tileset JSON (an external tileset).
    Tileset,
    /// An implicit subtree.
    Subtree,
    /// A format this crate does not draw (`i3dm`, `pnts`, `cmpt`, …).
    Unsupported(&'static str),
}

/// Tells the content kind from the first bytes.
///
/// ```
/// use bevy_walkthrough::tiles::stream::b3dm::{sniff, ContentKind};
/// assert_eq!(sniff(b"glTF\x02\0\0\0"), ContentKind::Glb);
/// assert_eq!(sniff(b" {\"asset\":{}, \"root\":{}}"), ContentKind::Tileset);
/// assert_eq!(sniff(b"pnts...."), ContentKind::Unsupported("pnts"));
/// ```
pub fn sniff(bytes: &[u8]) -> ContentKind {
    match bytes.get(..4) {
        Some(b"glTF") => ContentKind::Glb,
        Some(b"b3dm") => ContentKind::B3dm,
        Some(b"subt") => ContentKind::Subtree,
        Some(b"i3dm") => ContentKind::Unsupported("i3dm"),
        Some(b"pnts") => ContentKind::Unsupported("pnts"),
        Some(b"cmpt") => ContentKind::Unsupported("cmpt"),
        Some(b"vctr") => ContentKind::Unsupported("vctr"),
        Some(b"geom") => ContentKind::Unsupported("geom"),
        _ => {
            let text = bytes
                .iter()
                .skip_while(|b| b.is_ascii_whitespace())
                .take(1 << 16);
            let head: Vec<u8> = text.copied().collect();
            let head = String::from_utf8_lossy(&head);
            if !head.starts_with('{') {
                ContentKind::Unsupported("unknown")
            } else if head.contains("\"root\"") {
                ContentKind::Tileset
            } else if head.contains("\"tileAvailability\"") {
                ContentKind::Subtree
            } else {
                ContentKind::Gltf
            }
        }
    }
}

/// A b3dm split into its parts.
#[derive(Debug, Clone, PartialEq)]
pub struct B3dm<'a> {
    /// The embedded GLB.
    pub glb: &'a [u8],
    /// `RTC_CENTER`: added to every position (after the glTF's y-up → z-up turn).
    pub rtc_center: Option<DVec3>,
    /// `BATCH_LENGTH`.
    pub batch_length: u64,
}

/// Reads a b3dm.
///
/// ```
/// use bevy_walkthrough::tiles::stream::b3dm::parse_b3dm;
/// let mut f = b"b3dm".to_vec();
/// let table = br#"{"BATCH_LENGTH":0,"RTC_CENTER":[1,2,3]}"#;
/// for v in [1u32, 28 + table.len() as u32 + 4, table.len() as u32, 0, 0, 0] { f.extend(v.to_le_bytes()); }
/// f.extend(table); f.extend(b"glTF");
/// let b = parse_b3dm(&f).unwrap();
/// assert_eq!((b.glb, b.rtc_center.unwrap().z), (&b"glTF"[..], 3.0));
/// f[4] = 2;
/// assert!(parse_b3dm(&f).unwrap_err().to_string().contains("version 2"));
/// ```
pub fn parse_b3dm(bytes: &[u8]) -> Result<B3dm<'_>, TilesError> {
    let bad = |m: String| TilesError::Content(format!("b3dm: {m}"));
    if bytes.len() < 28 || &bytes[..4] != b"b3dm" {
        return Err(bad("no 28-byte b3dm header".into()));
    }
    let word = |i: usize| {
        u32::from_le_bytes(bytes[4 * i..4 * i + 4].try_into().unwrap_or_default()) as usize
    };
    if word(1) != 1 {
        return Err(bad(format!("version {} (only 1 exists)", word(1))));
    }
    if word(2) != bytes.len() {
        return Err(bad(format!(
            "its header says {} bytes, the file has {}",
            word(2),
            bytes.len()
        )));
    }
    let (ft_json, ft_bin, bt_json, bt_bin) = (word(3), word(4), word(5), word(6));
    if bt_json >= 570_425_344 || bt_bin >= 570_425_344 {
        return Err(bad(
            "a pre-1.0 header layout (batchLength in the header) is not read".into(),
        ));
    }
    let glb_start = [ft_json, ft_bin, bt_json, bt_bin]
        .iter()
        .try_fold(28usize, |acc, n| acc.checked_add(*n))
        .filter(|end| *end <= bytes.len())
        .ok_or_else(|| bad("its tables run past the end of the file".into()))?;
    let table: Value = match ft_json {
        0 => Value::Null,
        _ => serde_json::from_slice(&bytes[28..28 + ft_json])
            .map_err(|e| bad(format!("feature table: {e}")))?,
    };
    let rtc_center = match table.get("RTC_CENTER") {
        None => None,
        Some(Value::Array(a))
            if a.len() == 3 && a.iter().all(|v| v.as_f64().is_some_and(f64::is_finite)) =>
        {
            let v: Vec<f64> = a.iter().filter_map(Value::as_f64).collect();
            Some(DVec3::new(v[0], v[1], v[2]))
        }
        Some(other) => return Err(bad(format!("RTC_CENTER {other} is not three numbers"))),
    };
    let glb = &bytes[glb_start..];
    if glb.get(..4) != Some(&b"glTF"[..]) {
        return Err(bad(
            "no GLB after its tables (glTF 1.0 or an external glTF is not read)".into(),
        ));
    }
    Ok(B3dm {
        glb,
        rtc_center,
        batch_length: table
            .get("BATCH_LENGTH")
            .and_then(Value::as_u64)
            .unwrap_or(0),
    })
}
