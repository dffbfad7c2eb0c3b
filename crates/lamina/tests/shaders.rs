//! Every WGSL program parses and validates with naga, and the structs shared with the host have
//! the sizes `lamina_core::layout` declares. No GPU is needed.

use lamina::ppll::{Alloc, NodeLayout};
use lamina::shader::{all_programs, ll_store_program_for};
use lamina_core::layout::{
    CompactNode, DrawUniforms, FrameUniforms, GpuLight, ListStats, Node, Vertex,
};

fn parse(label: &str, source: &str) -> naga::Module {
    naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(source)))
}

fn validate(label: &str, module: &naga::Module, requires: lamina::shader::Requires) {
    let mut caps = baseline_caps();
    if requires.early_depth_test {
        caps |= naga::valid::Capabilities::EARLY_DEPTH_TEST;
    }
    if requires.sample_rate_shading {
        caps |= naga::valid::Capabilities::MULTISAMPLED_SHADING;
    }
    if requires.subgroups {
        caps |= naga::valid::Capabilities::SUBGROUP;
    }
    validator(caps)
        .validate(module)
        .unwrap_or_else(|e| panic!("{label}: {e:?}"));
}

/// A validator for `caps`; subgroup operations, where the capabilities allow them, in the
/// fragment stage (where the linked-list store uses them).
fn validator(caps: naga::valid::Capabilities) -> naga::valid::Validator {
    let mut v = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps);
    if caps.contains(naga::valid::Capabilities::SUBGROUP) {
        v.subgroup_stages(naga::valid::ShaderStages::FRAGMENT)
            .subgroup_operations(naga::valid::SubgroupOperationSet::all());
    }
    v
}

/// What every adapter that runs linked-list OIT offers: the `SHADER_F16_IN_F32` downlevel flag
/// (`pack2x16float`), which `linked_list::check_support` requires.
fn baseline_caps() -> naga::valid::Capabilities {
    naga::valid::Capabilities::SHADER_FLOAT16_IN_FLOAT32
}

#[test]
fn every_program_parses_and_validates() {
    let programs: Vec<_> = all_programs().collect();
    // 18 linked-list stores (2 layouts × 3 allocations × 3 depth tests) and the rest.
    assert!(programs.len() >= 18 + 6, "the program list lost entries");
    for program in programs {
        let module = parse(program.label, &program.source());
        validate(program.label, &module, program.requires);
        assert!(
            !module.entry_points.is_empty(),
            "{} has no entry point",
            program.label
        );
    }
}

#[test]
fn subgroup_programs_declare_their_need() {
    use lamina::ppll::Alloc;
    for early in [true, false] {
        for per_sample in [true, false] {
            let program = lamina::shader::ll_store_program(Alloc::Subgroup, early, per_sample);
            assert!(program.requires.subgroups, "{}", program.label);
            let module = parse(program.label, &program.source());
            let caps = baseline_caps()
                | naga::valid::Capabilities::EARLY_DEPTH_TEST
                | naga::valid::Capabilities::MULTISAMPLED_SHADING;
            assert!(
                validator(caps).validate(&module).is_err(),
                "{} validated without SUBGROUP",
                program.label
            );
            for alloc in [Alloc::Atomic, Alloc::Paged] {
                let other = lamina::shader::ll_store_program(alloc, early, per_sample);
                assert!(!other.requires.subgroups, "{}", other.label);
            }
        }
    }
}

#[test]
fn early_depth_program_is_rejected_without_the_capability() {
    let program = ll_store_program_for(Alloc::Atomic, true, false, NodeLayout::Full16);
    let module = parse(program.label, &program.source());
    let result = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), baseline_caps())
        .validate(&module);
    assert!(
        result.is_err(),
        "the early-depth store must declare its capability need"
    );
}

/// The byte size naga computes for the struct named `name` in `module`.
fn struct_size(module: &naga::Module, name: &str) -> u32 {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).expect("layout");
    let (handle, _) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name}"));
    layouter[handle].size
}

#[test]
fn sample_rate_programs_declare_their_need() {
    for program in [
        ll_store_program_for(Alloc::Atomic, true, true, NodeLayout::Full16),
        lamina::shader::LL_RESOLVE_SAMPLE_PROGRAM,
    ] {
        let module = parse(program.label, &program.source());
        let caps = baseline_caps() | naga::valid::Capabilities::EARLY_DEPTH_TEST;
        let result = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
            .validate(&module);
        assert!(
            result.is_err(),
            "{} validated without MULTISAMPLED_SHADING",
            program.label
        );
    }
}

#[test]
fn compact_node_layout_matches_and_labels_are_unique() {
    let store = ll_store_program_for(Alloc::Atomic, false, false, NodeLayout::Compact12);
    let module = parse(store.label, &store.source());
    assert_eq!(
        struct_size(&module, "Node"),
        std::mem::size_of::<CompactNode>() as u32
    );
    // The shader-module and pipeline caches are keyed by label.
    let mut labels: Vec<&str> = all_programs().map(|p| p.label).collect();
    labels.sort_unstable();
    let before = labels.len();
    labels.dedup();
    assert_eq!(labels.len(), before, "duplicate program labels");
}

#[test]
fn host_layouts_match_the_shaders() {
    let store = ll_store_program_for(Alloc::Atomic, false, false, NodeLayout::Full16);
    let module = parse(store.label, &store.source());
    let size = |t: usize| t as u32;
    assert_eq!(
        struct_size(&module, "Node"),
        size(std::mem::size_of::<Node>())
    );
    assert_eq!(
        struct_size(&module, "Stats"),
        size(std::mem::size_of::<ListStats>())
    );
    assert_eq!(
        struct_size(&module, "FrameUniforms"),
        size(std::mem::size_of::<FrameUniforms>())
    );
    assert_eq!(
        struct_size(&module, "DrawUniforms"),
        size(std::mem::size_of::<DrawUniforms>())
    );
    assert_eq!(
        struct_size(&module, "Light"),
        size(std::mem::size_of::<GpuLight>())
    );
}

#[test]
fn vertex_attributes_match_the_vertex_shader_input() {
    let module = parse("opaque", &lamina::shader::OPAQUE_PROGRAM.source());
    let (_, vertex_in) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some("VertexIn"))
        .expect("VertexIn");
    let naga::TypeInner::Struct { members, .. } = &vertex_in.inner else {
        panic!("VertexIn is not a struct")
    };
    let shader_floats: Vec<u64> = members
        .iter()
        .map(|m| match module.types[m.ty].inner {
            naga::TypeInner::Vector { size, .. } => size as u64,
            ref other => panic!("unexpected vertex input {other:?}"),
        })
        .collect();
    let layout = lamina::gpu_scene::SceneLayouts::vertex_layout();
    let host_floats: Vec<u64> = layout
        .attributes
        .iter()
        .map(|a| a.format.size() / 4)
        .collect();
    assert_eq!(shader_floats, host_floats);
    assert_eq!(layout.array_stride, std::mem::size_of::<Vertex>() as u64);
    assert_eq!(host_floats.iter().sum::<u64>() * 4, layout.array_stride);
}
