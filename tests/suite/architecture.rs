//! Checks the layout rules of `docs/ARCHITECTURE.md`:
//! * every concern is a folder `src/<concern>/` with a `mod.rs`; a Bevy plugin lives in its
//!   `plugin.rs` (or files under the concern), never in `core/`;
//! * no file under any `core/` names Bevy, so kernels stay testable, fuzzable and
//!   benchmarkable on their own;
//! * a kernel uses only its own concern's kernel and the kernels [`KERNEL_DEPENDS`] allows, by
//!   `crate::<concern>::core::` paths, so kernel dependencies go one way;
//! * no file under `src/` passes 800 lines.

use std::path::{Path, PathBuf};

/// The kernels each concern's kernel may use besides its own: one way, from the shared mesh
/// core up. A new concern with a `core/` must be listed.
const KERNEL_DEPENDS: &[(&str, &[&str])] = &[
    ("mesh", &[]),
    ("gis", &["mesh"]),
    ("lod", &["mesh"]),
    ("texturing", &["mesh"]),
    ("scene", &["mesh"]),
    ("rig", &["mesh"]),
    ("roam", &[]),
    ("walk", &[]),
    ("film", &[]),
    ("tiles", &["mesh", "gis", "lod"]),
];

const MAX_LINES: usize = 800;

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn rust_files(path: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())) {
        let p = entry.unwrap().path();
        if p.is_dir() {
            out.extend(rust_files(&p));
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
    out.sort();
    out
}

fn concerns() -> Vec<(String, PathBuf)> {
    let mut out: Vec<_> = std::fs::read_dir(src())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), p))
        .collect();
    out.sort();
    out
}

/// Code without `//` comments, so docs may name Bevy.
fn code_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(n, l)| (n + 1, l.split("//").next().unwrap_or("")))
}

/// The module path of a file under `src/<concern>/core/`, from the concern down.
fn module_path(file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src()).unwrap();
    let mut parts: Vec<String> = rel
        .iter()
        .map(|s| s.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts
}

#[test]
fn every_concern_is_a_folder_with_its_plugin_in_plugin_rs() {
    let mut plugins = 0;
    for (name, dir) in concerns() {
        assert!(dir.join("mod.rs").is_file(), "src/{name}/ has no mod.rs");
        for file in rust_files(&dir) {
            let text = std::fs::read_to_string(&file).unwrap();
            if text.contains("impl Plugin for") {
                let rel = file.strip_prefix(&dir).unwrap();
                assert!(
                    !rel.starts_with("core"),
                    "{}: a plugin in the kernel",
                    file.display()
                );
                assert!(
                    rel.ends_with("plugin.rs") || rel.components().count() > 1,
                    "{}: a plugin outside plugin.rs (or a file under the concern)",
                    file.display()
                );
                plugins += 1;
            }
        }
    }
    assert!(plugins >= 7, "found only {plugins} plugins");
}

#[test]
fn kernels_do_not_use_bevy() {
    let mut checked = 0;
    for (name, dir) in concerns() {
        let core = dir.join("core");
        if !core.is_dir() {
            continue;
        }
        assert!(
            KERNEL_DEPENDS.iter().any(|(c, _)| *c == name),
            "src/{name}/core/ is not listed in KERNEL_DEPENDS"
        );
        for file in rust_files(&core) {
            let text = std::fs::read_to_string(&file).unwrap();
            for (n, line) in code_lines(&text) {
                let code = line.replace("bevy_walkthrough", "");
                assert!(
                    !code.contains("bevy"),
                    "{}:{n}: a kernel names Bevy: {line}",
                    file.display()
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 60, "found only {checked} kernel files");
}

#[test]
fn kernel_dependencies_go_one_way() {
    for (name, allowed) in KERNEL_DEPENDS {
        let core = src().join(name).join("core");
        assert!(
            core.is_dir(),
            "KERNEL_DEPENDS lists {name}, which has no core/"
        );
        for file in rust_files(&core) {
            let text = std::fs::read_to_string(&file).unwrap();
            let mut depth = module_path(&file).len();
            for (n, line) in code_lines(&text) {
                // An inline `mod tests {` (at the end of a file) is one level deeper.
                let words: Vec<&str> = line.split_whitespace().collect();
                if words.len() == 3 && words[0] == "mod" && words[2] == "{" {
                    depth += 1;
                }
                let at = format!("{}:{n}", file.display());
                for (i, _) in line.match_indices("crate::") {
                    if line[..i].ends_with("bevy_walkthrough::") || line[..i].ends_with('$') {
                        continue;
                    }
                    let path: Vec<&str> = line[i + 7..]
                        .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                        .next()
                        .unwrap()
                        .split("::")
                        .collect();
                    let concern = path[0];
                    assert!(
                        path.get(1) == Some(&"core"),
                        "{at}: a kernel reaches outside the kernels: {line}"
                    );
                    assert!(
                        concern == *name || allowed.contains(&concern),
                        "{at}: the {name} kernel may not use the {concern} kernel"
                    );
                }
                // `super::` chains must stay inside this concern's core/.
                let longest = line
                    .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                    .map(|w| w.matches("super::").count())
                    .max()
                    .unwrap_or(0);
                assert!(
                    longest + 2 <= depth,
                    "{at}: `super::` leaves core/ ({longest} levels up from depth {depth})"
                );
            }
        }
    }
}

#[test]
fn no_source_file_passes_800_lines() {
    let long: Vec<String> = rust_files(&src())
        .into_iter()
        .filter_map(|f| {
            let lines = std::fs::read_to_string(&f).unwrap().lines().count();
            (lines > MAX_LINES).then(|| format!("{} ({lines})", f.display()))
        })
        .collect();
    assert!(long.is_empty(), "files over {MAX_LINES} lines: {long:?}");
}

#[test]
fn the_architecture_document_exists_and_names_every_concern() {
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/ARCHITECTURE.md");
    let text = std::fs::read_to_string(&doc).expect("docs/ARCHITECTURE.md");
    for (name, _) in concerns() {
        assert!(
            text.contains(&format!("src/{name}/")),
            "docs/ARCHITECTURE.md does not describe src/{name}/"
        );
    }
}
