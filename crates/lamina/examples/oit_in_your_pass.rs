//! Exact OIT added to a plain wgpu app that owns its device, its pipelines and its targets.
//!
//! The app draws an opaque floor, then four overlapping transparent quads in an arbitrary
//! order with its own transparent pipeline, whose fragment shader returns Lamina's
//! `oit_store_blended(position, colour, coverage, mode)`. Lamina's `ExactOit` resolves the lists
//! onto the app's colour target. The example writes the picture to a PNG and checks every pixel
//! against the exact composite computed on the CPU, with and without 4× MSAA; it exits with an
//! error when they differ by more than 2/255.
//!
//! `cargo run -p lamina --example oit_in_your_pass [-- OUT_DIR]`; `cargo test` runs it too.
//! `docs/embedding.md` walks through it.

use lamina::gpu::readback::TextureCopy;
use lamina::gpu::Context;
use lamina::oit::embed::{EmbedDescriptor, ExactOit};
use lamina_core::reference::composite_blended;
use lamina_core::scene::BlendMode;
use wgpu::util::DeviceExt;

const SIZE: u32 = 96;
const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The bind group index the app gives Lamina (its own material would sit at 0).
const OIT_GROUP: u32 = 1;
const BACKGROUND: [f32; 3] = [0.1, 0.1, 0.15];
const FLOOR: [f32; 3] = [0.3, 0.6, 0.3];

/// An axis-aligned quad in normalised device coordinates: `[x0, y0, x1, y1]`, window depth,
/// straight-alpha colour and blend mode.
struct Quad {
    rect: [f32; 4],
    depth: f32,
    color: [f32; 4],
    mode: BlendMode,
}

/// The opaque floor covers the bottom third, nearer than the farthest quad.
const FLOOR_TOP: f32 = -0.35;
const FLOOR_DEPTH: f32 = 0.5;

fn quads() -> Vec<Quad> {
    // Drawn in this order, which is neither front to back nor back to front.
    vec![
        Quad {
            rect: [-0.6, -0.7, 0.5, 0.6],
            depth: 0.4,
            color: [0.9, 0.2, 0.1, 0.5],
            mode: BlendMode::Over,
        },
        Quad {
            rect: [-0.2, -0.9, 0.8, 0.3],
            depth: 0.7,
            color: [0.1, 0.3, 0.9, 0.7],
            mode: BlendMode::Over,
        },
        Quad {
            rect: [-0.9, -0.2, 0.2, 0.9],
            depth: 0.2,
            color: [1.0, 0.9, 0.2, 0.9],
            mode: BlendMode::Multiply,
        },
        Quad {
            rect: [-0.4, -0.4, 0.9, 0.8],
            depth: 0.3,
            color: [0.2, 0.9, 0.4, 0.4],
            mode: BlendMode::Additive,
        },
    ]
}

/// The app's transparent shader: its own vertex stage and "material", then one call to Lamina.
const APP_SHADER: &str = "
struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) color: vec4<f32>,
    @location(1) @interpolate(flat) mode: u32,
}

@vertex
fn vs_main(@location(0) p: vec3<f32>, @location(1) color: vec4<f32>, @location(2) mode: u32) -> VsOut {
    return VsOut(vec4<f32>(p, 1.0), color, mode);
}

@fragment @early_depth_test(force)
fn fs_main(in: VsOut, @builtin(sample_mask) mask: u32) -> OitOutput {
    let shaded = in.color; // the app's own lighting would go here
    return oit_store_blended(in.position, shaded, mask, in.mode);
}
";

/// The app's opaque shader.
const OPAQUE_SHADER: &str = "
@vertex
fn vs_main(@location(0) p: vec3<f32>, @location(1) color: vec4<f32>) -> @builtin(position) vec4<f32> {
    return vec4<f32>(p, 1.0);
}
@fragment
fn fs_main() -> @location(0) vec4<f32> {
    return vec4<f32>(0.3, 0.6, 0.3, 1.0);
}
";

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Vertex {
    position: [f32; 3],
    color: [f32; 4],
    mode: u32,
}

fn quad_vertices(rect: [f32; 4], depth: f32, color: [f32; 4], mode: u32) -> [Vertex; 6] {
    let [x0, y0, x1, y1] = rect;
    let v = |x, y| Vertex {
        position: [x, y, depth],
        color,
        mode,
    };
    [
        v(x0, y0),
        v(x1, y0),
        v(x1, y1),
        v(x0, y0),
        v(x1, y1),
        v(x0, y1),
    ]
}

/// The app's device: opened by the app with those of `features` the adapter has, and its own
/// error handler, which Lamina leaves alone.
fn open_device(
    features: wgpu::Features,
) -> Result<(wgpu::Adapter, wgpu::Device, wgpu::Queue), Box<dyn std::error::Error>> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = pollster::block_on(instance.request_adapter(&Default::default()))?;
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("app.device"),
        required_features: adapter.features() & features,
        required_limits: adapter.limits(),
        ..Default::default()
    }))?;
    device.on_uncaptured_error(std::sync::Arc::new(|e: wgpu::Error| {
        panic!("the app's error handler: {e}");
    }));
    Ok((adapter, device, queue))
}

/// One frame read back: its RGBA8 image and the pool capacity it was resolved with.
type Frame = (Vec<u8>, u64);

/// The app: its targets, its two pipelines, its geometry, and Lamina's component.
pub struct App {
    oit: ExactOit,
    color: wgpu::Texture,
    resolved: Option<wgpu::Texture>,
    color_view: wgpu::TextureView,
    resolved_view: Option<wgpu::TextureView>,
    depth_view: wgpu::TextureView,
    opaque: wgpu::RenderPipeline,
    transparent: wgpu::RenderPipeline,
    floor: wgpu::Buffer,
    glass: wgpu::Buffer,
    glass_vertices: u32,
    /// The bind group index the app gave the component.
    group: u32,
    /// Horizontal strips a frame is drawn in (1: one pass; see `ExactOit::render_tiled`).
    pub tiles: u32,
}

impl App {
    /// The app's targets of `desc`'s size, samples and colour format, its pipelines and its
    /// geometry, around a component made from `desc`.
    pub fn new(ctx: &Context, desc: &EmbedDescriptor) -> Result<Self, Box<dyn std::error::Error>> {
        let device = &ctx.device;
        let samples = desc.samples;
        let texture = |label, format, samples, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: desc.width,
                    height: desc.height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let copy_src = wgpu::TextureUsages::COPY_SRC;
        // The colour target needs COPY_SRC: the resolve composites over a copy of it (or, for
        // the per-pixel MSAA resolve, TEXTURE_BINDING: it reads the samples directly).
        let usage = attachment | copy_src | wgpu::TextureUsages::TEXTURE_BINDING;
        let color = texture("app.color", desc.color_format, samples, usage);
        let resolved = (samples > 1)
            .then(|| texture("app.resolved", desc.color_format, 1, attachment | copy_src));
        // TEXTURE_BINDING: on a device without the early depth test, Lamina reads it.
        let depth = texture(
            "app.depth",
            DEPTH_FORMAT,
            samples,
            attachment | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let depth_view = depth.create_view(&Default::default());
        // 1. The component, for the app's size, samples and colour format (and its depth buffer,
        //    which it reads only where the device has no early depth test).
        let oit = ExactOit::with_depth(ctx, desc, &depth_view)?;

        let vertex_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4, 2 => Uint32],
        };
        let pipeline = |label,
                        source: &str,
                        layouts: &[Option<&wgpu::BindGroupLayout>],
                        targets: &[Option<wgpu::ColorTargetState>],
                        depth_write| {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: layouts,
                immediate_size: 0,
            });
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(vertex_layout.clone())],
                },
                primitive: Default::default(),
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(depth_write),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: samples,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let opaque = pipeline(
            "app.opaque",
            OPAQUE_SHADER,
            &[],
            &[Some(desc.color_format.into())],
            true,
        );
        // 2. The app's transparent pipeline: Lamina's bind group at its group, Lamina's store
        //    targets, the app's depth tested and not written, Lamina's WGSL before the app's.
        let app_shader = if oit.uses_early_depth_test() {
            APP_SHADER.to_owned()
        } else {
            APP_SHADER.replace("@early_depth_test(force)", "")
        };
        let transparent_source = oit.wgsl()? + &app_shader;
        let mut layouts = vec![None; desc.group as usize + 1];
        layouts[desc.group as usize] = Some(oit.bind_group_layout());
        let transparent = pipeline(
            "app.transparent",
            &transparent_source,
            &layouts,
            &oit.store_targets(),
            false,
        );

        let floor = quad_vertices([-1.0, -1.0, 1.0, FLOOR_TOP], FLOOR_DEPTH, [0.0; 4], 0);
        let glass: Vec<Vertex> = quads()
            .iter()
            .flat_map(|q| quad_vertices(q.rect, q.depth, q.color, q.mode.bits()))
            .collect();
        let buffer = |label, vertices: &[Vertex]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(vertices),
                usage: wgpu::BufferUsages::VERTEX,
            })
        };
        Ok(Self {
            color_view: color.create_view(&Default::default()),
            resolved_view: resolved
                .as_ref()
                .map(|t| t.create_view(&Default::default())),
            depth_view,
            color,
            resolved,
            oit,
            opaque,
            transparent,
            floor: buffer("app.floor", &floor),
            glass: buffer("app.glass", &glass),
            glass_vertices: glass.len() as u32,
            group: desc.group,
            tiles: 1,
        })
    }

    /// 3. One frame: the app's opaque pass, `begin`, the app's transparent pass, `resolve`.
    pub fn encode_frame(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
    ) -> lamina::Result<()> {
        {
            let [r, g, b] = BACKGROUND;
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("app.opaque"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.color_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: r.into(),
                            g: g.into(),
                            b: b.into(),
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                ..Default::default()
            });
            pass.set_pipeline(&self.opaque);
            pass.set_vertex_buffer(0, self.floor.slice(..));
            pass.draw(0..6, 0..1);
        }
        if self.tiles > 1 {
            // Tiles: the component clears, calls back for each strip's pass and resolves it.
            let transparent = &self.transparent;
            let (glass, count, depth, group) = (
                &self.glass,
                self.glass_vertices,
                &self.depth_view,
                self.group,
            );
            return self.oit.render_tiled(
                ctx,
                encoder,
                &self.color,
                self.resolved_view.as_ref(),
                self.tiles,
                |encoder, strip| {
                    let mut pass = transparent_pass(encoder, &strip.color_attachments, depth);
                    let [x, y, w, h] = strip.scissor;
                    pass.set_scissor_rect(x, y, w, h);
                    draw_glass(
                        &mut pass,
                        transparent,
                        (group, strip.bind_group),
                        glass,
                        count,
                    );
                },
            );
        }
        self.oit.begin(encoder);
        {
            let mut pass =
                transparent_pass(encoder, &self.oit.store_attachments(), &self.depth_view);
            draw_glass(
                &mut pass,
                &self.transparent,
                (self.group, self.oit.bind_group()),
                &self.glass,
                self.glass_vertices,
            );
        }
        self.oit
            .resolve(ctx, encoder, &self.color, self.resolved_view.as_ref())
    }

    /// The finished single-sample image: the resolve target under MSAA, else the colour target.
    pub fn image(&self) -> &wgpu::Texture {
        self.resolved.as_ref().unwrap_or(&self.color)
    }

    /// The component, for `after_submit` and its statistics.
    pub fn oit(&mut self) -> &mut ExactOit {
        &mut self.oit
    }
}

/// The app's transparent pass: Lamina's store targets, the app's depth buffer tested and not
/// written.
fn transparent_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    attachments: &[Option<wgpu::RenderPassColorAttachment<'_>>],
    depth: &wgpu::TextureView,
) -> wgpu::RenderPass<'e> {
    encoder
        .begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("app.transparent"),
            color_attachments: attachments,
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth,
                depth_ops: None, // read-only: tested, not written
                stencil_ops: None,
            }),
            ..Default::default()
        })
        .forget_lifetime()
}

/// The app's transparent draws, with Lamina's bind group at its index.
fn draw_glass(
    pass: &mut wgpu::RenderPass<'_>,
    pipeline: &wgpu::RenderPipeline,
    (group, bind_group): (u32, &wgpu::BindGroup),
    glass: &wgpu::Buffer,
    vertices: u32,
) {
    pass.set_pipeline(pipeline);
    pass.set_bind_group(group, bind_group, &[]);
    pass.set_vertex_buffer(0, glass.slice(..));
    pass.draw(0..vertices, 0..1);
}

/// `frames` frames of the app with a component made from `desc`. After each submit,
/// `after_submit` runs and never waits; the frames are read back at the end.
fn render(
    ctx: &Context,
    desc: &EmbedDescriptor,
    frames: usize,
    tiles: u32,
) -> Result<Vec<Frame>, Box<dyn std::error::Error>> {
    let mut app = App::new(ctx, desc)?;
    app.tiles = tiles;
    let mut copies: Vec<(TextureCopy, u64)> = Vec::new();
    for _ in 0..frames {
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        app.encode_frame(ctx, &mut encoder)?;
        // The capacity this frame was resolved with; `after_submit` may grow the pool.
        let capacity = app.oit().capacity();
        copies.push((
            TextureCopy::record(&ctx.device, &mut encoder, app.image(), 4),
            capacity,
        ));
        ctx.queue.submit([encoder.finish()]);
        app.oit().after_submit(ctx)?;
    }
    let mut images = Vec::new();
    for (copy, capacity) in copies {
        images.push((copy.read(ctx)?, capacity));
    }
    Ok(images)
}

/// The opaque surface behind pixel `(x, y)` and the quads in front of it, nearest first.
fn layers_at(x: u32, y: u32) -> ([f32; 3], Vec<&'static Quad>) {
    let ndc = |i: u32| (i as f32 + 0.5) / SIZE as f32 * 2.0 - 1.0;
    let (nx, ny) = (ndc(x), -ndc(y));
    let (behind, depth) = if ny < FLOOR_TOP {
        (FLOOR, FLOOR_DEPTH)
    } else {
        (BACKGROUND, 1.0)
    };
    let mut layers: Vec<&Quad> = quads_at(nx, ny)
        .into_iter()
        .filter(|q| q.depth < depth)
        .collect();
    layers.sort_by(|a, b| a.depth.total_cmp(&b.depth));
    (behind, layers)
}

/// The exact composite at pixel `(x, y)`: its layers, sorted, over the opaque surface.
fn expected(x: u32, y: u32) -> [f32; 3] {
    let (behind, layers) = layers_at(x, y);
    let fragments: Vec<([f32; 4], BlendMode)> = layers.iter().map(|q| (q.color, q.mode)).collect();
    composite_blended(&fragments, behind)
}

fn quads_at(nx: f32, ny: f32) -> Vec<&'static Quad> {
    static QUADS: std::sync::OnceLock<Vec<Quad>> = std::sync::OnceLock::new();
    QUADS
        .get_or_init(quads)
        .iter()
        .filter(|q| {
            let [x0, y0, x1, y1] = q.rect;
            (x0..x1).contains(&nx) && (y0..y1).contains(&ny)
        })
        .collect()
}

/// True when a quad or floor edge passes within 1.5 pixels of `(x, y)`, where MSAA blends edges.
fn near_edge(x: u32, y: u32) -> bool {
    let to_px = |ndc: f32| (ndc + 1.0) / 2.0 * SIZE as f32;
    let (px, py) = (x as f32 + 0.5, SIZE as f32 - (y as f32 + 0.5));
    let close = |edge: f32, p: f32| (to_px(edge) - p).abs() < 1.5;
    close(FLOOR_TOP, py)
        || quads().iter().any(|q| {
            let [x0, y0, x1, y1] = q.rect;
            close(x0, px) || close(x1, px) || close(y0, py) || close(y1, py)
        })
}

/// The largest difference of `image` (rendered with `samples`) from the exact composite, in
/// 1/255 units; under MSAA, pixels at edges are left out.
fn error_from_exact(image: &[u8], samples: u32) -> f32 {
    let mut worst = 0.0f32;
    for y in 0..SIZE {
        for x in 0..SIZE {
            if samples > 1 && near_edge(x, y) {
                continue;
            }
            let want = expected(x, y);
            let at = 4 * (y * SIZE + x) as usize;
            for c in 0..3 {
                let got = f32::from(image[at + c]);
                worst = worst.max((got - want[c].clamp(0.0, 1.0) * 255.0).abs());
            }
        }
    }
    worst
}

/// The app's device and Lamina's context on it, or why the adapter cannot run exact OIT.
fn context() -> Result<Context, Box<dyn std::error::Error>> {
    context_with(wgpu::Features::SHADER_EARLY_DEPTH_TEST)
}

/// [`context`] on a device opened with `features` only.
fn context_with(features: wgpu::Features) -> Result<Context, Box<dyn std::error::Error>> {
    let (adapter, device, queue) = open_device(features)?;
    let ctx = Context::from_device(&adapter, &device, &queue);
    let missing = ExactOit::missing_with_depth(&ctx);
    if !missing.is_empty() {
        return Err(format!("this adapter cannot run exact OIT: {missing:?}").into());
    }
    Ok(ctx)
}

/// The app's descriptor: its size and colour format, Lamina at bind group [`OIT_GROUP`].
fn descriptor(samples: u32) -> EmbedDescriptor {
    EmbedDescriptor {
        samples,
        group: OIT_GROUP,
        ..EmbedDescriptor::new(SIZE, SIZE, COLOR_FORMAT)
    }
}

/// Renders with and without MSAA, writes the PNGs into `out_dir` and returns the largest
/// difference from the exact composite, in 1/255 units.
fn run(out_dir: &std::path::Path) -> Result<f32, Box<dyn std::error::Error>> {
    let ctx = context()?;
    let mut worst = 0.0f32;
    for samples in [1, 4] {
        let (image, _) = render(&ctx, &descriptor(samples), 1, 1)?.remove(0);
        let path = out_dir.join(format!("oit_in_your_pass_msaa{samples}.png"));
        lamina::image::write_png(&path, SIZE, SIZE, &image)?;
        println!("{samples}× MSAA: wrote {}", path.display());
        worst = worst.max(error_from_exact(&image, samples));
    }
    Ok(worst)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out_dir = std::env::args()
        .nth(1)
        .map_or_else(std::env::temp_dir, Into::into);
    let worst = run(&out_dir)?;
    println!("largest difference from the exact CPU composite: {worst:.2}/255");
    if worst > 2.0 {
        return Err(format!("{worst:.2}/255 from the exact composite: more than 2/255").into());
    }
    Ok(())
}

#[test]
fn matches_the_exact_composite() {
    let dir = std::env::temp_dir();
    let worst = run(&dir).expect("the example runs");
    assert!(worst <= 2.0, "{worst}/255 from the exact composite");
}

#[test]
fn the_per_pixel_msaa_resolve_matches_the_exact_composite() {
    let ctx = context().expect("an adapter for exact OIT");
    let desc = EmbedDescriptor {
        msaa_resolve: lamina::MsaaResolve::PerPixel,
        ..descriptor(4)
    };
    let (image, _) = render(&ctx, &desc, 1, 1).expect("renders").remove(0);
    let worst = error_from_exact(&image, desc.samples);
    assert!(worst <= 2.0, "{worst}/255 from the exact composite");
}

#[test]
fn a_starved_pool_grows_without_waiting_and_is_exact_after() {
    let ctx = context().expect("an adapter for exact OIT");
    let starved = EmbedDescriptor {
        pool_fragments: Some(64),
        ..descriptor(1)
    };
    let frames = render(&ctx, &starved, 30, 1).expect("renders");
    let grown = frames
        .iter()
        .position(|(_, capacity)| *capacity > 64)
        .expect("the pool grew within 30 frames");
    let needed: u64 = (0..SIZE * SIZE)
        .map(|i| layers_at(i % SIZE, i / SIZE).1.len() as u64)
        .sum();
    println!(
        "the pool grew before frame {grown} to {} nodes; the frame needs {needed}",
        frames[grown].1
    );
    for (frame, (image, capacity)) in frames.iter().enumerate() {
        let worst = error_from_exact(image, 1);
        if *capacity >= needed {
            assert!(
                worst <= 2.0,
                "frame {frame} (pool {capacity} ≥ {needed}): {worst}/255"
            );
        } else {
            // Before growth the overflow is blended, not lost: approximate, never empty.
            assert!(
                frame < grown && worst > 2.0,
                "frame {frame} with {capacity} nodes: {worst}/255"
            );
        }
    }
}

#[test]
fn sixteen_tiles_make_a_pool_a_quarter_of_the_frame_exact() {
    let ctx = context().expect("an adapter for exact OIT");
    let needed: u64 = (0..SIZE * SIZE)
        .map(|i| layers_at(i % SIZE, i / SIZE).1.len() as u64)
        .sum();
    for (samples, msaa_resolve) in [
        (1, lamina::MsaaResolve::PerSample),
        (4, lamina::MsaaResolve::PerSample),
        (4, lamina::MsaaResolve::PerPixel),
    ] {
        // A quarter of what the frame needs (one node per fragment, with its coverage, under
        // MSAA too), never grown: one pass overflows it (approximate), sixteen strips of six
        // rows fit (under MSAA lavapipe also shades the row above each strip, which the
        // component's single opaque copy absorbs).
        let desc = EmbedDescriptor {
            pool_fragments: Some(needed / 4),
            pool_growth: false,
            msaa_resolve,
            ..descriptor(samples)
        };
        let (one_pass, _) = render(&ctx, &desc, 1, 1).expect("renders").remove(0);
        let (tiled, _) = render(&ctx, &desc, 1, 16).expect("renders").remove(0);
        let (untiled, tiled) = (
            error_from_exact(&one_pass, samples),
            error_from_exact(&tiled, samples),
        );
        println!(
            "{samples}× {msaa_resolve:?}, pool {}: one pass {untiled}/255, 16 tiles {tiled}/255",
            needed / 4
        );
        assert!(untiled > 2.0, "the pool was meant to overflow in one pass");
        assert!(
            tiled <= 2.0,
            "{samples}× {msaa_resolve:?} in 16 tiles: {tiled}/255 from the exact composite"
        );
    }
}

#[test]
fn without_the_early_depth_test_the_store_compares_depths_itself() {
    // A device opened without SHADER_EARLY_DEPTH_TEST, as on Metal: the app's entry point
    // has no @early_depth_test, and the library tests the app's depth buffer.
    let ctx = context_with(wgpu::Features::empty()).expect("an adapter for exact OIT");
    assert!(!ctx.has(wgpu::Features::SHADER_EARLY_DEPTH_TEST));
    let (image, _) = render(&ctx, &descriptor(1), 1, 1)
        .expect("renders")
        .remove(0);
    let worst = error_from_exact(&image, 1);
    assert!(worst <= 2.0, "{worst}/255 from the exact composite");
    // Under MSAA it needs the early test, and says so.
    let desc = descriptor(4);
    let view = wgpu::TextureViewDescriptor::default();
    let depth = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("app.depth"),
        size: wgpu::Extent3d {
            width: SIZE,
            height: SIZE,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 4,
        dimension: wgpu::TextureDimension::D2,
        format: DEPTH_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    assert!(matches!(
        ExactOit::with_depth(&ctx, &desc, &depth.create_view(&view)),
        Err(lamina::Error::Unsupported { .. })
    ));
}
