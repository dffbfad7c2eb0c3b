use super::*;
use crate::gi::{direction_to_light, light_radiance_at, GiSettings, LightProjection};
use crate::reference::indirect::{blocker_bvh, cpu_rsm, indirect, Visibility};
use crate::reference::test_support::{
    form_factor_corner, form_factor_polygon, lit_perpendicular_patch, perpendicular_form_factor,
    rect, scene_of,
};
use crate::scene::{Material, Mesh};
use std::f64::consts::PI as PI64;

fn receiver(position: Vec3, normal: Vec3, albedo: f32) -> Receiver {
    Receiver {
        position,
        normal,
        albedo: Vec3::splat(albedo),
        lit: true,
    }
}

fn settings(samples: u32, estimator: Estimator) -> OneBounceSettings {
    OneBounceSettings {
        samples,
        estimator,
        ..OneBounceSettings::default()
    }
}

/// Prints and checks an estimate's red channel against `expected`: within 3 standard errors
/// and within `relative` of it. Returns the relative error.
fn check(name: &str, got: Estimate, expected: f64, relative: f64) -> f64 {
    let (value, se) = (got.radiance[0] as f64, got.std_error[0] as f64);
    let error = (value - expected).abs();
    eprintln!(
        "{name}: R2 {value:.6} ± {se:.6} vs {expected:.6}: error {:.3} σ, {:.4} %",
        error / se,
        100.0 * error / expected
    );
    assert!(error <= 3.0 * se, "{name}: {value} ± {se} vs {expected}");
    assert!(
        error <= relative * expected,
        "{name}: {value} vs {expected}: relative error {}",
        error / expected
    );
    error / expected
}

/// A square patch of half side 0.8 at height 1, facing down, albedo 0.6, lit from below by a
/// directional light of intensity `e` at 30° off the vertical (uniform `E_dir = π e cos 30°`).
fn lit_patch(e: f32) -> Scene {
    let patch = rect(
        Vec3::new(-0.8, 1.0, -0.8),
        Vec3::new(1.6, 0.0, 0.0),
        Vec3::new(0.0, 0.0, 1.6),
        0.6,
    );
    let light = Light::Directional {
        direction: [0.5, 0.75f32.sqrt(), 0.0],
        color: [1.0; 3],
        intensity: e,
    };
    scene_of(vec![patch], vec![light])
}

#[test]
fn a_receiver_under_a_lit_patch_gets_the_corner_form_factor() {
    let (e, rho_l, rho_p) = (3.0f64, 0.6f64, 0.5f64);
    let scene = lit_patch(e as f32);
    let r2 = OneBounce::new(&scene);
    // Radiance = ρ_p/π × E_ind, E_ind = π L_o F, L_o = ρ_L e cos 30°.
    let scale = rho_p * rho_l * e * 0.75f64.sqrt();
    // Centred: four corner rectangles 0.8 × 0.8. Off centre at (0.3, −0.2): 0.5 or 1.1 by 1.0
    // or 0.6.
    let c = form_factor_corner;
    let cases = [
        ("centred", Vec3::ZERO, 4.0 * c(0.8, 0.8, 1.0)),
        (
            "off-centre",
            Vec3::new(0.3, 0.0, -0.2),
            c(0.5, 1.0, 1.0) + c(0.5, 0.6, 1.0) + c(1.1, 1.0, 1.0) + c(1.1, 0.6, 1.0),
        ),
    ];
    for (stream, (name, at, f)) in cases.into_iter().enumerate() {
        let x = receiver(at, Vec3::Y, rho_p as f32);
        // Measured: centred, hemisphere 2.37 σ and 0.59 %, area 0.31 σ and 0.06 %, combined
        // 0.16 σ and 0.03 %; off centre, hemisphere 2.25 σ and 0.60 %, area 1.30 σ and
        // 0.31 %, combined 0.42 σ and 0.10 %.
        for (estimator, samples) in [
            (Estimator::Hemisphere, 200_000),
            (Estimator::Area, 40_000),
            (Estimator::Combined, 80_000),
        ] {
            let got = r2.estimate(&x, &settings(samples, estimator), stream as u64);
            check(&format!("{name} {estimator:?}"), got, scale * f, 0.01);
        }
    }
}

/// Perpendicular planes, patch off axis ([`PERPENDICULAR_PATCH`]): R2 gives
/// `ρ_p ρ_L e cos θ_l F` with `F` by Lambert's contour formula, which a formula squaring either
/// cosine misses by 19 % or more.
#[test]
fn a_receiver_perpendicular_to_a_lit_patch_gets_both_cosines() {
    let (e, rho_l, rho_p) = (2.0f64, 0.8f64, 0.7f64);
    let (scene, cos_l) = lit_perpendicular_patch(e as f32, rho_l as f32);
    // Measured: F = 0.05704.
    let f = perpendicular_form_factor();
    let expected = rho_p * rho_l * e * cos_l * f;
    let r2 = OneBounce::new(&scene);
    let x = receiver(Vec3::ZERO, Vec3::Y, rho_p as f32);
    // Measured: hemisphere 1.50 σ and 0.43 %, area 0.43 σ and 0.17 %, combined 1.68 σ and
    // 0.66 % (the patch fills a small part of the hemisphere, so the hemisphere estimator
    // needs many more samples).
    for (estimator, samples) in [
        (Estimator::Hemisphere, 2_000_000),
        (Estimator::Area, 40_000),
        (Estimator::Combined, 80_000),
    ] {
        let got = r2.estimate(&x, &settings(samples, estimator), 1);
        check(&format!("perpendicular {estimator:?}"), got, expected, 0.01);
    }
}

#[test]
fn blockers_between_the_patch_and_the_receiver_remove_their_light() {
    // The patch of `lit_patch`, lit instead by a point light 0.2 below its centre; blocker
    // plates at height 0.5, below the light, so they shadow nothing the light reaches, and the
    // side they show the receiver is unlit.
    let mut scene = lit_patch(1.0);
    scene.lights = vec![Light::Point {
        position: [0.0, 0.8, 0.0],
        color: [1.0; 3],
        intensity: 1.0,
    }];
    let plate = |x0: f32, x1: f32, half_z: f32| {
        rect(
            Vec3::new(x0, 0.5, -half_z),
            Vec3::new(0.0, 0.0, 2.0 * half_z),
            Vec3::new(x1 - x0, 0.0, 0.0),
            0.9,
        )
    };
    let x = receiver(Vec3::ZERO, Vec3::Y, 0.5);
    let run = |scene: &Scene, estimator| {
        OneBounce::new(scene).estimate(&x, &settings(100_000, estimator), 2)
    };
    for estimator in [Estimator::Hemisphere, Estimator::Area, Estimator::Combined] {
        let open = run(&scene, estimator);
        assert!(open.radiance[0] > 20.0 * open.std_error[0], "{open:?}");
        // The patch seen from the origin projects onto |x|, |z| ≤ 0.4 at height 0.5: a plate of
        // half side 0.5 hides all of it.
        let mut full = scene.clone();
        full.meshes.push(plate(-0.5, 0.5, 0.5));
        assert_eq!(run(&full, estimator), Estimate::default(), "{estimator:?}");
        // A plate over x ≥ 0 hides the half x > 0 of the patch; light, patch and receiver are
        // symmetric under x → −x, so exactly half the light is left.
        let mut half = scene.clone();
        half.meshes.push(plate(0.0, 0.6, 0.6));
        let half = run(&half, estimator);
        let ratio = half.radiance[0] / open.radiance[0];
        let sigma = ratio
            * ((half.std_error[0] / half.radiance[0]).powi(2)
                + (open.std_error[0] / open.radiance[0]).powi(2))
            .sqrt();
        eprintln!("{estimator:?}: half blocked / open = {ratio:.4} ± {sigma:.4}");
        // Measured: hemisphere 0.4955 ± 0.0070, area 0.5033 ± 0.0068, combined 0.5024 ±
        // 0.0069.
        assert!((ratio - 0.5).abs() <= 3.0 * sigma, "{ratio} ± {sigma}");
        assert!((ratio - 0.5).abs() <= 0.01, "{ratio}");
    }
}

#[test]
fn r2_agrees_with_r1_where_the_kernel_covers_every_lit_texel() {
    // A floor and a back wall, both lit by a directional light whose map covers the scene; R1
    // with a kernel twice the map sums every texel, so its only error is the map's
    // discretisation.
    let floor = rect(
        Vec3::new(-2.0, 0.0, -2.0),
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::new(4.0, 0.0, 0.0),
        0.7,
    );
    let mut wall = rect(
        Vec3::new(-2.0, 0.0, -2.0),
        Vec3::new(4.0, 0.0, 0.0),
        Vec3::new(0.0, 2.0, 0.0),
        0.5,
    );
    wall.material.base_color = [0.9, 0.3, 0.2, 1.0];
    let light = Light::Directional {
        direction: [0.3, -0.6, -0.7],
        color: [1.0, 0.9, 0.8],
        intensity: 2.0,
    };
    let scene = scene_of(vec![floor, wall], vec![light.clone()]);
    let (min, max) = scene.bounds().unwrap();
    let projection = LightProjection::for_light(&light, min, max).unwrap();
    let size = 128;
    let rsm = cpu_rsm(&scene, &projection, &light, size);
    let gi = GiSettings {
        rsm_size: size,
        kernel: 2 * size,
        distance_guard: 1e-4,
        ..GiSettings::default()
    };
    let receivers = [
        receiver(Vec3::new(0.0, 1.0, -2.0), Vec3::Z, 0.8),
        receiver(Vec3::new(1.2, 0.6, -2.0), Vec3::Z, 0.8),
        receiver(Vec3::new(0.0, 0.0, -1.0), Vec3::Y, 0.8),
        receiver(Vec3::new(-1.0, 0.0, 0.5), Vec3::Y, 0.8),
        receiver(Vec3::new(1.5, 0.0, -1.2), Vec3::Y, 0.8),
    ]
    .map(Some);
    let bvh = blocker_bvh(&scene);
    let r1 = indirect(
        &receivers,
        std::slice::from_ref(&rsm),
        &gi,
        Visibility::Exact(&bvh),
    );
    let r2 = one_bounce(
        &scene,
        &receivers,
        &settings(300_000, Estimator::Hemisphere),
    );
    // Independently, Lambert's contour form factor: a wall receiver sees only the floor, a
    // floor receiver only the wall, each of radiance ρ × colour × intensity × cos θ_light.
    let to_light = -Vec3::new(0.3, -0.6, -0.7).normalize();
    let wall_corners = [
        [-2.0, 0.0, -2.0],
        [2.0, 0.0, -2.0],
        [2.0, 2.0, -2.0],
        [-2.0, 2.0, -2.0],
    ];
    let floor_corners = [
        [-2.0, 0.0, -2.0],
        [2.0, 0.0, -2.0],
        [2.0, 0.0, 2.0],
        [-2.0, 0.0, 2.0],
    ];
    let (mut worst_r1, mut worst_r2) = (0.0f64, 0.0f64);
    for (i, ((x, a), b)) in receivers.iter().flatten().zip(&r1).zip(&r2).enumerate() {
        let (albedo, cos_l, corners) = if x.normal == Vec3::Z {
            ([0.7; 3], to_light.y, &floor_corners)
        } else {
            ([0.9, 0.3, 0.2], to_light.z, &wall_corners)
        };
        let f = form_factor_polygon(
            x.position.as_dvec3().into(),
            x.normal.as_dvec3().into(),
            corners,
        );
        for c in 0..3 {
            let colour = [1.0, 0.9, 0.8][c];
            let exact = 0.8 * albedo[c] * 2.0 * colour * cos_l as f64 * f;
            let (r1, r2, se) = (a[c] as f64, b.radiance[c] as f64, b.std_error[c] as f64);
            let (e1, e2) = ((r1 - exact).abs() / exact, (r2 - exact).abs() / exact);
            eprintln!(
                "receiver {i} channel {c}: exact {exact:.5}, R1 {r1:.5} ({:.3} %), \
                 R2 {r2:.5} ± {se:.5} ({:.2} σ, {:.3} %), R2 − R1 {:.2} σ",
                100.0 * e1,
                (r2 - exact).abs() / se,
                100.0 * e2,
                (r2 - r1).abs() / se,
            );
            worst_r1 = worst_r1.max(e1);
            worst_r2 = worst_r2.max(e2);
            // R2 against the closed form: its own noise. Measured: at most 1.5 σ, 0.39 %.
            assert!(
                (r2 - exact).abs() <= 3.0 * se,
                "receiver {i}: {r2} ± {se} vs {exact}"
            );
            assert!(e2 <= 0.006, "receiver {i}: R2 {r2} vs {exact}");
            // R1 against the closed form: the map's discretisation, largest where the receiver
            // is close to the wall's edges (texels cut by the floor and the wall's side).
            // Measured: at most 0.91 % (receiver 4, 0.8 from the wall).
            assert!(e1 <= 0.012, "receiver {i}: R1 {r1} vs {exact}");
            // So R1 and R2 agree within R2's 3 σ plus R1's 1.2 %. Measured: at most 0.95 %.
            assert!(
                (r2 - r1).abs() <= 3.0 * se + 0.012 * exact,
                "receiver {i}: R1 {r1} vs R2 {r2} ± {se}"
            );
        }
    }
    eprintln!("worst relative error: R1 {worst_r1:.4}, R2 {worst_r2:.4}");
}

/// A wall `x ∈ [−1, 1], y ∈ [0, 2]` at `z = 0` facing +Z, a floor `x ∈ [−2, 2], z ∈ [0, 4]`,
/// and a spot 1.5 in front of the wall pointing at it with a 30° cone: the floor is outside the
/// cone (and the light's map) everywhere.
fn wall_and_floor() -> Scene {
    let wall = rect(
        Vec3::new(-1.0, 0.0, 0.0),
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(0.0, 2.0, 0.0),
        0.8,
    );
    let floor = rect(
        Vec3::new(-2.0, 0.0, 0.0),
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::new(4.0, 0.0, 0.0),
        0.5,
    );
    let light = Light::Spot {
        position: [0.0, 1.0, 1.5],
        direction: [0.0, 0.0, -1.0],
        color: [1.0; 3],
        intensity: 4.0,
        cone_degrees: 30.0,
    };
    let mut scene = scene_of(vec![wall, floor], vec![light]);
    scene.camera = Camera {
        eye: [0.0, 1.6, 4.5],
        target: [0.0, 0.4, 0.5],
        ..Camera::default()
    };
    scene
}

/// The radiance `ρ_x/π ∫ ρ_w e(y) cos θ_l cos θ_x cos θ_y / d² dA` the wall of
/// [`wall_and_floor`] sends to a floor point `(0, 0, z)` facing up, by the midpoint rule on an
/// `n × n` grid over the wall, with the light model of [`crate::gi::light_radiance_at`] and no
/// visibility test (nothing lies between).
fn wall_to_floor(scene: &Scene, z: f64, rho_x: f64, n: usize) -> f64 {
    let light = &scene.lights[0];
    let Light::Spot { position, .. } = *light else {
        unreachable!()
    };
    let cell = 2.0 / n as f64;
    let mut sum = 0.0f64;
    for i in 0..n {
        for j in 0..n {
            let (wx, wy) = (-1.0 + (i as f64 + 0.5) * cell, (j as f64 + 0.5) * cell);
            let e = light_radiance_at(light, [wx as f32, wy as f32, 0.0])[0] as f64;
            let to_light = [
                position[0] as f64 - wx,
                position[1] as f64 - wy,
                position[2] as f64,
            ];
            let cos_l = to_light[2]
                / (to_light[0].powi(2) + to_light[1].powi(2) + to_light[2].powi(2)).sqrt();
            // From the floor point to the wall point: (wx, wy, −z).
            let d2 = wx * wx + wy * wy + z * z;
            let (cos_x, cos_y) = (wy / d2.sqrt(), z / d2.sqrt());
            sum += 0.8 * e * cos_l * cos_x * cos_y / d2 * cell * cell;
        }
    }
    rho_x / PI64 * sum
}

/// A centimetre from the foot of a lit wall (that of [`wall_and_floor`] with the spot's cone
/// widened to 80°, so that it lights the whole wall) the area estimator's samples are
/// unbounded (`cos θ_y / d²` near the foot) and the large ones rare: at the bench's 4096
/// samples it reads far too little, and its standard error does not show it. The combined
/// estimator weighs those directions toward the hemisphere's bounded samples and agrees with
/// the midpoint grid.
#[test]
fn next_to_a_lit_wall_the_combined_estimator_keeps_its_noise_bounded() {
    let mut scene = wall_and_floor();
    let Light::Spot { cone_degrees, .. } = &mut scene.lights[0] else {
        unreachable!()
    };
    *cone_degrees = 80.0;
    let r2 = OneBounce::new(&scene);
    let z = 0.01;
    let x = receiver(Vec3::new(0.0, 0.0, z as f32), Vec3::Y, 0.5);
    // Measured: halving the grid changes the value by 3.0e-4 relative.
    let expected = converged_wall_to_floor(&scene, z, 0.5, 4000, 1e-3);
    // Measured: combined 0.2105 ± 0.0047 against the grid's 0.2109 (0.09 σ, 0.2 %); area
    // 0.040 ± 0.012, 81 % low and 14 of its own σ away.
    let combined = r2.estimate(&x, &settings(4096, Estimator::Combined), 11);
    check("1 cm from the wall, combined", combined, expected, 0.02);
    let area = r2.estimate(&x, &settings(4096, Estimator::Area), 11);
    let (value, se) = (f64::from(area.radiance[0]), f64::from(area.std_error[0]));
    eprintln!(
        "1 cm from the wall, area: {value:.4} ± {se:.4} vs {expected:.4}: {:.1} σ",
        (expected - value) / se
    );
    assert!(value < 0.5 * expected, "{value} ± {se} vs {expected}");
}

/// [`wall_to_floor`] on the `n × n` grid, checked to have converged: the `n/2` grid's value
/// is within `tolerance` of it, relative.
fn converged_wall_to_floor(scene: &Scene, z: f64, rho_x: f64, n: usize, tolerance: f64) -> f64 {
    let fine = wall_to_floor(scene, z, rho_x, n);
    let coarse = wall_to_floor(scene, z, rho_x, n / 2);
    let change = (coarse - fine).abs() / fine;
    eprintln!("grid n = {} vs {n} at z = {z}: {change:.2e}", n / 2);
    assert!(change < tolerance, "{coarse} vs {fine}");
    fine
}

#[test]
fn r2_reaches_receivers_outside_the_lights_view_with_the_right_falloff() {
    let scene = wall_and_floor();
    let r2 = OneBounce::new(&scene);
    let near = receiver(Vec3::new(0.0, 0.0, 0.8), Vec3::Y, 0.5);
    let far = receiver(Vec3::new(0.0, 0.0, 2.4), Vec3::Y, 0.5);
    // No direct light on the floor; R1 gives it nothing (outside the spot's map).
    let light = scene.lights[0].clone();
    let (min, max) = scene.bounds().unwrap();
    let projection = LightProjection::for_light(&light, min, max).unwrap();
    let rsm = cpu_rsm(&scene, &projection, &light, 64);
    let gi = GiSettings {
        rsm_size: 64,
        kernel: 128,
        ..GiSettings::default()
    };
    let rsms = std::slice::from_ref(&rsm);
    for x in [near, far] {
        assert_eq!(r2.direct_irradiance(x.position, x.normal), Vec3::ZERO);
        assert_eq!(
            indirect(&[Some(x)], rsms, &gi, Visibility::Unshadowed)[0],
            [0.0; 3]
        );
    }
    assert!(rsm.texels.iter().flatten().any(|v| v.flux.x > 0.0));
    // The grid has converged: halving it changes the value by (measured) 3e-7 relative.
    let expected_near = converged_wall_to_floor(&scene, 0.8, 0.5, 400, 2e-4);
    let expected_far = wall_to_floor(&scene, 2.4, 0.5, 400);
    let s = settings(200_000, Estimator::Hemisphere);
    let got_near = r2.estimate(&near, &s, 3);
    let got_far = r2.estimate(&far, &s, 4);
    // Measured: 0.67 σ and 0.31 % at 0.8, 0.20 σ and 0.24 % at 2.4.
    check("floor at 0.8", got_near, expected_near, 0.01);
    check("floor at 2.4", got_far, expected_far, 0.01);
    // The area estimator agrees, from a receiver that lies on a blocker (the floor) off the
    // origin: its shadow segments must leave along the receiver's normal.
    // Measured: 0.78 σ and 0.74 %.
    let got_area = r2.estimate(&near, &settings(100_000, Estimator::Area), 5);
    check("floor at 0.8, area", got_area, expected_near, 0.02);
    let ratio = got_far.radiance[0] as f64 / got_near.radiance[0] as f64;
    let sigma = ratio
        * ((got_far.std_error[0] / got_far.radiance[0]).powi(2)
            + (got_near.std_error[0] / got_near.radiance[0]).powi(2))
        .sqrt() as f64;
    let expected_ratio = expected_far / expected_near;
    eprintln!("far / near: R2 {ratio:.4} ± {sigma:.4} vs grid {expected_ratio:.4}");
    // Measured: R2 0.1843 ± 0.0023 against the grid's 0.1853 (0.5 %); an inverse-square
    // falloff from the wall's centre would give (0.8² + 1) / (2.4² + 1) = 0.24.
    assert!(
        (ratio - expected_ratio).abs() <= 3.0 * sigma,
        "{ratio} vs {expected_ratio}"
    );
    assert!(
        (ratio - expected_ratio).abs() <= 0.02 * expected_ratio,
        "{ratio} vs {expected_ratio}"
    );

    // Through a camera: every floor pixel gets light from R2 and none from R1.
    let (w, h) = (12u32, 12u32);
    let receivers = cpu_receivers(&scene, &scene.camera, w, h);
    let image = one_bounce_image(
        &scene,
        &scene.camera,
        w,
        h,
        &settings(2048, Estimator::Hemisphere),
    );
    let r1 = indirect(&receivers, rsms, &gi, Visibility::Unshadowed);
    let mut floor_pixels = 0;
    for ((r, e), r1) in receivers.iter().zip(&image).zip(&r1) {
        match r {
            Some(r) if r.normal.y > 0.99 => {
                floor_pixels += 1;
                assert_eq!(*r1, [0.0; 3]);
                assert!(e.radiance[0] > 0.0, "{r:?}: {e:?}");
            }
            Some(_) => {}
            None => assert_eq!(*e, Estimate::default()),
        }
    }
    assert!(floor_pixels > 40, "{floor_pixels}");
}

#[test]
fn the_light_model_is_the_renderers() {
    let lights = [
        Light::Directional {
            direction: [0.2, -1.0, 0.3],
            color: [1.0, 0.5, 0.25],
            intensity: 2.0,
        },
        Light::Point {
            position: [0.5, 2.0, -0.5],
            color: [0.3, 0.6, 0.9],
            intensity: 5.0,
        },
        Light::Spot {
            position: [0.0, 3.0, 0.0],
            direction: [0.0, -1.0, 0.0],
            color: [1.0; 3],
            intensity: 7.0,
            cone_degrees: 25.0,
        },
    ];
    // Inside the cone, in its smooth edge, and beyond it.
    let points = [
        Vec3::ZERO,
        Vec3::new(0.3, 0.0, 0.1),
        Vec3::new(3.0f32 * 26f32.to_radians().tan(), 0.0, 0.0),
        Vec3::new(3.0, 0.0, 0.0),
    ];
    for light in &lights {
        for &p in &points {
            let s = light_sample(light, p);
            let renderer = Vec3::from(light_radiance_at(light, p.into()));
            assert!(
                (s.radiance - renderer).abs().max_element() <= 1e-5 * renderer.max_element(),
                "{light:?} at {p}: {} vs {renderer}",
                s.radiance
            );
            assert!((s.to_light - direction_to_light(light, p.into())).length() < 1e-6);
        }
    }
    // The edge sample is strictly inside the smooth edge.
    let edge = light_sample(&lights[2], points[2]).radiance.x * 9.0 / 7.0;
    assert!(edge > 0.05 && edge < 0.95, "{edge}");
    // E_dir = π Σ radiance cos θ, and a blocker over the point takes a light away.
    let floor = rect(
        Vec3::new(-2.0, 0.0, -2.0),
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::new(4.0, 0.0, 0.0),
        0.5,
    );
    let mut scene = scene_of(vec![floor], lights[1..].to_vec());
    let p = Vec3::new(0.3, 0.0, 0.1);
    let by_hand = |lights: &[Light]| -> Vec3 {
        lights
            .iter()
            .map(|l| light_sample(l, p).radiance * light_sample(l, p).to_light.y * PI)
            .sum()
    };
    let e = OneBounce::new(&scene).direct_irradiance(p, Vec3::Y);
    assert!(
        (e - by_hand(&lights[1..])).abs().max_element() < 1e-5,
        "{e}"
    );
    // A small plate right above p, under the spot but not between p and the point light.
    scene.meshes.push(rect(
        Vec3::new(0.2, 1.0, 0.0),
        Vec3::new(0.2, 0.0, 0.0),
        Vec3::new(0.0, 0.0, 0.2),
        0.5,
    ));
    let e = OneBounce::new(&scene).direct_irradiance(p, Vec3::Y);
    assert!(
        (e - by_hand(&lights[1..2])).abs().max_element() < 1e-5,
        "{e}"
    );
}

/// The reported standard error is the sample standard deviation (divided by `n − 1`) over
/// `√n`, scaled like the radiance: recomputed here from the very samples `estimate` draws (the
/// same generator, seed and stream), for 40 hemisphere, 25 area and 30 combined samples (15
/// pairs).
#[test]
fn the_standard_error_is_the_unbiased_sample_deviation_over_root_n() {
    let scene = lit_patch(1.0);
    let r2 = OneBounce::new(&scene);
    let x = receiver(Vec3::new(0.3, 0.0, -0.2), Vec3::Y, 0.5);
    for (samples, estimator) in [
        (40, Estimator::Hemisphere),
        (25, Estimator::Area),
        (30, Estimator::Combined),
    ] {
        let s = OneBounceSettings {
            samples,
            seed: 9,
            estimator,
        };
        let got = r2.estimate(&x, &s, 4);
        let mut rng = Pcg32::new(s.seed, 4);
        // The combined estimator's samples are pairs, one direction of each strategy.
        let draws = match estimator {
            Estimator::Combined => samples / 2,
            _ => samples,
        };
        let f: Vec<f64> = (0..draws)
            .map(|_| {
                let v = match estimator {
                    Estimator::Hemisphere => r2.hemisphere_sample(x.position, x.normal, &mut rng),
                    Estimator::Area => r2.area_sample(x.position, x.normal, &mut rng),
                    Estimator::Combined => r2.combined_sample(x.position, x.normal, &mut rng),
                };
                f64::from(v[0])
            })
            .collect();
        let n = f64::from(draws);
        let mean = f.iter().sum::<f64>() / n;
        let variance = f.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        let scale = f64::from(x.albedo[0]) / PI64;
        let expected = scale * (variance / n).sqrt();
        assert!(expected > 0.0, "{samples} samples all alike");
        assert!(
            (f64::from(got.std_error[0]) - expected).abs() <= 1e-5 * expected,
            "{samples}: {} vs {expected}",
            got.std_error[0]
        );
        assert!(
            (f64::from(got.radiance[0]) - scale * mean).abs() <= 1e-6 * scale * mean.abs().max(1.0)
        );
    }
}

#[test]
fn the_standard_error_is_the_spread_over_seeds_and_seeds_are_deterministic() {
    let scene = lit_patch(1.0);
    let r2 = OneBounce::new(&scene);
    let x = receiver(Vec3::new(0.3, 0.0, -0.2), Vec3::Y, 0.5);
    let seeds = 40;
    let runs: Vec<Estimate> = (0..seeds)
        .map(|seed| {
            let s = OneBounceSettings {
                samples: 2000,
                seed,
                estimator: Estimator::Hemisphere,
            };
            r2.estimate(&x, &s, 0)
        })
        .collect();
    let values: Vec<f64> = runs.iter().map(|e| e.radiance[0] as f64).collect();
    let mean = values.iter().sum::<f64>() / seeds as f64;
    let spread =
        (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (seeds - 1) as f64).sqrt();
    let reported = runs.iter().map(|e| e.std_error[0] as f64).sum::<f64>() / seeds as f64;
    let ratio = spread / reported;
    eprintln!("spread over {seeds} seeds / reported standard error = {ratio:.3}");
    // Measured: 0.875. With 40 seeds the spread itself is uncertain by about 11 %.
    assert!((0.7..1.35).contains(&ratio), "{ratio}");
    // Deterministic: the same seed and stream give the same bits; one_bounce uses stream i.
    let s = settings(500, Estimator::Hemisphere);
    assert_eq!(r2.estimate(&x, &s, 7), r2.estimate(&x, &s, 7));
    assert_ne!(r2.estimate(&x, &s, 7), r2.estimate(&x, &s, 8));
    let batch = one_bounce(&scene, &[None, Some(x), Some(x)], &s);
    assert_eq!(batch[0], Estimate::default());
    assert_eq!(batch[1], r2.estimate(&x, &s, 1));
    assert_eq!(batch[2], r2.estimate(&x, &s, 2));
    // Unlit receivers get nothing.
    let unlit = Receiver { lit: false, ..x };
    assert_eq!(r2.estimate(&unlit, &s, 0), Estimate::default());
}

/// The generator is O'Neill's `pcg32`: seeded with `pcg32_srandom_r(42, 54)` (state 42,
/// sequence 54) it gives the first outputs of the reference implementation's demo
/// (`pcg32-demo`), and `next_f32` is the top 24 bits over 2²⁴.
#[test]
fn the_generator_is_the_reference_pcg32() {
    let mut rng = Pcg32::new(42, 54);
    let first = [
        0xa15c_02b7u32,
        0x7b47_f409,
        0xba1d_3330,
        0x83d2_f293,
        0xbfa4_784b,
        0xcbed_606e,
    ];
    for (k, &expected) in first.iter().enumerate() {
        assert_eq!(rng.next_u32(), expected, "output {k}");
    }
    let mut rng = Pcg32::new(42, 54);
    assert_eq!(rng.next_f32(), (0xa15c_02b7u32 >> 8) as f32 / 16_777_216.0);
}

/// A directional light's shadow segment runs out of the scene's bounds: a floor point
/// (1.8, 0, 0) under a light from `(−2, 1, 0)/√5` gets `E_dir = π e cos θ` (cos θ = 1/√5), and
/// a small plate 8 along that direction, at the far corner of the bounds, takes all of it (a
/// segment cut at 7.6, which shortened reaches give here, would miss the plate).
#[test]
fn a_directional_shadow_segment_reaches_across_the_scene() {
    let to_light = Vec3::new(-2.0, 1.0, 0.0).normalize();
    let e = 1.5f32;
    let light = Light::Directional {
        direction: (-to_light).into(),
        color: [1.0; 3],
        intensity: e,
    };
    let floor = rect(
        Vec3::new(-2.0, 0.0, -2.0),
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::new(4.0, 0.0, 0.0),
        0.5,
    );
    let p = Vec3::new(1.8, 0.0, 0.0);
    let open = scene_of(vec![floor.clone()], vec![light.clone()]);
    let expected = PI * e / 5f32.sqrt();
    let got = OneBounce::new(&open).direct_irradiance(p, Vec3::Y);
    assert!(
        (got - Vec3::splat(expected)).abs().max_element() < 1e-5 * expected,
        "{got} vs {expected}"
    );
    let centre = p + to_light * 8.0;
    let plate = rect(
        centre - Vec3::new(0.3, 0.0, 0.3),
        Vec3::new(0.0, 0.0, 0.6),
        Vec3::new(0.6, 0.0, 0.0),
        0.5,
    );
    let shut = scene_of(vec![floor, plate], vec![light]);
    assert_eq!(
        OneBounce::new(&shut).direct_irradiance(p, Vec3::Y),
        Vec3::ZERO
    );
}

fn assert_ratio(name: &str, got: Vec3, open: Vec3, expected: Vec3) {
    let ratio = got / open;
    eprintln!("{name}: filtered / open = {ratio}, rule {expected}");
    assert!(
        (ratio - expected).abs().max_element() < 1e-5,
        "{name}: {ratio} vs {expected}"
    );
}

/// A transparent square of half side `half` at height `y`, facing up, blending with `blend`.
fn pane(y: f32, half: f32, blend: crate::scene::BlendMode, rgba: [f32; 4]) -> Mesh {
    let mut material = Material::with_alpha([rgba[0], rgba[1], rgba[2]], rgba[3]);
    material.blend = blend;
    crate::scene::procedural::parallelogram(
        "pane",
        [-half, y, -half],
        [0.0, 0.0, 2.0 * half],
        [2.0 * half, 0.0, 0.0],
        material,
    )
}

/// A point light radiates in every direction: a surface element at distance `d` facing it gets
/// the direct irradiance `π I / d²` (Lamina's radiance scale, π folded in) whichever side of
/// the light it lies on, `π I cos θ / d²` tilted by θ, and nothing behind a blocker.
#[test]
fn a_point_light_irradiates_elements_on_every_side_as_intensity_over_distance_squared() {
    let intensity = 2.0f32;
    let light = Light::Point {
        position: [0.2, 1.0, -0.3],
        color: [1.0; 3],
        intensity,
    };
    // A plate 0.5 below the light, the one blocker.
    let plate = rect(
        Vec3::new(0.0, 0.5, -0.5),
        Vec3::new(0.4, 0.0, 0.0),
        Vec3::new(0.0, 0.0, 0.4),
        0.5,
    );
    let scene = scene_of(vec![plate], vec![light.clone()]);
    let r2 = OneBounce::new(&scene);
    let eye = Vec3::new(0.2, 1.0, -0.3);
    let directions = [
        Vec3::X,
        Vec3::NEG_X,
        Vec3::Y,
        Vec3::Z,
        Vec3::NEG_Z,
        Vec3::new(1.0, 1.0, -1.0).normalize(),
        Vec3::new(-0.3, 0.2, 0.9).normalize(),
    ];
    for (k, dir) in directions.iter().enumerate() {
        let d = 0.7 + 0.3 * k as f32;
        let x = eye + *dir * d;
        let e = r2.direct_irradiance(x, -*dir);
        let expected = PI * intensity / (d * d);
        assert!(
            (e.x - expected).abs() <= 1e-4 * expected,
            "{dir}: E = {e} vs π I / d² = {expected}"
        );
        // Tilted by 60°: half of it.
        let tilted = (-*dir + dir.any_orthogonal_vector().normalize() * 3f32.sqrt()).normalize();
        let e = r2.direct_irradiance(x, tilted);
        assert!(
            (e.x - 0.5 * expected).abs() <= 1e-3 * expected,
            "{dir}: tilted {e}"
        );
    }
    // Straight below the plate: shadowed; beside it: lit.
    assert_eq!(r2.direct_irradiance(eye - Vec3::Y, Vec3::Y), Vec3::ZERO);
    let beside = eye + Vec3::new(1.0, -1.0, 0.0);
    let e = r2.direct_irradiance(beside, (eye - beside).normalize());
    assert!((e.x - PI * intensity / 2.0).abs() <= 1e-4 * e.x, "{e}");
}

/// One bounce inside a sphere of radius `R` and albedo ρ around a point light `I`: the walls
/// get `E_dir = π I / R²` everywhere, reflect `L = ρ I / R²` uniformly, so every receiver on the
/// wall gets `E_ind = π L` and reflects `ρ² I / R²` (closed form, independent of position).
/// Measured with a 96 × 48 sphere and 2048 hemisphere samples: 0.118–0.121 % above the closed
/// form at all four receivers (the inscribed facets lie nearer the light than `R`, so they are
/// lit a little more; the noise, ± 0.001 %, is far below that bias). Bound: 1 %.
#[test]
fn inside_a_sphere_around_a_point_light_the_bounce_is_rho_squared_i_over_r_squared() {
    let (radius, rho, intensity) = (1.5f32, 0.6f32, 2.0f32);
    let centre = Vec3::new(0.1, 1.0, -0.2);
    let sphere = crate::scene::procedural::sphere(
        centre.into(),
        radius,
        96,
        48,
        Material::with_alpha([rho; 3], 1.0),
    );
    let light = Light::Point {
        position: centre.into(),
        color: [1.0; 3],
        intensity,
    };
    let scene = scene_of(vec![sphere], vec![light]);
    let r2 = OneBounce::new(&scene);
    let expected = f64::from(rho * rho * intensity / (radius * radius));
    let directions = [
        Vec3::new(0.0, 0.97, 0.2),
        Vec3::new(1.0, 0.0, 0.1),
        Vec3::new(-0.5, -0.6, 0.6),
        Vec3::new(0.2, -0.95, -0.1),
    ];
    for (i, d) in directions.iter().enumerate() {
        let d = d.normalize();
        // On the facet surface, just inside the true sphere.
        let position = centre + d * (radius * 0.998);
        let got = r2.estimate(
            &receiver(position, -d, rho),
            &settings(2048, Estimator::Hemisphere),
            i as u64,
        );
        // The facets' own bias (they lie inside the sphere) is far above the estimate's
        // noise here, so the bound is relative only.
        let (value, se) = (f64::from(got.radiance[0]), f64::from(got.std_error[0]));
        let error = (value - expected).abs() / expected;
        eprintln!(
            "sphere {d}: R2 {value:.6} ± {se:.6} vs ρ² I / R² {expected:.6}: {:.3} %",
            100.0 * error
        );
        assert!(error <= 0.01, "{d}: {value} vs {expected}");
    }
}

#[test]
fn direct_light_through_panes_keeps_their_product_in_any_order() {
    // A spot light 2 above the origin, panes between it and a floor point.
    let light = Light::Spot {
        position: [0.0, 2.0, 0.0],
        direction: [0.0, -1.0, 0.0],
        color: [1.0; 3],
        intensity: 4.0,
        cone_degrees: 40.0,
    };
    let floor = rect(
        Vec3::new(-2.0, 0.0, -2.0),
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::new(4.0, 0.0, 0.0),
        0.8,
    );
    let (point, n) = (Vec3::new(0.3, 0.0, -0.2), Vec3::Y);
    let open = OneBounce::new(&scene_of(vec![floor.clone()], vec![light.clone()]))
        .direct_irradiance(point, n);
    // The closed form, π I cos θ / d² (no spot edge at this angle), as a check on `open`.
    let d = Vec3::new(0.0, 2.0, 0.0) - point;
    let lambert = PI * 4.0 * d.normalize().y / d.length_squared();
    assert!(
        (open.x - lambert).abs() < 1e-5 * lambert,
        "{open} vs {lambert}"
    );
    let stacked = Vec3::from(OVER.2) * Vec3::from(RED.2);
    let cases = [
        (
            "over",
            vec![pane(1.0, 1.0, OVER.0, OVER.1)],
            Vec3::from(OVER.2),
        ),
        (
            "multiply",
            vec![pane(1.0, 1.0, RED.0, RED.1)],
            Vec3::from(RED.2),
        ),
        (
            "over then multiply",
            vec![pane(1.0, 1.0, OVER.0, OVER.1), pane(1.5, 1.0, RED.0, RED.1)],
            stacked,
        ),
        (
            "multiply then over",
            vec![pane(1.5, 1.0, RED.0, RED.1), pane(1.0, 1.0, OVER.0, OVER.1)],
            stacked,
        ),
        (
            "additive",
            vec![pane(
                1.0,
                1.0,
                crate::scene::BlendMode::Additive,
                [1.0, 0.5, 0.0, 0.5],
            )],
            Vec3::ONE,
        ),
        // Beside the segment: nothing filtered.
        ("beside", vec![pane(1.0, 0.1, RED.0, RED.1)], Vec3::ONE),
    ];
    for (name, panes, expected) in cases {
        let mut meshes = vec![floor.clone()];
        meshes.extend(panes);
        let got =
            OneBounce::new(&scene_of(meshes, vec![light.clone()])).direct_irradiance(point, n);
        assert_ratio(name, got, open, expected);
    }
}

#[test]
fn a_pane_filters_the_bounce_on_either_leg() {
    let x = receiver(Vec3::ZERO, Vec3::Y, 0.5);
    let run = |scene: &Scene, estimator| {
        let r2 = OneBounce::new(scene);
        Vec3::from(r2.estimate(&x, &settings(4_000, estimator), 3).radiance)
    };
    // First leg: `lit_patch`'s light comes from below at 30°; a pane at y = −0.5 lies across
    // every path from the light to the patch and on none from the patch to the receiver.
    // Second leg: a point light between the patch and a pane at y = 0.5 that hides all of the
    // patch from the receiver (the patch seen from the origin spans |x|, |z| ≤ 0.4 there).
    // Both: the first leg's scene with the pane at 0.5, crossed twice (on the way to the patch
    // too: at y = 0.5 the light's paths from the patch lie within |x| ≤ 1.1).
    let first = lit_patch(1.0);
    let mut second = lit_patch(1.0);
    second.lights = vec![Light::Point {
        position: [0.0, 0.8, 0.0],
        color: [1.0; 3],
        intensity: 1.0,
    }];
    for estimator in [Estimator::Hemisphere, Estimator::Area] {
        for (mode, rgba, t) in [OVER, RED] {
            let t = Vec3::from(t);
            for (name, scene, y, half, expected) in [
                ("light to patch", &first, -0.5, 3.0, t),
                ("patch to receiver", &second, 0.5, 0.5, t),
                ("both legs", &first, 0.5, 2.0, t * t),
            ] {
                let open = run(scene, estimator);
                assert!(open.min_element() > 0.0, "{open}");
                let mut filtered = scene.clone();
                filtered.meshes.push(pane(y, half, mode, rgba));
                // The pane is in no opaque BVH, so the samples are the same ones, each
                // filtered exactly once per crossing: the ratio is the rule to rounding.
                let got = run(&filtered, estimator);
                assert_ratio(&format!("{estimator:?} {mode} {name}"), got, open, expected);
            }
        }
    }
}

/// The two panes of the GPU tests: `over` at α 0.5 (passes 0.5) and a red filter, `multiply`
/// at α 0.9 with colour (1, 0.2, 0.2) (passes 1 − 0.9 + 0.9 c = (1, 0.28, 0.28)).
const OVER: (crate::scene::BlendMode, [f32; 4], [f32; 3]) = (
    crate::scene::BlendMode::Over,
    [0.3, 0.6, 0.9, 0.5],
    [0.5, 0.5, 0.5],
);

const RED: (crate::scene::BlendMode, [f32; 4], [f32; 3]) = (
    crate::scene::BlendMode::Multiply,
    [1.0, 0.2, 0.2, 0.9],
    [1.0, 0.28, 0.28],
);

/// One bounce off a smooth-shaded triangle, against a quadrature written out from the definition
/// (independent of R2's sampling): a triangle at height 1 facing down, albedo 0.7, whose three
/// vertex normals lean different ways, lit from below by a point light of intensity 2 at
/// (0.3, 0.4, 0.2); a receiver at the origin facing up, albedo 0.5. Its radiance is
/// `ρ_p/π ∫ L_o(y) cos θ_x cos θ_y / d² dA` with `L_o(y) = ρ_L I max(0, n_s(y)·l) / d_l²` and
/// `n_s` the normalised barycentric blend of the vertex normals, so both the light's fall-off
/// over `y` and the interpolated normal matter: the hit points and barycentric weights of both
/// estimators are checked, which flat test meshes cannot see.
#[test]
fn a_smooth_shaded_triangle_bounces_light_by_its_interpolated_normals() {
    let (rho_l, rho_p, intensity) = (0.7f64, 0.5f64, 2.0f64);
    let corners = [
        Vec3::new(-1.2, 1.0, -0.9),
        Vec3::new(1.5, 1.0, -0.4),
        Vec3::new(-0.3, 1.0, 1.4),
    ];
    // Wound so that the geometric normal is −Y (facing the receiver and the light).
    let normals = [
        Vec3::new(1.5, -1.0, 0.0).normalize(),
        Vec3::new(-0.3, -1.0, 0.4).normalize(),
        Vec3::new(0.0, -1.0, -0.5).normalize(),
    ];
    let light_at = Vec3::new(0.3, 0.4, 0.2);
    let mesh = Mesh {
        name: "smooth triangle".to_owned(),
        positions: corners.map(Into::into).to_vec(),
        normals: normals.map(Into::into).to_vec(),
        uvs: vec![[0.0; 2]; 3],
        indices: vec![0, 1, 2],
        material: Material::with_alpha([rho_l as f32; 3], 1.0),
        colors: Vec::new(),
    };
    let geometric = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
    assert!(geometric.y < 0.0, "the triangle must face down");
    let light = Light::Point {
        position: light_at.into(),
        color: [1.0; 3],
        intensity: intensity as f32,
    };
    let scene = scene_of(vec![mesh], vec![light]);

    // The truth: the midpoint rule over n² equal sub-triangles, in f64.
    let (p, nv, l) = (
        corners.map(|v| v.as_dvec3()),
        normals.map(|v| v.as_dvec3()),
        light_at.as_dvec3(),
    );
    let blend = |w: [f64; 3], v: [glam::DVec3; 3]| v[0] * w[0] + v[1] * w[1] + v[2] * w[2];
    let area = (p[1] - p[0]).cross(p[2] - p[0]).length() / 2.0;
    let n = 300usize;
    let mut integral = 0.0f64;
    let mut sub_triangle = |w: [[f64; 2]; 3]| {
        let c = [
            (w[0][0] + w[1][0] + w[2][0]) / 3.0,
            (w[0][1] + w[1][1] + w[2][1]) / 3.0,
        ];
        let weights = [1.0 - c[0] - c[1], c[0], c[1]];
        let y = blend(weights, p);
        let to_l = l - y;
        let cos_l = blend(weights, nv)
            .normalize()
            .dot(to_l.normalize())
            .max(0.0);
        let lo = rho_l * intensity * cos_l / to_l.length_squared();
        let d2 = y.length_squared();
        // Receiver at the origin facing +Y, surface facing −Y: both cosines are y_y / d.
        let cos = y.y / d2.sqrt();
        integral += lo * cos * cos / d2 * area / (n * n) as f64;
    };
    let h = 1.0 / n as f64;
    for i in 0..n {
        for j in 0..n - i {
            let (a, b) = (i as f64 * h, j as f64 * h);
            sub_triangle([[a, b], [a + h, b], [a, b + h]]);
            if j + 1 < n - i {
                sub_triangle([[a + h, b], [a + h, b + h], [a, b + h]]);
            }
        }
    }
    let expected = rho_p / PI64 * integral;

    let r2 = OneBounce::new(&scene);
    let x = receiver(Vec3::ZERO, Vec3::Y, rho_p as f32);
    // Measured: truth 0.40835; hemisphere 0.40827 ± 0.00085 (0.10 σ, 0.02 %), area
    // 0.40726 ± 0.00115 (0.96 σ, 0.27 %). Bound: 3 σ and 1 %. A mutated barycentric weight or
    // hit point misses by 5 % (25 σ) or more.
    for (estimator, samples) in [(Estimator::Hemisphere, 400_000), (Estimator::Area, 100_000)] {
        let got = r2.estimate(&x, &settings(samples, estimator), 7);
        check(
            &format!("smooth triangle {estimator:?}"),
            got,
            expected,
            0.01,
        );
    }
    // The same triangle flat-shaded (its vertex normals dropped) sends 13 % less (0.35498), so
    // the test sees the interpolation.
    let mut flat = scene.clone();
    flat.meshes[0].normals.clear();
    let got = OneBounce::new(&flat).estimate(&x, &settings(100_000, Estimator::Area), 7);
    let flat_value = got.radiance[0] as f64;
    eprintln!("flat-shaded: {flat_value:.6} against smooth {expected:.6}");
    assert!(
        (flat_value - expected).abs() > 0.05 * expected,
        "flat shading ({flat_value}) is within 5 % of the smooth truth ({expected})"
    );
}
