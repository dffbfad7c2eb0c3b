//! `lamina bench --gi` as a user runs it, at tiny sizes: the per-pass table, the JSON, the
//! quality-against-cost chart, and clear errors for bad input. Timings are never asserted; the
//! quality is checked against the documented claim that on Cornell the pyramid gather is much
//! closer to R2 than the local kernel.

mod common;

use common::{assert_fails_with, lamina, read_json, stderr, stdout};

#[test]
fn bench_gi_reports_every_pass_the_quality_and_writes_json_and_a_chart() {
    let dir = tempfile::tempdir().expect("tempdir");
    let json = dir.path().join("gi.json");
    let chart = dir.path().join("gi.png");
    let o = lamina(&[
        "bench",
        "--gi",
        "shadowed",
        "--scene",
        "cornell",
        "--width",
        "64",
        "--height",
        "48",
        "--frames",
        "1",
        "--warmup",
        "0",
        "--rsm-size",
        "32",
        "--kernel",
        "16",
        "--gi-sweep",
        "rays=1,4",
        "--gi-quality-size",
        "64x48",
        "--gi-reference-samples",
        "1024",
        "--json",
        json.to_str().expect("utf-8 path"),
        "--chart",
        chart.to_str().expect("utf-8 path"),
    ]);
    let (out, err) = (stdout(&o), stderr(&o));
    assert!(o.status.success(), "bench --gi failed:\n{err}");
    for column in [
        "gbuffer",
        "rsm",
        "grid",
        "gather",
        "shadow",
        "upsample",
        "RMSE vs R2",
        "| local |",
        "| pyramid |",
        "blockers (proxies / full)",
    ] {
        assert!(out.contains(column), "no {column} column:\n{out}");
    }
    assert!(
        out.contains("| rays=1 |") && out.contains("| rays=4 |"),
        "{out}"
    );
    let doc = read_json(&json);
    assert_eq!(doc["kind"], "gi");
    // R2's own noise is measured and said: positive, and well below the RMSEs it qualifies.
    let noise = doc["scenes"][0]["r2_noise"].as_f64().expect("r2_noise");
    eprintln!("R2 noise {noise}");
    assert!(noise > 0.0 && noise < 8.0, "R2 noise {noise}");
    assert!(out.contains("R2's own noise there"), "{out}");
    let rows = doc["scenes"][0]["rows"].as_array().expect("rows");
    // Two rays settings, each with both gathers.
    assert_eq!(rows.len(), 4);
    let gathers: Vec<&str> = rows
        .iter()
        .map(|r| r["gather"].as_str().expect("gather"))
        .collect();
    assert_eq!(gathers, ["local", "pyramid", "local", "pyramid"]);
    let rmse: Vec<f64> = rows
        .iter()
        .map(|r| r["rmse_vs_r2"].as_f64().expect("rmse"))
        .collect();
    eprintln!("cornell 64x48 RMSE vs R2 (local, pyramid per rays): {rmse:?}");
    // The bench's claim (docs/indirect-illumination.md): on Cornell the pyramid gather is much
    // closer to R2 than the local kernel, whose receivers outside the light's view get nothing.
    // Measured on lavapipe (rays 1, 4; the 64×48 frame at every pixel; R2 at 1024 samples,
    // its own noise 6.9): local 54.6, 54.2; pyramid 19.0, 14.6.
    for pair in rmse.chunks_exact(2) {
        let (local, pyramid) = (pair[0], pair[1]);
        assert!(
            pyramid.is_finite() && pyramid < 0.5 * local,
            "pyramid {pyramid} not well below local {local}"
        );
    }
    // Each row's ratio comes from its own GI-off frames, alternated with its GI frames; the
    // header's GI-off time is the median over all of them.
    let offs: Vec<f64> = rows
        .iter()
        .map(|r| r["off_wall_ms"].as_f64().expect("off_wall_ms"))
        .collect();
    let scene_off = doc["scenes"][0]["off_wall_ms"].as_f64().expect("scene off");
    let (lo, hi) = offs
        .iter()
        .fold((f64::MAX, 0.0_f64), |(lo, hi), &o| (lo.min(o), hi.max(o)));
    assert!(
        lo > 0.0 && (lo..=hi).contains(&scene_off),
        "{offs:?} {scene_off}"
    );
    for (row, off) in rows.iter().zip(&offs) {
        let wall = row["wall_ms"].as_f64().expect("wall");
        let ratio = row["wall_gi_over_off"].as_f64().expect("ratio");
        assert!(((wall - off) / off - ratio).abs() < 1e-9, "{row}");
    }
    for row in rows {
        assert!(row["wall_ms"].as_f64().expect("wall") > 0.0, "{row}");
        // Cornell's 32 triangles are under the default budget: binned exactly.
        assert_eq!(row["blockers"], row["blocker_source"], "{row}");
        assert!(row["blockers"].as_u64().expect("blockers") > 0, "{row}");
    }
    let png = std::fs::read(&chart).expect("chart");
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn bench_gi_rejects_bad_input_clearly() {
    // Each command line (split at spaces) and what its error must say.
    let cases = [
        (
            "bench --gi off --width 8 --height 8",
            "no GI passes to measure",
        ),
        ("bench --gi on", "unknown GI mode"),
        (
            "bench --gi shadowed --gather local --importance-rays true --width 8 --height 8",
            "needs the pyramid gather",
        ),
        (
            "bench --gi shadowed --gi-sweep colour=1",
            "not a GI setting",
        ),
        (
            "bench --gi shadowed --gi-quality-size 0x4",
            "positive integers",
        ),
        (
            "bench --gi shadowed --scene cornell --kernel 9000 --width 8 --height 8",
            "kernel",
        ),
        // R2's pixels are a lattice over the timed frame: one finer than the frame is refused.
        (
            "bench --gi shadowed --scene cornell --width 32 --height 24 --gi-quality-size 64x48",
            "finer than the 32x24 frame",
        ),
        (
            "bench --gi shadowed --gi-reference-samples 0",
            "--gi-reference-samples",
        ),
        (
            "bench --gi shadowed --gather-divisor 0",
            "out of range 1..=16 (or auto)",
        ),
    ];
    for (line, needle) in cases {
        let args: Vec<&str> = line.split(' ').collect();
        assert_fails_with(&args, needle);
    }
}
