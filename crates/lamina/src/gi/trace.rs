//! The indirect shadow (Yang & McKee, "Real-Time OIT and Indirect Illumination using
//! Direct3D 11", SIGGRAPH 2010 Advances course; Gruen, "Real-Time One-Bounce Indirect
//! Illumination and Shadows using Ray Tracing", GPU Pro 2): at `frame / shadow_divisor`, each
//! pixel traces [`GiSettings::rays`] segments per light from its receiver toward texels of its
//! `K × K` RSM kernel through the blocker grid ([`super::grid`]) and sums the VPL term of those
//! a blocker triangle crosses (the light the gather counted but should not have) and, beside
//! it, the luminance of the term of all of them (the same rays' unshadowed estimate). The
//! composite shades the indirect light less the blocked *fraction* of the two, a ratio
//! estimator we use instead of the talk's subtraction of the blocked light, for variance (see
//! [`super::composite`]).
//!
//! # Implementation details
//!
//! - Pixel `s` of the pass stands for the full-resolution pixel `min(s·divisor + divisor/2,
//!   size − 1)` (`lowres.wgsl`, as the gather), whose G-buffer position and normal are the
//!   receiver. Receivers outside a light's RSM get nothing from it, as in the gather.
//! - The kernel is the gather's, clipped to the map ([`clipped_kernel`]): `kw × kh` texels.
//!   [`strata`] cuts it into `min(rays, kw·kh)` rectangles that partition it; each gets one ray,
//!   to the texel `(position · stride) mod size` per axis of the stratum, `position` the pixel's
//!   and `stride` about `size / φ` and prime to it ([`stratum_step`], [`ray_texels`]; the shader
//!   implements the same rule), so that neighbouring pixels' rays spread over the whole
//!   stratum rather than a corner of it; a blocked ray adds its VPL's term times its stratum's texel
//!   count. The weights add up to the kernel's texels exactly, so the sum is an unbiased
//!   stratified estimate of the kernel's blocked light whatever the strata's sizes (a kernel
//!   clipped at the map's edge, a ray count that does not divide it); neighbouring pixels
//!   visit different texels of each stratum and the bilateral upsample averages them. Rays to
//!   empty texels or with a zero term add nothing, and keep their weight out of the sum.
//! - With the pyramid gather the "kernel" is the whole reduced map, the same for every pixel:
//!   its strata, strides and weights are computed here once a frame ([`strata`],
//!   [`stratum_stride`]) into a table the shader reads, so a ray costs no integer division but
//!   its step (`(pixel · stride) mod size`, equal to [`stratum_step`]'s).
//!   The pyramid's rays can be shared out over the upsample window
//!   ([`GiSettings::shared_rays`], `pyramid_strata`), and play Russian roulette
//!   ([`GiSettings::shadow_roulette`]): the unshadowed sum first, then a ray whose share of it
//!   is below the bar walks with probability share / bar, its blocked light weighted by the
//!   inverse (`trace.wgsl`).
//! - With [`GiSettings::importance_rays`] the pyramid's rays are drawn instead from the
//!   receiver's own gather taps (`pyramid_taps.wgsl`, the same dithered cells, blocks and
//!   texels as its gather) in proportion to the light each brings: the taps are dealt in turn
//!   to `rays` groups, each keeps one by weighted reservoir sampling, and its ray counts the
//!   group's luminance total over the kept tap's (`importance_rays.wgsl`). The unshadowed sum
//!   is then the taps' exact total; no strata table is bound (the program's `RAYS` variant).
//! - A ray is the open segment from the receiver to the VPL, both moved along their normals by
//!   [`NORMAL_OFFSET`] of the grid's diagonal so neither surface blocks its own ray. It walks
//!   the grid with `grid_walk.wgsl` (3D DDA, Möller–Trumbore, a mailbox of recent triangles).
//! - `blocked` holds in rgb `(1/π) Σ_blocked w Φ sat(N_p·D) sat(N_L·−D) / max(d², r_min²)`
//!   (`w` the ray's stratum's texel count) and in a `(1/π) Σ_all w Y(Φ sat(N_p·D) sat(N_L·−D)
//!   / max(d², r_min²))` (`Y` the Rec. 709 luminance `0.2126 r + 0.7152 g + 0.0722 b`), both
//!   summed over the lights, without the receiver's albedo (see [`crate::gi`]); never
//!   negative. A receiver with nothing traced (the background, no blocker triangles) has 0 in
//!   both.

use crate::gi::compute::compute_pipeline;
use crate::gi::grid::BlockerGrid;
use crate::gi::kernel::KernelPass;
use crate::gi::resources::GiResources;
use crate::gpu::Context;
use crate::{Error, Result};
use lamina_core::gi::{GatherMode, GiSettings};

/// The Rec. 709 luminance weights of the trace's unshadowed sum and the composite's blocked
/// fraction (`LUMINANCE` in `trace.wgsl` and `composite.wgsl`).
pub const LUMINANCE: [f32; 3] = [0.2126, 0.7152, 0.0722];

/// How far a ray's ends move off their surfaces along the normals, as a fraction of the
/// blocker grid's diagonal.
pub const NORMAL_OFFSET: f32 = 1e-3;

/// One stratum of a clipped kernel: its first texel and its size, both relative to the
/// kernel's first texel. `strata` in `trace.wgsl` enumerates the same ones in the same order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stratum {
    /// The stratum's first texel, from the kernel's first texel.
    pub offset: [u32; 2],
    /// The stratum's width and height in texels.
    pub size: [u32; 2],
}

impl Stratum {
    /// The texels the stratum holds: the weight of the ray that stands for it.
    pub fn texels(&self) -> u32 {
        self.size[0] * self.size[1]
    }
}

/// The row bands of the strata of a `kw × kh` kernel cut into `n ≤ kw·kh` strata: the most
/// rows with `rows²·kw ≤ n·kh` (strata about square in texels), then clamped to
/// `⌈n / kw⌉ ..= min(n, kh)` so that every band is at least one texel tall and holds between
/// one and `kw` strata. `strata_rows` in `trace.wgsl`.
fn strata_rows(kw: u32, kh: u32, n: u32) -> u32 {
    let mut rows = 1;
    while (rows + 1) * (rows + 1) * kw <= n * kh {
        rows += 1;
    }
    rows.clamp(n.div_ceil(kw), n.min(kh))
}

/// The strata of a `kw × kh` kernel for `rays` rays: exactly `min(rays, kw·kh)` rectangles
/// that partition the kernel. Band `i` of `strata_rows` bands spans rows
/// `⌊i·kh/rows⌋ .. ⌊(i+1)·kh/rows⌋` and holds `⌊(i+1)·n/rows⌋ − ⌊i·n/rows⌋` strata, which
/// split its columns the same way. Strata differ in size by at most a texel per axis within a
/// band, and the ray of each is weighted by its own texel count, so the sum over the strata
/// counts every kernel texel once.
pub fn strata(extent: [u32; 2], rays: u32) -> Vec<Stratum> {
    let [kw, kh] = extent;
    let n = rays.min(kw * kh);
    if n == 0 {
        return Vec::new();
    }
    let rows = strata_rows(kw, kh, n);
    let split = |i: u32, parts: u32, total: u32| (i * total / parts, (i + 1) * total / parts);
    (0..rows)
        .flat_map(|i| {
            let (y0, y1) = split(i, rows, kh);
            let (c0, c1) = split(i, rows, n);
            let cols = c1 - c0;
            (0..cols).map(move |c| {
                let (x0, x1) = split(c, cols, kw);
                Stratum {
                    offset: [x0, y0],
                    size: [x1 - x0, y1 - y0],
                }
            })
        })
        .collect()
}

/// The kernel of a receiver whose RSM texel is `centre` (`K = kernel` texels per axis, offsets
/// `−K/2 ..= K − K/2 − 1`), clipped to a `size²` map: its first texel and its extent, or `None`
/// when nothing of it is on the map. The shader's `blocked_light` clips the same way.
pub fn clipped_kernel(centre: [i64; 2], kernel: u32, size: u32) -> Option<([u32; 2], [u32; 2])> {
    let k = i64::from(kernel);
    let last = i64::from(size) - 1;
    let lo = centre.map(|c| (c - k / 2).max(0));
    let hi = centre.map(|c| (c + k - k / 2 - 1).min(last));
    if hi[0] < lo[0] || hi[1] < lo[1] {
        return None;
    }
    let u = |v: i64| u32::try_from(v).ok();
    Some((
        [u(lo[0])?, u(lo[1])?],
        [u(hi[0] - lo[0] + 1)?, u(hi[1] - lo[1] + 1)?],
    ))
}

/// The step between the texels that neighbouring pixels visit in a stratum `size` texels
/// wide: the integer nearest `size / φ` (φ the golden ratio) that is prime to `size`, at least
/// one. `stratum_stride` in `trace.wgsl`.
pub fn stratum_stride(size: u32) -> u32 {
    let gcd = |mut a: u32, mut b: u32| {
        while b != 0 {
            (a, b) = (b, a % b);
        }
        a
    };
    // 1/φ in 16-bit fixed point: 0.6180 × 65536 = 40503.
    let mut stride = ((u64::from(size) * 40503 + 32768) >> 16).max(1) as u32;
    while gcd(stride, size) != 1 {
        stride += 1;
    }
    stride
}

/// The texel a pixel at dither coordinate `pixel` visits in a stratum `size` texels wide along
/// one axis: `(pixel · stride) mod size` ([`stratum_stride`]). As `pixel` runs over any `size`
/// consecutive values it visits every texel once (the stride is prime to `size`), and any few
/// consecutive pixels visit texels spread over the whole stratum (a golden-ratio Weyl
/// sequence), so a small upsample neighbourhood already samples every part of each stratum.
pub fn stratum_step(pixel: u32, size: u32) -> u32 {
    (pixel % size) * stratum_stride(size) % size
}

/// One shadow ray of a pixel: the kernel texel it goes to and its weight, the texel count of
/// the stratum it stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RayTexel {
    /// The RSM texel (absolute).
    pub texel: [u32; 2],
    /// The texels of its stratum.
    pub weight: u32,
}

/// The rays of one pixel for a kernel clipped to the map whose first texel is `first` and
/// whose size is `extent`, `rays` asked for, at dither position `pixel` (the pass's pixel):
/// one per stratum of [`strata`], to the texel [`stratum_step`] picks within it per axis,
/// weighted by the stratum's texel count. Over the pixels of a stratum-sized block every texel
/// of a stratum is visited once, so the weighted sum is an unbiased stratified estimate of the
/// kernel's sum (weights add up to `kw·kh` exactly).
pub fn ray_texels(first: [u32; 2], extent: [u32; 2], rays: u32, pixel: [u32; 2]) -> Vec<RayTexel> {
    strata(extent, rays)
        .into_iter()
        .map(|s| RayTexel {
            texel: [0, 1].map(|a| first[a] + s.offset[a] + stratum_step(pixel[a], s.size[a])),
            weight: s.texels(),
        })
        .collect()
}

/// `PyramidStratum` in `trace.wgsl`: a stratum of the whole reduced map, its step's strides
/// and its ray's weight.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct GpuStratum {
    pub(crate) origin: [u32; 2],
    pub(crate) size: [u32; 2],
    pub(crate) stride: [u32; 2],
    pub(crate) weight: f32,
    pub(crate) pad: u32,
}

/// `PyramidStrata`'s header in `trace.wgsl`: how the pyramid trace's rays are shared out over
/// the upsample window ([`pyramid_strata`]); the strata follow it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct GpuRaySharing {
    /// The window's side `N` in pass pixels: the upsample averages `N × N` of them.
    pub(crate) window: u32,
    /// The ray classes `M`: pixel class `c` (of `N²`) traces the strata `j ≡ c mod M`.
    pub(crate) classes: u32,
}

/// The strata of a reduced map of `cells²` for `rays` rays, as the pyramid trace reads them
/// (the same for every pixel: [`strata`] and [`stratum_stride`] per axis), shared out over
/// the `window × window` pass pixels the bilateral upsample averages (interleaved sampling,
/// Keller & Heidrich 2001, as the talk's dithered gather): the pixel of class
/// `c = (x mod N) + N·(y mod N)` traces the strata `j ≡ c (mod M)`, `M = min(strata, N²)`, so
/// each window traces every stratum `m_j = #{c < N² : c ≡ j mod M}` times and each pixel
/// `⌈strata / N²⌉` rays at most. Weighting a ray by its stratum's texel count times `N² / m_j`
/// makes the window's mean the stratified estimate of the whole map. A window of 1 is every
/// stratum at every pixel.
fn pyramid_strata(cells: u32, rays: u32, window: u32) -> (GpuRaySharing, Vec<GpuStratum>) {
    let strata = strata([cells, cells], rays);
    let pixels = window * window;
    let classes = (strata.len() as u32).min(pixels);
    let traced = |j: u32| (0..pixels).filter(|c| c % classes == j % classes).count() as u32;
    let table = strata
        .into_iter()
        .zip(0u32..)
        .map(|(s, j)| GpuStratum {
            origin: s.offset,
            size: s.size,
            stride: s.size.map(stratum_stride),
            weight: (s.texels() * pixels) as f32 / traced(j) as f32,
            pad: 0,
        })
        .collect();
    (GpuRaySharing { window, classes }, table)
}

/// The pyramid trace's strata: their buffer (room for `rays` of them), written for the
/// reduced map's size at each frame, and the layout of its `@group(1)`.
struct StrataTable {
    buffer: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    rays: u32,
    /// The upsample window's side the rays are shared out over (1: not shared).
    window: u32,
}

/// The indirect shadow pass and its `blocked` output at `frame / shadow_divisor`.
pub struct IndirectShadow {
    /// The kernel pass; its output holds the rays' sums (`Rgba16Float`, without the
    /// receiver's albedo): rgb the blocked light, a the unshadowed luminance.
    pub pass: KernelPass,
    /// The strata of [`GatherMode::Pyramid`] (the local kernel's vary per pixel: the shader
    /// cuts them).
    strata: Option<StrataTable>,
}

impl IndirectShadow {
    /// The pass for a `width × height` frame; its grid bind groups come from a
    /// [`BlockerGrid`] (any, since their layouts are the same).
    pub fn new(ctx: &Context, settings: &GiSettings, width: u32, height: u32) -> Result<Self> {
        settings
            .validate()
            .map_err(|reason| Error::invalid(crate::error::Setting::Gi, reason))?;
        ctx.check_size(width, height)?;
        let s = settings;
        let rays = if s.importance_rays {
            "importance"
        } else {
            "strata"
        };
        let program =
            crate::shaders::program("gi.shadow", &[("GATHER", s.gather.name()), ("RAYS", rays)])?;
        let strata_layout = (s.gather == GatherMode::Pyramid && !s.importance_rays).then(|| {
            crate::gpu::binding::layout(
                &ctx.device,
                "gi.shadow.strata.layout",
                &[crate::gi::compute::compute_layout_entry::storage(0)],
            )
        });
        let pass = KernelPass::new(
            ctx,
            program,
            "gi.shadow.blocked",
            (width, height),
            [
                s.shadow_divisor.at((width, height)),
                s.kernel,
                s.rays,
                s.rsm_size,
            ],
            [
                s.distance_guard,
                NORMAL_OFFSET,
                s.shadow_roulette,
                s.dither as f32,
            ],
            |layout| {
                compute_pipeline(
                    ctx,
                    program,
                    "cs_trace",
                    &[
                        Some(layout),
                        strata_layout.as_ref(),
                        Some(&BlockerGrid::layout(ctx)),
                        Some(&BlockerGrid::lists_layout(ctx)),
                    ],
                )
            },
        )?;
        let strata = strata_layout.map(|layout| {
            let buffer = crate::gi::compute::params_buffer(
                &ctx.device,
                "gi.shadow.strata",
                std::mem::size_of::<GpuRaySharing>()
                    + s.rays as usize * std::mem::size_of::<GpuStratum>(),
            );
            StrataTable {
                buffer,
                layout,
                rays: s.rays,
                window: if s.shared_rays { s.dither } else { 1 },
            }
        });
        Ok(Self { pass, strata })
    }

    /// The pass's size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.pass.size()
    }

    /// The rays' sums: rgb the blocked light, a the unshadowed luminance.
    pub fn blocked_view(&self) -> &wgpu::TextureView {
        self.pass.view()
    }

    /// Bytes of the output texture, the parameters and the pyramid strata.
    pub fn memory_bytes(&self) -> u64 {
        self.pass.memory_bytes() + self.strata.as_ref().map_or(0, |t| t.buffer.size())
    }

    /// Records the trace (timestamp scope `gi.shadow`) against `grid` as built earlier in the
    /// same submission. Fails when the grid was never built.
    pub fn encode(
        &self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        res: &GiResources,
        grid: &BlockerGrid,
    ) -> Result<()> {
        let (grid_group, lists_group) = grid.read_groups().ok_or_else(|| {
            Error::invalid(
                crate::error::Setting::SceneUpload,
                "the indirect shadow needs a built blocker grid",
            )
        })?;
        let strata_group = self.strata.as_ref().map(|table| {
            // One stratum per ray, fewer where the map has fewer cells: the binding covers
            // exactly those written, as the shader loops over its length.
            let (sharing, strata) = pyramid_strata(res.vpl_cells.0, table.rays, table.window);
            let mut bytes = bytemuck::bytes_of(&sharing).to_vec();
            bytes.extend_from_slice(bytemuck::cast_slice(&strata));
            ctx.queue.write_buffer(&table.buffer, 0, &bytes);
            crate::gpu::binding::group(
                &ctx.device,
                "gi.shadow.strata.bind_group",
                &table.layout,
                &[(
                    0,
                    wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: &table.buffer,
                        offset: 0,
                        size: wgpu::BufferSize::new(bytes.len() as u64),
                    }),
                )],
            )
        });
        let mut groups = vec![(2, &grid_group), (3, &lists_group)];
        if let Some(group) = &strata_group {
            groups.push((1, group));
        }
        self.pass.record(ctx, encoder, res, &groups);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pyramid trace's table sends each pixel's rays where [`ray_texels`] does, with the
    /// same weights, in the same order: `origin + (pixel · stride) mod size` per axis, for
    /// reduced maps of 1 to 32 cells a side and 1 to 256 rays.
    #[test]
    fn the_pyramid_strata_table_picks_the_texels_of_ray_texels() {
        for cells in [1u32, 2, 7, 16, 32] {
            for rays in [1u32, 4, 9, 10, 64, 256] {
                let (_, table) = pyramid_strata(cells, rays, 1);
                assert_eq!(table.len() as u32, rays.min(cells * cells));
                for pixel in [
                    [0u32, 0],
                    [1, 0],
                    [5, 3],
                    [639, 399],
                    [1279, 17],
                    [8191, 8191],
                ] {
                    let expected = ray_texels([0, 0], [cells, cells], rays, pixel);
                    let got: Vec<RayTexel> = table
                        .iter()
                        .map(|s| RayTexel {
                            texel: [0, 1].map(|a| s.origin[a] + pixel[a] * s.stride[a] % s.size[a]),
                            weight: s.weight as u32,
                        })
                        .collect();
                    assert_eq!(got, expected, "{cells} cells, {rays} rays, pixel {pixel:?}");
                }
            }
        }
    }

    /// Shared out over an `N × N` window, every stratum is traced by `m_j ≥ 1` of the window's
    /// pixel classes, no pixel traces more than `⌈strata / N²⌉` rays, and the window's mean of
    /// the weights a stratum's rays carry is its cell count: the window's mean estimate of any
    /// per-cell value summed over the map is exact where the value is constant per stratum.
    /// Windows of 1 to 5 at offsets 0 to N − 1, maps of 1 to 32 cells, 1 to 256 rays.
    #[test]
    fn shared_rays_weigh_each_stratum_by_its_cells_over_the_window() {
        for window in 1u32..=5 {
            for cells in [1u32, 2, 7, 32] {
                for rays in [1u32, 4, 9, 10, 16, 25, 64, 256] {
                    let (sharing, table) = pyramid_strata(cells, rays, window);
                    let exact = strata([cells, cells], rays);
                    assert_eq!(sharing.window, window);
                    let pixels = window * window;
                    let per_pixel = (exact.len() as u32).div_ceil(pixels);
                    for origin in 0..window {
                        let mut weight = vec![0.0f64; table.len()];
                        for y in origin..origin + window {
                            for x in origin + 3..origin + 3 + window {
                                let first = (x % window + window * (y % window)) % sharing.classes;
                                let traced: Vec<usize> = (first as usize..table.len())
                                    .step_by(sharing.classes as usize)
                                    .collect();
                                assert!(
                                    traced.len() as u32 <= per_pixel,
                                    "{window} {cells} {rays}"
                                );
                                for j in traced {
                                    weight[j] += f64::from(table[j].weight);
                                }
                            }
                        }
                        for (j, s) in exact.iter().enumerate() {
                            let mean = weight[j] / f64::from(pixels);
                            assert!(
                                (mean - f64::from(s.texels())).abs() < 1e-4,
                                "window {window}, {cells} cells, {rays} rays, stratum {j}: {mean}"
                            );
                        }
                    }
                }
            }
        }
    }

    /// Every texel of the clipped kernel is in exactly one stratum, there are `min(rays,
    /// texels)` strata, none empty, and their weights sum to the kernel's texel count: for
    /// kernels of 1 to 80 texels per axis clipped at every side and corner of maps of 16 and
    /// 64 texels, and ray counts from 1 to past the kernel's size.
    #[test]
    fn strata_partition_the_clipped_kernel_exactly() {
        let mut cases = 0;
        for size in [16u32, 64] {
            for kernel in [1u32, 2, 3, 5, 8, 12, 13, 33, 64, 80] {
                let kernel = kernel.min(size);
                let edge = i64::from(size) - 1;
                for centre in [[0, 0], [edge, edge], [0, edge], [3, 9], [edge / 2, 1]] {
                    let (first, extent) = clipped_kernel(centre, kernel, size).expect("on the map");
                    for a in 0..2 {
                        assert!(first[a] + extent[a] <= size && extent[a] >= 1);
                        assert!(extent[a] <= kernel);
                    }
                    let texels = extent[0] * extent[1];
                    for rays in [1u32, 2, 3, 4, 5, 7, 8, 9, 10, 16, 17, 64, 255, 256] {
                        let strata = strata(extent, rays);
                        assert_eq!(strata.len() as u32, rays.min(texels));
                        let mut owner = vec![usize::MAX; texels as usize];
                        for (i, s) in strata.iter().enumerate() {
                            assert!(s.texels() >= 1, "{extent:?} {rays}: empty stratum {s:?}");
                            for y in s.offset[1]..s.offset[1] + s.size[1] {
                                for x in s.offset[0]..s.offset[0] + s.size[0] {
                                    assert!(x < extent[0] && y < extent[1], "{s:?} outside");
                                    let cell = &mut owner[(y * extent[0] + x) as usize];
                                    assert_eq!(*cell, usize::MAX, "{extent:?} {rays}: overlap");
                                    *cell = i;
                                }
                            }
                        }
                        assert!(owner.iter().all(|&o| o != usize::MAX), "{extent:?} {rays}");
                        let weights: u32 = strata.iter().map(Stratum::texels).sum();
                        assert_eq!(weights, texels);
                        cases += 1;
                    }
                }
            }
        }
        assert_eq!(cases, 2 * 10 * 5 * 14);
    }

    #[test]
    fn strata_are_about_square() {
        let sizes = |extent, rays| -> Vec<[u32; 2]> {
            strata(extent, rays).iter().map(|s| s.size).collect()
        };
        assert_eq!(sizes([81, 81], 9), vec![[27, 27]; 9]);
        assert_eq!(sizes([64, 64], 16), vec![[16, 16]; 16]);
        assert_eq!(sizes([80, 20], 4), vec![[20, 20]; 4]);
        assert_eq!(sizes([1, 9], 9), vec![[1, 1]; 9]);
        // 8 rays over a square: two bands of four.
        assert_eq!(sizes([8, 8], 8), vec![[2, 4]; 8]);
        // 9 rays over a 64-texel kernel clipped to 40 × 64: three bands of three.
        let s = sizes([40, 64], 9);
        assert!(s
            .iter()
            .all(|&[w, h]| (13..=14).contains(&w) && (21..=22).contains(&h)));
    }

    /// Over the pixels of a block as large as the strata, each ray's texel visits every texel
    /// of its stratum once: averaged over the block, the weighted estimate of the kernel's
    /// sum of any per-texel value is that sum exactly.
    #[test]
    fn the_dithered_estimate_averages_to_the_kernel_sum() {
        let (first, extent) = ([5, 7], [23, 17]);
        let value = |t: [u32; 2]| f64::from((t[0] * 7 + t[1] * 3) % 11) + 0.5;
        let exact: f64 = (0..extent[1])
            .flat_map(|y| (0..extent[0]).map(move |x| [first[0] + x, first[1] + y]))
            .map(value)
            .sum();
        for rays in [1, 4, 9, 10] {
            let strata = strata(extent, rays);
            // A block whose side every stratum's size divides.
            let (bw, bh) = strata.iter().fold((1u32, 1u32), |(w, h), s| {
                (lcm(w, s.size[0]), lcm(h, s.size[1]))
            });
            let mut total = 0.0;
            for py in 0..bh {
                for px in 0..bw {
                    total += ray_texels(first, extent, rays, [px, py])
                        .iter()
                        .map(|r| f64::from(r.weight) * value(r.texel))
                        .sum::<f64>();
                }
            }
            let mean = total / f64::from(bw * bh);
            assert!(
                (mean - exact).abs() <= 1e-9 * exact,
                "{rays}: {mean} vs {exact}"
            );
        }
    }

    fn lcm(a: u32, b: u32) -> u32 {
        let gcd = |mut a: u32, mut b: u32| {
            while b != 0 {
                (a, b) = (b, a % b);
            }
            a
        };
        a / gcd(a, b) * b
    }

    /// For every stratum width from 1 to 200: the stride is prime to the width (so any `width`
    /// consecutive pixels visit every texel once), and any 4 consecutive pixels (a dither
    /// neighbourhood's row) leave no gap between the texels they visit wider than half the
    /// stratum plus a texel, where `pixel mod width` leaves `width − 4`.
    #[test]
    fn stratum_steps_permute_the_stratum_and_spread_over_it() {
        assert_eq!(stratum_stride(1), 1);
        assert_eq!(stratum_stride(21), 13);
        for width in 1u32..=200 {
            let mut seen = vec![false; width as usize];
            for pixel in 1000..1000 + width {
                let t = stratum_step(pixel, width);
                assert!(t < width && !seen[t as usize], "{width}: {pixel} -> {t}");
                seen[t as usize] = true;
            }
            if width < 8 {
                continue;
            }
            for start in 0..width {
                let mut visited: Vec<u32> =
                    (start..start + 4).map(|p| stratum_step(p, width)).collect();
                visited.sort_unstable();
                // Gaps between the visited texels, the wrap-around one included.
                let gap = visited
                    .windows(2)
                    .map(|w| w[1] - w[0])
                    .chain([visited[0] + width - visited[3]])
                    .max()
                    .expect("four texels");
                assert!(gap <= width / 2 + 1, "{width} from {start}: {visited:?}");
            }
        }
    }

    #[test]
    fn kernels_off_the_map_are_none() {
        assert_eq!(clipped_kernel([-10, 3], 4, 16), None);
        assert_eq!(clipped_kernel([3, 20], 4, 16), None);
        assert_eq!(clipped_kernel([0, 0], 4, 16), Some(([0, 0], [2, 2])));
        assert_eq!(clipped_kernel([15, 8], 5, 16), Some(([13, 6], [3, 5])));
    }
}
