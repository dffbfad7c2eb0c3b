//! The Cornell box, from the measured data the Cornell Program of Computer Graphics publishes
//! ("Cornell Box Data": a 555-unit box with a red left wall, a green right wall, white floor,
//! ceiling and back wall, a short and a tall block), scaled by 1/100 to about 5.5 units.
//!
//! The published corner coordinates are used as they are (the box is slightly out of square,
//! as measured); the camera is the published one (at (278, 273, −800) looking down +Z, 35 mm
//! focal length on a 25 mm film: a 39.3° field of view). The box's ceiling light is replaced by a
//! spot light just under the ceiling pointing down, with a cone of 60° that lights the floor,
//! both blocks and the lower walls, plus an unlit quad where the published light is (it is not
//! a light source: Lamina has no area lights). The reflectances are the commonly used RGB
//! approximations of the measured spectra.

use crate::gi::{GiMode, GiSettings};
use crate::scene::camera::Camera;
use crate::scene::light::Light;
use crate::scene::mesh::{Material, Mesh};
use crate::scene::world::{Scene, DEFAULT_BACKGROUND};
use glam::Vec3;

/// The data's units per world unit.
const SCALE: f32 = 0.01;

/// White walls, floor, ceiling and blocks.
const WHITE: [f32; 3] = [0.73, 0.73, 0.73];
/// The left wall.
const RED: [f32; 3] = [0.63, 0.065, 0.05];
/// The right wall.
const GREEN: [f32; 3] = [0.14, 0.45, 0.091];

type Quad = [[f32; 3]; 4];

const FLOOR: Quad = [
    [552.8, 0.0, 0.0],
    [0.0, 0.0, 0.0],
    [0.0, 0.0, 559.2],
    [549.6, 0.0, 559.2],
];
const CEILING: Quad = [
    [556.0, 548.8, 0.0],
    [556.0, 548.8, 559.2],
    [0.0, 548.8, 559.2],
    [0.0, 548.8, 0.0],
];
const BACK: Quad = [
    [549.6, 0.0, 559.2],
    [0.0, 0.0, 559.2],
    [0.0, 548.8, 559.2],
    [556.0, 548.8, 559.2],
];
const RIGHT_GREEN: Quad = [
    [0.0, 0.0, 559.2],
    [0.0, 0.0, 0.0],
    [0.0, 548.8, 0.0],
    [0.0, 548.8, 559.2],
];
const LEFT_RED: Quad = [
    [552.8, 0.0, 0.0],
    [549.6, 0.0, 559.2],
    [556.0, 548.8, 559.2],
    [556.0, 548.8, 0.0],
];
const LAMP: Quad = [
    [343.0, 548.7, 227.0],
    [343.0, 548.7, 332.0],
    [213.0, 548.7, 332.0],
    [213.0, 548.7, 227.0],
];
/// The short block: its top, then its four sides.
const SHORT_BLOCK: [Quad; 5] = [
    [
        [130.0, 165.0, 65.0],
        [82.0, 165.0, 225.0],
        [240.0, 165.0, 272.0],
        [290.0, 165.0, 114.0],
    ],
    [
        [290.0, 0.0, 114.0],
        [290.0, 165.0, 114.0],
        [240.0, 165.0, 272.0],
        [240.0, 0.0, 272.0],
    ],
    [
        [130.0, 0.0, 65.0],
        [130.0, 165.0, 65.0],
        [290.0, 165.0, 114.0],
        [290.0, 0.0, 114.0],
    ],
    [
        [82.0, 0.0, 225.0],
        [82.0, 165.0, 225.0],
        [130.0, 165.0, 65.0],
        [130.0, 0.0, 65.0],
    ],
    [
        [240.0, 0.0, 272.0],
        [240.0, 165.0, 272.0],
        [82.0, 165.0, 225.0],
        [82.0, 0.0, 225.0],
    ],
];
/// The tall block: its top, then its four sides.
const TALL_BLOCK: [Quad; 5] = [
    [
        [423.0, 330.0, 247.0],
        [265.0, 330.0, 296.0],
        [314.0, 330.0, 456.0],
        [472.0, 330.0, 406.0],
    ],
    [
        [423.0, 0.0, 247.0],
        [423.0, 330.0, 247.0],
        [472.0, 330.0, 406.0],
        [472.0, 0.0, 406.0],
    ],
    [
        [472.0, 0.0, 406.0],
        [472.0, 330.0, 406.0],
        [314.0, 330.0, 456.0],
        [314.0, 0.0, 456.0],
    ],
    [
        [314.0, 0.0, 456.0],
        [314.0, 330.0, 456.0],
        [265.0, 330.0, 296.0],
        [265.0, 0.0, 296.0],
    ],
    [
        [265.0, 0.0, 296.0],
        [265.0, 330.0, 296.0],
        [423.0, 330.0, 247.0],
        [423.0, 0.0, 247.0],
    ],
];

/// A mesh of flat quads (two triangles each, their own four vertices), scaled to world units.
/// Each quad's winding is chosen so that its normal points toward `inside` (`toward = true`)
/// or away from it.
fn quads(name: &str, quads: &[Quad], color: [f32; 3], inside: Vec3, toward: bool) -> Mesh {
    let mut positions = Vec::with_capacity(4 * quads.len());
    let mut normals = Vec::with_capacity(4 * quads.len());
    let mut indices = Vec::with_capacity(6 * quads.len());
    for q in quads {
        let p = q.map(|c| Vec3::from(c) * SCALE);
        let mut n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or(Vec3::Y);
        let faces_inside = n.dot(inside - p[0]) > 0.0;
        let base = positions.len() as u32;
        if faces_inside == toward {
            indices.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
        } else {
            indices.extend_from_slice(&[base, base + 2, base + 1, base, base + 3, base + 2]);
            n = -n;
        }
        positions.extend(p.map(|v| v.to_array()));
        normals.extend([n.to_array(); 4]);
    }
    let uvs = vec![[0.0, 0.0]; positions.len()];
    Mesh {
        name: name.to_owned(),
        positions,
        normals,
        uvs,
        indices,
        material: Material::with_alpha(color, 1.0),
        colors: Vec::new(),
    }
}

/// The spot light under the ceiling: position, in world units.
pub const CORNELL_LIGHT_POSITION: [f32; 3] = [2.78, 5.3, 2.795];

/// The Cornell box (see the module docs (`cornell.rs`)), with GI on (mode shadowed).
pub fn cornell() -> Scene {
    let centre = Vec3::new(278.0, 274.4, 279.6) * SCALE;
    let short_centre = Vec3::new(186.0, 82.5, 169.0) * SCALE;
    let tall_centre = Vec3::new(368.5, 165.0, 351.0) * SCALE;
    let mut lamp = quads("cornell lamp", &[LAMP], [1.0, 0.95, 0.85], centre, true);
    lamp.material.unlit = true;
    let meshes = vec![
        quads(
            "cornell white walls",
            &[FLOOR, CEILING, BACK],
            WHITE,
            centre,
            true,
        ),
        quads("cornell red wall", &[LEFT_RED], RED, centre, true),
        quads("cornell green wall", &[RIGHT_GREEN], GREEN, centre, true),
        quads(
            "cornell short block",
            &SHORT_BLOCK,
            WHITE,
            short_centre,
            false,
        ),
        quads("cornell tall block", &TALL_BLOCK, WHITE, tall_centre, false),
        lamp,
    ];
    Scene {
        camera: Camera {
            eye: [2.78, 2.73, -8.0],
            target: [2.78, 2.73, 0.0],
            up: [0.0, 1.0, 0.0],
            fov_y_degrees: 2.0 * (12.5f32 / 35.0).atan().to_degrees(),
            near: 0.5,
            far: 20.0,
        },
        meshes,
        lights: vec![Light::Spot {
            position: CORNELL_LIGHT_POSITION,
            direction: [0.0, -1.0, 0.0],
            color: [1.0, 0.92, 0.8],
            intensity: 30.0,
            cone_degrees: 60.0,
        }],
        background: DEFAULT_BACKGROUND,
        gi: Some(GiSettings {
            mode: GiMode::Shadowed,
            ..GiSettings::default()
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gi::LightProjection;
    use crate::reference::indirect::{blocker_bvh, cpu_receivers, cpu_rsm, indirect, Visibility};

    #[test]
    fn the_box_is_as_published_and_seen_by_its_camera() {
        let scene = cornell();
        scene.validate().unwrap();
        let (min, max) = scene.bounds().unwrap();
        assert_eq!(min, [0.0, 0.0, 0.0]);
        assert!((max[0] - 5.56).abs() < 1e-5 && (max[1] - 5.488).abs() < 1e-5);
        assert!((max[2] - 5.592).abs() < 1e-5);
        // 5 walls, 10 block faces and the lamp, two triangles each.
        assert_eq!(scene.triangle_count(), 32);
        // The camera sees the inside: at 32 × 32 all but the bands past the open front's top and
        // bottom (the published camera sees 5.7 units at z = 0) hit the box; the left columns are the red wall and the right ones the green (+X
        // is to the camera's left).
        let receivers = cpu_receivers(&scene, &scene.camera, 32, 32);
        let hits = receivers.iter().filter(|r| r.is_some()).count();
        assert!(hits >= 32 * 32 * 9 / 10, "{hits}");
        let albedo = |x: usize, y: usize| receivers[y * 32 + x].unwrap().albedo.to_array();
        assert_eq!(albedo(2, 16), RED);
        assert_eq!(albedo(29, 16), GREEN);
        assert_eq!(albedo(16, 27), WHITE);
        // Normals face the camera (inside the box).
        let eye = Vec3::from(scene.camera.eye);
        assert!(receivers
            .iter()
            .flatten()
            .all(|r| r.normal.dot(eye - r.position) > 0.0));
    }

    /// The exact reference on the Cornell box at the size GPU tests use: 64 × 64 pixels, a
    /// 32² RSM and a kernel covering the whole map. The colour bleeding is there (the floor
    /// next to the red wall is redder than next to the green one) and the blocks cast indirect
    /// shadows (exact visibility removes light).
    #[test]
    fn exact_indirect_light_at_test_size() {
        let scene = cornell();
        let (min, max) = scene.bounds().unwrap();
        let light = &scene.lights[0];
        let projection = LightProjection::for_light(light, min, max).unwrap();
        let start = std::time::Instant::now();
        let rsm = cpu_rsm(&scene, &projection, light, 32);
        let receivers = cpu_receivers(&scene, &scene.camera, 64, 64);
        let settings = GiSettings {
            rsm_size: 32,
            kernel: 64,
            ..GiSettings::default()
        };
        let bvh = blocker_bvh(&scene);
        let rsms = std::slice::from_ref(&rsm);
        let open = indirect(&receivers, rsms, &settings, Visibility::Unshadowed);
        let exact = indirect(&receivers, rsms, &settings, Visibility::Exact(&bvh));
        eprintln!(
            "cornell R1 64×64, RSM 32², full kernel: {:?}",
            start.elapsed()
        );
        // The floor near the red wall (left) against near the green wall (right), bottom rows.
        let ratio = |x: usize| {
            let c = exact[60 * 64 + x];
            c[0] / c[1].max(1e-9)
        };
        assert!(ratio(6) > 1.2 * ratio(57), "{} vs {}", ratio(6), ratio(57));
        let total = |img: &[[f32; 3]]| img.iter().map(|c| c[0] + c[1] + c[2]).sum::<f32>();
        let (o, e) = (total(&open), total(&exact));
        assert!(e < 0.97 * o && e > 0.3 * o, "exact {e} of unshadowed {o}");
        assert!(exact
            .iter()
            .zip(&open)
            .all(|(e, o)| (0..3).all(|k| e[k] <= o[k] + 1e-6)));
    }
}
