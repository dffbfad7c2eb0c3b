use super::*;
use crate::reference::test_support::{
    form_factor_corner, lit_perpendicular_patch, perpendicular_form_factor, rect, scene_of,
};
use crate::scene::procedural::quad;
use crate::scene::Material;
use glam::{Mat4, Vec4};

/// A square of side `2·half` centred at `center`, facing `+Y` (`up = true`) or `−Y`.
fn horizontal(center: Vec3, half: f32, up: bool, material: Material) -> Mesh {
    let mut mesh = quad([0.0; 3], half, material);
    let turn = if up { -90f32 } else { 90f32 };
    mesh.transform_by(&(Mat4::from_translation(center) * Mat4::from_rotation_x(turn.to_radians())));
    mesh
}

fn coloured(c: [f32; 3]) -> Material {
    Material::with_alpha(c, 1.0)
}

/// The form factor to a centred square of side `2·half` at height `h`.
fn form_factor_square(half: f64, h: f64) -> f64 {
    4.0 * form_factor_corner(half, half, h)
}

fn full_kernel(rsm_size: u32) -> GiSettings {
    GiSettings {
        rsm_size,
        kernel: rsm_size * 2,
        distance_guard: 1e-4,
        ..GiSettings::default()
    }
}

fn total_flux(rsm: &RsmImage) -> Vec3 {
    rsm.texels.iter().flatten().map(|v| v.flux).sum()
}

#[test]
fn directional_rsm_flux_is_albedo_times_radiance_times_projected_area() {
    let light = Light::Directional {
        direction: [0.6, -0.8, 0.0],
        color: [1.0, 0.5, 0.25],
        intensity: 2.0,
    };
    let albedo = [0.5, 0.6, 0.7];
    for (turn, tolerance) in [(0.0f32, 1e-3), (30.0, 0.02)] {
        let mut floor = horizontal(Vec3::ZERO, 1.0, true, coloured(albedo));
        floor.transform([0.0; 3], [1.0; 3], turn);
        let scene = scene_of(vec![floor], vec![light.clone()]);
        let (min, max) = scene.bounds().unwrap();
        let projection = LightProjection::for_light(&light, min, max).unwrap();
        let rsm = cpu_rsm(&scene, &projection, &light, 64);
        // Φ summed over the map = albedo × E × (area 4 × cos θ = 0.8).
        let expected = Vec3::from(albedo) * Vec3::new(2.0, 1.0, 0.5) * 4.0 * 0.8;
        let got = total_flux(&rsm);
        let error = ((got - expected) / expected).abs().max_element();
        assert!(error < tolerance, "turn {turn}: {got} vs {expected}");
        // Normals face the light; positions lie on the floor.
        for vpl in rsm.texels.iter().flatten() {
            assert!((vpl.normal - Vec3::Y).length() < 1e-5);
            assert!(vpl.position.y.abs() < 1e-5);
        }
    }
}

/// Moving the whole scene — the spot and its floor — moves nothing in the RSM's light: the
/// total flux is the same, and every VPL moves with the scene. (The distance in a texel's area
/// is the light's to the surface; the test above, with the light over the origin, cannot tell
/// `|light − hit|` from `|light + hit|`.)
#[test]
fn the_spot_rsm_moves_with_its_scene() {
    let rsm_at = |offset: Vec3| {
        let light = Light::Spot {
            position: (offset + Vec3::new(0.3, 3.0, -0.2)).into(),
            direction: [0.1, -1.0, 0.05],
            color: [1.0; 3],
            intensity: 10.0,
            cone_degrees: 30.0,
        };
        let floor = horizontal(offset, 10.0, true, coloured([0.5; 3]));
        let scene = scene_of(vec![floor], vec![light.clone()]);
        let (min, max) = scene.bounds().unwrap();
        let projection = LightProjection::for_light(&light, min, max).unwrap();
        cpu_rsm(&scene, &projection, &light, 48)
    };
    let here = rsm_at(Vec3::ZERO);
    let offset = Vec3::new(4.0, 1.5, -3.0);
    let there = rsm_at(offset);
    let (a, b) = (total_flux(&here).x, total_flux(&there).x);
    assert!(a > 0.0 && ((a - b) / a).abs() < 1e-6, "{a} vs {b}");
    let (mut moved, mut flux) = (0.0f32, 0.0f32);
    for (p, q) in here.texels.iter().zip(&there.texels) {
        match (p, q) {
            (Some(p), Some(q)) => {
                moved = moved.max((p.position + offset - q.position).length());
                flux = flux.max((p.flux - q.flux).length() / a);
            }
            (None, None) => {}
            _ => panic!("a texel lit in one scene and empty in the other"),
        }
    }
    eprintln!("total {a} vs {b}; worst texel moved {moved:e} m off, flux {flux:e} of the total");
    assert!(moved < 1e-5 && flux < 4e-8, "{moved} {flux}");
}

#[test]
fn spot_rsm_flux_matches_the_irradiance_integrated_over_the_floor() {
    let (height, intensity, cone) = (3.0f32, 10.0f32, 30.0f32);
    let light = Light::Spot {
        position: [0.0, height, 0.0],
        direction: [0.0, -1.0, 0.0],
        color: [1.0; 3],
        intensity,
        cone_degrees: cone,
    };
    // The floor faces away from the light: the RSM flips its normal toward the light.
    let floor = horizontal(Vec3::ZERO, 10.0, false, coloured([0.5; 3]));
    let scene = scene_of(vec![floor], vec![light.clone()]);
    let (min, max) = scene.bounds().unwrap();
    let projection = LightProjection::for_light(&light, min, max).unwrap();
    let rsm = cpu_rsm(&scene, &projection, &light, 96);
    assert!(
        rsm.texels.iter().all(Option::is_some),
        "the floor fills the map"
    );
    assert!(rsm
        .texels
        .iter()
        .flatten()
        .all(|v| (v.normal - Vec3::Y).length() < 1e-5));
    // Independently, in world space: 0.5 × ∫ E(x) cos θ(x) dA over the part of the floor in
    // the light's frustum (|x|, |z| ≤ h tan r, r the cone with its smooth edge, out to
    // cos r = cos(cone) − 0.02: the map's field of view is 2r), with E the spot's I × cone / d²
    // and cos θ = h / d, by the midpoint rule on a fine grid.
    let n = 1200;
    let reach = ((cone as f64).to_radians().cos() - 0.02).acos();
    let half = (height as f64) * reach.tan();
    let cell = 2.0 * half / n as f64;
    let mut integral = 0.0f64;
    for i in 0..n {
        for j in 0..n {
            let x = -half + (i as f64 + 0.5) * cell;
            let z = -half + (j as f64 + 0.5) * cell;
            let p = [x as f32, 0.0, z as f32];
            let e = light_radiance_at(&light, p)[0] as f64;
            let d = (x * x + z * z + (height as f64).powi(2)).sqrt();
            integral += e * (height as f64 / d) * cell * cell;
        }
    }
    let expected = 0.5 * integral;
    let got = total_flux(&rsm).x as f64;
    assert!(
        ((got - expected) / expected).abs() < 0.01,
        "{got} vs {expected}"
    );
}

/// A patch of side `2·half` at height `h`, facing down, lit from below with radiance `E`: at a
/// receiver below its centre, facing up, the indirect light is `ρ_p ρ_L E F` with `F` the
/// form factor to the patch; a blocker of half side `b` at height `h/2` hides the form factor
/// of a patch of half side `2b`.
#[test]
fn indirect_light_under_a_patch_is_the_form_factor_closed_form() {
    let (h, half, e) = (1.0f32, 0.8f32, 3.0f32);
    let (rho_l, rho_p) = (0.6f32, 0.5f32);
    let light = Light::Directional {
        direction: [0.0, 1.0, 0.0],
        color: [1.0; 3],
        intensity: e,
    };
    let patch = horizontal(Vec3::new(0.0, h, 0.0), half, false, coloured([rho_l; 3]));
    let scene = scene_of(vec![patch], vec![light.clone()]);
    let (min, max) = scene.bounds().unwrap();
    let projection = LightProjection::for_light(&light, min, max).unwrap();
    let size = 64;
    let rsm = cpu_rsm(&scene, &projection, &light, size);
    let receiver = Receiver {
        position: Vec3::ZERO,
        normal: Vec3::Y,
        albedo: Vec3::splat(rho_p),
        lit: true,
    };
    let settings = full_kernel(size);
    let rsms = std::slice::from_ref(&rsm);
    let unshadowed = indirect(&[Some(receiver)], rsms, &settings, Visibility::Unshadowed)[0];
    let f = form_factor_square(half as f64, h as f64);
    let expected = (rho_p * rho_l * e) as f64 * f;
    let error = (unshadowed[0] as f64 - expected).abs() / expected;
    assert!(error < 2e-3, "{unshadowed:?} vs {expected} (F = {f})");

    // A blocker square of half side b at h/2 (not in the scene, so not in the RSM).
    let b = 0.25f32;
    let blocker = horizontal(Vec3::new(0.0, h / 2.0, 0.0), b, true, coloured([1.0; 3]));
    let bvh = Bvh::new(triangles_of(&scene_of(vec![blocker], vec![]), |_| true).0);
    let shadowed = indirect(&[Some(receiver)], rsms, &settings, Visibility::Exact(&bvh))[0];
    let hidden = form_factor_square(2.0 * b as f64, h as f64);
    let expected_shadowed = (rho_p * rho_l * e) as f64 * (f - hidden);
    let error = (shadowed[0] as f64 - expected_shadowed).abs() / expected_shadowed;
    assert!(error < 0.02, "{shadowed:?} vs {expected_shadowed}");

    // An unlit receiver and the background get nothing; distance guard clamps near VPLs.
    let unlit = Receiver {
        lit: false,
        ..receiver
    };
    assert_eq!(
        indirect(
            &[Some(unlit), None],
            rsms,
            &settings,
            Visibility::Unshadowed
        ),
        vec![[0.0; 3]; 2]
    );
    let guarded = GiSettings {
        distance_guard: 3.0,
        ..settings
    };
    let clamped = indirect(&[Some(receiver)], rsms, &guarded, Visibility::Unshadowed)[0];
    // Every VPL is within 3 of the receiver: the term is Φ cos cos / 9 exactly.
    let by_hand: f32 = rsm
        .texels
        .iter()
        .flatten()
        .map(|v| {
            let d = v.position - receiver.position;
            let dir = d.normalize();
            v.flux.x * dir.y.max(0.0) * (-dir.y).min(0.0).abs() / 9.0
        })
        .sum::<f32>()
        * rho_p
        / PI;
    assert!(
        (clamped[0] - by_hand).abs() <= 1e-5 * by_hand,
        "{clamped:?} {by_hand}"
    );
}

/// Perpendicular planes, patch off axis ([`crate::reference::test_support::PERPENDICULAR_PATCH`]):
/// `cos θ_p ≠ cos θ_L` at every VPL, and R1 with a kernel over the whole map gives
/// `ρ_p ρ_L e cos θ_l F`, `F` by Lambert's contour formula; squaring either cosine misses by
/// 19 % or more.
#[test]
fn indirect_light_from_a_perpendicular_patch_has_both_cosines() {
    let (e, rho_l, rho_p) = (2.0f32, 0.8f32, 0.7f32);
    let (scene, cos_l) = lit_perpendicular_patch(e, rho_l);
    let light = scene.lights[0].clone();
    // The map spans the patch and the receiver, so that the receiver projects into it.
    let (min, max) = scene.bounds().unwrap();
    let (min, max) = (
        Vec3::from(min).min(Vec3::ZERO),
        Vec3::from(max).max(Vec3::ZERO),
    );
    let projection = LightProjection::for_light(&light, min.into(), max.into()).unwrap();
    let size = 256;
    let rsm = cpu_rsm(&scene, &projection, &light, size);
    let receiver = Receiver {
        position: Vec3::ZERO,
        normal: Vec3::Y,
        albedo: Vec3::splat(rho_p),
        lit: true,
    };
    let got = indirect(
        &[Some(receiver)],
        std::slice::from_ref(&rsm),
        &full_kernel(size),
        Visibility::Unshadowed,
    )[0][0] as f64;
    let expected = (rho_p * rho_l * e) as f64 * cos_l * perpendicular_form_factor();
    let error = (got - expected).abs() / expected;
    eprintln!(
        "perpendicular patch: R1 {got:.6} vs {expected:.6} ({:.3} %)",
        100.0 * error
    );
    // What is left is the map's discretisation of the patch's edges. Measured: 0.06 % at 256
    // texels (1.3 % at 64, 0.64 % at 192, 0.12 % at 512); a squared cosine is 19 % off.
    assert!(error < 0.01, "{got} vs {expected}");
}

/// A 5 × 5 map of a straight-down light over `[−1, 1]²`, with a hand-placed VPL at every
/// texel: 1 above the plane y = 0 over the texel's centre, facing down, of flux `2^index`, so
/// that each texel's share of a sum is identifiable.
fn hand_placed_map() -> RsmImage {
    let light = Light::Directional {
        direction: [0.0, -1.0, 0.0],
        color: [1.0; 3],
        intensity: 1.0,
    };
    let projection =
        LightProjection::for_light(&light, [-1.0, 0.0, -1.0], [1.0, 1.0, 1.0]).unwrap();
    let size = 5u32;
    let texels = (0..size * size)
        .map(|i| {
            let (tx, ty) = (i % size, i / size);
            let (origin, _) = projection.texel_ray([tx, ty], size);
            Some(Vpl {
                position: Vec3::new(origin.x, 1.0, origin.z),
                normal: -Vec3::Y,
                flux: Vec3::splat(2f32.powi(i as i32)),
            })
        })
        .collect();
    RsmImage {
        size,
        projection,
        texels,
    }
}

/// A receiver on the plane y = 0 under texel `texel` of [`hand_placed_map`], facing up, of
/// albedo π (so that `ρ_p / π = 1`).
fn receiver_under(rsm: &RsmImage, texel: [u32; 2]) -> Receiver {
    let (origin, _) = rsm.projection.texel_ray(texel, rsm.size);
    Receiver {
        position: Vec3::new(origin.x, 0.0, origin.z),
        normal: Vec3::Y,
        albedo: Vec3::splat(PI),
        lit: true,
    }
}

/// The closed form of the VPL terms of `texels` of [`hand_placed_map`] at `at`: the planes
/// are parallel, so `cos θ_p = cos θ_L = d_y / |d|` and each term is `Φ d_y² / |d|⁴`.
fn parallel_terms(rsm: &RsmImage, at: &Receiver, texels: &[u32]) -> f32 {
    texels
        .iter()
        .map(|&i| {
            let vpl = rsm.texels[i as usize].unwrap();
            let d = vpl.position - at.position;
            let c = d.normalize().y;
            vpl.flux.x * c * c / d.length_squared()
        })
        .sum()
}

/// Settings for `rsm` with a kernel of 3 and a distance guard far below its texels' spacing.
fn kernel_of_3(rsm: &RsmImage) -> GiSettings {
    GiSettings {
        rsm_size: rsm.size,
        kernel: 3,
        distance_guard: 1e-4,
        ..GiSettings::default()
    }
}

/// With a kernel of 3 around a corner texel of [`hand_placed_map`], only the 2 × 2 texels
/// inside the map count; an even kernel of 2 runs `−K/2 ..= K/2 − 1`.
#[test]
fn the_kernel_is_centred_on_the_receiver_texel_and_clipped_to_the_map() {
    let rsm = hand_placed_map();
    let settings = kernel_of_3(&rsm);
    let check = |at: Receiver, settings: &GiSettings, expected_texels: [u32; 4]| {
        let got = indirect(
            &[Some(at)],
            std::slice::from_ref(&rsm),
            settings,
            Visibility::Unshadowed,
        )[0][0];
        let expected = parallel_terms(&rsm, &at, &expected_texels);
        assert!(
            (got - expected).abs() <= 1e-4 * expected,
            "{got} vs {expected}"
        );
    };
    // Offsets −1..=1 around texel (0, 0): texels (0,0), (1,0), (0,1), (1,1) = indices 0, 1, 5, 6.
    check(receiver_under(&rsm, [0, 0]), &settings, [0, 1, 5, 6]);
    // K = 2 at texel (2, 2) takes texels 1..=2 per axis.
    let settings = GiSettings {
        kernel: 2,
        dither: 1,
        ..settings
    };
    check(receiver_under(&rsm, [2, 2]), &settings, [6, 7, 11, 12]);
}

/// The dithered estimator at screen position `(sx, sy)` keeps exactly the kernel offsets with
/// `(ox − sx) mod N = 0` and `(oy − sy) mod N = 0`, scaled by `N²`: with `N = 3`, `K = 3`
/// around texel (2, 2) of [`hand_placed_map`] and the receiver at index 6 of a 4-wide image
/// (`sx = 2`, `sy = 1`), that is offset (−1, 1) alone: texel (1, 3), index 16, times 9.
#[test]
fn the_dithered_estimator_keeps_the_offsets_of_its_screen_position() {
    let rsm = hand_placed_map();
    let settings = GiSettings {
        rsm_size: rsm.size,
        kernel: 3,
        dither: 3,
        distance_guard: 1e-4,
        ..GiSettings::default()
    };
    let at = receiver_under(&rsm, [2, 2]);
    let mut receivers = vec![None; 7];
    receivers[6] = Some(at);
    let got = indirect_dithered(&receivers, 4, std::slice::from_ref(&rsm), &settings);
    let expected = 9.0 * parallel_terms(&rsm, &at, &[16]);
    assert!(
        (got[6][0] - expected).abs() <= 1e-5 * expected,
        "{} vs {expected}",
        got[6][0]
    );
    assert!(got[..6].iter().all(|&c| c == [0.0; 3]), "{got:?}");
}

fn lit_floor_scene() -> (Scene, Light) {
    let light = Light::Spot {
        position: [0.0, 2.5, 0.0],
        direction: [0.2, -1.0, 0.1],
        color: [1.0, 0.9, 0.8],
        intensity: 12.0,
        cone_degrees: 45.0,
    };
    let floor = horizontal(Vec3::ZERO, 2.0, true, coloured([0.7; 3]));
    let wall = {
        let mut m = quad([0.0, 1.0, -1.0], 1.0, coloured([0.9, 0.2, 0.1]));
        m.name = "wall".into();
        m
    };
    let mut scene = scene_of(vec![floor, wall], vec![light.clone()]);
    scene.camera = Camera {
        eye: [0.0, 2.0, 3.5],
        target: [0.0, 0.3, 0.0],
        ..Camera::default()
    };
    (scene, light)
}

#[test]
fn the_dithered_subset_averages_to_the_full_kernel() {
    let (scene, light) = lit_floor_scene();
    let (min, max) = scene.bounds().unwrap();
    let projection = LightProjection::for_light(&light, min, max).unwrap();
    let rsm = cpu_rsm(&scene, &projection, &light, 32);
    let rsms = std::slice::from_ref(&rsm);
    let settings = GiSettings {
        rsm_size: 32,
        kernel: 20,
        dither: 4,
        ..GiSettings::default()
    };
    let n = settings.dither as usize;
    // One receiver at every one of the N × N screen positions: the mean is the full kernel.
    let receiver = Receiver {
        position: Vec3::new(0.3, 0.0, 0.2),
        normal: Vec3::Y,
        albedo: Vec3::splat(0.8),
        lit: true,
    };
    let block = vec![Some(receiver); n * n];
    let dithered = indirect_dithered(&block, n as u32, rsms, &settings);
    let full = indirect(&block[..1], rsms, &settings, Visibility::Unshadowed)[0];
    let mean = dithered.iter().map(|&c| Vec3::from(c)).sum::<Vec3>() / (n * n) as f32;
    assert!(full[0] > 0.0);
    assert!(
        ((mean - Vec3::from(full)).abs() / Vec3::from(full)).max_element() < 1e-5,
        "{mean} vs {full:?}"
    );
    // The subsets differ (the estimator is not trivially the full sum).
    assert!(dithered
        .iter()
        .any(|&c| (c[0] - full[0]).abs() > 0.05 * full[0]));

    // On a flat floor lit by a wall held 1 unit above it (no near field): over each N × N
    // block of pixels whose receivers share one centre texel, the mean of the dithered
    // estimates is close to the mean of the full kernel (the receivers differ by less than a
    // texel). Blocks whose centre texels differ are left out: there the subsets shift with the
    // kernel and the identity does not hold.
    let (mut scene, _) = lit_floor_scene();
    let light = Light::Spot {
        position: [0.0, 2.5, 0.5],
        direction: [0.0, -1.0, -0.8],
        color: [1.0; 3],
        intensity: 12.0,
        cone_degrees: 50.0,
    };
    scene.meshes[1] = quad([0.0, 2.0, -1.5], 1.0, coloured([0.9, 0.2, 0.1]));
    let (min, max) = scene.bounds().unwrap();
    let projection = LightProjection::for_light(&light, min, max).unwrap();
    let settings = GiSettings {
        rsm_size: 16,
        kernel: 12,
        ..settings
    };
    let rsm = cpu_rsm(&scene, &projection, &light, 16);
    let rsms = std::slice::from_ref(&rsm);
    let (w, h) = (96u32, 96u32);
    let receivers = cpu_receivers(&scene, &scene.camera, w, h);
    let dithered = indirect_dithered(&receivers, w, rsms, &settings);
    let full = indirect(&receivers, rsms, &settings, Visibility::Unshadowed);
    let (mut err2, mut ref2, mut blocks) = (0.0f64, 0.0f64, 0);
    for by in 0..(h as usize / n) {
        for bx in 0..(w as usize / n) {
            let idx: Vec<usize> = (0..n * n)
                .map(|k| (by * n + k / n) * w as usize + bx * n + k % n)
                .collect();
            let centres: Option<Vec<_>> = idx
                .iter()
                .map(|&i| {
                    let r = receivers[i]?;
                    projection.rsm_texel(r.position.into(), 16)
                })
                .collect();
            match centres {
                Some(c) if c.iter().all(|&t| t == c[0]) => {}
                _ => continue,
            }
            let avg = |img: &[[f32; 3]]| {
                idx.iter().map(|&i| img[i][0] as f64).sum::<f64>() / idx.len() as f64
            };
            let (d, f) = (avg(&dithered), avg(&full));
            err2 += (d - f).powi(2);
            ref2 += f * f;
            blocks += 1;
        }
    }
    let relative_rmse = (err2 / ref2).sqrt();
    eprintln!("dithered vs full over {blocks} blocks: relative RMSE {relative_rmse:.4}");
    assert!(blocks > 20, "{blocks}");
    // Measured: 42 blocks, relative RMSE 0.039 (what remains is the receivers' spread within
    // a block, correlated with their subsets).
    assert!(
        relative_rmse < 0.06,
        "block-averaged dithered vs full: relative RMSE {relative_rmse}"
    );
}

#[test]
fn receivers_follow_the_wgpu_pixel_convention_and_the_mesh_rules() {
    let camera = Camera {
        eye: [0.3, 4.0, 0.2],
        target: [0.0, 0.0, 0.0],
        up: [0.0, 0.0, -1.0],
        fov_y_degrees: 50.0,
        near: 0.5,
        far: 10.0,
    };
    // A floor facing down (its normals flip to face the eye), an unlit square on it, and a
    // transparent square above both (ignored).
    let floor = horizontal(Vec3::ZERO, 3.0, false, coloured([0.2, 0.4, 0.6]));
    let mut unlit = horizontal(
        Vec3::new(0.5, 0.01, 0.5),
        0.4,
        true,
        coloured([1.0, 0.0, 0.0]),
    );
    unlit.material.unlit = true;
    let glass = horizontal(
        Vec3::new(0.0, 1.0, 0.0),
        3.0,
        true,
        Material::with_alpha([0.0, 1.0, 0.0], 0.5),
    );
    let scene = scene_of(vec![floor, unlit, glass], vec![]);
    let (w, h) = (24u32, 16u32);
    let receivers = cpu_receivers(&scene, &camera, w, h);
    let view_proj = camera.view_projection(w as f32 / h as f32);
    let mut seen_unlit = 0;
    for (i, r) in receivers.iter().enumerate() {
        let r = r.expect("the floor covers the frame");
        let (x, y) = (i as u32 % w, i as u32 / w);
        let clip = view_proj * Vec4::from((r.position, 1.0));
        let ndc = clip.truncate() / clip.w;
        let expected = [
            (x as f32 + 0.5) / w as f32 * 2.0 - 1.0,
            1.0 - (y as f32 + 0.5) / h as f32 * 2.0,
        ];
        assert!(
            (ndc.x - expected[0]).abs() < 1e-4 && (ndc.y - expected[1]).abs() < 1e-4,
            "{ndc} {expected:?}"
        );
        assert!((r.normal - Vec3::Y).length() < 1e-5, "normal faces the eye");
        if r.lit {
            assert!(r.position.y.abs() < 1e-5);
            assert_eq!(r.albedo, Vec3::new(0.2, 0.4, 0.6));
        } else {
            seen_unlit += 1;
            assert_eq!(r.albedo, Vec3::new(1.0, 0.0, 0.0));
        }
    }
    assert!(seen_unlit > 0);
    // Beyond the far plane: nothing.
    let short = Camera { far: 3.0, ..camera };
    assert!(cpu_receivers(&scene, &short, 4, 4)
        .iter()
        .all(Option::is_none));
}

/// A mesh whose vertex normals are zero gets its triangles' geometric normal, facing the eye:
/// the tilted square with corner (−1, 0.5, −2) and edges (2, 0, 0) and (0, 1.2, 1.6) has the
/// normal (2, 0, 0) × (0, 1.2, 1.6) / 4 = (0, −0.8, 0.6), toward an eye at (0, 0, 2).
#[test]
fn receivers_without_vertex_normals_get_the_geometric_normal() {
    let mut tilted = rect(
        Vec3::new(-1.0, 0.5, -2.0),
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(0.0, 1.2, 1.6),
        0.5,
    );
    tilted.normals = vec![[0.0; 3]; 4];
    let mut scene = scene_of(vec![tilted], vec![]);
    scene.camera = Camera {
        eye: [0.0, 0.0, 2.0],
        target: [0.0, 1.1, -1.2],
        ..Camera::default()
    };
    let receivers = cpu_receivers(&scene, &scene.camera, 8, 8);
    let hits: Vec<Receiver> = receivers.into_iter().flatten().collect();
    assert!(hits.len() > 16, "{}", hits.len());
    for r in hits {
        assert!(
            (r.normal - Vec3::new(0.0, -0.8, 0.6)).length() < 1e-5,
            "{}",
            r.normal
        );
    }
}

#[test]
fn blockers_are_the_opaque_meshes_and_block_exactly() {
    let (mut scene, light) = lit_floor_scene();
    // A transparent pane between the wall and the floor blocks nothing.
    scene.meshes.push(horizontal(
        Vec3::new(0.0, 0.5, 0.0),
        0.5,
        true,
        Material::with_alpha([1.0; 3], 0.3),
    ));
    let bvh = blocker_bvh(&scene);
    assert_eq!(bvh.triangles().len(), 4);
    let (min, max) = scene.bounds().unwrap();
    let projection = LightProjection::for_light(&light, min, max).unwrap();
    let rsm = cpu_rsm(&scene, &projection, &light, 16);
    let settings = full_kernel(16);
    let receivers = cpu_receivers(&scene, &scene.camera, 16, 16);
    let rsms = std::slice::from_ref(&rsm);
    let open = indirect(&receivers, rsms, &settings, Visibility::Unshadowed);
    let exact = indirect(&receivers, rsms, &settings, Visibility::Exact(&bvh));
    // Floor and wall see each other unobstructed: the exact visibility changes nothing.
    for (a, b) in open.iter().zip(&exact) {
        assert!((a[0] - b[0]).abs() <= 1e-6 * a[0].max(1e-6), "{a:?} {b:?}");
    }
    assert!(open.iter().any(|c| c[0] > 0.0));
    // With an opaque plate between them, some light is blocked and none is added.
    scene.meshes.pop();
    scene.meshes.push(horizontal(
        Vec3::new(0.0, 0.5, -0.5),
        0.4,
        true,
        coloured([1.0; 3]),
    ));
    let bvh = blocker_bvh(&scene);
    let exact = indirect(&receivers, rsms, &settings, Visibility::Exact(&bvh));
    assert!(open.iter().zip(&exact).all(|(a, b)| b[0] <= a[0] + 1e-6));
    assert!(open.iter().zip(&exact).any(|(a, b)| b[0] < 0.9 * a[0]));
}

/// [`every_texel`] sums all 25 texels of [`hand_placed_map`], each exactly as the closed form
/// of the parallel planes gives it, at a receiver under a corner texel, where a kernel of 3
/// sees only 4 of them; and a receiver far outside the map, which no kernel reaches, still gets
/// every texel's light.
#[test]
fn every_texel_reaches_every_receiver() {
    let rsm = hand_placed_map();
    let settings = kernel_of_3(&rsm);
    let all: Vec<u32> = (0..rsm.size * rsm.size).collect();
    let corner = receiver_under(&rsm, [0, 0]);
    let outside = Receiver {
        position: Vec3::new(9.0, 0.0, 0.0),
        ..corner
    };
    let rsms = std::slice::from_ref(&rsm);
    let got = every_texel(&[Some(corner), Some(outside), None], rsms, &settings);
    for (name, at, value) in [
        ("corner", corner, got[0][0]),
        ("outside", outside, got[1][0]),
    ] {
        let expected = parallel_terms(&rsm, &at, &all);
        assert!(
            (value - expected).abs() <= 1e-5 * expected,
            "{name}: {value} vs {expected}"
        );
    }
    assert_eq!(got[2], [0.0; 3]);
    let kernel = indirect(
        &[Some(corner), Some(outside)],
        rsms,
        &settings,
        Visibility::Unshadowed,
    );
    assert!(
        kernel[0][0] < 0.999 * got[0][0],
        "{} vs {}",
        kernel[0][0],
        got[0][0]
    );
    assert_eq!(
        kernel[1], [0.0; 3],
        "no kernel reaches a receiver outside the map"
    );
}

/// The parallel map hands out blocks as threads come free, yet every item lands in its own
/// slot, each exactly once, and the reported counts add up to the items (also for a count
/// that is not a multiple of the block, and for none).
#[test]
fn the_parallel_map_keeps_every_item_in_place_and_reports_them_all() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    for count in [0usize, 1, PARALLEL_BLOCK, 10 * PARALLEL_BLOCK + 7] {
        let reported = AtomicUsize::new(0);
        let calls = AtomicUsize::new(0);
        let got = parallel_map_reporting(
            count,
            |i| {
                calls.fetch_add(1, Ordering::Relaxed);
                (i as u64) * 7 + 3
            },
            &|n| {
                reported.fetch_add(n, Ordering::Relaxed);
            },
        );
        let expected: Vec<u64> = (0..count as u64).map(|i| i * 7 + 3).collect();
        assert_eq!(got, expected, "{count} items");
        assert_eq!(calls.load(Ordering::Relaxed), count, "each item once");
        assert_eq!(reported.load(Ordering::Relaxed), count, "reported");
    }
}
