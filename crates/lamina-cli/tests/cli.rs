//! The `lamina` binary as a user runs it: the README's commands work, and every bad input exits
//! non-zero with a message that names the problem.

mod common;

use common::{assert_fails_with, lamina, stderr};
use std::process::Command;

#[test]
fn render_writes_a_png_of_the_requested_size_and_reports_the_lists() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("default.png");
    let o = lamina(&[
        "render",
        "--scene",
        "default",
        "--width",
        "96",
        "--height",
        "60",
        "-o",
        out.to_str().expect("utf-8 path"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&out).expect("png exists"),
    ));
    let reader = decoder.read_info().expect("a valid PNG");
    assert_eq!((reader.info().width, reader.info().height), (96, 60));
    let summary = stderr(&o);
    assert!(
        summary.contains("fragments stored") && summary.contains("0 dropped"),
        "{summary}"
    );
}

#[test]
fn list_scenes_names_every_builtin() {
    let o = lamina(&["render", "--list-scenes"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for name in ["default", "teapot", "spheres", "quads"] {
        assert!(
            text.lines().any(|l| l.starts_with(name)),
            "{name} missing from:\n{text}"
        );
    }
}

#[test]
fn info_lists_adapters_and_techniques() {
    let o = lamina(&["info"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    for needle in [
        "adapter 0:",
        "max_storage_buffer_binding_size",
        "linked-list",
        "unsorted",
        "GI: ",
        "chosen:",
    ] {
        assert!(text.contains(needle), "'{needle}' missing from:\n{text}");
    }
}

#[test]
fn bad_inputs_exit_non_zero_with_a_clear_message() {
    let dir = tempfile::tempdir().expect("tempdir");
    let broken = dir.path().join("broken.obj");
    std::fs::write(&broken, "v 0 0 0\nv 1 0 0\nf 1 2 9\n").expect("write");
    let out = dir.path().join("x.png");
    let out = out.to_str().expect("utf-8 path");
    let cases: &[(&[&str], &str)] = &[
        (&["render", "--width", "0", "-o", out], "at least 1"),
        (&["render", "--height", "0", "-o", out], "at least 1"),
        (
            &["render", "--width", "100000", "--height", "8", "-o", out],
            "max_texture_dimension_2d",
        ),
        (
            &["render", "--scene", "/no/such/scene.toml", "-o", out],
            "/no/such/scene.toml",
        ),
        (
            &["render", "--scene", "nonsense", "-o", out],
            "unknown scene",
        ),
        (
            &[
                "render",
                "--scene",
                broken.to_str().expect("utf-8"),
                "-o",
                out,
            ],
            "broken.obj",
        ),
        (
            &["render", "--scene", "model.stl", "-o", out],
            "unsupported file type",
        ),
        (
            &["render", "--pool-fragments", "0", "-o", out],
            "at least one fragment",
        ),
        (
            &["render", "--pool-fragments", "999999999999", "-o", out],
            "exceeds the adapter's limit",
        ),
        (
            &["render", "--technique", "magic", "-o", out],
            "invalid value",
        ),
        (
            &["--adapter", "no-such-adapter", "render", "-o", out],
            "no adapter's name contains",
        ),
        (&["render", "--gi", "on", "-o", out], "unknown GI mode"),
        (
            &["render", "--output-view", "normals", "-o", out],
            "unknown output view",
        ),
        (
            &["render", "--scene", "cornell", "--kernel", "0", "-o", out],
            "kernel",
        ),
        (
            &[
                "render", "--scene", "cornell", "--rays", "100000", "-o", out,
            ],
            "rays",
        ),
        (
            &[
                "render",
                "--gi",
                "off",
                "--output-view",
                "indirect",
                "-o",
                out,
            ],
            "needs --gi indirect or shadowed",
        ),
        (
            &["render", "--scene", "moving", "--time", "nan", "-o", out],
            "finite number of seconds",
        ),
    ];
    for (args, needle) in cases {
        assert_fails_with(args, needle);
    }
}

#[test]
fn no_adapter_exits_with_the_install_hint() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("x.png");
    for args in [
        vec!["render", "-o", out.to_str().expect("utf-8")],
        vec!["info"],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_lamina"))
            .args(&args)
            .env("WGPU_BACKEND", "vulkan")
            .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
            .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
            .output()
            .expect("run lamina");
        assert!(!o.status.success(), "{args:?} succeeded without an adapter");
        assert!(
            stderr(&o).contains("mesa-vulkan-drivers"),
            "{args:?}:\n{}",
            stderr(&o)
        );
    }
}

#[test]
fn running_out_of_memory_is_a_clear_error() {
    // Cap the address space so that a 16384×8192 frame (1 GiB of HDR target alone) cannot be
    // allocated: the driver's allocation fails and must come back as an error, not a crash.
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("x.png");
    let script = format!(
        "ulimit -v 1500000; exec '{}' render --width 16384 --height 8192 -o '{}'",
        env!("CARGO_BIN_EXE_lamina"),
        out.display()
    );
    let o = Command::new("sh")
        .arg("-c")
        .arg(script)
        .output()
        .expect("run lamina under ulimit");
    let err = stderr(&o);
    assert!(
        !o.status.success(),
        "a 16384×8192 frame rendered in 1.5 GB of address space"
    );
    assert_eq!(
        o.status.code(),
        Some(1),
        "exit by error, not by signal:\n{err}"
    );
    assert!(err.contains("out of GPU memory"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// `lamina render` (writing to `out`) and `lamina bench --gi shadowed`, both on `cornell` with
/// `flag value`, fail with `needle`.
fn refused_by_render_and_bench(flag: &str, value: &str, out: &str, needle: &str) {
    assert_fails_with(
        &["render", "--scene", "cornell", flag, value, "-o", out],
        needle,
    );
    assert_fails_with(
        &[
            "bench", "--gi", "shadowed", "--scene", "cornell", flag, value,
        ],
        needle,
    );
}

/// `render --help` and `bench --help` both show `usage` (a flag and its value name) and
/// explain it with `word`.
fn documented_by_render_and_bench(usage: &str, word: &str) {
    for command in ["render", "bench"] {
        let help = common::stdout(&lamina(&[command, "--help"]));
        assert!(help.contains(usage), "{command}: {help}");
        assert!(help.contains(word), "{command}: {help}");
    }
}

/// `--blocker-budget` is documented in `--help`, and 0 or an absurd budget is refused by name
/// before any device is opened, by `render` and `bench` alike.
#[test]
fn a_blocker_budget_of_zero_or_absurd_size_is_a_clear_error() {
    documented_by_render_and_bench("--blocker-budget <N>", "simplified");
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("x.png");
    let out = out.to_str().expect("utf-8 path");
    for budget in ["0", "60000000"] {
        let needle = format!("blocker-budget = {budget} is out of range 1..=50000000");
        refused_by_render_and_bench("--blocker-budget", budget, out, &needle);
    }
    assert_fails_with(
        &["render", "--blocker-budget=-5", "-o", out],
        "invalid value '-5' for '--blocker-budget <N>'",
    );
}

/// `--shadow-filter` is documented in `--help`, 0 or an absurd filter is refused by name before
/// any device is opened, by `render` and `bench` alike, and a valid one reaches the renderer
/// (the render's settings line names it).
/// `--shadow-roulette` is documented in `--help`, and a negative, absurd or NaN bar is refused
/// by name before any device is opened, by `render` and `bench` alike.
#[test]
fn a_negative_or_absurd_shadow_roulette_is_a_clear_error() {
    documented_by_render_and_bench("--shadow-roulette <R>", "Russian roulette");
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("x.png");
    let out = out.to_str().expect("utf-8 path");
    for r in ["-0.5", "17", "NaN"] {
        let needle = format!("shadow-roulette = {r} is out of range 0..=16");
        refused_by_render_and_bench("--shadow-roulette", r, out, &needle);
    }
}

#[test]
fn a_shadow_filter_of_zero_or_absurd_size_is_a_clear_error() {
    documented_by_render_and_bench("--shadow-filter <K>", "percentage-closer");
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("x.png");
    let out = out.to_str().expect("utf-8 path");
    for k in ["0", "10"] {
        let needle = format!("shadow-filter = {k} is out of range 1..=9");
        refused_by_render_and_bench("--shadow-filter", k, out, &needle);
    }
    assert_fails_with(
        &["render", "--shadow-filter=-1", "-o", out],
        "invalid value '-1' for '--shadow-filter <K>'",
    );
    let o = lamina(&[
        "render",
        "--scene",
        "cornell",
        "--width",
        "32",
        "--height",
        "24",
        "--shadow-filter",
        "5",
        "-o",
        out,
    ]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("shadow filter 5×5"), "{err}");
}

/// `lamina` with `args` and no Vulkan driver, so that wgpu falls back to GL.
fn lamina_on_gl(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lamina"))
        .args(args)
        .env("VK_ICD_FILENAMES", "/nonexistent")
        .env_remove("LAMINA_ADAPTER")
        .output()
        .expect("run lamina")
}

#[test]
fn without_vulkan_info_names_what_gl_lacks_and_render_says_why_gi_is_off() {
    let info = lamina_on_gl(&["info"]);
    let text = String::from_utf8_lossy(&info.stdout);
    if !text.contains("(Gl, ") {
        assert!(
            std::env::var_os("LAMINA_REQUIRE_GL").is_none(),
            "LAMINA_REQUIRE_GL is set but `lamina info` without Vulkan found no GL adapter:\n{text}{}",
            stderr(&info)
        );
        eprintln!("skipped: no GL adapter:\n{}", stderr(&info));
        return;
    }
    assert!(info.status.success(), "{}", stderr(&info));
    for needle in [
        "dual-depth-peeling",
        "unsupported: 32-bit float targets cannot blend (feature FLOAT32_BLENDABLE)",
        "GI: unsupported: ",
    ] {
        assert!(text.contains(needle), "'{needle}' missing from:\n{text}");
    }
    assert!(
        !text.contains("Features {"),
        "a feature's Debug form:\n{text}"
    );
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("teapot.png");
    let o = lamina_on_gl(&[
        "render",
        "--scene",
        "teapot",
        "--width",
        "48",
        "--height",
        "32",
        "-o",
        out.to_str().expect("utf-8 path"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("note: GI off, not the default shadowed"),
        "{}",
        stderr(&o)
    );
}

/// `--reference-samples` writes R2's indirect view on the CPU; it needs the indirect view and a
/// sane sample count. The Cornell ceiling, which the spot under it cannot see, gets R2's bounce
/// (the top rows are not black), as the GPU's pyramid gather is checked to do in `gi_reach`.
#[test]
fn render_writes_r2_beside_the_gpus_indirect_view() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("r2.png");
    let path = out.to_str().expect("utf-8 path");
    let base = [
        "render", "--scene", "cornell", "--width", "32", "--height", "24", "-o", path,
    ];
    let o = lamina(
        &[
            &base[..],
            &["--output-view", "indirect", "--reference-samples", "64"],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&out).expect("png exists"),
    ));
    let mut reader = decoder.read_info().expect("a valid PNG");
    let mut rgba = vec![0; reader.output_buffer_size()];
    reader.next_frame(&mut rgba).expect("pixels");
    let top_row_red: u32 = rgba[..32 * 4]
        .chunks_exact(4)
        .map(|p| u32::from(p[0]))
        .sum();
    assert!(top_row_red > 0, "R2 left the ceiling black");
    assert_fails_with(
        &[&base[..], &["--reference-samples", "64"]].concat(),
        "needs --output-view indirect",
    );
    assert_fails_with(
        &[
            &base[..],
            &["--output-view", "indirect", "--reference-samples", "0"],
        ]
        .concat(),
        "1 to 65536",
    );
}
