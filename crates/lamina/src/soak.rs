//! Long runs: render many frames while changing size, technique and MSAA, and watch memory.
//!
//! A soak run renders `frames` frames in segments of `change_every` frames. Each segment starts a
//! fresh [`Renderer`] with the next size, technique and sample count of the cycle and uploads the
//! scene again, so that targets, pools, pipelines and scene buffers are created and dropped over
//! and over. Host memory (resident set size) and GPU memory (wgpu's allocator report, where the
//! backend has one) are sampled at the start of every segment and after the last frame. Once a
//! full cycle has run, every path has warmed its caches, so a leak shows as growth from the
//! sample after the first cycle to the last one.

use crate::gpu::Context;
use crate::{Renderer, Result, Settings, TechniqueKind};
use lamina_core::scene::Scene;

/// What a soak run cycles through.
#[derive(Clone, Debug)]
pub struct SoakPlan {
    /// Frames to render in all.
    pub frames: u64,
    /// Frames between changes of size, technique and MSAA.
    pub change_every: u64,
    /// Sizes, in turn.
    pub sizes: Vec<(u32, u32)>,
    /// Techniques, in turn.
    pub techniques: Vec<TechniqueKind>,
    /// MSAA sample counts, in turn (a technique without MSAA support runs at 1).
    pub msaa: Vec<u32>,
}

impl SoakPlan {
    /// Segments until sizes, techniques and sample counts all come round together: their
    /// lists' least common multiple.
    pub fn cycle_segments(&self) -> u64 {
        [self.sizes.len(), self.techniques.len(), self.msaa.len()]
            .into_iter()
            .fold(1, lcm) as u64
    }
}

/// Memory in use at one point of the run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MemorySample {
    /// Frames rendered before the sample.
    pub frame: u64,
    /// Resident set size of this process, in bytes (Linux only).
    pub host_rss_bytes: Option<u64>,
    /// Bytes the GPU allocator has handed out, where the backend reports it.
    pub gpu_allocated_bytes: Option<u64>,
    /// Live GPU allocations, where the backend reports them.
    pub gpu_allocations: Option<u64>,
}

/// The outcome of a soak run.
#[derive(Clone, Debug, Default)]
pub struct SoakReport {
    /// Frames rendered.
    pub frames: u64,
    /// Renderers built (one per segment).
    pub segments: u64,
    /// Segments in one full cycle of sizes, techniques and sample counts.
    pub cycle: u64,
    /// A sample at the start of every segment, and one after the last frame.
    pub samples: Vec<MemorySample>,
}

impl SoakReport {
    /// Host RSS growth from the sample after the first full cycle (every path warmed) to the
    /// last sample, in bytes; `None` when the run was shorter than a cycle or has no RSS.
    pub fn host_growth_bytes(&self) -> Option<i64> {
        self.growth(|s| s.host_rss_bytes)
    }

    /// The same for GPU allocator bytes.
    pub fn gpu_growth_bytes(&self) -> Option<i64> {
        self.growth(|s| s.gpu_allocated_bytes)
    }

    /// Host RSS growth over each full cycle after the first, in bytes. A leak grows every
    /// cycle; an allocator that grows an arena once grows one. `None` without RSS.
    pub fn host_growth_per_cycle(&self) -> Option<Vec<i64>> {
        let cycle = usize::try_from(self.cycle).ok().filter(|&c| c > 0)?;
        let rss = |i: usize| self.samples.get(i)?.host_rss_bytes.map(|b| b as i64);
        let cycles = (self.samples.len().saturating_sub(1)) / cycle;
        (2..=cycles)
            .map(|k| Some(rss(k * cycle)? - rss((k - 1) * cycle)?))
            .collect()
    }

    fn growth(&self, value: impl Fn(&MemorySample) -> Option<u64>) -> Option<i64> {
        let after_cycle = self.samples.get(usize::try_from(self.cycle).ok()?)?;
        let last = self.samples.last()?;
        if std::ptr::eq(after_cycle, last) {
            return None;
        }
        Some(value(last)? as i64 - value(after_cycle)? as i64)
    }
}

/// Samples memory now.
pub fn sample_memory(ctx: &Context, frame: u64) -> MemorySample {
    let report = ctx.device.generate_allocator_report();
    MemorySample {
        frame,
        host_rss_bytes: host_rss_bytes(),
        gpu_allocated_bytes: report.as_ref().map(|r| r.total_allocated_bytes),
        gpu_allocations: report.as_ref().map(|r| r.allocations.len() as u64),
    }
}

/// This process's resident set size, from `/proc/self/status` (Linux).
pub fn host_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Runs `plan` on `scene`, calling `progress(frames_done)` after every frame.
pub fn soak(
    ctx: &Context,
    scene: &Scene,
    plan: &SoakPlan,
    mut progress: impl FnMut(u64),
) -> Result<SoakReport> {
    if plan.frames == 0
        || plan.change_every == 0
        || plan.sizes.is_empty()
        || plan.techniques.is_empty()
        || plan.msaa.is_empty()
    {
        return Err(crate::Error::invalid(crate::error::Setting::Soak,
            "a soak needs at least one frame, size, technique and sample count, and change_every ≥ 1",
        ));
    }
    let mut report = SoakReport {
        cycle: plan.cycle_segments(),
        ..SoakReport::default()
    };
    let mut done = 0;
    while done < plan.frames {
        let segment = report.segments as usize;
        report.samples.push(sample_memory(ctx, done));
        let (width, height) = plan.sizes[segment % plan.sizes.len()];
        let technique = plan.techniques[segment % plan.techniques.len()];
        let msaa = if technique.supports_msaa() {
            plan.msaa[segment % plan.msaa.len()]
        } else {
            1
        };
        let mut renderer = Renderer::new(
            ctx,
            Settings {
                width,
                height,
                technique,
                msaa,
                ..Settings::default()
            },
        )?;
        let gpu_scene = renderer.upload(ctx, scene)?;
        for _ in 0..plan.change_every.min(plan.frames - done) {
            renderer.render(ctx, &gpu_scene, &scene.camera)?;
            done += 1;
            progress(done);
        }
        report.segments += 1;
    }
    ctx.wait_idle()?;
    report.samples.push(sample_memory(ctx, done));
    report.frames = done;
    Ok(report)
}

fn lcm(a: usize, b: usize) -> usize {
    fn gcd(a: usize, b: usize) -> usize {
        if b == 0 {
            a
        } else {
            gcd(b, a % b)
        }
    }
    a / gcd(a, b) * b
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(cycle: u64, rss: &[u64]) -> SoakReport {
        SoakReport {
            frames: rss.len() as u64,
            segments: rss.len() as u64 - 1,
            cycle,
            samples: rss
                .iter()
                .enumerate()
                .map(|(i, &b)| MemorySample {
                    frame: i as u64,
                    host_rss_bytes: Some(b),
                    ..MemorySample::default()
                })
                .collect(),
        }
    }

    #[test]
    fn growth_per_cycle_starts_after_the_warm_cycle() {
        // Cycle of 2 segments, three cycles: samples at 0..=6; cycles end at 2, 4, 6.
        let r = report(2, &[0, 50, 100, 90, 130, 400, 125]);
        assert_eq!(r.host_growth_per_cycle(), Some(vec![30, -5]));
        assert_eq!(r.host_growth_bytes(), Some(25));
    }

    #[test]
    fn a_run_of_one_cycle_has_no_measured_cycle() {
        assert_eq!(
            report(3, &[0, 1, 2, 3]).host_growth_per_cycle(),
            Some(vec![])
        );
        assert_eq!(report(0, &[0, 1]).host_growth_per_cycle(), None);
    }
}
