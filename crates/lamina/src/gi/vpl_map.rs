//! The reduced VPL maps of [`GatherMode::Pyramid`](lamina_core::gi::GatherMode::Pyramid): every
//! light's RSM reduced to `cells²` flux-weighted VPLs, and where a cell is large enough also to
//! blocks of [`vpl_block`] texels a side (`vpl_map.wgsl`), so that the gather can reach every lit
//! texel of every map from every receiver at a bounded number of taps — cells far from a
//! receiver's projection, blocks nearer, full-resolution texels nearest. The indirect shadow
//! aims its rays at the cells.

use crate::gi::compute::{compute_layout_entry, compute_pipeline, params_buffer};
use crate::gi::resources::{RSM_FLUX_FORMAT, RSM_NORMAL_FORMAT, RSM_POSITION_FORMAT};
use crate::gpu::profiler::PassTimer;
use crate::gpu::{binding, Context};
use crate::Result;
use lamina_core::gi::{vpl_block, VPL_CELLS};

/// `VplMapParams` in `vpl_map.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct VplMapParams {
    rsm_size: u32,
    cells: u32,
    cell: u32,
    layers: u32,
}

/// One reduced map (position, normal, flux: the RSM's formats, `side²`, one layer per light):
/// each VPL stands for `unit²` RSM texels.
pub struct VplLevel {
    params: VplMapParams,
    buffer: wgpu::Buffer,
    textures: [wgpu::Texture; 3],
    /// `D2Array` views of position, normal and flux, for the gather and the shadow to read.
    pub views: [wgpu::TextureView; 3],
}

impl VplLevel {
    fn new(ctx: &Context, rsm_size: u32, unit: u32, layers: u32, label: &str) -> Self {
        let device = &ctx.device;
        let side = rsm_size.div_ceil(unit);
        let params = VplMapParams {
            rsm_size,
            cells: side,
            cell: unit,
            layers,
        };
        let buffer = params_buffer(
            device,
            &format!("{label}.params"),
            std::mem::size_of::<VplMapParams>(),
        );
        ctx.queue
            .write_buffer(&buffer, 0, bytemuck::bytes_of(&params));
        let formats = [RSM_POSITION_FORMAT, RSM_NORMAL_FORMAT, RSM_FLUX_FORMAT];
        let names = ["position", "normal", "flux"];
        let textures = std::array::from_fn(|i| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(&format!("{label}.{}", names[i])),
                size: wgpu::Extent3d {
                    width: side,
                    height: side,
                    depth_or_array_layers: layers,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: formats[i],
                usage: wgpu::TextureUsages::STORAGE_BINDING
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        });
        let views = std::array::from_fn(|i: usize| {
            textures[i].create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                ..Default::default()
            })
        });
        Self {
            params,
            buffer,
            textures,
            views,
        }
    }

    /// VPLs per side.
    pub fn side(&self) -> u32 {
        self.params.cells
    }

    /// RSM texels per VPL side.
    pub fn unit(&self) -> u32 {
        self.params.cell
    }

    /// The position map (for tests and readbacks).
    pub fn position_texture(&self) -> &wgpu::Texture {
        &self.textures[0]
    }

    /// The flux map (for tests and readbacks).
    pub fn flux_texture(&self) -> &wgpu::Texture {
        &self.textures[2]
    }

    fn memory_bytes(&self) -> u64 {
        let textures: u64 = self
            .textures
            .iter()
            .map(|t| {
                binding::texture_bytes((t.width(), t.height()), t.format())
                    * u64::from(t.depth_or_array_layers())
            })
            .sum();
        textures + self.buffer.size()
    }
}

/// The reduced maps and the pass that fills them.
pub struct VplMap {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
    /// Invocations per workgroup side (`WORKGROUP` in `vpl_map.wgsl`).
    workgroup: u32,
    /// `min(VPL_CELLS, rsm_size)²` cells of `⌈rsm_size / cells⌉²` texels each.
    pub cells: VplLevel,
    /// Blocks of [`vpl_block`]`(cell)²` texels, where that is more than one texel.
    pub blocks: Option<VplLevel>,
}

impl VplMap {
    /// The maps for `layers` RSMs of `rsm_size²`.
    pub fn new(ctx: &Context, rsm_size: u32, layers: u32) -> Result<Self> {
        let device = &ctx.device;
        let program = crate::shaders::program("gi.vpl_map", &[])?;
        use wgpu::TextureViewDimension as D;
        let formats = [RSM_POSITION_FORMAT, RSM_NORMAL_FORMAT, RSM_FLUX_FORMAT];
        let layout = binding::layout(
            device,
            "gi.vpl_map.layout",
            &[
                compute_layout_entry::params(0),
                compute_layout_entry::texture(1, D::D2Array),
                compute_layout_entry::texture(2, D::D2Array),
                compute_layout_entry::texture(3, D::D2Array),
                compute_layout_entry::storage_texture_of(4, formats[0], D::D2Array),
                compute_layout_entry::storage_texture_of(5, formats[1], D::D2Array),
                compute_layout_entry::storage_texture_of(6, formats[2], D::D2Array),
            ],
        );
        let pipeline = compute_pipeline(ctx, program, "cs_reduce", &[Some(&layout)])?;
        let workgroup = program.constant("WORKGROUP")?;
        let cells = VPL_CELLS.min(rsm_size).max(1);
        let cell = rsm_size.div_ceil(cells);
        let block = vpl_block(cell);
        Ok(Self {
            layout,
            pipeline,
            workgroup,
            cells: VplLevel::new(ctx, rsm_size, cell, layers, "gi.vpl_map.cells"),
            blocks: (block > 1)
                .then(|| VplLevel::new(ctx, rsm_size, block, layers, "gi.vpl_map.blocks")),
        })
    }

    /// Cells per side.
    pub fn cells(&self) -> u32 {
        self.cells.side()
    }

    /// RSM texels per cell side.
    pub fn cell(&self) -> u32 {
        self.cells.unit()
    }

    /// RSM texels per block side; 1 without a block level.
    pub fn block(&self) -> u32 {
        self.blocks.as_ref().map_or(1, VplLevel::unit)
    }

    /// The block level's views, or the cells' where there is none (the gather then reads no
    /// block).
    pub fn block_views(&self) -> &[wgpu::TextureView; 3] {
        &self.blocks.as_ref().unwrap_or(&self.cells).views
    }

    /// Bytes of GPU memory held.
    pub fn memory_bytes(&self) -> u64 {
        self.cells.memory_bytes() + self.blocks.as_ref().map_or(0, VplLevel::memory_bytes)
    }

    /// Records the reductions (timestamp scope `gi.vpl_map`) of the RSM `rsm` (`D2Array` views
    /// of position, normal and flux) written earlier in the same submission: the cells, and the
    /// blocks too when `with_blocks` (only the pyramid gather reads them; the glass probes read
    /// the cells).
    pub fn encode(
        &self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        rsm: [&wgpu::TextureView; 3],
        with_blocks: bool,
        timer: &PassTimer,
    ) {
        use wgpu::BindingResource as R;
        let groups: Vec<_> = std::iter::once(&self.cells)
            .chain(self.blocks.iter().filter(|_| with_blocks))
            .map(|level| {
                let group = binding::group(
                    &ctx.device,
                    "gi.vpl_map.bind_group",
                    &self.layout,
                    &[
                        (0, level.buffer.as_entire_binding()),
                        (1, R::TextureView(rsm[0])),
                        (2, R::TextureView(rsm[1])),
                        (3, R::TextureView(rsm[2])),
                        (4, R::TextureView(&level.views[0])),
                        (5, R::TextureView(&level.views[1])),
                        (6, R::TextureView(&level.views[2])),
                    ],
                );
                (group, level.params)
            })
            .collect();
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("gi.vpl_map"),
            timestamp_writes: timer.compute_pass("gi.vpl_map"),
        });
        pass.set_pipeline(&self.pipeline);
        for (group, params) in &groups {
            pass.set_bind_group(0, group, &[]);
            let n = params.cells.div_ceil(self.workgroup);
            pass.dispatch_workgroups(n, n, params.layers);
        }
    }
}
