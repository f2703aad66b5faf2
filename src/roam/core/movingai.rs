//! Readers for the Moving AI benchmark formats: `.map` grids and `.scen` scenario lists
//! (the test data the paper III.G planner is measured on).
//!
//! Stages: split lines (LF or CRLF), read the header, then the body; every count from the file
//! is checked against the data actually present before anything is allocated from it.
//!
//! - `.map`: `type octile`, `height H`, `width W` (either order), `map`, then H rows of W
//!   characters. `.`, `G`, `S` are passable; `@`, `O`, `T`, `W` are blocked (the benchmark's
//!   published optimal lengths treat swamp as free and water as blocked).
//! - `.scen`: `version 1` or `version 1.0`, then rows of 9 fields separated by tabs or spaces:
//!   `bucket map width height start_x start_y goal_x goal_y optimal_length`.
//!   The map column is only a hint (one corpus file names the wrong map): pair a scenario with
//!   a map by its dimensions, [`Scenario::fits`].

use glam::UVec2;

use super::grid::Grid;

/// Why a `.map` or `.scen` text could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MovingAiError {
    /// A header line is missing or malformed.
    #[error("line {line}: bad header: expected {expected}, found {found:?}")]
    BadHeader {
        /// 1-based line number.
        line: usize,
        /// What was expected there.
        expected: &'static str,
        /// The text found.
        found: String,
    },
    /// The header's size disagrees with the rows present.
    #[error("the header says {width}x{height} cells but the body has {rows} rows")]
    RowCount {
        /// Declared width.
        width: u32,
        /// Declared height.
        height: u32,
        /// Rows found.
        rows: usize,
    },
    /// A row is longer or shorter than the width.
    #[error("line {line}: row has {found} cells, the header says {width}")]
    RowWidth {
        /// 1-based line number.
        line: usize,
        /// Cells in that row.
        found: usize,
        /// Declared width.
        width: u32,
    },
    /// A terrain character outside `.GS@OTW`.
    #[error("line {line}, column {column}: unknown terrain {found:?}")]
    UnknownTerrain {
        /// 1-based line number.
        line: usize,
        /// 0-based column.
        column: usize,
        /// The character.
        found: char,
    },
    /// A scenario row does not have 9 fields or a field does not parse.
    #[error("line {line}: bad scenario row: {reason}")]
    BadScenario {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        reason: String,
    },
}

/// A parsed `.map`.
#[derive(Debug, Clone, PartialEq)]
pub struct MovingAiMap {
    /// The `type` line's value (`octile` in every benchmark file).
    pub kind: String,
    /// The cells.
    pub grid: Grid,
}

/// Terrain character to "blocked", or `None` for an unknown character.
///
/// ```
/// use bevy_walkthrough::roam::movingai::terrain_blocked;
/// assert_eq!((terrain_blocked(b'S'), terrain_blocked(b'T'), terrain_blocked(b'?')), (Some(false), Some(true), None));
/// ```
pub fn terrain_blocked(c: u8) -> Option<bool> {
    match c {
        b'.' | b'G' | b'S' => Some(false),
        b'@' | b'O' | b'T' | b'W' => Some(true),
        _ => None,
    }
}

fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.split('\n')
        .enumerate()
        .map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
}

fn header_value(line: usize, text: &str, key: &'static str) -> Result<String, MovingAiError> {
    let mut parts = text.split_whitespace();
    match (parts.next(), parts.next(), parts.next()) {
        (Some(k), Some(v), None) if k.eq_ignore_ascii_case(key) => Ok(v.to_string()),
        _ => Err(MovingAiError::BadHeader {
            line,
            expected: key,
            found: text.to_string(),
        }),
    }
}

fn header_size(line: usize, text: &str, key: &'static str) -> Result<u32, MovingAiError> {
    header_value(line, text, key)?
        .parse()
        .map_err(|_| MovingAiError::BadHeader {
            line,
            expected: "a cell count",
            found: text.to_string(),
        })
}

/// Parses a `.map` text.
///
/// ```
/// use bevy_walkthrough::roam::movingai::parse_map;
/// use glam::UVec2;
/// let map = parse_map("type octile\r\nheight 2\r\nwidth 3\r\nmap\r\n.@.\r\nGTS\r\n").unwrap();
/// assert_eq!((map.grid.width(), map.grid.height()), (3, 2));
/// assert!(map.grid.is_blocked(UVec2::new(1, 1)) && map.grid.is_free(UVec2::new(2, 1)));
/// assert!(parse_map("type octile\nheight 9\nwidth 3\nmap\n...\n").is_err());
/// ```
pub fn parse_map(text: &str) -> Result<MovingAiMap, MovingAiError> {
    let mut it = lines(text).filter(|(_, l)| !l.trim().is_empty());
    let mut next = |expected| {
        it.next().ok_or(MovingAiError::BadHeader {
            line: 0,
            expected,
            found: "end of file".into(),
        })
    };
    let (l, t) = next("type")?;
    let kind = header_value(l, t, "type")?;
    let (mut width, mut height) = (None, None);
    for _ in 0..2 {
        let (l, t) = next("height or width")?;
        if t.trim_start().starts_with("width") {
            width = Some(header_size(l, t, "width")?);
        } else {
            height = Some(header_size(l, t, "height")?);
        }
    }
    let (l, t) = next("map")?;
    let (Some(width), Some(height), "map") = (width, height, t.trim()) else {
        return Err(MovingAiError::BadHeader {
            line: l,
            expected: "height, width, then map",
            found: t.to_string(),
        });
    };
    let rows: Vec<(usize, &str)> = it.collect();
    let grid = parse_rows(&rows, width, height)?;
    Ok(MovingAiMap { kind, grid })
}

fn parse_rows(rows: &[(usize, &str)], width: u32, height: u32) -> Result<Grid, MovingAiError> {
    if rows.len() != height as usize {
        return Err(MovingAiError::RowCount {
            width,
            height,
            rows: rows.len(),
        });
    }
    // Every row is checked to be `width` long below, so this is bounded by the text's size.
    let mut blocked = Vec::with_capacity(rows.iter().map(|(_, r)| r.len()).sum());
    for &(line, row) in rows {
        let row = row.trim_end();
        if row.len() != width as usize {
            return Err(MovingAiError::RowWidth {
                line,
                found: row.chars().count(),
                width,
            });
        }
        for (column, c) in row.bytes().enumerate() {
            blocked.push(terrain_blocked(c).ok_or(MovingAiError::UnknownTerrain {
                line,
                column,
                found: row[column..].chars().next().unwrap_or('?'),
            })?);
        }
    }
    Ok(Grid::from_blocked(width, height, blocked))
}

/// One `.scen` row: a start, a goal and the optimal length between them.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Bucket (by convention `floor(optimal / 4)`).
    pub bucket: u32,
    /// The map column as written (a hint only).
    pub map: String,
    /// Map width the row was made for.
    pub width: u32,
    /// Map height the row was made for.
    pub height: u32,
    /// Start cell.
    pub start: UVec2,
    /// Goal cell.
    pub goal: UVec2,
    /// Optimal length (octile, no corner cutting).
    pub optimal: f64,
}

impl Scenario {
    /// Whether this row was made for a grid of this size.
    pub fn fits(&self, grid: &Grid) -> bool {
        self.width == grid.width() && self.height == grid.height()
    }
}

/// Parses a `.scen` text (`version 1` or `version 1.0`; tabs or spaces; blank lines skipped).
///
/// ```
/// use bevy_walkthrough::roam::movingai::parse_scen;
/// let rows = parse_scen("version 1.0\n0 maps/a.map 49 49 1 13 4 12 3.41421\n").unwrap();
/// assert_eq!(rows[0].goal.x, 4);
/// assert!((rows[0].optimal - 3.41421).abs() < 1e-9);
/// assert!(parse_scen("version 2\n").is_err());
/// ```
pub fn parse_scen(text: &str) -> Result<Vec<Scenario>, MovingAiError> {
    let mut it = lines(text).filter(|(_, l)| !l.trim().is_empty());
    let (line, first) = it.next().ok_or(MovingAiError::BadHeader {
        line: 1,
        expected: "version 1",
        found: "end of file".into(),
    })?;
    let version = header_value(line, first, "version")?;
    if version != "1" && version != "1.0" {
        return Err(MovingAiError::BadHeader {
            line,
            expected: "version 1 or 1.0",
            found: first.to_string(),
        });
    }
    it.map(|(line, text)| parse_scen_row(line, text)).collect()
}

fn parse_scen_row(line: usize, text: &str) -> Result<Scenario, MovingAiError> {
    let bad = |reason: String| MovingAiError::BadScenario { line, reason };
    let f: Vec<&str> = text.split_whitespace().collect();
    if f.len() != 9 {
        return Err(bad(format!("{} fields, expected 9", f.len())));
    }
    let num = |i: usize| -> Result<u32, MovingAiError> {
        f[i].parse()
            .map_err(|_| bad(format!("field {} ({:?}) is not a cell count", i + 1, f[i])))
    };
    let optimal: f64 = f[8]
        .parse()
        .map_err(|_| bad(format!("optimal length {:?} is not a number", f[8])))?;
    let row = Scenario {
        bucket: num(0)?,
        map: f[1].to_string(),
        width: num(2)?,
        height: num(3)?,
        start: UVec2::new(num(4)?, num(5)?),
        goal: UVec2::new(num(6)?, num(7)?),
        optimal,
    };
    let size = UVec2::new(row.width, row.height);
    if row.start.cmpge(size).any() || row.goal.cmpge(size).any() || !optimal.is_finite() {
        return Err(bad(
            "start or goal outside the map, or a non-finite length".into()
        ));
    }
    Ok(row)
}

/// Picks the map a scenario file belongs to among `candidates` (path, width, height): the
/// rows' size must match, and among maps of that size the one whose file name equals the
/// rows' map column's file name wins; otherwise the only map of that size. The size is what
/// decides (the bg512 file names the 216×224 original while its rows say 512×512), the name
/// only breaks ties between maps of one size.
///
/// ```
/// use bevy_walkthrough::roam::movingai::{parse_scen, pick_map};
/// let rows = parse_scen("version 1.0\n0 maps/bgmaps/AR0011SR.map 512 512 1 1 2 2 1.41\n").unwrap();
/// let maps = [("maps/bgmaps/AR0011SR.map", 216, 224), ("maps/mazes/maze512-1-0.map", 512, 512),
///             ("maps/bg512/AR0011SR.map", 512, 512)];
/// assert_eq!(pick_map(&rows, &maps), Some(2));
/// ```
pub fn pick_map(rows: &[Scenario], candidates: &[(&str, u32, u32)]) -> Option<usize> {
    let first = rows.first()?;
    if rows
        .iter()
        .any(|r| (r.width, r.height) != (first.width, first.height))
    {
        return None;
    }
    let file = |p: &str| p.rsplit(['/', '\\']).next().unwrap_or(p).to_string();
    let sized: Vec<usize> = (0..candidates.len())
        .filter(|&i| (candidates[i].1, candidates[i].2) == (first.width, first.height))
        .collect();
    let named = sized
        .iter()
        .copied()
        .find(|&i| file(candidates[i].0) == file(&first.map));
    named.or(if sized.len() == 1 {
        Some(sized[0])
    } else {
        None
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn width_may_come_before_height_and_trailing_blank_lines_are_fine() {
        let m = parse_map("type octile\nwidth 2\nheight 1\nmap\nT.\n\n").unwrap();
        assert_eq!((m.grid.width(), m.grid.height()), (2, 1));
        assert!(m.grid.is_blocked(UVec2::new(0, 0)));
        assert_eq!(m.kind, "octile");
    }

    #[test]
    fn terrain_classes() {
        for c in *b".GS" {
            assert_eq!(terrain_blocked(c), Some(false));
        }
        for c in *b"@OTW" {
            assert_eq!(terrain_blocked(c), Some(true));
        }
        assert_eq!(terrain_blocked(b'x'), None);
    }

    #[test]
    fn bad_maps_give_errors_not_panics() {
        let e = parse_map("type octile\nheight 1\nwidth 3\nmap\n.x.\n").unwrap_err();
        assert!(matches!(
            e,
            MovingAiError::UnknownTerrain {
                line: 5,
                column: 1,
                found: 'x'
            }
        ));
        let e = parse_map("type octile\nheight 1\nwidth 3\nmap\n..\n").unwrap_err();
        assert!(matches!(e, MovingAiError::RowWidth { found: 2, .. }));
        // A huge declared size with no data must fail before allocating anything for it.
        let e = parse_map("type octile\nheight 4000000000\nwidth 4000000000\nmap\n").unwrap_err();
        assert!(matches!(e, MovingAiError::RowCount { rows: 0, .. }));
        assert!(parse_map("").is_err());
        assert!(parse_map("type octile\nheight -1\nwidth 3\nmap\n").is_err());
    }

    #[test]
    fn every_prefix_of_a_map_is_an_error_or_the_map() {
        let text = "type octile\nheight 2\nwidth 2\nmap\n.@\n..\n";
        let whole = parse_map(text).unwrap();
        for end in 0..text.len() {
            if let Ok(m) = parse_map(&text[..end]) {
                assert_eq!(m, whole, "prefix {end}");
            }
        }
    }

    #[test]
    fn scen_accepts_tabs_crlf_and_rejects_bad_rows() {
        let rows =
            parse_scen("version 1\r\n3\tm.map\t32\t32\t11\t6\t7\t18\t13.65685425\r\n").unwrap();
        assert_eq!(rows.len(), 1);
        assert_eq!((rows[0].bucket, rows[0].start), (3, UVec2::new(11, 6)));
        assert!(rows[0].fits(&Grid::new(32, 32)));
        assert!(!rows[0].fits(&Grid::new(32, 31)));
        assert!(parse_scen("version 1\n0 m 4 4 1 1 1\n").is_err());
        assert!(parse_scen("version 1\n0 m 4 4 1 1 1 9 2.0\n").is_err());
        assert!(parse_scen("version 1\n0 m 4 4 1 1 1 1 x\n").is_err());
        assert!(parse_scen("").is_err());
    }
}
