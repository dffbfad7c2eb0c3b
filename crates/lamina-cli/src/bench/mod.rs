//! `lamina bench`: every technique on the same scenes in one run, against the exact result.
//!
//! For each scene the bench first renders one linked-list frame with its lists read back: that
//! sizes the node pool (a pool that overflowed is regrown to exactly the fragments the scene
//! requested, within the adapter's binding limit, so linked-list and precalc stay exact), counts
//! the fragments per pixel (depth complexity, for the mean list length and the heat map) and
//! gives the exact image every technique is compared with. Then each technique renders
//! `--warmup` untimed and `--frames` timed frames; a frame's time is the sum of its GPU
//! timestamp-timed passes, or the wall-clock time of `render()` where the adapter has no
//! timestamp queries. A technique the adapter (or this build) cannot run becomes an
//! `unsupported: <reason>` row and the run goes on.
//!
//! The results go to stdout as markdown tables, to `--json` (schema in `docs/bench.md`), to a
//! chart PNG (`--chart`) and to depth-complexity heat maps (`--heatmap`).

mod args;
pub(crate) mod chart;
mod gi;
mod gi_run;
pub(crate) mod measure;
mod output;
mod report;
mod scenes;
mod selection;
mod soak;
mod transparency;

use anyhow::Result;
pub use args::BenchArgs;
use selection::Selection;

/// Runs `lamina bench`: checks the arguments, then runs the soak, the GI bench or the
/// transparency comparison they ask for.
pub fn run(args: &BenchArgs, adapter: Option<&str>) -> Result<()> {
    args::validate(args)?;
    let selection = Selection::from_args(args)?;
    if let Some(frames) = args.soak {
        return soak::run(args, frames, &selection.techniques, adapter);
    }
    if let Some(mode) = args.gi {
        return gi_run::run(args, mode, adapter);
    }
    transparency::run(args, &selection, adapter)
}
