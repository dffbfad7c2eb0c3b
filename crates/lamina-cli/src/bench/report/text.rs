//! The text report on stdout: the header lines, then the tables a run calls for.

use crate::bench::measure::RunConfig;
use crate::bench::report::json::{timing_name, AdapterJson};
use crate::bench::report::rows::{Row, SceneRun};
use crate::bench::report::{detail, tables};
use std::fmt::Write as _;

/// The lines above every table: which adapter, and what its times are.
pub fn header(adapter: &AdapterJson, timing: &str, config: &RunConfig) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "adapter: {} (backend {}, device type {}, driver {})",
        adapter.name, adapter.backend, adapter.device_type, adapter.driver
    );
    let _ = writeln!(
        s,
        "timings from {}; on a CPU implementation such as lavapipe these are CPU times",
        adapter.name
    );
    if adapter.is_cpu() {
        let _ = writeln!(
            s,
            "note: this adapter is a CPU implementation: compare ratios only, not absolute times"
        );
    }
    let _ = writeln!(
        s,
        "{}×{}{}, median of {} frames after {} warm-up frames; timing: {}",
        config.width,
        config.height,
        if config.msaa > 1 {
            format!(" with {}× MSAA", config.msaa)
        } else {
            String::new()
        },
        config.frames,
        config.warmup,
        if timing == "gpu-timestamps" {
            "GPU timestamp queries, summed over each frame's timed passes"
        } else {
            "wall-clock time of each render() call incl. readback (the adapter has no TIMESTAMP_QUERY)"
        }
    );
    s
}

/// The timing every timed row used: `"gpu-timestamps"` when all of them had timestamp queries,
/// else `"wall-clock"`.
pub fn timing(runs: &[SceneRun]) -> &'static str {
    let mut timed = runs
        .iter()
        .flat_map(|s| &s.rows)
        .filter_map(Row::timed)
        .peekable();
    let gpu_timestamps = timed.peek().is_some() && timed.all(|t| t.gpu_timestamps);
    timing_name(gpu_timestamps)
}

/// The whole report: the header, then for a sweep the frame-time, error and resolve tables
/// against the layer count, else the frame-time table, a detail table per scene and (when
/// the run compares sorts) the resolve table; last the allocation table, if any.
pub fn text(
    adapter: &AdapterJson,
    config: &RunConfig,
    timing: &str,
    runs: &[SceneRun],
    sweep: bool,
    show_sort: bool,
) -> String {
    let mut out = header(adapter, timing, config);
    let mut add = |table: String| {
        out.push('\n');
        out.push_str(&table);
    };
    if sweep {
        add(tables::summary_table(
            adapter,
            runs,
            "Median frame time against screen-covering layers, ms (fps)",
        ));
        add(tables::error_table(adapter, runs));
        if let Some(table) = tables::resolve_table(
            adapter,
            runs,
            "Median resolve-pass time against screen-covering layers, ms",
        ) {
            add(table);
        }
    } else {
        add(tables::summary_table(
            adapter,
            runs,
            "Median frame time, ms (fps)",
        ));
        for scene in runs {
            add(detail::detail_table(adapter, scene));
        }
        if show_sort {
            if let Some(table) =
                tables::resolve_table(adapter, runs, "Median resolve-pass time, ms")
            {
                add(table);
            }
        }
    }
    if let Some(table) = tables::alloc_table(adapter, runs) {
        add(table);
    }
    out
}
