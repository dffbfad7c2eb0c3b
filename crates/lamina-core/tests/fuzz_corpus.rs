//! Replays the fuzz corpus (`fuzz/corpus/<target>/`) and every input the fuzzers ever crashed on
//! (`fuzz/regressions/<target>/`) through the same entry points the `cargo fuzz` targets call
//! ([`lamina_core::scene::fuzzing`]), on stable Rust, so `cargo test` checks that none of them
//! panics. Seeds named `ok-*` must load and seeds named `bad-*` must be refused with an error;
//! other files (inputs the fuzzer found) must only not panic.

use lamina_core::scene::fuzzing;
use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A fuzz target's entry point.
type Target = fn(&[u8]) -> lamina_core::Result<usize>;

/// Every fuzz target, by the name of its folder.
const TARGETS: &[(&str, Target)] = &[
    ("obj", fuzzing::obj),
    ("gltf", fuzzing::gltf),
    ("glb", fuzzing::glb),
    ("scene_toml", fuzzing::scene_toml),
];

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

/// The files of `dir`, sorted, skipping dot files. A folder that does not exist is a failure:
/// every target must have its corpus and regressions folders (an empty one keeps a README).
fn files(dir: &Path) -> Vec<PathBuf> {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (every fuzz target needs this folder)",
            dir.display()
        )
    });
    let mut out: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .filter(|p| {
            !p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with('.'))
        })
        .collect();
    out.sort();
    out
}

/// Runs every file of `dir` through `target`; returns how many ran and what went wrong.
fn replay(dir: &Path, target: Target) -> (usize, Vec<String>) {
    let mut problems = Vec::new();
    let list: Vec<PathBuf> = files(dir)
        .into_iter()
        .filter(|p| p.file_name().is_some_and(|n| n != "README.md"))
        .collect();
    for path in &list {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) => {
                problems.push(format!("{}: cannot read: {e}", path.display()));
                continue;
            }
        };
        let start = Instant::now();
        let outcome = panic::catch_unwind(AssertUnwindSafe(|| target(&bytes)));
        let took = start.elapsed();
        match outcome {
            Err(_) => problems.push(format!("{}: PANICKED", path.display())),
            Ok(Err(e)) if name.starts_with("ok-") => {
                problems.push(format!("{}: expected to load, got: {e}", path.display()))
            }
            Ok(Ok(triangles)) if name.starts_with("bad-") => problems.push(format!(
                "{}: expected an error, loaded {triangles} triangles",
                path.display()
            )),
            Ok(_) => {}
        }
        // Generous (debug build, shared CI machine): anything this slow is a denial of service.
        if took.as_secs() >= 20 {
            problems.push(format!("{}: took {took:?}", path.display()));
        }
    }
    (list.len(), problems)
}

#[test]
fn every_corpus_file_loads_or_errors_without_panicking() {
    let mut problems = Vec::new();
    for &(name, target) in TARGETS {
        let dir = fuzz_dir().join("corpus").join(name);
        let (count, mut found) = replay(&dir, target);
        if count < 5 {
            problems.push(format!(
                "{}: only {count} seed files (expected at least 5)",
                dir.display()
            ));
        }
        let ok = files(&dir)
            .iter()
            .filter(|p| {
                p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("ok-"))
            })
            .count();
        if ok == 0 {
            problems.push(format!("{}: no ok-* seed", dir.display()));
        }
        problems.append(&mut found);
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn every_regression_input_is_handled_without_panicking() {
    let mut problems = Vec::new();
    for &(name, target) in TARGETS {
        let (count, mut found) = replay(&fuzz_dir().join("regressions").join(name), target);
        // Each target's count, so a folder that lost its files shows here.
        eprintln!("fuzz/regressions/{name}: {count} input(s) replayed");
        problems.append(&mut found);
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Every target has both folders, and the targets here are the fuzz crate's targets.
#[test]
fn every_fuzz_target_has_its_corpus_and_regressions_folders() {
    let targets: Vec<String> = files(&fuzz_dir().join("fuzz_targets"))
        .iter()
        .filter_map(|p| Some(p.file_stem()?.to_string_lossy().into_owned()))
        .collect();
    let mut named: Vec<String> = TARGETS.iter().map(|(n, _)| (*n).to_owned()).collect();
    named.sort();
    let mut targets_sorted = targets.clone();
    targets_sorted.sort();
    assert_eq!(
        named, targets_sorted,
        "fuzz/fuzz_targets and TARGETS differ"
    );
    for name in &targets {
        for kind in ["corpus", "regressions"] {
            let dir = fuzz_dir().join(kind).join(name);
            assert!(dir.is_dir(), "{} is missing", dir.display());
        }
    }
}
