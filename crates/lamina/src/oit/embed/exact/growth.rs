//! [`ExactOit`]'s statistics and pool growth: each frame's counters are copied into a
//! [`ReadbackRing`] slot and collected frames later with a non-blocking poll; a frame that asked
//! for more nodes than the pool held doubles the pool (see the parent module's docs). Nothing
//! here waits for the GPU.

use super::ExactOit;
use crate::gpu::Context;
use crate::ppll::{self, ListBuffers};
use crate::{Error, Result};
use lamina_core::layout::ListStats;

/// How many frames of statistics may be in flight before a frame's are skipped.
pub(super) const STATS_IN_FLIGHT: usize = 4;

/// What one frame's lists held, read back a few frames late by [`ExactOit::after_submit`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EmbedStats {
    /// The frame number ([`ExactOit::frames`] when it was resolved).
    pub frame: u64,
    /// Fragments the frame's store asked to keep (over all its tiles).
    pub fragments_requested: u64,
    /// The most any one tile asked for: what the pool must hold ([`ExactOit::render_tiled`];
    /// the frame's count without tiles).
    pub largest_tile: u64,
    /// The pool's capacity that frame.
    pub capacity: u64,
    /// Fragments that found no node and were blended into the overflow (none is lost).
    pub fragments_overflowed: u64,
    /// The longest list.
    pub max_list_length: u32,
    /// Pixels with more fragments than the resolve sorts exactly.
    pub pixels_over_limit: u32,
}

impl ExactOit {
    /// A buffer for `tiles` tiles' [`ListStats`], kept for the next frame with as many.
    pub(super) fn tile_snapshots(&mut self, device: &wgpu::Device, tiles: u32) -> wgpu::Buffer {
        match &self.tile_stats {
            Some((n, buffer)) if *n == tiles => buffer.clone(),
            _ => {
                let buffer = crate::gpu::readback::snapshot_buffer(
                    device,
                    "oit.embed.tile_stats",
                    u64::from(tiles) * self.lists.stats.size(),
                );
                self.tile_stats = Some((tiles, buffer.clone()));
                buffer
            }
        }
    }

    /// Queues this frame's statistics (`sources`: one [`ListStats`] per tile) for
    /// [`Self::after_submit`].
    pub(super) fn record_stats(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        sources: &[&wgpu::Buffer],
    ) {
        let sources: Vec<(&wgpu::Buffer, u64)> = sources.iter().map(|b| (*b, b.size())).collect();
        self.stats_ring.record(
            device,
            encoder,
            &sources,
            (self.frames, self.lists.capacity),
        );
        self.frames += 1;
    }

    /// Call after the app submitted the frame's work: starts reading its statistics back and
    /// collects those of earlier frames that the GPU has finished, without waiting. When one of
    /// them asked for more nodes than its pool held, grows the pool (see the module docs).
    /// Returns the newest statistics collected, if any.
    pub fn after_submit(&mut self, ctx: &Context) -> Result<Option<EmbedStats>> {
        self.stats_ring.start_maps();
        let ready = self.stats_ring.take_ready(&ctx.device)?;
        let mut newest = None;
        for ((frame, capacity), buffers) in ready {
            let Some(bytes) = buffers.first() else {
                continue;
            };
            let size = std::mem::size_of::<ListStats>();
            if bytes.len() < size {
                return Err(Error::Readback("short statistics buffer".into()));
            }
            // One ListStats per tile (one tile for `resolve`); each tile refilled the pool.
            let tiles: Vec<ListStats> = bytes
                .chunks_exact(size)
                .map(bytemuck::pod_read_unaligned)
                .collect();
            let requested = |t: &ListStats| u64::from(t.requested);
            let stats = EmbedStats {
                frame,
                fragments_requested: tiles.iter().map(requested).sum(),
                largest_tile: tiles.iter().map(requested).max().unwrap_or(0),
                capacity,
                fragments_overflowed: tiles
                    .iter()
                    .map(|t| requested(t).saturating_sub(capacity))
                    .sum(),
                max_list_length: tiles.iter().map(|t| t.max_list_length).max().unwrap_or(0),
                pixels_over_limit: tiles.iter().map(|t| t.pixels_over_limit).sum(),
            };
            newest = Some(stats);
        }
        if let Some(stats) = newest {
            self.latest = Some(stats);
            // A frame resolved before the last growth has nothing to say about the new pool.
            if self.desc.pool_growth && stats.capacity == self.lists.capacity {
                self.grow_for(ctx, stats.largest_tile)?;
            }
        }
        Ok(newest)
    }

    /// Doubles the pool until it holds `requested` nodes (within the device's limits), and
    /// rebinds everything that reads it.
    fn grow_for(&mut self, ctx: &Context, requested: u64) -> Result<()> {
        let max = ppll::max_capacity_for(&ctx.limits(), self.desc.node_layout);
        if requested <= self.lists.capacity || self.lists.capacity >= max {
            return Ok(());
        }
        let mut capacity = self.lists.capacity.max(1);
        while capacity < requested && capacity < max {
            capacity = capacity.saturating_mul(2);
        }
        let capacity = capacity.min(max);
        let lists = ctx.scoped("growing the embedded node pool", || {
            ListBuffers::with_layout(
                &ctx.device,
                self.lists.pixels,
                capacity,
                self.desc.node_layout,
            )
        })?;
        self.lists = lists;
        self.store_bind_group = super::store_group(
            &ctx.device,
            &self.store_layout,
            &self.lists,
            &self.store_params,
            self.opaque_depth.as_ref(),
        );
        self.resolve_bind_group = self
            .opaque_copy
            .as_ref()
            .map(|copy| self.resolve_group(&ctx.device, &copy.view));
        self.desc.pool_fragments = Some(capacity);
        self.growths += 1;
        Ok(())
    }

    /// How many times the pool has grown.
    pub fn growths(&self) -> u32 {
        self.growths
    }

    /// Frames resolved so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// The newest statistics [`Self::after_submit`] collected.
    pub fn latest_stats(&self) -> Option<EmbedStats> {
        self.latest
    }
}
