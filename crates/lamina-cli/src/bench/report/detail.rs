//! Per-scene detail: every measured quantity of each technique, then its time per pass.

use crate::bench::report::format::ms;
use crate::bench::report::json::AdapterJson;
use crate::bench::report::rows::{mean_list, Row, SceneRun};
use std::fmt::Write as _;

/// Per-scene detail: one row per technique with every measured quantity, then the pass times.
pub fn detail_table(adapter: &AdapterJson, scene: &SceneRun) -> String {
    let mut s = String::new();
    heading(&mut s, adapter, scene);
    s.push_str("\n\n");
    s.push_str(
        "| technique | median ms | p95 ms | geometry passes | fragments | mean list | max list | memory MiB | dropped | over limit | max err | rmse | % off | ratio |\n",
    );
    s.push_str("|:--|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n");
    let covered = scene
        .reference
        .as_ref()
        .ok()
        .map(|r| r.complexity.covered_pixels);
    for row in &scene.rows {
        let Some(t) = row.timed() else {
            let why = row.not_run().unwrap_or_default();
            let _ = writeln!(s, "| {} | {why} | | | | | | | | | | | | |", row.label());
            continue;
        };
        let st = &t.stats;
        let stores = st.capacity > 0 || st.fragments_stored > 0;
        let dash = || "–".to_string();
        let (max_err, rmse, off) = match row.error {
            Some(e) => (
                e.max_abs.to_string(),
                format!("{:.3}", e.rmse),
                format!("{:.2}", e.pct_pixels_off),
            ),
            None => (dash(), dash(), dash()),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {:.2} | {} | {} | {} | {} | {} | {} |",
            row.label(),
            ms(t.median_ms),
            ms(t.p95_ms),
            t.stats.geometry_passes,
            if stores {
                st.fragments_stored.to_string()
            } else {
                dash()
            },
            mean_list(t, covered).map_or_else(dash, |m| format!("{m:.2}")),
            if stores {
                st.max_list_length.to_string()
            } else {
                dash()
            },
            st.memory_bytes as f64 / (1024.0 * 1024.0),
            st.fragments_dropped,
            st.pixels_over_limit,
            max_err,
            rmse,
            off,
            row.ratio.map_or_else(dash, |r| format!("{r:.2}")),
        );
    }
    pass_breakdown(&mut s, &scene.rows);
    s
}

/// The median time of each pass of every row that ran, a line per row.
fn pass_breakdown(s: &mut String, rows: &[Row]) {
    let timed: Vec<&Row> = rows.iter().filter(|r| r.timed().is_some()).collect();
    if !timed.is_empty() {
        s.push_str("\nmedian ms per pass:\n");
        for row in timed {
            let Some(t) = row.timed() else { continue };
            let passes: Vec<String> = t
                .passes
                .iter()
                .map(|(label, m)| format!("{label} {}", ms(*m)))
                .collect();
            let _ = writeln!(
                s,
                "- {}: {}",
                row.label(),
                if passes.is_empty() {
                    "(no timestamp queries)".into()
                } else {
                    passes.join(" · ")
                }
            );
        }
    }
}

/// The scene's heading: its coverage and depth complexity and the node pool, or why there is
/// no reference.
fn heading(s: &mut String, adapter: &AdapterJson, scene: &SceneRun) {
    let _ = write!(s, "#### {} — {}", scene.label, adapter.name);
    match &scene.reference {
        Ok(r) => {
            let _ = write!(
                s,
                ": {} covered pixels, depth complexity mean {:.2}, max {}",
                r.complexity.covered_pixels, r.complexity.mean, r.complexity.max
            );
            if let Some(pool) = r.pool_fragments {
                let _ = write!(s, "; node pool {pool} fragments");
            }
        }
        Err(why) => {
            let _ = write!(s, ": no linked-list reference ({why})");
        }
    }
}
