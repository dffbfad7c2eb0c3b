//! The per-pixel linked list (PPLL), after Yang, Hensley, Grün and Thibieroz, "Real-Time
//! Concurrent Linked List Construction on the GPU" (EGSR 2010).
//!
//! Three buffers: a head pointer per pixel, a pool of fixed-size nodes and a small stats buffer
//! whose first word is the allocation counter. A fragment shader takes a node with one
//! `atomicAdd` on the counter and links it in with one `atomicExchange` on its pixel's head.
//! Pointers are node index + 1, so 0 ends a list and a plain buffer clear (no CPU upload) empties
//! every list at the start of a frame.
//!
//! [`Alloc`] picks how a fragment takes its node: that one global atomic per fragment, one per
//! subgroup, or per-pixel pages of [`PAGE_NODES`] nodes (whose head word then packs the page and
//! its fill; [`pages_to_lists`] turns them back into lists).
//!
//! [`lists`] offers the same allocation scheme for any payload and any kind of slot (pixels,
//! grid cells), with a WGSL library and a doc example.
//!
//! # Memory
//! `4 · pixels` bytes of heads + `node bytes · capacity` bytes of nodes (16 for [`Node`], 12 for
//! [`CompactNode`]; [`NodeLayout`]) + 16 bytes of stats.
//! The default capacity is [`DEFAULT_FRAGMENTS_PER_PIXEL`] × pixels, clamped to the adapter's
//! `max_storage_buffer_binding_size` and `max_buffer_size`.

pub mod lists;

use crate::{Error, Result};
use lamina_core::layout::{CompactNode, ListStats, Node, COMPACT_MAX_NODES};

/// Bytes per node of the default layout ([`NodeLayout::Full16`]).
pub const NODE_BYTES: u64 = std::mem::size_of::<Node>() as u64;

/// How a linked-list node is laid out in the pool (`--nodes`). Only linked-list OIT reads it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum NodeLayout {
    /// 16 bytes ([`Node`]): four half floats, 24-bit depth, coverage, a 32-bit pointer, and the
    /// blend mode in two sign bits.
    #[default]
    Full16,
    /// 12 bytes ([`CompactNode`]): rgb9e5 colour, 24-bit depth with 8-bit alpha, a 24-bit
    /// pointer with the coverage. `over` only; at most [`COMPACT_MAX_NODES`] nodes.
    Compact12,
}

impl NodeLayout {
    /// Every layout.
    pub const ALL: &'static [NodeLayout] = &[NodeLayout::Full16, NodeLayout::Compact12];

    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            NodeLayout::Full16 => "full",
            NodeLayout::Compact12 => "compact",
        }
    }

    /// Parses a name as [`NodeLayout::name`] writes it.
    pub fn parse(name: &str) -> Option<NodeLayout> {
        NodeLayout::ALL.iter().copied().find(|l| l.name() == name)
    }

    /// Bytes per node.
    pub fn bytes(self) -> u64 {
        match self {
            NodeLayout::Full16 => NODE_BYTES,
            NodeLayout::Compact12 => std::mem::size_of::<CompactNode>() as u64,
        }
    }

    /// The most nodes a pool of this layout can address, whatever the adapter (no limit of its
    /// own for the 16-byte layout beyond the adapter's).
    pub fn max_nodes(self) -> u64 {
        match self {
            NodeLayout::Full16 => u64::MAX,
            NodeLayout::Compact12 => COMPACT_MAX_NODES,
        }
    }
}

impl std::fmt::Display for NodeLayout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Default pool size, in fragments per pixel on average.
pub const DEFAULT_FRAGMENTS_PER_PIXEL: u64 = 8;

/// The largest pool, in nodes, the adapter can bind.
pub fn max_capacity(limits: &wgpu::Limits) -> u64 {
    max_capacity_for(limits, NodeLayout::Full16)
}

/// The largest pool, in nodes of `layout`, the adapter can bind and the layout can address.
pub fn max_capacity_for(limits: &wgpu::Limits, layout: NodeLayout) -> u64 {
    (limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size)
        / layout.bytes())
    .min(layout.max_nodes())
}

/// The pool size to use: `requested` if given (checked against the limits), else the default
/// clamped to them.
pub fn pool_capacity(requested: Option<u64>, pixels: u64, limits: &wgpu::Limits) -> Result<u64> {
    pool_capacity_for(requested, pixels, limits, NodeLayout::Full16)
}

/// [`pool_capacity`] for nodes of `layout`. A compact pool asked for more than
/// [`COMPACT_MAX_NODES`] nodes is an [`Error::InvalidSetting`]: its 24-bit pointers cannot
/// address them.
pub fn pool_capacity_for(
    requested: Option<u64>,
    pixels: u64,
    limits: &wgpu::Limits,
    layout: NodeLayout,
) -> Result<u64> {
    let max = max_capacity_for(limits, layout);
    let bytes = layout.bytes();
    match requested {
        Some(0) => Err(Error::invalid(
            crate::error::Setting::PoolFragments,
            "the node pool needs at least one fragment",
        )),
        Some(n) if n > layout.max_nodes() => Err(Error::invalid(
            crate::error::Setting::PoolFragments,
            format!(
                "a pool of {n} nodes is more than the {} node layout addresses: its 24-bit next \
             pointers hold at most {} nodes (2^24 - 1); use the full layout or a smaller pool",
                layout.name(),
                layout.max_nodes()
            ),
        )),
        Some(n) if n > max => Err(Error::PoolTooLarge {
            needed: n.saturating_mul(bytes),
            limit: max * bytes,
        }),
        Some(n) => Ok(n),
        None => Ok((pixels * DEFAULT_FRAGMENTS_PER_PIXEL).clamp(1, max.max(1))),
    }
}

/// How a fragment obtains its node from the pool (`--alloc`). Every strategy stores the same
/// fragments in the same nodes ([`NodeLayout`]), so the resolved image is the same; they differ in
/// how many atomic operations on shared counters the store pass makes. Only linked-list OIT
/// reads it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Alloc {
    /// One global `atomicAdd` on the allocation counter per fragment (Yang et al. 2010).
    #[default]
    Atomic,
    /// One global `atomicAdd` per subgroup: the lanes that store a fragment share it and find
    /// their nodes with `subgroupExclusiveAdd`. Needs the `SUBGROUP` device feature.
    Subgroup,
    /// Per-pixel pages of [`PAGE_NODES`] nodes (Crassin 2010; Lefebvre et al. 2013): a fragment
    /// claims a slot in its pixel's page with a per-pixel atomic, and only the one that finds
    /// the page full takes a new page from the pool with a global `atomicAdd`. Partly filled
    /// pages waste pool space: up to `PAGE_NODES − 1` nodes per covered pixel.
    Paged,
}

impl Alloc {
    /// Every strategy, in the order the bench measures them.
    pub const ALL: &'static [Alloc] = &[Alloc::Atomic, Alloc::Subgroup, Alloc::Paged];

    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Alloc::Atomic => "atomic",
            Alloc::Subgroup => "subgroup",
            Alloc::Paged => "paged",
        }
    }

    /// Parses a name as [`Alloc::name`] writes it.
    pub fn parse(name: &str) -> Option<Alloc> {
        Alloc::ALL.iter().copied().find(|a| a.name() == name)
    }

    /// A pool size, in nodes, that holds `fragments` fragments spread over at most `slots`
    /// pixels (or samples, with per-sample nodes) whatever their distribution: `fragments` for
    /// the list strategies; for pages, every covered pixel may leave up to `PAGE_NODES − 1`
    /// nodes of its last page unused.
    pub fn nodes_for(self, fragments: u64, slots: u64) -> u64 {
        match self {
            Alloc::Atomic | Alloc::Subgroup => fragments,
            Alloc::Paged => fragments.saturating_add((PAGE_NODES - 1) * fragments.min(slots)),
        }
    }
}

impl std::fmt::Display for Alloc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Nodes per page of [`Alloc::Paged`].
pub const PAGE_NODES: u64 = 4;

/// Rewrites paged lists ([`Alloc::Paged`]: a head word per pixel packing `(page + 1) << 2 |
/// (nodes used − 1)`, pages of [`PAGE_NODES`] nodes linked through their first node's `next`)
/// as plain linked lists (`heads` of node index + 1, each node's `next` the same), so that
/// [`lamina_core::reference::resolve_lists`] and every other list walker can read them. The
/// nodes are packed at the front of a pool of the same size; a page pointer outside the pool
/// or a cycle ends that pixel's walk.
pub fn pages_to_lists(heads: &[u32], nodes: &[Node]) -> (Vec<u32>, Vec<Node>) {
    let page = PAGE_NODES as usize;
    let pool_pages = nodes.len() / page;
    let mut out: Vec<Node> = Vec::with_capacity(nodes.len());
    let lists = heads
        .iter()
        .map(|&word| {
            let mut head = 0u32;
            let mut pointer = (word >> 2) as usize;
            let mut used = (word & 3) as usize + 1;
            let mut walked = 0;
            while pointer != 0 && pointer <= pool_pages && walked < pool_pages {
                let base = (pointer - 1) * page;
                for node in &nodes[base..base + used] {
                    out.push(Node {
                        next: head,
                        ..*node
                    });
                    head = out.len() as u32;
                }
                walked += 1;
                used = page;
                pointer = nodes[base].next as usize;
            }
            head
        })
        .collect();
    out.resize(nodes.len(), Node::default());
    (lists, out)
}

/// The GPU buffers of one set of per-pixel lists.
pub struct ListBuffers {
    /// One head pointer per pixel (`oit.ppll.heads`).
    pub heads: wgpu::Buffer,
    /// The node pool (`oit.ppll.nodes`).
    pub nodes: wgpu::Buffer,
    /// [`ListStats`]; word 0 is the allocation counter (`oit.ppll.stats`).
    pub stats: wgpu::Buffer,
    /// Pool size in nodes.
    pub capacity: u64,
    /// Pixels covered.
    pub pixels: u64,
}

impl ListBuffers {
    /// Allocates lists for `pixels` pixels and a pool of `capacity` nodes.
    pub fn new(device: &wgpu::Device, pixels: u64, capacity: u64) -> Self {
        Self::with_layout(device, pixels, capacity, NodeLayout::Full16)
    }

    /// Allocates lists for `pixels` pixels and a pool of `capacity` nodes of `layout`.
    pub fn with_layout(
        device: &wgpu::Device,
        pixels: u64,
        capacity: u64,
        layout: NodeLayout,
    ) -> Self {
        let storage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST;
        let buffer = |label: &str, size: u64| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: storage,
                mapped_at_creation: false,
            })
        };
        Self {
            heads: buffer("oit.ppll.heads", 4 * pixels.max(1)),
            nodes: buffer("oit.ppll.nodes", layout.bytes() * capacity),
            stats: buffer("oit.ppll.stats", std::mem::size_of::<ListStats>() as u64),
            capacity,
            pixels,
        }
    }

    /// Empties every list and zeroes the counter, on the GPU.
    pub fn clear(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.clear_buffer(&self.heads, 0, None);
        encoder.clear_buffer(&self.stats, 0, None);
    }

    /// Bytes held by the three buffers.
    pub fn memory_bytes(&self) -> u64 {
        self.heads.size() + self.nodes.size() + self.stats.size()
    }
}

/// A storage-buffer layout entry visible to fragment shaders.
pub fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pages_become_lists() {
        let node = |depth: u32, next: u32| Node {
            depth_coverage: depth << 8 | 1,
            next,
            ..Node::default()
        };
        // Pool of 3 pages. Pixel 0: page 2 (full, older) then page 3 with 2 used; pixel 1:
        // page 1 with 1 used; pixel 2: empty.
        let mut nodes = vec![Node::default(); 12];
        nodes[0] = node(10, 0);
        for (i, n) in nodes[4..8].iter_mut().enumerate() {
            *n = node(20 + i as u32, 0);
        }
        nodes[8] = node(30, 2);
        nodes[9] = node(31, 0);
        let heads = [3 << 2 | 1, 1 << 2, 0];
        let (lists, flat) = pages_to_lists(&heads, &nodes);
        assert_eq!(flat.len(), nodes.len());
        let walk = |mut p: u32| {
            let mut depths = Vec::new();
            while p != 0 {
                let n = flat[p as usize - 1];
                depths.push(n.depth_coverage >> 8);
                p = n.next;
            }
            depths.sort_unstable();
            depths
        };
        assert_eq!(walk(lists[0]), vec![20, 21, 22, 23, 30, 31]);
        assert_eq!(walk(lists[1]), vec![10]);
        assert_eq!(lists[2], 0);
        // A cycle stops after the pool's page count.
        let mut cyclic = vec![Node::default(); 4];
        cyclic[0].next = 1;
        let (lists, once) = pages_to_lists(&[1 << 2], &cyclic);
        assert_eq!(lists, vec![1]);
        assert_eq!(once[0].next, 0);
    }

    #[test]
    fn alloc_names_and_pool_sizes() {
        for &a in Alloc::ALL {
            assert_eq!(Alloc::parse(a.name()), Some(a));
        }
        assert_eq!(Alloc::parse("magic"), None);
        assert_eq!(Alloc::Atomic.nodes_for(100, 10), 100);
        assert_eq!(Alloc::Paged.nodes_for(100, 10), 130);
        assert_eq!(Alloc::Paged.nodes_for(5, 10), 20);
    }

    #[test]
    fn pool_size_respects_the_binding_limit() {
        let limits = wgpu::Limits {
            max_storage_buffer_binding_size: 1600,
            max_buffer_size: 1 << 30,
            ..wgpu::Limits::default()
        };
        assert_eq!(max_capacity(&limits), 100);
        assert_eq!(pool_capacity(None, 10, &limits).unwrap(), 80);
        assert_eq!(pool_capacity(None, 1000, &limits).unwrap(), 100);
        assert_eq!(pool_capacity(Some(100), 1, &limits).unwrap(), 100);
        assert!(matches!(
            pool_capacity(Some(101), 1, &limits),
            Err(Error::PoolTooLarge {
                needed: 1616,
                limit: 1600
            })
        ));
        let big = wgpu::Limits {
            max_storage_buffer_binding_size: u32::MAX.into(),
            max_buffer_size: u64::MAX,
            ..wgpu::Limits::default()
        };
        assert_eq!(
            max_capacity_for(&big, NodeLayout::Compact12),
            COMPACT_MAX_NODES
        );
        assert!(matches!(
            pool_capacity_for(Some(COMPACT_MAX_NODES + 1), 1, &big, NodeLayout::Compact12),
            Err(Error::InvalidSetting { .. })
        ));
        assert_eq!(
            pool_capacity_for(Some(COMPACT_MAX_NODES), 1, &big, NodeLayout::Compact12).unwrap(),
            COMPACT_MAX_NODES
        );
        assert_eq!(max_capacity_for(&limits, NodeLayout::Compact12), 133);
        assert!(matches!(
            pool_capacity(Some(0), 1, &limits),
            Err(Error::InvalidSetting { .. })
        ));
    }
}
