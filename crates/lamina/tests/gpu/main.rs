//! Lamina's GPU tests, one module per subject, in one binary so that the workspace links it
//! once. They run on whatever adapter is present (lavapipe on CI); with none they fail with the
//! install hint. Tests that measure the whole process's memory live in `tests/memory`.

mod alloc;
mod async_stats;
mod blending;
mod claims_table;
mod common;
mod compact;
mod double_sided;
mod embed;
mod errors;
mod faint_deep_stacks;
mod faults;
mod gi_direct;
mod gi_glass;
mod gi_grid;
mod gi_grid_trace;
mod gi_indirect;
mod gi_lit_glass;
mod gi_pcf;
mod gi_point;
mod gi_proxies;
mod gi_reach;
mod gi_settings;
mod gi_shadow;
mod gi_vpl_map;
mod gl_backend;
mod linked_list;
mod lit_shading;
mod msaa;
mod overflow;
mod peers;
mod peers_dual_bucket;
mod ppll_lists;
mod regression;
mod shipped_meshes;
mod sort;
mod stencil;
mod surface_inputs;
mod ties;
mod weighted_blended;
