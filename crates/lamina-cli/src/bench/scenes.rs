//! The scenes a run measures: loaded from `--scene` and made transparent where needed, or the
//! quad stacks of `--sweep layers`.

use super::args::{BenchArgs, Sweep};
use anyhow::{Context as _, Result};
use lamina_core::scene::procedural::{quad_stack, random_quad_layers};
use lamina_core::scene::{AlphaMode, Scene};
use std::path::Path;

/// The seed of the sweep's quad colours and alphas.
const SWEEP_SEED: u64 = 0x1a41_2a00_5eed_0001;

/// Colours given to meshes of a scene that had no transparent mesh (linear RGB).
const PALETTE: [[f32; 3]; 6] = [
    [0.90, 0.45, 0.20],
    [0.20, 0.55, 0.90],
    [0.30, 0.80, 0.40],
    [0.85, 0.30, 0.60],
    [0.95, 0.80, 0.25],
    [0.45, 0.35, 0.85],
];

/// A scene ready to measure.
pub struct PreparedScene {
    /// Short name for tables and file names.
    pub label: String,
    /// The `--scene` argument, or `sweep:layers=N`.
    pub source: String,
    /// Layer count of a sweep scene.
    pub layers: Option<u32>,
    /// True when the bench made every mesh transparent.
    pub made_transparent: bool,
    /// The scene itself.
    pub scene: Scene,
}

/// The layer counts of a sweep: powers of two up to `max` (and `max`), or 1, S, 2S, ... ≤ max.
fn sweep_layers(max: u32, step: Option<u32>) -> Vec<u32> {
    let mut out = vec![1];
    match step {
        Some(s) => out.extend(
            (1..)
                .map(|k| k * s)
                .take_while(|&n| n <= max)
                .filter(|&n| n > 1),
        ),
        None => out.extend((1..32).map(|k| 1u32 << k).take_while(|&n| n <= max)),
    }
    if out.last() != Some(&max) {
        out.push(max);
    }
    out
}

/// Makes every mesh of a scene without transparent meshes transparent: alpha 0.5, a colour
/// per mesh from [`PALETTE`]. Returns whether it changed anything.
fn make_transparent(scene: &mut Scene) -> bool {
    if scene.meshes.iter().any(|m| m.is_transparent()) {
        return false;
    }
    for (i, mesh) in scene.meshes.iter_mut().enumerate() {
        let [r, g, b] = PALETTE[i % PALETTE.len()];
        mesh.material.base_color = [r, g, b, 0.5];
        mesh.material.alpha_mode = AlphaMode::Blend;
    }
    !scene.meshes.is_empty()
}

/// A short scene name: a built-in name as is, a file by its stem.
pub fn scene_label(spec: &str) -> String {
    let path = Path::new(spec);
    if spec.contains('.') || spec.contains('/') || spec.contains('\\') {
        if let Some(stem) = path.file_stem().and_then(|s| s.to_str()) {
            return stem.to_owned();
        }
    }
    spec.to_owned()
}

/// Loads (or builds) the scenes to measure.
pub fn prepare_scenes(args: &BenchArgs) -> Result<Vec<PreparedScene>> {
    if args.sweep == Some(Sweep::Layers) {
        return Ok(sweep_layers(args.sweep_max, args.sweep_step)
            .into_iter()
            .map(|n| PreparedScene {
                label: format!("N={n}"),
                source: format!("sweep:layers={n}"),
                layers: Some(n),
                made_transparent: false,
                scene: quad_stack(&random_quad_layers(n as usize, SWEEP_SEED)),
            })
            .collect());
    }
    scene_specs(args, "default")
        .iter()
        .map(|spec| {
            let mut scene = load_scene(spec)?;
            let made_transparent = make_transparent(&mut scene);
            if made_transparent {
                eprintln!(
                    "note: {spec} has no transparent mesh; benchmarking it with every mesh transparent (alpha 0.5, one colour per mesh)"
                );
            }
            Ok(PreparedScene {
                label: scene_label(spec),
                source: spec.clone(),
                layers: None,
                made_transparent,
                scene,
            })
        })
        .collect()
}

/// The `--scene` arguments, or `default` when there are none.
pub fn scene_specs(args: &BenchArgs, default: &str) -> Vec<String> {
    if args.scenes.is_empty() {
        vec![default.into()]
    } else {
        args.scenes.clone()
    }
}

/// Loads the scene `spec` names, as `lamina render` does.
pub fn load_scene(spec: &str) -> Result<Scene> {
    lamina_core::scene::resolve(spec).with_context(|| format!("loading scene '{spec}'"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweep_counts() {
        assert_eq!(sweep_layers(64, None), vec![1, 2, 4, 8, 16, 32, 64]);
        assert_eq!(sweep_layers(5, None), vec![1, 2, 4, 5]);
        assert_eq!(sweep_layers(1, None), vec![1]);
        assert_eq!(sweep_layers(4, Some(1)), vec![1, 2, 3, 4]);
        assert_eq!(sweep_layers(20, Some(8)), vec![1, 8, 16, 20]);
    }

    #[test]
    fn opaque_scenes_become_transparent_and_transparent_ones_stay() {
        let mut scene = lamina_core::scene::framed(vec![lamina_core::scene::procedural::quad(
            [0.0; 3],
            1.0,
            lamina_core::scene::Material::default(),
        )]);
        assert!(make_transparent(&mut scene));
        assert!(scene.meshes.iter().all(|m| m.is_transparent()));
        assert_eq!(scene.meshes[0].material.base_color[3], 0.5);
        assert!(!make_transparent(&mut scene));
    }

    #[test]
    fn labels() {
        assert_eq!(scene_label("teapot"), "teapot");
        assert_eq!(scene_label("/work/shared/assets/dragon.obj"), "dragon");
    }
}
