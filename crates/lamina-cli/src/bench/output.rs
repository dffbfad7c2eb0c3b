//! Where a transparency run's results go: the tables to stdout, `--json`, `--chart`, and the
//! heat maps' file names.

use super::args::{is_png, BenchArgs};
use super::chart;
use super::measure::RunConfig;
use super::report::{self, AdapterJson, BenchJson, ResultJson, SceneJson, SceneRun};
use anyhow::{Context as _, Result};
use std::path::{Path, PathBuf};

/// Prints the tables, then writes the JSON and the chart the arguments ask for.
pub fn write(
    args: &BenchArgs,
    adapter: &AdapterJson,
    config: &RunConfig,
    show_sort: bool,
    runs: &[SceneRun],
) -> Result<()> {
    let timing = report::timing(runs);
    print!(
        "{}",
        report::text(
            adapter,
            config,
            timing,
            runs,
            args.sweep.is_some(),
            show_sort
        )
    );
    if let Some(path) = &args.json {
        write_json(path, args, adapter, timing, runs)?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &args.chart {
        if args.sweep.is_some() {
            chart::sweep_chart(path, adapter, runs)?;
        } else {
            chart::bar_chart(path, adapter, runs)?;
        }
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

/// Writes the whole run as JSON (schema in `docs/bench.md`).
fn write_json(
    path: &Path,
    args: &BenchArgs,
    adapter: &AdapterJson,
    timing: &'static str,
    runs: &[SceneRun],
) -> Result<()> {
    let json = BenchJson {
        lamina_version: env!("CARGO_PKG_VERSION"),
        adapter: adapter.clone(),
        width: args.width,
        height: args.height,
        frames: args.frames,
        warmup: args.warmup,
        max_layers: args.max_layers,
        msaa: args.msaa,
        timing,
        timing_note: format!(
            "timings from {}; on a CPU implementation such as lavapipe these are CPU times",
            adapter.name
        ),
        sweep: args.sweep.map(|_| "layers"),
        scenes: runs.iter().map(SceneJson::new).collect(),
        results: runs
            .iter()
            .flat_map(|s| {
                s.rows.iter().map(move |r| ResultJson::new(s, r)).chain(
                    s.alloc_rows
                        .iter()
                        .map(move |(a, r)| ResultJson::with_alloc(s, *a, r)),
                )
            })
            .collect(),
    };
    let text = serde_json::to_string_pretty(&json).context("serialising the results")?;
    std::fs::write(path, text + "\n").with_context(|| format!("writing {}", path.display()))
}

/// Where the heat map of scene `label` goes (see `--heatmap`).
pub fn heatmap_path(arg: &Path, label: &str, scene_count: usize) -> PathBuf {
    if is_png(arg) {
        if scene_count == 1 {
            return arg.to_owned();
        }
        let stem = arg
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("heatmap");
        return arg.with_file_name(format!("{stem}-{}.png", slug(label)));
    }
    arg.join(format!("heatmap-{}.png", slug(label)))
}

/// A file-name-safe form of a scene label.
fn slug(label: &str) -> String {
    label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heat_map_paths() {
        let p = heatmap_path(Path::new("out/h.png"), "teapot", 1);
        assert_eq!(p, PathBuf::from("out/h.png"));
        let p = heatmap_path(Path::new("out/h.png"), "N=4", 2);
        assert_eq!(p, PathBuf::from("out/h-N-4.png"));
        let p = heatmap_path(Path::new("maps"), "dragon", 2);
        assert_eq!(p, PathBuf::from("maps/heatmap-dragon.png"));
    }

    #[test]
    fn slugs() {
        assert_eq!(slug("a b/c"), "a-b-c");
    }
}
