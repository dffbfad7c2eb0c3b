//! What the CLI adds to the library's errors: the flag that sets the setting at fault.

use lamina::{Error, Setting};

/// The command-line flag behind the setting an [`Error::InvalidSetting`] names, if any.
pub fn flag_hint(error: &Error) -> Option<&'static str> {
    let Error::InvalidSetting { setting, .. } = error else {
        return None;
    };
    Some(match setting {
        Setting::Technique => "--technique",
        Setting::PoolFragments => "--pool-fragments",
        Setting::Tiles => "--tiles",
        Setting::DepthTest => "--depth-test",
        Setting::MaxLayers => "--max-layers",
        Setting::Msaa => "--msaa",
        Setting::Alloc => "--alloc",
        Setting::NodeLayout => "--nodes",
        Setting::Gi => {
            "--gi, --kernel, --dither, --rays, --grid, --blocker-budget, --shadow-filter"
        }
        Setting::RsmSize => "--rsm-size",
        Setting::OutputView => "--output-view",
        Setting::Soak => "--soak",
        _ => return None,
    })
}

/// Missing capabilities as one line, for tables.
pub fn missing_text(missing: &[lamina::gpu::requirements::Missing]) -> String {
    let parts: Vec<String> = missing.iter().map(ToString::to_string).collect();
    parts.join("; ")
}
