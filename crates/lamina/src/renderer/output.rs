//! What a frame reports: the image, statistics, lists.

use crate::oit::TransparencyStats;
use lamina_core::layout::Node;

/// What was read back for one frame.
#[derive(Clone, Debug)]
pub struct FrameOutput {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The image, RGBA8, sRGB-encoded, top row first.
    pub rgba8: Vec<u8>,
    /// The technique's statistics.
    pub stats: TransparencyStats,
    /// Samples that passed the depth test in the technique's first transparent geometry pass,
    /// counted by an occlusion query. For linked-list and precalc this is an independent count
    /// of the fragments the lists should hold.
    pub occluded_samples_passed: u64,
    /// The lists and the opaque image, when [`Settings::capture_lists`](crate::Settings::capture_lists) is set.
    pub capture: Option<ListCapture>,
    /// GPU milliseconds per pass label (empty without `TIMESTAMP_QUERY`).
    pub pass_ms: Vec<(String, f64)>,
    /// When this frame overflowed the node pool and [`Settings::pool_growth`](crate::Settings::pool_growth) is on: the
    /// capacity the pool was grown to for the next frame.
    pub pool_grown_to: Option<u64>,
    /// When this frame overflowed a pool already at its limit: the number of screen tiles the
    /// next frame's linked-list work is split into (see [`Settings::tiles`](crate::Settings::tiles)).
    pub tiles_grown_to: Option<u32>,
    /// When this frame's blocker grid (GI mode shadowed or the grid view) asked for more cell
    /// overlaps than its pool holds: the capacity the pool was grown to for the next frame
    /// (this frame's indirect shadow missed the overlaps that did not fit).
    pub gi_grid_grown_to: Option<u64>,
}

impl FrameOutput {
    /// Sum of the timed passes, or `None` when the adapter has no timestamp queries.
    pub fn gpu_ms(&self) -> Option<f64> {
        (!self.pass_ms.is_empty()).then(|| self.pass_ms.iter().map(|(_, ms)| ms).sum())
    }
}

/// The statistics of a frame recorded with [`Renderer::submit`](crate::Renderer::submit), read back without waiting.
#[derive(Clone, Debug)]
pub struct FrameReport {
    /// The frame's number: 0 for the renderer's first [`Renderer::submit`](crate::Renderer::submit).
    pub frame: u64,
    /// Frames submitted after this one by the time its statistics were read.
    pub latency_frames: u64,
    /// The technique's statistics.
    pub stats: TransparencyStats,
    /// GPU milliseconds per pass label (empty without `TIMESTAMP_QUERY`).
    pub pass_ms: Vec<(String, f64)>,
    /// As [`FrameOutput::pool_grown_to`]: the pool was grown after this frame.
    pub pool_grown_to: Option<u64>,
    /// As [`FrameOutput::tiles_grown_to`].
    pub tiles_grown_to: Option<u32>,
    /// As [`FrameOutput::gi_grid_grown_to`]: the blocker grid's pool was grown after this
    /// frame, or after an older one whose statistics arrived in the same call.
    pub gi_grid_grown_to: Option<u64>,
}

/// Frames whose statistics may be in flight at once before [`Renderer::submit`](crate::Renderer::submit) skips one's.
pub const STATS_FRAMES_IN_FLIGHT: usize = 4;

/// What a submitted frame's readback needs to be decoded: its number, the technique that
/// recorded it ([`Renderer`] rebuilds the technique when the pool grows) and its pass labels.
pub(super) struct PendingFrame {
    pub(super) frame: u64,
    pub(super) technique_generation: u64,
    pub(super) has_counters: bool,
    pub(super) has_grid_counter: bool,
    pub(super) pass_labels: Vec<&'static str>,
}

/// Per-pixel lists as the GPU built them, plus the opaque image they are composited over.
#[derive(Clone, Debug)]
pub struct ListCapture {
    /// Head pointer per pixel (node index + 1; 0 = empty).
    pub heads: Vec<u32>,
    /// The node pool.
    pub nodes: Vec<Node>,
    /// Linear opaque colour per pixel, before transparency (under MSAA, the mean of the samples).
    pub opaque: Vec<[f32; 3]>,
    /// MSAA samples per pixel the lists' coverage masks refer to.
    pub samples: u32,
}

/// Decodes tightly packed `Rgba16Float` texels to linear RGB.
pub(super) fn decode_rgba16f(bytes: &[u8]) -> Vec<[f32; 3]> {
    bytes
        .chunks_exact(8)
        .map(|t| {
            let half =
                |i: usize| lamina_core::color::f16_to_f32(u16::from_le_bytes([t[i], t[i + 1]]));
            [half(0), half(2), half(4)]
        })
        .collect()
}
