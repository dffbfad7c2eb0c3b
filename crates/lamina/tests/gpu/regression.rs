//! Regression guards, not truths: every built-in scene through every technique at 64×48 is
//! compared with the image committed in `tests/regression/` (`<scene>.<technique>.png`). They
//! make claims of "unchanged" and "bit-identical" checkable: on the adapter that wrote them
//! (`tests/regression/ADAPTER`, lavapipe) the image must be the same byte for byte. On another
//! adapter rounding differs, so the test says so and checks only that the images are close
//! (RMSE ≤ 2 steps). A CPU adapter (lavapipe) is the same adapter only on the same host CPU:
//! LLVM compiles the shaders for the CPU it runs on, and one with other vector extensions rounds
//! a few pixels differently, so the identity names the CPU model and a hash of its feature
//! flags. The truths live elsewhere (the exact CPU composite, closed forms, R2).
//!
//! When a change is meant to alter images, rewrite them with
//! `LAMINA_UPDATE_REGRESSION=1 cargo test --workspace --test gpu regression` and commit them
//! in a commit that says why they changed.

use crate::common;

use common::{assert_close, context, runs_or_says_why};
use lamina::{Renderer, Settings, TechniqueKind};
use lamina_core::scene::procedural::BUILTIN_SCENES;
use std::path::{Path, PathBuf};

const WIDTH: u32 = 64;
const HEIGHT: u32 = 48;
/// Largest RMSE (in 8-bit steps) allowed on an adapter other than the one that wrote the images.
const OTHER_ADAPTER_RMSE: f64 = 2.0;

fn folder() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/regression")
}

fn read_png(path: &Path) -> Option<Vec<u8>> {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).ok()?));
    let mut reader = decoder.read_info().ok()?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).ok()?;
    buf.truncate(info.buffer_size());
    Some(buf)
}

/// Who rendered the images: the adapter's name, and for a CPU adapter the host CPU's model and
/// an FNV-1a hash of its feature flags (from `/proc/cpuinfo`; "unknown CPU" where that is
/// unreadable).
fn adapter_identity(ctx: &lamina::gpu::Context) -> String {
    if ctx.info.device_type != wgpu::DeviceType::Cpu {
        return ctx.info.name.clone();
    }
    let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let field = |key: &str| {
        cpuinfo
            .lines()
            .find_map(|l| l.split_once(':').filter(|(k, _)| k.trim() == key))
            .map(|(_, v)| v.trim().to_owned())
    };
    match (field("model name"), field("flags")) {
        (Some(model), Some(flags)) => {
            let hash = flags.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
                (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
            });
            format!("{} on {model}, CPU flags {hash:016x}", ctx.info.name)
        }
        _ => format!("{} on an unknown CPU", ctx.info.name),
    }
}

#[test]
fn built_in_scenes_look_as_committed() {
    let ctx = context();
    let identity = adapter_identity(&ctx);
    let update = std::env::var_os("LAMINA_UPDATE_REGRESSION").is_some();
    let adapter_file = folder().join("ADAPTER");
    let recorded = std::fs::read_to_string(&adapter_file).unwrap_or_default();
    if update {
        std::fs::write(&adapter_file, format!("{identity}\n")).expect("write ADAPTER");
    }
    let exact = update || recorded.trim() == identity;
    if !exact {
        println!(
            "regression: this adapter ({identity}) did not write the images ({}): checking RMSE ≤ {OTHER_ADAPTER_RMSE} only",
            recorded.trim()
        );
    }
    let mut checked = 0;
    for (name, _) in BUILTIN_SCENES {
        let scene = lamina_core::scene::procedural::builtin(name).expect("built-in scene");
        for &technique in TechniqueKind::ALL {
            if !runs_or_says_why(&ctx, "regression", technique) {
                continue;
            }
            let settings = Settings {
                width: WIDTH,
                height: HEIGHT,
                technique,
                gi: scene.gi.unwrap_or_default(),
                ..Settings::default()
            };
            let mut renderer = Renderer::new(&ctx, settings).expect("renderer");
            let gpu_scene = renderer.upload(&ctx, &scene).expect("upload");
            let out = renderer
                .render(&ctx, &gpu_scene, &scene.camera)
                .expect("render");
            let path = folder().join(format!("{name}.{}.png", technique.name()));
            if update {
                lamina::image::write_png(&path, WIDTH, HEIGHT, &out.rgba8).expect("write");
                continue;
            }
            let expected = read_png(&path).unwrap_or_else(|| {
                panic!(
                    "{} is missing or unreadable: write it with LAMINA_UPDATE_REGRESSION=1",
                    path.display()
                )
            });
            let what = format!("regression.{name}.{}", technique.name());
            if exact {
                assert_close(&what, WIDTH, HEIGHT, &out.rgba8, &expected, 0);
            } else {
                let err =
                    lamina_core::metrics::compare_rgba8(&out.rgba8, &expected).expect("same size");
                println!("{what}: RMSE {:.3}, max {}", err.rmse, err.max_abs);
                assert!(
                    err.rmse <= OTHER_ADAPTER_RMSE,
                    "{what}: RMSE {:.3}",
                    err.rmse
                );
            }
            checked += 1;
        }
    }
    if !update {
        assert!(
            checked >= BUILTIN_SCENES.len() * 5,
            "only {checked} images compared"
        );
    }
}
