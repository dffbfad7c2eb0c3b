//! `lamina render`.

use anyhow::{bail, Context as _, Result};
use clap::{Args, ValueEnum};
use lamina::{DepthTest, Settings, TechniqueKind};
use lamina_core::gi::{GiMode, GiSettings, OutputView};
use lamina_core::scene::procedural::BUILTIN_SCENES;
use std::path::PathBuf;

/// Arguments of `lamina render`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// A built-in scene name (see --list-scenes), a .toml scene, or a bare .obj/.gltf/.glb model.
    #[arg(long, default_value = "default")]
    scene: String,
    /// Time in seconds at which an animated built-in scene is rendered (files do not move).
    #[arg(long, default_value_t = 0.0, value_name = "T")]
    time: f32,
    /// Transparency technique: linked-list, precalc, depth-peeling, dual-depth-peeling,
    /// bucket-depth-peeling, weighted-blended or unsorted.
    #[arg(long, default_value = "linked-list", value_parser = crate::parse_technique)]
    technique: TechniqueKind,
    /// Most layers the peeling techniques peel.
    #[arg(long, default_value_t = 64, value_name = "N")]
    max_layers: u32,
    /// Output width in pixels.
    #[arg(long, default_value_t = 1280)]
    width: u32,
    /// Output height in pixels.
    #[arg(long, default_value_t = 800)]
    height: u32,
    /// Output PNG (8-bit sRGB).
    #[arg(short, long, default_value = "out.png")]
    output: PathBuf,
    /// Node pool size in fragments [default: 8 per pixel, within the adapter's binding limit].
    /// A frame that overflows it grows the pool (doubling, up to the limit) and renders again,
    /// unless --no-pool-growth is given.
    #[arg(long, value_name = "N")]
    pool_fragments: Option<u64>,
    /// Keep the node pool at its size: fragments that do not fit are blended order-independently behind the sorted ones by linked-list OIT (dropped by precalc), and reported.
    #[arg(long)]
    no_pool_growth: bool,
    /// Split linked-list's store and resolve into N horizontal screen strips, each with the
    /// whole pool (more are added automatically when a pool at its limit overflows).
    #[arg(long, default_value_t = 1, value_name = "N")]
    tiles: u32,
    /// How the linked-list store pass rejects hidden fragments.
    #[arg(long, value_enum, default_value_t = DepthTestArg::Auto)]
    depth_test: DepthTestArg,
    /// MSAA samples per pixel: 1, 2, 4 or 8, as the adapter supports (linked-list and unsorted).
    #[arg(long, default_value_t = 1, value_name = "N")]
    msaa: u32,
    /// How linked-list resolves under MSAA: per-sample (a shader per sample, hardware average)
    /// or per-pixel (one shader per pixel averages its samples).
    #[arg(long, value_enum, default_value_t = ResolveArg::PerSample)]
    resolve: ResolveArg,
    /// What a linked-list node covers under MSAA: per-fragment (a coverage mask; one node per
    /// covered pixel) or per-sample (one node per sample; intersections anti-aliased too).
    #[arg(long, value_enum, default_value_t = NodesArg::PerFragment)]
    msaa_nodes: NodesArg,
    /// How the linked-list and precalc resolves sort each pixel: insertion or block-merge (blocks
    /// of 8 sorted by a network, then merged; faster on deep pixels). The image is the same.
    #[arg(long, default_value = "insertion", value_parser = crate::parse_sort, value_name = "SORT")]
    sort: lamina::SortMethod,
    /// How linked-list's store pass takes nodes from the pool: atomic (one global atomicAdd per
    /// fragment), subgroup (one per subgroup; needs the SUBGROUP feature) or paged (per-pixel
    /// pages of 4 nodes). The image is the same.
    #[arg(long, default_value = "atomic", value_parser = parse_alloc, value_name = "ALLOC")]
    alloc: lamina::Alloc,
    /// Linked-list node layout: full (16 bytes: half-float colour, any blend mode) or compact
    /// (12 bytes: rgb9e5 colour, 8-bit alpha; `over` only, at most 2^24 - 1 nodes).
    #[arg(long, default_value = "full", value_parser = parse_node_layout, value_name = "LAYOUT")]
    nodes: lamina::NodeLayout,
    /// One-bounce indirect illumination: off, indirect (without indirect shadows) or shadowed
    /// (minus the light that shadow rays through the blocker grid find blocked) [default: the
    /// scene's own GI mode (a scene TOML's [gi] table, or a built-in GI scene's), else
    /// shadowed when the scene has lights, else off].
    #[arg(long, value_parser = GiMode::from_name, value_name = "MODE")]
    gi: Option<GiMode>,
    /// What to write (named --output-view because -o/--output is the PNG path): final, or a GI
    /// view on black: direct (direct light with shadows), indirect (the indirect light the mode
    /// adds: in mode shadowed, after the blocked light is subtracted), blocked (the indirect
    /// light subtracted; black in mode indirect) or grid (a heat map of the blocker triangles in
    /// the grid cells along each pixel's view ray); the GI views show opaque geometry only.
    #[arg(long, default_value = "final", value_parser = OutputView::from_name, value_name = "VIEW")]
    output_view: OutputView,
    /// The GI settings (each overrides the scene's [gi] table).
    #[command(flatten)]
    gi_flags: crate::gi_args::GiArgs,
    /// Print the built-in scenes and exit.
    #[arg(long)]
    list_scenes: bool,
    /// Write R2 instead of the GPU's image: the indirect light computed on the CPU with exact
    /// visibility on both legs (no RSM, no kernel), N samples per pixel (half cosine-weighted
    /// rays, half points on the surfaces, combined by the balance heuristic), 1 to 65536; with
    /// --output-view indirect only, to set beside the GPU's `--gi shadowed --output-view
    /// indirect`. Slow: seconds per 10⁵ pixels at 256 samples on a small scene; a progress
    /// bar on stderr counts the pixels done.
    #[arg(long, value_name = "N")]
    reference_samples: Option<u32>,
}

/// The GI settings of a render: the scene's own (or, without them, the defaults with mode
/// shadowed when the scene has lights and off when it has none), each overridden by its flag.
fn gi_settings(args: &RenderArgs, scene: &lamina_core::scene::Scene) -> Result<GiSettings> {
    args.gi_flags
        .apply(crate::gi_args::scene_default(scene), args.gi)
        .map_err(anyhow::Error::msg)
}

/// Parses `--alloc`.
pub(crate) fn parse_alloc(name: &str) -> Result<lamina::Alloc, String> {
    lamina::Alloc::parse(name).ok_or_else(|| {
        let names: Vec<&str> = lamina::Alloc::ALL.iter().map(|a| a.name()).collect();
        format!(
            "invalid value '{name}': expected one of {}",
            names.join(", ")
        )
    })
}

/// Parses `--nodes`.
pub(crate) fn parse_node_layout(name: &str) -> Result<lamina::NodeLayout, String> {
    lamina::NodeLayout::parse(name).ok_or_else(|| {
        let names: Vec<&str> = lamina::NodeLayout::ALL.iter().map(|l| l.name()).collect();
        format!(
            "invalid value '{name}': expected one of {}",
            names.join(", ")
        )
    })
}

/// `--resolve` values.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum ResolveArg {
    /// One shader invocation per sample; the hardware averages the samples.
    PerSample,
    /// One invocation per pixel composites every sample and averages them itself.
    PerPixel,
}

impl From<ResolveArg> for lamina::MsaaResolve {
    fn from(r: ResolveArg) -> Self {
        match r {
            ResolveArg::PerSample => lamina::MsaaResolve::PerSample,
            ResolveArg::PerPixel => lamina::MsaaResolve::PerPixel,
        }
    }
}

/// `--msaa-nodes` values.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum NodesArg {
    /// One node per fragment with its sample coverage mask.
    PerFragment,
    /// One node per covered sample, with that sample's depth.
    PerSample,
}

impl From<NodesArg> for lamina::MsaaNodes {
    fn from(n: NodesArg) -> Self {
        match n {
            NodesArg::PerFragment => lamina::MsaaNodes::PerFragment,
            NodesArg::PerSample => lamina::MsaaNodes::PerSample,
        }
    }
}

/// `--depth-test` values.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum DepthTestArg {
    /// Early where the adapter has SHADER_EARLY_DEPTH_TEST, else explicit.
    Auto,
    /// @early_depth_test(force): the hardware tests depth before the shader runs.
    Early,
    /// The shader compares against the opaque depth itself.
    Explicit,
}

impl From<DepthTestArg> for DepthTest {
    fn from(d: DepthTestArg) -> Self {
        match d {
            DepthTestArg::Auto => DepthTest::Auto,
            DepthTestArg::Early => DepthTest::Early,
            DepthTestArg::Explicit => DepthTest::Explicit,
        }
    }
}

/// Runs `lamina render`.
pub fn run(args: &RenderArgs, adapter: Option<&str>) -> Result<()> {
    if args.list_scenes {
        for (name, description) in BUILTIN_SCENES {
            println!("{name:<10} {description}");
        }
        return Ok(());
    }
    check_size_and_time(args)?;
    let scene = lamina_core::scene::resolve_at(&args.scene, args.time)
        .with_context(|| format!("loading scene '{}' at {} s", args.scene, args.time))?;
    if let Some(samples) = args.reference_samples {
        return write_reference(args, &scene, samples);
    }
    let ctx = lamina::gpu::Context::new(adapter)?;
    check_linked_list_flags(args)?;
    let gi = crate::gi_args::without_unsupported_default(
        args.gi.is_some(),
        &scene,
        &ctx,
        gi_settings(args, &scene)?,
    );
    if gi.mode == GiMode::Off && args.output_view != OutputView::Final {
        bail!(
            "--output-view {} shows GI light: it needs --gi indirect or shadowed",
            args.output_view
        );
    }
    let settings = settings(args, gi);
    let mut renderer = lamina::Renderer::new(&ctx, settings)?;
    let gpu_scene = renderer.upload(&ctx, &scene)?;
    let frame = render_until_fits(&ctx, &mut renderer, &gpu_scene, &scene.camera)?;
    lamina::image::write_png(&args.output, frame.width, frame.height, &frame.rgba8)?;
    describe(args, &ctx, &gi, &frame);
    Ok(())
}

/// `--reference-samples`: writes R2's indirect view of `scene` with `samples` per pixel.
fn write_reference(
    args: &RenderArgs,
    scene: &lamina_core::scene::Scene,
    samples: u32,
) -> Result<()> {
    if args.output_view != OutputView::Indirect {
        bail!(
            "--reference-samples writes R2's indirect light: it needs --output-view indirect (got {})",
            args.output_view
        );
    }
    if !(1..=65536).contains(&samples) {
        bail!("--reference-samples must be 1 to 65536 (got {samples})");
    }
    let start = std::time::Instant::now();
    eprintln!(
        "R2: {} × {} pixels, {samples} samples each, on the CPU…",
        args.width, args.height
    );
    let bar =
        crate::progress::progress_bar(u64::from(args.width) * u64::from(args.height), "pixels");
    let rgba = crate::reference_view::r2_view(scene, (args.width, args.height), samples, &|n| {
        bar.inc(n as u64)
    });
    bar.finish_and_clear();
    lamina::image::write_png(&args.output, args.width, args.height, &rgba)?;
    println!(
        "wrote {} (R2, {samples} samples per pixel, {:.1} s)",
        args.output.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Checks the frame size and `--time`.
fn check_size_and_time(args: &RenderArgs) -> Result<()> {
    if args.width == 0 || args.height == 0 {
        bail!(
            "--width and --height must be at least 1 (got {}×{})",
            args.width,
            args.height
        );
    }
    if !args.time.is_finite() {
        bail!(
            "--time must be a finite number of seconds (got {})",
            args.time
        );
    }
    Ok(())
}

/// Checks that `--alloc` and `--nodes` go with linked-list.
fn check_linked_list_flags(args: &RenderArgs) -> Result<()> {
    if args.alloc != lamina::Alloc::Atomic && args.technique != TechniqueKind::LinkedList {
        bail!(
            "--alloc {} applies to --technique linked-list only (got {})",
            args.alloc,
            args.technique
        );
    }
    if args.nodes != lamina::NodeLayout::Full16 && args.technique != TechniqueKind::LinkedList {
        bail!(
            "--nodes {} applies to --technique linked-list only (got {})",
            args.nodes,
            args.technique
        );
    }
    Ok(())
}

/// The library settings of a render with GI settings `gi`.
fn settings(args: &RenderArgs, gi: GiSettings) -> Settings {
    Settings {
        width: args.width,
        height: args.height,
        technique: args.technique,
        pool_fragments: args.pool_fragments,
        pool_growth: !args.no_pool_growth,
        tiles: args.tiles,
        pool_limit: None,
        depth_test: args.depth_test.into(),
        capture_lists: false,
        max_layers: args.max_layers,
        msaa: args.msaa,
        msaa_resolve: args.resolve.into(),
        msaa_nodes: args.msaa_nodes.into(),
        sort: args.sort,
        alloc: args.alloc,
        node_layout: args.nodes,
        gi,
        output: args.output_view,
    }
}

/// Renders a frame; a frame that overflowed grows the pool (or, at its limit, the tiles), or
/// the blocker grid's pool, and is rendered again, until one fits or nothing more can grow.
fn render_until_fits(
    ctx: &lamina::gpu::Context,
    renderer: &mut lamina::Renderer,
    gpu_scene: &lamina::GpuScene,
    camera: &lamina_core::scene::Camera,
) -> Result<lamina::FrameOutput> {
    let mut frame = renderer.render(ctx, gpu_scene, camera)?;
    for _ in 0..4 {
        if let Some(grown) = frame.gi_grid_grown_to {
            eprintln!(
                "the blocker grid's pool could not hold every cell overlap; grew it to {grown} and rendered again"
            );
            frame = renderer.render(ctx, gpu_scene, camera)?;
            continue;
        }
        match (frame.pool_grown_to, frame.tiles_grown_to) {
            (Some(grown), _) => eprintln!(
                "the node pool of {} fragments could not hold {}; grew it to {grown} and rendered again",
                frame.stats.capacity, frame.stats.fragments_dropped
            ),
            (None, Some(tiles)) => eprintln!(
                "the node pool is at its limit ({} fragments) and could not hold {}; split the frame into {tiles} tiles and rendered again",
                frame.stats.capacity, frame.stats.fragments_dropped
            ),
            (None, None) => break,
        }
        frame = renderer.render(ctx, gpu_scene, camera)?;
    }
    Ok(frame)
}

/// Prints what was rendered: the GI settings, the technique's counters, the time, and
/// warnings for dropped fragments.
fn describe(
    args: &RenderArgs,
    ctx: &lamina::gpu::Context,
    gi: &GiSettings,
    frame: &lamina::FrameOutput,
) {
    if gi.mode != GiMode::Off {
        eprintln!(
            "GI {}: RSM {}² per light, kernel {}×{}, dither {}×{}, {} rays, grid {}³, shadow filter {}×{}, view {}",
            gi.mode,
            gi.rsm_size,
            gi.kernel,
            gi.kernel,
            gi.dither,
            gi.dither,
            gi.rays,
            gi.grid,
            gi.shadow_filter,
            gi.shadow_filter,
            args.output_view
        );
    } else {
        eprintln!("GI off");
    }
    let s = frame.stats;
    let mut technique = args.technique.to_string();
    if args.technique == TechniqueKind::LinkedList && args.alloc != lamina::Alloc::Atomic {
        technique += &format!(" (--alloc {})", args.alloc);
    }
    if args.nodes != lamina::NodeLayout::Full16 {
        technique += &format!(" (--nodes {})", args.nodes);
    }
    let stored = if s.capacity > 0 {
        format!(
            "{} fragments stored of {} capacity ({} requested), {} overflowed (blended, not lost), {} dropped, {} pixels past the sort limit (merged), ",
            s.fragments_stored,
            s.capacity,
            s.fragments_requested,
            s.fragments_overflowed,
            s.fragments_lost(),
            s.pixels_over_limit
        )
    } else {
        String::new()
    };
    let gpu = frame
        .gpu_ms()
        .map(|ms| format!(", {ms:.2} ms timestamps"))
        .unwrap_or_default();
    eprintln!(
        "{}: {}×{} {} on {} ({:?}): {stored}max list {}, {:.1} MiB{gpu} → {}",
        args.scene,
        frame.width,
        frame.height,
        technique,
        ctx.info.name,
        ctx.info.backend,
        s.max_list_length,
        s.memory_bytes as f64 / (1024.0 * 1024.0),
        args.output.display()
    );
    if s.capacity > 0 && s.fragments_lost() > 0 {
        eprintln!(
            "warning: the node pool was full and {} fragments were dropped; this frame needs --pool-fragments {}",
            s.fragments_lost(),
            s.fragments_requested
        );
    } else if s.fragments_overflowed > 0 {
        eprintln!(
            "note: the node pool was full; {} fragments were blended order-independently behind the sorted ones (docs/linked-list-oit.md); this frame needs --pool-fragments {} to be exact",
            s.fragments_overflowed, s.fragments_requested
        );
    }
    if s.pixels_over_limit > 0
        && matches!(
            args.technique,
            TechniqueKind::LinkedList | TechniqueKind::Precalc
        )
    {
        eprintln!(
            "note: {} pixels had more fragments than the resolve sorts; their nearest {} are exact and the rest merged (docs/linked-list-oit.md)",
            s.pixels_over_limit,
            lamina::oit::linked_list::MAX_SORTED
        );
    } else if s.pixels_over_limit > 0 {
        eprintln!(
            "warning: {} pixels exceeded {technique}'s per-pixel limit and lost fragments (see docs/peers.md)",
            s.pixels_over_limit
        );
    }
}
