//! The blocker grid of the indirect shadows (Yang & McKee, "Real-Time OIT and Indirect
//! Illumination using Direct3D 11", SIGGRAPH 2010 Advances course; Gruen, "Real-Time One-Bounce
//! Indirect Illumination and Shadows using Ray Tracing", GPU Pro 2): a compute shader bins the
//! frame's opaque blocker triangles ([`super::blockers`](crate::raster::opaque_triangles)) into `G³` cells, each cell a linked
//! list built with [`crate::ppll::lists`] — the same allocation as the transparency lists: one
//! `atomicAdd` on a counter per node, one `atomicExchange` on the cell's head.
//!
//! # Implementation details
//!
//! - **Bounds.** The grid spans the bounds the caller passes (the contract: the blocker
//!   triangles' bounds padded by 1e-3 of their diagonal), recomputed every frame, `G` cells per
//!   axis ([`GiSettings::grid`]).
//! - **Binning.** One invocation per triangle loops over the cells of its bounding box and keeps
//!   those that pass Akenine-Möller's separating-axis triangle–box test ("Fast 3D Triangle-Box
//!   Overlap Testing", JGT 2001) in `grid_build.wgsl`. Each cell box is enlarged by
//!   [`BOX_ENLARGEMENT`] of a cell, so rounding can add a cell but never lose one; the tests
//!   measure how many overlaps that adds against the exact CPU binning.
//! - **Pool.** The node pool starts at [`nodes_estimate`] and the counter keeps counting past
//!   it: [`BlockerGrid::read_stats`] reports a frame that overflowed and [`BlockerGrid::grow`]
//!   resizes the pool so the next frame holds every overlap (the OIT pools' policy). Triangles
//!   that did not fit in an overflowing frame are missing from that frame's grid only.
//! - **Walking.** `grid_walk.wgsl` (composed by the trace and the grid view) walks a segment
//!   through the cells with a 3D DDA (Amanatides & Woo 1987), tests each listed triangle with
//!   Möller–Trumbore and skips triangles still in a small per-ray mailbox ring.
//! - **Empty space.** After the binning, three passes of `grid_clearance.wgsl` give every cell
//!   its clearance: the Chebyshev distance in cells to the nearest listed cell, capped at
//!   [`CLEARANCE_REACH`]` + 1` (a distance field over the cells, Cohen & Sheffer's "proximity
//!   clouds", 1994; the L∞ distance separates into one pass per axis). The walk crosses the
//!   empty cube around a cell of clearance `k ≥ 2` in one stride and reads no list in an empty
//!   cell, so rays through open space take a few strides instead of a step per cell.
//!   [`BlockerGrid::probe`] runs that walk for given segments, for tests and debugging.
//!
//! Readers bind [`BlockerGrid::layout`] at `@group(2)` (grid uniforms and triangles) and
//! [`BlockerGrid::lists_layout`] at `@group(3)`, with the groups of [`BlockerGrid::read_groups`].

use std::cell::RefCell;

use lamina_core::gi::GiSettings;

use crate::gpu::profiler::PassTimer;
use crate::gpu::{binding, readback, Context};
use crate::ppll::lists::Lists;
use crate::raster::opaque_triangles::BlockerTriangles;
use crate::{Error, Result};

/// How much the binning enlarges each cell box, as a fraction of the cell per axis.
pub const BOX_ENLARGEMENT: f32 = 1e-4;
/// Bytes per list node: the triangle index and the next pointer.
pub const NODE_BYTES: u64 = 8;
/// How far each clearance pass looks, in cells: clearances are exact up to this and read
/// `CLEARANCE_REACH + 1` beyond (`REACH` in `grid_clearance.wgsl`).
pub const CLEARANCE_REACH: u32 = 8;
/// Cells a probe records per segment (`PROBE_CELLS` in `grid_probe.wgsl`).
pub const PROBE_CELLS: usize = 384;

/// `GridParams` in `grid_types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GridUniforms {
    /// xyz: the grid's min corner.
    pub origin: [f32; 4],
    /// xyz: one cell's size; w: [`BOX_ENLARGEMENT`].
    pub cell: [f32; 4],
    /// xyz: 1 / the cell size.
    pub inv_cell: [f32; 4],
    /// `G`.
    pub res: u32,
    /// Triangles to bin.
    pub triangles: u32,
    /// Padding to 64 bytes.
    pub pad: [u32; 2],
}
const _: () = assert!(std::mem::size_of::<GridUniforms>() == 64);

impl GridUniforms {
    /// The uniforms of a grid of `res³` cells over `(min, max)`. A flat or empty extent is
    /// widened to a tiny positive one so that every cell has a size.
    pub fn new(res: u32, (min, max): ([f32; 3], [f32; 3]), triangles: u32) -> Self {
        let mut cell = [0.0; 4];
        let mut inv_cell = [0.0; 4];
        for k in 0..3 {
            let floor = 1e-6 * min[k].abs().max(max[k].abs()).max(1.0);
            let extent = (max[k] - min[k]).max(floor);
            cell[k] = extent / res as f32;
            inv_cell[k] = 1.0 / cell[k];
        }
        cell[3] = BOX_ENLARGEMENT;
        Self {
            origin: [min[0], min[1], min[2], 0.0],
            cell,
            inv_cell,
            res,
            triangles,
            pad: [0; 2],
        }
    }
}

/// The first pool size for `triangles` blockers in a `res³` grid: eight cells per triangle (a
/// triangle about a cell wide overlaps a few) plus two per cell (for the few large triangles,
/// walls and floors, that cross whole layers of cells).
pub fn nodes_estimate(triangles: u64, res: u32) -> u64 {
    8 * triangles + 2 * u64::from(res).pow(3)
}

/// What one frame's binning asked of the pool.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GridStats {
    /// Cell overlaps the frame found (nodes asked for).
    pub requested: u64,
    /// Nodes the pool holds.
    pub capacity: u64,
}

impl GridStats {
    /// True when overlaps were lost this frame (the pool was too small).
    pub fn overflowed(&self) -> bool {
        self.requested > self.capacity
    }

    /// Overlaps stored.
    pub fn stored(&self) -> u64 {
        self.requested.min(self.capacity)
    }
}

/// The grid as read back: the triangles of each cell, sorted.
#[derive(Clone, Debug)]
pub struct GridReadback {
    /// `G`.
    pub res: u32,
    /// Triangle indices per cell (index `x + G (y + G z)`), sorted ascending.
    pub cells: Vec<Vec<u32>>,
    /// Overlaps the frame asked for.
    pub requested: u64,
}

/// What [`BlockerGrid::probe`] found for one segment.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    /// The blockers on the open segment keep no light (an opaque one crosses it, or the
    /// transparent ones' product is 0 in every channel).
    pub blocked: bool,
    /// The fraction of light per channel the segment keeps: the product of the
    /// transmittances of the blocker triangles it crosses (the walk stops once it is 0).
    pub transmittance: [f32; 3],
    /// Ray–triangle tests the walk made (mailboxed triangles are not tested again).
    pub tests: u32,
    /// Steps the blocker walk took: cells it visited, a stride over empty space counting as one
    /// (it stops at the first hit).
    pub cells: u32,
    /// Every cell the DDA visits along the whole segment, in order (at most [`PROBE_CELLS`]).
    pub visited: Vec<u32>,
}

/// The stages that read the grid.
const READERS: wgpu::ShaderStages = wgpu::ShaderStages::COMPUTE.union(wgpu::ShaderStages::FRAGMENT);

struct Bound {
    triangles: wgpu::Buffer,
    group: wgpu::BindGroup,
}

/// The `G³` blocker grid: per-cell lists of blocker triangles, rebuilt every frame.
pub struct BlockerGrid {
    res: u32,
    lists: Lists,
    uniforms: wgpu::Buffer,
    grid_layout: wgpu::BindGroupLayout,
    write_layout: wgpu::BindGroupLayout,
    read_layout: wgpu::BindGroupLayout,
    write_group: wgpu::BindGroup,
    read_group: wgpu::BindGroup,
    pipeline: wgpu::ComputePipeline,
    /// Triangles per workgroup of the build (`WORKGROUP` in `grid_build.wgsl`).
    workgroup: u32,
    clearance: Clearance,
    bound: RefCell<Option<Bound>>,
}

/// Dispatches `invocations` one-dimensional invocations in workgroups of `workgroup`, the
/// groups laid out over x and y within the adapter's per-dimension limit (the shaders index
/// `id.x + id.y · groups.x · WORKGROUP`).
fn dispatch_linear(ctx: &Context, pass: &mut wgpu::ComputePass, invocations: u32, workgroup: u32) {
    let groups = invocations.div_ceil(workgroup);
    let x = groups.min(ctx.limits().max_compute_workgroups_per_dimension.max(1));
    pass.dispatch_workgroups(x, groups.div_ceil(x), 1);
}

/// The clearance passes (`grid_clearance.wgsl`): x from the heads into `clearance`, y from
/// `clearance` into `scratch`, z from `scratch` back into `clearance`.
struct Clearance {
    /// One `u32` per cell: what the walk reads.
    clearance: wgpu::Buffer,
    /// One `u32` per cell: the y pass's output.
    scratch: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    /// The x, y and z passes.
    pipelines: [wgpu::ComputePipeline; 3],
    /// Their `@group(0)` bind groups (x reads the lists' heads, so it follows a pool change).
    groups: [wgpu::BindGroup; 3],
    /// Cells per workgroup (`WORKGROUP` in `grid_clearance.wgsl`).
    workgroup: u32,
}

impl Clearance {
    fn new(
        ctx: &Context,
        res: u32,
        grid_layout: &wgpu::BindGroupLayout,
        lists: &Lists,
    ) -> Result<Self> {
        let device = &ctx.device;
        let storage = |binding, read_only| {
            binding::buffer(
                binding,
                wgpu::ShaderStages::COMPUTE,
                wgpu::BufferBindingType::Storage { read_only },
            )
        };
        let layout = binding::layout(
            device,
            "gi.grid.clearance.layout",
            &[storage(0, true), storage(1, false)],
        );
        let buffer = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 4 * u64::from(res).pow(3),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        };
        let (clearance, scratch) = ctx.scoped("allocating the grid's clearance", || {
            (
                buffer("gi.grid.clearance"),
                buffer("gi.grid.clearance.scratch"),
            )
        })?;
        let pass = |axis| -> Result<(wgpu::ComputePipeline, u32)> {
            let program = crate::shaders::program("gi.grid.clearance", &[("AXIS", axis)])?;
            debug_assert_eq!(program.constant("REACH")?, CLEARANCE_REACH);
            let pipeline = crate::gi::compute::compute_pipeline(
                ctx,
                program,
                "clearance_pass",
                &[Some(&layout), None, Some(grid_layout), None],
            )?;
            Ok((pipeline, program.constant("WORKGROUP")?))
        };
        let ((x, workgroup), (y, _), (z, _)) = (pass("x")?, pass("y")?, pass("z")?);
        let pipelines = [x, y, z];
        let groups = Self::groups(device, &layout, &lists.heads, &clearance, &scratch);
        Ok(Self {
            clearance,
            scratch,
            layout,
            pipelines,
            groups,
            workgroup,
        })
    }

    fn groups(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        heads: &wgpu::Buffer,
        clearance: &wgpu::Buffer,
        scratch: &wgpu::Buffer,
    ) -> [wgpu::BindGroup; 3] {
        [
            (heads, clearance),
            (clearance, scratch),
            (scratch, clearance),
        ]
        .map(|(from, to)| {
            binding::group(
                device,
                "gi.grid.clearance.group",
                layout,
                &[(0, from.as_entire_binding()), (1, to.as_entire_binding())],
            )
        })
    }

    /// Follows a new pool: the x pass reads its heads.
    fn rebind(&mut self, device: &wgpu::Device, lists: &Lists) {
        self.groups = Self::groups(
            device,
            &self.layout,
            &lists.heads,
            &self.clearance,
            &self.scratch,
        );
    }

    /// Records the three passes into `pass`, after the binning, with the grid's `@group(2)`.
    fn encode(
        &self,
        ctx: &Context,
        pass: &mut wgpu::ComputePass,
        grid_group: &wgpu::BindGroup,
        res: u32,
    ) {
        pass.set_bind_group(2, grid_group, &[]);
        for (pipeline, group) in self.pipelines.iter().zip(&self.groups) {
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, group, &[]);
            dispatch_linear(ctx, pass, res.pow(3), self.workgroup);
        }
    }

    fn memory_bytes(&self) -> u64 {
        self.clearance.size() + self.scratch.size()
    }
}

impl BlockerGrid {
    /// A grid of `settings.grid³` cells with a pool sized for `max_triangles` blockers
    /// ([`nodes_estimate`]).
    pub fn new(ctx: &Context, settings: &GiSettings, max_triangles: u64) -> Result<Self> {
        Self::with_capacity(ctx, settings, nodes_estimate(max_triangles, settings.grid))
    }

    /// A grid whose pool holds `capacity` cell overlaps.
    pub fn with_capacity(ctx: &Context, settings: &GiSettings, capacity: u64) -> Result<Self> {
        settings
            .validate()
            .map_err(|reason| Error::invalid(crate::error::Setting::Gi, reason))?;
        let res = settings.grid;
        let device = &ctx.device;
        let grid_layout = Self::layout(ctx);
        let write_layout = Lists::layout(device, wgpu::ShaderStages::COMPUTE, false);
        let read_layout = Self::lists_layout(ctx);
        let lists = Self::lists(ctx, res, capacity)?;
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gi.grid.uniforms"),
            size: std::mem::size_of::<GridUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let program = crate::shaders::program("gi.grid.build", &[])?;
        let workgroup = program.constant("WORKGROUP")?;
        let pipeline = crate::gi::compute::compute_pipeline(
            ctx,
            program,
            "build",
            &[None, None, Some(&grid_layout), Some(&write_layout)],
        )?;
        let write_group = lists.bind_group(device, &write_layout, false);
        let clearance = Clearance::new(ctx, res, &grid_layout, &lists)?;
        let read_group = Self::read_group(device, &read_layout, &lists, &clearance);
        Ok(Self {
            res,
            lists,
            uniforms,
            grid_layout,
            write_layout,
            read_layout,
            write_group,
            read_group,
            pipeline,
            workgroup,
            clearance,
            bound: RefCell::new(None),
        })
    }

    fn lists(ctx: &Context, res: u32, capacity: u64) -> Result<Lists> {
        let cells = u64::from(res).pow(3);
        ctx.scoped("allocating the blocker grid", || {
            Lists::new(&ctx.device, "gi.grid.cells", cells, capacity, NODE_BYTES)
        })?
    }

    /// The readers' `@group(3)`: the lists' heads and nodes and the clearance.
    fn read_group(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        lists: &Lists,
        clearance: &Clearance,
    ) -> wgpu::BindGroup {
        binding::group(
            device,
            "gi.grid.read_group",
            layout,
            &[
                (0, lists.heads.as_entire_binding()),
                (1, lists.nodes.as_entire_binding()),
                (2, clearance.clearance.as_entire_binding()),
            ],
        )
    }

    /// `G`.
    pub fn res(&self) -> u32 {
        self.res
    }

    /// Nodes the pool holds.
    pub fn capacity(&self) -> u64 {
        self.lists.capacity
    }

    /// Bytes of the heads, the pool, the counter, the clearance and the uniforms.
    pub fn memory_bytes(&self) -> u64 {
        self.lists.memory_bytes() + self.clearance.memory_bytes() + self.uniforms.size()
    }

    /// Records the frame's binning of `blockers` into a grid over `bounds`: clears the lists,
    /// runs one invocation per triangle and then the clearance passes, timed as `gi.grid`. The uniforms are written
    /// through `ctx.queue`, so encode at most one grid per submission.
    pub fn encode(
        &self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        blockers: &BlockerTriangles,
        bounds: ([f32; 3], [f32; 3]),
        timer: &PassTimer,
    ) {
        let uniforms = GridUniforms::new(self.res, bounds, blockers.count);
        ctx.queue
            .write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniforms));
        self.bind(ctx, blockers);
        self.lists.clear(encoder);
        let bound = self.bound.borrow();
        let Some(bound) = bound.as_ref() else {
            return;
        };
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("gi.grid"),
            timestamp_writes: timer.compute_pass("gi.grid"),
        });
        if blockers.count > 0 {
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(2, &bound.group, &[]);
            pass.set_bind_group(3, &self.write_group, &[]);
            dispatch_linear(ctx, &mut pass, blockers.count, self.workgroup);
        }
        self.clearance
            .encode(ctx, &mut pass, &bound.group, self.res);
    }

    /// Makes the `@group(2)` bind group for `blockers`' buffer (kept while the buffer stays).
    fn bind(&self, ctx: &Context, blockers: &BlockerTriangles) {
        let mut bound = self.bound.borrow_mut();
        if bound
            .as_ref()
            .is_some_and(|b| b.triangles == blockers.buffer)
        {
            return;
        }
        let group = binding::group(
            &ctx.device,
            "gi.grid.group",
            &self.grid_layout,
            &[
                (0, self.uniforms.as_entire_binding()),
                (1, blockers.buffer.as_entire_binding()),
            ],
        );
        *bound = Some(Bound {
            triangles: blockers.buffer.clone(),
            group,
        });
    }

    /// The `@group(2)` layout of the grid: its uniforms (binding 0) and the triangles (binding
    /// 1), visible to compute and fragment shaders.
    pub fn layout(ctx: &Context) -> wgpu::BindGroupLayout {
        binding::layout(
            &ctx.device,
            "gi.grid.layout",
            &[
                binding::uniform(0, READERS),
                binding::buffer(
                    1,
                    READERS,
                    wgpu::BufferBindingType::Storage { read_only: true },
                ),
            ],
        )
    }

    /// The `@group(3)` layout of the read-only cell lists (heads at binding 0, nodes at 1) and
    /// the cells' clearance (binding 2), visible to compute and fragment shaders.
    pub fn lists_layout(ctx: &Context) -> wgpu::BindGroupLayout {
        let read_only = |b| {
            binding::buffer(
                b,
                READERS,
                wgpu::BufferBindingType::Storage { read_only: true },
            )
        };
        binding::layout(
            &ctx.device,
            "gi.grid.read_layout",
            &[read_only(0), read_only(1), read_only(2)],
        )
    }

    /// Reads the cells' clearance back (tests and debugging): per cell (index `x + G (y + G
    /// z)`), the Chebyshev distance in cells to the nearest listed cell, capped at
    /// [`CLEARANCE_REACH`]` + 1`; 0 for a listed cell.
    pub fn read_clearance(&self, ctx: &Context) -> Result<Vec<u32>> {
        let bytes = readback::copy_and_read_buffer(ctx, &self.clearance.clearance)?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }

    /// The `@group(2)` and `@group(3)` bind groups of the last [`Self::encode`]; `None` before
    /// the first.
    pub fn read_groups(&self) -> Option<(wgpu::BindGroup, wgpu::BindGroup)> {
        let bound = self.bound.borrow();
        bound
            .as_ref()
            .map(|b| (b.group.clone(), self.read_group.clone()))
    }

    /// The 16-byte counter a frame's binning counts its overlaps in, for callers that bring it
    /// back asynchronously (a `ReadbackRing`); decode its bytes with [`Self::decode_stats`].
    pub fn counter_buffer(&self) -> &wgpu::Buffer {
        &self.lists.counter
    }

    /// The statistics in the bytes of [`Self::counter_buffer`] (read back from a frame of this
    /// pool; short input reads as no overlaps).
    pub fn decode_stats(&self, counter: &[u8]) -> GridStats {
        let requested = counter
            .get(..4)
            .map_or(0, |b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
        GridStats {
            requested: u64::from(requested),
            capacity: self.lists.capacity,
        }
    }

    /// Reads the counter after a frame was submitted (blocking): how many overlaps it asked
    /// for.
    pub fn read_stats(&self, ctx: &Context) -> Result<GridStats> {
        let bytes = readback::copy_and_read_buffer(ctx, &self.lists.counter)?;
        Ok(self.decode_stats(&bytes))
    }

    /// After a frame that overflowed (`stats`), doubles the pool until it holds what the frame
    /// asked for, within the adapter's binding limit. Returns the new capacity, or `None` when
    /// nothing overflowed or the pool is already at its limit (the overflow stays reported).
    pub fn grow(&mut self, ctx: &Context, stats: &GridStats) -> Result<Option<u64>> {
        if !stats.overflowed() {
            return Ok(None);
        }
        let limits = ctx.limits();
        let max = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size)
            / NODE_BYTES;
        let mut capacity = self.lists.capacity.max(1);
        while capacity < stats.requested && capacity < max {
            capacity = capacity.saturating_mul(2);
        }
        let capacity = capacity.min(max);
        if capacity <= self.lists.capacity {
            return Ok(None);
        }
        self.lists = Self::lists(ctx, self.res, capacity)?;
        self.write_group = self
            .lists
            .bind_group(&ctx.device, &self.write_layout, false);
        self.clearance.rebind(&ctx.device, &self.lists);
        self.read_group =
            Self::read_group(&ctx.device, &self.read_layout, &self.lists, &self.clearance);
        Ok(Some(capacity))
    }

    /// Reads the grid back (tests and debugging): each cell's triangles.
    pub fn read(&self, ctx: &Context) -> Result<GridReadback> {
        let back = self.lists.read(ctx)?;
        let cells = (0..self.lists.slots as usize)
            .map(|slot| {
                let mut ids: Vec<u32> = back
                    .walk(slot, NODE_BYTES as usize)
                    .into_iter()
                    .map(|n| u32::from_le_bytes([n[0], n[1], n[2], n[3]]))
                    .collect();
                ids.sort_unstable();
                ids
            })
            .collect();
        Ok(GridReadback {
            res: self.res,
            cells,
            requested: u64::from(back.requested),
        })
    }

    /// Walks each segment `(from, to)` through the grid of the last [`Self::encode`] (after it
    /// was submitted) with the walk the indirect shadow uses, and reports the cells and what it
    /// found.
    pub fn probe(&self, ctx: &Context, segments: &[([f32; 3], [f32; 3])]) -> Result<Vec<Probe>> {
        let Some((grid_group, lists_group)) = self.read_groups() else {
            return Err(Error::invalid(
                crate::error::Setting::SceneUpload,
                "probing a blocker grid that was never built",
            ));
        };
        if segments.is_empty() {
            return Ok(Vec::new());
        }
        let device = &ctx.device;
        let points: Vec<[f32; 4]> = segments
            .iter()
            .flat_map(|(a, b)| [[a[0], a[1], a[2], 1.0], [b[0], b[1], b[2], 1.0]])
            .collect();
        let out_words = 8 + PROBE_CELLS;
        let out_bytes = (segments.len() * out_words * 4) as u64;
        let io_layout = binding::layout(
            device,
            "gi.grid.probe.layout",
            &[
                binding::buffer(
                    0,
                    wgpu::ShaderStages::COMPUTE,
                    wgpu::BufferBindingType::Storage { read_only: true },
                ),
                binding::buffer(
                    1,
                    wgpu::ShaderStages::COMPUTE,
                    wgpu::BufferBindingType::Storage { read_only: false },
                ),
            ],
        );
        let program = crate::shaders::program("gi.grid.probe", &[])?;
        let workgroup = program.constant("WORKGROUP")?;
        let pipeline = crate::gi::compute::compute_pipeline(
            ctx,
            program,
            "probe",
            &[
                Some(&io_layout),
                None,
                Some(&self.grid_layout),
                Some(&self.read_layout),
            ],
        )?;
        let out = ctx.scoped("probing the blocker grid", || {
            let input = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("gi.grid.probe.segments"),
                size: (points.len() * 16) as u64,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            ctx.queue
                .write_buffer(&input, 0, bytemuck::cast_slice(&points));
            let out = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("gi.grid.probe.out"),
                size: out_bytes,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let io = binding::group(
                device,
                "gi.grid.probe.group",
                &io_layout,
                &[(0, input.as_entire_binding()), (1, out.as_entire_binding())],
            );
            let mut encoder = device.create_command_encoder(&Default::default());
            {
                let mut pass = encoder.begin_compute_pass(&Default::default());
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &io, &[]);
                pass.set_bind_group(2, &grid_group, &[]);
                pass.set_bind_group(3, &lists_group, &[]);
                pass.dispatch_workgroups((segments.len() as u32).div_ceil(workgroup), 1, 1);
            }
            ctx.queue.submit([encoder.finish()]);
            out
        })?;
        let words: Vec<u32> =
            bytemuck::pod_collect_to_vec(&readback::copy_and_read_buffer(ctx, &out)?);
        Ok(words
            .chunks_exact(out_words)
            .map(|w| Probe {
                blocked: w[0] != 0,
                tests: w[1],
                cells: w[2],
                transmittance: [w[4], w[5], w[6]].map(f32::from_bits),
                visited: w[8..8 + (w[3] as usize).min(PROBE_CELLS)].to_vec(),
            })
            .collect())
    }
}
