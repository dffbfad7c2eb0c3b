//! The components' WGSL libraries, as an app's shader includes them, validate with naga (no GPU).

use crate::oit::embed::{ExactOit, WeightedOit};
use crate::ppll::NodeLayout;

/// An app's transparent fragment shader that shades its own colour and calls the library.
const APP_SHADER: &str = "
@fragment @early_depth_test(force)
fn fs_main(@builtin(position) position: vec4<f32>, @builtin(sample_mask) mask: u32) -> OitOutput {
    let shaded = vec4<f32>(0.8, 0.4, 0.1, 0.5);
    return oit_store(position, shaded, mask);
}
";

fn validate(source: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string(source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::SHADER_FLOAT16_IN_FLOAT32
            | naga::valid::Capabilities::EARLY_DEPTH_TEST,
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{e:?}"));
    module
}

fn group_of(module: &naga::Module, name: &str) -> u32 {
    module
        .global_variables
        .iter()
        .find(|(_, g)| g.name.as_deref() == Some(name))
        .and_then(|(_, g)| g.binding.as_ref())
        .unwrap_or_else(|| panic!("no bound global {name}"))
        .group
}

#[test]
fn the_exact_library_binds_at_the_apps_group() {
    for nodes in [NodeLayout::Full16, NodeLayout::Compact12] {
        for group in [0, 1, 5] {
            let source = ExactOit::library(nodes, true, group).unwrap() + APP_SHADER;
            let module = validate(&source);
            for name in ["heads", "nodes", "stats", "oit_params"] {
                assert_eq!(group_of(&module, name), group, "{name} ({nodes:?})");
            }
        }
    }
}

#[test]
fn the_weighted_library_takes_the_same_calls() {
    let module = validate(&(WeightedOit::library(4).unwrap() + APP_SHADER));
    assert_eq!(module.entry_points.len(), 1);
    assert!(
        module.global_variables.is_empty(),
        "the weighted library binds nothing"
    );
}

#[cfg(feature = "naga_oil")]
#[test]
fn the_library_composes_as_a_naga_oil_module() {
    use naga_oil::compose::{Composer, NagaModuleDescriptor};
    let source = ExactOit::library(NodeLayout::Full16, true, 3).unwrap();
    let mut composer = Composer::default().with_capabilities(
        naga::valid::Capabilities::SHADER_FLOAT16_IN_FLOAT32
            | naga::valid::Capabilities::EARLY_DEPTH_TEST,
    );
    composer
        .add_composable_module(super::composable(source))
        .unwrap_or_else(|e| panic!("{e:?}"));
    let app = "
#import lamina::oit::{oit_store, OitOutput}
struct Node { unrelated: f32 }
@fragment @early_depth_test(force)
fn fs_main(@builtin(position) position: vec4<f32>, @builtin(sample_mask) mask: u32) -> OitOutput {
    let mine = Node(0.5);
    return oit_store(position, vec4<f32>(1.0, 0.0, 0.0, mine.unrelated), mask);
}
";
    let module = composer
        .make_naga_module(NagaModuleDescriptor {
            source: app,
            file_path: "app.wgsl",
            ..Default::default()
        })
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&composer)));
    assert_eq!(module.entry_points.len(), 1);
    let bound: Vec<u32> = module
        .global_variables
        .iter()
        .filter_map(|(_, g)| g.binding.as_ref().map(|b| b.group))
        .collect();
    assert_eq!(
        bound,
        vec![3; 4],
        "the library's four bindings at the app's group"
    );
}

#[test]
fn the_growth_path_never_waits_for_the_gpu() {
    // `after_submit` and `grow_for` read statistics through the ring's non-blocking poll only;
    // nothing else in the component waits either.
    let source = [
        include_str!("exact/growth.rs"),
        include_str!("exact/mod.rs"),
    ]
    .concat();
    assert!(source.contains("fn after_submit") && source.contains("fn grow_for"));
    for blocking in [
        "PollType::Wait",
        "wait_indefinitely",
        "wait_idle",
        "read_buffer",
        "copy_and_read",
        "submit_so_far",
    ] {
        assert!(!source.contains(blocking), "ExactOit calls {blocking}");
    }
    let ring = include_str!("../../gpu/readback_ring.rs");
    assert!(ring.contains("PollType::Poll") && !ring.contains("PollType::Wait"));
}

#[test]
fn the_explicit_depth_library_needs_no_early_depth_test() {
    let app = APP_SHADER.replace("@early_depth_test(force)", "");
    let source = ExactOit::library(NodeLayout::Full16, false, 2).unwrap() + &app;
    let module = naga::front::wgsl::parse_str(&source)
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::SHADER_FLOAT16_IN_FLOAT32,
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{e:?}"));
    assert_eq!(
        group_of(&module, "oit_opaque_depth"),
        2,
        "it reads the app's depth"
    );
    // The early library binds no depth texture.
    let early = validate(&(ExactOit::library(NodeLayout::Full16, true, 2).unwrap() + APP_SHADER));
    assert!(!early
        .global_variables
        .iter()
        .any(|(_, g)| g.name.as_deref() == Some("oit_opaque_depth")));
}
