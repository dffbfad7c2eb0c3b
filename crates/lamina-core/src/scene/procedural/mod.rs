//! Built-in procedural scenes and meshes: the Utah teapot, spheres, quads and cubes.
//!
//! The scenes exist to exercise order-independent transparency: overlapping transparent
//! surfaces in front of opaque ones ([`BUILTIN_SCENES`]), and stacks of screen-covering quads
//! with known colours and alphas whose composite has a closed form ([`quad_stack`]). The GI
//! scenes exercise indirect light: the Cornell box ([`cornell`]), the light-leak test
//! ([`thin_wall`]), an animated one ([`moving`]) and stained glass lighting a room
//! ([`glass`]); they set [`Scene::gi`].
//!
//! Everything here is deterministic: the same call always returns the same scene.

mod animated;
mod cornell;
mod glass;
mod mecha;
mod shapes;
mod shipped;
mod teapot;
mod teapot_data;
mod thin_wall;

pub use animated::moving;
pub use cornell::{cornell, CORNELL_LIGHT_POSITION};
pub use glass::{glass, glass_tour, GLASS_PANE_ALPHA, GLASS_PANE_COLORS};
pub use mecha::mecha;
pub use shapes::{cube, parallelogram, quad, sphere, teapot};
pub use thin_wall::{thin_wall, thin_wall_shadow_region, THIN_WALL_SHADOW_BOX};

use crate::scene::camera::Camera;
use crate::scene::light::Light;
use crate::scene::mesh::{Material, Mesh, Texture};
use crate::scene::world::{framed, Scene, DEFAULT_BACKGROUND};
use crate::{Error, Result};
use std::f32::consts::PI;

/// The built-in scenes: `(name, one-line description)`.
pub const BUILTIN_SCENES: &[(&str, &str)] = &[
    (
        "default",
        "an opaque floor with three overlapping transparent teapots, lit",
    ),
    ("teapot", "one transparent Utah teapot, lit"),
    (
        "spheres",
        "a 4×4×2 grid of overlapping transparent spheres in varied colours, alphas 0.3–0.6, lit",
    ),
    (
        "quads",
        "a stack of 8 screen-covering unlit quads with fixed pseudo-random colours and alphas",
    ),
    (
        "mecha",
        "a walking machine under seven energy shields: 838K triangles, 322K transparent, 9 layers, animated",
    ),
    (
        "cornell",
        "the Cornell box from its published data, lit by a spot light under the ceiling; GI on",
    ),
    (
        "thin-wall",
        "a bright wall, a 5 mm black plate and a floor: the indirect light-leak test; GI on",
    ),
    (
        "moving",
        "a circling spot light and a sliding block between two coloured walls, animated; GI on",
    ),
    (
        "glass",
        "a low sun through four stained-glass panes: coloured light and coloured bounce in a room, 34 triangles; GI on",
    ),
    (
        "bunny",
        "the Stanford bunny, 69,451 triangles (assets/bunny.glb), framed like a bare model file",
    ),
    (
        "dragon",
        "the Stanford dragon, 100,000 triangles (assets/dragon.glb): the paper's benchmark mesh",
    ),
];

/// The names [`builtin_mesh`] accepts (and the `builtin` key of a scene TOML).
pub const BUILTIN_MESHES: &[&str] = &["teapot", "sphere", "quad", "cube"];

/// The subdivision count the built-in scenes use for the teapot (8 × 8 quads per patch).
pub const TEAPOT_DEFAULT_SUBDIVISIONS: u32 = 8;

/// Builds the built-in scene `name` (see [`BUILTIN_SCENES`]) at time 0: [`builtin_at`]`(name, 0.0)`.
///
/// An unknown name gives [`Error::UnknownScene`] listing the names that exist.
pub fn builtin(name: &str) -> Result<Scene> {
    builtin_at(name, 0.0)
}

/// The camera waypoints of built-in scene `name`'s tour, where it has one of its own (`glass`);
/// a viewer goes from each to the next and from the last back to the first.
pub fn tour(name: &str) -> Option<Vec<Camera>> {
    match name {
        "glass" => Some(glass_tour()),
        _ => None,
    }
}

/// True for the built-in scenes that move with time ([`builtin_at`]).
pub fn is_animated(name: &str) -> bool {
    matches!(name, "mecha" | "moving")
}

/// Builds the built-in scene `name` at `time_seconds`: animated scenes (`mecha`, `moving`:
/// [`is_animated`]) move with time, static ones ignore it.
///
/// An unknown name gives [`Error::UnknownScene`] listing the names that exist.
pub fn builtin_at(name: &str, time_seconds: f32) -> Result<Scene> {
    match name {
        "default" => Ok(default_scene()),
        "teapot" => Ok(teapot_scene()),
        "spheres" => Ok(spheres_scene()),
        "quads" => Ok(quad_stack(&random_quad_layers(8, QUADS_SEED))),
        "mecha" => Ok(mecha::mecha(time_seconds)),
        "cornell" => Ok(cornell()),
        "thin-wall" => Ok(thin_wall()),
        "moving" => Ok(moving(time_seconds)),
        "glass" => Ok(glass()),
        _ => shipped::shipped(name).unwrap_or_else(|| {
            Err(Error::UnknownScene {
                name: name.to_owned(),
                available: BUILTIN_SCENES
                    .iter()
                    .map(|(n, _)| *n)
                    .collect::<Vec<_>>()
                    .join(", "),
            })
        }),
    }
}

/// A built-in mesh by name, as the `builtin` key of a scene TOML names it:
/// - `"teapot"`: [`teapot`] with [`TEAPOT_DEFAULT_SUBDIVISIONS`], standing on y = 0, 3.15 high;
/// - `"sphere"`: unit radius at the origin (32 segments, 16 rings);
/// - `"quad"`: the unit square in the XY plane centred at the origin, facing +Z;
/// - `"cube"`: the unit cube centred at the origin.
///
/// Any other name is an [`Error::InvalidScene`] listing these.
pub fn builtin_mesh(name: &str, material: Material) -> Result<Mesh> {
    match name {
        "teapot" => Ok(teapot(TEAPOT_DEFAULT_SUBDIVISIONS, material)),
        "sphere" => Ok(sphere([0.0; 3], 1.0, 32, 16, material)),
        "quad" => Ok(quad([0.0; 3], 0.5, material)),
        "cube" => Ok(cube([0.0; 3], 0.5, material)),
        _ => Err(Error::InvalidScene(format!(
            "unknown built-in mesh '{name}'; built-in meshes: {}",
            BUILTIN_MESHES.join(", ")
        ))),
    }
}

/// One layer of a [`quad_stack`].
#[derive(Clone, Copy, Debug)]
pub struct QuadLayer {
    /// Depth of the quad (negative: in front of the camera, which looks down −Z).
    pub z: f32,
    /// Linear RGB colour.
    pub color: [f32; 3],
    /// Straight opacity; below 1 the quad is transparent.
    pub alpha: f32,
}

/// A stack of screen-covering unlit quads, one mesh per layer in the given (draw) order.
///
/// The camera sits at the origin looking down −Z (fov 45°, near 0.1, far 100); there are no
/// lights and the background is [`DEFAULT_BACKGROUND`]. Each quad lies in the plane z =
/// `layer.z` with half size `10·|z|`, far more than a view of aspect ratio up to 4:1 needs, so
/// every pixel sees every layer and the composite has a closed form.
///
/// The layers should have distinct `z` in `(−100, −0.1)`; [`random_quad_layers`] makes such
/// layers. A layer outside that range is clipped away by the camera.
pub fn quad_stack(layers: &[QuadLayer]) -> Scene {
    let meshes = layers
        .iter()
        .enumerate()
        .map(|(i, layer)| {
            let mut material = Material::with_alpha(layer.color, layer.alpha);
            material.unlit = true;
            let mut mesh = quad([0.0, 0.0, layer.z], 10.0 * layer.z.abs(), material);
            mesh.name = format!("quad layer {i}");
            mesh
        })
        .collect();
    Scene {
        camera: Camera {
            eye: [0.0, 0.0, 0.0],
            target: [0.0, 0.0, -1.0],
            up: [0.0, 1.0, 0.0],
            fov_y_degrees: 45.0,
            near: 0.1,
            far: 100.0,
        },
        meshes,
        lights: Vec::new(),
        background: DEFAULT_BACKGROUND,
        gi: None,
    }
}

/// `count` layers for [`quad_stack`], the same for the same `seed`: depths evenly spaced over
/// [−20, −1] in shuffled order (so they are distinct and not drawn front to back), colours in
/// [0, 1] and alphas in [0.1, 0.9].
pub fn random_quad_layers(count: usize, seed: u64) -> Vec<QuadLayer> {
    let mut rng = SplitMix64(seed);
    let mut depths: Vec<f32> = (0..count)
        .map(|k| {
            if count == 1 {
                -10.5
            } else {
                -1.0 - 19.0 * k as f32 / (count - 1) as f32
            }
        })
        .collect();
    // Fisher–Yates.
    for i in (1..depths.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        depths.swap(i, j);
    }
    depths
        .into_iter()
        .map(|z| QuadLayer {
            z,
            color: [rng.next_f32(), rng.next_f32(), rng.next_f32()],
            alpha: 0.1 + 0.8 * rng.next_f32(),
        })
        .collect()
}

/// The seed of the built-in `quads` scene.
const QUADS_SEED: u64 = 0x1a41_2a00_0000_0008;

/// Steele, Lea and Flood's SplitMix64 generator: tiny, fast and plenty for test scenes.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1].
    fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / ((1u32 << 24) - 1) as f32
    }
}

/// A teapot of the given look, scaled, turned about +Y and placed on the floor.
fn placed_teapot(name: &str, color: [f32; 3], alpha: f32, at: [f32; 3], turn_degrees: f32) -> Mesh {
    let mut mesh = teapot(
        TEAPOT_DEFAULT_SUBDIVISIONS,
        Material::with_alpha(color, alpha),
    );
    mesh.transform(at, [0.5; 3], turn_degrees);
    mesh.name = name.to_owned();
    mesh
}

/// The demo: three overlapping transparent teapots on an opaque grey floor.
fn default_scene() -> Scene {
    let floor_material = Material {
        base_color: [1.0; 4],
        base_color_texture: Some(checker_texture(8, 16, [0.55; 3], [0.22; 3])),
        ..Material::default()
    };
    let mut floor = quad([0.0; 3], 4.0, floor_material);
    // The quad faces +Z; a −90° turn about X makes it face +Y.
    floor.transform_by(&glam::Mat4::from_rotation_x(-PI / 2.0));
    floor.name = "floor".to_owned();
    let meshes = vec![
        floor,
        placed_teapot(
            "teapot red",
            [0.9, 0.12, 0.08],
            0.5,
            [-1.25, 0.0, -0.7],
            25.0,
        ),
        placed_teapot(
            "teapot green",
            [0.1, 0.75, 0.25],
            0.45,
            [0.3, 0.0, 0.45],
            -30.0,
        ),
        placed_teapot(
            "teapot blue",
            [0.12, 0.3, 0.95],
            0.55,
            [1.35, 0.0, -0.9],
            150.0,
        ),
    ];
    Scene {
        camera: Camera {
            eye: [0.0, 2.5, 6.5],
            target: [0.0, 0.6, 0.0],
            ..Camera::default()
        },
        meshes,
        lights: vec![Light::Directional {
            direction: [-0.4, -1.0, -0.5],
            color: [1.0, 0.97, 0.92],
            intensity: 1.4,
        }],
        background: DEFAULT_BACKGROUND,
        gi: None,
    }
}

/// A `checks × checks` board of `texels`-wide squares alternating between two linear colours.
pub fn checker_texture(checks: u32, texels: u32, light: [f32; 3], dark: [f32; 3]) -> Texture {
    let size = checks * texels;
    let encode = |c: [f32; 3]| c.map(crate::color::linear_to_srgb8);
    let (light, dark) = (encode(light), encode(dark));
    let mut rgba8 = Vec::with_capacity((size * size * 4) as usize);
    for y in 0..size {
        for x in 0..size {
            let c = if (x / texels + y / texels).is_multiple_of(2) {
                light
            } else {
                dark
            };
            rgba8.extend_from_slice(&[c[0], c[1], c[2], 255]);
        }
    }
    Texture {
        width: size,
        height: size,
        rgba8,
    }
}

/// One transparent teapot, framed.
fn teapot_scene() -> Scene {
    let mesh = teapot(
        TEAPOT_DEFAULT_SUBDIVISIONS,
        Material::with_alpha([0.85, 0.35, 0.1], 0.5),
    );
    framed(vec![mesh])
}

/// A 4 × 4 × 2 grid of overlapping transparent spheres.
fn spheres_scene() -> Scene {
    let mut meshes = Vec::with_capacity(32);
    let spacing = 1.0;
    let radius = 0.6;
    for layer in 0..2 {
        for row in 0..4 {
            for col in 0..4 {
                let k = (layer * 16 + row * 4 + col) as f32;
                let hue = (k * 0.381_966) % 1.0;
                let color = hue_to_rgb(hue);
                let alpha = 0.3 + 0.3 * ((k * 0.618_034) % 1.0);
                let center = [
                    (col as f32 - 1.5) * spacing,
                    (row as f32 - 1.5) * spacing + 1.5 * spacing + radius,
                    (layer as f32 - 0.5) * spacing,
                ];
                let mut mesh = sphere(center, radius, 32, 16, Material::with_alpha(color, alpha));
                mesh.name = format!("sphere {layer}/{row}/{col}");
                meshes.push(mesh);
            }
        }
    }
    framed(meshes)
}

/// A saturated, not too dark colour for a hue in [0, 1).
fn hue_to_rgb(hue: f32) -> [f32; 3] {
    let channel = |offset: f32| {
        let x = ((hue + offset) % 1.0) * 6.0;
        let v = (x - 3.0).abs() - 1.0;
        0.1 + 0.85 * v.clamp(0.0, 1.0)
    };
    [channel(0.0), channel(2.0 / 3.0), channel(1.0 / 3.0)]
}

#[cfg(test)]
mod tests;
