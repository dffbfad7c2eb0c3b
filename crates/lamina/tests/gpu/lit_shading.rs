//! Lit shading against its closed form: a screen-covering quad lit by a directional light, and
//! by a spot light whose cone covers the middle of the view, opaque and half transparent, equals
//! per pixel the Lambert sum `albedo · (ambient + Σ radiance · max(n·l, 0))` with the spot's
//! inverse-square fall-off and its smooth edge (`crates/lamina/src/shaders/common.wgsl`), written
//! out here independently of the shader and of the renderer's light packing.

use crate::common;

use common::{assert_close, context, encode, render, settings, view_ray};
use lamina_core::metrics::compare_rgba8;
use lamina_core::scene::procedural;
use lamina_core::scene::{Light, Material, Scene};

/// The ambient light the renderer adds to every lit surface (`renderer::passes::AMBIENT`).
const AMBIENT: [f32; 3] = [0.12, 0.12, 0.13];

/// The quad's depth, albedo and the frame size.
const Z: f32 = -3.0;
const ALBEDO: [f32; 3] = [0.8, 0.6, 0.4];
const SIZE: (u32, u32) = (32, 24);

fn normalize(v: [f32; 3]) -> [f32; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|x| x / l)
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// How a variant of the closed form departs from the shader's, to show the test can fail.
#[derive(Clone, Copy, PartialEq)]
enum Variant {
    /// The formula the shader implements.
    Exact,
    /// No ambient term.
    NoAmbient,
    /// Spot light without its inverse-square fall-off.
    NoFalloff,
    /// Spot light with a hard cone edge instead of the smooth one.
    HardEdge,
    /// Directional light without the cosine factor.
    NoCosine,
}

/// The light reaching the surface point `p` with normal `n` (facing the eye) from `light`, times
/// the cosine factor: colour × intensity × max(n·l, 0), over d² for a spot light, times the
/// spot's edge `smoothstep(cos θ − 0.02, cos θ, cos ∠(axis, p − position))`.
fn incident(light: &Light, p: [f32; 3], n: [f32; 3], variant: Variant) -> [f32; 3] {
    match *light {
        Light::Directional {
            direction,
            color,
            intensity,
        } => {
            let l = normalize(direction).map(|x| -x);
            let cos = if variant == Variant::NoCosine {
                1.0
            } else {
                dot(n, l).max(0.0)
            };
            color.map(|c| c * intensity * cos)
        }
        Light::Spot {
            position,
            direction,
            color,
            intensity,
            cone_degrees,
        } => {
            let d = [position[0] - p[0], position[1] - p[1], position[2] - p[2]];
            let dist2 = dot(d, d);
            let l = normalize(d);
            let axis = normalize(direction);
            let c = -dot(l, axis);
            let cone = cone_degrees.to_radians().cos();
            let edge = if variant == Variant::HardEdge {
                if c >= cone {
                    1.0
                } else {
                    0.0
                }
            } else {
                smoothstep(cone - 0.02, cone, c)
            };
            let falloff = if variant == Variant::NoFalloff {
                1.0
            } else {
                1.0 / dist2
            };
            color.map(|k| k * intensity * falloff * edge * dot(n, l).max(0.0))
        }
        Light::Point { .. } => unreachable!("not used here"),
    }
}

/// The closed-form image of the quad at `Z` of straight alpha `alpha` lit by `light`, over
/// `background`, and each pixel's spot edge factor (1 for a directional light).
fn expected(
    scene: &Scene,
    light: &Light,
    alpha: f32,
    variant: Variant,
) -> (Vec<[f32; 3]>, Vec<f32>) {
    let (w, h) = SIZE;
    let n = [0.0, 0.0, 1.0];
    let ambient = if variant == Variant::NoAmbient {
        [0.0; 3]
    } else {
        AMBIENT
    };
    let mut image = Vec::new();
    let mut edges = Vec::new();
    for py in 0..h {
        for px in 0..w {
            let r = view_ray(scene.camera.fov_y_degrees, w, h, px, py);
            let p = r.map(|x| x * Z.abs());
            let e = incident(light, p, n, variant);
            let shaded: [f32; 3] = std::array::from_fn(|k| ALBEDO[k] * (ambient[k] + e[k]));
            image.push(std::array::from_fn(|k| {
                alpha * shaded[k] + (1.0 - alpha) * scene.background[k]
            }));
            edges.push(match *light {
                Light::Spot {
                    position,
                    direction,
                    cone_degrees,
                    ..
                } => {
                    let l = normalize([position[0] - p[0], position[1] - p[1], position[2] - p[2]]);
                    let cone = cone_degrees.to_radians().cos();
                    smoothstep(cone - 0.02, cone, -dot(l, normalize(direction)))
                }
                _ => 1.0,
            });
        }
    }
    (image, edges)
}

/// A lit quad of `alpha` at `Z` covering the view, lit by `light` alone.
fn lit_quad(light: &Light, alpha: f32) -> Scene {
    let mut scene = procedural::quad_stack(&[]);
    scene.meshes.push(procedural::quad(
        [0.0, 0.0, Z],
        10.0 * Z.abs(),
        Material::with_alpha(ALBEDO, alpha),
    ));
    scene.lights = vec![light.clone()];
    scene
}

#[test]
fn a_lit_quad_equals_lambert_with_ambient_for_directional_and_spot_lights() {
    let ctx = context();
    let (w, h) = SIZE;
    let directional = Light::Directional {
        direction: [0.3, -0.5, -1.0],
        color: [1.0, 0.9, 0.8],
        intensity: 0.8,
    };
    // 2 in front of the quad, pointing at it: the 20° cone reaches 0.73 from the centre on the
    // quad, the smooth edge to 0.85, and the view 1.66 × 1.24, so the frame has pixels inside,
    // on the edge and outside.
    let spot = Light::Spot {
        position: [0.0, 0.0, -1.0],
        direction: [0.0, 0.0, -1.0],
        color: [1.0, 0.95, 0.9],
        intensity: 3.0,
        cone_degrees: 20.0,
    };
    for (light_name, light, variants) in [
        (
            "directional",
            &directional,
            &[Variant::NoAmbient, Variant::NoCosine][..],
        ),
        (
            "spot",
            &spot,
            &[Variant::NoAmbient, Variant::NoFalloff, Variant::HardEdge][..],
        ),
    ] {
        for (alpha_name, alpha) in [("opaque", 1.0f32), ("transparent", 0.5)] {
            let name = format!("lit_{light_name}_{alpha_name}");
            let scene = lit_quad(light, alpha);
            let (linear, edges) = expected(&scene, light, alpha, Variant::Exact);
            assert!(
                linear.iter().flatten().all(|&c| c < 1.0),
                "{name}: the closed form must not clip"
            );
            if light_name == "spot" {
                let inside = edges.iter().filter(|&&e| e == 1.0).count();
                let outside = edges.iter().filter(|&&e| e == 0.0).count();
                let edge = edges.len() - inside - outside;
                eprintln!("{name}: {inside} pixels inside the cone, {edge} on its edge, {outside} outside");
                assert!(
                    inside > 50 && outside > 50 && edge > 10,
                    "{name}: {inside} / {edge} / {outside}"
                );
            }
            let expected_image = encode(&linear);
            let frame = render(&ctx, &scene, settings(w, h));
            // Measured on lavapipe: max 1 in every case (rmse 0.82 directional, 0.51 and 0.10
            // spot opaque and transparent); bound 2/255. The broken variants are off by 8 to
            // 114 steps (measured).
            // Bound: measured + 1/255 (measured 1 in all four cases on lavapipe, AMD EPYC host).
            let err = assert_close(&name, w, h, &frame.rgba8, &expected_image, 2);
            eprintln!("{name}: max {} rmse {:.3}", err.max_abs, err.rmse);
            // The test can fail: each broken variant of the formula is off by more than 2/255.
            for &variant in variants {
                let (broken, _) = expected(&scene, light, alpha, variant);
                let off = compare_rgba8(&encode(&broken), &expected_image)
                    .expect("same size")
                    .max_abs;
                eprintln!("{name}: variant {} off by {off}", variant_name(variant));
                assert!(
                    off > 2,
                    "{name}: variant {} off by only {off}",
                    variant_name(variant)
                );
            }
        }
    }
}

fn variant_name(v: Variant) -> &'static str {
    match v {
        Variant::Exact => "exact",
        Variant::NoAmbient => "no ambient",
        Variant::NoFalloff => "no inverse-square fall-off",
        Variant::HardEdge => "hard cone edge",
        Variant::NoCosine => "no cosine",
    }
}
