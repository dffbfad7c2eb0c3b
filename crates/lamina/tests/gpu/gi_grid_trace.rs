//! The indirect shadow trace on a synthetic G-buffer and RSM (so the expected light is known in
//! closed form): receivers on a floor, VPLs on a ceiling facing down, and plates between them.
//! With nothing between, the blocked light is exactly zero; with a plate over everything, it is
//! the full VPL term of the traced texels; with half a plate, it is the term of the rays that
//! the exact CPU visibility (`lamina_core::geometry::Bvh`) finds blocked. In every case the
//! alpha channel is the luminance of the VPL term of all the traced rays, blocked or not.

use crate::common;

use glam::{Mat4, Vec3, Vec4};
use lamina::gi::grid::BlockerGrid;
use lamina::gi::trace::{clipped_kernel, ray_texels, IndirectShadow, LUMINANCE, NORMAL_OFFSET};
use lamina::gi::GiResources;
use lamina::gpu::profiler::PassTimer;
use lamina::gpu::readback::TextureCopy;
use lamina::gpu::Context;
use lamina::raster::opaque_triangles::BlockerTriangles;
use lamina_core::color::{f16_to_f32, f32_to_f16};
use lamina_core::geometry::{Bvh, Triangle};
use lamina_core::gi::{GatherMode, GiSettings};
use lamina_core::layout::GpuRsmLight;

/// Frame size, shadow divisor, RSM size.
const FRAME: u32 = 32;
const DIVISOR: u32 = 2;
const RSM: u32 = 16;
const FLUX: [f32; 3] = [1.0, 0.5, 0.25];

fn settings() -> GiSettings {
    GiSettings {
        // The talk's local kernel: what R1 sums.
        gather: GatherMode::Local,
        rsm_size: RSM,
        kernel: 12,
        dither: 2,
        rays: 9,
        grid: 8,
        shadow_divisor: lamina_core::gi::Divisor::Fixed(DIVISOR),
        distance_guard: 0.1,
        ..GiSettings::default()
    }
}

/// Receivers on the floor y = 0 over the unit square, one per frame pixel, facing up.
fn receiver(pixel: [u32; 2]) -> Vec3 {
    Vec3::new(
        (pixel[0] as f32 + 0.5) / FRAME as f32,
        0.0,
        (pixel[1] as f32 + 0.5) / FRAME as f32,
    )
}

/// VPLs on the ceiling y = 1 over the unit square, one per RSM texel, facing down.
fn vpl(texel: [u32; 2]) -> Vec3 {
    Vec3::new(
        (texel[0] as f32 + 0.5) / RSM as f32,
        1.0,
        (texel[1] as f32 + 0.5) / RSM as f32,
    )
}

/// The light's projection: straight down, x → u and z → v over the unit square.
fn view_proj() -> Mat4 {
    // ndc.x = 2x − 1, ndc.y = 1 − 2z, depth 0.5.
    Mat4::from_cols(
        Vec4::new(2.0, 0.0, 0.0, 0.0),
        Vec4::new(0.0, 0.0, 0.0, 0.0),
        Vec4::new(0.0, -2.0, 0.0, 0.0),
        Vec4::new(-1.0, 1.0, 0.5, 1.0),
    )
}

fn texture(ctx: &Context, label: &str, format: wgpu::TextureFormat, size: u32) -> wgpu::Texture {
    ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size,
            height: size,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}

/// The view the GI passes expect: `D2`, or a one-layer `D2Array` for the RSM.
fn view(texture: &wgpu::Texture, array: bool) -> wgpu::TextureView {
    texture.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(if array {
            wgpu::TextureViewDimension::D2Array
        } else {
            wgpu::TextureViewDimension::D2
        }),
        ..Default::default()
    })
}

fn upload(ctx: &Context, texture: &wgpu::Texture, bytes: &[u8], bytes_per_texel: u32) {
    ctx.queue.write_texture(
        texture.as_image_copy(),
        bytes,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(texture.width() * bytes_per_texel),
            rows_per_image: Some(texture.height()),
        },
        texture.size(),
    );
}

fn f32_texels(size: u32, f: impl Fn([u32; 2]) -> [f32; 4]) -> Vec<u8> {
    let texels: Vec<[f32; 4]> = (0..size * size).map(|i| f([i % size, i / size])).collect();
    bytemuck::cast_slice(&texels).to_vec()
}

fn f16_texels(size: u32, f: impl Fn([u32; 2]) -> [f32; 4]) -> Vec<u8> {
    let texels: Vec<[u16; 4]> = (0..size * size)
        .map(|i| f([i % size, i / size]).map(f32_to_f16))
        .collect();
    bytemuck::cast_slice(&texels).to_vec()
}

/// Runs the grid and the trace over `blockers`, with receivers where `covered` says (the
/// background elsewhere), and returns per shadow pixel the blocked light (rgb) and the
/// unshadowed luminance (a) of its rays.
fn trace(
    ctx: &Context,
    blockers: &[Triangle],
    covered: impl Fn([u32; 2]) -> bool,
) -> Vec<[f32; 4]> {
    use wgpu::TextureFormat as F;
    let s = settings();
    let g_position = texture(ctx, "test.g.position", F::Rgba32Float, FRAME);
    let g_normal = texture(ctx, "test.g.normal", F::Rgba16Float, FRAME);
    let r_position = texture(ctx, "test.rsm.position", F::Rgba32Float, RSM);
    let r_normal = texture(ctx, "test.rsm.normal", F::Rgba16Float, RSM);
    let r_flux = texture(ctx, "test.rsm.flux", F::Rgba16Float, RSM);
    let r_depth = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("test.rsm.depth"),
        size: wgpu::Extent3d {
            width: RSM,
            height: RSM,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: F::Depth32Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    upload(
        ctx,
        &g_position,
        &f32_texels(FRAME, |p| {
            let r = receiver(p);
            [r.x, r.y, r.z, if covered(p) { 1.0 } else { 0.0 }]
        }),
        16,
    );
    upload(
        ctx,
        &g_normal,
        &f16_texels(FRAME, |_| [0.0, 1.0, 0.0, 0.0]),
        8,
    );
    upload(
        ctx,
        &r_position,
        &f32_texels(RSM, |t| {
            let v = vpl(t);
            [v.x, v.y, v.z, 1.0]
        }),
        16,
    );
    upload(
        ctx,
        &r_normal,
        &f16_texels(RSM, |_| [0.0, -1.0, 0.0, 0.0]),
        8,
    );
    upload(
        ctx,
        &r_flux,
        &f16_texels(RSM, |_| [FLUX[0], FLUX[1], FLUX[2], 0.0]),
        8,
    );
    let lights = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("test.lights"),
        size: 64,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let light = GpuRsmLight {
        view_proj: view_proj().to_cols_array_2d(),
    };
    ctx.queue
        .write_buffer(&lights, 0, bytemuck::bytes_of(&light));
    let views = [
        view(&g_position, false),
        view(&g_normal, false),
        view(&r_position, true),
        view(&r_normal, true),
        view(&r_flux, true),
        r_depth.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            aspect: wgpu::TextureAspect::DepthOnly,
            ..Default::default()
        }),
    ];
    let timer = PassTimer::new(ctx);
    let res = GiResources {
        gbuffer_position: &views[0],
        gbuffer_normal: &views[1],
        rsm_position: &views[2],
        rsm_normal: &views[3],
        rsm_flux: &views[4],
        rsm_depth: &views[5],
        // The local gather's rays read no reduced map: the RSM stands in for it.
        vpl: [&views[2], &views[3], &views[4]],
        vpl_blocks: [&views[2], &views[3], &views[4]],
        vpl_cells: (RSM, 1),
        vpl_block: 1,
        lights: &lights,
        layers: 1,
        settings: &s,
        width: FRAME,
        height: FRAME,
        timer: &timer,
    };
    let tris = BlockerTriangles::from_triangles(ctx, blockers).expect("blockers");
    let grid = BlockerGrid::new(ctx, &s, blockers.len() as u64).expect("grid");
    let shadow = IndirectShadow::new(ctx, &s, FRAME, FRAME).expect("trace");
    assert_eq!(shadow.size(), (FRAME / DIVISOR, FRAME / DIVISOR));
    let copy = ctx
        .scoped("tracing", || {
            let mut encoder = ctx.device.create_command_encoder(&Default::default());
            grid.encode(
                ctx,
                &mut encoder,
                &tris,
                tris.grid_bounds.expect("bounds"),
                &timer,
            );
            shadow
                .encode(ctx, &mut encoder, &res, &grid)
                .expect("a built grid");
            let copy = TextureCopy::record(&ctx.device, &mut encoder, shadow.pass.texture(), 8);
            ctx.queue.submit([encoder.finish()]);
            copy
        })
        .expect("no GPU error");
    let bytes = copy.read(ctx).expect("read back");
    let halves: Vec<u16> = bytemuck::pod_collect_to_vec(&bytes);
    halves
        .chunks_exact(4)
        .map(|p| [p[0], p[1], p[2], p[3]].map(f16_to_f32))
        .collect()
}

/// The expected blocked light (rgb) and unshadowed luminance (a) at shadow pixel `s` when
/// `blocked(from, to)` decides each ray.
fn expected(s: [u32; 2], grid_diagonal: f32, blocked: impl Fn(Vec3, Vec3) -> bool) -> [f32; 4] {
    let settings = settings();
    let full = [s[0] * DIVISOR + DIVISOR / 2, s[1] * DIVISOR + DIVISOR / 2];
    let p = receiver(full);
    let n = Vec3::Y;
    // The receiver's texel and its kernel, clipped to the map.
    let uv = [p.x, p.z];
    let centre = uv.map(|u| ((u * RSM as f32).floor() as i64).min(RSM as i64 - 1));
    let (first, extent) = clipped_kernel(centre, settings.kernel, RSM).expect("on the map");
    let rays = ray_texels(first, extent, settings.rays, s);
    assert_eq!(
        rays.iter().map(|r| r.weight).sum::<u32>(),
        extent[0] * extent[1]
    );
    let offset = NORMAL_OFFSET * grid_diagonal;
    let r2 = settings.distance_guard * settings.distance_guard;
    let (mut sum, mut all) = (0.0f32, 0.0f32);
    for ray in rays {
        let v = vpl(ray.texel);
        let d = v - p;
        let d2 = d.length_squared();
        let dir = d / d2.sqrt();
        let weight = n.dot(dir).max(0.0) * (-Vec3::Y).dot(-dir).max(0.0);
        let term = ray.weight as f32 * weight / d2.max(r2);
        all += term;
        if weight > 0.0 && blocked(p + n * offset, v - Vec3::Y * offset) {
            sum += term;
        }
    }
    let luminance: f32 = (0..3).map(|k| LUMINANCE[k] * FLUX[k]).sum();
    let pi = std::f32::consts::PI;
    [
        FLUX[0] * sum / pi,
        FLUX[1] * sum / pi,
        FLUX[2] * sum / pi,
        luminance * all / pi,
    ]
}

fn plate(y: f32, x0: f32, x1: f32) -> [Triangle; 2] {
    let (a, b) = (Vec3::new(x0, y, -1.0), Vec3::new(x1, y, -1.0));
    let (c, d) = (Vec3::new(x1, y, 2.0), Vec3::new(x0, y, 2.0));
    [[a, b, c], [a, c, d]]
}

fn diagonal(blockers: &[Triangle]) -> f32 {
    let (lo, hi) = lamina_core::geometry::grid_bounds(blockers).expect("bounds");
    (hi - lo).length()
}

/// Compares every channel of `got` with `expected` and returns the sum of the expected red.
fn check(name: &str, got: &[[f32; 4]], expected: impl Fn([u32; 2]) -> [f32; 4]) -> f32 {
    let side = FRAME / DIVISOR;
    let mut total = 0.0;
    for (i, g) in got.iter().enumerate() {
        let s = [i as u32 % side, i as u32 / side];
        let e = expected(s);
        for c in 0..4 {
            // The output is f16: 2⁻¹⁰ relative, and a little for the sums' order.
            assert!(
                (g[c] - e[c]).abs() <= 2e-3 * e[c].abs() + 1e-6,
                "{name}: pixel {s:?} channel {c}: {} vs {}",
                g[c],
                e[c]
            );
        }
        total += e[0];
    }
    total
}

#[test]
fn nothing_between_blocks_nothing() {
    let ctx = common::context();
    // A plate above the VPLs and one below the floor: in the grid, between no receiver and VPL.
    let blockers: Vec<Triangle> = plate(1.5, -1.0, 2.0)
        .into_iter()
        .chain(plate(-0.5, -1.0, 2.0))
        .collect();
    let got = trace(&ctx, &blockers, |_| true);
    assert!(
        got.iter().all(|p| p[..3] == [0.0; 3]),
        "blocked light where nothing blocks"
    );
    let diag = diagonal(&blockers);
    check("nothing between", &got, |s| expected(s, diag, |_, _| false));
    assert!(got.iter().all(|p| p[3] > 0.0), "a pixel without light");
}

#[test]
fn a_plate_over_everything_blocks_the_full_term_and_background_gets_nothing() {
    let ctx = common::context();
    // Not −1 .. 2: that plate's diagonal x = z holds the midpoints of some receiver–VPL
    // segments exactly (they are dyadic), where a ray grazes the two triangles' shared edge
    // and floating-point Möller–Trumbore may miss both.
    let blockers = plate(0.5, -1.0, 2.5);
    // The left half of the frame is background.
    let got = trace(&ctx, &blockers, |p| p[0] >= FRAME / 2);
    let diag = diagonal(&blockers);
    let total = check("full plate", &got, |s| {
        if s[0] * DIVISOR + DIVISOR / 2 < FRAME / 2 {
            [0.0; 4]
        } else {
            expected(s, diag, |_, _| true)
        }
    });
    assert!(total > 0.1, "{total}");
}

#[test]
fn half_a_plate_blocks_what_exact_visibility_blocks() {
    let ctx = common::context();
    // Covers x < 0.47 at mid height, plus a small tilted triangle.
    let mut blockers: Vec<Triangle> = plate(0.5, -1.0, 0.47).to_vec();
    blockers.push([
        Vec3::new(0.6, 0.3, 0.6),
        Vec3::new(0.9, 0.35, 0.62),
        Vec3::new(0.7, 0.4, 0.9),
    ]);
    let got = trace(&ctx, &blockers, |_| true);
    let bvh = Bvh::new(blockers.clone());
    let diag = diagonal(&blockers);
    let full: f32 = (0..(FRAME / DIVISOR).pow(2))
        .map(|i| expected([i % 16, i / 16], diag, |_, _| true)[0])
        .sum();
    let part = check("half plate", &got, |s| {
        expected(s, diag, |a, b| bvh.segment_blocked(a, b))
    });
    eprintln!("blocked: {part:.3} of {full:.3} (full plate)");
    assert!(part > 0.2 * full && part < 0.8 * full, "{part} of {full}");
}

#[test]
fn the_grid_view_counts_the_triangles_of_the_cells_along_each_view_ray() {
    use lamina::gi::grid_view::{heat_colour, GridView};
    let ctx = common::context();
    // The plates of the other tests and a tilted triangle, seen from above and to the side.
    let mut blockers: Vec<Triangle> = plate(0.5, -1.0, 0.47).to_vec();
    blockers.extend(plate(-0.5, -1.0, 2.0));
    blockers.push([
        Vec3::new(0.6, 0.3, 0.6),
        Vec3::new(0.9, 0.35, 0.62),
        Vec3::new(0.7, 0.4, 0.9),
    ]);
    let eye = Vec3::new(0.3, 2.0, -1.5);
    let view_proj = Mat4::perspective_rh(1.0, 1.0, 0.1, 20.0)
        * Mat4::look_at_rh(eye, Vec3::new(0.5, 0.0, 0.5), Vec3::Y);
    // Surfaces on the floor y = 0 (the frame's receivers); the bottom-right quarter is
    // background.
    let background = |p: [u32; 2]| p[0] >= FRAME / 2 && p[1] >= FRAME / 2;
    let g_position = texture(
        &ctx,
        "test.g.position",
        wgpu::TextureFormat::Rgba32Float,
        FRAME,
    );
    upload(
        &ctx,
        &g_position,
        &f32_texels(FRAME, |p| {
            let r = receiver(p);
            [r.x, r.y, r.z, if background(p) { 0.0 } else { 1.0 }]
        }),
        16,
    );
    let s = settings();
    let tris = BlockerTriangles::from_triangles(&ctx, &blockers).expect("blockers");
    let grid = BlockerGrid::new(&ctx, &s, blockers.len() as u64).expect("grid");
    let heat = GridView::new(&ctx, FRAME, FRAME).expect("grid view");
    let timer = PassTimer::new(&ctx);
    let bounds = tris.grid_bounds.expect("bounds");
    let copy = ctx
        .scoped("grid view", || {
            let mut encoder = ctx.device.create_command_encoder(&Default::default());
            grid.encode(&ctx, &mut encoder, &tris, bounds, &timer);
            heat.encode(
                &ctx,
                &mut encoder,
                &grid,
                &view(&g_position, false),
                (eye.into(), view_proj),
                &timer,
            )
            .expect("a built grid");
            let copy = TextureCopy::record(&ctx.device, &mut encoder, &heat.texture, 8);
            ctx.queue.submit([encoder.finish()]);
            copy
        })
        .expect("no GPU error");
    let halves: Vec<u16> = bytemuck::pod_collect_to_vec(&copy.read(&ctx).expect("read back"));
    let cells = grid.read(&ctx).expect("read the grid").cells;
    let cpu = lamina_core::geometry::Grid::new(bounds.0.into(), bounds.1.into(), s.grid);
    let mut counted = 0.0;
    for (i, px) in halves.chunks_exact(4).enumerate() {
        let p = [i as u32 % FRAME, i as u32 / FRAME];
        let got = [px[0], px[1], px[2], px[3]].map(f16_to_f32);
        if background(p) {
            // Looking down past the floor, every background ray crosses the lower plate.
            assert!(got[3] >= 1.0, "background pixel {p:?}: {got:?}");
            continue;
        }
        let expected: usize = cpu
            .cells_on_segment(eye, receiver(p))
            .into_iter()
            .map(|c| cells[cpu.cell_index(c)].len())
            .sum();
        assert_eq!(got[3], expected as f32, "pixel {p:?}");
        let colour = heat_colour(expected as f32);
        for k in 0..3 {
            assert!(
                (got[k] - colour[k]).abs() < 2e-3,
                "pixel {p:?}: {got:?} vs {colour:?}"
            );
        }
        counted += got[3];
    }
    assert!(counted > 0.0);
    assert_eq!(heat_colour(0.0), [0.0; 3]);
    assert_eq!(heat_colour(256.0), [1.0; 3]);
    assert_eq!(heat_colour(1e6), [1.0; 3]);
}
