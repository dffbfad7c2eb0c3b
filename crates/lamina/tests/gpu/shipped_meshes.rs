//! The shipped benchmark meshes (`assets/*.glb`, built-in scenes `bunny` and `dragon`) rasterise
//! to the same fragments as the OBJs they were packed from, at the README's bench size.

use crate::common;

use common::{context, settings};
use lamina::Renderer;
use lamina_core::scene::{AlphaMode, Scene};
use std::path::PathBuf;

/// Where the source OBJs are: `LAMINA_ASSETS`, else `../shared/assets` beside the workspace.
fn source_folder() -> PathBuf {
    std::env::var_os("LAMINA_ASSETS").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets"),
        PathBuf::from,
    )
}

/// Linked-list fragments of `scene` with every mesh made transparent as the bench does to a bare
/// model (alpha 0.5, the material's sidedness kept), at 640 × 400.
fn fragments(scene: &Scene) -> u64 {
    let mut scene = scene.clone();
    for mesh in &mut scene.meshes {
        mesh.material.base_color = [0.8, 0.8, 0.8, 0.5];
        mesh.material.alpha_mode = AlphaMode::Blend;
    }
    let ctx = context();
    let mut renderer = Renderer::new(&ctx, settings(640, 400)).expect("renderer");
    let gpu_scene = renderer.upload(&ctx, &scene).expect("upload");
    let frame = renderer
        .render(&ctx, &gpu_scene, &scene.camera)
        .expect("render");
    assert_eq!(frame.stats.fragments_dropped, 0);
    frame.stats.fragments_stored
}

/// Measured on lavapipe: bunny 66,631 fragments, dragon 72,226, each the same from the GLB and
/// from the OBJ. Where the OBJs are not at hand only the GLBs render (and say so).
#[test]
fn the_shipped_meshes_store_the_objs_fragments() {
    let folder = source_folder();
    for name in ["bunny", "dragon"] {
        let shipped = lamina_core::scene::procedural::builtin(name).expect("shipped");
        let obj = folder.join(format!("{name}.obj"));
        let shipped_fragments = fragments(&shipped);
        assert!(shipped_fragments > 10_000, "{name}: {shipped_fragments}");
        if !obj.exists() {
            eprintln!(
                "{name}: {shipped_fragments} fragments; {} is not here (set LAMINA_ASSETS): not compared",
                obj.display()
            );
            continue;
        }
        let source = lamina_core::scene::load(&obj).expect("OBJ");
        let source_fragments = fragments(&source);
        eprintln!("{name}: GLB {shipped_fragments} fragments, OBJ {source_fragments}");
        assert_eq!(shipped_fragments, source_fragments, "{name}");
    }
}
