//! Fuzzes the `.3ds` parser and scene builder: no input may panic, hang or allocate wildly.
//!
//! `cargo +nightly fuzz run parse_3ds` from the crate root (the target includes the pure
//! parser by path, so it builds without Bevy).
#![no_main]

#[allow(dead_code)]
#[path = "../../src/scene/core/three_ds/mod.rs"]
mod three_ds;

// The `.3ds` primitives are the crate's shared mesh type.
#[allow(dead_code)]
#[path = "../../src/mesh"]
mod mesh {
    pub mod core;
}

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(file) = three_ds::parse(data) {
        let scene = three_ds::SceneGraph::build(&file, 0.0);
        let _ = scene.bounds(glam::Mat4::IDENTITY);
        if let Some(kf) = &file.keyframer {
            let _ = three_ds::SceneGraph::build(&file, kf.current_frame() as f32);
        }
    }
});
