//! The reduced VPL map of [`GatherMode::Pyramid`](lamina_core::gi::GatherMode::Pyramid): every
//! light's RSM reduced to `cells²` flux-weighted VPLs (`vpl_map.wgsl`), so that the gather can
//! reach every lit texel of every map from every receiver at a bounded number of taps — the
//! cells far from a receiver's projection, the full-resolution texels near it. The indirect
//! shadow aims its rays at the same cells.

use crate::gi::compute::{compute_layout_entry, compute_pipeline, params_buffer};
use crate::gi::resources::{RSM_FLUX_FORMAT, RSM_NORMAL_FORMAT, RSM_POSITION_FORMAT};
use crate::gpu::profiler::PassTimer;
use crate::gpu::{binding, Context};
use crate::Result;
use lamina_core::gi::VPL_CELLS;

/// `VplMapParams` in `vpl_map.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct VplMapParams {
    rsm_size: u32,
    cells: u32,
    cell: u32,
    layers: u32,
}

/// The reduced maps (position, normal, flux: the RSM's formats, `cells²`, one layer per light)
/// and the pass that fills them.
pub struct VplMap {
    params: VplMapParams,
    buffer: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
    /// Invocations per workgroup side (`WORKGROUP` in `vpl_map.wgsl`).
    workgroup: u32,
    textures: [wgpu::Texture; 3],
    /// `D2Array` views of position, normal and flux, for the gather and the shadow to read.
    pub views: [wgpu::TextureView; 3],
}

impl VplMap {
    /// The map for `layers` RSMs of `rsm_size²`: `min(VPL_CELLS, rsm_size)²` cells of
    /// `⌈rsm_size / cells⌉²` texels each.
    pub fn new(ctx: &Context, rsm_size: u32, layers: u32) -> Result<Self> {
        let device = &ctx.device;
        let cells = VPL_CELLS.min(rsm_size).max(1);
        let params = VplMapParams {
            rsm_size,
            cells,
            cell: rsm_size.div_ceil(cells),
            layers,
        };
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
        let buffer = params_buffer(
            device,
            "gi.vpl_map.params",
            std::mem::size_of::<VplMapParams>(),
        );
        ctx.queue
            .write_buffer(&buffer, 0, bytemuck::bytes_of(&params));
        let names = [
            "gi.vpl_map.position",
            "gi.vpl_map.normal",
            "gi.vpl_map.flux",
        ];
        let textures = std::array::from_fn(|i| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(names[i]),
                size: wgpu::Extent3d {
                    width: cells,
                    height: cells,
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
                dimension: Some(D::D2Array),
                ..Default::default()
            })
        });
        Ok(Self {
            params,
            buffer,
            layout,
            pipeline,
            workgroup,
            textures,
            views,
        })
    }

    /// Cells per side.
    pub fn cells(&self) -> u32 {
        self.params.cells
    }

    /// RSM texels per cell side.
    pub fn cell(&self) -> u32 {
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

    /// Bytes of GPU memory held.
    pub fn memory_bytes(&self) -> u64 {
        self.textures
            .iter()
            .map(|t| {
                binding::texture_bytes((t.width(), t.height()), t.format())
                    * u64::from(t.depth_or_array_layers())
            })
            .sum()
    }

    /// Records the reduction (timestamp scope `gi.vpl_map`) of the RSM `rsm` (`D2Array` views
    /// of position, normal and flux) written earlier in the same submission.
    pub fn encode(
        &self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        rsm: [&wgpu::TextureView; 3],
        timer: &PassTimer,
    ) {
        use wgpu::BindingResource as R;
        let group = binding::group(
            &ctx.device,
            "gi.vpl_map.bind_group",
            &self.layout,
            &[
                (0, self.buffer.as_entire_binding()),
                (1, R::TextureView(rsm[0])),
                (2, R::TextureView(rsm[1])),
                (3, R::TextureView(rsm[2])),
                (4, R::TextureView(&self.views[0])),
                (5, R::TextureView(&self.views[1])),
                (6, R::TextureView(&self.views[2])),
            ],
        );
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("gi.vpl_map"),
            timestamp_writes: timer.compute_pass("gi.vpl_map"),
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &group, &[]);
        let groups = self.params.cells.div_ceil(self.workgroup);
        pass.dispatch_workgroups(groups, groups, self.params.layers);
    }
}
