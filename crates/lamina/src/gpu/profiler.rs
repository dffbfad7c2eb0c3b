//! GPU pass timing with timestamp queries.
//!
//! A [`PassTimer`] hands each pass a pair of timestamp slots through
//! [`PassTimer::render_pass`] / [`PassTimer::compute_pass`]; after the frame is submitted,
//! [`PassTimer::read`] returns milliseconds per pass label (passes that share a label, such as
//! the layers of depth peeling, are summed). Without `TIMESTAMP_QUERY` the timer is disabled and
//! every pass gets `None`, so code never needs to ask.

use crate::gpu::{readback, Context};
use crate::Result;
use std::cell::RefCell;

/// Timestamp slots for up to this many passes per frame.
pub const MAX_TIMED_PASSES: u32 = 256;

/// Per-frame GPU timestamps for labelled passes.
pub struct PassTimer {
    queries: Option<(wgpu::QuerySet, wgpu::Buffer)>,
    labels: RefCell<Vec<&'static str>>,
    period_ns: f32,
}

impl PassTimer {
    /// A timer on `ctx`; disabled when the device lacks `TIMESTAMP_QUERY`.
    pub fn new(ctx: &Context) -> Self {
        let queries = ctx.has(wgpu::Features::TIMESTAMP_QUERY).then(|| {
            let set = ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("gpu.timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: 2 * MAX_TIMED_PASSES,
            });
            let resolve = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("gpu.timestamps.resolve"),
                size: 16 * u64::from(MAX_TIMED_PASSES),
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            (set, resolve)
        });
        Self {
            queries,
            labels: RefCell::new(Vec::new()),
            period_ns: ctx.queue.get_timestamp_period(),
        }
    }

    /// True when passes are really timed.
    pub fn enabled(&self) -> bool {
        self.queries.is_some()
    }

    /// Forgets the previous frame's passes.
    pub fn begin_frame(&self) {
        self.labels.borrow_mut().clear();
    }

    fn slot(&self, label: &'static str) -> Option<(&wgpu::QuerySet, u32)> {
        let (set, _) = self.queries.as_ref()?;
        let mut labels = self.labels.borrow_mut();
        let index = labels.len() as u32;
        if index >= MAX_TIMED_PASSES {
            return None;
        }
        labels.push(label);
        Some((set, 2 * index))
    }

    /// Timestamp writes for a render pass labelled `label`.
    pub fn render_pass(&self, label: &'static str) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        self.slot(label)
            .map(|(query_set, i)| wgpu::RenderPassTimestampWrites {
                query_set,
                beginning_of_pass_write_index: Some(i),
                end_of_pass_write_index: Some(i + 1),
            })
    }

    /// Timestamp writes for a compute pass labelled `label`.
    pub fn compute_pass(
        &self,
        label: &'static str,
    ) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        self.slot(label)
            .map(|(query_set, i)| wgpu::ComputePassTimestampWrites {
                query_set,
                beginning_of_pass_write_index: Some(i),
                end_of_pass_write_index: Some(i + 1),
            })
    }

    /// Records the resolve of this frame's timestamps (call at the end of the frame's last
    /// encoder) and returns the buffer holding them, its byte count and the pass labels, for a
    /// readback now ([`Self::resolve`]) or later ([`crate::gpu::readback_ring`]).
    pub fn resolve_source(
        &self,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Option<(&wgpu::Buffer, u64, Vec<&'static str>)> {
        let (set, resolve) = self.queries.as_ref()?;
        let labels = self.labels.borrow().clone();
        let count = 2 * labels.len() as u32;
        if count == 0 {
            return None;
        }
        encoder.resolve_query_set(set, 0..count, resolve, 0);
        Some((resolve, 8 * u64::from(count), labels))
    }

    /// Records the copy of this frame's timestamps into a staging buffer (call at the end of the
    /// frame's last encoder).
    pub fn resolve(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Option<wgpu::Buffer> {
        let (resolve, bytes, _) = self.resolve_source(encoder)?;
        let staging = readback::staging_buffer(device, "gpu.timestamps.readback", bytes);
        encoder.copy_buffer_to_buffer(resolve, 0, &staging, 0, bytes);
        Some(staging)
    }

    /// Milliseconds per pass label, in first-use order, from the buffer [`Self::resolve`] made.
    pub fn read(&self, ctx: &Context, staging: &wgpu::Buffer) -> Result<Vec<(String, f64)>> {
        let bytes = readback::read_buffer(ctx, staging)?;
        Ok(self.decode(&bytes, &self.labels.borrow()))
    }

    /// Milliseconds per pass label, in first-use order, from resolved timestamp `bytes` of the
    /// passes `labels` (passes that share a label are summed).
    pub fn decode(&self, bytes: &[u8], labels: &[&'static str]) -> Vec<(String, f64)> {
        let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(bytes);
        let mut out: Vec<(String, f64)> = Vec::new();
        for (pair, label) in ticks.chunks_exact(2).zip(labels) {
            let ms = pair[1].saturating_sub(pair[0]) as f64 * f64::from(self.period_ns) * 1e-6;
            match out.iter_mut().find(|(l, _)| l == label) {
                Some((_, total)) => *total += ms,
                None => out.push(((*label).to_owned(), ms)),
            }
        }
        out
    }
}
