//! The `lamina` command: render scenes with exact order-independent transparency, and report
//! what the GPU adapters can do.

mod bench;
mod errors;
mod gi_args;
mod info;
mod progress;
mod reference_view;
mod render;
mod scene_report;
mod view;

use clap::{Parser, Subcommand};

/// Lamina: per-pixel linked lists on the GPU for exact order-independent transparency.
///
/// Set RUST_LOG (e.g. RUST_LOG=wgpu_hal=warn) for driver diagnostics.
#[derive(Parser, Debug)]
#[command(name = "lamina", version, about, long_about = None)]
struct Cli {
    /// Use the adapter whose name contains this text (case-insensitive); overrides $LAMINA_ADAPTER.
    #[arg(long, global = true, value_name = "NAME")]
    adapter: Option<String>,

    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene to a PNG.
    Render(render::RenderArgs),
    /// Measure every technique on the same scenes: times, fragments, memory, error against
    /// linked-list; prints tables, writes JSON, a chart and heat maps.
    Bench(bench::BenchArgs),
    /// Open an interactive window on a scene: orbit/fly camera, a settings panel, live
    /// statistics. Needs a display (X11 or Wayland); without one, use `render`.
    View(view::ViewArgs),
    /// List adapters, the features and limits Lamina uses, and the techniques each supports;
    /// with --scene, what a scene file gave Lamina and what it ignored.
    Info(InfoArgs),
}

#[derive(clap::Args, Debug)]
struct InfoArgs {
    /// Instead of the adapters: load this scene (a built-in name or a .obj/.gltf/.glb/.toml
    /// file) and print its meshes, materials, lights and camera, and every loader warning
    /// about what the file asks for that Lamina does not do.
    #[arg(long, value_name = "NAME|FILE")]
    scene: Option<String>,
}

/// Parses a `--technique` value by its command-line name.
pub(crate) fn parse_technique(name: &str) -> Result<lamina::TechniqueKind, String> {
    lamina::TechniqueKind::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = lamina::TechniqueKind::ALL
            .iter()
            .map(|t| t.name())
            .collect();
        format!(
            "invalid value '{name}': expected one of {}",
            names.join(", ")
        )
    })
}

/// Parses a `--sort` value by its command-line name.
pub(crate) fn parse_sort(name: &str) -> Result<lamina::SortMethod, String> {
    lamina::SortMethod::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = lamina::SortMethod::ALL.iter().map(|s| s.name()).collect();
        format!(
            "invalid value '{name}': expected one of {}",
            names.join(", ")
        )
    })
}

fn main() -> std::process::ExitCode {
    env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or("warn,wgpu_hal=off"),
    )
    .init();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render::run(&args, cli.adapter.as_deref()),
        Command::Bench(args) => bench::run(&args, cli.adapter.as_deref()),
        Command::View(args) => view::run(&args, cli.adapter.as_deref()),
        Command::Info(InfoArgs { scene: Some(spec) }) => scene_report::run(&spec),
        Command::Info(InfoArgs { scene: None }) => info::run(cli.adapter.as_deref()),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if let Some(flag) = e
                .downcast_ref::<lamina::Error>()
                .and_then(errors::flag_hint)
            {
                eprintln!("  (set by {flag})");
            }
            std::process::ExitCode::FAILURE
        }
    }
}
