//! Copying GPU buffers and textures back to the CPU.

use crate::gpu::Context;
use crate::{Error, Result};

/// Maps `buffer` (which must have `MAP_READ`) after the queue is idle and returns its bytes.
pub fn read_buffer(ctx: &Context, buffer: &wgpu::Buffer) -> Result<Vec<u8>> {
    let (sender, receiver) = std::sync::mpsc::channel();
    buffer.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = sender.send(r);
    });
    ctx.wait_idle()?;
    receiver
        .recv_timeout(std::time::Duration::from_secs(60))
        .map_err(|e| Error::Readback(format!("no map callback: {e}")))?
        .map_err(|e| Error::Readback(e.to_string()))?;
    let bytes = buffer
        .get_mapped_range(..)
        .map_err(|e| Error::Readback(e.to_string()))?
        .to_vec();
    buffer.unmap();
    Ok(bytes)
}

/// A staging buffer for copying `size` bytes out of a GPU resource.
pub fn staging_buffer(device: &wgpu::Device, label: &str, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(4),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// A GPU-side buffer that a frame copies its counters into (`COPY_DST`) so they can be copied
/// on to a staging buffer (`COPY_SRC`), at once or a few frames later.
pub fn snapshot_buffer(device: &wgpu::Device, label: &str, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(4),
        usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// Copies `source` into a new staging buffer and reads it back.
pub fn copy_and_read_buffer(ctx: &Context, source: &wgpu::Buffer) -> Result<Vec<u8>> {
    let staging = staging_buffer(&ctx.device, "lamina.readback.buffer", source.size());
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(source, 0, &staging, 0, source.size());
    ctx.queue.submit([encoder.finish()]);
    read_buffer(ctx, &staging)
}

/// A texture copy in flight: the staging buffer and the row layout needed to undo the padding.
pub struct TextureCopy {
    buffer: wgpu::Buffer,
    padded_row: u32,
    row: u32,
    /// Rows in all: the height times the array layers.
    rows: u32,
}

impl TextureCopy {
    /// Records a copy of mip 0 of a 2D `texture` (every array layer) with `bytes_per_texel`
    /// into a staging buffer.
    pub fn record(
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        bytes_per_texel: u32,
    ) -> Self {
        let (width, height) = (texture.width(), texture.height());
        let rows = height * texture.depth_or_array_layers();
        let row = width * bytes_per_texel;
        let padded_row =
            row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = staging_buffer(
            device,
            "lamina.readback.texture",
            u64::from(padded_row) * u64::from(rows),
        );
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row),
                    rows_per_image: Some(height),
                },
            },
            texture.size(),
        );
        Self {
            buffer,
            padded_row,
            row,
            rows,
        }
    }

    /// Waits for the copy and returns tightly packed rows, top row first, layer after layer.
    pub fn read(self, ctx: &Context) -> Result<Vec<u8>> {
        let padded = read_buffer(ctx, &self.buffer)?;
        let mut out = Vec::with_capacity((self.row * self.rows) as usize);
        for y in 0..self.rows as usize {
            let start = y * self.padded_row as usize;
            out.extend_from_slice(&padded[start..start + self.row as usize]);
        }
        Ok(out)
    }
}

/// Submits everything `encoder` holds, puts a fresh encoder (labelled `label`) in its place
/// and waits for `staging` to be readable: a mid-frame read, for the techniques that must see
/// a result before recording on (the depth peelers' occlusion queries; see
/// [`crate::oit::TechniqueKind::waits_mid_frame`]).
pub fn submit_so_far_and_read(
    ctx: &Context,
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    staging: &wgpu::Buffer,
) -> Result<Vec<u8>> {
    let done = std::mem::replace(
        encoder,
        ctx.device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(label) }),
    );
    ctx.queue.submit([done.finish()]);
    read_buffer(ctx, staging)
}
