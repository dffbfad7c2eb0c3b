//! R2's image: the indirect light of a frame computed on the CPU by
//! [`lamina_core::reference::one_bounce`] (one bounce with exact visibility on both legs, no RSM
//! and no kernel), for the GI bench's quality column and `lamina render --reference-samples`.

use lamina_core::reference::one_bounce::{one_bounce_image, Estimator, OneBounceSettings};
use lamina_core::scene::Scene;

/// R2's `indirect` view of `scene` from its camera at `width × height` (sRGB8 RGBA), with
/// `samples` area samples per pixel.
pub fn r2_view(scene: &Scene, (width, height): (u32, u32), samples: u32) -> Vec<u8> {
    let estimates = one_bounce_image(
        scene,
        &scene.camera,
        width,
        height,
        &OneBounceSettings {
            samples,
            estimator: Estimator::Area,
            seed: 1,
        },
    );
    let linear: Vec<[f32; 3]> = estimates.iter().map(|e| e.radiance).collect();
    lamina_core::color::linear_rgb_to_srgb8_image(&linear)
}
