//! R1, the exact reference a GI frame is measured against (used by the GI tests and by
//! `lamina bench --gi`): the CPU RSM of each light with the projections this renderer uses,
//! the CPU G-buffer, and the one-bounce light of every kernel texel with exact (BVH) or no
//! visibility, from `lamina_core::reference::indirect`. A point light's six cube faces are six
//! maps, as on the GPU.

use crate::gi::rsm::rsm_views;
use crate::GpuScene;
use lamina_core::gi::GiSettings;
use lamina_core::reference::indirect::{blocker_bvh, cpu_receivers, cpu_rsm, indirect, Visibility};
use lamina_core::scene::{Camera, Scene};

/// The `indirect` view R1 expects for `scene` (uploaded as `gpu_scene`, which fixes the RSM
/// projections) seen from `camera` at `width × height`: linear RGB per pixel, top row first.
/// `exact` counts only the VPLs a blocker triangle does not hide (mode `shadowed`); otherwise
/// every kernel texel (mode `indirect`).
pub fn r1_indirect(
    scene: &Scene,
    gpu_scene: &GpuScene,
    camera: &Camera,
    width: u32,
    height: u32,
    settings: &GiSettings,
    exact: bool,
) -> Vec<[f32; 3]> {
    let rsms: Vec<_> = rsm_views(gpu_scene, settings.rsm_size)
        .iter()
        .filter_map(|view| {
            Some(cpu_rsm(
                scene,
                view.projection.as_ref()?,
                scene.lights.get(view.light)?,
                settings.rsm_size,
            ))
        })
        .collect();
    let receivers = cpu_receivers(scene, camera, width, height);
    if exact {
        let bvh = blocker_bvh(scene);
        indirect(&receivers, &rsms, settings, Visibility::Exact(&bvh))
    } else {
        indirect(&receivers, &rsms, settings, Visibility::Unshadowed)
    }
}
