//! The GPU blocker grid against the exact CPU geometry of `lamina_core::geometry`: the binned
//! cells hold every exact overlap of `bin_triangles` (and extras only within the cell-box
//! enlargement), the WGSL DDA visits the cells of `Grid::cells_on_segment`, the walk's blocked
//! answer is the BVH's exact one, a triangle listed in many cells is tested once, the cells'
//! clearance is the brute-force Chebyshev distance to the nearest listed cell and lets the walk
//! stride over empty space with the same answers, and a pool forced tiny grows so that the next
//! frame is complete.

use crate::common;

use glam::Vec3;
use lamina::gi::grid::{BlockerGrid, GridReadback, Probe, BOX_ENLARGEMENT, CLEARANCE_REACH};
use lamina::gpu::profiler::PassTimer;
use lamina::gpu::Context;
use lamina::raster::opaque_triangles::{blocker_triangles, BlockerTriangles};
use lamina_core::geometry::{bin_triangles, triangle_box_overlap, Aabb, Bvh, Grid, Triangle};
use lamina_core::gi::GiSettings;
use lamina_core::scene::{procedural, Material};

/// Builds a `res³` grid over `triangles` (the contract's bounds) with a pool of `capacity`
/// nodes (the estimate when `None`) and submits it.
fn build(
    ctx: &Context,
    triangles: &[Triangle],
    res: u32,
    capacity: Option<u64>,
) -> (BlockerGrid, BlockerTriangles, Grid) {
    let settings = GiSettings {
        grid: res,
        ..GiSettings::default()
    };
    let blockers = BlockerTriangles::from_triangles(ctx, triangles).expect("blockers");
    let grid = match capacity {
        Some(c) => BlockerGrid::with_capacity(ctx, &settings, c),
        None => BlockerGrid::new(ctx, &settings, triangles.len() as u64),
    }
    .expect("grid");
    let bounds = blockers.grid_bounds.expect("bounds");
    encode(ctx, &grid, &blockers, bounds);
    let cpu = Grid::new(bounds.0.into(), bounds.1.into(), res);
    (grid, blockers, cpu)
}

fn encode(
    ctx: &Context,
    grid: &BlockerGrid,
    blockers: &BlockerTriangles,
    bounds: ([f32; 3], [f32; 3]),
) {
    let timer = PassTimer::new(ctx);
    ctx.scoped("building the grid", || {
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        grid.encode(ctx, &mut encoder, blockers, bounds, &timer);
        ctx.queue.submit([encoder.finish()]);
    })
    .expect("no GPU error");
}

/// Exact pairs and extra pairs of the GPU grid against `bin_triangles`; panics on a missing
/// pair, a duplicate, or an extra that is not within twice the enlargement of its cell.
fn compare(name: &str, triangles: &[Triangle], cpu: &Grid, gpu: &GridReadback) -> (usize, usize) {
    let exact = bin_triangles(triangles, cpu);
    assert_eq!(gpu.cells.len(), exact.len());
    let g = cpu.resolution;
    let (mut pairs, mut extra) = (0, 0);
    for z in 0..g {
        for y in 0..g {
            for x in 0..g {
                let cell = [x, y, z];
                let i = cpu.cell_index(cell);
                let got = &gpu.cells[i];
                assert!(
                    got.windows(2).all(|w| w[0] < w[1]),
                    "{name}: cell {cell:?} lists a triangle twice: {got:?}"
                );
                for t in &exact[i] {
                    assert!(
                        got.binary_search(t).is_ok(),
                        "{name}: cell {cell:?} misses triangle {t} (GPU {got:?})"
                    );
                }
                let b = cpu.cell_box(cell);
                let pad = (b.max - b.min) * (2.0 * BOX_ENLARGEMENT);
                let wider = Aabb {
                    min: b.min - pad,
                    max: b.max + pad,
                };
                for t in got.iter().filter(|t| exact[i].binary_search(t).is_err()) {
                    assert!(
                        triangle_box_overlap(&triangles[*t as usize], &wider),
                        "{name}: cell {cell:?} lists triangle {t}, which is not near it"
                    );
                    extra += 1;
                }
                pairs += exact[i].len();
            }
        }
    }
    assert_eq!(gpu.requested as usize, pairs + extra, "{name}: the counter");
    (pairs, extra)
}

fn teapot() -> Vec<Triangle> {
    let mut scene = lamina_core::scene::framed(vec![procedural::teapot(4, Material::default())]);
    // A transparent mesh that passes all light (additive) is not a blocker.
    let mut additive = Material::with_alpha([1.0; 3], 0.5);
    additive.blend = lamina_core::scene::BlendMode::Additive;
    scene
        .meshes
        .push(procedural::quad([0.0, 1.0, 3.0], 2.0, additive));
    let triangles = blocker_triangles(&scene);
    assert_eq!(triangles.len(), scene.meshes[0].indices.len() / 3);
    triangles
}

/// Two triangles of the axis-aligned rectangle `corner + s·u + t·v`, 0 ≤ s, t ≤ 1.
fn rect(corner: Vec3, u: Vec3, v: Vec3) -> [Triangle; 2] {
    [
        [corner, corner + u, corner + u + v],
        [corner, corner + u + v, corner + v],
    ]
}

fn cuboid(min: Vec3, max: Vec3) -> Vec<Triangle> {
    let d = max - min;
    let (x, y, z) = (Vec3::X * d.x, Vec3::Y * d.y, Vec3::Z * d.z);
    [
        rect(min, y, z),
        rect(min + x, y, z),
        rect(min, x, z),
        rect(min + y, x, z),
        rect(min, x, y),
        rect(min + z, x, y),
    ]
    .into_iter()
    .flatten()
    .collect()
}

/// A Cornell-like box: floor, ceiling, back and side walls (axis-aligned, so many triangles lie
/// in cell-aligned planes and on the grid's faces) and two blocks, one turned.
fn cornell() -> Vec<Triangle> {
    let mut t: Vec<Triangle> = [
        rect(Vec3::ZERO, Vec3::X, Vec3::Z),
        rect(Vec3::Y, Vec3::X, Vec3::Z),
        rect(Vec3::ZERO, Vec3::X, Vec3::Y),
        rect(Vec3::ZERO, Vec3::Y, Vec3::Z),
        rect(Vec3::X, Vec3::Y, Vec3::Z),
    ]
    .into_iter()
    .flatten()
    .collect();
    t.extend(cuboid(Vec3::new(0.15, 0.0, 0.2), Vec3::new(0.45, 0.6, 0.5)));
    let turn = glam::Mat3::from_rotation_y(0.3);
    let centre = Vec3::new(0.7, 0.0, 0.65);
    t.extend(
        cuboid(Vec3::new(-0.15, 0.0, -0.15), Vec3::new(0.15, 0.3, 0.15))
            .into_iter()
            .map(|tri| tri.map(|p| turn * p + centre)),
    );
    t
}

#[test]
fn shader_layouts_match_the_host() {
    for program in ["gi.grid.build", "gi.grid.probe"] {
        let source = lamina::shaders::program(program, &[])
            .expect("composed")
            .source;
        let module = naga::front::wgsl::parse_str(source).expect("parses");
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).expect("layout");
        let size = |name: &str| {
            let (handle, _) = module
                .types
                .iter()
                .find(|(_, t)| t.name.as_deref() == Some(name))
                .unwrap_or_else(|| panic!("{name} in {program}"));
            layouter[handle].size as usize
        };
        assert_eq!(
            size("GridParams"),
            std::mem::size_of::<lamina::gi::grid::GridUniforms>()
        );
        assert_eq!(
            size("BlockerTriangle"),
            std::mem::size_of::<lamina::raster::opaque_triangles::GpuTriangle>()
        );
        assert_eq!(size("ListNode") as u64, lamina::gi::grid::NODE_BYTES);
    }
}

#[test]
fn the_grid_holds_every_exact_overlap_of_the_teapot_and_a_cornell_box() {
    let ctx = common::context();
    // Extra overlaps allowed, in percent of the exact ones. The box's walls, split along their
    // diagonals, pass exactly through the corners of cells (its grid is symmetric), where the
    // exact f32 test may round a touch either way; the enlarged boxes keep every such touch.
    for (name, triangles, res, percent) in [
        ("teapot G=16", teapot(), 16, 1),
        ("teapot G=32", teapot(), 32, 1),
        ("cornell G=8", cornell(), 8, 10),
        ("cornell G=20", cornell(), 20, 10),
    ] {
        let (grid, _blockers, cpu) = build(&ctx, &triangles, res, None);
        let stats = grid.read_stats(&ctx).expect("stats");
        assert!(!stats.overflowed(), "{name}: {stats:?}");
        let back = grid.read(&ctx).expect("read back");
        let (pairs, extra) = compare(name, &triangles, &cpu, &back);
        eprintln!(
            "{name}: {} triangles, {pairs} exact overlaps, {extra} extra ({:.3}%)",
            triangles.len(),
            100.0 * extra as f64 / pairs as f64
        );
        assert!(pairs > triangles.len(), "{name}: {pairs}");
        assert!(
            extra * 100 <= pairs * percent,
            "{name}: {extra} extra overlaps of {pairs} (more than {percent}%)"
        );
    }
}

/// The GPU walk's answers for `segs` through `grid`.
fn probe(ctx: &Context, grid: &BlockerGrid, segs: &[(Vec3, Vec3)]) -> Vec<Probe> {
    let ends: Vec<([f32; 3], [f32; 3])> = segs
        .iter()
        .map(|(a, b)| ((*a).into(), (*b).into()))
        .collect();
    grid.probe(ctx, &ends).expect("probe")
}

/// Random segments in and around the box `lo..hi`, some axis-aligned, some short.
fn segments(rng: &mut common::Rng, lo: Vec3, hi: Vec3, n: usize) -> Vec<(Vec3, Vec3)> {
    let span = hi - lo;
    let mut point = || {
        let mut u = || (rng.next() >> 40) as f32 / (1u64 << 24) as f32;
        lo - span * 0.2 + Vec3::new(u(), u(), u()) * span * 1.4
    };
    (0..n)
        .map(|i| {
            let a = point();
            let mut b = point();
            match i % 5 {
                1 => b = Vec3::new(b.x, a.y, a.z),
                2 => b = Vec3::new(a.x, a.y, b.z),
                3 => b = a + (b - a) * 0.05,
                _ => {}
            }
            (a, b)
        })
        .collect()
}

#[test]
fn the_wgsl_walk_visits_the_cells_of_the_cpu_traversal_and_finds_the_exact_blockers() {
    let ctx = common::context();
    let triangles = teapot();
    let (grid, _blockers, cpu) = build(&ctx, &triangles, 12, None);
    let mut rng = common::Rng(7);
    let segs = segments(&mut rng, cpu.min, cpu.max, 2000);
    let probes = probe(&ctx, &grid, &segs);
    let bvh = Bvh::new(triangles.clone());
    let (mut cell_mismatch, mut visited, mut blocked) = (0, 0, 0);
    for ((a, b), probe) in segs.iter().zip(&probes) {
        let expected: Vec<u32> = cpu
            .cells_on_segment(*a, *b)
            .into_iter()
            .map(|c| cpu.cell_index(c) as u32)
            .collect();
        visited += expected.len();
        if probe.visited != expected {
            cell_mismatch += 1;
            eprintln!("{a} → {b}: GPU {:?}, CPU {expected:?}", probe.visited);
        }
        let exact = bvh.segment_blocked(*a, *b);
        assert_eq!(probe.blocked, exact, "segment {a} → {b}");
        blocked += usize::from(exact);
    }
    eprintln!(
        "{} segments, {visited} cells, {cell_mismatch} with other cells, {blocked} blocked",
        segs.len()
    );
    assert_eq!(cell_mismatch, 0);
    assert!(
        visited > 4 * segs.len() && blocked > 100,
        "{visited} {blocked}"
    );
}

/// Every teapot triangle transparent, each with its own transmittance: the walk keeps the
/// product over the triangles the BVH finds on the segment (`Bvh::segment_hits`, the product R2
/// takes), each counted once although a triangle is listed in every cell it overlaps and the
/// mailbox ring holds 8. Measured on lavapipe (G 12, 2000 segments): 1051 crossings,
/// at most 6 on one segment, 0 segments off, worst relative error 1.2e-7 (bound 1e-4).
#[test]
fn transparent_blockers_multiply_each_crossed_transmittance_once() {
    let ctx = common::context();
    for (name, triangles, res) in [
        ("teapot G=12", teapot(), 12),
        ("scattered G=32", scattered(), 32),
    ] {
        let pass: Vec<[f32; 3]> = (0..triangles.len())
            .map(|i| {
                let f = (i % 7) as f32 / 7.0;
                [0.95 - 0.1 * f, 0.9, 0.6 + 0.3 * f]
            })
            .collect();
        let settings = GiSettings {
            grid: res,
            ..GiSettings::default()
        };
        let blockers = BlockerTriangles::from_filters(&ctx, &triangles, &pass).expect("blockers");
        let grid = BlockerGrid::new(&ctx, &settings, triangles.len() as u64).expect("grid");
        let bounds = blockers.grid_bounds.expect("bounds");
        encode(&ctx, &grid, &blockers, bounds);
        let cpu = Grid::new(bounds.0.into(), bounds.1.into(), res);
        let mut rng = common::Rng(11);
        let segs = segments(&mut rng, cpu.min, cpu.max, 2000);
        let probes = probe(&ctx, &grid, &segs);
        let bvh = Bvh::new(triangles.clone());
        let (mut crossings, mut most, mut worst) = (0usize, 0usize, 0.0f32);
        let mut off = 0;
        for ((a, b), probe) in segs.iter().zip(&probes) {
            let mut expected = Vec3::ONE;
            let mut hits = 0;
            bvh.segment_hits(*a, *b, |k| {
                expected *= Vec3::from(pass[k as usize]);
                hits += 1;
            });
            crossings += hits;
            most = most.max(hits);
            let got = Vec3::from(probe.transmittance);
            let err = ((got - expected).abs() / expected).max_element();
            worst = worst.max(err);
            if err > 1e-4 {
                off += 1;
                eprintln!("{name}: {a} → {b}: {hits} crossings, GPU {got}, product {expected}");
            }
            assert!(
                !probe.blocked,
                "{name}: a transparent segment reads as blocked"
            );
        }
        eprintln!(
            "{name}: {} segments, {crossings} crossings (at most {most} on one), {off} off, worst relative {worst:e}",
            segs.len()
        );
        assert!(crossings > 100 && most >= 3, "{name}: {crossings} {most}");
        assert_eq!(off, 0, "{name}");
    }
}

/// Two tiny triangles at opposite corners of the unit cube: a grid of almost only empty cells,
/// most of them farther than the clearance's reach from both.
fn specks() -> Vec<Triangle> {
    let speck = |at: Vec3, toward: f32| {
        [
            at,
            at + Vec3::X * toward * 0.01,
            at + Vec3::new(0.0, toward, toward) * 0.01,
        ]
    };
    vec![speck(Vec3::ZERO, 1.0), speck(Vec3::ONE, -1.0)]
}

/// Per cell, the Chebyshev distance in cells to the nearest cell `back` lists, capped at
/// `CLEARANCE_REACH + 1`, by brute force over every pair of cells.
fn brute_force_clearance(back: &GridReadback) -> Vec<u32> {
    let g = back.res as i64;
    let coords = |i: usize| {
        let i = i as i64;
        [i % g, (i / g) % g, i / (g * g)]
    };
    let listed: Vec<[i64; 3]> = (0..back.cells.len())
        .filter(|i| !back.cells[*i].is_empty())
        .map(coords)
        .collect();
    (0..back.cells.len())
        .map(|i| {
            let c = coords(i);
            listed
                .iter()
                .map(|l| (0..3).map(|k| (l[k] - c[k]).abs()).max().unwrap_or(0) as u32)
                .min()
                .unwrap_or(u32::MAX)
                .min(CLEARANCE_REACH + 1)
        })
        .collect()
}

#[test]
fn the_clearance_is_the_chebyshev_distance_to_the_nearest_listed_cell() {
    let ctx = common::context();
    for (name, triangles, res) in [
        ("teapot G=12", teapot(), 12),
        ("cornell G=32", cornell(), 32),
        ("two specks at opposite corners G=24", specks(), 24),
    ] {
        let (grid, _blockers, _cpu) = build(&ctx, &triangles, res, None);
        let back = grid.read(&ctx).expect("read back");
        let got = grid.read_clearance(&ctx).expect("clearance");
        let expected = brute_force_clearance(&back);
        let wrong = got.iter().zip(&expected).filter(|(a, b)| a != b).count();
        let histogram: Vec<usize> = (0..=CLEARANCE_REACH + 1)
            .map(|k| expected.iter().filter(|e| **e == k).count())
            .collect();
        eprintln!(
            "{name}: cells per clearance 0..={}: {histogram:?}, {wrong} wrong",
            CLEARANCE_REACH + 1
        );
        assert_eq!(wrong, 0, "{name}");
        assert!(
            histogram[0] > 0 && histogram[2..].iter().sum::<usize>() > 0,
            "{name}: {histogram:?}"
        );
    }
}

/// What walking `count` random segments through a G-32 grid of `triangles` gave against the
/// BVH: segments whose answer was off, segments blocked, and for the open ones (whole walks: a
/// blocked walk stops at its first hit) the DDA cells they cross and the walk's steps.
struct WalkTally {
    off: usize,
    blocked: usize,
    visited: usize,
    steps: usize,
}

fn walk_against_bvh(triangles: &[Triangle], seed: u64, count: usize) -> WalkTally {
    let ctx = common::context();
    let (grid, _blockers, cpu) = build(&ctx, triangles, 32, None);
    let mut rng = common::Rng(seed);
    let segs = segments(&mut rng, cpu.min, cpu.max, count);
    let probes = probe(&ctx, &grid, &segs);
    let bvh = Bvh::new(triangles.to_vec());
    let mut tally = WalkTally {
        off: 0,
        blocked: 0,
        visited: 0,
        steps: 0,
    };
    for ((a, b), probe) in segs.iter().zip(&probes) {
        let exact = bvh.segment_blocked(*a, *b);
        if probe.blocked != exact {
            tally.off += 1;
            eprintln!("{a} → {b}: GPU blocked {}, BVH {exact}", probe.blocked);
        }
        tally.blocked += usize::from(exact);
        if !exact {
            tally.visited += probe.visited.len();
            tally.steps += probe.cells as usize;
        }
    }
    eprintln!(
        "{count} segments, {} blocked, {} off; open ones: {} DDA cells in {} walk steps",
        tally.blocked, tally.off, tally.visited, tally.steps
    );
    tally
}

/// In the Cornell box's open room the walk strides: it takes fewer steps than the DDA has cells
/// and keeps the BVH's exact answer on every segment. Measured on lavapipe (G 32, 2000
/// segments, 774 blocked): the 1226 open ones cross 6290 cells in 2581 walk steps, 0 answers
/// off.
#[test]
fn strides_over_empty_space_keep_the_exact_answer_in_fewer_steps() {
    let t = walk_against_bvh(&cornell(), 5, 2000);
    assert_eq!(t.off, 0);
    assert!(t.blocked > 100 && t.blocked < 2000 - 100, "{}", t.blocked);
    assert!(
        t.steps * 2 < t.visited,
        "{} steps for {} cells",
        t.steps,
        t.visited
    );
}

/// 150 small triangles scattered through a box stretched 6 : 1 : 0.3, and two specks at its
/// corners: a grid of anisotropic cells with empty space of every clearance up to the cap.
fn scattered() -> Vec<Triangle> {
    let mut rng = common::Rng(3);
    let mut u = || (rng.next() >> 40) as f32 / (1u64 << 24) as f32;
    let mut triangles = specks();
    for _ in 0..150 {
        let at = Vec3::new(u(), u(), u());
        let e1 = Vec3::new(u(), u(), u()) * 0.2 - 0.1;
        let e2 = Vec3::new(u(), u(), u()) * 0.2 - 0.1;
        triangles.push([at, at + e1, at + e2]);
    }
    let stretch = Vec3::new(1.0, 6.0, 0.3);
    triangles.iter().map(|t| t.map(|p| p * stretch)).collect()
}

/// Strides of every reach, up to the clearance's cap, against the BVH. Measured on lavapipe
/// (G 32, 5000 segments): 317 blocked, 0 answers off; the open ones cross 66,036 cells in
/// 32,144 steps.
#[test]
fn long_strides_through_scattered_specks_keep_the_exact_answer() {
    let t = walk_against_bvh(&scattered(), 9, 5000);
    assert_eq!(t.off, 0);
    assert!(t.blocked > 50, "{}", t.blocked);
    assert!(
        t.steps < t.visited,
        "{} steps for {} cells",
        t.steps,
        t.visited
    );
}

#[test]
fn a_triangle_in_many_cells_is_tested_once() {
    let ctx = common::context();
    // One big triangle in the plane z = 0.5 and a tiny one far away that sets the bounds.
    let big: Triangle = [
        Vec3::new(0.0, 0.0, 0.5),
        Vec3::new(4.0, 0.0, 0.5),
        Vec3::new(0.0, 4.0, 0.5),
    ];
    let far: Triangle = [
        Vec3::new(4.0, 4.0, 0.0),
        Vec3::new(3.99, 4.0, 0.0),
        Vec3::new(4.0, 3.99, 1.0),
    ];
    let (grid, _blockers, cpu) = build(&ctx, &[big, far], 8, None);
    let back = grid.read(&ctx).expect("read back");
    let cells_with_big = back.cells.iter().filter(|c| c.contains(&0)).count();
    assert!(cells_with_big >= 8 * 8 / 2, "{cells_with_big}");
    // Just above the plane, across the triangle, inside the cells that list it: never crossing.
    let along = (Vec3::new(0.2, 0.1, 0.5001), Vec3::new(0.1, 3.7, 0.5001));
    // Through it: blocked.
    let through = (Vec3::new(1.0, 1.0, 0.1), Vec3::new(1.0, 1.2, 0.9));
    let probes = grid
        .probe(&ctx, &[along, through].map(|(a, b)| (a.into(), b.into())))
        .expect("probe");
    let crossed = cpu.cells_on_segment(along.0, along.1);
    let listing = crossed
        .iter()
        .filter(|c| back.cells[cpu.cell_index(**c)].contains(&0))
        .count();
    eprintln!(
        "the big triangle is in {cells_with_big} cells; the segment crosses {listing} of them and made {} test(s)",
        probes[0].tests
    );
    assert!(listing >= 6, "{listing}");
    assert!(!probes[0].blocked);
    assert_eq!(probes[0].cells as usize, crossed.len());
    assert_eq!(
        probes[0].tests, 1,
        "mailboxing: one test of the big triangle"
    );
    assert!(probes[1].blocked);
}

#[test]
fn a_pool_forced_tiny_grows_and_the_next_frame_is_complete() {
    let ctx = common::context();
    let triangles = cornell();
    let (mut grid, blockers, cpu) = build(&ctx, &triangles, 10, Some(16));
    let stats = grid.read_stats(&ctx).expect("stats");
    assert!(stats.overflowed(), "{stats:?}");
    assert_eq!(stats.capacity, 16);
    assert_eq!(stats.stored(), 16);
    let counter =
        lamina::gpu::readback::copy_and_read_buffer(&ctx, grid.counter_buffer()).expect("counter");
    assert_eq!(grid.decode_stats(&counter), stats);
    let stored: usize = grid
        .read(&ctx)
        .expect("read")
        .cells
        .iter()
        .map(Vec::len)
        .sum();
    assert_eq!(stored, 16, "a full pool keeps what fits");
    let grown = grid.grow(&ctx, &stats).expect("grow").expect("grown");
    assert!(grown >= stats.requested, "{grown} < {}", stats.requested);
    encode(
        &ctx,
        &grid,
        &blockers,
        blockers.grid_bounds.expect("bounds"),
    );
    let next = grid.read_stats(&ctx).expect("stats");
    assert!(!next.overflowed(), "{next:?}");
    assert_eq!(next.requested, stats.requested);
    assert_eq!(grid.grow(&ctx, &next).expect("grow"), None);
    compare(
        "cornell after growth",
        &triangles,
        &cpu,
        &grid.read(&ctx).expect("read"),
    );
}

#[test]
fn a_moving_scene_rebuilds_the_grid_over_its_new_bounds() {
    let ctx = common::context();
    let triangles = cornell();
    let (grid, mut blockers, _) = build(&ctx, &triangles, 8, None);
    let moved: Vec<Triangle> = triangles
        .iter()
        .map(|t| t.map(|p| p * 2.0 + Vec3::new(5.0, -1.0, 0.5)))
        .chain(cuboid(Vec3::splat(6.0), Vec3::splat(6.5)))
        .collect();
    blockers.update(&ctx, &moved).expect("update");
    assert_eq!(blockers.count as usize, moved.len());
    let bounds = blockers.grid_bounds.expect("bounds");
    encode(&ctx, &grid, &blockers, bounds);
    let cpu = Grid::new(bounds.0.into(), bounds.1.into(), 8);
    compare(
        "moved cornell",
        &moved,
        &cpu,
        &grid.read(&ctx).expect("read"),
    );
}

/// Segments through random points of the diagonal shared by the two triangles of tilted quads:
/// the GPU walk and the CPU BVH must both call every one blocked (the seam of the edge
/// tolerance, `lamina_core::geometry::EDGE_TOLERANCE`); and the WGSL constant is the Rust one.
/// Measured on lavapipe: with no tolerance the GPU missed 91 of these 2000 segments; with it, none.
#[test]
fn a_segment_through_the_shared_diagonal_of_a_quad_is_blocked_on_cpu_and_gpu() {
    let source = lamina::shaders::program("gi.grid.probe", &[])
        .expect("composed")
        .source;
    let module = naga::front::wgsl::parse_str(source).expect("parses");
    let (_, constant) = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some("EDGE_TOLERANCE"))
        .expect("EDGE_TOLERANCE in the walk");
    match module.global_expressions[constant.init] {
        naga::Expression::Literal(naga::Literal::F32(v)) => {
            assert_eq!(v, lamina_core::geometry::EDGE_TOLERANCE)
        }
        ref e => panic!("EDGE_TOLERANCE is {e:?}"),
    }

    let ctx = common::context();
    // Four tilted unit quads, each split along its diagonal corner → corner + u + v.
    let quads: Vec<(Vec3, Vec3, Vec3)> = [
        (Vec3::new(0.1, 0.2, 0.3), 0.4, 0.7),
        (Vec3::new(1.3, 0.1, 0.2), 1.1, -0.3),
        (Vec3::new(0.2, 1.2, 1.1), -0.6, 0.2),
        (Vec3::new(1.2, 1.3, 1.0), 2.0, 1.3),
    ]
    .into_iter()
    .map(|(corner, yaw, pitch)| {
        let turn = glam::Mat3::from_rotation_y(yaw) * glam::Mat3::from_rotation_x(pitch);
        (
            corner,
            turn * Vec3::new(0.9, 0.0, 0.0),
            turn * Vec3::new(0.0, 0.0, 0.7),
        )
    })
    .collect();
    let triangles: Vec<Triangle> = quads
        .iter()
        .flat_map(|(c, u, v)| rect(*c, *u, *v))
        .collect();
    let (grid, _blockers, _cpu) = build(&ctx, &triangles, 6, None);
    let mut rng = common::Rng(23);
    let mut unit = || (rng.next() >> 40) as f32 / (1u64 << 24) as f32;
    let mut segs = Vec::new();
    for (corner, u, v) in &quads {
        let normal = u.cross(*v).normalize();
        let mut made = 0;
        while made < 500 {
            let on_diagonal = *corner + (*u + *v) * (0.05 + 0.9 * unit());
            let dir = Vec3::new(unit(), unit(), unit()) * 2.0 - 1.0;
            // Not grazing: rounding the point onto the diagonal is amplified by 1/cos.
            if dir.length() < 0.2 || normal.dot(dir.normalize()).abs() < 0.1 {
                continue;
            }
            let dir = dir.normalize() * 0.4;
            segs.push((
                on_diagonal - dir * (0.2 + unit()),
                on_diagonal + dir * (0.2 + unit()),
            ));
            made += 1;
        }
    }
    let probes = probe(&ctx, &grid, &segs);
    let bvh = Bvh::new(triangles.clone());
    let gpu_missed = probes.iter().filter(|p| !p.blocked).count();
    let cpu_missed = segs
        .iter()
        .filter(|(a, b)| !bvh.segment_blocked(*a, *b))
        .count();
    eprintln!(
        "{} segments through shared diagonals: GPU missed {gpu_missed}, CPU missed {cpu_missed}",
        segs.len()
    );
    assert_eq!((gpu_missed, cpu_missed), (0, 0));
}
