//! `lamina view` in a real window: on the display in `DISPLAY` when there is one, else each run
//! under its own `xvfb-run` (install `xvfb` and `xauth`; `.ci/run` does). With neither, the tests
//! fail and say so: they never pass without having opened a window.

mod common;

use std::process::{Command, Output};
use std::sync::Mutex;

/// `xvfb-run -a` picks a free display number racily; one viewer at a time.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// Runs `lamina args` where it can open a window.
fn lamina_windowed(args: &[&str]) -> Output {
    let has_display = std::env::var_os("DISPLAY").is_some_and(|d| !d.is_empty())
        || std::env::var_os("WAYLAND_DISPLAY").is_some_and(|d| !d.is_empty());
    let binary = env!("CARGO_BIN_EXE_lamina");
    let mut command = if has_display {
        Command::new(binary)
    } else {
        let found = Command::new("xvfb-run")
            .arg("--help")
            .output()
            .is_ok_and(|o| o.status.success() || !o.stdout.is_empty());
        assert!(
            found,
            "no DISPLAY and no xvfb-run: install xvfb and xauth (Debian/Ubuntu: \
             `apt-get install xvfb xauth`; .ci/run does) or run the tests under `xvfb-run -a cargo test`"
        );
        let mut c = Command::new("xvfb-run");
        c.args(["-a", "-s", "-screen 0 1024x768x24", binary]);
        c
    };
    command.args(args).output().expect("run lamina view")
}

fn read_png(path: &std::path::Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(path).expect("open png"),
    ));
    let mut reader = decoder.read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("png frame");
    assert_eq!(info.color_type, png::ColorType::Rgba, "{}", path.display());
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Largest RMSE (0..=255 scale) allowed between the viewer's screenshot and `lamina render`.
/// Both run the same library code on the same camera, so the images should be identical; the
/// bound leaves room for GPU nondeterminism only (measured: 0 on lavapipe).
const MAX_RMSE: f64 = 0.5;

/// Runs `lamina view --scene default` for 30 frames with `view_args` and compares its
/// screenshot with `lamina render`'s image of the same scene (at the default pool); fails,
/// keeping the images, when they differ by more than [`MAX_RMSE`]. Returns the viewer's stderr.
fn assert_view_matches_render(view_args: &[&str]) -> String {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("view.png");
    let rendered = dir.path().join("render.png");
    let size = ["--width", "128", "--height", "96"];
    let mut args = vec![
        "view",
        "--scene",
        "default",
        "--frames",
        "30",
        "--screenshot",
    ];
    args.push(shot.to_str().unwrap());
    args.extend(size);
    args.extend(view_args);
    let o = lamina_windowed(&args);
    let err = common::stderr(&o);
    assert!(o.status.success(), "lamina view failed:\n{err}");
    let mut args = vec![
        "render",
        "--scene",
        "default",
        "-o",
        rendered.to_str().unwrap(),
    ];
    args.extend(size);
    let r = common::lamina(&args);
    assert!(r.status.success(), "{}", common::stderr(&r));

    let (w, h, view) = read_png(&shot);
    assert_eq!((w, h), (128, 96), "the screenshot has the window's size");
    let (_, _, render) = read_png(&rendered);
    // Not blank: many distinct colours, and far from uniform.
    let mut colours: Vec<[u8; 3]> = view.chunks_exact(4).map(|p| [p[0], p[1], p[2]]).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(colours.len() > 200, "only {} colours", colours.len());
    let e = lamina_core::metrics::compare_rgba8(&view, &render).expect("same size");
    eprintln!(
        "view {view_args:?} vs render: RMSE {:.4}, max {} ({} colours)",
        e.rmse,
        e.max_abs,
        colours.len()
    );
    if e.rmse > MAX_RMSE {
        let out =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/test-output/view");
        std::fs::create_dir_all(&out).unwrap();
        std::fs::copy(&shot, out.join("view.png")).unwrap();
        std::fs::copy(&rendered, out.join("render.png")).unwrap();
        let diff = lamina_core::metrics::difference_heat_map(&view, &render, 16);
        lamina::image::write_png(&out.join("difference.png"), w, h, &diff).unwrap();
        panic!(
            "the viewer's image differs from lamina render's: RMSE {:.3} > {MAX_RMSE}; see {}",
            e.rmse,
            out.display()
        );
    }
    err
}

#[test]
fn view_screenshot_is_the_rendered_image() {
    assert_view_matches_render(&[]);
}

/// A pool of 64 nodes holds a sliver of the scene's fragments: the viewer grows it from the
/// statistics that arrive frames late, without waiting, and the last frame is exact again.
#[test]
fn view_grows_a_starved_pool_and_is_exact_after() {
    let err = assert_view_matches_render(&["--pool-fragments", "64"]);
    assert!(
        err.contains("view: the pool grew to"),
        "the pool never grew:\n{err}"
    );
}

/// Resident memory reports: `view: rss after cycle K: X MiB`.
fn rss_reports(stderr: &str) -> Vec<f64> {
    stderr
        .lines()
        .filter_map(|l| l.strip_prefix("view: rss after cycle "))
        .filter_map(|l| l.split(": ").nth(1)?.strip_suffix(" MiB")?.parse().ok())
        .collect()
}

/// Most the resident memory may grow from the first resize/technique cycle to the last. The
/// first cycle fills the pipeline and shader caches; later cycles rebuild only targets and
/// buffers, which must be given back. GI is on (shadowed: G-buffer, RSM, grid and shadow rays
/// are rebuilt with the renderer). Measured on lavapipe: 184.0, 184.5, 185.2, 185.2, 186.2,
/// 186.4 MiB over six cycles (with GI off: 147.0 … 147.1). Before the GI shaders stopped
/// reading loop bounds and branch conditions from uniform buffers, lavapipe leaked about
/// 3 MiB a GI frame (tests/gi_memory.rs in the lamina crate).
const MAX_RSS_GROWTH_MIB: f64 = 8.0;

#[test]
fn view_survives_resizes_and_technique_switches_without_leaking() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let cycles = 6;
    let o = lamina_windowed(&[
        "view",
        "--scene",
        "default",
        "--width",
        "128",
        "--height",
        "96",
        "--frames",
        "4",
        "--test-resize",
        "96x64",
        "--test-technique",
        "weighted-blended",
        "--test-cycles",
        &cycles.to_string(),
        "--gi",
        "shadowed",
    ]);
    let err = common::stderr(&o);
    assert!(o.status.success(), "lamina view failed:\n{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains("view: resized to 96x64"),
        "never resized:\n{err}"
    );
    assert!(
        err.contains("view: resized to 128x96"),
        "never resized back:\n{err}"
    );
    assert!(err.contains("view: technique weighted-blended"), "{err}");
    let rss = rss_reports(&err);
    assert_eq!(rss.len(), cycles, "one memory report per cycle:\n{err}");
    let growth = rss[cycles - 1] - rss[0];
    eprintln!("rss per cycle (MiB): {rss:?}; growth after the first {growth:.1} MiB");
    assert!(
        growth <= MAX_RSS_GROWTH_MIB,
        "resident memory grew {growth:.1} MiB over {cycles} cycles (bound {MAX_RSS_GROWTH_MIB}): {rss:?}"
    );
}

#[test]
fn view_without_a_display_fails_and_points_to_render() {
    let o = Command::new(env!("CARGO_BIN_EXE_lamina"))
        .args(["view", "--scene", "default"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("run lamina view");
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("needs a display"), "{err}");
    assert!(err.contains("lamina render"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// `--tour` moves the camera by itself: after 2 s of the animation clock (61 frames at 1/30 s)
/// the glass room is seen from halfway along the tour's first leg, not from the scene's camera,
/// while the same run without `--tour` still shows the scene's camera. Measured on lavapipe:
/// RMSE 63.6 between the two screenshots.
#[test]
fn view_tour_moves_the_camera_by_itself() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let shot = |name: &str, extra: &[&str]| {
        let path = dir.path().join(name);
        let mut args = vec![
            "view",
            "--scene",
            "glass",
            "--frames",
            "61",
            "--width",
            "128",
            "--height",
            "96",
            "--screenshot",
        ];
        args.push(path.to_str().unwrap());
        args.extend(extra);
        let o = lamina_windowed(&args);
        assert!(
            o.status.success(),
            "lamina view failed:\n{}",
            common::stderr(&o)
        );
        read_png(&path).2
    };
    let fixed = shot("fixed.png", &[]);
    let touring = shot("tour.png", &["--tour"]);
    let e = lamina_core::metrics::compare_rgba8(&touring, &fixed).expect("same size");
    eprintln!("tour against the fixed camera: RMSE {:.1}", e.rmse);
    assert!(
        e.rmse > 10.0,
        "the tour did not move the camera: RMSE {}",
        e.rmse
    );
}
