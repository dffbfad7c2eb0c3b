//! The scene at an animation time: animated built-ins are rebuilt for it, everything else is
//! loaded once.

use anyhow::Result;
use lamina_core::scene::Scene;

/// The scene `spec` at animation time `time`: built-in animated scenes are rebuilt for the
/// time, everything else is loaded as `lamina render` loads it.
pub fn scene_at(spec: &str, time: f32) -> Result<Scene> {
    Ok(lamina_core::scene::resolve_at(spec, time)?)
}

/// Whether `spec` names an animated built-in scene.
pub fn is_animated(spec: &str) -> bool {
    lamina_core::scene::procedural::is_animated(spec)
}
