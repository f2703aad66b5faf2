//! Cut and damaged copies of every corpus shapefile (each part of it: `.shp`, `.shx`,
//! `.dbf`): the reader never panics or hangs, and every failure is an error value naming the
//! file.

use std::io::Cursor;
use std::path::Path;

use bevy_walkthrough::gis::read::{ReadError, ShapeType, Shapefile, Sources};

use crate::corpus;

/// The bytes of a shapefile's parts.
struct Parts {
    name: String,
    shp: Vec<u8>,
    shx: Option<Vec<u8>>,
    dbf: Option<Vec<u8>>,
    cpg: Option<String>,
}

fn parts(shp: &Path) -> Parts {
    let side = |ext: &str| std::fs::read(shp.with_extension(ext)).ok();
    Parts {
        name: shp.display().to_string(),
        shp: std::fs::read(shp).unwrap(),
        shx: side("shx"),
        dbf: side("dbf"),
        cpg: side("cpg").map(|b| String::from_utf8_lossy(&b).into_owned()),
    }
}

/// Reads everything; every failure must be an error value naming the file.
fn exercise(p: &Parts, shp: &[u8], shx: Option<&[u8]>, dbf: Option<&[u8]>) -> usize {
    let sources = Sources {
        name: p.name.clone(),
        shp: Cursor::new(shp),
        shx: shx.map(Cursor::new),
        dbf: dbf.map(Cursor::new),
        cpg: p.cpg.clone(),
        prj: None,
    };
    let stem = Path::new(&p.name)
        .file_stem()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    let named = |e: &ReadError| assert!(e.to_string().contains(&stem), "{e}");
    let mut file = match Shapefile::from_sources(sources) {
        Ok(f) => f,
        Err(e) => {
            named(&e);
            return 0;
        }
    };
    let mut n = 0;
    if file.info().shape_type == ShapeType::Null || file.info().shape_type.is_footprint() {
        for fp in file.footprints().unwrap() {
            n += 1;
            if let Err(e) = fp {
                named(&e);
            }
        }
    } else {
        for row in file.rows() {
            n += 1;
            if let Err(e) = row {
                named(&e);
            }
        }
    }
    n
}

/// `count` cut lengths of a file of `len` bytes: all of a small one, else the first
/// `count / 2` and the rest spread over the file.
fn cuts(len: usize, count: usize) -> Vec<usize> {
    if len <= count {
        return (0..len).collect();
    }
    let head = count / 2;
    let spread = count - head;
    (0..head)
        .chain((0..spread).map(|i| head + i * (len - head) / spread))
        .collect()
}

#[test]
#[ignore = "needs ../shared/corpus"]
fn corpus_prefixes_and_bit_flips_never_panic() {
    let files = corpus::files("gis", |p| p.extension().is_some_and(|e| e == "shp"));
    assert!(files.len() >= 12);
    for path in files {
        let p = parts(&path);
        let (shx, dbf) = (p.shx.as_deref(), p.dbf.as_deref());
        for len in cuts(p.shp.len(), 1500) {
            exercise(&p, &p.shp[..len], shx, dbf);
        }
        if let Some(d) = dbf {
            for len in cuts(d.len(), 600) {
                exercise(&p, &p.shp, shx, Some(&d[..len]));
            }
        }
        if let Some(x) = shx {
            for len in cuts(x.len(), 300) {
                exercise(&p, &p.shp, Some(&x[..len]), dbf);
            }
        }
        let mut state = 0x9E37_79B9_7F4A_7C15u64 ^ p.shp.len() as u64;
        for _ in 0..400 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let mut damaged = [
                p.shp.clone(),
                p.shx.clone().unwrap_or_default(),
                p.dbf.clone().unwrap_or_default(),
            ];
            for (k, bytes) in damaged
                .iter_mut()
                .enumerate()
                .filter(|(_, b)| !b.is_empty())
            {
                for j in 0..3 {
                    let bit = ((state >> ((k * 3 + j) * 7)) % (bytes.len() as u64 * 8)) as usize;
                    bytes[bit / 8] ^= 1 << (bit % 8);
                }
            }
            let [s, x, d] = &damaged;
            exercise(&p, s, shx.map(|_| x.as_slice()), dbf.map(|_| d.as_slice()));
        }
    }
}
