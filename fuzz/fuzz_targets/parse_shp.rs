//! Fuzzes the shapefile reader (`cargo +nightly fuzz run parse_shp`): no input may panic,
//! hang or allocate by an unchecked count; every failure is an error value.
//!
//! The first byte says what the rest is: even, a `.shp` (read as footprints); odd, the
//! `.dbf` of a fixed `.shp` of eight null records (read with them, then as plain rows). The
//! pure kernels are included by path (the `gis` kernel and the `mesh` kernel it may use), so
//! the target builds without Bevy.
#![no_main]
#![allow(dead_code, unused_imports)]

use std::io::Cursor;

use libfuzzer_sys::fuzz_target;

#[path = "../../src/mesh"]
mod mesh {
    pub mod core;
}

#[path = "../../src/gis"]
mod gis {
    pub mod core;
}

use gis::core::read::test_file::{Rec, shp};
use gis::core::read::{Shapefile, Sources};

fn read(shp: &[u8], dbf: Option<&[u8]>) {
    let sources = Sources {
        name: "fuzz.shp".to_string(),
        shp: Cursor::new(shp),
        shx: None,
        dbf: dbf.map(Cursor::new),
        cpg: None,
        prj: None,
    };
    let Ok(mut file) = Shapefile::from_sources(sources) else {
        return;
    };
    if let Ok(footprints) = file.footprints() {
        for footprint in footprints {
            let _ = footprint;
        }
    }
    for row in file.rows() {
        let _ = row;
    }
    let _ = file.report();
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    if mode % 2 == 0 {
        read(rest, None);
    } else {
        let (nulls, _) = shp(5, &vec![Rec::Null; 8]);
        read(&nulls, Some(rest));
    }
});
