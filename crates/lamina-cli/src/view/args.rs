//! The arguments of `lamina view` and the checks on them made before any window opens.

use anyhow::{bail, Result};
use clap::Args;
use lamina::TechniqueKind;
use std::path::PathBuf;

/// What `lamina view` says when there is no window system to open a window on.
pub const NO_DISPLAY: &str = "`lamina view` needs a display (X11 or Wayland) and found none \
(DISPLAY and WAYLAND_DISPLAY are unset or unusable); use `lamina render` to render the scene \
to a PNG instead, or run the viewer under a virtual display: `xvfb-run lamina view ...`";

/// Arguments of `lamina view`.
#[derive(Args, Debug)]
pub struct ViewArgs {
    /// A built-in scene name (see `lamina render --list-scenes`), a .toml scene, or a bare
    /// .obj/.gltf/.glb model.
    #[arg(long, default_value = "default")]
    pub scene: String,
    /// Transparency technique to start with (the panel switches it).
    #[arg(long, default_value = "linked-list", value_parser = crate::parse_technique)]
    pub technique: TechniqueKind,
    /// Window width in pixels.
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    /// Window height in pixels.
    #[arg(long, default_value_t = 800)]
    pub height: u32,
    /// MSAA samples per pixel to start with.
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub msaa: u32,
    /// One-bounce indirect illumination to start with: off, indirect or shadowed [default: the
    /// scene's own GI settings, else shadowed when the scene has lights, else off, as `lamina
    /// render`].
    #[arg(long, value_name = "MODE", value_parser = lamina_core::gi::GiMode::from_name)]
    pub gi: Option<lamina_core::gi::GiMode>,
    /// Animation time to start at, in seconds.
    #[arg(long, default_value_t = 0.0, value_name = "SECONDS")]
    pub time: f32,
    /// Node pool size in fragments [default: 8 per pixel, within the adapter's binding limit].
    /// A frame that overflows it grows the pool a few frames later, without waiting for the
    /// GPU (the overflow is blended meanwhile, nothing is lost), unless --no-pool-growth.
    #[arg(long, value_name = "N")]
    pub pool_fragments: Option<u64>,
    /// Keep the node pool at its size (the panel's "grow the pool on overflow").
    #[arg(long)]
    pub no_pool_growth: bool,
    /// Start with the animation paused (Space toggles).
    #[arg(long)]
    pub paused: bool,
    /// Start without vsync (V toggles).
    #[arg(long)]
    pub no_vsync: bool,
    /// Tour the scene: the camera goes round a loop by itself, a leg every 4 s of the
    /// animation clock (Space pauses it); `glass` has a tour of its own, other scenes turn
    /// about their camera's target. The mouse and keys do not steer while touring.
    #[arg(long)]
    pub tour: bool,
    /// Exit after N frames (for scripts and tests); animation then advances 1/30 s per frame.
    #[arg(long, value_name = "N")]
    pub frames: Option<u64>,
    /// Save the last frame's image (the 3D view, without the panel) to this PNG on exit.
    #[arg(long, value_name = "PNG")]
    pub screenshot: Option<PathBuf>,
    /// Save the whole window (the 3D view and the panel) to this PNG on exit, where the surface
    /// allows copies from it.
    #[arg(long, value_name = "PNG")]
    pub window_screenshot: Option<PathBuf>,
    /// Test script: resize the window to WxH and back during each cycle.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub test_resize: Option<(u32, u32)>,
    /// Test script: switch to this technique and back during each cycle.
    #[arg(long, value_name = "NAME", value_parser = crate::parse_technique)]
    pub test_technique: Option<TechniqueKind>,
    /// Test script: how many resize/technique cycles to run; the resident memory is printed
    /// after each (`view: rss after cycle K: X MiB`).
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub test_cycles: u32,
}

/// Parses `WxH`.
fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, got '{text}'"))?;
    let parse = |s: &str| {
        s.trim()
            .parse::<u32>()
            .ok()
            .filter(|&n| n > 0)
            .ok_or_else(|| format!("expected a positive whole number, got '{s}' in '{text}'"))
    };
    Ok((parse(w)?, parse(h)?))
}

/// Checks the sizes, `--frames` and `--time`, and that there is a display to open a window on.
pub fn check(args: &ViewArgs) -> Result<()> {
    if args.width == 0 || args.height == 0 {
        bail!(
            "--width and --height must be at least 1 (got {}×{})",
            args.width,
            args.height
        );
    }
    if args.frames == Some(0) {
        bail!("--frames must be at least 1");
    }
    if args.pool_fragments == Some(0) {
        bail!("--pool-fragments must be at least 1");
    }
    if !args.time.is_finite() {
        bail!("--time must be a finite number of seconds");
    }
    if cfg!(all(unix, not(target_os = "macos")))
        && std::env::var_os("DISPLAY").is_none_or(|d| d.is_empty())
        && std::env::var_os("WAYLAND_DISPLAY").is_none_or(|d| d.is_empty())
    {
        bail!("{NO_DISPLAY}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_bad_ones_say_why() {
        assert_eq!(parse_size("96x64"), Ok((96, 64)));
        assert_eq!(parse_size("7X5"), Ok((7, 5)));
        for bad in ["96", "0x4", "ax4", "4x", "-1x3"] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
    }
}
