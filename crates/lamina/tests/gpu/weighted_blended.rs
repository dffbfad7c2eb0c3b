//! Weighted blended OIT against the closed form of McGuire & Bavoil (JCGT 2013): the depth
//! weight of their equation (10), the weighted average and the revealage composite, written out
//! here independently of the shader, per pixel (the weight takes the eye distance, which grows
//! towards the corners of a screen-covering quad).

use crate::common;

use common::{assert_close, context, encode, render, settings, view_ray};
use lamina::{Settings, TechniqueKind};
use lamina_core::metrics::compare_rgba8;
use lamina_core::scene::procedural::{self, QuadLayer};

/// McGuire & Bavoil's equation (10): `w(z, α) = α · clamp(10 / (1e-5 + (|z|/5)² + (|z|/200)⁶),
/// 1e-2, 3e3)`, with `z` the distance from the eye.
fn eq10(z: f32, alpha: f32) -> f32 {
    let z = f64::from(z.abs());
    let d = 1e-5 + (z / 5.0).powi(2) + (z / 200.0).powi(6);
    (f64::from(alpha) * (10.0 / d).clamp(1e-2, 3e3)) as f32
}

/// The weighted blended composite of `layers` (straight-alpha colour, alpha, eye distance) over
/// `behind` with weight `weight(distance, α)`: accumulate `Σ w·α·c` and `Σ w·α`, revealage
/// `r = Π(1 − α)`, then `(Σ w·α·c / Σ w·α) · (1 − r) + r · behind`.
fn wboit(
    layers: &[([f32; 3], f32, f32)],
    behind: [f32; 3],
    weight: impl Fn(f32, f32) -> f32,
) -> [f32; 3] {
    let mut accum = [0.0f64; 3];
    let mut accum_alpha = 0.0f64;
    let mut revealage = 1.0f64;
    for &(c, alpha, distance) in layers {
        let w = f64::from(weight(distance, alpha));
        let a = f64::from(alpha);
        for (s, &ck) in accum.iter_mut().zip(&c) {
            *s += w * a * f64::from(ck);
        }
        accum_alpha += w * a;
        revealage *= 1.0 - a;
    }
    std::array::from_fn(|k| {
        (accum[k] / accum_alpha * (1.0 - revealage) + revealage * f64::from(behind[k])) as f32
    })
}

#[test]
fn weighted_blended_weights_layers_by_equation_10() {
    let ctx = context();
    let (w, h) = (32, 24);
    // Two screen-covering unlit quads of different colours and alphas, 2 and 10 deep: eq. (10)
    // weighs the near one 25 times as much per unit alpha (62.5 against 2.5 on the axis), and
    // its α factor weighs the opaque far one 3.2 times as much again (α² in Σ w·α·c), so the two
    // layers end up with comparable weights (2.5 against 2.0 on the axis).
    let near = QuadLayer {
        z: -2.0,
        color: [0.9, 0.3, 0.1],
        alpha: 0.25,
    };
    let far = QuadLayer {
        z: -10.0,
        color: [0.1, 0.4, 0.9],
        alpha: 0.8,
    };
    // Drawn far first, so that an unsorted "over" would also differ from the expectation.
    let scene = procedural::quad_stack(&[far, near]);
    let fov = scene.camera.fov_y_degrees;
    let image = |weight: &dyn Fn(f32, f32) -> f32| -> Vec<u8> {
        let mut linear = Vec::with_capacity((w * h) as usize);
        for py in 0..h {
            for px in 0..w {
                let r = view_ray(fov, w, h, px, py);
                let len = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
                let layers: Vec<([f32; 3], f32, f32)> = [near, far]
                    .iter()
                    .map(|l| (l.color, l.alpha, l.z.abs() * len))
                    .collect();
                linear.push(wboit(&layers, scene.background, weight));
            }
        }
        encode(&linear)
    };
    let expected = image(&eq10);
    let frame = render(
        &ctx,
        &scene,
        Settings {
            technique: TechniqueKind::WeightedBlended,
            ..settings(w, h)
        },
    );
    // Measured on lavapipe: max 0 (Rgba16Float accumulation, R16Float revealage); bound 2/255.
    // Bound: measured + 1/255 (measured 0 on lavapipe, AMD EPYC host).
    let err = assert_close("wboit_eq10", w, h, &frame.rgba8, &expected, 1);
    eprintln!(
        "wboit eq. (10) vs GPU: max {} rmse {:.3}",
        err.max_abs, err.rmse
    );

    // The test can fail: a constant weight (w = 1, the plain alpha-weighted mean) gives an image
    // off by 61/255, and the weight without its α factor one off by 31/255 (measured), both
    // far past the 2/255 tolerance.
    let constant = image(&|_, _| 1.0);
    let no_alpha = image(&|z, _| eq10(z, 1.0));
    let constant_err = compare_rgba8(&constant, &expected).expect("same size");
    let no_alpha_err = compare_rgba8(&no_alpha, &expected).expect("same size");
    eprintln!(
        "eq. (10) vs constant weight: max {}; vs eq. (10) without α: max {}",
        constant_err.max_abs, no_alpha_err.max_abs
    );
    assert!(
        constant_err.max_abs > 2,
        "a constant weight must be told apart: off by {}",
        constant_err.max_abs
    );
    assert!(
        no_alpha_err.max_abs > 2,
        "the weight's α factor must be told apart: off by {}",
        no_alpha_err.max_abs
    );
}
