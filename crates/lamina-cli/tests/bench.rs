//! `lamina bench` as a user runs it, at tiny sizes: the tables, the JSON, the chart and the heat
//! maps it promises, the sweep, and clear errors for bad input. Timings are never asserted.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

mod common;

use common::{assert_fails_with, lamina, read_json, stderr, stdout, tiny_bench};

const TECHNIQUES: [&str; 7] = [
    "linked-list",
    "precalc",
    "depth-peeling",
    "dual-depth-peeling",
    "bucket-depth-peeling",
    "weighted-blended",
    "unsorted",
];

/// One bench run over two scenes and every technique, shared by the tests below.
struct Run {
    _dir: tempfile::TempDir,
    output: Output,
    json: PathBuf,
    chart: PathBuf,
    heatmaps: PathBuf,
}

fn run() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempfile::tempdir().expect("tempdir");
        let json = dir.path().join("out.json");
        let chart = dir.path().join("chart.png");
        let heatmaps = dir.path().join("heat");
        let output = lamina(&[
            "bench",
            "--scene",
            "quads",
            "--scene",
            "teapot",
            "--techniques",
            "all",
            "--width",
            "48",
            "--height",
            "32",
            "--frames",
            "2",
            "--warmup",
            "1",
            "--json",
            json.to_str().expect("utf-8 path"),
            "--chart",
            chart.to_str().expect("utf-8 path"),
            "--heatmap",
            heatmaps.to_str().expect("utf-8 path"),
        ]);
        assert!(
            output.status.success(),
            "bench failed:\n{}",
            stderr(&output)
        );
        Run {
            _dir: dir,
            output,
            json,
            chart,
            heatmaps,
        }
    })
}

fn json() -> serde_json::Value {
    read_json(&run().json)
}

fn result<'a>(json: &'a serde_json::Value, scene: &str, technique: &str) -> &'a serde_json::Value {
    json["results"]
        .as_array()
        .expect("results is an array")
        .iter()
        .find(|r| r["scene"] == scene && r["technique"] == technique)
        .unwrap_or_else(|| panic!("no result for {scene} × {technique}"))
}

fn png_size(path: &Path) -> (u32, u32) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("a valid PNG");
    let info = reader.info();
    (info.width, info.height)
}

#[test]
fn the_table_names_the_adapter_and_has_a_row_per_technique() {
    let text = stdout(&run().output);
    assert!(text.contains("adapter: "), "{text}");
    assert!(
        text.contains("on a CPU implementation such as lavapipe these are CPU times"),
        "{text}"
    );
    assert!(text.contains("| technique | quads | teapot |"), "{text}");
    for technique in TECHNIQUES {
        assert!(
            text.contains(&format!("| {technique} |")),
            "no {technique} row in:\n{text}"
        );
    }
    let ll = text
        .lines()
        .find(|l| l.starts_with("| linked-list |"))
        .expect("a linked-list row");
    assert!(ll.contains(" ms") || ll.contains('('), "{ll}");
    for needle in [
        "#### quads",
        "#### teapot",
        "max err",
        "median ms per pass:",
    ] {
        assert!(text.contains(needle), "'{needle}' missing from:\n{text}");
    }
    // The progress bar and notes go to stderr, never into the table.
    assert!(!text.contains("frames  "), "{text}");
}

#[test]
fn the_json_has_the_schema_and_one_result_per_scene_and_technique() {
    let json = json();
    for key in ["adapter", "width", "height", "timing", "results", "scenes"] {
        assert!(json.get(key).is_some(), "no '{key}' in {json}");
    }
    for key in ["name", "backend", "driver"] {
        assert!(json["adapter"][key].is_string(), "adapter.{key}: {json}");
    }
    assert_eq!(json["width"], 48);
    assert_eq!(json["height"], 32);
    assert!(
        json["timing"] == "gpu-timestamps" || json["timing"] == "wall-clock",
        "{}",
        json["timing"]
    );
    let results = json["results"].as_array().expect("an array");
    assert_eq!(results.len(), 2 * TECHNIQUES.len());
    for scene in ["quads", "teapot"] {
        for technique in TECHNIQUES {
            let r = result(&json, scene, technique);
            for key in [
                "supported",
                "median_ms",
                "p95_ms",
                "passes",
                "fragments",
                "max_list",
                "mean_list",
                "memory_bytes",
                "overflow",
                "error",
                "ratio_to_linked_list",
            ] {
                assert!(
                    r.get(key).is_some(),
                    "{scene} × {technique}: no '{key}' in {r}"
                );
            }
            if r["supported"] == true {
                assert!(r["median_ms"].as_f64().is_some_and(|m| m >= 0.0), "{r}");
                assert!(r["passes"].is_object(), "{r}");
                assert!(r["overflow"]["fragments_dropped"].is_u64(), "{r}");
            } else {
                assert!(r["reason"].is_string(), "an unsupported row says why: {r}");
            }
        }
    }
}

#[test]
fn linked_list_is_its_own_reference_and_unsorted_is_wrong_on_quads() {
    let json = json();
    for scene in ["quads", "teapot"] {
        let ll = result(&json, scene, "linked-list");
        assert_eq!(ll["supported"], true, "{ll}");
        assert_eq!(ll["error"]["max_abs"], 0, "{ll}");
        assert_eq!(ll["error"]["rmse"], 0.0, "{ll}");
        assert_eq!(ll["ratio_to_linked_list"], 1.0, "{ll}");
        assert_eq!(ll["overflow"]["fragments_dropped"], 0, "{ll}");
    }
    // quads: 8 screen-covering layers, every pixel holds all of them.
    let ll = result(&json, "quads", "linked-list");
    assert_eq!(ll["fragments"], 48 * 32 * 8, "{ll}");
    assert_eq!(ll["max_list"], 8, "{ll}");
    assert_eq!(ll["mean_list"], 8.0, "{ll}");
    let quads = &json["scenes"][0];
    assert_eq!(quads["depth_complexity"]["max"], 8, "{quads}");
    assert_eq!(
        quads["depth_complexity"]["covered_pixels"],
        48 * 32,
        "{quads}"
    );
    let unsorted = result(&json, "quads", "unsorted");
    assert_eq!(unsorted["supported"], true, "{unsorted}");
    assert!(
        unsorted["error"]["max_abs"].as_u64().is_some_and(|e| e > 0),
        "unsorted blending of shuffled layers must differ from the exact result: {unsorted}"
    );
    assert!(
        unsorted["ratio_to_linked_list"].as_f64().is_some(),
        "{unsorted}"
    );
}

#[test]
fn the_chart_and_heat_maps_are_pngs_of_the_promised_size() {
    let r = run();
    assert_eq!(png_size(&r.chart), (960, 540));
    for scene in ["quads", "teapot"] {
        let path = r.heatmaps.join(format!("heatmap-{scene}.png"));
        assert_eq!(png_size(&path), (48, 32 + 28), "{}", path.display());
    }
}

#[test]
fn a_sweep_measures_each_layer_count() {
    let dir = tempfile::tempdir().expect("tempdir");
    let chart = dir.path().join("sweep.png");
    let (o, json) = tiny_bench(
        dir.path(),
        &[
            "--sweep",
            "layers",
            "--sweep-max",
            "16",
            "--techniques",
            "linked-list,unsorted",
            "--chart",
            chart.to_str().expect("utf-8"),
        ],
    );
    let text = stdout(&o);
    assert!(
        text.contains("| technique | N=1 | N=2 | N=4 | N=8 | N=16 |"),
        "{text}"
    );
    assert!(
        text.contains("| linked-list |") && text.contains("| unsorted |"),
        "{text}"
    );
    assert_eq!(json["sweep"], "layers");
    let results = json["results"].as_array().expect("array");
    assert_eq!(results.len(), 5 * 2);
    for n in [1u64, 2, 4, 8, 16] {
        let ll = results
            .iter()
            .find(|r| r["layers"] == n && r["technique"] == "linked-list")
            .expect("a linked-list result per layer count");
        assert_eq!(ll["max_list"], n, "{ll}");
        assert_eq!(ll["fragments"], 32 * 24 * n, "{ll}");
        assert_eq!(ll["overflow"]["fragments_dropped"], 0, "{ll}");
    }
    // 16 layers overflow the default pool of 8 fragments per pixel: the bench regrows it.
    let n16 = json["scenes"]
        .as_array()
        .expect("scenes")
        .iter()
        .find(|s| s["layers"] == 16)
        .expect("the N=16 scene");
    assert_eq!(n16["pool_fragments"], 32 * 24 * 16, "{n16}");
    assert_eq!(png_size(&chart), (960, 540));
}

#[test]
fn a_bare_obj_is_benchmarked_as_transparent() {
    let dir = tempfile::tempdir().expect("tempdir");
    let obj = dir.path().join("tetra.obj");
    std::fs::write(
        &obj,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .expect("write");
    let (o, json) = tiny_bench(
        dir.path(),
        &[
            "--scene",
            obj.to_str().expect("utf-8"),
            "--techniques",
            "linked-list",
        ],
    );
    assert!(stderr(&o).contains("no transparent mesh"), "{}", stderr(&o));
    assert_eq!(json["scenes"][0]["made_transparent"], true);
    let ll = &json["results"][0];
    assert!(ll["fragments"].as_u64().is_some_and(|f| f > 0), "{ll}");
}

#[test]
fn bad_inputs_exit_non_zero_with_a_clear_message() {
    let dir = tempfile::tempdir().expect("tempdir");
    let missing_dir = dir.path().join("no/such/dir/out.json");
    let missing_dir = missing_dir.to_str().expect("utf-8");
    // Tiny defaults, for the flags a case does not set itself.
    let tiny = [("--width", "16"), ("--height", "16"), ("--frames", "1")];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--width", "0"], "at least 1"),
        (vec!["--height", "0"], "at least 1"),
        (vec!["--frames", "0"], "--frames must be at least 1"),
        (vec!["--techniques", "magic"], "invalid value 'magic'"),
        (vec!["--techniques", ","], "names no technique"),
        (vec!["--msaa", "0"], "--msaa must be at least 1"),
        (vec!["--msaa", "3"], "supported sample counts"),
        (vec!["--scene", "/no/such/scene.obj"], "/no/such/scene.obj"),
        (vec!["--scene", "nonsense"], "unknown scene"),
        (vec!["--pool-fragments", "0"], "at least one fragment"),
        (vec!["--json", missing_dir], "does not exist"),
        (vec!["--chart", "chart.svg"], "name a .png file"),
        (vec!["--sweep", "layers", "--sweep-max", "0"], "--sweep-max"),
        (vec!["--sweep-step", "2"], "needs --sweep layers"),
        (
            vec!["--sweep", "layers", "--scene", "quads"],
            "cannot be used with",
        ),
        (vec!["--sweep", "bananas"], "invalid value"),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["bench"];
        for (flag, value) in tiny {
            if !extra.contains(&flag) {
                args.extend([flag, value]);
            }
        }
        args.extend_from_slice(&extra);
        assert_fails_with(&args, needle);
    }
}

#[test]
fn a_chart_without_a_usable_font_fails_before_measuring() {
    let dir = tempfile::tempdir().expect("tempdir");
    let font = dir.path().join("not-a-font.ttf");
    std::fs::write(&font, "not a font").expect("write");
    let chart = dir.path().join("c.png");
    let o = Command::new(env!("CARGO_BIN_EXE_lamina"))
        .args([
            "bench",
            "--width",
            "16",
            "--height",
            "16",
            "--frames",
            "1",
            "--chart",
            chart.to_str().expect("utf-8"),
        ])
        .env("LAMINA_FONT", &font)
        .output()
        .expect("run lamina");
    assert!(!o.status.success());
    assert!(stderr(&o).contains("not a TrueType"), "{}", stderr(&o));
    assert!(!chart.exists());
}

#[test]
fn msaa_runs_the_techniques_that_have_it_and_reports_the_others_unsupported() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (o, json) = tiny_bench(
        dir.path(),
        &[
            "--scene",
            "quads",
            "--techniques",
            "linked-list,depth-peeling,unsorted",
            "--msaa",
            "4",
        ],
    );
    assert!(stdout(&o).contains("4× MSAA"), "{}", stdout(&o));
    assert_eq!(json["msaa"], 4);
    let ll = result(&json, "quads", "linked-list");
    assert_eq!(ll["supported"], true, "{ll}");
    assert_eq!(ll["error"]["max_abs"], 0, "{ll}");
    assert_eq!(result(&json, "quads", "unsorted")["supported"], true);
    let dp = result(&json, "quads", "depth-peeling");
    assert_eq!(dp["supported"], false, "{dp}");
    assert!(
        dp["reason"].as_str().is_some_and(|r| r.contains("MSAA")),
        "{dp}"
    );
}

#[test]
fn a_soak_reports_memory_at_each_cycle() {
    let dir = tempfile::tempdir().expect("tempdir");
    let json_path = dir.path().join("soak.json");
    let o = lamina(&[
        "bench",
        "--soak",
        "450",
        "--scene",
        "teapot",
        "--techniques",
        "linked-list,unsorted",
        "--width",
        "32",
        "--height",
        "24",
        "--json",
        json_path.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = stdout(&o);
    assert!(table.contains("| frame | host RSS MiB |"), "{table}");
    assert!(table.contains("450 frames in 5 renderers"), "{table}");
    let json = read_json(&json_path);
    // Sizes 3 × techniques 2 × MSAA 2: a cycle of 6 segments, longer than this run.
    assert_eq!(json["cycle_segments"], 6);
    assert_eq!(
        json["samples"].as_array().map(Vec::len),
        Some(6),
        "a sample per segment plus the end"
    );
    assert!(json["samples"][0]["host_rss_bytes"]
        .as_u64()
        .is_some_and(|b| b > 0));
    assert!(
        json["host_growth_bytes"].is_null(),
        "no growth figure for a run shorter than a cycle"
    );
    let bad = lamina(&["bench", "--soak", "0"]);
    assert!(
        !bad.status.success() && stderr(&bad).contains("at least one frame"),
        "{}",
        stderr(&bad)
    );
}
