//! Helpers shared by the GPU tests: a context on whatever adapter is present, rendering, and image
//! comparison that writes actual, expected and difference images on failure.
#![allow(dead_code)]

use lamina::gpu::Context;
use lamina::{FrameOutput, GpuScene, Renderer, Settings};
use lamina_core::color::{linear_to_srgb8, srgb_to_linear};
use lamina_core::metrics::{compare_rgba8, difference_heat_map, ImageError};
use lamina_core::scene::Scene;
use std::path::PathBuf;

pub mod lists;

/// A context on the adapter `lamina` would choose. A machine without one fails here, loudly.
pub fn context() -> Context {
    match Context::new(None) {
        Ok(ctx) => ctx,
        Err(e) => panic!("GPU tests need an adapter: {e}"),
    }
}

/// Settings for a small test frame.
pub fn settings(width: u32, height: u32) -> Settings {
    Settings {
        width,
        height,
        ..Settings::default()
    }
}

/// Renders `scene` from its own camera.
pub fn render(ctx: &Context, scene: &Scene, settings: Settings) -> FrameOutput {
    let mut renderer = Renderer::new(ctx, settings).expect("renderer");
    let gpu_scene = renderer.upload(ctx, scene).expect("upload");
    renderer
        .render(ctx, &gpu_scene, &scene.camera)
        .expect("render")
}

/// One renderer with one scene uploaded, for tests that watch a run of frames (pool growth,
/// tiling) from the scene's own camera.
pub struct Frames<'a> {
    ctx: &'a Context,
    scene: &'a Scene,
    renderer: Renderer,
    gpu_scene: GpuScene,
}

impl<'a> Frames<'a> {
    /// A renderer with `settings`, and `scene` uploaded to it.
    pub fn new(ctx: &'a Context, scene: &'a Scene, settings: Settings) -> Self {
        let renderer = Renderer::new(ctx, settings).expect("renderer");
        let gpu_scene = renderer.upload(ctx, scene).expect("upload");
        Self {
            ctx,
            scene,
            renderer,
            gpu_scene,
        }
    }

    /// Renders the next frame; `what` names it if rendering fails.
    pub fn next(&mut self, what: &str) -> FrameOutput {
        self.renderer
            .render(self.ctx, &self.gpu_scene, &self.scene.camera)
            .expect(what)
    }
}

/// Settings for a small test frame whose pool holds `layers` fragments in every pixel (the
/// default holds 8).
pub fn deep(width: u32, height: u32, layers: u64) -> Settings {
    Settings {
        pool_fragments: Some(u64::from(width * height) * layers),
        ..settings(width, height)
    }
}

/// A `pixels`-pixel RGBA8 image of one linear colour, encoded as the output target stores it.
pub fn uniform_image(linear: [f32; 3], pixels: usize) -> Vec<u8> {
    encode_one(linear)
        .iter()
        .copied()
        .cycle()
        .take(4 * pixels)
        .collect()
}

/// Linear RGB pixels → RGBA8 sRGB, as the output target stores them.
pub fn encode(linear: &[[f32; 3]]) -> Vec<u8> {
    lamina_core::color::linear_rgb_to_srgb8_image(linear)
}

/// One linear colour → RGBA8 sRGB.
pub fn encode_one(c: [f32; 3]) -> [u8; 4] {
    [
        linear_to_srgb8(c[0]),
        linear_to_srgb8(c[1]),
        linear_to_srgb8(c[2]),
        255,
    ]
}

/// Where failing tests leave their images.
pub fn output_dir() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/test-output");
    let _ = std::fs::create_dir_all(&dir);
    dir
}

/// Compares two RGBA8 images; when any channel differs by more than `tolerance` steps, writes
/// `<name>.actual.png`, `<name>.expected.png` and `<name>.diff.png` and panics naming them.
/// Every comparison prints what it measured (`--nocapture` shows it), so that each bound can
/// be set next to its measurement.
pub fn assert_close(
    name: &str,
    width: u32,
    height: u32,
    actual: &[u8],
    expected: &[u8],
    tolerance: u8,
) -> ImageError {
    let err = compare_rgba8(actual, expected).expect("images of the same size");
    eprintln!(
        "image check {name}: max {} (bound {tolerance}), rmse {:.3}",
        err.max_abs, err.rmse
    );
    if err.max_abs > tolerance {
        let dir = output_dir();
        let write = |suffix: &str, data: &[u8]| {
            let path = dir.join(format!("{name}.{suffix}.png"));
            lamina::image::write_png(&path, width, height, data).expect("write test image");
            path
        };
        let a = write("actual", actual);
        let e = write("expected", expected);
        let d = write(
            "diff",
            &difference_heat_map(actual, expected, tolerance.saturating_mul(4).max(4)),
        );
        let (x, y) = (
            err.worst_pixel as u32 % width,
            err.worst_pixel as u32 / width,
        );
        panic!(
            "{name}: max channel error {} > {tolerance} at ({x}, {y}), rmse {:.3}, {:.2}% of pixels off\n  actual:   {}\n  expected: {}\n  diff:     {}",
            err.max_abs,
            err.rmse,
            err.pct_pixels_off,
            a.display(),
            e.display(),
            d.display()
        );
    }
    err
}

/// Asserts that an approximate technique's error `err` on `name` stays within 1.5× the RMSE and
/// 1.25× the max error measured on lavapipe (`measured`: `(rmse, max)`).
pub fn assert_error_near_measured(name: &str, err: &ImageError, (rmse, max): (f64, u8)) {
    assert!(
        err.rmse <= 1.5 * rmse,
        "{name}: rmse {} > 1.5 × the measured {rmse}",
        err.rmse
    );
    assert!(
        f32::from(err.max_abs) <= 1.25 * f32::from(max),
        "{name}: max {} > 1.25 × the measured {max}",
        err.max_abs
    );
}

/// A tiny deterministic PRNG (splitmix64) for shuffles.
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits.
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A uniformly shuffled `0..n`.
    pub fn permutation(&mut self, n: usize) -> Vec<usize> {
        let mut v: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = (self.next() % (i as u64 + 1)) as usize;
            v.swap(i, j);
        }
        v
    }
}

/// One frame of `scene` from its camera at `size` with `gi`, showing `view`, and the scene as
/// the renderer uploaded it (its blocker triangles, for instance).
pub fn gi_view(
    ctx: &Context,
    scene: &Scene,
    gi: lamina_core::gi::GiSettings,
    view: lamina_core::gi::OutputView,
    (width, height): (u32, u32),
) -> (FrameOutput, GpuScene) {
    let s = Settings {
        gi,
        output: view,
        ..settings(width, height)
    };
    let mut renderer = Renderer::new(ctx, s).expect("renderer");
    let gpu_scene = renderer.upload(ctx, scene).expect("upload");
    let frame = renderer
        .render(ctx, &gpu_scene, &scene.camera)
        .expect("render");
    (frame, gpu_scene)
}

/// True when `ctx`'s adapter can run `technique`; otherwise says on stderr that `test` skips it
/// and names every missing capability, and returns false.
pub fn runs_or_says_why(ctx: &Context, test: &str, technique: lamina::TechniqueKind) -> bool {
    let missing = technique.missing_on(&ctx.adapter);
    if missing.is_empty() {
        return true;
    }
    let why: Vec<String> = missing.iter().map(ToString::to_string).collect();
    eprintln!(
        "{test}: skipping {technique} on '{}': {}",
        ctx.info.name,
        why.join("; ")
    );
    false
}

/// True when `ctx`'s device has `feature`; otherwise says on stderr what `test` skips and
/// names the feature, and returns false.
pub fn has_or_says_why(ctx: &Context, test: &str, feature: wgpu::Features, skipped: &str) -> bool {
    if ctx.has(feature) {
        return true;
    }
    eprintln!(
        "{test}: skipping {skipped} on '{}': feature {feature:?} missing",
        ctx.info.name
    );
    false
}

/// The direction from the eye through the centre of pixel `(px, py)` of a `width × height` frame,
/// for a camera at the origin looking down −Z with +Y up (the quad-stack camera) and a vertical
/// field of view of `fov_y_degrees`, scaled so that its z is −1: the point it reaches on the
/// plane `z` is `ray · |z|`. Written out from the pinhole model, not from the renderer's matrices.
pub fn view_ray(fov_y_degrees: f32, width: u32, height: u32, px: u32, py: u32) -> [f32; 3] {
    let t = (fov_y_degrees.to_radians() * 0.5).tan();
    let aspect = width as f32 / height as f32;
    let x_ndc = 2.0 * (px as f32 + 0.5) / width as f32 - 1.0;
    let y_ndc = 1.0 - 2.0 * (py as f32 + 0.5) / height as f32;
    [x_ndc * t * aspect, y_ndc * t, -1.0]
}

/// The exact list resolves with each sort: linked-list and precalc × insertion and block-merge.
pub fn sorted_resolves() -> Vec<(lamina::TechniqueKind, lamina::SortMethod)> {
    [
        lamina::TechniqueKind::LinkedList,
        lamina::TechniqueKind::Precalc,
    ]
    .into_iter()
    .flat_map(|t| lamina::SortMethod::ALL.iter().map(move |&s| (t, s)))
    .collect()
}

/// An RSM read back, texel after texel and layer after layer: position (w = coverage), normal
/// or flux per texel.
pub type Texels = Vec<[f32; 4]>;

/// The `layers` RSM layers of `scene` at `size²` (one per spot or directional light, six per
/// point light), rendered by `lamina::gi::rsm::Rsm` alone and read back: position, normal, flux.
pub fn gpu_rsm(ctx: &Context, scene: &Scene, size: u32, layers: u32) -> (Texels, Texels, Texels) {
    gpu_rsm_and_vpls(ctx, scene, size, layers).0
}

/// One level of the pyramid gather's reduced VPL map, read back: VPLs per side, RSM texels per
/// VPL side, positions and fluxes (layer after layer).
pub struct VplLevelTexels {
    pub side: u32,
    pub unit: u32,
    pub position: Texels,
    pub flux: Texels,
}

/// [`gpu_rsm`], and the reduced VPL map `lamina::gi::vpl_map::VplMap` makes of it in the same
/// submission: its cells, then its blocks where it has them.
pub fn gpu_rsm_and_vpls(
    ctx: &Context,
    scene: &Scene,
    size: u32,
    layers: u32,
) -> ((Texels, Texels, Texels), Vec<VplLevelTexels>) {
    use lamina::gpu::profiler::PassTimer;
    use lamina::gpu::readback::TextureCopy;
    let renderer = Renderer::new(ctx, settings(64, 64)).expect("renderer");
    let gpu_scene = renderer.upload(ctx, scene).expect("upload");
    let mut rsm = lamina::gi::rsm::Rsm::new(ctx, renderer.layouts(), size, layers).expect("rsm");
    let vpls = lamina::gi::vpl_map::VplMap::new(ctx, size, layers).expect("vpl map");
    rsm.prepare(ctx, &gpu_scene);
    assert_eq!(
        rsm.views.len(),
        layers as usize,
        "the scene's lights have {layers} views"
    );
    let timer = PassTimer::new(ctx);
    let levels: Vec<_> = std::iter::once(&vpls.cells).chain(&vpls.blocks).collect();
    let (copies, level_copies) = ctx
        .scoped("rsm", || {
            let mut encoder = ctx.device.create_command_encoder(&Default::default());
            rsm.encode(&mut encoder, &gpu_scene, &timer);
            let [position, normal, flux, _] = &rsm.array_views;
            vpls.encode(ctx, &mut encoder, [position, normal, flux], true, &timer);
            let copies = [(&rsm.position, 16), (&rsm.normal, 8), (&rsm.flux, 8)]
                .map(|(t, bytes)| TextureCopy::record(&ctx.device, &mut encoder, t, bytes));
            let level_copies: Vec<_> = levels
                .iter()
                .map(|l| {
                    [(l.position_texture(), 16), (l.flux_texture(), 8)]
                        .map(|(t, bytes)| TextureCopy::record(&ctx.device, &mut encoder, t, bytes))
                })
                .collect();
            ctx.queue.submit([encoder.finish()]);
            (copies, level_copies)
        })
        .expect("no GPU error");
    let [position, normal, flux] = copies.map(|c| c.read(ctx).expect("read back"));
    let f32s = |b: &[u8]| -> Texels {
        bytemuck::pod_collect_to_vec::<u8, f32>(b)
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect()
    };
    let f16s = |b: &[u8]| -> Texels {
        bytemuck::pod_collect_to_vec::<u8, u16>(b)
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]].map(lamina_core::color::f16_to_f32))
            .collect()
    };
    let vpl_levels = levels
        .iter()
        .zip(level_copies)
        .map(|(l, [p, f])| VplLevelTexels {
            side: l.side(),
            unit: l.unit(),
            position: f32s(&p.read(ctx).expect("read back")),
            flux: f16s(&f.read(ctx).expect("read back")),
        })
        .collect();
    ((f32s(&position), f16s(&normal), f16s(&flux)), vpl_levels)
}

/// The error of `actual` against `expected`, frames of `scene` from its camera at `size`, over
/// the pixels that show a surface (R1's CPU G-buffer, which R2's images are computed at): the
/// background, black in both GI views, would dilute the RMSE. Says both RMSEs on stderr.
pub fn surface_error(
    scene: &Scene,
    (width, height): (u32, u32),
    actual: &[u8],
    expected: &[u8],
) -> ImageError {
    let surface: Vec<bool> =
        lamina_core::reference::indirect::cpu_receivers(scene, &scene.camera, width, height)
            .iter()
            .map(Option::is_some)
            .collect();
    let all = compare_rgba8(actual, expected).expect("same size");
    let err = lamina_core::metrics::compare_rgba8_where(actual, expected, &surface)
        .expect("same size, surfaces in view");
    eprintln!(
        "{} of {} pixels are surfaces: RMSE {:.3} over them, {:.3} over the frame",
        surface.iter().filter(|&&s| s).count(),
        surface.len(),
        err.rmse,
        all.rmse
    );
    err
}

/// Linear RGB of an sRGB8 RGBA image, pixel by pixel.
pub fn linear(rgba: &[u8]) -> Vec<[f32; 3]> {
    rgba.chunks_exact(4)
        .map(|p| [0, 1, 2].map(|k| srgb_to_linear(f32::from(p[k]) / 255.0)))
        .collect()
}
