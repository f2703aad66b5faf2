//! Checks the layout rule of ARCHITECTURE.md: pure kernels use no Bevy, so they stay testable,
//! fuzzable and benchmarkable on their own.

use std::path::{Path, PathBuf};

/// Files and folders that must not depend on Bevy (std, glam and thiserror only; `image` is
/// allowed where a kernel makes pictures).
const PURE: &[&str] = &[
    "src/scene/three_ds",
    "src/scene/texture_lookup.rs",
    "src/rig/bvh",
    "src/rig/dynamics.rs",
    "src/rig/euler.rs",
    "src/rig/limits.rs",
    "src/rig/plausibility.rs",
    "src/rig/pose_edit.rs",
    "src/rig/prototype.rs",
    "src/rig/retarget.rs",
    "src/rig/skeleton.rs",
    "src/rig/tube.rs",
    "src/lod/qem",
    "src/lod/chain.rs",
    "src/lod/metrics.rs",
    "src/walk/steer.rs",
    "src/roam/astar.rs",
    "src/roam/follow.rs",
    "src/roam/grid.rs",
    "src/roam/hierarchy.rs",
    "src/roam/movingai.rs",
    "src/roam/navgrid.rs",
    "src/roam/route.rs",
    "src/roam/smoothing.rs",
    "src/roam/table.rs",
    "src/texturing/bspline.rs",
    "src/texturing/content.rs",
    "src/texturing/lathe.rs",
    "src/texturing/mesh_data.rs",
    "src/texturing/projection.rs",
    "src/texturing/projective_uv.rs",
    "src/texturing/terrain.rs",
    "src/texturing/textures.rs",
];

fn rust_files(path: &Path) -> Vec<PathBuf> {
    if path.is_file() {
        return vec![path.to_path_buf()];
    }
    let mut out = Vec::new();
    for entry in std::fs::read_dir(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())) {
        let p = entry.unwrap().path();
        if p.is_dir() {
            out.extend(rust_files(&p));
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
    out
}

#[test]
fn pure_kernels_do_not_use_bevy() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut checked = 0;
    for pure in PURE {
        for file in rust_files(&root.join(pure)) {
            let text = std::fs::read_to_string(&file).unwrap();
            for (n, line) in text.lines().enumerate() {
                let code = line.replace("bevy_walkthrough", "");
                assert!(
                    !code.contains("bevy"),
                    "{}:{}: a pure kernel mentions Bevy: {line}",
                    file.display(),
                    n + 1
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 12, "found only {checked} pure files");
}
