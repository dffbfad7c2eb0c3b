//! The resolve's bind group: the lists, its uniforms, the opaque colour and the overflow
//! targets, laid out as `resolve.wgsl` declares them. Linked-list OIT and the embeddable
//! component ([`crate::oit::embed::ExactOit`]) both build it here.

use crate::gpu::binding;
use crate::oit::linked_list::overflow::OverflowTargets;
use crate::ppll::ListBuffers;
use wgpu::util::DeviceExt;

/// `ResolveUniforms` in `resolve.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct ResolveUniforms {
    width: u32,
    samples: u32,
    paged: u32,
    pad: u32,
}

/// The binding of the opaque colour: `opaque_samples` (4) under MSAA, `opaque` (5) without.
fn opaque_binding(samples: u32) -> u32 {
    if samples > 1 {
        4
    } else {
        5
    }
}

/// The bindings of the overflow targets: `overflow_accum` and `overflow_revealage` (6, 7)
/// without MSAA, their multisampled twins (8, 9) under it.
fn overflow_bindings(samples: u32) -> [u32; 2] {
    if samples > 1 {
        [8, 9]
    } else {
        [6, 7]
    }
}

/// The resolve's bind-group layout for a target of `samples` samples.
pub(crate) fn layout(device: &wgpu::Device, label: &str, samples: u32) -> wgpu::BindGroupLayout {
    let multisampled = samples > 1;
    let mut entries = vec![
        binding::storage(0, true),
        binding::storage(1, true),
        binding::storage(2, false),
        binding::uniform(3, wgpu::ShaderStages::FRAGMENT),
        binding::color_texture_samples(opaque_binding(samples), multisampled),
    ];
    for binding in overflow_bindings(samples) {
        entries.push(binding::color_texture_samples(binding, multisampled));
    }
    binding::layout(device, label, &entries)
}

/// The resolve's uniforms: the list width, the sample count and whether the lists are pages.
pub(crate) fn params(
    device: &wgpu::Device,
    label: &str,
    width: u32,
    samples: u32,
    paged: bool,
) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytemuck::bytes_of(&ResolveUniforms {
            width,
            samples,
            paged: u32::from(paged),
            pad: 0,
        }),
        usage: wgpu::BufferUsages::UNIFORM,
    })
}

/// What the resolve reads.
pub(crate) struct ResolveSources<'a> {
    pub(crate) lists: &'a ListBuffers,
    pub(crate) params: &'a wgpu::Buffer,
    /// The opaque colour it composites over (a copy, or the multisampled target itself).
    pub(crate) opaque: &'a wgpu::TextureView,
    pub(crate) overflow: &'a OverflowTargets,
    pub(crate) samples: u32,
}

/// The resolve's bind group on `layout` (from [`layout`] with the same sample count).
pub(crate) fn bind_group(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    sources: &ResolveSources<'_>,
) -> wgpu::BindGroup {
    let [accum, revealage] = overflow_bindings(sources.samples);
    let resources = [
        (0, sources.lists.heads.as_entire_binding()),
        (1, sources.lists.nodes.as_entire_binding()),
        (2, sources.lists.stats.as_entire_binding()),
        (3, sources.params.as_entire_binding()),
        (
            opaque_binding(sources.samples),
            wgpu::BindingResource::TextureView(sources.opaque),
        ),
        (
            accum,
            wgpu::BindingResource::TextureView(&sources.overflow.accum_view),
        ),
        (
            revealage,
            wgpu::BindingResource::TextureView(&sources.overflow.revealage_view),
        ),
    ];
    binding::group(device, label, layout, &resources)
}
