//! The `--test-*` hooks for scripts and tests: resizes and technique switches at set frames,
//! and the resident memory after each cycle.

use super::args::ViewArgs;
use super::panel::Controls;
use lamina::TechniqueKind;
use winit::window::Window;

/// The first frame of a `--test-*` script (the first frames warm the caches up).
const SCRIPT_START: u64 = 3;
/// Animation seconds per frame when `--frames` is given, so scripted runs are reproducible.
pub const SCRIPTED_FRAME_SECONDS: f32 = 1.0 / 30.0;

/// One step of a `--test-*` script.
#[derive(Clone, Copy, Debug)]
enum Action {
    Resize(u32, u32),
    Technique(TechniqueKind),
    /// A cycle ended: print the resident memory.
    Report(u32),
}

/// The steps of a `--test-*` script, each at its frame.
pub struct Script {
    steps: Vec<(u64, Action)>,
}

impl Script {
    /// The script the arguments ask for (empty without `--test-resize` and `--test-technique`).
    pub fn new(args: &ViewArgs) -> Self {
        Self { steps: steps(args) }
    }

    /// True when every step is at or before `frame`.
    pub fn done_by(&self, frame: u64) -> bool {
        self.steps.iter().all(|&(at, _)| at <= frame)
    }

    /// Runs the actions due at `frame`.
    pub fn run(&self, frame: u64, window: &Window, controls: &mut Controls) {
        let due = self.steps.iter().filter(|&&(at, _)| at == frame);
        for &(_, action) in due {
            match action {
                Action::Resize(w, h) => {
                    // Applied when the window system answers with a Resized event.
                    let _ = window.request_inner_size(winit::dpi::PhysicalSize::new(w, h));
                }
                Action::Technique(t) => {
                    eprintln!("view: technique {t}");
                    controls.choice.technique = t;
                }
                Action::Report(cycle) => {
                    if let Some(rss) = resident_mib() {
                        eprintln!("view: rss after cycle {cycle}: {rss:.1} MiB");
                    }
                }
            }
        }
    }
}

/// The `--test-*` script: from [`SCRIPT_START`], per cycle, one action every other frame
/// (resize, switch technique, resize back, switch back), then a memory report.
fn steps(args: &ViewArgs) -> Vec<(u64, Action)> {
    if args.test_resize.is_none() && args.test_technique.is_none() {
        return Vec::new();
    }
    let mut steps = Vec::new();
    let mut at = SCRIPT_START;
    for cycle in 1..=args.test_cycles.max(1) {
        let mut push = |action| {
            steps.push((at, action));
            at += 2;
        };
        if let Some((w, h)) = args.test_resize {
            push(Action::Resize(w, h));
        }
        if let Some(t) = args.test_technique {
            push(Action::Technique(t));
        }
        if args.test_resize.is_some() {
            push(Action::Resize(args.width, args.height));
        }
        if args.test_technique.is_some() {
            push(Action::Technique(args.technique));
        }
        push(Action::Report(cycle));
    }
    steps
}

/// This process's resident memory in MiB (Linux: `/proc/self/statm`).
fn resident_mib() -> Option<f64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: f64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096.0 / (1024.0 * 1024.0))
}
