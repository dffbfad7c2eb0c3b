//! Running the `lamina` binary from the CLI tests.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

/// Runs `lamina` with `args` and waits for it.
pub fn lamina(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lamina"))
        .args(args)
        .output()
        .expect("run lamina")
}

/// The run's standard output, as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The run's standard error, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts that `lamina args` exits non-zero, says `needle` on stderr, and does not panic.
pub fn assert_fails_with(args: &[&str], needle: &str) {
    let o = lamina(args);
    let err = stderr(&o);
    assert!(!o.status.success(), "{args:?} succeeded");
    assert!(err.contains(needle), "{args:?}: '{needle}' not in:\n{err}");
    assert!(!err.contains("panicked"), "{args:?} panicked:\n{err}");
}

/// The JSON file at `path`, parsed.
pub fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).expect("the JSON file exists");
    serde_json::from_str(&text).expect("the JSON parses")
}

/// Runs `lamina bench` with `args` and then `--width 32 --height 24 --frames 1 --warmup 0
/// --json <dir>/bench.json`, asserts that it succeeded, and returns the run and its JSON.
pub fn tiny_bench(dir: &Path, args: &[&str]) -> (Output, serde_json::Value) {
    let json_path = dir.join("bench.json");
    let mut all = vec!["bench"];
    all.extend_from_slice(args);
    all.extend([
        "--width",
        "32",
        "--height",
        "24",
        "--frames",
        "1",
        "--warmup",
        "0",
        "--json",
        json_path.to_str().expect("utf-8 path"),
    ]);
    let o = lamina(&all);
    assert!(o.status.success(), "{all:?}: {}", stderr(&o));
    let json = read_json(&json_path);
    (o, json)
}
