//! Which composed program each linked-list configuration runs.

use crate::oit::sort::SortMethod;
use crate::ppll;
use crate::shaders::{self, Program};
use crate::Result;

/// The store program for `alloc` and `nodes`: with `@early_depth_test(force)` when `early`
/// (else the explicit depth compare), one node per sample when `per_sample` (which needs
/// `early`; without it the explicit program is returned).
pub fn store_program(
    alloc: ppll::Alloc,
    early: bool,
    per_sample: bool,
    nodes: ppll::NodeLayout,
) -> Result<&'static Program> {
    let name = match (early, per_sample) {
        (true, false) => "oit.linked_list.store",
        (false, _) => "oit.linked_list.store_explicit",
        (true, true) => "oit.linked_list.store_per_sample",
    };
    shaders::program(name, &[("ALLOC", alloc.name()), ("NODES", nodes.name())])
}

/// The resolve program for `sort` and `nodes`: with the per-sample MSAA entry point when
/// `per_sample`.
pub fn resolve_program(
    sort: SortMethod,
    per_sample: bool,
    nodes: ppll::NodeLayout,
) -> Result<&'static Program> {
    let resolve = if per_sample { "sample" } else { "pixel" };
    shaders::program(
        "oit.linked_list.resolve",
        &[
            ("RESOLVE", resolve),
            ("SORT", sort.variant()),
            ("NODES", nodes.name()),
        ],
    )
}
