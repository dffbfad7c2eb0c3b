//! The `Renderer` path: a built-in scene through exact OIT into a PNG, with no window.
//!
//! `cargo run -p lamina --example headless_render [-- OUT.png]`; `cargo test` runs it too.

use lamina::gpu::Context;
use lamina::{Renderer, Settings};

fn run(out: &std::path::Path) -> Result<lamina::TransparencyStats, Box<dyn std::error::Error>> {
    let ctx = Context::new(None)?; // the best adapter that runs linked-list OIT
    let settings = Settings {
        width: 128,
        height: 96,
        ..Settings::default()
    };
    let mut renderer = Renderer::new(&ctx, settings)?;
    let scene = lamina_core::scene::procedural::builtin("teapot")?;
    let gpu_scene = renderer.upload(&ctx, &scene)?;
    let frame = renderer.render(&ctx, &gpu_scene, &scene.camera)?;
    lamina::image::write_png(out, frame.width, frame.height, &frame.rgba8)?;
    Ok(frame.stats)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "teapot.png".into());
    let stats = run(out.as_ref())?;
    println!("wrote {out}: {} fragments stored", stats.fragments_stored);
    Ok(())
}

#[test]
fn renders_the_teapot() {
    let out = std::env::temp_dir().join("lamina_headless_render.png");
    let stats = run(&out).expect("renders");
    assert!(
        stats.fragments_stored > 0 && stats.fragments_dropped == 0,
        "{stats:?}"
    );
    assert!(std::fs::metadata(&out).expect("the PNG").len() > 0);
}
