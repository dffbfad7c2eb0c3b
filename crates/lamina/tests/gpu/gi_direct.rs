//! The GI composite's direct light (`gi/composite.wgsl`: one hard shadow-map tap per light from
//! the RSM depth, Dachsbacher & Stamminger, "Reflective Shadow Maps", I3D 2005, or with
//! `shadow_filter` > 1 percentage-closer filtered taps, whose penumbra `gi_pcf` measures)
//! against an independent CPU truth: each pixel's receiver from `reference::indirect::cpu_receivers`, its
//! visibility toward the light from the exact BVH (`Bvh::segment_blocked` over
//! `reference::indirect::blocker_bvh`, ends offset along the normal), and the closed form
//! `albedo × radiance × max(N·L, 0)` (`gi::light_radiance_at` for the spot).
//!
//! Scene: a floor, an opaque square plate above it, one light (directional, then spot), 96²
//! frame, RSM 64². Measured on lavapipe (see each test): lit/shadowed disagreements lie almost
//! all within 2 pixels of a CPU shadow edge (the shadow map's stair steps), a few within 4, and
//! one farther: pixel (16, 27), on the floor's far silhouette, which the GPU does not rasterize
//! and the CPU ray hits (background there is black, so it reads as shadowed); the lit pixels'
//! RMSE is under one sRGB step. No acne, peter-panning or misprojection was found, so
//! `composite.wgsl` is unchanged. The hard-shadow bounds are checked with `shadow_filter` 1
//! (one hard tap, as when they were set) and, unchanged, with filter 3 (the default): the
//! filtered penumbra crosses one half where the map's edge lies, so the lit/shadowed split at
//! one half stays as close to the exact shadow.

use crate::common;

use common::{context, encode, output_dir, settings};
use lamina_core::geometry::Bvh;
use lamina_core::gi::{light_radiance_at, GiMode, GiSettings, OutputView};
use lamina_core::reference::indirect::{blocker_bvh, cpu_receivers};
use lamina_core::scene::procedural::quad;
use lamina_core::scene::{Camera, Light, Material, Scene};

use glam::{Mat4, Vec3};

const SIZE: u32 = 96;
const RSM: u32 = 64;
/// How far the visibility segment's receiver end is moved along the normal.
const OFFSET: f32 = 1e-3;
/// Pixels from a shadow edge beyond which a filtered shadow's penumbra has ended: a 3 × 3
/// filter reaches 2.5 texels of the 64² map from the edge, about 2.5 pixels each here.
pub(crate) const PENUMBRA_PX: i32 = 8;

/// A floor at y = 0 and a plate at y = 0.8 (both facing up), lit by `light`.
fn scene(light: Light) -> Scene {
    let up = Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    let mut floor = quad([0.0; 3], 2.0, Material::with_alpha([0.8, 0.7, 0.6], 1.0));
    floor.transform_by(&up);
    let mut plate = quad([0.0; 3], 0.5, Material::with_alpha([0.3, 0.6, 0.9], 1.0));
    plate.transform_by(&(Mat4::from_translation(Vec3::new(0.2, 0.8, -0.1)) * up));
    Scene {
        camera: Camera {
            eye: [0.5, 4.5, 3.5],
            target: [0.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            fov_y_degrees: 45.0,
            near: 0.5,
            far: 30.0,
        },
        meshes: vec![floor, plate],
        lights: vec![light],
        background: [0.0; 3],
        gi: None,
    }
}

/// One pixel the direct-light comparison considers.
pub(crate) struct Pixel {
    /// The receiver's world position.
    pub position: Vec3,
    /// The receiver's eye-facing unit normal.
    pub normal: Vec3,
    /// The GPU's direct light (linear RGB).
    pub gpu: [f32; 3],
    /// The closed form without shadow, `albedo × radiance × max(N·L, 0)`.
    pub unshadowed: [f32; 3],
    /// The exact visibility of the light.
    pub visible: bool,
}

/// What one case measured.
pub(crate) struct Measured {
    /// Pixels whose light is meaningful (a lit receiver with unshadowed direct luminance above
    /// a floor).
    pub considered: usize,
    /// Of those, how many the GPU classes lit/shadowed otherwise than the CPU.
    pub disagree: usize,
    /// Of the disagreements, how many lie within 2 pixels of a CPU shadow edge.
    pub near_edge: usize,
    /// Of the others, how many lie within 4 pixels of one (a 64² shadow map's texel covers
    /// about 2–3 pixels of the floor here, so its stair steps reach that far).
    pub within_4: usize,
    /// RMSE in sRGB8 steps over the pixels both call lit.
    pub lit_rmse: f64,
    /// The same over those more than [`PENUMBRA_PX`] from a CPU shadow edge, outside a
    /// filtered shadow's penumbra.
    pub lit_rmse_far: f64,
    /// Pixels the CPU calls shadowed.
    pub shadowed: usize,
    /// Per pixel, row-major: the considered ones.
    pub pixels: Vec<Option<Pixel>>,
}

/// Renders the `direct` view of `scene` (one light) with the direct-shadow filter
/// `shadow_filter` and compares it with the CPU truth.
pub(crate) fn measure(name: &str, scene: &Scene, shadow_filter: u32) -> Measured {
    let ctx = context();
    let s = lamina::Settings {
        gi: GiSettings {
            mode: GiMode::Shadowed,
            rsm_size: RSM,
            kernel: 16,
            rays: 4,
            grid: 8,
            shadow_filter,
            ..GiSettings::default()
        },
        output: OutputView::Direct,
        ..settings(SIZE, SIZE)
    };
    let (out, _) = common::gi_view(&ctx, scene, s.gi, s.output, (SIZE, SIZE));
    let gpu = common::linear(&out.rgba8);

    let light = &scene.lights[0];
    let bvh: Bvh = blocker_bvh(scene);
    let receivers = cpu_receivers(scene, &scene.camera, SIZE, SIZE);
    // Per pixel: the unshadowed direct light and the exact visibility (None: not considered).
    let truth: Vec<Option<([f32; 3], bool)>> = receivers
        .iter()
        .map(|r| {
            let r = r.as_ref().filter(|r| r.lit)?;
            let (to_light, far) = match *light {
                Light::Directional { direction, .. } => {
                    let l = -Vec3::from(direction).normalize();
                    (l, r.position + l * 100.0)
                }
                Light::Point { position, .. } | Light::Spot { position, .. } => {
                    let p = Vec3::from(position);
                    ((p - r.position).normalize(), p)
                }
            };
            let lambert = r.normal.dot(to_light).max(0.0);
            let radiance = Vec3::from(light_radiance_at(light, r.position.into()));
            let unshadowed = r.albedo * radiance * lambert;
            if unshadowed.dot(Vec3::splat(1.0 / 3.0)) < 0.05 {
                return None;
            }
            let visible = !bvh.segment_blocked(r.position + r.normal * OFFSET, far);
            Some((unshadowed.into(), visible))
        })
        .collect();

    let w = SIZE as i32;
    let near_edge = |i: usize, visible: bool, r: i32| {
        let (x, y) = (i as i32 % w, i as i32 / w);
        (-r..=r).any(|dy| {
            (-r..=r).any(|dx| {
                let (nx, ny) = (x + dx, y + dy);
                (0..w).contains(&nx)
                    && (0..w).contains(&ny)
                    && matches!(truth[(ny * w + nx) as usize], Some((_, v)) if v != visible)
            })
        })
    };
    let mut m = Measured {
        considered: 0,
        disagree: 0,
        near_edge: 0,
        within_4: 0,
        lit_rmse: 0.0,
        lit_rmse_far: 0.0,
        shadowed: 0,
        pixels: Vec::new(),
    };
    m.pixels = (0..gpu.len()).map(|_| None).collect();
    let (mut sum_sq, mut lit) = (0.0f64, 0usize);
    let (mut far_sq, mut far) = (0.0f64, 0usize);
    let mut expected = vec![[0.0f32; 3]; gpu.len()];
    for (i, t) in truth.iter().enumerate() {
        let Some((unshadowed, visible)) = *t else {
            expected[i] = gpu[i];
            continue;
        };
        expected[i] = if visible { unshadowed } else { [0.0; 3] };
        m.pixels[i] = receivers[i].as_ref().map(|r| Pixel {
            position: r.position,
            normal: r.normal,
            gpu: gpu[i],
            unshadowed,
            visible,
        });
        m.considered += 1;
        m.shadowed += usize::from(!visible);
        let luminance = |c: [f32; 3]| c[0] + c[1] + c[2];
        let gpu_lit = luminance(gpu[i]) > 0.5 * luminance(unshadowed);
        if gpu_lit != visible {
            m.disagree += 1;
            if near_edge(i, visible, 2) {
                m.near_edge += 1;
            } else if near_edge(i, visible, 4) {
                m.within_4 += 1;
            } else {
                eprintln!(
                    "{name}: pixel ({}, {}) GPU {:?}, unshadowed {unshadowed:?}, visible {visible}",
                    i as u32 % SIZE,
                    i as u32 / SIZE,
                    gpu[i]
                );
            }
        } else if visible {
            let (a, e) = (encode(&[gpu[i]]), encode(&[unshadowed]));
            let sq: f64 = (0..3)
                .map(|k| (f64::from(a[k]) - f64::from(e[k])).powi(2))
                .sum();
            sum_sq += sq;
            lit += 1;
            if !near_edge(i, visible, PENUMBRA_PX) {
                far_sq += sq;
                far += 1;
            }
        }
    }
    m.lit_rmse = (sum_sq / (3 * lit.max(1)) as f64).sqrt();
    m.lit_rmse_far = (far_sq / (3 * far.max(1)) as f64).sqrt();
    eprintln!(
        "{name}: {} pixels considered, {} shadowed by the CPU, {} disagree ({} within 2 px of an edge, {} within 2–4 px, {} farther), lit RMSE {:.3} sRGB steps over {lit} pixels, {:.3} over the {far} more than {PENUMBRA_PX} px from an edge",
        m.considered,
        m.shadowed,
        m.disagree,
        m.near_edge,
        m.within_4,
        m.disagree - m.near_edge - m.within_4,
        m.lit_rmse,
        m.lit_rmse_far
    );
    let dir = output_dir();
    for (suffix, data) in [
        ("actual", out.rgba8.clone()),
        ("expected", encode(&expected)),
    ] {
        let path = dir.join(format!("{name}.{suffix}.png"));
        lamina::image::write_png(&path, SIZE, SIZE, &data).expect("write test image");
    }
    m
}

/// A light's bounds: misclassified pixels within 2 px of the shadow's edge and 2–4 px from it,
/// and the lit RMSE.
#[derive(Clone, Copy)]
struct Bounds {
    near_edge: usize,
    within_4: usize,
    rmse: f64,
}

/// Checks the bounds shared by both lights; `name`'s images are under `target/test-output/`.
/// A hard shadow (`filtered` false) must meet `max_rmse` over every pixel both call lit, a
/// filtered one over those outside its penumbra (inside it the light ramps, by design).
fn check(name: &str, m: &Measured, bounds: Bounds, filtered: bool) {
    let Bounds {
        near_edge: max_near_edge,
        within_4: max_within_4,
        rmse: max_rmse,
    } = bounds;
    let where_ = output_dir().join(format!("{name}.actual.png"));
    assert!(
        m.considered > 2000 && m.shadowed > 200,
        "{name}: the scene has no shadow to test"
    );
    let farther = m.disagree - m.near_edge - m.within_4;
    assert!(
        farther <= 2 && m.within_4 <= max_within_4,
        "{name}: {} pixels 2–4 px and {farther} farther from the shadow's edge are misclassified (see {})",
        m.within_4,
        where_.display()
    );
    assert!(
        m.near_edge <= max_near_edge,
        "{name}: {} edge pixels misclassified > {max_near_edge} (see {})",
        m.near_edge,
        where_.display()
    );
    let rmse = if filtered { m.lit_rmse_far } else { m.lit_rmse };
    assert!(
        rmse <= max_rmse,
        "{name}: lit RMSE {rmse:.3} > {max_rmse} (see {})",
        where_.display()
    );
}

/// Measured with filter 1: 5601 pixels considered, 349 shadowed, 113 disagree (104 within 2 px
/// of an edge, 8 within 2–4, 1 farther), lit RMSE 0.685 sRGB steps (0.752 beyond 8 px of an
/// edge); with filter 3 (the default): 112 disagree (110, 1, 1), lit RMSE 0.752 beyond 8 px
/// (3.730 over all lit pixels, the penumbra's ramp included); the same on a second host. Bounds,
/// both: 1.5× the worst measured, 165 near the edge, 12 within 2–4 px, RMSE 1.15 (filtered:
/// beyond 8 px); 2 farther.
#[test]
fn a_directional_lights_shadow_matches_exact_visibility() {
    let scene = scene(Light::Directional {
        direction: [-0.9, -1.0, 0.5],
        color: [1.0, 1.0, 1.0],
        intensity: 1.2,
    });
    for (filter, name) in [
        (1, "gi_direct_directional"),
        (3, "gi_direct_directional_pcf"),
    ] {
        let m = measure(name, &scene, filter);
        let bounds = Bounds {
            near_edge: 165,
            within_4: 12,
            rmse: 1.15,
        };
        check(name, &m, bounds, filter > 1);
    }
}

/// Measured with filter 1: 5537 pixels considered, 642 shadowed, 128 disagree (120 within 2 px
/// of an edge, 7 within 2–4, 1 farther), lit RMSE 0.554 sRGB steps (0.611 beyond 8 px); with
/// filter 3 (the default): 135 disagree (131, 3, 1), lit RMSE 0.611 beyond 8 px (3.333 over
/// all). On a second host (AMD EPYC): 126 / 130 near the edge, 11 / 9 within 2–4 px, lit RMSE
/// 0.543 / 0.602. Bounds, both: 1.5× the worst measured, 200 near the edge, 17 within 2–4 px,
/// RMSE 0.95 (filtered: beyond 8 px); 2 farther.
#[test]
fn a_spot_lights_shadow_matches_exact_visibility() {
    let scene = scene(Light::Spot {
        position: [1.2, 2.5, -0.6],
        direction: [-0.4, -1.0, 0.2],
        color: [1.0, 1.0, 1.0],
        intensity: 8.0,
        cone_degrees: 45.0,
    });
    for (filter, name) in [(1, "gi_direct_spot"), (3, "gi_direct_spot_pcf")] {
        let m = measure(name, &scene, filter);
        let bounds = Bounds {
            near_edge: 200,
            within_4: 17,
            rmse: 0.95,
        };
        check(name, &m, bounds, filter > 1);
    }
}
