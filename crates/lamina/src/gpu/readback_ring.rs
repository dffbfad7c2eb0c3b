//! Reading small GPU buffers back without waiting for the GPU.
//!
//! [`crate::Renderer::render`] maps its buffers right after submitting, which stalls the
//! CPU until the frame is done. An interactive loop cannot afford that: it records copies of the
//! frame's counters and timestamps into staging buffers of a [`ReadbackRing`], asks for them to
//! be mapped once the frame is submitted, and collects them frames later, when the GPU has
//! finished them, with a non-blocking poll. Staging buffers are reused once read.
//!
//! # Implementation details
//!
//! Each frame in flight holds one staging buffer per source and a counter that the map
//! callbacks (run by `wgpu::Device::poll`) increment. Frames complete in submission order, so
//! [`ReadbackRing::take_ready`] only ever looks at the oldest ones. When
//! [`ReadbackRing::capacity`] frames are in flight, a new frame is not recorded at all (its
//! readback is skipped, and counted) instead of waiting.

use crate::{Error, Result};
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

/// One frame's readbacks in flight, tagged with what the caller needs to decode them.
struct InFlight<T> {
    tag: T,
    buffers: Vec<wgpu::Buffer>,
    mapped: Arc<AtomicUsize>,
    failed: Arc<AtomicBool>,
    started: bool,
}

/// A bounded queue of frames whose buffers are being copied back; see the module docs.
pub struct ReadbackRing<T> {
    label: &'static str,
    capacity: usize,
    in_flight: VecDeque<InFlight<T>>,
    free: Vec<wgpu::Buffer>,
    skipped: u64,
}

impl<T> ReadbackRing<T> {
    /// A ring that keeps at most `capacity` frames in flight (at least 1).
    pub fn new(label: &'static str, capacity: usize) -> Self {
        Self {
            label,
            capacity: capacity.max(1),
            in_flight: VecDeque::new(),
            free: Vec::new(),
            skipped: 0,
        }
    }

    /// The most frames in flight at once.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Frames recorded and not yet taken.
    pub fn in_flight(&self) -> usize {
        self.in_flight.len()
    }

    /// Frames whose readback was skipped because the ring was full.
    pub fn skipped(&self) -> u64 {
        self.skipped
    }

    /// Records copies of `sources` (buffer, bytes from offset 0) into staging buffers, tagged
    /// `tag`. Returns false, recording nothing, when the ring is full.
    pub fn record(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        sources: &[(&wgpu::Buffer, u64)],
        tag: T,
    ) -> bool {
        if self.in_flight.len() >= self.capacity {
            self.skipped += 1;
            return false;
        }
        let buffers = sources
            .iter()
            .map(|&(source, size)| {
                let staging = self.staging(device, size);
                encoder.copy_buffer_to_buffer(source, 0, &staging, 0, size);
                staging
            })
            .collect();
        self.in_flight.push_back(InFlight {
            tag,
            buffers,
            mapped: Arc::new(AtomicUsize::new(0)),
            failed: Arc::new(AtomicBool::new(false)),
            started: false,
        });
        true
    }

    /// Asks for the buffers recorded since the last call to be mapped; call after the
    /// encoder that [`Self::record`] wrote into was submitted.
    pub fn start_maps(&mut self) {
        for frame in self.in_flight.iter_mut().filter(|f| !f.started) {
            frame.started = true;
            for buffer in &frame.buffers {
                let (mapped, failed) = (frame.mapped.clone(), frame.failed.clone());
                buffer.map_async(wgpu::MapMode::Read, .., move |result| {
                    if result.is_err() {
                        failed.store(true, Ordering::Release);
                    }
                    mapped.fetch_add(1, Ordering::AcqRel);
                });
            }
        }
    }

    /// Polls the device without blocking and returns the frames whose buffers are all mapped,
    /// oldest first, with each buffer's bytes.
    pub fn take_ready(&mut self, device: &wgpu::Device) -> Result<Vec<(T, Vec<Vec<u8>>)>> {
        device
            .poll(wgpu::PollType::Poll)
            .map_err(|e| Error::Readback(format!("{}: {e}", self.label)))?;
        let mut ready = Vec::new();
        while let Some(frame) = self.in_flight.front() {
            if !frame.started || frame.mapped.load(Ordering::Acquire) < frame.buffers.len() {
                break;
            }
            let Some(frame) = self.in_flight.pop_front() else {
                break;
            };
            if frame.failed.load(Ordering::Acquire) {
                return Err(Error::Readback(format!(
                    "{}: mapping a staging buffer failed",
                    self.label
                )));
            }
            let mut contents = Vec::with_capacity(frame.buffers.len());
            for buffer in frame.buffers {
                let bytes = buffer
                    .get_mapped_range(..)
                    .map_err(|e| Error::Readback(e.to_string()))?
                    .to_vec();
                buffer.unmap();
                self.free.push(buffer);
                contents.push(bytes);
            }
            ready.push((frame.tag, contents));
        }
        Ok(ready)
    }

    /// A free staging buffer of exactly `size` bytes, or a new one.
    fn staging(&mut self, device: &wgpu::Device, size: u64) -> wgpu::Buffer {
        match self.free.iter().position(|b| b.size() == size.max(4)) {
            Some(i) => self.free.swap_remove(i),
            None => crate::gpu::readback::staging_buffer(device, self.label, size),
        }
    }
}
