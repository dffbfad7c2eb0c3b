//! The statistics the panel shows: set up for the window, the smoothed frame rate, and the
//! renderer's counters as they arrive.

use super::panel::Stats;
use super::surface::Gpu;
use lamina::TransparencyStats;

impl Stats {
    /// The statistics of a new window on `gpu` showing a scene of `triangles` triangles.
    pub fn new(gpu: &Gpu, triangles: usize) -> Self {
        Self {
            adapter: format!("{} ({:?})", gpu.ctx.info.name, gpu.ctx.info.backend),
            surface: gpu.describe(),
            triangles,
            ..Self::default()
        }
    }

    /// Folds a loop iteration of `seconds` into the smoothed loop rate.
    pub fn frame_took(&mut self, seconds: f32) {
        if seconds > 0.0 {
            let fps = 1.0 / f64::from(seconds);
            self.fps = if self.fps == 0.0 {
                fps
            } else {
                0.9 * self.fps + 0.1 * fps
            };
        }
    }

    /// Takes the counters and pass times of a frame `latency_frames` behind the newest, which the
    /// GPU has just been seen to complete.
    pub fn record(
        &mut self,
        stats: TransparencyStats,
        pass_ms: Vec<(String, f64)>,
        latency_frames: u64,
    ) {
        self.stats = Some(stats);
        let now = std::time::Instant::now();
        self.completed.push_back(now);
        while self
            .completed
            .front()
            .is_some_and(|t| now.duration_since(*t).as_secs_f64() > 1.0)
        {
            self.completed.pop_front();
        }
        self.gpu_ms = (!pass_ms.is_empty()).then(|| pass_ms.iter().map(|(_, ms)| ms).sum());
        self.pass_ms = pass_ms;
        self.latency_frames = latency_frames;
    }

    /// Forgets the counters and the last error (a new renderer was built).
    pub fn reset(&mut self) {
        self.error = None;
        self.stats = None;
        self.pass_ms.clear();
    }
}
