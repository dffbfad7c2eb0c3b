//! The `lamina` command: render scenes with exact order-independent transparency, and report
//! what the GPU adapters can do.

mod bench;
mod errors;
mod gi_args;
mod info;
mod render;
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
    /// List adapters, the features and limits Lamina uses, and the techniques each supports.
    Info,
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
        Command::Info => info::run(cli.adapter.as_deref()),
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
