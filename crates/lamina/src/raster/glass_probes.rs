//! The glass probes as every scene pipeline's frame group binds them (`@group(0)` bindings
//! 1–3, `gi/glass_probes.wgsl`): the buffer with the header that says whether they hold light,
//! the faces' 3D light texture and its sampler. [`crate::gi::glass_light`] fills them; without
//! GI the frame group binds [`unlit_probes`]. They live in the raster layer because the frame
//! group does: the layer below the GI passes that fill them.

/// The probes' header (`GlassProbes` in `glass_probes.wgsl`, before its `light` array).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct ProbeHeader {
    pub(crate) origin: [f32; 4],
    pub(crate) spacing: [f32; 4],
}

/// Bytes of a probe buffer of `p³` probes (header, then six `vec4<f32>` a probe).
pub(crate) fn probe_buffer_size(p: u32) -> u64 {
    std::mem::size_of::<ProbeHeader>() as u64 + 6 * 16 * u64::from(p).pow(3)
}

/// Format of the probes' light texture (filterable, writable from compute).
pub(crate) const LIGHT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// The glass probes as the frame group binds them: the buffer (header and faces), the faces'
/// light texture and its sampler.
pub struct ProbeResources {
    /// `GlassProbes` of `glass_probes.wgsl`.
    pub buffer: wgpu::Buffer,
    /// The faces, `P × P × 6P` (face `f` in z slab `f`), for filtered sampling.
    pub light: wgpu::Texture,
    /// A 3D view of [`Self::light`].
    pub light_view: wgpu::TextureView,
    /// Linear filtering, clamped to the edge.
    pub sampler: wgpu::Sampler,
}

impl ProbeResources {
    /// Probes of `p³` with `buffer`.
    pub(crate) fn new(device: &wgpu::Device, buffer: wgpu::Buffer, p: u32) -> Self {
        let light = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("gi.glass_light.light"),
            size: wgpu::Extent3d {
                width: p,
                height: p,
                depth_or_array_layers: 6 * p,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D3,
            format: LIGHT_FORMAT,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::STORAGE_BINDING,
            view_formats: &[],
        });
        let light_view = light.create_view(&wgpu::TextureViewDescriptor::default());
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("gi.glass_light.sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Self {
            buffer,
            light,
            light_view,
            sampler,
        }
    }

    /// Bytes of GPU memory held by the buffer and the texture.
    pub fn memory_bytes(&self) -> u64 {
        let size = self.light.size();
        self.buffer.size()
            + crate::gpu::binding::texture_bytes((size.width, size.height), LIGHT_FORMAT)
                * u64::from(size.depth_or_array_layers)
    }
}

/// Probes that hold no light: the header says so, one probe of zeros.
pub fn unlit_probes(device: &wgpu::Device) -> ProbeResources {
    use wgpu::util::DeviceExt;
    let mut bytes = bytemuck::bytes_of(&ProbeHeader {
        origin: [0.0; 4],
        spacing: [1.0, 1.0, 1.0, 1.0],
    })
    .to_vec();
    bytes.resize(probe_buffer_size(1) as usize, 0);
    let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("gi.glass_light.unlit"),
        contents: &bytes,
        usage: wgpu::BufferUsages::STORAGE,
    });
    ProbeResources::new(device, buffer, 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_is_what_glass_probes_wgsl_reads() {
        assert_eq!(std::mem::size_of::<ProbeHeader>(), 32);
        assert_eq!(probe_buffer_size(2), 32 + 6 * 16 * 8);
    }
}
