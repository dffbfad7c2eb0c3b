//! `glass`: stained glass throwing coloured light, and coloured bounce, into a room. A low sun
//! shines through a window of four `multiply` panes (red, amber, green, blue) in the room's −X
//! wall; each pane's patch on the floor is its colour (the light crossing a pane keeps
//! `1 − α + α·c` per channel, `BlendMode::transmittance`), and the patches light the ceiling,
//! the back wall and a white block with their colours. The ceiling and the window wall keep
//! every other ray of the sun out, so all the light in the room came through the glass.
//!
//! Geometry (world units, +Y up), 34 triangles:
//! - floor `x, z ∈ [−2, 2]`, `y = 0`, and ceiling `y = 2`, white; back wall `z = −2`, white;
//! - window wall `x = −2`, `y ∈ [0, 2]`, `z ∈ [−2, 2]`, light grey, with an opening
//!   `y ∈ [0.5, 1.5]`, `z ∈ [−0.8, 0.8]` filled by 2 × 2 panes (`multiply`, α 0.9);
//! - a white block, 0.7 wide, on the floor at `(0.6, ·, −0.9)`;
//! - the sun travelling `(1, −0.8, 0)`: through the opening it reaches the floor at
//!   `x ∈ [−1.375, −0.125]`; it cannot cross the open front and back (`z = ±2`) planes,
//!   which it runs parallel to.

use crate::gi::{GiMode, GiSettings};
use crate::scene::camera::Camera;
use crate::scene::light::Light;
use crate::scene::mesh::{AlphaMode, BlendMode, Material, Mesh};
use crate::scene::procedural::shapes::{cube, parallelogram};
use crate::scene::world::{Scene, DEFAULT_BACKGROUND};

/// The panes' colours, in the order (lower front, lower back, upper front, upper back).
pub const GLASS_PANE_COLORS: [[f32; 3]; 4] = [
    [1.0, 0.12, 0.08],
    [1.0, 0.7, 0.1],
    [0.12, 0.85, 0.2],
    [0.15, 0.3, 1.0],
];

/// The panes' opacity (`multiply`: each passes `1 − α + α·c` of the light per channel).
pub const GLASS_PANE_ALPHA: f32 = 0.9;

/// The `glass` scene (see the module docs (`glass.rs`)), with GI on (mode shadowed).
pub fn glass() -> Scene {
    let white = Material::with_alpha([0.8; 3], 1.0);
    let mut meshes = vec![
        parallelogram(
            "glass floor",
            [-2.0, 0.0, 2.0],
            [4.0, 0.0, 0.0],
            [0.0, 0.0, -4.0],
            white.clone(),
        ),
        parallelogram(
            "glass ceiling",
            [-2.0, 2.0, -2.0],
            [4.0, 0.0, 0.0],
            [0.0, 0.0, 4.0],
            white.clone(),
        ),
        parallelogram(
            "glass back wall",
            [-2.0, 0.0, -2.0],
            [4.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            white.clone(),
        ),
    ];
    // The window wall, facing +X, as four strips around the opening: (y0, y1, z0, z1).
    let grey = Material::with_alpha([0.6; 3], 1.0);
    let strips = [
        (0.0, 0.5, -2.0, 2.0),
        (1.5, 2.0, -2.0, 2.0),
        (0.5, 1.5, -2.0, -0.8),
        (0.5, 1.5, 0.8, 2.0),
    ];
    meshes.extend(
        strips.iter().map(|&(y0, y1, z0, z1)| {
            window_part("glass window wall", y0, y1, z0, z1, grey.clone())
        }),
    );
    // The panes: two rows of two.
    for (i, color) in GLASS_PANE_COLORS.iter().enumerate() {
        let (row, col) = ((i / 2) as f32, (i % 2) as f32);
        let mut material = Material::with_alpha(*color, GLASS_PANE_ALPHA);
        material.alpha_mode = AlphaMode::Blend;
        material.blend = BlendMode::Multiply;
        let (y0, z0) = (0.5 + 0.5 * row, 0.8 - 0.8 * col);
        meshes.push(window_part(
            "glass pane",
            y0,
            y0 + 0.5,
            z0 - 0.8,
            z0,
            material,
        ));
    }
    let mut block = cube([0.0; 3], 0.5, white);
    block.transform([0.6, 0.35, -0.9], [0.7, 0.7, 0.7], 0.0);
    block.name = "glass block".into();
    meshes.push(block);
    Scene {
        camera: Camera {
            eye: [1.9, 1.25, 4.6],
            target: [-0.7, 0.75, -0.6],
            up: [0.0, 1.0, 0.0],
            fov_y_degrees: 55.0,
            near: 0.1,
            far: 30.0,
        },
        meshes,
        lights: vec![Light::Directional {
            direction: [1.0, -0.8, 0.0],
            color: [1.0, 0.97, 0.9],
            intensity: 4.0,
        }],
        background: DEFAULT_BACKGROUND,
        gi: Some(GiSettings {
            mode: GiMode::Shadowed,
            rsm_size: 256,
            ..GiSettings::default()
        }),
    }
}

/// A rectangle of the plane `x = −2` over `y ∈ [y0, y1]`, `z ∈ [z0, z1]`, facing +X.
fn window_part(name: &str, y0: f32, y1: f32, z0: f32, z1: f32, material: Material) -> Mesh {
    parallelogram(
        name,
        [-2.0, y0, z0],
        [0.0, y1 - y0, 0.0],
        [0.0, 0.0, z1 - z0],
        material,
    )
}

/// The `glass` scene's tour (`lamina view --scene glass --tour`): from the scene's camera into
/// the room, toward the window's lit panes, down at the coloured patches on the floor, at the
/// block and the back wall their bounce lights, and back.
pub fn glass_tour() -> Vec<Camera> {
    let start = glass().camera;
    let at = |eye: [f32; 3], target: [f32; 3]| Camera {
        eye,
        target,
        ..start
    };
    vec![
        start,
        at([1.2, 1.1, 1.4], [-2.0, 1.0, 0.0]),
        at([0.9, 1.7, 0.9], [-0.8, 0.0, 0.0]),
        at([1.7, 0.9, 0.7], [0.4, 0.6, -1.6]),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Small (tens of triangles), valid, four filtering panes, and the sun's entry through
    /// the opening lands on the floor where the module docs say (`x = −2 + y / 0.8`).
    #[test]
    fn glass_is_small_valid_and_filters_through_four_panes() {
        let scene = glass();
        scene.validate().unwrap();
        let triangles: usize = scene.meshes.iter().map(|m| m.indices.len() / 3).sum();
        assert_eq!(triangles, 34);
        let panes: Vec<_> = scene
            .meshes
            .iter()
            .filter_map(Mesh::filter_transmittance)
            .collect();
        assert_eq!(panes.len(), 4);
        // Red glass: 1 − 0.9 + 0.9 c.
        let red = panes[0];
        assert!((red[1] - (0.1 + 0.9 * 0.12)).abs() < 1e-6, "{red:?}");
        let Light::Directional { direction, .. } = scene.lights[0] else {
            panic!("the sun is directional");
        };
        let drop = -direction[1] / direction[0];
        assert!((-2.0 + 0.5 / drop - -1.375f32).abs() < 1e-6);
        assert!((-2.0 + 1.5 / drop - -0.125f32).abs() < 1e-6);
    }
}
