//! The viewer's egui panel: what the user may change (the transparency technique and its
//! settings, the debug view, the camera mode, pause and vsync) and the live statistics.

use super::camera::Mode;
use lamina::{Alloc, SortMethod, TechniqueKind, TransparencyStats};
use lamina_core::gi::{GatherMode, GiMode, GiSettings, OutputView};

/// What the image shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DebugView {
    /// What the renderer outputs: the final image or one of its GI views (direct, indirect,
    /// blocked, grid).
    Frame(OutputView),
    /// Transparent fragments per pixel (from the captured linked lists) on a heat ramp.
    DepthComplexity,
}

/// The settings that shape the renderer: a change to any of them rebuilds it (its pipelines
/// come from the device's cache, so a rebuild makes buffers and targets only).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RendererChoice {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The transparency technique.
    pub technique: TechniqueKind,
    /// MSAA samples.
    pub msaa: u32,
    /// Linked-list node allocation.
    pub alloc: Alloc,
    /// Per-pixel sort.
    pub sort: SortMethod,
    /// Node pool size in fragments (`None`: the default).
    pub pool_fragments: Option<u64>,
    /// Grow the pool after an overflowing frame.
    pub pool_growth: bool,
    /// Capture the lists with each frame (the depth-complexity view needs them).
    pub capture_lists: bool,
    /// Indirect illumination.
    pub gi: GiSettings,
    /// The final image or a GI debug view.
    pub output: OutputView,
}

impl RendererChoice {
    /// The library settings for this choice.
    pub fn settings(&self) -> lamina::Settings {
        lamina::Settings {
            width: self.width,
            height: self.height,
            technique: self.technique,
            msaa: self.msaa,
            alloc: self.alloc,
            sort: self.sort,
            pool_fragments: self.pool_fragments,
            pool_growth: self.pool_growth,
            capture_lists: self.capture_lists,
            gi: self.gi,
            output: self.output,
            ..lamina::Settings::default()
        }
    }
}

/// Everything the panel edits.
#[derive(Clone, Debug)]
pub struct Controls {
    /// The renderer's settings.
    pub choice: RendererChoice,
    /// What the image shows.
    pub view: DebugView,
    /// Camera mode.
    pub camera: Mode,
    /// Animation stopped.
    pub paused: bool,
    /// Present with vsync.
    pub vsync: bool,
    /// Set by the "Frame scene" button; the viewer clears it.
    pub frame_requested: bool,
    /// Set by the "Screenshot" button; the viewer clears it.
    pub screenshot_requested: bool,
}

/// What the panel shows about the last frames.
#[derive(Clone, Debug, Default)]
pub struct Stats {
    /// Adapter name and backend.
    pub adapter: String,
    /// Surface format and present mode.
    pub surface: String,
    /// Frames the window's loop submits per second, smoothed (not what the GPU finishes).
    pub fps: f64,
    /// When the statistics of the frames of the last second arrived: each is a frame the GPU
    /// completed, so their count is the frames completed per second.
    pub completed: std::collections::VecDeque<std::time::Instant>,
    /// GPU milliseconds of the newest completed frame (the sum of its timed passes); `None`
    /// without timestamp queries.
    pub gpu_ms: Option<f64>,
    /// Triangles in the scene.
    pub triangles: usize,
    /// Seconds of animation time.
    pub time: f32,
    /// The technique's counters of the newest frame whose statistics arrived.
    pub stats: Option<TransparencyStats>,
    /// GPU milliseconds per pass of that frame.
    pub pass_ms: Vec<(String, f64)>,
    /// Frames between that frame and the newest one.
    pub latency_frames: u64,
    /// The last error (a setting the adapter refused), shown until the next change.
    pub error: Option<String>,
    /// Why the current debug view cannot be shown, if it cannot.
    pub note: Option<String>,
}

/// Draws the panel into `ctx`.
pub fn show(ctx: &egui::Context, controls: &mut Controls, stats: &Stats) {
    egui::Window::new("Lamina")
        .default_pos([8.0, 8.0])
        .default_width(270.0)
        .resizable(false)
        .show(ctx, |ui| {
            ui.label(format!("{}  ·  {}", stats.adapter, stats.surface));
            ui.collapsing("Transparency", |ui| transparency(ui, &mut controls.choice));
            ui.collapsing("Indirect light", |ui| gi(ui, &mut controls.choice.gi));
            ui.collapsing("View", |ui| {
                for v in OutputView::ALL {
                    ui.radio_value(&mut controls.view, DebugView::Frame(v), v.name());
                }
                ui.radio_value(
                    &mut controls.view,
                    DebugView::DepthComplexity,
                    "depth complexity (heat map)",
                );
                if let Some(note) = &stats.note {
                    ui.colored_label(egui::Color32::YELLOW, note);
                }
                ui.horizontal(|ui| {
                    ui.radio_value(&mut controls.camera, Mode::Orbit, "orbit");
                    ui.radio_value(&mut controls.camera, Mode::Fly, "fly");
                    if ui.button("Frame (F)").clicked() {
                        controls.frame_requested = true;
                    }
                });
                ui.horizontal(|ui| {
                    ui.checkbox(&mut controls.paused, "paused (Space)");
                    ui.checkbox(&mut controls.vsync, "vsync (V)");
                });
                if ui.button("Screenshot (F12)").clicked() {
                    controls.screenshot_requested = true;
                }
            });
            egui::CollapsingHeader::new("Statistics")
                .default_open(true)
                .show(ui, |ui| statistics(ui, stats));
            if let Some(e) = &stats.error {
                ui.colored_label(egui::Color32::LIGHT_RED, e);
            }
        });
}

fn transparency(ui: &mut egui::Ui, choice: &mut RendererChoice) {
    egui::ComboBox::from_label("technique")
        .selected_text(choice.technique.name())
        .show_ui(ui, |ui| {
            for &t in TechniqueKind::ALL {
                ui.selectable_value(&mut choice.technique, t, t.name());
            }
        });
    egui::ComboBox::from_label("MSAA")
        .selected_text(format!("{}×", choice.msaa))
        .show_ui(ui, |ui| {
            for n in [1, 2, 4, 8] {
                ui.selectable_value(&mut choice.msaa, n, format!("{n}×"));
            }
        });
    egui::ComboBox::from_label("allocation")
        .selected_text(choice.alloc.name())
        .show_ui(ui, |ui| {
            for &a in Alloc::ALL {
                ui.selectable_value(&mut choice.alloc, a, a.name());
            }
        });
    egui::ComboBox::from_label("sort")
        .selected_text(choice.sort.name())
        .show_ui(ui, |ui| {
            for &s in SortMethod::ALL {
                ui.selectable_value(&mut choice.sort, s, s.name());
            }
        });
    let mut custom = choice.pool_fragments.is_some();
    ui.checkbox(&mut custom, "fixed pool size");
    if custom {
        let mut millions = choice.pool_fragments.unwrap_or(1 << 20) as f64 / 1e6;
        ui.add(
            egui::Slider::new(&mut millions, 0.01..=64.0)
                .logarithmic(true)
                .text("M fragments"),
        );
        choice.pool_fragments = Some(((millions * 1e6) as u64).max(1));
    } else {
        choice.pool_fragments = None;
    }
    ui.checkbox(&mut choice.pool_growth, "grow the pool on overflow");
}

fn gi(ui: &mut egui::Ui, gi: &mut GiSettings) {
    ui.horizontal(|ui| {
        for m in GiMode::ALL {
            ui.radio_value(&mut gi.mode, m, m.name());
        }
    });
    ui.horizontal(|ui| {
        ui.label("gather");
        for g in GatherMode::ALL {
            ui.radio_value(&mut gi.gather, g, g.name());
        }
    });
    let mut rsm_log2 = gi.rsm_size.max(1).ilog2();
    ui.add(egui::Slider::new(&mut rsm_log2, 5..=11).text("RSM size (log2)"));
    gi.rsm_size = 1 << rsm_log2;
    ui.add(egui::Slider::new(&mut gi.kernel, 1..=gi.rsm_size.min(256)).text("kernel K"));
    ui.add(egui::Slider::new(&mut gi.dither, 1..=gi.kernel.min(16)).text("dither N"));
    let pyramid = gi.gather == GatherMode::Pyramid;
    ui.add_enabled(
        pyramid,
        egui::Checkbox::new(&mut gi.importance_rays, "importance-sampled shadow rays"),
    );
    // Importance rays are the pyramid's, one reservoir per ray, and never shared.
    gi.importance_rays &= pyramid;
    let most_rays = if gi.importance_rays {
        lamina_core::gi::MAX_IMPORTANCE_RAYS
    } else {
        64
    };
    ui.add(egui::Slider::new(&mut gi.rays, 1..=most_rays).text("shadow rays"));
    gi.rays = gi.rays.min(most_rays);
    ui.add_enabled(
        !gi.importance_rays,
        egui::Checkbox::new(&mut gi.shared_rays, "share rays over the window"),
    );
    gi.shared_rays &= !gi.importance_rays;
    ui.add(egui::Slider::new(&mut gi.grid, 4..=128).text("grid G"));
    ui.add(
        egui::Slider::new(
            &mut gi.shadow_filter,
            1..=lamina_core::gi::MAX_SHADOW_FILTER,
        )
        .text("shadow filter K"),
    );
}

fn statistics(ui: &mut egui::Ui, stats: &Stats) {
    let gpu = stats
        .gpu_ms
        .map_or_else(|| "GPU time n/a".to_owned(), |ms| format!("{ms:.1} ms GPU"));
    ui.label(format!(
        "{} frames/s completed  ·  {gpu}  ·  loop {:.0}/s",
        stats.completed.len(),
        stats.fps
    ));
    ui.label(format!(
        "{} triangles  ·  t = {:.1} s",
        stats.triangles, stats.time
    ));
    let Some(s) = &stats.stats else {
        ui.label("waiting for the first statistics…");
        return;
    };
    if s.capacity > 0 {
        ui.label(format!(
            "fragments {} of {} ({:.0} % of the pool)",
            s.fragments_stored,
            s.capacity,
            100.0 * s.fragments_stored as f64 / s.capacity as f64
        ));
        ui.label(format!(
            "overflowed {} (blended)  ·  dropped {}",
            s.fragments_overflowed,
            s.fragments_lost()
        ));
    }
    ui.label(format!(
        "max list {}  ·  {:.1} MiB  ·  {} frames late",
        s.max_list_length,
        s.memory_bytes as f64 / (1024.0 * 1024.0),
        stats.latency_frames
    ));
    if stats.pass_ms.is_empty() {
        ui.label("no GPU timestamps on this adapter");
    } else {
        let total: f64 = stats.pass_ms.iter().map(|(_, ms)| ms).sum();
        ui.label(format!("GPU {total:.2} ms"));
        for (pass, ms) in &stats.pass_ms {
            ui.label(format!("  {pass}: {ms:.2} ms"));
        }
    }
}
