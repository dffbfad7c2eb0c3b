//! The generic per-slot lists of `lamina::ppll::lists`, used from compute shaders with a payload
//! of their own: every pushed payload lands in its slot's list exactly once, a full pool counts
//! what it could not store, and a read-only pass walks the lists.

use crate::common;

use lamina::ppll::lists::{Lists, READ_WGSL, TYPES_WGSL, WRITE_WGSL};

const PAYLOAD: &str = "struct Payload { value: u32, weight: f32 }";
const NODE_BYTES: u64 = 12;
const SLOTS: u32 = 32;
const ITEMS: u32 = 1000;

const BUILD: &str = "
@compute @workgroup_size(64)
fn build(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x < 1000u {
        _ = list_push(id.x % 32u, Payload(id.x, f32(id.x) * 0.5));
    }
}";

const SUM: &str = "
@group(0) @binding(0) var<storage, read_write> sums: array<f32>;

@compute @workgroup_size(32)
fn sum(@builtin(global_invocation_id) id: vec3<u32>) {
    var total = 0.0;
    var p = list_first(id.x);
    while p != LIST_END {
        let n = list_node(p);
        total += n.payload.weight;
        p = n.next;
    }
    sums[id.x] = total;
}";

fn validate(source: &str) {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string(source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{e:?}"));
    // The host's node size matches WGSL's layout of ListNode for this payload.
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).expect("layout");
    let (node, _) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some("ListNode"))
        .expect("ListNode");
    assert_eq!(u64::from(layouter[node].size), NODE_BYTES);
}

fn pipeline(
    ctx: &lamina::gpu::Context,
    source: &str,
    entry: &str,
    layouts: &[Option<&wgpu::BindGroupLayout>],
) -> wgpu::ComputePipeline {
    let module = ctx
        .device
        .create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(entry),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
    let layout = ctx
        .device
        .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(entry),
            bind_group_layouts: layouts,
            immediate_size: 0,
        });
    ctx.device
        .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout: Some(&layout),
            module: &module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        })
}

/// Builds the lists with a pool of `capacity` nodes and returns them read back.
fn build(ctx: &lamina::gpu::Context, capacity: u64) -> (Lists, lamina::ppll::lists::ListsReadback) {
    let source = [PAYLOAD, TYPES_WGSL, WRITE_WGSL, BUILD].join("\n");
    validate(&source);
    let lists = Lists::new(
        &ctx.device,
        "test.lists",
        u64::from(SLOTS),
        capacity,
        NODE_BYTES,
    )
    .expect("lists");
    let layout = Lists::layout(&ctx.device, wgpu::ShaderStages::COMPUTE, false);
    let group = lists.bind_group(&ctx.device, &layout, false);
    let empty = ctx
        .device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: None,
            entries: &[],
        });
    let build = ctx.scoped("building lists", || {
        let pipeline = pipeline(
            ctx,
            &source,
            "build",
            &[Some(&empty), Some(&empty), Some(&empty), Some(&layout)],
        );
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        lists.clear(&mut encoder);
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(3, &group, &[]);
            pass.dispatch_workgroups(ITEMS.div_ceil(64), 1, 1);
        }
        ctx.queue.submit([encoder.finish()]);
    });
    build.expect("no GPU error");
    let readback = lists.read(ctx).expect("read back");
    (lists, readback)
}

fn payload(node: &[u8]) -> (u32, f32) {
    let value = u32::from_le_bytes([node[0], node[1], node[2], node[3]]);
    let weight = f32::from_le_bytes([node[4], node[5], node[6], node[7]]);
    (value, weight)
}

#[test]
fn every_pushed_payload_lands_in_its_slot_once() {
    let ctx = common::context();
    let (_, back) = build(&ctx, u64::from(ITEMS));
    assert_eq!(back.requested, ITEMS);
    for slot in 0..SLOTS as usize {
        let mut values: Vec<u32> = back
            .walk(slot, NODE_BYTES as usize)
            .into_iter()
            .map(|n| payload(n).0)
            .collect();
        values.sort_unstable();
        let expected: Vec<u32> = (0..ITEMS)
            .filter(|i| *i as usize % SLOTS as usize == slot)
            .collect();
        assert_eq!(values, expected, "slot {slot}");
        for node in back.walk(slot, NODE_BYTES as usize) {
            let (value, weight) = payload(node);
            assert_eq!(weight, value as f32 * 0.5);
        }
    }
}

#[test]
fn a_full_pool_stores_what_fits_and_counts_the_rest() {
    let ctx = common::context();
    let (_, back) = build(&ctx, 300);
    assert_eq!(back.requested, ITEMS, "the counter counts every push");
    let stored: usize = (0..SLOTS as usize)
        .map(|s| back.walk(s, NODE_BYTES as usize).len())
        .sum();
    assert_eq!(stored, 300, "exactly the pool's nodes are linked");
    assert!(
        Lists::new(&ctx.device, "bad", 4, 4, 6).is_err(),
        "a node size that is not a multiple of 4"
    );
    assert!(Lists::new(&ctx.device, "bad", 0, 4, 8).is_err(), "no slots");
    assert!(
        Lists::new(&ctx.device, "bad", 4, u64::MAX / 64, 16).is_err(),
        "a pool past the binding limit"
    );
}

#[test]
fn a_read_only_pass_walks_the_lists() {
    let ctx = common::context();
    let (lists, _) = build(&ctx, u64::from(ITEMS));
    let source = [PAYLOAD, TYPES_WGSL, READ_WGSL, SUM].join("\n");
    validate(&source);
    let sums = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("test.sums"),
        size: 4 * u64::from(SLOTS),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let sums_layout = lamina::gpu::binding::layout(
        &ctx.device,
        "test.sums",
        &[lamina::gpu::binding::buffer(
            0,
            wgpu::ShaderStages::COMPUTE,
            wgpu::BufferBindingType::Storage { read_only: false },
        )],
    );
    let sums_group = lamina::gpu::binding::group(
        &ctx.device,
        "test.sums",
        &sums_layout,
        &[(0, sums.as_entire_binding())],
    );
    let lists_layout = Lists::layout(&ctx.device, wgpu::ShaderStages::COMPUTE, true);
    let lists_group = lists.bind_group(&ctx.device, &lists_layout, true);
    let empty = ctx
        .device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: None,
            entries: &[],
        });
    ctx.scoped("walking lists", || {
        let pipeline = pipeline(
            &ctx,
            &source,
            "sum",
            &[
                Some(&sums_layout),
                Some(&empty),
                Some(&empty),
                Some(&lists_layout),
            ],
        );
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &sums_group, &[]);
            pass.set_bind_group(3, &lists_group, &[]);
            pass.dispatch_workgroups(1, 1, 1);
        }
        ctx.queue.submit([encoder.finish()]);
    })
    .expect("no GPU error");
    let bytes = lamina::gpu::readback::copy_and_read_buffer(&ctx, &sums).expect("sums");
    let got: Vec<f32> = bytemuck::pod_collect_to_vec(&bytes);
    for (slot, &sum) in got.iter().enumerate() {
        let expected: f32 = (0..ITEMS)
            .filter(|i| *i as usize % SLOTS as usize == slot)
            .map(|i| i as f32 * 0.5)
            .sum();
        assert!(
            (sum - expected).abs() <= expected * 1e-5,
            "slot {slot}: {sum} vs {expected}"
        );
    }
}
