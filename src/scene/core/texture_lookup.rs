//! Finds the image a `.3ds` material names (pure; paper III.C's texture step needs the file).
//!
//! 3D Studio stores map names upper-case and DOS 8.3-truncated (`UVTRANSF.PNG` for
//! `UVTransformTestImg.png`), sometimes with a DOS or Windows path. The lookup, in order:
//! 1. the name's last path component, exactly;
//! 2. the same, ignoring ASCII case;
//! 3. an 8.3 match: a file whose stem, with spaces removed, truncated to 8 characters equals
//!    the name's stem (ignoring case), with the same extension truncated to 3 (`.jpeg` and
//!    `.jpe` count as `.jpg`, `.tiff` as `.tif`); or, for a `~N` alias such as
//!    `UVTRAN~1.PNG`, the N-th file (by name) whose stem starts with the part before `~`.
//!
//! Several 8.3 candidates are resolved by name order and reported as ambiguous.

/// How a texture name was matched to a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TextureMatch<'a> {
    /// Same name.
    Exact(&'a str),
    /// Same name ignoring case.
    CaseInsensitive(&'a str),
    /// An 8.3-truncated name; `others` counts further candidates that also matched.
    ShortName {
        /// The chosen file.
        file: &'a str,
        /// How many other files matched too.
        others: usize,
    },
}

impl<'a> TextureMatch<'a> {
    /// The matched file name.
    pub fn file(&self) -> &'a str {
        match self {
            Self::Exact(f) | Self::CaseInsensitive(f) | Self::ShortName { file: f, .. } => f,
        }
    }
}

/// The last component of a stored map name, which may carry a DOS or Unix path.
///
/// ```
/// use bevy_walkthrough::scene::texture_lookup::file_part;
/// assert_eq!(file_part(r"C:\3DSMAX\MAPS\WOOD.JPG"), "WOOD.JPG");
/// ```
pub fn file_part(stored: &str) -> &str {
    stored.rsplit(['\\', '/']).next().unwrap_or(stored).trim()
}

/// Picks the file in `candidates` (names in one directory) that a stored map name refers to.
///
/// ```
/// use bevy_walkthrough::scene::texture_lookup::{find_texture, TextureMatch};
/// let dir = ["UVTransformTestImg.png", "test.png"];
/// assert_eq!(find_texture("TEST.PNG", &dir), Some(TextureMatch::CaseInsensitive("test.png")));
/// assert_eq!(find_texture("UVTRANSF.PNG", &dir).unwrap().file(), "UVTransformTestImg.png");
/// assert_eq!(find_texture("MISSING.GIF", &dir), None);
/// ```
pub fn find_texture<'a>(stored: &str, candidates: &[&'a str]) -> Option<TextureMatch<'a>> {
    let wanted = file_part(stored);
    if wanted.is_empty() {
        return None;
    }
    if let Some(f) = candidates.iter().find(|c| **c == wanted) {
        return Some(TextureMatch::Exact(f));
    }
    if let Some(f) = candidates.iter().find(|c| c.eq_ignore_ascii_case(wanted)) {
        return Some(TextureMatch::CaseInsensitive(f));
    }
    short_name_match(wanted, candidates)
}

fn split_ext(name: &str) -> (&str, &str) {
    match name.rfind('.') {
        Some(dot) if dot > 0 => (&name[..dot], &name[dot + 1..]),
        _ => (name, ""),
    }
}

fn truncated(s: &str, n: usize) -> &str {
    match s.char_indices().nth(n) {
        Some((i, _)) => &s[..i],
        None => s,
    }
}

/// A DOS short stem: spaces dropped, first 8 characters.
fn short_stem(stem: &str) -> String {
    stem.chars().filter(|c| *c != ' ').take(8).collect()
}

/// Extensions equal after DOS truncation, with the usual spellings of JPEG and TIFF merged.
fn same_extension(file_ext: &str, wanted: &str) -> bool {
    let canonical = |e: &str| {
        let e = truncated(e, 3).to_ascii_lowercase();
        match e.as_str() {
            "jpe" | "jpeg" => "jpg".to_string(),
            "tiff" => "tif".to_string(),
            _ => e,
        }
    };
    canonical(file_ext) == canonical(wanted)
}

fn short_name_match<'a>(wanted: &str, candidates: &[&'a str]) -> Option<TextureMatch<'a>> {
    let (stem, ext) = split_ext(wanted);
    if stem.chars().count() > 8 || ext.chars().count() > 3 {
        return None;
    }
    let ext_matches = |c: &str| same_extension(split_ext(c).1, ext);
    let mut found: Vec<&'a str> = match stem.split_once('~') {
        Some((prefix, n)) if n.parse::<usize>().is_ok() => {
            let prefix = prefix.to_ascii_lowercase();
            let mut all: Vec<&'a str> = candidates
                .iter()
                .copied()
                .filter(|c| {
                    ext_matches(c)
                        && short_stem(split_ext(c).0)
                            .to_ascii_lowercase()
                            .starts_with(&prefix)
                })
                .collect();
            all.sort_unstable();
            let n: usize = n.parse().unwrap_or(1);
            return all
                .get(n.saturating_sub(1))
                .map(|f| TextureMatch::ShortName {
                    file: f,
                    others: all.len() - 1,
                });
        }
        _ => candidates
            .iter()
            .copied()
            .filter(|c| ext_matches(c) && short_stem(split_ext(c).0).eq_ignore_ascii_case(stem))
            .collect(),
    };
    found.sort_unstable();
    let file = *found.first()?;
    Some(TextureMatch::ShortName {
        file,
        others: found.len() - 1,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jpeg_extension_truncates_to_jpg() {
        let dir = ["Brick Wall Texture.jpeg"];
        assert_eq!(
            find_texture("BRICKWAL.JPG", &dir),
            Some(TextureMatch::ShortName {
                file: "Brick Wall Texture.jpeg",
                others: 0
            })
        );
    }

    #[test]
    fn tilde_aliases_pick_the_nth_candidate() {
        let dir = ["wood_dusk.png", "wood_dark.png", "stone.png"];
        assert_eq!(
            find_texture("WOOD_D~2.PNG", &dir).unwrap().file(),
            "wood_dusk.png"
        );
        assert_eq!(
            find_texture("WOOD_D~1.PNG", &dir).unwrap().file(),
            "wood_dark.png"
        );
        assert_eq!(find_texture("WOOD_D~3.PNG", &dir), None);
    }

    #[test]
    fn ambiguous_short_names_are_reported() {
        let dir = ["texture_b.png", "texture_a.png"];
        assert_eq!(
            find_texture("TEXTURE_.PNG", &dir),
            Some(TextureMatch::ShortName {
                file: "texture_a.png",
                others: 1
            })
        );
    }

    #[test]
    fn exact_beats_case_insensitive() {
        let dir = ["a.png", "A.PNG"];
        assert_eq!(
            find_texture("A.PNG", &dir),
            Some(TextureMatch::Exact("A.PNG"))
        );
    }
}
