//! The renderer (L4): composes the raster layer, one transparency technique ([`crate::oit`])
//! and the GI passes ([`crate::gi`]) into a frame — opaque pass → transparency → encode to the
//! output target.
//!
//! [`Renderer`] owns the render targets, the shared pipelines and one transparency technique for
//! a fixed size; [`Renderer::render`] draws one [`GpuScene`](crate::GpuScene) from one camera
//! and reads the image and the frame's statistics back. Tests, `lamina render` and everything
//! else use this same path. Interactive callers use [`Renderer::submit`] instead, which records
//! the same passes but reads nothing back at once: the statistics arrive frames later through
//! [`Renderer::poll_stats`] (a [`ReadbackRing`](crate::gpu::readback_ring::ReadbackRing)), and
//! the pool grows from them, with no stall.

mod frame;
mod growth;
pub mod output;
pub mod passes;
pub mod settings;
mod setup;

pub use output::{FrameOutput, FrameReport, ListCapture, STATS_FRAMES_IN_FLIGHT};
pub use settings::Settings;
pub use setup::Renderer;
