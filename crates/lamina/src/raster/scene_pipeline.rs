//! Pipelines that draw scene meshes, in the stencil variants their meshes need.

use crate::gpu::Context;
use crate::raster::formats::depth_stencil_format;
use crate::raster::scene::{GpuMesh, GpuScene, SceneLayouts};
use lamina_core::scene::{Stencil, StencilTest};

/// How a scene-drawing pipeline uses the depth-stencil buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SceneDepth {
    /// The depth test.
    pub compare: wgpu::CompareFunction,
    /// Whether passing fragments write depth.
    pub write: bool,
    /// The attachment's format; `None`: the frame's depth-stencil buffer
    /// ([`depth_stencil_format`]).
    pub format: Option<wgpu::TextureFormat>,
    /// The stencil test and write ([`MeshPipelines`] builds the other variants).
    pub stencil: SceneStencil,
}

impl SceneDepth {
    /// Test `Less` against the frame's depth buffer without writing it (the transparent passes).
    pub const TEST: SceneDepth = SceneDepth {
        compare: wgpu::CompareFunction::Less,
        write: false,
        format: None,
        stencil: SceneStencil::Ignore,
    };
    /// Test `Less` and write (the opaque pass, peeling passes).
    pub const TEST_AND_WRITE: SceneDepth = SceneDepth {
        compare: wgpu::CompareFunction::Less,
        write: true,
        format: None,
        stencil: SceneStencil::Ignore,
    };
}

/// How a scene-drawing pipeline uses the stencil aspect (see [`Stencil`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SceneStencil {
    /// No stencil test, no stencil write.
    #[default]
    Ignore,
    /// Always passes; writes the stencil reference where the depth test passes (stencil
    /// writers, in the opaque pass only).
    Replace,
    /// Passes where the stencil compares to the reference as given; writes nothing.
    Test(StencilTest),
}

impl SceneStencil {
    /// The variant and stencil reference a mesh with material stencil use `stencil` draws with.
    pub fn of(stencil: Option<Stencil>) -> (Self, u32) {
        match stencil {
            None => (Self::Ignore, 0),
            Some(Stencil::Write { reference, .. }) => (Self::Replace, u32::from(reference)),
            // Testers draw as in a pass without stencil where the pass cannot test (see
            // `MeshPipelines::draw`); the renderer rejects such scenes before they get there.
            Some(Stencil::Test { test, reference }) => (Self::Test(test), u32::from(reference)),
        }
    }

    /// The wgpu stencil state, the same for front and back faces (scene pipelines do not cull).
    pub fn state(self) -> wgpu::StencilState {
        let face = |compare, pass_op| wgpu::StencilFaceState {
            compare,
            fail_op: wgpu::StencilOperation::Keep,
            depth_fail_op: wgpu::StencilOperation::Keep,
            pass_op,
        };
        let (compare, pass_op, write_mask) = match self {
            Self::Ignore => return wgpu::StencilState::default(),
            Self::Replace => (
                wgpu::CompareFunction::Always,
                wgpu::StencilOperation::Replace,
                0xff,
            ),
            Self::Test(StencilTest::Equal) => (
                wgpu::CompareFunction::Equal,
                wgpu::StencilOperation::Keep,
                0,
            ),
            Self::Test(StencilTest::NotEqual) => (
                wgpu::CompareFunction::NotEqual,
                wgpu::StencilOperation::Keep,
                0,
            ),
        };
        wgpu::StencilState {
            front: face(compare, pass_op),
            back: face(compare, pass_op),
            read_mask: 0xff,
            write_mask,
        }
    }
}

/// A pipeline that draws scene meshes with `vs_main` from `common.wgsl`: bind groups 0 (frame)
/// and 1 (draw) from [`SceneLayouts`], then `extra_layouts`; no culling (surfaces show both
/// sides) unless built with [`Self::build_culled`], which [`MeshPipelines`] does for meshes
/// whose material is single-sided.
pub struct ScenePipeline<'a> {
    /// Debug label.
    pub label: &'a str,
    /// A module composed with `common.wgsl`.
    pub module: &'a wgpu::ShaderModule,
    /// Fragment entry point.
    pub fragment_entry: &'a str,
    /// Bind group layouts from group 2 on.
    pub extra_layouts: &'a [&'a wgpu::BindGroupLayout],
    /// Colour targets (may be empty).
    pub targets: &'a [Option<wgpu::ColorTargetState>],
    /// Depth and stencil use, or `None` for passes without a depth-stencil attachment.
    pub depth: Option<SceneDepth>,
    /// MSAA samples of the pass's attachments.
    pub samples: u32,
}

impl ScenePipeline<'_> {
    /// The pipeline, from `ctx`'s cache when one with the same label, entry point, targets,
    /// depth use and sample count was built before.
    pub fn build(&self, ctx: &Context, layouts: &SceneLayouts) -> wgpu::RenderPipeline {
        self.build_culled(ctx, layouts, false)
    }

    /// [`Self::build`], culling back faces (counter-clockwise triangles face the viewer) when
    /// `cull_back`.
    pub fn build_culled(
        &self,
        ctx: &Context,
        layouts: &SceneLayouts,
        cull_back: bool,
    ) -> wgpu::RenderPipeline {
        let format = self
            .depth
            .map(|d| d.format.unwrap_or_else(|| depth_stencil_format(ctx)));
        let key = format!(
            "scene|{}|{}|{}|{:?}|{:?}|{:?}|{}|{cull_back}",
            self.label,
            self.fragment_entry,
            self.samples,
            self.depth,
            format,
            self.targets,
            self.extra_layouts.len()
        );
        ctx.render_pipeline(key, || self.create(&ctx.device, layouts, format, cull_back))
    }

    /// The pipeline in its stencil variants: this one ([`SceneStencil::Ignore`] unless `depth`
    /// says otherwise) is built now, the others when a mesh first needs them.
    pub fn variants(&self, ctx: &Context, layouts: &SceneLayouts) -> MeshPipelines {
        let mut set = self.lazy_variants(layouts);
        set.get(ctx, self.depth.map_or(SceneStencil::Ignore, |d| d.stencil));
        set
    }

    /// [`Self::variants`] without building any pipeline yet (for pipelines that most frames
    /// never need).
    pub fn lazy_variants(&self, layouts: &SceneLayouts) -> MeshPipelines {
        MeshPipelines {
            label: self.label.to_owned(),
            module: self.module.clone(),
            fragment_entry: self.fragment_entry.to_owned(),
            extra_layouts: self.extra_layouts.iter().map(|&l| l.clone()).collect(),
            targets: self.targets.to_vec(),
            depth: self.depth,
            samples: self.samples,
            layouts: SceneLayouts {
                frame: layouts.frame.clone(),
                draw: layouts.draw.clone(),
            },
            built: Vec::new(),
        }
    }

    fn create(
        &self,
        device: &wgpu::Device,
        layouts: &SceneLayouts,
        format: Option<wgpu::TextureFormat>,
        cull_back: bool,
    ) -> wgpu::RenderPipeline {
        let mut groups: Vec<Option<&wgpu::BindGroupLayout>> =
            vec![Some(&layouts.frame), Some(&layouts.draw)];
        groups.extend(self.extra_layouts.iter().map(|&l| Some(l)));
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(self.label),
            bind_group_layouts: &groups,
            immediate_size: 0,
        });
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(self.label),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: self.module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(SceneLayouts::vertex_layout())],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull_mode: cull_back.then_some(wgpu::Face::Back),
                ..Default::default()
            },
            depth_stencil: self
                .depth
                .zip(format)
                .map(|(d, format)| wgpu::DepthStencilState {
                    format,
                    depth_write_enabled: Some(d.write),
                    depth_compare: Some(d.compare),
                    stencil: d.stencil.state(),
                    bias: Default::default(),
                }),
            multisample: wgpu::MultisampleState {
                count: self.samples,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module: self.module,
                entry_point: Some(self.fragment_entry),
                compilation_options: Default::default(),
                targets: self.targets,
            }),
            multiview_mask: None,
            cache: None,
        })
    }
}

/// One [`ScenePipeline`] in each stencil variant ([`SceneStencil`]) the meshes drawn with it
/// need, each built on first use (from `ctx`'s pipeline cache). Techniques draw their
/// transparent meshes through [`Self::draw`], which honours each mesh's stencil test.
pub struct MeshPipelines {
    label: String,
    module: wgpu::ShaderModule,
    fragment_entry: String,
    extra_layouts: Vec<wgpu::BindGroupLayout>,
    targets: Vec<Option<wgpu::ColorTargetState>>,
    depth: Option<SceneDepth>,
    samples: u32,
    layouts: SceneLayouts,
    built: Vec<((SceneStencil, bool), wgpu::RenderPipeline)>,
}

impl MeshPipelines {
    /// The double-sided variant for `stencil`, built now if it was not before. Without a
    /// depth-stencil attachment (`depth: None`) the variants ignore the stencil.
    pub fn get(&mut self, ctx: &Context, stencil: SceneStencil) -> &wgpu::RenderPipeline {
        self.variant(ctx, stencil, false)
    }

    /// The variant for `stencil` that culls back faces when `cull_back`, built now if it was
    /// not before.
    pub fn variant(
        &mut self,
        ctx: &Context,
        stencil: SceneStencil,
        cull_back: bool,
    ) -> &wgpu::RenderPipeline {
        let stencil = if self.depth.is_some() {
            stencil
        } else {
            SceneStencil::Ignore
        };
        let key = (stencil, cull_back);
        let index = match self.built.iter().position(|(k, _)| *k == key) {
            Some(i) => i,
            None => {
                let extra: Vec<&wgpu::BindGroupLayout> = self.extra_layouts.iter().collect();
                let pipeline = ScenePipeline {
                    label: &self.label,
                    module: &self.module,
                    fragment_entry: &self.fragment_entry,
                    extra_layouts: &extra,
                    targets: &self.targets,
                    depth: self.depth.map(|d| SceneDepth { stencil, ..d }),
                    samples: self.samples,
                }
                .build_culled(ctx, &self.layouts, cull_back);
                self.built.push((key, pipeline));
                self.built.len() - 1
            }
        };
        &self.built[index].1
    }

    /// Draws `meshes` in order, each with the variant its stencil use and sidedness need and its
    /// stencil reference set; the caller has set every bind group but group 1 (the mesh's own). In a
    /// pass whose depth-stencil attachment is read-only, only [`SceneStencil::Ignore`] and
    /// [`SceneStencil::Test`] meshes may be drawn (stencil writers are opaque).
    pub fn draw<'m>(
        &mut self,
        ctx: &Context,
        pass: &mut wgpu::RenderPass<'_>,
        meshes: impl IntoIterator<Item = &'m GpuMesh>,
    ) {
        let mut bound = None;
        for mesh in meshes {
            let (stencil, reference) = SceneStencil::of(mesh.stencil);
            let key = (stencil, !mesh.double_sided);
            if bound != Some(key) {
                pass.set_pipeline(self.variant(ctx, stencil, key.1));
                bound = Some(key);
            }
            pass.set_stencil_reference(reference);
            mesh.draw(pass);
        }
    }
}

/// Draws `scene`'s opaque meshes in the opaque pass's order: stencil writers first (so every
/// stencil test sees the finished mask), then the rest; invisible stencil writers with `mask`
/// (no colour), the others with `visible`. The caller has set every bind group but group 1.
pub fn draw_opaque_meshes(
    ctx: &Context,
    pass: &mut wgpu::RenderPass<'_>,
    scene: &GpuScene,
    visible: &mut MeshPipelines,
    mask: &mut MeshPipelines,
) {
    let mut bound = None;
    for mesh in scene.opaque_stencil_order() {
        let invisible = matches!(
            mesh.stencil,
            Some(Stencil::Write {
                invisible: true,
                ..
            })
        );
        let (stencil, reference) = SceneStencil::of(mesh.stencil);
        let key = (invisible, stencil, !mesh.double_sided);
        if bound != Some(key) {
            let set = if invisible { &mut *mask } else { &mut *visible };
            pass.set_pipeline(set.variant(ctx, stencil, key.2));
            bound = Some(key);
        }
        pass.set_stencil_reference(reference);
        mesh.draw(pass);
    }
}
