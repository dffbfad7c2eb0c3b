//! The claims table of `docs/testing.md` names only tests that exist: every `module::test` in
//! its test column is a `fn test` in `tests/gpu/<module>.rs` (or `common/<module>.rs`), and
//! every `name` after a named file (`examples/x.rs`: `name`, …) is a `fn name` in that file.

use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The backticked names in `cell`.
fn backticked(cell: &str) -> Vec<&str> {
    cell.split('`').skip(1).step_by(2).collect()
}

fn defines(file: &Path, test: &str) -> bool {
    std::fs::read_to_string(file).is_ok_and(|text| text.contains(&format!("fn {test}(")))
}

#[test]
fn every_test_the_claims_table_names_exists() {
    let table = std::fs::read_to_string(repo().join("docs/testing.md")).expect("docs/testing.md");
    let gpu = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/gpu");
    let mut named = 0;
    let mut missing = Vec::new();
    for row in table
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| promise"))
    {
        let Some(cell) = row.split(" | ").nth(1) else {
            continue;
        };
        let names = backticked(cell);
        // A cell that starts with a file names that file's tests after it.
        let file = names.first().filter(|n| n.ends_with(".rs")).map(|f| {
            let under_lamina = Path::new(env!("CARGO_MANIFEST_DIR")).join(f);
            if under_lamina.exists() {
                under_lamina
            } else {
                repo().join(f)
            }
        });
        for name in names.iter().skip(usize::from(file.is_some())) {
            named += 1;
            let found = match (&file, name.split_once("::")) {
                (Some(file), _) => defines(file, name),
                (None, Some((module, rest))) => {
                    let test = rest.rsplit("::").next().unwrap_or(rest);
                    let module_file = module.replace("::", "/");
                    defines(&gpu.join(format!("{module_file}.rs")), test)
                        || defines(
                            &gpu.join(format!(
                                "{module}/{}.rs",
                                rest.split("::").next().unwrap_or("")
                            )),
                            test,
                        )
                        || defines(&gpu.join(format!("{module}/mod.rs")), test)
                }
                (None, None) => true, // not a test name (e.g. a formula)
            };
            if !found {
                missing.push(format!("{name} ({row:.60}…)"));
            }
        }
    }
    assert!(
        named >= 20,
        "only {named} test names found: has the table's format changed?"
    );
    assert!(
        missing.is_empty(),
        "docs/testing.md names tests that do not exist: {missing:#?}"
    );
}
