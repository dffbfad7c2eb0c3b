//! A [`Scene`] uploaded to the GPU once: vertex and index buffers, and per-mesh material uniforms
//! and textures, in draw order.

use crate::gpu::Context;
use crate::{Error, Result};
use lamina_core::layout::{DrawUniforms, GpuLight, Vertex, MAX_LIGHTS};
use lamina_core::scene::{AlphaMode, Light, Mesh, Scene, Stencil, StencilTest};
use wgpu::util::DeviceExt;

/// Bind group layouts every scene-drawing pipeline shares: group 0 (frame) and group 1 (draw).
pub struct SceneLayouts {
    /// `@group(0)`: the frame uniforms and, at bindings 1–3, the glass probes (a read-only
    /// storage buffer, their light texture and its sampler, [`crate::gi::glass_light`]).
    pub frame: wgpu::BindGroupLayout,
    /// `@group(1)`: draw uniforms, base colour texture and sampler, and the draw's stencil test
    /// ([`DrawStencil`]) for shaders that test the stencil themselves.
    pub draw: wgpu::BindGroupLayout,
}

impl SceneLayouts {
    /// The frame group (`@group(0)`): the frame uniforms and the glass probes
    /// ([`crate::gi::glass_light`]; [`crate::raster::glass_probes::unlit_probes`] without GI).
    pub fn frame_group(
        &self,
        device: &wgpu::Device,
        label: &str,
        uniforms: &wgpu::Buffer,
        probes: &crate::raster::glass_probes::ProbeResources,
    ) -> wgpu::BindGroup {
        crate::gpu::binding::group(
            device,
            label,
            &self.frame,
            &[
                (0, uniforms.as_entire_binding()),
                (1, probes.buffer.as_entire_binding()),
                (2, wgpu::BindingResource::TextureView(&probes.light_view)),
                (3, wgpu::BindingResource::Sampler(&probes.sampler)),
            ],
        )
    }

    /// Creates the layouts.
    pub fn new(device: &wgpu::Device) -> Self {
        use crate::gpu::binding::{buffer, filtered_texture, filtering_sampler, uniform};
        let frame = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene.frame.layout"),
            entries: &[
                uniform(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
                buffer(
                    1,
                    wgpu::ShaderStages::FRAGMENT,
                    wgpu::BufferBindingType::Storage { read_only: true },
                ),
                filtered_texture(2, wgpu::TextureViewDimension::D3),
                filtering_sampler(3),
            ],
        });
        let draw = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene.draw.layout"),
            entries: &[
                uniform(0, wgpu::ShaderStages::FRAGMENT),
                filtered_texture(1, wgpu::TextureViewDimension::D2),
                filtering_sampler(2),
                uniform(3, wgpu::ShaderStages::FRAGMENT),
            ],
        });
        Self { frame, draw }
    }

    /// The vertex buffer layout matching [`Vertex`] and `VertexIn` in `common.wgsl`.
    pub fn vertex_layout() -> wgpu::VertexBufferLayout<'static> {
        const ATTRIBUTES: [wgpu::VertexAttribute; 4] = wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Unorm16x4
        ];
        wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &ATTRIBUTES,
        }
    }
}

/// `@group(1) @binding(3)`: a draw's stencil test for shaders that must test the stencil
/// themselves (the linked-list store pass without early fragment tests, whose storage writes
/// would otherwise happen before the hardware's late stencil test).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct DrawStencil {
    /// 0: no test; 1: pass where the stencil equals `reference`; 2: where it differs.
    pub test: u32,
    /// The stencil reference.
    pub reference: u32,
    /// Padding to 16 bytes.
    pub pad: [u32; 2],
}
const _: () = assert!(std::mem::size_of::<DrawStencil>() == 16);

impl DrawStencil {
    /// The test of a mesh with material stencil use `stencil` (writers test nothing).
    pub fn of(stencil: Option<Stencil>) -> Self {
        match stencil {
            Some(Stencil::Test { test, reference }) => Self {
                test: match test {
                    StencilTest::Equal => 1,
                    StencilTest::NotEqual => 2,
                },
                reference: u32::from(reference),
                pad: [0; 2],
            },
            _ => Self::default(),
        }
    }
}

/// One uploaded mesh.
pub struct GpuMesh {
    /// The mesh's name.
    pub name: String,
    /// Vertex buffer of [`Vertex`].
    pub vertices: wgpu::Buffer,
    /// `u32` index buffer.
    pub indices: wgpu::Buffer,
    /// Number of indices.
    pub index_count: u32,
    /// `@group(1)` for this mesh.
    pub bind_group: wgpu::BindGroup,
    /// Drawn by the transparency technique rather than the opaque pass.
    pub transparent: bool,
    /// World-space bounds `(min, max)` of the vertices.
    pub bounds: ([f32; 3], [f32; 3]),
    /// How the mesh uses the stencil buffer (from its material).
    pub stencil: Option<Stencil>,
    /// The material's blend mode.
    pub blend: lamina_core::scene::BlendMode,
    /// Both faces drawn; false: back faces culled ([`lamina_core::scene::Material::double_sided`]).
    pub double_sided: bool,
    /// For a mesh that filters the GI passes' light, its blocker proxy (a simplified copy over
    /// the same vertices, [`lamina_core::scene::proxy`]): its `u32` index buffer and index
    /// count, which the transmittance maps draw instead of the full mesh; `None`: drawn
    /// exact.
    pub light_proxy: Option<(wgpu::Buffer, u32)>,
}

impl GpuMesh {
    /// True when this mesh filters the light that crosses it: transparent and not additive
    /// (the GI passes' transmittance maps and [`GpuScene::light_filters`]).
    pub fn filters_light(&self) -> bool {
        self.transparent && self.blend != lamina_core::scene::BlendMode::Additive
    }
    /// Binds the mesh's buffers and material, then draws it.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.draw_indexed(pass, &self.indices, self.index_count);
    }

    /// Gives the mesh its light proxy: `indices` into its own vertices ([`Self::light_proxy`]).
    pub fn set_light_proxy(&mut self, device: &wgpu::Device, indices: &[u32]) {
        let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&format!("scene.{}.light_proxy", self.name)),
            contents: bytemuck::cast_slice(indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        self.light_proxy = Some((buffer, indices.len() as u32));
    }

    /// [`Self::draw`] with the mesh's light proxy where it has one.
    pub fn draw_light_proxy(&self, pass: &mut wgpu::RenderPass<'_>) {
        match &self.light_proxy {
            Some((indices, count)) => self.draw_indexed(pass, indices, *count),
            None => self.draw(pass),
        }
    }

    /// Binds the mesh's vertices and material and draws the first `count` of `indices`.
    fn draw_indexed(&self, pass: &mut wgpu::RenderPass<'_>, indices: &wgpu::Buffer, count: u32) {
        pass.set_bind_group(1, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..count, 0, 0..1);
    }
}

/// A scene on the GPU.
pub struct GpuScene {
    /// Meshes in the scene's draw order.
    pub meshes: Vec<GpuMesh>,
    /// Lights in shader layout (at most [`MAX_LIGHTS`]).
    pub lights: Vec<GpuLight>,
    /// The scene's lights as given (the GI passes project their RSMs from them).
    pub light_sources: Vec<Light>,
    /// Linear background colour.
    pub background: [f32; 3],
    /// The opaque blocker triangles of the indirect shadow and the blocker grid
    /// ([`crate::raster::opaque_triangles`]): uploaded by [`crate::Renderer::upload`] when the renderer's
    /// GI needs them (mode shadowed or the grid view), `None` otherwise. They belong to this
    /// upload, so a scene that moves (uploaded anew each frame) never leaves stale blockers.
    pub blockers: Option<crate::raster::opaque_triangles::BlockerTriangles>,
    /// Whether its transparent meshes filter the GI passes' light
    /// ([`lamina_core::gi::GiSettings::transparent_light`], set by [`crate::Renderer::upload`]).
    pub transparent_light: bool,
}

impl GpuScene {
    /// Validates `scene` and uploads it.
    pub fn upload(ctx: &Context, layouts: &SceneLayouts, scene: &Scene) -> Result<Self> {
        scene.validate()?;
        if scene.lights.len() > MAX_LIGHTS {
            return Err(Error::Scene(lamina_core::Error::InvalidScene(format!(
                "{} lights; the renderer supports at most {MAX_LIGHTS}",
                scene.lights.len()
            ))));
        }
        let max_buffer = ctx.limits().max_buffer_size;
        for mesh in &scene.meshes {
            let bytes = (mesh.positions.len() * std::mem::size_of::<Vertex>()) as u64;
            if bytes > max_buffer {
                return Err(Error::Scene(lamina_core::Error::InvalidMesh {
                    name: mesh.name.clone(),
                    reason: format!("{bytes} bytes of vertices exceed the adapter's max_buffer_size {max_buffer}"),
                }));
            }
        }
        let sampler = ctx.device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("scene.sampler"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let white = lamina_core::scene::Texture {
            width: 1,
            height: 1,
            rgba8: vec![255; 4],
        };
        let first_triangles = transparent_first_triangles(&scene.meshes)?;
        let meshes = ctx.scoped("uploading the scene", || {
            scene
                .meshes
                .iter()
                .zip(first_triangles)
                .map(|(mesh, first)| upload_mesh(ctx, layouts, &sampler, &white, mesh, first))
                .collect::<Vec<_>>()
        })?;
        Ok(Self {
            meshes,
            lights: scene.lights.iter().map(gpu_light).collect(),
            light_sources: scene.lights.clone(),
            background: scene.background,
            blockers: None,
            transparent_light: true,
        })
    }

    /// True when any mesh is transparent.
    pub fn has_transparent(&self) -> bool {
        self.meshes.iter().any(|m| m.transparent)
    }

    /// The transparent meshes, in draw order.
    pub fn transparent(&self) -> impl Iterator<Item = &GpuMesh> {
        self.meshes.iter().filter(|m| m.transparent)
    }

    /// The pixel rectangle `[x, y, width, height]` that the transparent meshes can cover when
    /// seen through `view_proj` on a `width × height` target: the screen bounds of their boxes'
    /// corners, or the whole target when a box reaches behind the eye. Empty when there is no
    /// transparent mesh. Passes that only matter where transparent fragments are (resolves,
    /// composites) scissor to it.
    pub fn transparent_rect(&self, view_proj: &glam::Mat4, width: u32, height: u32) -> [u32; 4] {
        screen_rect(
            self.transparent().map(|m| m.bounds),
            view_proj,
            width,
            height,
        )
    }

    /// The transparent meshes that filter the GI passes' light, in draw order: transparent and
    /// not additive ([`GpuMesh::filters_light`]), and none when the scene was
    /// uploaded with [`Self::transparent_light`] off.
    pub fn light_filters(&self) -> impl Iterator<Item = &GpuMesh> {
        self.meshes
            .iter()
            .filter(|m| self.transparent_light && m.filters_light())
    }

    /// The opaque (and alpha-masked) meshes, in draw order.
    pub fn opaque(&self) -> impl Iterator<Item = &GpuMesh> {
        self.meshes.iter().filter(|m| !m.transparent)
    }

    /// The opaque meshes in the order the opaque pass draws them: stencil writers first (so
    /// that every stencil test sees the finished mask), then the rest, each in draw order.
    pub fn opaque_stencil_order(&self) -> impl Iterator<Item = &GpuMesh> {
        let writes = |m: &&GpuMesh| matches!(m.stencil, Some(Stencil::Write { .. }));
        self.opaque()
            .filter(writes)
            .chain(self.opaque().filter(move |m| !writes(m)))
    }

    /// True when a transparent mesh blends other than `over` (additive, multiply).
    pub fn has_non_over_blend(&self) -> bool {
        self.transparent()
            .any(|m| m.blend != lamina_core::scene::BlendMode::Over)
    }

    /// True when a transparent mesh tests the stencil ([`Stencil::Test`]).
    pub fn has_transparent_stencil_test(&self) -> bool {
        self.transparent()
            .any(|m| matches!(m.stencil, Some(Stencil::Test { .. })))
    }
}

/// Each mesh's [`DrawUniforms::first_triangle`]: one plus the transparent triangles before it in
/// draw order for a transparent mesh, 0 for an opaque one. An error when the transparent
/// triangles do not fit the `u32` rank.
fn transparent_first_triangles(meshes: &[Mesh]) -> Result<Vec<u32>> {
    let mut next = 1u64;
    let mut firsts = Vec::with_capacity(meshes.len());
    for mesh in meshes {
        if !mesh.is_transparent() {
            firsts.push(0);
            continue;
        }
        firsts.push(next as u32);
        next += mesh.indices.len() as u64 / 3;
        if next > u64::from(u32::MAX) {
            return Err(Error::Scene(lamina_core::Error::InvalidScene(format!(
                "more than {} transparent triangles; the renderer ranks at most that many",
                u32::MAX - 1
            ))));
        }
    }
    Ok(firsts)
}

fn upload_mesh(
    ctx: &Context,
    layouts: &SceneLayouts,
    sampler: &wgpu::Sampler,
    white: &lamina_core::scene::Texture,
    mesh: &Mesh,
    first_triangle: u32,
) -> GpuMesh {
    let device = &ctx.device;
    let label = |what: &str| format!("scene.{}.{what}", mesh.name);
    let white_vertex = Vertex::pack_color([1.0; 4]);
    let vertices: Vec<Vertex> = (0..mesh.positions.len())
        .map(|i| Vertex {
            position: mesh.positions[i],
            normal: mesh.normals[i],
            uv: mesh.uvs[i],
            color: mesh
                .colors
                .get(i)
                .map_or(white_vertex, |&c| Vertex::pack_color(c)),
        })
        .collect();
    let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(&label("vertices")),
        contents: bytemuck::cast_slice(&vertices),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let index_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(&label("indices")),
        contents: bytemuck::cast_slice(&mesh.indices),
        usage: wgpu::BufferUsages::INDEX,
    });
    let material = &mesh.material;
    let cutoff = match material.alpha_mode {
        AlphaMode::Mask { cutoff } => cutoff.max(f32::MIN_POSITIVE),
        _ => 0.0,
    };
    let textured = u8::from(material.base_color_texture.is_some());
    let coloured = u8::from(!mesh.colors.is_empty());
    let uniforms = DrawUniforms {
        base_color: material.base_color,
        flags: [
            f32::from(u8::from(material.unlit)),
            cutoff,
            f32::from(textured | (coloured << 1)),
            material.blend.bits() as f32,
        ],
        emissive: [
            material.emissive[0],
            material.emissive[1],
            material.emissive[2],
            0.0,
        ],
        first_triangle: [first_triangle, 0, 0, 0],
    };
    let uniform_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(&label("draw")),
        contents: bytemuck::bytes_of(&uniforms),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let stencil_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(&label("stencil")),
        contents: bytemuck::bytes_of(&DrawStencil::of(material.stencil)),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let image = material.base_color_texture.as_ref().unwrap_or(white);
    let texture = device.create_texture_with_data(
        &ctx.queue,
        &wgpu::TextureDescriptor {
            label: Some(&label("base_color")),
            size: wgpu::Extent3d {
                width: image.width,
                height: image.height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        &image.rgba8,
    );
    let view = texture.create_view(&Default::default());
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(&label("bind_group")),
        layout: &layouts.draw,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform_buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(&view),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::Sampler(sampler),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: stencil_buffer.as_entire_binding(),
            },
        ],
    });
    GpuMesh {
        name: mesh.name.clone(),
        vertices: vertex_buffer,
        indices: index_buffer,
        index_count: mesh.indices.len() as u32,
        bind_group,
        transparent: mesh.is_transparent(),
        stencil: mesh.material.stencil,
        double_sided: mesh.material.double_sided,
        light_proxy: None,
        blend: mesh.material.blend,
        bounds: lamina_core::scene::bounds(mesh.positions.iter()).unwrap_or(([0.0; 3], [0.0; 3])),
    }
}

/// True when the world-space box `(min, max)` lies wholly outside one of the four side planes
/// of `view_proj`'s frustum (`x ≤ w`, `x ≥ −w`, `y ≤ w`, `y ≥ −w` in clip space): none of its
/// triangles can cover a pixel of that view, so a pass may skip it. Each plane is a half-space
/// of world space, so the test holds for corners behind a perspective eye too; it never skips a
/// box that reaches the view. The near and far planes are not tested.
pub fn outside_view_sides((min, max): ([f32; 3], [f32; 3]), view_proj: &glam::Mat4) -> bool {
    let corners: [glam::Vec4; 8] = std::array::from_fn(|corner| {
        let pick = |axis: usize| {
            if corner & (1 << axis) == 0 {
                min[axis]
            } else {
                max[axis]
            }
        };
        *view_proj * glam::Vec4::new(pick(0), pick(1), pick(2), 1.0)
    });
    let all_outside = |outside: fn(&glam::Vec4) -> bool| corners.iter().all(outside);
    all_outside(|c| c.x > c.w)
        || all_outside(|c| c.x < -c.w)
        || all_outside(|c| c.y > c.w)
        || all_outside(|c| c.y < -c.w)
}

/// The pixel rectangle `[x, y, width, height]` covering the screen projections of `boxes`
/// (world-space `(min, max)`), widened by a pixel and clamped to the target; the whole target
/// when a box reaches behind the eye, and empty when there are no boxes.
pub fn screen_rect(
    boxes: impl Iterator<Item = ([f32; 3], [f32; 3])>,
    view_proj: &glam::Mat4,
    width: u32,
    height: u32,
) -> [u32; 4] {
    let (mut lo, mut hi) = (
        glam::Vec2::splat(f32::INFINITY),
        glam::Vec2::splat(f32::NEG_INFINITY),
    );
    for (min, max) in boxes {
        for corner in 0..8 {
            let pick = |axis: usize| {
                if corner & (1 << axis) == 0 {
                    min[axis]
                } else {
                    max[axis]
                }
            };
            let clip = *view_proj * glam::Vec4::new(pick(0), pick(1), pick(2), 1.0);
            if clip.w <= 1e-6 {
                return [0, 0, width, height];
            }
            let ndc = glam::Vec2::new(clip.x, clip.y) / clip.w;
            lo = lo.min(ndc);
            hi = hi.max(ndc);
        }
    }
    if lo.x > hi.x {
        return [0, 0, 0, 0];
    }
    // NDC → pixels (y down).
    let (w, h) = (width as f32, height as f32);
    let x0 = ((lo.x * 0.5 + 0.5) * w - 1.0).floor().clamp(0.0, w);
    let x1 = ((hi.x * 0.5 + 0.5) * w + 1.0).ceil().clamp(0.0, w);
    let y0 = ((0.5 - hi.y * 0.5) * h - 1.0).floor().clamp(0.0, h);
    let y1 = ((0.5 - lo.y * 0.5) * h + 1.0).ceil().clamp(0.0, h);
    [x0 as u32, y0 as u32, (x1 - x0) as u32, (y1 - y0) as u32]
}

/// Converts a scene light to the shader layout.
pub fn gpu_light(light: &Light) -> GpuLight {
    let unit = |d: [f32; 3]| {
        glam::Vec3::from(d)
            .normalize_or(glam::Vec3::NEG_Y)
            .to_array()
    };
    let radiance = |c: [f32; 3], i: f32| [c[0] * i, c[1] * i, c[2] * i, 0.0];
    match *light {
        Light::Directional {
            direction,
            color,
            intensity,
        } => {
            let d = unit(direction);
            GpuLight {
                position_kind: [0.0, 0.0, 0.0, 0.0],
                direction_cos: [d[0], d[1], d[2], 0.0],
                radiance: radiance(color, intensity),
            }
        }
        Light::Point {
            position,
            color,
            intensity,
        } => GpuLight {
            position_kind: [position[0], position[1], position[2], 1.0],
            direction_cos: [0.0, -1.0, 0.0, 0.0],
            radiance: radiance(color, intensity),
        },
        Light::Spot {
            position,
            direction,
            color,
            intensity,
            cone_degrees,
        } => {
            let d = unit(direction);
            GpuLight {
                position_kind: [position[0], position[1], position[2], 2.0],
                direction_cos: [d[0], d[1], d[2], cone_degrees.to_radians().cos()],
                radiance: radiance(color, intensity),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::raster::scene::{outside_view_sides, screen_rect};
    use lamina_core::scene::Camera;

    fn camera() -> glam::Mat4 {
        let c = Camera {
            eye: [0.0, 0.0, 0.0],
            target: [0.0, 0.0, -1.0],
            ..Camera::default()
        };
        c.view_projection(2.0)
    }

    #[test]
    fn a_box_in_view_maps_to_its_pixels() {
        // A unit box centred 10 in front: half-height tan(22.5°)·10 ≈ 4.14 units fills the view,
        // so the box spans about 0.5/4.14 of the half-height around the centre.
        let rect = screen_rect(
            [([-0.5, -0.5, -10.5], [0.5, 0.5, -9.5])].into_iter(),
            &camera(),
            200,
            100,
        );
        let [x, y, w, h] = rect;
        assert!(
            x < 100 && x + w > 100 && y < 50 && y + h > 50,
            "{rect:?} misses the centre"
        );
        assert!(w < 30 && h < 30, "{rect:?} is far too large");
    }

    #[test]
    fn boxes_behind_the_eye_cover_everything_and_no_boxes_nothing() {
        let behind = [([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0])];
        assert_eq!(
            screen_rect(behind.into_iter(), &camera(), 64, 32),
            [0, 0, 64, 32]
        );
        assert_eq!(
            screen_rect(std::iter::empty(), &camera(), 64, 32),
            [0, 0, 0, 0]
        );
        let off_screen = [([100.0, 0.0, -10.0], [101.0, 1.0, -9.0])];
        let [_, _, w, _] = screen_rect(off_screen.into_iter(), &camera(), 64, 32);
        assert_eq!(w, 0, "a box right of the view clamps to nothing");
    }

    #[test]
    fn boxes_outside_a_side_plane_are_skipped_and_boxes_that_reach_the_view_are_not() {
        let skipped = |b: ([f32; 3], [f32; 3])| outside_view_sides(b, &camera());
        // In front, straddling the eye plane, and larger than the view: all reach it.
        assert!(!skipped(([-0.5, -0.5, -10.5], [0.5, 0.5, -9.5])));
        assert!(!skipped(([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0])));
        assert!(!skipped(([-100.0, -100.0, -50.0], [100.0, 100.0, -40.0])));
        // Right of, left of, above and below the view, and wholly behind the eye.
        assert!(skipped(([100.0, 0.0, -10.0], [101.0, 1.0, -9.0])));
        assert!(skipped(([-101.0, 0.0, -10.0], [-100.0, 1.0, -9.0])));
        assert!(skipped(([0.0, 50.0, -10.0], [1.0, 51.0, -9.0])));
        assert!(skipped(([0.0, -51.0, -10.0], [1.0, -50.0, -9.0])));
        assert!(skipped(([-1.0, -1.0, 5.0], [1.0, 1.0, 6.0])));
        // A box just inside the right edge (tan 22.5° · 2 = 0.83 at 10 in front, aspect 2).
        assert!(!skipped(([8.0, 0.0, -10.0], [8.2, 0.1, -9.9])));
        assert!(skipped(([8.4, 0.0, -10.0], [8.6, 0.1, -9.9])));
    }
}
