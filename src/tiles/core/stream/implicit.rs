//! Implicit tiling (3D Tiles 1.1 `implicitTiling`, quadtree and octree): subtree files
//! (binary `subt` or JSON) with their tile, content and child-subtree availability
//! (bitstreams or constants, in Morton order per level), the volume and geometric error of
//! a tile from its level and coordinates, and URI templates.

use serde_json::Value;

use super::read::{ImplicitJson, Subdivision, VolumeJson};
use crate::tiles::core::TilesError;

/// A tile's place in an implicit tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Coord {
    /// Level, 0 at the implicit root.
    pub level: u32,
    /// x index at that level.
    pub x: u32,
    /// y index.
    pub y: u32,
    /// z index (octree; 0 in a quadtree).
    pub z: u32,
}

impl Coord {
    /// The root.
    pub const ROOT: Coord = Coord {
        level: 0,
        x: 0,
        y: 0,
        z: 0,
    };

    /// Child `i` (Morton bit order x, y, z).
    pub fn child(&self, i: usize) -> Coord {
        Coord {
            level: self.level + 1,
            x: self.x * 2 + (i & 1) as u32,
            y: self.y * 2 + ((i >> 1) & 1) as u32,
            z: self.z * 2 + ((i >> 2) & 1) as u32,
        }
    }

    /// The path written in oracle ids: `level/x/y[/z]`.
    pub fn path(&self, octree: bool) -> String {
        match octree {
            true => format!("{}/{}/{}/{}", self.level, self.x, self.y, self.z),
            false => format!("{}/{}/{}", self.level, self.x, self.y),
        }
    }

    /// Expands `{level}`, `{x}`, `{y}`, `{z}` in a URI template.
    ///
    /// ```
    /// use bevy_walkthrough::tiles::stream::implicit::Coord;
    /// let c = Coord { level: 5, x: 3, y: 20, z: 0 };
    /// assert_eq!(c.expand("content/{level}__{x}_{y}.glb"), "content/5__3_20.glb");
    /// ```
    pub fn expand(&self, template: &str) -> String {
        template
            .replace("{level}", &self.level.to_string())
            .replace("{x}", &self.x.to_string())
            .replace("{y}", &self.y.to_string())
            .replace("{z}", &self.z.to_string())
    }
}

/// The volume of an implicit tile: the root volume cut in halves `level` times.
pub fn tile_volume(
    root: &VolumeJson,
    c: &Coord,
    scheme: Subdivision,
) -> Result<VolumeJson, TilesError> {
    let n = f64::from(1u32 << c.level.min(31));
    let octree = scheme == Subdivision::Octree;
    match root {
        VolumeJson::Box(b) => {
            let mut out = *b;
            let (fx, fy, fz) = (
                (2.0 * f64::from(c.x) + 1.0) / n - 1.0,
                (2.0 * f64::from(c.y) + 1.0) / n - 1.0,
                (2.0 * f64::from(c.z) + 1.0) / n - 1.0,
            );
            for i in 0..3 {
                out[i] =
                    b[i] + b[3 + i] * fx + b[6 + i] * fy + if octree { b[9 + i] * fz } else { 0.0 };
                out[3 + i] = b[3 + i] / n;
                out[6 + i] = b[6 + i] / n;
                out[9 + i] = if octree { b[9 + i] / n } else { b[9 + i] };
            }
            Ok(VolumeJson::Box(out))
        }
        VolumeJson::Region(r) => {
            let mut east = r[2];
            if east < r[0] {
                east += std::f64::consts::TAU;
            }
            let (dx, dy, dh) = ((east - r[0]) / n, (r[3] - r[1]) / n, (r[5] - r[4]) / n);
            let wrap = |a: f64| {
                if a > std::f64::consts::PI {
                    a - std::f64::consts::TAU
                } else {
                    a
                }
            };
            let mut out = [
                wrap(r[0] + dx * f64::from(c.x)),
                r[1] + dy * f64::from(c.y),
                wrap(r[0] + dx * f64::from(c.x + 1)),
                r[1] + dy * f64::from(c.y + 1),
                r[4],
                r[5],
            ];
            if octree {
                out[4] = r[4] + dh * f64::from(c.z);
                out[5] = r[4] + dh * f64::from(c.z + 1);
            }
            Ok(VolumeJson::Region(out))
        }
        VolumeJson::Sphere(_) => Err(TilesError::Json(
            "implicit tiling needs a box or region root volume, not a sphere".into(),
        )),
    }
}

/// One availability: all, none, or a bitstream.
#[derive(Debug, Clone, PartialEq)]
enum Availability {
    Constant(bool),
    Bits(Vec<u8>),
}

impl Availability {
    fn get(&self, i: usize) -> bool {
        match self {
            Availability::Constant(c) => *c,
            Availability::Bits(b) => b.get(i / 8).is_some_and(|byte| byte >> (i % 8) & 1 == 1),
        }
    }
}

/// A parsed subtree: which tiles, contents and child subtrees exist.
#[derive(Debug, Clone, PartialEq)]
pub struct Subtree {
    tiles: Availability,
    contents: Vec<Availability>,
    children: Availability,
}

/// A subtree file split into its JSON and binary chunk, before external buffers are read.
#[derive(Debug, Clone)]
pub struct SubtreeFile {
    json: Value,
    binary: Vec<u8>,
}

impl SubtreeFile {
    /// Splits a `.subtree` (binary, magic `subt`) or JSON subtree.
    pub fn parse(bytes: &[u8]) -> Result<Self, TilesError> {
        let bad = |m: &str| TilesError::Json(format!("subtree: {m}"));
        if bytes.starts_with(b"subt") {
            if bytes.len() < 24 {
                return Err(bad("shorter than its 24-byte header"));
            }
            let u32_at =
                |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap_or_default());
            let u64_at =
                |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().unwrap_or_default());
            if u32_at(4) != 1 {
                return Err(bad(&format!("version {} (only 1 exists)", u32_at(4))));
            }
            let (json_len, bin_len) = (u64_at(8), u64_at(16));
            let end = 24u64
                .checked_add(json_len)
                .and_then(|e| e.checked_add(bin_len));
            if end.is_none_or(|e| e > bytes.len() as u64) {
                return Err(bad("its chunk lengths run past the end of the file"));
            }
            let json_end = 24 + json_len as usize;
            let json =
                serde_json::from_slice(&bytes[24..json_end]).map_err(|e| bad(&e.to_string()))?;
            let binary = bytes[json_end..json_end + bin_len as usize].to_vec();
            return Ok(Self { json, binary });
        }
        let json = serde_json::from_slice(bytes)
            .map_err(|e| bad(&format!("neither binary nor JSON: {e}")))?;
        Ok(Self {
            json,
            binary: Vec::new(),
        })
    }

    /// URIs of the external buffers this subtree needs, by buffer index.
    pub fn external_buffers(&self) -> Vec<(usize, String)> {
        let buffers = self.json.get("buffers").and_then(Value::as_array);
        buffers
            .into_iter()
            .flatten()
            .enumerate()
            .filter_map(|(i, b)| Some((i, b.get("uri")?.as_str()?.to_string())))
            .collect()
    }

    /// The availabilities, given the bytes of the external buffers (same order as
    /// [`SubtreeFile::external_buffers`]).
    pub fn finish(
        self,
        implicit: &ImplicitJson,
        external: Vec<Vec<u8>>,
    ) -> Result<Subtree, TilesError> {
        let bad = |m: String| TilesError::Json(format!("subtree: {m}"));
        let mut external = external.into_iter();
        let buffers: Vec<Vec<u8>> = self
            .json
            .get("buffers")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
            .map(|b| match b.get("uri") {
                Some(_) => external.next().unwrap_or_default(),
                None => self.binary.clone(),
            })
            .collect();
        let views = self
            .json
            .get("bufferViews")
            .and_then(Value::as_array)
            .cloned()
            .unwrap_or_default();
        let b = implicit.subdivision.branching();
        let levels = implicit.subtree_levels;
        let tile_bits = (b.pow(levels) - 1) / (b - 1);
        let read = |v: &Value, what: &str, bits: usize| -> Result<Availability, TilesError> {
            if let Some(c) = v.get("constant") {
                return Ok(Availability::Constant(c.as_u64() == Some(1)));
            }
            let i = v
                .get("bitstream")
                .or_else(|| v.get("bufferView"))
                .and_then(Value::as_u64)
                .ok_or_else(|| bad(format!("{what}: neither constant nor bitstream")))?;
            let view = views
                .get(i as usize)
                .ok_or_else(|| bad(format!("{what}: no bufferView {i}")))?;
            let field = |k: &str| view.get(k).and_then(Value::as_u64).unwrap_or(0) as usize;
            let buffer = buffers
                .get(field("buffer"))
                .ok_or_else(|| bad(format!("{what}: no buffer")))?;
            let (start, len) = (field("byteOffset"), field("byteLength"));
            let bytes = start
                .checked_add(len)
                .and_then(|end| buffer.get(start..end))
                .ok_or_else(|| bad(format!("{what}: its bufferView runs past its buffer")))?;
            if len * 8 < bits {
                return Err(bad(format!(
                    "{what}: {len} bytes hold fewer than {bits} bits"
                )));
            }
            Ok(Availability::Bits(bytes.to_vec()))
        };
        let tiles = read(
            self.json
                .get("tileAvailability")
                .ok_or_else(|| bad("no tileAvailability".into()))?,
            "tileAvailability",
            tile_bits,
        )?;
        let contents = match self.json.get("contentAvailability") {
            Some(Value::Array(list)) => list
                .iter()
                .map(|v| read(v, "contentAvailability", tile_bits))
                .collect::<Result<_, _>>()?,
            Some(v) => vec![read(v, "contentAvailability", tile_bits)?],
            None => Vec::new(),
        };
        let children = read(
            self.json
                .get("childSubtreeAvailability")
                .ok_or_else(|| bad("no childSubtreeAvailability".into()))?,
            "childSubtreeAvailability",
            b.pow(levels),
        )?;
        Ok(Subtree {
            tiles,
            contents,
            children,
        })
    }
}

/// Bit index of a tile at `depth` levels below the subtree root with Morton index `m`.
pub fn bit_index(branching: usize, depth: u32, m: usize) -> usize {
    (branching.pow(depth) - 1) / (branching - 1) + m
}

impl Subtree {
    /// How many tiles the first `levels` levels hold (constant availability counts them
    /// all; a bitstream its set bits, so never more than its bytes allow).
    pub fn count_tiles(&self, branching: usize, levels: u32) -> usize {
        let bits = (branching.pow(levels) - 1) / (branching - 1);
        match &self.tiles {
            Availability::Constant(true) => bits,
            Availability::Constant(false) => 0,
            Availability::Bits(b) => (0..bits.min(b.len() * 8))
                .filter(|i| b[i / 8] >> (i % 8) & 1 == 1)
                .count(),
        }
    }

    /// Whether the tile at bit `i` exists.
    pub fn tile(&self, i: usize) -> bool {
        self.tiles.get(i)
    }

    /// Whether content `k` of the tile at bit `i` exists.
    pub fn content(&self, i: usize, k: usize) -> bool {
        self.contents.get(k).is_some_and(|a| a.get(i))
    }

    /// Whether child subtree `i` (Morton index below the bottom level) exists.
    pub fn child_subtree(&self, i: usize) -> bool {
        self.children.get(i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quadtree(levels: u32) -> ImplicitJson {
        ImplicitJson {
            subdivision: Subdivision::Quadtree,
            subtree_levels: levels,
            available_levels: 6,
            subtrees_uri: "s/{level}/{x}/{y}.subtree".into(),
        }
    }

    /// A binary subtree: header, JSON, one buffer.
    fn binary(json: &str, buffer: &[u8]) -> Vec<u8> {
        let mut json = json.as_bytes().to_vec();
        while !json.len().is_multiple_of(8) {
            json.push(b' ');
        }
        let mut out = b"subt".to_vec();
        out.extend(1u32.to_le_bytes());
        out.extend((json.len() as u64).to_le_bytes());
        out.extend((buffer.len() as u64).to_le_bytes());
        out.extend(json);
        out.extend(buffer);
        out
    }

    #[test]
    fn bitstreams_read_lsb_first_in_morton_order() {
        // Two levels: the root and its four children, of which 1 and 2 exist.
        let json = r#"{"buffers":[{"byteLength":2}],"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":1},
            {"buffer":0,"byteOffset":1,"byteLength":1}],"tileAvailability":{"bitstream":0},
            "contentAvailability":[{"bitstream":1}],"childSubtreeAvailability":{"constant":0}}"#;
        let file = binary(json, &[0b0000_1101, 0b0000_1000]);
        let s = SubtreeFile::parse(&file)
            .unwrap()
            .finish(&quadtree(2), Vec::new())
            .unwrap();
        let avail: Vec<bool> = (0..5).map(|i| s.tile(i)).collect();
        assert_eq!(avail, [true, false, true, true, false]);
        assert!(s.content(3, 0) && !s.content(0, 0) && !s.content(2, 0));
        assert!(!s.child_subtree(0));
        let c = Coord::ROOT.child(1).child(2);
        assert_eq!((c.level, c.x, c.y), (2, 2, 1));
        assert_eq!(s.count_tiles(4, 2), 3);
        assert_eq!(bit_index(4, 2, 6), 5 + 6);
    }

    #[test]
    fn bad_subtrees_are_errors() {
        let json = r#"{"buffers":[{"byteLength":1}],"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":64}],
            "tileAvailability":{"bitstream":0},"childSubtreeAvailability":{"constant":0}}"#;
        let file = binary(json, &[0xff]);
        let err = SubtreeFile::parse(&file)
            .unwrap()
            .finish(&quadtree(2), Vec::new())
            .unwrap_err();
        assert!(err.to_string().contains("runs past its buffer"), "{err}");
        let mut lying = binary("{}", &[]);
        lying[8] = 200; // the JSON length points past the end
        assert!(SubtreeFile::parse(&lying).is_err());
        assert!(SubtreeFile::parse(b"subt\x02\0\0\0").is_err());
    }

    #[test]
    fn child_volumes_halve_the_root() {
        let root = VolumeJson::Box([0.5, 0.5, 0.0, 0.5, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.1]);
        let c = Coord {
            level: 1,
            x: 1,
            y: 0,
            z: 0,
        };
        let VolumeJson::Box(b) = tile_volume(&root, &c, Subdivision::Quadtree).unwrap() else {
            unreachable!()
        };
        assert_eq!(
            b,
            [
                0.75, 0.25, 0.0, 0.25, 0.0, 0.0, 0.0, 0.25, 0.0, 0.0, 0.0, 0.1
            ]
        );
        let region = VolumeJson::Region([0.0, 0.0, 1.0, 1.0, 0.0, 100.0]);
        let VolumeJson::Region(r) = tile_volume(
            &region,
            &Coord {
                level: 1,
                x: 1,
                y: 1,
                z: 1,
            },
            Subdivision::Octree,
        )
        .unwrap() else {
            unreachable!()
        };
        assert_eq!(r, [0.5, 0.5, 1.0, 1.0, 50.0, 100.0]);
    }
}
