use super::*;

const MIN: [f32; 3] = [-2.0, 0.0, -1.0];
const MAX: [f32; 3] = [2.0, 3.0, 1.5];

fn directional() -> Light {
    Light::Directional {
        direction: [-0.3, -1.0, -0.4],
        color: [1.0, 0.5, 0.25],
        intensity: 2.0,
    }
}

fn spot(cone_degrees: f32) -> Light {
    Light::Spot {
        position: [0.0, 6.0, 0.5],
        direction: [0.0, -1.0, 0.1],
        color: [1.0, 1.0, 1.0],
        intensity: 10.0,
        cone_degrees,
    }
}

fn point() -> Light {
    Light::Point {
        position: [5.0, 4.0, 3.0],
        color: [1.0, 1.0, 1.0],
        intensity: 10.0,
    }
}

fn box_corners() -> [Vec3; 8] {
    corners(MIN.into(), MAX.into())
}

#[test]
fn directional_texel_areas_sum_to_the_window_and_the_window_holds_the_bounds() {
    let p = LightProjection::for_light(&directional(), MIN, MAX).unwrap();
    let ProjectionKind::Orthographic { width, height } = p.kind else {
        panic!("a directional light projects orthographically");
    };
    let size = 16;
    let sum: f64 = (0..size)
        .flat_map(|y| (0..size).map(move |x| [x, y]))
        .map(|t| p.texel_area(t, size, 123.0) as f64)
        .sum();
    let window = (width * height) as f64;
    assert!((sum - window).abs() <= 1e-4 * window, "{sum} vs {window}");
    // Every corner of the bounds projects inside the map and inside the depth range; the
    // window is tight: some corner lies within 0.1 % of each edge.
    let mut extreme = [1.0f32; 4];
    for c in box_corners() {
        let clip = p.view_proj * Vec4::from((c, 1.0));
        let ndc = clip.truncate() / clip.w;
        assert!(ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0, "{ndc}");
        assert!((0.0..=1.0).contains(&ndc.z), "{ndc}");
        extreme[0] = extreme[0].min((ndc.x + 1.0).abs());
        extreme[1] = extreme[1].min((ndc.x - 1.0).abs());
        extreme[2] = extreme[2].min((ndc.y + 1.0).abs());
        extreme[3] = extreme[3].min((ndc.y - 1.0).abs());
    }
    assert!(extreme.iter().all(|&e| e < 1e-3), "{extreme:?}");
    // The projection looks along the light: moving a point along the light's travel keeps
    // its uv.
    let a = [0.1, 1.0, 0.2];
    let b = (Vec3::from(a) + Vec3::new(-0.3, -1.0, -0.4).normalize() * 0.5).to_array();
    let (ua, ub) = (p.rsm_uv(a).unwrap(), p.rsm_uv(b).unwrap());
    assert!((ua[0] - ub[0]).abs() < 1e-5 && (ua[1] - ub[1]).abs() < 1e-5);
}

/// The solid angle of a rectangular pyramid with apex angles `a` and `b` in its two symmetry
/// planes is `4 asin(sin(a/2) sin(b/2))`; here `a = b = fov`.
fn pyramid_solid_angle(fov: f64) -> f64 {
    let half = (fov * 0.5).sin();
    4.0 * (half * half).asin()
}

#[test]
fn perspective_texel_solid_angles_sum_to_the_frustum() {
    for light in [spot(30.0), spot(60.0), spot(89.0)] {
        let p = LightProjection::for_light(&light, MIN, MAX).unwrap();
        let ProjectionKind::Perspective { fov } = p.kind else {
            panic!("spot and point lights project in perspective");
        };
        let size = 64;
        let sum: f64 = (0..size)
            .flat_map(|y| (0..size).map(move |x| [x, y]))
            .map(|t| p.texel_area(t, size, 1.0) as f64)
            .sum();
        let exact = pyramid_solid_angle(fov as f64);
        let error = (sum - exact).abs() / exact;
        assert!(error < 2e-3, "{light:?}: Σ Ω = {sum}, closed form {exact}");
        // A⊥ scales with d².
        let a1 = p.texel_area([3, 5], size, 1.0);
        let a3 = p.texel_area([3, 5], size, 3.0);
        assert!((a3 / a1 - 9.0).abs() < 1e-4);
    }
}

#[test]
fn the_axis_projects_to_the_centre_and_the_field_of_view_is_as_specified() {
    let s = spot(30.0);
    let p = LightProjection::for_light(&s, MIN, MAX).unwrap();
    let eye = Vec3::new(0.0, 6.0, 0.5);
    let axis = Vec3::new(0.0, -1.0, 0.1).normalize();
    let uv = p.rsm_uv((eye + axis * 3.0).into()).unwrap();
    assert!(
        (uv[0] - 0.5).abs() < 1e-5 && (uv[1] - 0.5).abs() < 1e-5,
        "{uv:?}"
    );
    assert_eq!(
        p.kind,
        // Twice the cone with its smooth edge: out to cos = cos 30° − 0.02.
        ProjectionKind::Perspective {
            fov: 2.0 * (30f32.to_radians().cos() - 0.02).acos()
        }
    );
    // A point at the end of the smooth edge, rotated about the view's x axis, lands on the
    // map's top or bottom edge.
    let side = axis.cross(Vec3::Y).normalize();
    let reach = (30f32.to_radians().cos() - 0.02).acos();
    let edge = glam::Quat::from_axis_angle(side, reach * 0.999) * axis;
    let uv = p.rsm_uv((eye + edge * 3.0).into()).unwrap();
    assert!((uv[0] - 0.5).abs() < 1e-4, "{uv:?}");
    assert!(uv[1] < 1e-3 || uv[1] > 1.0 - 1e-3, "{uv:?}");
    // Behind the light: outside.
    assert_eq!(p.rsm_uv((eye - axis).into()), None);

    // The directional window's centre is the map's centre.
    let p = LightProjection::for_light(&directional(), MIN, MAX).unwrap();
    let inverse = p.view_proj.inverse();
    let mid = inverse.project_point3(Vec3::new(0.0, 0.0, 0.5));
    let uv = p.rsm_uv(mid.into()).unwrap();
    assert!(
        (uv[0] - 0.5).abs() < 1e-5 && (uv[1] - 0.5).abs() < 1e-5,
        "{uv:?}"
    );
}

#[test]
fn texel_rays_pass_through_their_texels() {
    let faces = light_views(&inside(), MIN, MAX);
    let single = [directional(), spot(40.0)];
    let views = single
        .iter()
        .map(|l| LightProjection::for_light(l, MIN, MAX))
        .chain(faces);
    for p in views {
        let p = p.unwrap();
        let size = 32;
        for texel in [[0, 0], [31, 0], [5, 17], [31, 31]] {
            let (origin, dir) = p.texel_ray(texel, size);
            for t in [0.5, 2.0, 4.0] {
                assert_eq!(p.rsm_texel((origin + dir * t).into(), size), Some(texel));
            }
        }
    }
    // uv = (x·0.5+0.5, 0.5−y·0.5): the top-left texel is at NDC (−1, +1).
    let p = LightProjection::for_light(&directional(), MIN, MAX).unwrap();
    let inverse = p.view_proj.inverse();
    let top_left = inverse.project_point3(Vec3::new(-0.99, 0.99, 0.5));
    assert_eq!(p.rsm_texel(top_left.into(), 8), Some([0, 0]));
}

#[test]
fn degenerate_lights_and_bounds_give_none() {
    let zero = Light::Directional {
        direction: [0.0; 3],
        color: [1.0; 3],
        intensity: 1.0,
    };
    assert_eq!(LightProjection::for_light(&zero, MIN, MAX), None);
    assert_eq!(
        LightProjection::for_light(&directional(), [f32::NAN; 3], MAX),
        None
    );
    assert_eq!(LightProjection::for_light(&directional(), MAX, MIN), None);
    // A spot light looking away from the whole scene.
    let away = Light::Spot {
        position: [0.0, 10.0, 0.0],
        direction: [0.0, 1.0, 0.0],
        color: [1.0; 3],
        intensity: 1.0,
        cone_degrees: 20.0,
    };
    assert_eq!(LightProjection::for_light(&away, MIN, MAX), None);
    // A point light has no single map: it has six faces.
    assert_eq!(LightProjection::for_light(&point(), MIN, MAX), None);
    assert_eq!(LightProjection::cube_face([0.0; 3], 6, MIN, MAX), None);
    assert_eq!(LightProjection::cube_face([f32::NAN; 3], 0, MIN, MAX), None);
    assert_eq!(light_views(&point(), MAX, MIN), vec![None; 6]);
    // A flat scene seen edge-on still has a window of non-zero area.
    let flat = LightProjection::for_light(
        &Light::Directional {
            direction: [1.0, 0.0, 0.0],
            color: [1.0; 3],
            intensity: 1.0,
        },
        [-1.0, 0.0, -1.0],
        [1.0, 0.0, 1.0],
    )
    .unwrap();
    assert!(flat.texel_area([0, 0], 4, 1.0) > 0.0);
}

/// A point light inside the bounds, off centre.
fn inside() -> Light {
    Light::Point {
        position: [0.5, 1.0, 0.25],
        color: [1.0; 3],
        intensity: 1.0,
    }
}

/// The six faces' texels tile the sphere of directions: their solid angles add up to 4π
/// (closed form), each face's to the 90° pyramid's `4 asin(1/2) = 2π/3`.
#[test]
fn cube_face_solid_angles_sum_to_the_sphere() {
    let size = 64;
    let mut total = 0.0f64;
    for (face, p) in light_views(&inside(), MIN, MAX).into_iter().enumerate() {
        let p = p.unwrap_or_else(|| panic!("face {face} of a light inside the bounds"));
        assert_eq!(p.kind, ProjectionKind::Perspective { fov: CUBE_FACE_FOV });
        let sum: f64 = (0..size)
            .flat_map(|y| (0..size).map(move |x| [x, y]))
            .map(|t| p.texel_area(t, size, 1.0) as f64)
            .sum();
        let exact = 2.0 * std::f64::consts::PI / 3.0;
        assert!((sum - exact).abs() < 2e-3 * exact, "face {face}: {sum}");
        total += sum;
    }
    let sphere = 4.0 * std::f64::consts::PI;
    assert!((total - sphere).abs() < 2e-3 * sphere, "Σ Ω = {total}");
}

/// Every direction from the light projects into the face [`cube_face`] names (and its
/// depth into 0..1), at the texel whose centre ray points along it, and into no other face
/// (the other faces see it behind the light or outside their maps): 2000 directions spread
/// over the sphere, plus the axes and the cube's edges and corners.
#[test]
fn every_direction_falls_in_exactly_the_face_cube_face_names() {
    let light = inside();
    let Light::Point { position, .. } = light else {
        unreachable!()
    };
    let eye = Vec3::from(position);
    let faces: Vec<LightProjection> = light_views(&light, MIN, MAX)
        .into_iter()
        .map(Option::unwrap)
        .collect();
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    let spiral = (0..2000).map(|i| {
        let y = 1.0 - 2.0 * (i as f32 + 0.5) / 2000.0;
        let r = (1.0 - y * y).sqrt();
        let phi = golden * i as f32;
        Vec3::new(r * phi.cos(), y, r * phi.sin())
    });
    let special = [
        Vec3::X,
        Vec3::NEG_Y,
        Vec3::Z,
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(-1.0, 0.0, 1.0),
        Vec3::new(1.0, -1.0, 1.0),
    ];
    let size = 32;
    for d in spiral.chain(special) {
        let d = d.normalize();
        let world = eye + d * 0.3;
        let face = cube_face(d);
        let (axis, _) = CUBE_FACES[face];
        assert!(
            d.dot(Vec3::from(axis)) >= d.abs().max_element() - 1e-6,
            "{d}: face {face}"
        );
        let p = &faces[face];
        let uv = p.rsm_uv(world.into());
        assert!(uv.is_some(), "{d} outside face {face}");
        let clip = p.view_proj * Vec4::from((world, 1.0));
        assert!((0.0..=1.0).contains(&(clip.z / clip.w)), "{d}: depth");
        // The texel's centre ray points within a texel's angle of d.
        let texel = p.rsm_texel(world.into(), size).unwrap();
        let (_, ray) = p.texel_ray(texel, size);
        assert!(ray.dot(d) > (2.0f32 / size as f32).cos(), "{d}: {ray}");
        // Strictly inside a face (not on an edge), no other face sees it.
        let others = (0..6)
            .filter(|&f| f != face && faces[f].rsm_uv(world.into()).is_some())
            .count();
        let a = d.abs();
        let mut sorted = [a.x, a.y, a.z];
        sorted.sort_by(f32::total_cmp);
        if sorted[2] - sorted[1] > 1e-3 {
            assert_eq!(others, 0, "{d} also seen by another face");
        }
    }
    // The bounds' side straight ahead of each face, at its far plane, keeps a depth at
    // least 64 float steps (2⁻²⁴ each) below 1, the cleared depth, so that a GPU's own
    // rounding cannot reach 1 ([`CUBE_NEAR_FRACTION`]; at a spot's 1e-4 it is 2 steps,
    // and lavapipe drew no wall there).
    for (face, p) in faces.iter().enumerate() {
        let axis = Vec3::from(CUBE_FACES[face].0);
        let ahead = (0..3)
            .map(|k| match axis[k] {
                a if a > 0.0 => MAX[k] - eye[k],
                a if a < 0.0 => eye[k] - MIN[k],
                _ => 0.0,
            })
            .sum::<f32>();
        let clip = p.view_proj * Vec4::from((eye + axis * ahead, 1.0));
        let depth = clip.z / clip.w;
        assert!(
            1.0 - depth >= 64.0 * 2f32.powi(-24),
            "face {face}: depth {depth}"
        );
    }
    // A light outside the bounds: the faces looking away from them have no projection.
    let outside = Light::Point {
        position: [5.0, 1.0, 0.0],
        color: [1.0; 3],
        intensity: 1.0,
    };
    let views = light_views(&outside, MIN, MAX);
    assert!(views[0].is_none(), "+X looks away from the bounds");
    assert!(views[1].is_some(), "−X looks at them");
}

#[test]
fn radiance_matches_shade() {
    let s = spot(30.0);
    let on_axis = [0.0, 6.0 - 2.0 * 0.995f32, 0.5 + 2.0 * 0.0995];
    let e = light_radiance_at(&s, on_axis);
    assert!((e[0] - 10.0 / 4.0).abs() < 1e-3, "{e:?}");
    // Outside the cone and its 0.02 edge: dark.
    let off = [5.0, 1.0, 0.5];
    assert_eq!(light_radiance_at(&s, off), [0.0; 3]);
    let d = light_radiance_at(&directional(), [9.0, 9.0, 9.0]);
    assert_eq!(d, [2.0, 1.0, 0.5]);
    let p = light_radiance_at(&point(), [5.0, 2.0, 3.0]);
    assert!((p[0] - 2.5).abs() < 1e-6);
    let to = direction_to_light(&directional(), [0.0; 3]);
    assert!((to - Vec3::new(0.3, 1.0, 0.4).normalize()).length() < 1e-6);
}
