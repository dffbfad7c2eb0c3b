//! Point lights' cube maps (six 90° RSM faces per point light, `lamina_core::gi::CUBE_FACES`;
//! Dachsbacher & Stamminger, "Reflective Shadow Maps", I3D 2005; Gerasimov, "Omnidirectional
//! Shadow Mapping", GPU Gems 2004) against independent truths, in a closed room with a point
//! light off its centre:
//!
//! - the RSM texels of every face against a closed-form ray cast from the light into the room's
//!   walls (position, normal, flux `ρ I Ω_texel`), and the total flux of the six faces against
//!   `ρ I 4π`;
//! - the direct light on every wall against Lambert with exact visibility (the GI composite's
//!   shadow test, through `gi_direct`'s CPU truth), and the shadow of a plate above the light
//!   on the ceiling, which the old single map (aimed at the scene's centre, at most 80° off
//!   its axis) did not see;
//! - the indirect light of every wall against R2 (`lamina_core::reference::one_bounce`, exact
//!   visibility, no RSM).
//!
//! The room is 2 × 2 × 2 m, six coloured walls; two cameras inside it, back to back, see all
//! six walls. Measured on lavapipe (llvmpipe); the numbers are beside each test.

use crate::common;
use crate::gi_direct::{measure, Measured, Pixel};
use common::Texels;

use common::{assert_close, context, encode, settings};
use glam::Vec3;
use lamina::gpu::Context;
use lamina::Renderer;
use lamina_core::color::srgb_to_linear;
use lamina_core::gi::{cube_face, GatherMode, GiMode, GiSettings, OutputView, CUBE_FACES};
use lamina_core::reference::one_bounce::{one_bounce_image, Estimator, OneBounceSettings};
use lamina_core::scene::{Camera, Light, Material, Mesh, Scene};

/// The room's corners.
const ROOM_MIN: [f32; 3] = [-1.0, 0.0, -1.0];
const ROOM_MAX: [f32; 3] = [1.0, 2.0, 1.0];
/// The light: off centre toward +X, +Y and −Z, so that the ceiling, the +X wall and the back
/// (−Z) wall lie behind it as seen from the room's centre.
const LIGHT: [f32; 3] = [0.3, 1.3, -0.35];
const INTENSITY: f32 = 0.6;
/// The walls: (the axis of its normal, the side of the room, albedo).
const WALLS: [(usize, usize, [f32; 3]); 6] = [
    (0, 0, [0.8, 0.2, 0.2]),
    (0, 1, [0.2, 0.8, 0.2]),
    (1, 0, [0.75, 0.75, 0.75]),
    (1, 1, [0.8, 0.8, 0.7]),
    (2, 0, [0.7, 0.7, 0.8]),
    (2, 1, [0.3, 0.4, 0.8]),
];

/// The parallelogram with corner `origin` and edges `u`, `v` (normals along `u × v`).
fn rect(name: &str, origin: Vec3, u: Vec3, v: Vec3, albedo: [f32; 3]) -> Mesh {
    lamina_core::scene::procedural::parallelogram(
        name,
        origin.into(),
        u.into(),
        v.into(),
        Material::with_alpha(albedo, 1.0),
    )
}

/// Wall `i` of [`WALLS`]: the whole side of the room.
fn wall(i: usize) -> Mesh {
    let (axis, side, albedo) = WALLS[i];
    let (min, max) = (Vec3::from(ROOM_MIN), Vec3::from(ROOM_MAX));
    let extent = max - min;
    let mut origin = min;
    origin[axis] = if side == 0 { min[axis] } else { max[axis] };
    let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
    let (mut u, mut v) = (Vec3::ZERO, Vec3::ZERO);
    u[a] = extent[a];
    v[b] = extent[b];
    rect(&format!("wall{i}"), origin, u, v, albedo)
}

/// The room from `camera`, lit by the point light; with `plate`, a horizontal plate 0.35 m
/// above the light (0.24 m square) that shadows the ceiling.
fn room(camera: Camera, plate: bool) -> Scene {
    let mut meshes: Vec<Mesh> = (0..WALLS.len()).map(wall).collect();
    if plate {
        let c = Vec3::from(LIGHT) + Vec3::new(-0.12, 0.35, -0.12);
        meshes.push(rect(
            "plate",
            c,
            Vec3::new(0.24, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 0.24),
            [0.5, 0.5, 0.5],
        ));
    }
    Scene {
        camera,
        meshes,
        lights: vec![Light::Point {
            position: LIGHT,
            color: [1.0, 1.0, 1.0],
            intensity: INTENSITY,
        }],
        background: [0.0; 3],
        gi: None,
    }
}

/// The two cameras: at the front wall looking back, at the back wall looking front. Each sees
/// the wall it faces and the four side walls' halves on its side of the room's middle.
fn cameras() -> [(&'static str, Camera); 2] {
    let camera = |eye: [f32; 3], target: [f32; 3]| Camera {
        eye,
        target,
        up: [0.0, 1.0, 0.0],
        fov_y_degrees: 100.0,
        near: 0.02,
        far: 10.0,
    };
    [
        ("back", camera([0.0, 1.0, 0.95], [0.0, 1.0, -1.0])),
        ("front", camera([0.0, 1.0, -0.95], [0.0, 1.0, 1.0])),
    ]
}

/// The wall a receiver of normal `n` (facing into the room) lies on: its [`WALLS`] index.
fn wall_of(n: Vec3) -> usize {
    let a = n.abs();
    let axis = if a.x >= a.y && a.x >= a.z {
        0
    } else if a.y >= a.z {
        1
    } else {
        2
    };
    // A wall on the low side of the room faces +axis.
    2 * axis + usize::from(n[axis] < 0.0)
}

/// Every RSM layer of `scene` at `size²` (6 of them), read back.
fn gpu_cube_rsm(ctx: &Context, scene: &Scene, size: u32) -> (Texels, Texels, Texels) {
    common::gpu_rsm(ctx, scene, size, 6)
}

/// The closed form of texel `(x, y)` of cube face `face` at `size²`: the direction through
/// the texel's centre (`axis + ndc_x · right + ndc_y · up`, right = axis × up, as a
/// right-handed view looking down the axis has it), the wall it meets first (a ray from inside
/// an axis-aligned box leaves through the plane it reaches first), that wall's inward normal
/// and albedo, and the solid angle of the texel, `(2/size)² / |dir|³` (`dir` unnormalised,
/// its axis component 1).
fn expected_texel(face: usize, x: u32, y: u32, size: u32) -> (Vec3, Vec3, [f32; 3], f32) {
    let (axis, up) = (
        Vec3::from(CUBE_FACES[face].0),
        Vec3::from(CUBE_FACES[face].1),
    );
    let right = axis.cross(up);
    let s = size as f32;
    let ndc = |t: u32| (t as f32 + 0.5) / s * 2.0 - 1.0;
    let dir = axis + right * ndc(x) + up * -ndc(y);
    let eye = Vec3::from(LIGHT);
    let (min, max) = (Vec3::from(ROOM_MIN), Vec3::from(ROOM_MAX));
    let mut best = (f32::INFINITY, 0usize);
    for k in 0..3 {
        if dir[k] == 0.0 {
            continue;
        }
        let plane = if dir[k] > 0.0 { max[k] } else { min[k] };
        let t = (plane - eye[k]) / dir[k];
        if t < best.0 {
            best = (t, 2 * k + usize::from(dir[k] > 0.0));
        }
    }
    let (t, wall) = best;
    let (k, side, albedo) = WALLS[wall];
    let mut normal = Vec3::ZERO;
    normal[k] = if side == 0 { 1.0 } else { -1.0 };
    let omega = (2.0 / s).powi(2) / dir.length().powi(3);
    (eye + dir * t, normal, albedo, omega)
}

/// Measured on lavapipe (room, RSM 32² per face, 6144 texels): every texel covered (before
/// [`lamina_core::gi::CUBE_NEAR_FRACTION`], 600 texels of the −X face, whose wall lies at its
/// far plane, were not); 5013 texels away from the room's edges (a ray meeting a wall within
/// 1.5 texels of another) compared: worst position error 3.8e-7 m, normal 0, flux 8.5e-4
/// relative; the six faces' flux together 0.016 % off the closed form's sum, and in a grey
/// room 0.011 % off `ρ I 4π`. Bounds: 1e-5 m, 1e-5, 1.3e-3 (1.5× the measured half-float
/// flux error), 0.025 % and 0.02 % (1.5–2× the totals measured).
#[test]
fn cube_rsm_texels_match_a_closed_form_ray_cast() {
    let ctx = context();
    let camera = cameras()[0].1;
    let scene = room(camera, false);
    let size = 32;
    let (position, normal, flux) = gpu_cube_rsm(&ctx, &scene, size);
    let texels = (size * size) as usize;
    assert_eq!(position.len(), 6 * texels, "six layers read back");
    let (mut worst_p, mut worst_n, mut worst_f) = (0f32, 0f32, 0f32);
    let (mut compared, mut total, mut expected_total) = (0usize, 0f64, 0f64);
    let mut uncovered = Vec::new();
    for face in 0..6 {
        for y in 0..size {
            for x in 0..size {
                let i = face * texels + (y * size + x) as usize;
                let (p, n, albedo, omega) = expected_texel(face, x, y, size);
                if position[i][3] < 0.5 {
                    uncovered.push((face, x, y));
                    continue;
                }
                let e_flux = Vec3::from(albedo) * INTENSITY * omega;
                let g_flux = Vec3::from_slice(&flux[i][..3]);
                total += f64::from(g_flux.element_sum());
                expected_total += f64::from(e_flux.element_sum());
                // Texels next to a room edge may see the other wall (the centre ray and the
                // rasterised coverage differ by rounding there).
                let near_edge = (0..3).any(|k| {
                    let room = (Vec3::from(ROOM_MIN)[k], Vec3::from(ROOM_MAX)[k]);
                    let d = (p - Vec3::from(LIGHT)).length();
                    let margin = 1.5 * 2.0 / size as f32 * d;
                    let on_this = n[k] != 0.0;
                    !on_this && ((p[k] - room.0).abs() < margin || (p[k] - room.1).abs() < margin)
                });
                if near_edge {
                    continue;
                }
                compared += 1;
                let gp = Vec3::from_slice(&position[i][..3]);
                let gn = Vec3::from_slice(&normal[i][..3]);
                worst_p = worst_p.max((gp - p).length());
                worst_n = worst_n.max(1.0 - gn.normalize().dot(n));
                let scale = e_flux.max_element();
                worst_f = worst_f.max((g_flux - e_flux).abs().max_element() / scale);
                // The texel's direction lies in its own face.
                assert_eq!(cube_face(p - Vec3::from(LIGHT)), face, "({x}, {y})");
            }
        }
    }
    let total_error = (total - expected_total).abs() / expected_total;
    eprintln!(
        "{compared} texels compared: position {worst_p:e}, normal {worst_n:e}, flux {worst_f:e}; \
         total flux {total:.5} vs closed form {expected_total:.5} ({:.3} %)",
        100.0 * total_error
    );
    assert!(
        uncovered.is_empty(),
        "{} texels not covered although the room is closed: {:?}",
        uncovered.len(),
        &uncovered[..uncovered.len().min(20)]
    );
    assert!(compared > 4000, "{compared} texels compared");
    assert!(worst_p <= 1e-5, "position error {worst_p}");
    assert!(worst_n <= 1e-5, "normal error {worst_n}");
    assert!(worst_f <= 1.3e-3, "flux error {worst_f}");
    assert!(total_error <= 2.5e-4, "total flux {total_error}");
    // A grey room: the total flux is ρ I 4π exactly (the faces' solid angles add up to 4π).
    let grey = Scene {
        meshes: scene
            .meshes
            .iter()
            .map(|m| Mesh {
                material: Material::with_alpha([0.5; 3], 1.0),
                ..m.clone()
            })
            .collect(),
        ..scene.clone()
    };
    let (_, _, flux) = gpu_cube_rsm(&ctx, &grey, size);
    let sum: f64 = flux.iter().map(|f| f64::from(f[0])).sum();
    let sphere = 0.5 * f64::from(INTENSITY) * 4.0 * std::f64::consts::PI;
    let error = (sum - sphere).abs() / sphere;
    eprintln!(
        "grey room: Σ Φ = {sum:.5}, ρ I 4π = {sphere:.5} ({:.3} %)",
        100.0 * error
    );
    assert!(error <= 2e-4, "Σ Φ {sum} vs ρ I 4π {sphere}");
}

/// What the direct-light test counts in one view, away from the edges between surfaces
/// (where the CPU's pixel-centre ray and the rasteriser may pick different walls).
#[derive(Default)]
struct DirectCounts {
    /// Pixels compared (considered, not at a surface edge).
    compared: usize,
    /// Of those, lit/shadowed disagreements within 2 px of an exact shadow edge, and farther.
    near_shadow_edge: usize,
    farther: usize,
    /// Sum of squared sRGB8 errors and channels over the pixels both call lit.
    sum_sq: f64,
    channels: usize,
    /// Per wall: the GPU's and Lambert's summed light over the pixels both call lit, and the
    /// pixel count.
    walls: [(f64, f64, usize); 6],
}

/// Counts `m`'s pixels (a `size`-wide frame) as [`DirectCounts`] says.
fn direct_counts(m: &Measured, size: usize) -> DirectCounts {
    let at = |x: i64, y: i64| {
        let inside = (0..size as i64).contains(&x) && (0..size as i64).contains(&y);
        inside.then(|| m.pixels[y as usize * size + x as usize].as_ref())
    };
    let same_surface = |a: &Pixel, b: &Pixel| {
        a.normal.dot(b.normal) > 0.99 && a.normal.dot(a.position - b.position).abs() < 1e-3
    };
    let mut c = DirectCounts::default();
    for y in 0..size as i64 {
        for x in 0..size as i64 {
            let Some(Some(p)) = at(x, y) else { continue };
            // The frame is 8-bit: compare with the closed form clamped as the image is.
            let unshadowed = p.unshadowed.map(|v| v.min(1.0));
            let neighbours =
                |r: i64| (-r..=r).flat_map(move |dy| (-r..=r).map(move |dx| (x + dx, y + dy)));
            let edge = neighbours(1).any(|(nx, ny)| match at(nx, ny) {
                Some(Some(q)) => !same_surface(p, q),
                Some(None) => true,
                None => false,
            });
            if edge {
                continue;
            }
            c.compared += 1;
            let lum = |v: [f32; 3]| f64::from(v[0] + v[1] + v[2]);
            let gpu_lit = lum(p.gpu) > 0.5 * lum(unshadowed);
            if gpu_lit != p.visible {
                let near = neighbours(2)
                    .any(|(nx, ny)| matches!(at(nx, ny), Some(Some(q)) if q.visible != p.visible));
                if near {
                    c.near_shadow_edge += 1;
                } else {
                    c.farther += 1;
                }
            } else if p.visible {
                let (a, e) = (encode(&[p.gpu]), encode(&[unshadowed]));
                for k in 0..3 {
                    c.sum_sq += (f64::from(a[k]) - f64::from(e[k])).powi(2);
                }
                c.channels += 3;
                let w = &mut c.walls[wall_of(p.normal)];
                w.0 += lum(p.gpu);
                w.1 += lum(unshadowed);
                w.2 += 1;
            }
        }
    }
    c
}

/// Measured on lavapipe (96², RSM 64² per face), away from the edges between surfaces: view
/// `back` 8372 pixels compared, 183 shadowed by the CPU (the plate's shadow on the ceiling,
/// above the light), 6 lit/shadowed disagreements, all within 2 px of the shadow's edge, lit
/// RMSE 0.282 sRGB8 steps; view `front` 7959 compared, none shadowed, none disagree, lit RMSE
/// 0.274; per wall (both views) the GPU's direct light is 0.9986–1.0008 of Lambert's. With
/// shadow filter 3 (the default; 3 × 3, each face's texels clamped to the face): 8 and 0
/// disagreements, all within 2 px of the edge, lit RMSE 0.934 / 0.691 (the plate's penumbra,
/// and corner pixels the hard map left dark that the filter half lights), walls 0.9937–1.0008.
/// The same on a second host (AMD EPYC) within 0.01 of every RMSE. Bounds, both filters, 1.5×
/// the worst measured: 12 disagreements near a shadow edge, 1 farther, lit RMSE 1.4, each wall
/// 1 ± 1 % over at least 150 pixels; at least 150 shadowed pixels.
#[test]
fn a_point_light_lights_and_shadows_every_wall_of_a_closed_room() {
    let mut walls = [(0f64, 0f64, 0usize); 6];
    let mut shadowed = 0;
    for ((name, camera), filter) in cameras().into_iter().flat_map(|c| [(c, 1), (c, 3)]) {
        let name = format!("{name} filter {filter}");
        let label = format!("gi_point_direct_{}", name.replace(' ', "_"));
        let m = measure(&label, &room(camera, true), filter);
        let c = direct_counts(&m, 96);
        let rmse = (c.sum_sq / c.channels.max(1) as f64).sqrt();
        eprintln!(
            "{name}: {} pixels compared away from surface edges, {} CPU-shadowed in all, \
             {} disagree within 2 px of a shadow edge, {} farther; lit RMSE {rmse:.3}",
            c.compared, m.shadowed, c.near_shadow_edge, c.farther
        );
        let where_ = common::output_dir().join(format!("{label}.actual.png"));
        assert!(
            c.farther <= 1 && c.near_shadow_edge <= 12,
            "{name}: {} / {} pixels misclassified near / farther from a shadow edge (see {})",
            c.near_shadow_edge,
            c.farther,
            where_.display()
        );
        assert!(
            rmse <= 1.4,
            "{name}: lit RMSE {rmse:.3} > 1.4 (see {})",
            where_.display()
        );
        shadowed += m.shadowed;
        for (w, t) in walls.iter_mut().enumerate() {
            let v = c.walls[w];
            eprintln!(
                "{name}: wall {w}: {} lit pixels, GPU / Lambert {:.4}",
                v.2,
                v.0 / v.1.max(1e-12)
            );
            *t = (t.0 + v.0, t.1 + v.1, t.2 + v.2);
        }
    }
    for (w, (g, e, n)) in walls.iter().enumerate() {
        assert!(*n >= 150, "wall {w}: only {n} lit pixels");
        let ratio = g / e;
        assert!(
            (ratio - 1.0).abs() <= 0.01,
            "wall {w}: GPU / Lambert {ratio:.4} (see target/test-output/gi_point_direct_*.png)"
        );
    }
    assert!(
        shadowed >= 150,
        "the plate above the light casts no shadow on the ceiling ({shadowed} pixels)"
    );
}

/// The GI settings of the indirect test: the default pyramid gather over the six faces.
fn gi(gather: GatherMode) -> GiSettings {
    GiSettings {
        mode: GiMode::Shadowed,
        gather,
        rsm_size: 64,
        kernel: 16,
        dither: 2,
        rays: 9,
        grid: 16,
        ..GiSettings::default()
    }
}

const SIZE: u32 = 64;

/// What the indirect test measured in one view against R2.
struct IndirectErrors {
    rmse: f64,
    max: u8,
    /// Pixels R2 lights above 10 sRGB8 steps that the GPU leaves below 2.
    black: usize,
    /// Per wall, the mean linear luminance of the GPU and of R2 and the pixel count.
    walls: [(f64, f64, usize); 6],
}

fn indirect_errors(name: &str, scene: &Scene, gather: GatherMode) -> IndirectErrors {
    let ctx = context();
    let (frame, _) = common::gi_view(&ctx, scene, gi(gather), OutputView::Indirect, (SIZE, SIZE));
    let estimates = one_bounce_image(
        scene,
        &scene.camera,
        SIZE,
        SIZE,
        &OneBounceSettings {
            samples: 512,
            estimator: Estimator::Hemisphere,
            seed: 11,
        },
    );
    let linear: Vec<[f32; 3]> = estimates.iter().map(|e| e.radiance).collect();
    let expected = encode(&linear);
    // The max error bound the test states below (measured 75 back, 131 front; about 1.25×).
    let err = assert_close(name, SIZE, SIZE, &frame.rgba8, &expected, 164);
    let dir = common::output_dir();
    for (suffix, data) in [("actual", &frame.rgba8), ("expected", &expected)] {
        let path = dir.join(format!("{name}.{suffix}.png"));
        lamina::image::write_png(&path, SIZE, SIZE, data).expect("write test image");
    }
    let receivers =
        lamina_core::reference::indirect::cpu_receivers(scene, &scene.camera, SIZE, SIZE);
    let mut walls = [(0f64, 0f64, 0usize); 6];
    let mut black = 0;
    for (i, r) in receivers.iter().enumerate() {
        let Some(r) = r else { continue };
        let (g, e) = (&frame.rgba8[4 * i..4 * i + 3], &expected[4 * i..4 * i + 3]);
        if e.iter().any(|&c| c > 10) && g.iter().all(|&c| c < 2) {
            black += 1;
        }
        // Only the walls (not the plate, whose normal is vertical too: it lies inside).
        let inside = (0..3).all(|k| {
            let p = r.position[k];
            p > ROOM_MIN[k] + 1e-3 && p < ROOM_MAX[k] - 1e-3
        });
        if inside {
            continue;
        }
        let lum = |c: &[u8]| {
            c.iter()
                .map(|&v| f64::from(srgb_to_linear(f32::from(v) / 255.0)))
                .sum::<f64>()
        };
        let w = &mut walls[wall_of(r.normal)];
        w.0 += lum(g);
        w.1 += lum(e);
        w.2 += 1;
    }
    for w in &mut walls {
        if w.2 > 0 {
            w.0 /= w.2 as f64;
            w.1 /= w.2 as f64;
        }
    }
    IndirectErrors {
        rmse: common::surface_error(scene, (SIZE, SIZE), &frame.rgba8, &expected).rmse,
        max: err.max_abs,
        black,
        walls,
    }
}

/// Measured on lavapipe (64², RSM 64² per face, K 16, N 2, 9 rays, grid 16, mode shadowed; R2
/// with 512 hemisphere samples per pixel, whose noise is part of the error): the pyramid
/// gather's RMSE 5.32 / 6.08 sRGB8 steps (views back / front), max 75 / 131 (single pixels at
/// the room's edges, where the low-resolution gather mixes two walls); 0 / 3 pixels that R2
/// lights above 10 steps left below 2; each wall's mean linear light within 2.3 % of R2's
/// (0.977–1.021); the falloff from the +X wall (0.7 m from the light) to the −X wall (1.3 m):
/// GPU 1.190, R2 1.184. The local kernel (`--gather local`, the talk's): RMSE 91.6 / 84.1,
/// 2910 / 2780 pixels left black (each receiver sees only the kernel around its projection
/// into its own face). The same on a second host (AMD EPYC). Bounds: RMSE 8.5 (1.4× the
/// front's), max 164 (1.25×), black ≤ 6, walls 4.5 %, falloff ratio within 1 % of R2's (1.5–2×
/// the measured); the local kernel's RMSE at least 3× the pyramid's.
#[test]
fn a_point_light_bounces_onto_every_wall_like_r2() {
    let mut walls = [(0f64, 0f64, 0usize); 6];
    for (name, camera) in cameras() {
        let scene = room(camera, true);
        let label = format!("gi_point_indirect_{name}");
        let m = indirect_errors(&label, &scene, GatherMode::Pyramid);
        let local = indirect_errors(
            &format!("gi_point_indirect_local_{name}"),
            &scene,
            GatherMode::Local,
        );
        eprintln!(
            "{name}: pyramid RMSE {:.2}, max {}, {} left black; local RMSE {:.2}, max {}, {} left black",
            m.rmse, m.max, m.black, local.rmse, local.max, local.black
        );
        for (w, (g, e, n)) in m.walls.iter().enumerate() {
            eprintln!("{name}: wall {w}: {n} pixels, GPU {g:.4}, R2 {e:.4}");
        }
        let where_ = common::output_dir().join(format!("{label}.actual.png"));
        assert!(
            m.rmse <= 8.5 && m.max <= 164,
            "{name}: RMSE {:.2}, max {} (see {})",
            m.rmse,
            m.max,
            where_.display()
        );
        assert!(
            m.black <= 6,
            "{name}: {} pixels R2 lights are black",
            m.black
        );
        assert!(
            local.rmse >= 3.0 * m.rmse,
            "{name}: the local kernel ({:.2}) is as close as the pyramid ({:.2})",
            local.rmse,
            m.rmse
        );
        for (w, (g, _, n)) in m.walls.iter().enumerate() {
            let e = m.walls[w].1;
            let t = &mut walls[w];
            t.0 += g * *n as f64;
            t.1 += e * *n as f64;
            t.2 += n;
        }
    }
    for (w, (g, e, n)) in walls.iter().enumerate() {
        assert!(*n >= 100, "wall {w}: only {n} pixels seen");
        let (g, e) = (g / *n as f64, e / *n as f64);
        assert!(e > 0.0, "wall {w}: R2 has no light");
        assert!(
            (g / e - 1.0).abs() <= 0.045,
            "wall {w}: GPU mean {g:.4} vs R2 {e:.4}"
        );
    }
    let mean = |w: usize| {
        (
            walls[w].0 / walls[w].2 as f64,
            walls[w].1 / walls[w].2 as f64,
        )
    };
    let ((g_near, e_near), (g_far, e_far)) = (mean(1), mean(0));
    let (g_ratio, e_ratio) = (g_near / g_far, e_near / e_far);
    eprintln!("falloff +X / −X wall: GPU {g_ratio:.3}, R2 {e_ratio:.3}");
    assert!(
        (g_ratio / e_ratio - 1.0).abs() <= 0.01,
        "falloff GPU {g_ratio:.3} vs R2 {e_ratio:.3}"
    );
}

/// A cube RSM that does not fit the device is an error naming the setting and the limit,
/// before the frame's GPU work: on a device opened on the same adapter with
/// `max_texture_array_layers` 5 (a point light needs 6) and `max_texture_dimension_2d` 256,
/// the point light's frame fails with the light count's error, and an RSM of 512² fails at
/// `Renderer::new` with the RSM size's. (On lavapipe's own limits neither can happen: they
/// allow 2048 layers, above the 48 of eight point lights, and 16384², above the settings' own
/// cap of 4096.)
#[test]
fn a_cube_rsm_beyond_the_texture_limits_is_an_error() {
    let adapter = context().adapter;
    let limits = wgpu::Limits {
        max_texture_array_layers: 5,
        max_texture_dimension_2d: 256,
        ..adapter.limits()
    };
    let ctx = Context::open_with_limits(adapter, limits).expect("a constrained device");
    let scene = room(cameras()[0].1, false);
    let with_rsm = |rsm_size: u32| lamina::Settings {
        gi: GiSettings {
            rsm_size,
            kernel: 16,
            ..gi(GatherMode::Pyramid)
        },
        ..settings(32, 32)
    };
    let mut renderer = Renderer::new(&ctx, with_rsm(64)).expect("a 64² RSM fits");
    let gpu_scene = renderer.upload(&ctx, &scene).expect("upload");
    let Err(e) = renderer.render(&ctx, &gpu_scene, &scene.camera) else {
        panic!("six layers rendered on a device with five");
    };
    let text = e.to_string();
    eprintln!("{text}");
    assert!(
        matches!(
            e,
            lamina::Error::InvalidSetting {
                setting: lamina::Setting::Lights,
                ..
            }
        ) && text.contains("6 RSM layers")
            && text.contains("max_texture_array_layers 5"),
        "{text}"
    );
    let Err(e) = Renderer::new(&ctx, with_rsm(512)) else {
        panic!("a 512² RSM was accepted on a device of 256²");
    };
    let text = e.to_string();
    eprintln!("{text}");
    assert!(
        matches!(
            e,
            lamina::Error::InvalidSetting {
                setting: lamina::Setting::RsmSize,
                ..
            }
        ) && text.contains("max_texture_dimension_2d 256"),
        "{text}"
    );
    assert!(ctx.check_faults().is_ok(), "no GPU error was raised");
}
