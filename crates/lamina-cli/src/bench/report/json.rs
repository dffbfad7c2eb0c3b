//! The run as written to `--json` (schema in `docs/bench.md`).

use crate::bench::measure::Outcome;
use crate::bench::report::rows::{mean_list, store_rate, Row, SceneRun};
use lamina::{Alloc, SortMethod, TechniqueKind};
use serde::Serialize;
use std::collections::BTreeMap;

/// The adapter as the report names it.
#[derive(Serialize, Clone, Debug)]
pub struct AdapterJson {
    /// Adapter name.
    pub name: String,
    /// Backend (Vulkan, Metal, Dx12, Gl).
    pub backend: String,
    /// Device type (DiscreteGpu, IntegratedGpu, Cpu, ...).
    pub device_type: String,
    /// Driver name and version.
    pub driver: String,
}

impl AdapterJson {
    /// The adapter of `ctx`.
    pub fn new(ctx: &lamina::gpu::Context) -> Self {
        let info = &ctx.info;
        Self {
            name: info.name.clone(),
            backend: format!("{:?}", info.backend),
            device_type: format!("{:?}", info.device_type),
            driver: format!("{} {}", info.driver, info.driver_info)
                .trim()
                .to_owned(),
        }
    }

    /// True for a CPU implementation (lavapipe, llvmpipe, WARP, SwiftShader).
    pub fn is_cpu(&self) -> bool {
        self.device_type == "Cpu"
    }
}

/// The whole run, as written to `--json`.
#[derive(Serialize, Debug)]
pub struct BenchJson {
    /// The `lamina` version that measured.
    pub lamina_version: &'static str,
    /// The adapter every number comes from.
    pub adapter: AdapterJson,
    /// Frame width in pixels.
    pub width: u32,
    /// Frame height in pixels.
    pub height: u32,
    /// Timed frames per technique.
    pub frames: u32,
    /// Untimed warm-up frames before them.
    pub warmup: u32,
    /// `--max-layers`.
    pub max_layers: u32,
    /// MSAA samples per pixel.
    pub msaa: u32,
    /// `"gpu-timestamps"` or `"wall-clock"`.
    pub timing: &'static str,
    /// What the times mean on this adapter, in words.
    pub timing_note: String,
    /// `"layers"` for `--sweep layers`, else null.
    pub sweep: Option<&'static str>,
    /// One entry per scene.
    pub scenes: Vec<SceneJson>,
    /// One entry per scene × technique.
    pub results: Vec<ResultJson>,
}

/// A scene of the run.
#[derive(Serialize, Debug)]
pub struct SceneJson {
    /// Short name (as in `results[].scene`).
    pub scene: String,
    /// The `--scene` argument.
    pub source: String,
    /// Layer count of a sweep scene.
    pub layers: Option<u32>,
    /// True when the bench made every mesh transparent (alpha 0.5).
    pub made_transparent: bool,
    /// Node pool size given to the techniques (null: the renderer's default).
    pub pool_fragments: Option<u64>,
    /// Fragments the linked-list reference asked to store.
    pub fragments_requested: Option<u64>,
    /// Fragments per pixel from the linked-list reference.
    pub depth_complexity: Option<ComplexityJson>,
    /// Why there is no linked-list reference, when there is none.
    pub reference_error: Option<String>,
}

/// Depth complexity of a scene.
#[derive(Serialize, Debug)]
pub struct ComplexityJson {
    /// Pixels with at least one transparent fragment.
    pub covered_pixels: u64,
    /// Mean fragments per covered pixel.
    pub mean: f64,
    /// Most fragments in one pixel.
    pub max: u32,
}

/// One technique on one scene.
#[derive(Serialize, Debug)]
pub struct ResultJson {
    /// Scene short name.
    pub scene: String,
    /// Layer count of a sweep scene.
    pub layers: Option<u32>,
    /// Technique name.
    pub technique: &'static str,
    /// The resolve's sort (`"insertion"`, `"block-merge"`) for linked-list and precalc, else null.
    pub sort: Option<&'static str>,
    /// Median ms of the resolve pass (`oit.linked_list.resolve` or `oit.precalc.resolve`) for
    /// the techniques that sort; null without timestamp queries.
    pub resolve_ms: Option<f64>,
    /// Linked-list's node allocation (`"atomic"`, `"subgroup"`, `"paged"`), else null.
    pub alloc: Option<&'static str>,
    /// Median ms of linked-list's store pass (`oit.linked_list.store`); null without
    /// timestamp queries or for other techniques.
    pub store_ms: Option<f64>,
    /// Fragments stored per second of store pass: `fragments / (store_ms / 1000)`.
    pub fragments_per_s: Option<f64>,
    /// Whether the technique is exact by design.
    pub exact: bool,
    /// True when it ran.
    pub supported: bool,
    /// `"ok"`, `"unsupported"` or `"failed"`.
    pub status: &'static str,
    /// Why it did not run.
    pub reason: Option<String>,
    /// `"gpu-timestamps"` or `"wall-clock"` for this row.
    pub timing: Option<&'static str>,
    /// Median frame time, ms.
    pub median_ms: Option<f64>,
    /// 95th-percentile frame time, ms.
    pub p95_ms: Option<f64>,
    /// Median wall-clock time of one `render()` call (with readback), ms.
    pub wall_median_ms: Option<f64>,
    /// Median ms per timed pass label.
    pub passes: Option<BTreeMap<String, f64>>,
    /// Number of distinct timed pass labels.
    pub pass_count: Option<usize>,
    /// Passes over the transparent geometry in the last timed frame.
    pub geometry_passes: Option<u32>,
    /// Fragments stored in the last frame (0 for techniques without a fragment store).
    pub fragments: Option<u64>,
    /// Longest per-pixel list in the last frame.
    pub max_list: Option<u32>,
    /// Fragments stored per covered pixel.
    pub mean_list: Option<f64>,
    /// GPU memory the technique holds, bytes.
    pub memory_bytes: Option<u64>,
    /// What did not fit.
    pub overflow: Option<OverflowJson>,
    /// Error of the last frame against linked-list's.
    pub error: Option<ErrorJson>,
    /// `median_ms / linked-list median_ms` on this scene.
    pub ratio_to_linked_list: Option<f64>,
}

/// Overflow counters.
#[derive(Serialize, Debug)]
pub struct OverflowJson {
    /// Fragments that did not fit in the node pool.
    pub fragments_dropped: u64,
    /// Of those, the fragments blended into linked-list's overflow targets instead of lost.
    pub fragments_overflowed: u64,
    /// Pixels whose list exceeded the resolve's sort limit (merged by linked-list and precalc).
    pub pixels_over_limit: u32,
}

/// Image error against linked-list, on the 0..=255 scale.
#[derive(Serialize, Debug)]
pub struct ErrorJson {
    /// Largest channel difference.
    pub max_abs: u8,
    /// Root mean square channel difference.
    pub rmse: f64,
    /// Percent of pixels with a channel off by more than 1.
    pub pct_pixels_off: f64,
}

/// `Some(x)` for finite `x`.
fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The name of a timing mode in JSON.
pub fn timing_name(gpu_timestamps: bool) -> &'static str {
    if gpu_timestamps {
        "gpu-timestamps"
    } else {
        "wall-clock"
    }
}

impl ResultJson {
    /// The JSON of `row` on `scene`.
    pub fn new(scene: &SceneRun, row: &Row) -> Self {
        let covered = scene
            .reference
            .as_ref()
            .ok()
            .map(|r| r.complexity.covered_pixels);
        let timed = row.timed();
        let status = match row.outcome {
            Outcome::Ran(_) => "ok",
            Outcome::Unsupported(_) => "unsupported",
            Outcome::Failed(_) => "failed",
        };
        let reason = match &row.outcome {
            Outcome::Ran(_) => None,
            Outcome::Unsupported(why) | Outcome::Failed(why) => Some(why.clone()),
        };
        Self {
            scene: scene.label.clone(),
            layers: scene.layers,
            technique: row.technique.name(),
            sort: row.sort.map(SortMethod::name),
            alloc: (row.technique == TechniqueKind::LinkedList).then_some(Alloc::Atomic.name()),
            store_ms: timed.and_then(store_rate).map(|(ms, _)| ms),
            fragments_per_s: timed.and_then(store_rate).map(|(_, rate)| rate),
            resolve_ms: row.resolve_ms(),
            exact: row.technique.is_exact(),
            supported: timed.is_some(),
            status,
            reason,
            timing: timed.map(|t| timing_name(t.gpu_timestamps)),
            median_ms: timed.and_then(|t| finite(t.median_ms)),
            p95_ms: timed.and_then(|t| finite(t.p95_ms)),
            wall_median_ms: timed.and_then(|t| finite(t.wall_median_ms)),
            passes: timed.map(|t| t.passes.iter().cloned().collect()),
            pass_count: timed.map(|t| t.passes.len()),
            geometry_passes: timed.map(|t| t.stats.geometry_passes),
            fragments: timed.map(|t| t.stats.fragments_stored),
            max_list: timed.map(|t| t.stats.max_list_length),
            mean_list: timed.and_then(|t| mean_list(t, covered)),
            memory_bytes: timed.map(|t| t.stats.memory_bytes),
            overflow: timed.map(|t| OverflowJson {
                fragments_dropped: t.stats.fragments_dropped,
                fragments_overflowed: t.stats.fragments_overflowed,
                pixels_over_limit: t.stats.pixels_over_limit,
            }),
            error: row.error.map(|e| ErrorJson {
                max_abs: e.max_abs,
                rmse: e.rmse,
                pct_pixels_off: e.pct_pixels_off,
            }),
            ratio_to_linked_list: row.ratio.and_then(finite),
        }
    }

    /// The JSON of a linked-list row measured with the node allocation `alloc`.
    pub fn with_alloc(scene: &SceneRun, alloc: Alloc, row: &Row) -> Self {
        Self {
            alloc: Some(alloc.name()),
            ..Self::new(scene, row)
        }
    }
}

impl SceneJson {
    /// The JSON of `scene`.
    pub fn new(scene: &SceneRun) -> Self {
        let reference = scene.reference.as_ref().ok();
        Self {
            scene: scene.label.clone(),
            source: scene.source.clone(),
            layers: scene.layers,
            made_transparent: scene.made_transparent,
            pool_fragments: reference.and_then(|r| r.pool_fragments),
            fragments_requested: reference.map(|r| r.fragments_requested),
            depth_complexity: reference.map(|r| ComplexityJson {
                covered_pixels: r.complexity.covered_pixels,
                mean: r.complexity.mean,
                max: r.complexity.max,
            }),
            reference_error: scene.reference.as_ref().err().cloned(),
        }
    }
}
