//! cargo-fuzz target for the BVH parser (`cargo +nightly fuzz run parse_bvh`).
//!
//! The parser must never panic, hang or allocate from an unchecked count; whatever it accepts
//! and the writer can write must parse back to an equal clip (the round trip is exact). The
//! pure files are included by path, so the target needs only glam and thiserror.
#![no_main]
#![allow(dead_code)]

use libfuzzer_sys::fuzz_target;

#[path = "../../src/rig/core/bvh/error.rs"]
mod error;
#[path = "../../src/rig/core/bvh/model.rs"]
mod model;
#[path = "../../src/rig/core/bvh/parse.rs"]
mod parse;
#[path = "../../src/rig/core/bvh/write.rs"]
mod write;

fuzz_target!(|data: &[u8]| {
    let Ok(bvh) = parse::parse(data) else { return };
    assert_eq!(bvh.frames.len(), bvh.frame_count * bvh.channel_count());
    if let Ok(text) = write::write(&bvh) {
        let again = parse::parse(text.as_bytes()).expect("a written clip parses");
        assert_eq!(again, bvh, "round trip");
    }
});
