//! Every composed WGSL program parses and validates with naga, and the structs shared with the host have
//! the sizes `lamina_core::layout` declares. No GPU is needed.

use crate::oit::linked_list::{resolve_program, store_program};
use crate::oit::sort::SortMethod;
use crate::ppll::{Alloc, NodeLayout};
use lamina_core::layout::{
    CompactNode, DrawUniforms, FrameUniforms, GpuLight, ListStats, Node, Vertex,
};

fn parse(label: &str, source: &str) -> naga::Module {
    naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(source)))
}

fn validate(label: &str, module: &naga::Module, requires: crate::shaders::Requires) {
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
    if requires.primitive_index {
        caps |= naga::valid::Capabilities::PRIMITIVE_INDEX;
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
/// (`pack2x16float`), which `linked_list::REQUIREMENTS` asks for.
fn baseline_caps() -> naga::valid::Capabilities {
    naga::valid::Capabilities::SHADER_FLOAT16_IN_FLOAT32
}

#[test]
fn every_program_parses_and_validates() {
    let programs = crate::shaders::all();
    // 18 linked-list stores (2 layouts × 3 allocations × 3 depth tests) and the rest.
    assert!(programs.len() >= 18 + 6, "the program list lost entries");
    for program in programs {
        // A library is validated as an app's module would include it, with its constant defined.
        let source = match program.library {
            Some(constant) => format!("const {constant}: u32 = 3u;\n{}", program.source),
            None => program.source.to_owned(),
        };
        let module = parse(program.label, &source);
        validate(program.label, &module, program.requires);
        assert_eq!(
            module.entry_points.is_empty(),
            program.library.is_some(),
            "{}: a program has entry points, a library none",
            program.label
        );
    }
}

#[test]
fn subgroup_programs_declare_their_need() {
    use crate::ppll::Alloc;
    for early in [true, false] {
        for per_sample in [true, false] {
            let program =
                store_program(Alloc::Subgroup, early, per_sample, NodeLayout::Full16).unwrap();
            assert!(program.requires.subgroups, "{}", program.label);
            let module = parse(program.label, program.source);
            let caps = baseline_caps()
                | naga::valid::Capabilities::EARLY_DEPTH_TEST
                | naga::valid::Capabilities::MULTISAMPLED_SHADING;
            assert!(
                validator(caps).validate(&module).is_err(),
                "{} validated without SUBGROUP",
                program.label
            );
            for alloc in [Alloc::Atomic, Alloc::Paged] {
                let other = store_program(alloc, early, per_sample, NodeLayout::Full16).unwrap();
                assert!(!other.requires.subgroups, "{}", other.label);
            }
        }
    }
}

#[test]
fn early_depth_program_is_rejected_without_the_capability() {
    let program = store_program(Alloc::Atomic, true, false, NodeLayout::Full16).unwrap();
    let module = parse(program.label, program.source);
    let result = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), baseline_caps())
        .validate(&module);
    assert!(
        result.is_err(),
        "the early-depth store must declare its capability need"
    );
}

/// The composed program `name` in the variant `defines`, parsed.
fn parse_program(name: &str, defines: &[(&str, &str)]) -> naga::Module {
    let program = crate::shaders::program(name, defines).unwrap();
    parse(program.label, program.source)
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

/// Each member of the WGSL struct `name` in `module` with its byte offset, in order.
fn struct_members(module: &naga::Module, name: &str) -> Vec<(String, u32)> {
    let (_, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name}"));
    let naga::TypeInner::Struct { members, .. } = &ty.inner else {
        panic!("{name} is not a struct")
    };
    members
        .iter()
        .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
        .collect()
}

/// The host struct's fields, each with its `offset_of!`, as `(name, offset)` pairs.
macro_rules! host_members {
    ($ty:ty: $($field:ident),+) => {
        vec![$((stringify!($field).to_owned(), std::mem::offset_of!($ty, $field) as u32)),+]
    };
}

#[test]
fn host_field_offsets_match_the_shaders() {
    let store = store_program(Alloc::Atomic, false, false, NodeLayout::Full16).unwrap();
    let module = parse(store.label, store.source);
    assert_eq!(
        struct_members(&module, "Node"),
        host_members!(Node: color_rg, color_ba, depth_coverage, next)
    );
    let stats = struct_members(&module, "Stats");
    let host_stats = host_members!(ListStats: requested, pixels_over_limit, max_list_length, _pad);
    // The padding word is `_pad` on the host (unused) and `pad` in WGSL.
    let offsets = |m: &[(String, u32)]| m.iter().map(|(_, o)| *o).collect::<Vec<_>>();
    assert_eq!(offsets(&stats), offsets(&host_stats));
    assert_eq!(stats[..3], host_stats[..3]);
    assert_eq!(
        struct_members(&module, "FrameUniforms"),
        host_members!(FrameUniforms: view_proj, eye, viewport, ambient, lights)
    );
    assert_eq!(
        struct_members(&module, "DrawUniforms"),
        host_members!(DrawUniforms: base_color, flags, emissive, first_triangle)
    );
    assert_eq!(
        struct_members(&module, "Light"),
        host_members!(GpuLight: position_kind, direction_cos, radiance)
    );
    let composite = parse_program("gi.composite", &[]);
    assert_eq!(
        struct_members(&composite, "GiShade"),
        host_members!(crate::gi::composite::GiShade: light_view_proj, shadow, view, gbuffer, upsample)
    );
    let trace = parse_program("gi.shadow", &[("GATHER", "pyramid"), ("RAYS", "strata")]);
    assert_eq!(
        struct_members(&trace, "PyramidStratum"),
        host_members!(crate::gi::trace::GpuStratum: origin, size, stride, weight, pad)
    );
    // The strata table's header, then the strata right after it.
    let mut header = host_members!(crate::gi::trace::GpuRaySharing: window, classes);
    header.push((
        "strata".to_owned(),
        std::mem::size_of::<crate::gi::trace::GpuRaySharing>() as u32,
    ));
    assert_eq!(struct_members(&trace, "PyramidStrata"), header);
}

#[test]
fn sample_rate_programs_declare_their_need() {
    for program in [
        store_program(Alloc::Atomic, true, true, NodeLayout::Full16).unwrap(),
        resolve_program(SortMethod::Insertion, true, NodeLayout::Full16).unwrap(),
    ] {
        let module = parse(program.label, program.source);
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
    let store = store_program(Alloc::Atomic, false, false, NodeLayout::Compact12).unwrap();
    let module = parse(store.label, store.source);
    assert_eq!(
        struct_size(&module, "Node"),
        std::mem::size_of::<CompactNode>() as u32
    );
    // The shader-module and pipeline caches are keyed by label.
    let mut labels: Vec<&str> = crate::shaders::all().iter().map(|p| p.label).collect();
    labels.sort_unstable();
    let before = labels.len();
    labels.dedup();
    assert_eq!(labels.len(), before, "duplicate program labels");
}

#[test]
fn host_layouts_match_the_shaders() {
    let store = store_program(Alloc::Atomic, false, false, NodeLayout::Full16).unwrap();
    let module = parse(store.label, store.source);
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
    // The GI composite's uniforms: one matrix per RSM layer (six per point light).
    let composite = parse_program("gi.composite", &[]);
    assert_eq!(
        struct_size(&composite, "GiShade"),
        size(std::mem::size_of::<crate::gi::composite::GiShade>())
    );
    let trace = parse_program("gi.shadow", &[("GATHER", "pyramid"), ("RAYS", "strata")]);
    assert_eq!(
        struct_size(&trace, "PyramidStratum"),
        size(std::mem::size_of::<crate::gi::trace::GpuStratum>())
    );
}

#[test]
fn vertex_attributes_match_the_vertex_shader_input() {
    let module = parse_program("renderer.opaque", &[]);
    let (_, vertex_in) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some("VertexIn"))
        .expect("VertexIn");
    let naga::TypeInner::Struct { members, .. } = &vertex_in.inner else {
        panic!("VertexIn is not a struct")
    };
    let shader_components: Vec<u64> = members
        .iter()
        .map(|m| match module.types[m.ty].inner {
            naga::TypeInner::Vector { size, .. } => size as u64,
            ref other => panic!("unexpected vertex input {other:?}"),
        })
        .collect();
    let layout = crate::raster::scene::SceneLayouts::vertex_layout();
    let host_components: Vec<u64> = layout
        .attributes
        .iter()
        .map(|a| match a.format {
            wgpu::VertexFormat::Float32x2 => 2,
            wgpu::VertexFormat::Float32x3 => 3,
            wgpu::VertexFormat::Unorm16x4 => 4,
            other => panic!("add {other:?} to this test"),
        })
        .collect();
    assert_eq!(shader_components, host_components);
    // Each attribute at its field of `Vertex`, the fields packed end to end.
    let offsets: Vec<u64> = layout.attributes.iter().map(|a| a.offset).collect();
    assert_eq!(
        offsets,
        [
            std::mem::offset_of!(Vertex, position),
            std::mem::offset_of!(Vertex, normal),
            std::mem::offset_of!(Vertex, uv),
            std::mem::offset_of!(Vertex, color),
        ]
        .map(|o| o as u64)
    );
    assert_eq!(layout.array_stride, std::mem::size_of::<Vertex>() as u64);
    let bytes: u64 = layout.attributes.iter().map(|a| a.format.size()).sum();
    assert_eq!(bytes, layout.array_stride);
}

#[test]
fn every_variant_a_technique_asks_for_was_composed() {
    use crate::ppll::Alloc;
    for nodes in NodeLayout::ALL {
        for &alloc in Alloc::ALL {
            for (early, per_sample) in [(true, false), (false, false), (true, true)] {
                store_program(alloc, early, per_sample, *nodes).unwrap();
            }
        }
        for &sort in SortMethod::ALL {
            for per_sample in [false, true] {
                resolve_program(sort, per_sample, *nodes).unwrap();
            }
        }
    }
    for &sort in SortMethod::ALL {
        crate::shaders::program("oit.precalc.resolve", &[("SORT", sort.variant())]).unwrap();
    }
    assert!(crate::shaders::program("oit.precalc.resolve", &[("SORT", "bogus")]).is_err());
    assert!(crate::shaders::program("no.such.program", &[]).is_err());
}

#[test]
fn constants_come_from_the_wgsl() {
    let scan = crate::shaders::program("oit.precalc.scan", &[]).unwrap();
    assert!(scan.source.contains("const BLOCK: u32 = 256u;"));
    assert_eq!(scan.constant("BLOCK").unwrap(), 256);
    assert!(scan.constant("NO_SUCH_CONSTANT").is_err());
}

#[test]
fn importance_rays_keep_as_many_reservoirs_as_the_settings_allow_rays() {
    let trace = crate::shaders::program(
        "gi.shadow",
        &[("GATHER", "pyramid"), ("RAYS", "importance")],
    )
    .unwrap();
    assert_eq!(
        trace.constant("MAX_GROUPS").unwrap(),
        lamina_core::gi::MAX_IMPORTANCE_RAYS
    );
}
