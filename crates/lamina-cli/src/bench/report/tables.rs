//! The tables across scenes: frame time, error, resolve time per sort, and linked-list's node
//! allocations.

use crate::bench::measure::Outcome;
use crate::bench::report::format::{ms, rate};
use crate::bench::report::json::AdapterJson;
use crate::bench::report::rows::{resolve_pass, row_keys, store_rate, Row, RowKey, SceneRun};
use lamina::{Alloc, SortMethod, TechniqueKind};
use std::fmt::Write as _;

/// The header and alignment lines of a table with a column per scene after `first`.
fn scene_columns(s: &mut String, first: &str, scenes: &[SceneRun]) {
    let _ = write!(s, "| {first} |");
    for scene in scenes {
        let _ = write!(s, " {} |", scene.label);
    }
    let _ = write!(s, "\n|:--|");
    for _ in scenes {
        let _ = write!(s, "--:|");
    }
    s.push('\n');
}

/// A line per row key of `scenes` with a cell per scene: `cell` of the key's row there
/// (`None` where that scene has no such row).
fn key_lines(s: &mut String, scenes: &[SceneRun], cell: impl Fn(Option<&Row>) -> String) {
    for (key, label) in row_keys(scenes) {
        let _ = write!(s, "| {label} |");
        for scene in scenes {
            let row = scene.rows.iter().find(|r| r.key() == key);
            let _ = write!(s, " {} |", cell(row));
        }
        s.push('\n');
    }
}

/// The paper-shaped table: techniques as rows, scenes as columns, `ms (fps)` per cell.
pub fn summary_table(adapter: &AdapterJson, scenes: &[SceneRun], title: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "### {title} — {} ({})\n", adapter.name, adapter.backend);
    scene_columns(&mut s, "technique", scenes);
    key_lines(&mut s, scenes, |row| match row.map(|r| &r.outcome) {
        Some(Outcome::Ran(t)) => format!("{} ({:.0})", ms(t.median_ms), 1000.0 / t.median_ms),
        Some(Outcome::Unsupported(_)) => "unsupported".into(),
        Some(Outcome::Failed(_)) => "failed".into(),
        None => "–".into(),
    });
    s
}

/// The error of each technique against linked-list per scene (the sweep's second table).
pub fn error_table(adapter: &AdapterJson, scenes: &[SceneRun]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "### Largest channel error against linked-list (0–255) — {}\n",
        adapter.name
    );
    scene_columns(&mut s, "technique", scenes);
    key_lines(&mut s, scenes, |row| {
        row.and_then(|r| r.error)
            .map_or_else(|| "–".to_string(), |e| e.max_abs.to_string())
    });
    s
}

/// Linked-list's node allocations side by side, one row per scene and allocation: store-pass
/// time, fragments stored, fragments stored per second of store pass and its ratio to atomic,
/// dropped fragments and the error against the atomic reference. `None` when the run measured
/// no allocation but atomic.
pub fn alloc_table(adapter: &AdapterJson, scenes: &[SceneRun]) -> Option<String> {
    if scenes.iter().all(|s| s.alloc_rows.is_empty()) {
        return None;
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "### Linked-list node allocation: fragments stored per second of store pass — {} ({})\n",
        adapter.name, adapter.backend
    );
    s.push_str(
        "| scene | alloc | store ms | fragments | fragments/s | vs atomic | dropped | max err | frame ms |\n",
    );
    s.push_str("|:--|:--|--:|--:|--:|--:|--:|--:|--:|\n");
    for scene in scenes {
        // The atomic row: linked-list with the default sort.
        let atomic = scene
            .rows
            .iter()
            .find(|r| {
                r.technique == TechniqueKind::LinkedList
                    && r.sort.unwrap_or_default() == SortMethod::default()
            })
            .map(|r| (Alloc::Atomic, r));
        let atomic_rate = atomic
            .and_then(|(_, r)| r.timed())
            .and_then(store_rate)
            .map(|(_, rate)| rate);
        let rows = atomic
            .into_iter()
            .chain(scene.alloc_rows.iter().map(|(a, r)| (*a, r)));
        for (alloc, row) in rows {
            let Some(t) = row.timed() else {
                let why = row.not_run().unwrap_or_default();
                let _ = writeln!(s, "| {} | {alloc} | {why} | | | | | | |", scene.label);
                continue;
            };
            let store = store_rate(t);
            let dash = || "–".to_string();
            let _ = writeln!(
                s,
                "| {} | {alloc} | {} | {} | {} | {} | {} | {} | {} |",
                scene.label,
                store.map_or_else(dash, |(ms_, _)| ms(ms_)),
                t.stats.fragments_stored,
                store.map_or_else(dash, |(_, r)| rate(r)),
                match (store, atomic_rate) {
                    (Some((_, r)), Some(a)) if a > 0.0 => format!("{:.2}×", r / a),
                    _ => dash(),
                },
                t.stats.fragments_dropped,
                row.error.map_or_else(dash, |e| e.max_abs.to_string()),
                ms(t.median_ms),
            );
        }
    }
    Some(s)
}

/// Resolve-pass time per sort against the scenes (the layer counts of a sweep): a row per
/// sorting technique and sort, then, per technique, each other sort's time over the first
/// sort's. `None` when no row has a timed resolve pass.
pub fn resolve_table(adapter: &AdapterJson, scenes: &[SceneRun], title: &str) -> Option<String> {
    let keys: Vec<(RowKey, String)> = row_keys(scenes)
        .into_iter()
        .filter(|((t, sort), _)| sort.is_some() && resolve_pass(*t).is_some())
        .collect();
    let time = |scene: &SceneRun, key: RowKey| {
        scene
            .rows
            .iter()
            .find(|r| r.key() == key)
            .and_then(Row::resolve_ms)
    };
    if !scenes
        .iter()
        .any(|scene| keys.iter().any(|(k, _)| time(scene, *k).is_some()))
    {
        return None;
    }
    let mut s = String::new();
    let _ = writeln!(s, "### {title} — {} ({})\n", adapter.name, adapter.backend);
    scene_columns(&mut s, "resolve", scenes);
    let cell = |x: Option<f64>, f: &dyn Fn(f64) -> String| x.map_or_else(|| "–".into(), f);
    for (key, label) in &keys {
        let _ = write!(s, "| {label} |");
        for scene in scenes {
            let _ = write!(s, " {} |", cell(time(scene, *key), &ms));
        }
        s.push('\n');
    }
    for (key, _) in &keys {
        // The first sort of each technique is the baseline of its ratios.
        let Some((base, _)) = keys.iter().find(|(k, _)| k.0 == key.0) else {
            continue;
        };
        if base == key {
            continue;
        }
        let (Some(sort), Some(base_sort)) = (key.1, base.1) else {
            continue;
        };
        let _ = write!(s, "| {} {sort} / {base_sort} |", key.0);
        for scene in scenes {
            let ratio = match (time(scene, *key), time(scene, *base)) {
                (Some(a), Some(b)) if b > 0.0 => Some(a / b),
                _ => None,
            };
            let _ = write!(s, " {} |", cell(ratio, &|r| format!("{r:.2}×")));
        }
        s.push('\n');
    }
    Some(s)
}
