//! R1, the exact reference a GI frame is measured against (used by the GI tests and by
//! `lamina bench --gi`): the CPU RSM of each light with the projections this renderer uses,
//! the CPU G-buffer, and the one-bounce light of every kernel texel with exact (BVH) or no
//! visibility, from `lamina_core::reference::indirect`. A point light's six cube faces are six
//! maps, as on the GPU.

use crate::gi::rsm::rsm_views;
use crate::GpuScene;
use lamina_core::gi::GiSettings;
use lamina_core::reference::indirect::{
    blocker_bvh, cpu_receivers, cpu_rsm, indirect, RsmImage, Visibility,
};
use lamina_core::scene::{Camera, Scene};

/// The CPU RSM of every view of `scene`'s lights at `size²`, with the projections the GPU
/// uses for `gpu_scene` (a point light's six cube faces are six maps), in RSM layer order.
pub fn cpu_rsms(scene: &Scene, gpu_scene: &GpuScene, size: u32) -> Vec<RsmImage> {
    rsm_views(gpu_scene, size)
        .iter()
        .filter_map(|view| {
            Some(cpu_rsm(
                scene,
                view.projection.as_ref()?,
                scene.lights.get(view.light)?,
                size,
            ))
        })
        .collect()
}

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
    let rsms = cpu_rsms(scene, gpu_scene, settings.rsm_size);
    let receivers = cpu_receivers(scene, camera, width, height);
    if exact {
        let bvh = blocker_bvh(scene);
        indirect(&receivers, &rsms, settings, Visibility::Exact(&bvh))
    } else {
        indirect(&receivers, &rsms, settings, Visibility::Unshadowed)
    }
}
