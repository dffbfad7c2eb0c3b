//! What a mesh brings to its own colour besides the base colour and the lights:
//! - vertex colours (glTF `COLOR_0`) multiply the base colour: an unlit quad whose four corners
//!   carry one colour shows base × that colour, opaque and through every transparency technique,
//!   and a quad whose left and right corners differ shows their linear interpolation;
//! - emission (glTF `emissiveFactor`, MTL `Ke`) is added to the shaded colour: a black lit quad
//!   shows exactly its emission, with GI off and on, and half of it at alpha 0.5 over black.

use crate::common;

use common::{context, encode_one, render, runs_or_says_why, settings};
use lamina::{Settings, TechniqueKind};
use lamina_core::scene::procedural::quad;
use lamina_core::scene::{AlphaMode, Camera, Material, Scene};

const SIZE: u32 = 32;
const BACKGROUND: [f32; 3] = [0.0, 0.0, 0.0];
const BASE: [f32; 3] = [0.8, 0.5, 1.0];

/// Half the quad's side: it spans x and y in [−HALF, HALF] at z = 0.
const HALF: f32 = 4.0;

/// A camera-filling unlit quad of `alpha` (opaque when 1) with corner colours `colors`
/// (quad's corner order: bottom-left, bottom-right, top-right, top-left).
fn scene(alpha: f32, colors: [[f32; 4]; 4]) -> Scene {
    let material = Material {
        base_color: [BASE[0], BASE[1], BASE[2], 1.0],
        unlit: true,
        ..Material::default()
    };
    let mut scene = scene_of(alpha, material);
    scene.meshes[0].colors = colors.to_vec();
    scene
}

/// A camera-filling quad of `material` with opacity `alpha` (opaque when 1), lit head-on by a
/// white directional light.
fn scene_of(alpha: f32, material: Material) -> Scene {
    let [r, g, b, _] = material.base_color;
    let mesh = quad(
        [0.0; 3],
        HALF,
        Material {
            base_color: [r, g, b, alpha],
            alpha_mode: if alpha < 1.0 {
                AlphaMode::Blend
            } else {
                AlphaMode::Opaque
            },
            ..material
        },
    );
    Scene {
        camera: Camera {
            eye: [0.0, 0.0, 2.0],
            target: [0.0; 3],
            ..Camera::default()
        },
        meshes: vec![mesh],
        lights: vec![lamina_core::scene::Light::Directional {
            direction: [0.0, 0.0, -1.0],
            color: [1.0; 3],
            intensity: 1.0,
        }],
        background: BACKGROUND,
        gi: None,
    }
}

fn pixel(image: &[u8], x: u32, y: u32) -> [u8; 4] {
    let at = 4 * (y * SIZE + x) as usize;
    [image[at], image[at + 1], image[at + 2], image[at + 3]]
}

fn assert_within_one(got: [u8; 4], want: [u8; 4], what: &str) {
    let worst = (0..3).map(|c| got[c].abs_diff(want[c])).max().unwrap_or(0);
    assert!(worst <= 1, "{what}: got {got:?}, want {want:?}");
}

#[test]
fn one_vertex_colour_multiplies_the_base_colour_in_every_technique() {
    let ctx = context();
    let tint = [0.25, 0.5, 0.75, 1.0];
    let tinted: [f32; 3] = std::array::from_fn(|i| BASE[i] * tint[i]);
    let opaque = render(&ctx, &scene(1.0, [tint; 4]), settings(SIZE, SIZE));
    assert_within_one(pixel(&opaque.rgba8, 16, 16), encode_one(tinted), "opaque");
    // Half transparent over black: half the tinted colour (vertex alpha 1 keeps α = 0.5).
    let half: [f32; 3] = tinted.map(|c| 0.5 * c);
    for &technique in TechniqueKind::ALL {
        if !runs_or_says_why(&ctx, "vertex colours", technique) {
            continue;
        }
        let out = render(
            &ctx,
            &scene(0.5, [tint; 4]),
            Settings {
                technique,
                ..settings(SIZE, SIZE)
            },
        );
        assert_within_one(
            pixel(&out.rgba8, 16, 16),
            encode_one(half),
            technique.name(),
        );
    }
}

#[test]
fn vertex_colours_interpolate_across_the_quad() {
    let ctx = context();
    let (red, blue) = ([1.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 1.0]);
    // Left corners red, right corners blue.
    let out = render(
        &ctx,
        &scene(1.0, [red, blue, blue, red]),
        settings(SIZE, SIZE),
    );
    // The camera at z = 2 sees a window narrower than the quad; the red/blue mix at each
    // column's centre is (x + HALF) / (2·HALF) of blue, x from the ray through the column.
    for px in [4u32, 16, 27] {
        let ray = common::view_ray(Camera::default().fov_y_degrees, SIZE, SIZE, px, 16);
        let x = 2.0 * ray[0] / -ray[2];
        let t = (x + HALF) / (2.0 * HALF);
        let want = encode_one([BASE[0] * (1.0 - t), 0.0, BASE[2] * t]);
        assert_within_one(pixel(&out.rgba8, px, 16), want, &format!("column {px}"));
    }
}

const EMISSION: [f32; 3] = [0.6, 0.3, 0.1];

/// A black quad lit head-on that emits [`EMISSION`].
fn glowing(alpha: f32) -> Scene {
    scene_of(
        alpha,
        Material {
            base_color: [0.0, 0.0, 0.0, 1.0],
            emissive: EMISSION,
            ..Material::default()
        },
    )
}

#[test]
fn emission_is_added_to_the_shaded_colour() {
    let ctx = context();
    let plain = render(&ctx, &glowing(1.0), settings(SIZE, SIZE));
    assert_within_one(pixel(&plain.rgba8, 16, 16), encode_one(EMISSION), "GI off");
    for gi in [
        lamina_core::gi::GiMode::Indirect,
        lamina_core::gi::GiMode::Shadowed,
    ] {
        let mut scene = glowing(1.0);
        scene.gi = Some(lamina_core::gi::GiSettings {
            mode: gi,
            ..Default::default()
        });
        let mut s = settings(SIZE, SIZE);
        s.gi = scene.gi.unwrap_or_default();
        match lamina::Renderer::new(&ctx, s.clone()) {
            Ok(_) => {
                let out = render(&ctx, &scene, s);
                assert_within_one(
                    pixel(&out.rgba8, 16, 16),
                    encode_one(EMISSION),
                    &format!("GI {gi}"),
                );
            }
            Err(e) => println!("skipped: GI {gi} on this adapter: {e}"),
        }
    }
    let half: [f32; 3] = EMISSION.map(|c| 0.5 * c);
    for &technique in TechniqueKind::ALL {
        if !runs_or_says_why(&ctx, "emission", technique) {
            continue;
        }
        let out = render(
            &ctx,
            &glowing(0.5),
            Settings {
                technique,
                ..settings(SIZE, SIZE)
            },
        );
        assert_within_one(
            pixel(&out.rgba8, 16, 16),
            encode_one(half),
            technique.name(),
        );
    }
}
