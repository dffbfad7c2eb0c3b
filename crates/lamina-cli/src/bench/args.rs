//! The arguments of `lamina bench` and the checks on them that need no GPU.

use super::gi;
use anyhow::{bail, Result};
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};

/// Arguments of `lamina bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// A scene to measure; repeat for several. A built-in name (see `lamina render
    /// --list-scenes`), a .toml scene or a bare .obj/.gltf/.glb model. A scene with no
    /// transparent mesh is made transparent (alpha 0.5) [default: default].
    #[arg(long = "scene", value_name = "NAME|FILE", conflicts_with = "sweep")]
    pub scenes: Vec<String>,
    /// `all`, or a comma-separated list of linked-list, precalc, depth-peeling,
    /// dual-depth-peeling, bucket-depth-peeling, weighted-blended, unsorted.
    #[arg(long, default_value = "all", value_name = "all|A,B,...")]
    pub techniques: String,
    /// Frame width in pixels.
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    /// Frame height in pixels.
    #[arg(long, default_value_t = 800)]
    pub height: u32,
    /// Timed frames per scene and technique.
    #[arg(long, default_value_t = 60)]
    pub frames: u32,
    /// Untimed frames before the timed ones.
    #[arg(long, default_value_t = 10)]
    pub warmup: u32,
    /// MSAA samples per pixel: 1, 2, 4 or 8, as the adapter supports. Techniques without MSAA
    /// (all but linked-list and unsorted, for now) become `unsupported` rows.
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub msaa: u32,
    /// Most layers the peeling techniques peel.
    #[arg(long, default_value_t = 64, value_name = "N")]
    pub max_layers: u32,
    /// Node pool size in fragments for every technique that has one [default: sized to each
    /// scene by a first linked-list frame].
    #[arg(long, value_name = "N")]
    pub pool_fragments: Option<u64>,
    /// Write the results as JSON to this file.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Draw a chart PNG: grouped bars of median ms per technique per scene, or with `--sweep`
    /// a line per technique against the layer count.
    #[arg(long, value_name = "FILE.png")]
    pub chart: Option<PathBuf>,
    /// Write each scene's depth-complexity heat map (fragments per pixel, from the linked-list
    /// lists): to this .png for one scene (`FILE-<scene>.png` for several), else into this
    /// directory as `heatmap-<scene>.png`.
    #[arg(long, value_name = "FILE.png|DIR")]
    pub heatmap: Option<PathBuf>,
    /// How linked-list and precalc sort each pixel: insertion, block-merge, or all (a row per
    /// sort, labelled `linked-list (insertion)` and so on, and a resolve-time table).
    #[arg(long, default_value = "insertion", value_name = "SORT|all")]
    pub sort: String,
    /// Linked-list's node allocation: atomic, subgroup, paged, a comma-separated list, or all.
    /// The `linked-list` rows always use atomic; each other allocation named adds a linked-list
    /// run and a row to the allocation table (store-pass time, fragments stored per second).
    #[arg(long, default_value = "atomic", value_name = "ALLOC|all")]
    pub alloc: String,
    /// Instead of --scene, measure stacks of N screen-covering transparent quads for
    /// N = 1, 2, 4, ... up to --sweep-max.
    #[arg(long, value_enum, value_name = "KIND")]
    pub sweep: Option<Sweep>,
    /// Largest layer count of the sweep.
    #[arg(long, default_value_t = 64, value_name = "N")]
    pub sweep_max: u32,
    /// Sweep N = 1, S, 2S, 3S, ... instead of powers of two (1 measures every N).
    #[arg(long, value_name = "S")]
    pub sweep_step: Option<u32>,
    /// Instead of timing: render N frames of the first --scene, changing size every 100 frames
    /// (--width×--height, ¾ of it, then ½ of the width) and cycling the techniques and MSAA
    /// (1, then --msaa or 4); prints host RSS and GPU allocations at each cycle and the end.
    #[arg(long, value_name = "N", conflicts_with = "sweep")]
    pub soak: Option<u64>,
    /// Instead of the transparency comparison: time each indirect illumination pass (gbuffer,
    /// rsm, grid, gather, shadow, upsample) against the rest of the frame, in this mode
    /// (indirect or shadowed), with the local and the pyramid gather (or the one --gather
    /// names), and measure the indirect light's RMSE against R2, the CPU one-bounce reference
    /// with exact visibility, for the base GI settings or each value of --gi-sweep. Scenes are used
    /// as they are (not made transparent) [default scene: cornell]; --json and --chart
    /// (quality against cost) apply.
    #[arg(long, value_parser = lamina_core::gi::GiMode::from_name, value_name = "MODE", conflicts_with_all = ["sweep", "soak"])]
    pub gi: Option<lamina_core::gi::GiMode>,
    /// With --gi: one GI setting and its values, e.g. kernel=16,32,80 (rsm-size, kernel,
    /// dither, rays, grid, blocker-budget, gather-divisor, shadow-divisor, shadow-filter, or
    /// transparent-light, shared-rays or importance-rays, 0 or 1); every other setting stays at
    /// its base value.
    #[arg(long, value_parser = gi::parse_sweep, value_name = "NAME=V1,V2,...", requires = "gi")]
    pub gi_sweep: Option<gi::GiSweep>,
    /// With --gi: the quality runs render the timed frame size and compare it with R2 (one
    /// bounce with exact visibility on both legs, no RSM and no kernel, computed on the CPU) at
    /// a W×H lattice of its pixels, spread evenly over the frame; at most the frame size.
    #[arg(long, value_parser = gi::parse_size, default_value = "96x60", value_name = "WxH")]
    pub gi_quality_size: (u32, u32),
    /// With --gi: R2's samples per pixel (half cosine-weighted rays, half area samples), 1 to
    /// 65536; the table says the noise they leave (on Cornell about 5.6 sRGB8 steps RMS at
    /// 256, 1.4 at 4096).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=65536), default_value = "4096", value_name = "N")]
    pub gi_reference_samples: u32,
    #[command(flatten)]
    pub gi_flags: crate::gi_args::GiArgs,
}

/// What `--sweep` varies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Sweep {
    /// The number of screen-covering transparent quads.
    Layers,
}

/// Whether `path` names a PNG file (by its extension).
pub fn is_png(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
}

/// Fails when the directory a file would be written into does not exist.
fn check_parent(flag: &str, path: &Path) -> Result<()> {
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty());
    if let Some(dir) = parent {
        if !dir.is_dir() {
            bail!(
                "{flag} {}: the directory {} does not exist",
                path.display(),
                dir.display()
            );
        }
    }
    Ok(())
}

/// Checks the arguments that need no GPU.
pub fn validate(args: &BenchArgs) -> Result<()> {
    if args.msaa == 0 {
        bail!("--msaa must be at least 1 (1: no multisampling)");
    }
    if args.width == 0 || args.height == 0 {
        bail!(
            "--width and --height must be at least 1 (got {}×{})",
            args.width,
            args.height
        );
    }
    if args.frames == 0 {
        bail!("--frames must be at least 1");
    }
    if args.max_layers == 0 {
        bail!("--max-layers must be at least 1");
    }
    if args.pool_fragments == Some(0) {
        bail!("--pool-fragments 0: the node pool needs at least one fragment");
    }
    if args.sweep.is_some() {
        if args.sweep_max == 0 {
            bail!("--sweep-max must be at least 1");
        }
        if args.sweep_step == Some(0) {
            bail!("--sweep-step must be at least 1");
        }
    } else if args.sweep_step.is_some() {
        bail!("--sweep-step needs --sweep layers");
    }
    if let Some(p) = &args.json {
        check_parent("--json", p)?;
    }
    if let Some(p) = &args.chart {
        if !is_png(p) {
            bail!(
                "--chart {}: the chart is a PNG; name a .png file",
                p.display()
            );
        }
        check_parent("--chart", p)?;
    }
    if let Some(p) = &args.heatmap {
        if is_png(p) {
            check_parent("--heatmap", p)?;
        } else if p.exists() && !p.is_dir() {
            bail!(
                "--heatmap {}: not a directory (name a .png file or a directory)",
                p.display()
            );
        }
    }
    Ok(())
}
