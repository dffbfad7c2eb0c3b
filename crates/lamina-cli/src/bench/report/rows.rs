//! The measured rows of a run: one per technique (and sort) per scene, their keys and labels,
//! and what the tables and the JSON read off them.

use crate::bench::measure::{Outcome, Reference, Timed};
use lamina::{Alloc, SortMethod, TechniqueKind};
use lamina_core::metrics::ImageError;

/// One technique's row on one scene.
pub struct Row {
    /// The technique.
    pub technique: TechniqueKind,
    /// What happened.
    pub outcome: Outcome,
    /// Error of its last frame against the linked-list reference.
    pub error: Option<ImageError>,
    /// Its median over linked-list's median on the same scene.
    pub ratio: Option<f64>,
    /// The resolve's sort, for the techniques that sort (linked-list, precalc).
    pub sort: Option<SortMethod>,
    /// True when the run compares sorts, so the label names this row's.
    pub show_sort: bool,
}

/// What tells the rows of one scene apart: the technique and, for the sorting ones, the sort.
pub type RowKey = (TechniqueKind, Option<SortMethod>);

/// The timestamp label of a technique's resolve pass, for the techniques that sort.
pub fn resolve_pass(technique: TechniqueKind) -> Option<&'static str> {
    match technique {
        TechniqueKind::LinkedList => Some("oit.linked_list.resolve"),
        TechniqueKind::Precalc => Some("oit.precalc.resolve"),
        _ => None,
    }
}

impl Row {
    /// The row's key (see [`RowKey`]).
    pub fn key(&self) -> RowKey {
        (self.technique, self.sort)
    }

    /// The technique's name, with the sort in parentheses when the run compares sorts:
    /// `linked-list (block-merge)`.
    pub fn label(&self) -> String {
        key_label(self.key(), self.show_sort)
    }

    /// Median ms of the resolve pass (`oit.linked_list.resolve`, `oit.precalc.resolve`).
    pub fn resolve_ms(&self) -> Option<f64> {
        let label = resolve_pass(self.technique)?;
        let t = self.timed()?;
        t.passes
            .iter()
            .find(|(l, _)| l == label)
            .map(|&(_, ms)| ms)
            .filter(|ms| ms.is_finite())
    }

    /// The timed frames, when the technique ran.
    pub fn timed(&self) -> Option<&Timed> {
        match &self.outcome {
            Outcome::Ran(t) => Some(t),
            _ => None,
        }
    }

    /// `unsupported: why` or `failed: why`; `None` when it ran.
    pub fn not_run(&self) -> Option<String> {
        match &self.outcome {
            Outcome::Ran(_) => None,
            Outcome::Unsupported(why) => Some(format!("unsupported: {why}")),
            Outcome::Failed(why) => Some(format!("failed: {why}")),
        }
    }
}

/// One scene of a run and every technique's row on it.
pub struct SceneRun {
    /// Short name for tables (a built-in name, a file stem, or `N layers`).
    pub label: String,
    /// The `--scene` argument, or `sweep:layers=N`.
    pub source: String,
    /// Layer count of a `--sweep layers` scene.
    pub layers: Option<u32>,
    /// True when the scene had no transparent mesh and the bench made every mesh transparent.
    pub made_transparent: bool,
    /// The linked-list reference, or why there is none.
    pub reference: Result<Reference, String>,
    /// One row per technique, in run order.
    pub rows: Vec<Row>,
    /// Linked-list with each node allocation other than atomic that `--alloc` asked for (the
    /// `linked-list` rows above use atomic); empty by default.
    pub alloc_rows: Vec<(Alloc, Row)>,
}

/// The timestamp label of linked-list's store pass, where the node allocation happens.
pub const STORE_PASS: &str = "oit.linked_list.store";

/// Median ms of linked-list's store pass and the fragments it stored per second (fragments
/// stored in the last frame / median store-pass time); `None` without a timed store pass.
pub fn store_rate(t: &Timed) -> Option<(f64, f64)> {
    let ms = t
        .passes
        .iter()
        .find(|(label, _)| label == STORE_PASS)
        .map(|&(_, ms)| ms)
        .filter(|ms| ms.is_finite() && *ms > 0.0)?;
    Some((ms, t.stats.fragments_stored as f64 / (ms / 1e3)))
}

/// A row key's label (see [`Row::label`]).
pub fn key_label((technique, sort): RowKey, show_sort: bool) -> String {
    match sort {
        Some(sort) if show_sort => format!("{technique} ({sort})"),
        _ => technique.to_string(),
    }
}

/// Every row key that appears in `scenes`, in first-seen order, with its label.
pub fn row_keys(scenes: &[SceneRun]) -> Vec<(RowKey, String)> {
    let mut out: Vec<(RowKey, String)> = Vec::new();
    for row in scenes.iter().flat_map(|s| &s.rows) {
        if !out.iter().any(|(k, _)| *k == row.key()) {
            out.push((row.key(), row.label()));
        }
    }
    out
}

/// Fragments stored per covered pixel; `None` for techniques that store none.
pub fn mean_list(t: &Timed, covered: Option<u64>) -> Option<f64> {
    let covered = covered?;
    (t.stats.fragments_stored > 0 && covered > 0)
        .then(|| t.stats.fragments_stored as f64 / covered as f64)
}
