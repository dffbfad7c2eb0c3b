//! Per-slot linked lists with any payload: the allocation scheme of the paper (one `atomicAdd`
//! on a counter, one `atomicExchange` on the slot's head) as a building block for other passes,
//! such as the per-cell blocker lists of a 3D grid.
//!
//! The WGSL side is three parts composed after the caller's `struct Payload`: [`TYPES_WGSL`]
//! (`ListNode { payload, next }`), then [`WRITE_WGSL`] (`list_push(slot, payload) -> bool`) in the
//! pass that builds the lists, or [`READ_WGSL`] (`list_first(slot)`, `list_node(pointer)`) in a
//! pass that walks them. Both bind the buffers at `@group(3)` ([`LISTS_GROUP`]): heads at
//! binding 0, nodes at 1, the counter at 2 (writing only).
//!
//! ```no_run
//! # fn demo(ctx: &lamina::gpu::Context) -> lamina::Result<()> {
//! use lamina::ppll::lists::{Lists, READ_WGSL, TYPES_WGSL, WRITE_WGSL};
//! // A payload of two words: WGSL lays ListNode out as 12 bytes.
//! const PAYLOAD: &str = "struct Payload { triangle: u32, weight: f32 }";
//! const BUILD: &str = "@compute @workgroup_size(64) fn build(@builtin(global_invocation_id) id: vec3<u32>) {
//!     _ = list_push(id.x % 32u, Payload(id.x, 1.0));
//! }";
//! let source = [PAYLOAD, TYPES_WGSL, WRITE_WGSL, BUILD].join("\n");
//! let lists = Lists::new(&ctx.device, "grid.cells", 32, 4096, 12)?;
//! let layout = Lists::layout(&ctx.device, wgpu::ShaderStages::COMPUTE, false);
//! let bind_group = lists.bind_group(&ctx.device, &layout, false);
//! // ... create a compute pipeline from `source` with `layout` at group 3, then per frame:
//! let mut encoder = ctx.device.create_command_encoder(&Default::default());
//! lists.clear(&mut encoder);
//! // ... dispatch `build` with `bind_group`; a later pass composes READ_WGSL instead.
//! # let _ = (source, bind_group, READ_WGSL);
//! # Ok(()) }
//! ```

use crate::gpu::{binding, readback, Context};
use crate::{Error, Result};

/// The bind group index the list parts use.
pub const LISTS_GROUP: u32 = 3;
/// `ListNode { payload: Payload, next: u32 }` and `LIST_END`.
pub const TYPES_WGSL: &str = include_str!("lists_types.wgsl");
/// `list_push(slot, payload) -> bool`, with read-write bindings.
pub const WRITE_WGSL: &str = include_str!("lists_write.wgsl");
/// `list_first(slot)` and `list_node(pointer)`, with read-only bindings.
pub const READ_WGSL: &str = include_str!("lists_read.wgsl");

/// The buffers of one set of generic lists.
pub struct Lists {
    /// One head pointer per slot.
    pub heads: wgpu::Buffer,
    /// The node pool.
    pub nodes: wgpu::Buffer,
    /// 16 bytes; word 0 counts the nodes asked for.
    pub counter: wgpu::Buffer,
    /// Slots (pixels, cells, ...).
    pub slots: u64,
    /// Pool size in nodes.
    pub capacity: u64,
    /// Bytes per node, as WGSL lays out `ListNode` for the caller's payload.
    pub node_bytes: u64,
}

/// The lists as read back: head pointers, the node pool's bytes, and the nodes asked for.
#[derive(Clone, Debug)]
pub struct ListsReadback {
    /// Head pointer per slot (node index + 1; 0 = empty).
    pub heads: Vec<u32>,
    /// The pool, `node_bytes` per node.
    pub nodes: Vec<u8>,
    /// Nodes the passes asked for (stored ones are `min(requested, capacity)`).
    pub requested: u32,
}

impl ListsReadback {
    /// The byte ranges of the nodes of `slot`'s list, first (newest) to last. Stops at a pointer
    /// outside the pool or after as many steps as there are nodes (a cycle).
    pub fn walk(&self, slot: usize, node_bytes: usize) -> Vec<&[u8]> {
        let pool = self.nodes.len() / node_bytes.max(1);
        let mut out = Vec::new();
        let mut pointer = self.heads.get(slot).copied().unwrap_or(0) as usize;
        while pointer != 0 && pointer <= pool && out.len() < pool {
            let node = &self.nodes[(pointer - 1) * node_bytes..pointer * node_bytes];
            out.push(node);
            let next = &node[node_bytes - 4..];
            pointer = u32::from_le_bytes([next[0], next[1], next[2], next[3]]) as usize;
        }
        out
    }
}

impl Lists {
    /// Allocates lists for `slots` slots and a pool of `capacity` nodes of `node_bytes` bytes
    /// (a multiple of 4, at least 8: the payload plus the `next` word).
    pub fn new(
        device: &wgpu::Device,
        label: &str,
        slots: u64,
        capacity: u64,
        node_bytes: u64,
    ) -> Result<Self> {
        if node_bytes < 8 || !node_bytes.is_multiple_of(4) {
            return Err(Error::invalid(crate::error::Setting::Lists, format!(
                "{label}: a list node of {node_bytes} bytes; it must be a multiple of 4 and at least 8"
            )));
        }
        if slots == 0 || capacity == 0 {
            return Err(Error::invalid(
                crate::error::Setting::Lists,
                format!("{label}: lists need at least one slot and one node"),
            ));
        }
        let limits = device.limits();
        let limit = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        for (what, bytes) in [
            ("nodes", capacity.saturating_mul(node_bytes)),
            ("heads", slots.saturating_mul(4)),
        ] {
            if bytes > limit {
                return Err(Error::invalid(crate::error::Setting::Lists, format!(
                    "{label}: {bytes} bytes of {what} exceed the adapter's binding limit of {limit} bytes"
                )));
            }
        }
        let usage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST;
        let buffer = |suffix: &str, size: u64| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(&format!("{label}.{suffix}")),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        Ok(Self {
            heads: buffer("heads", 4 * slots),
            nodes: buffer("nodes", node_bytes * capacity),
            counter: buffer("counter", 16),
            slots,
            capacity,
            node_bytes,
        })
    }

    /// The bind group layout the list parts expect at `@group(3)`: read-write for
    /// [`WRITE_WGSL`], read-only (heads and nodes only) for [`READ_WGSL`].
    pub fn layout(
        device: &wgpu::Device,
        visibility: wgpu::ShaderStages,
        read_only: bool,
    ) -> wgpu::BindGroupLayout {
        let storage = |b, ro| {
            binding::buffer(
                b,
                visibility,
                wgpu::BufferBindingType::Storage { read_only: ro },
            )
        };
        let mut entries = vec![storage(0, read_only), storage(1, read_only)];
        if !read_only {
            entries.push(storage(2, false));
        }
        binding::layout(device, "ppll.lists.layout", &entries)
    }

    /// A bind group for a layout from [`Self::layout`] made with the same `read_only`.
    pub fn bind_group(
        &self,
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        read_only: bool,
    ) -> wgpu::BindGroup {
        let mut resources = vec![
            (0, self.heads.as_entire_binding()),
            (1, self.nodes.as_entire_binding()),
        ];
        if !read_only {
            resources.push((2, self.counter.as_entire_binding()));
        }
        binding::group(device, "ppll.lists.bind_group", layout, &resources)
    }

    /// Empties every list and zeroes the counter, on the GPU.
    pub fn clear(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.clear_buffer(&self.heads, 0, None);
        encoder.clear_buffer(&self.counter, 0, None);
    }

    /// Bytes held by the three buffers.
    pub fn memory_bytes(&self) -> u64 {
        self.heads.size() + self.nodes.size() + self.counter.size()
    }

    /// Reads the lists back (for tests and debugging).
    pub fn read(&self, ctx: &Context) -> Result<ListsReadback> {
        let heads = readback::copy_and_read_buffer(ctx, &self.heads)?;
        let nodes = readback::copy_and_read_buffer(ctx, &self.nodes)?;
        let counter = readback::copy_and_read_buffer(ctx, &self.counter)?;
        Ok(ListsReadback {
            heads: bytemuck::pod_collect_to_vec(&heads),
            nodes,
            requested: u32::from_le_bytes([counter[0], counter[1], counter[2], counter[3]]),
        })
    }
}
