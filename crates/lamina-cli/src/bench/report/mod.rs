//! The results of a run, as markdown tables for stdout and as JSON (schema in `docs/bench.md`).

mod detail;
mod format;
mod json;
mod rows;
mod tables;
mod text;

pub use format::ms;
pub use json::{AdapterJson, BenchJson, ResultJson, SceneJson};
pub use rows::{key_label, resolve_pass, row_keys, Row, RowKey, SceneRun};
pub use text::{text, timing};
