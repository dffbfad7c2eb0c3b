//! Scenes and closed forms that the tests of both indirect-light references ([R1](super::indirect)
//! and [R2](super::one_bounce)) build on.

use crate::scene::{Camera, Light, Material, Mesh, Scene, DEFAULT_BACKGROUND};
use glam::Vec3;
use std::f64::consts::PI;

/// A scene of `meshes` and `lights` under the default camera and background, without GI settings.
pub(crate) fn scene_of(meshes: Vec<Mesh>, lights: Vec<Light>) -> Scene {
    Scene {
        camera: Camera::default(),
        meshes,
        lights,
        background: DEFAULT_BACKGROUND,
        gi: None,
    }
}

/// The parallelogram with corner `origin` and edges `u`, `v`, facing `u × v`, of grey albedo.
pub(crate) fn rect(origin: Vec3, u: Vec3, v: Vec3, albedo: f32) -> Mesh {
    crate::scene::procedural::parallelogram(
        "rect",
        origin.into(),
        u.into(),
        v.into(),
        Material::with_alpha([albedo; 3], 1.0),
    )
}

/// The form factor from a differential area to a parallel rectangle `a × b` at distance `d`
/// whose corner lies on the area's normal (Howell's catalogue, C-11):
/// `1/(2π) [A/√(1+A²) atan(B/√(1+A²)) + B/√(1+B²) atan(A/√(1+B²))]`, `A = a/d`, `B = b/d`.
pub(crate) fn form_factor_corner(a: f64, b: f64, d: f64) -> f64 {
    let (a, b) = (a / d, b / d);
    let (sa, sb) = ((1.0 + a * a).sqrt(), (1.0 + b * b).sqrt());
    (a / sa * (b / sa).atan() + b / sb * (a / sb).atan()) / (2.0 * PI)
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Lambert's contour form of the form factor from a differential area at `x` with unit normal
/// `n` to a polygon wholly on its front side: `1/(2π) |Σ γ_i n · (r_i × r_{i+1}) / |r_i × r_{i+1}||`
/// with `r_i` the corners relative to `x` and `γ_i` the angle between `r_i` and `r_{i+1}`.
pub(crate) fn form_factor_polygon(x: [f64; 3], n: [f64; 3], corners: &[[f64; 3]]) -> f64 {
    let mut sum = 0.0;
    for i in 0..corners.len() {
        let (r0, r1) = (sub(corners[i], x), sub(corners[(i + 1) % corners.len()], x));
        let c = cross(r0, r1);
        let len = dot(c, c).sqrt();
        let gamma = (dot(r0, r1) / (dot(r0, r0) * dot(r1, r1)).sqrt())
            .clamp(-1.0, 1.0)
            .acos();
        sum += gamma * dot(n, c) / len;
    }
    sum.abs() / (2.0 * PI)
}

/// `∫ w(cos θ_x, cos θ_y) / (π d²) dA` over the parallelogram `c0 + s (c1 − c0) + t (c3 − c0)`
/// (`s, t ∈ [0, 1]`, facing `(c1 − c0) × (c3 − c0)`) seen from `x` with unit normal `n`, by the
/// midpoint rule on an `n × n` grid. With `w = cos θ_x cos θ_y` it is the form factor; with
/// `cos² θ_x` or `cos² θ_y` it is what a formula that squares one cosine computes.
pub(crate) fn form_factor_grid(
    x: [f64; 3],
    n: [f64; 3],
    corners: &[[f64; 3]; 4],
    grid: usize,
    w: impl Fn(f64, f64) -> f64,
) -> f64 {
    let (u, v) = (sub(corners[1], corners[0]), sub(corners[3], corners[0]));
    let normal = cross(u, v);
    let area = dot(normal, normal).sqrt();
    let normal = normal.map(|c| c / area);
    let cell = area / (grid * grid) as f64;
    let mut sum = 0.0;
    for i in 0..grid {
        for j in 0..grid {
            let (s, t) = (
                (i as f64 + 0.5) / grid as f64,
                (j as f64 + 0.5) / grid as f64,
            );
            let y: [f64; 3] = std::array::from_fn(|k| corners[0][k] + s * u[k] + t * v[k]);
            let d = sub(y, x);
            let d2 = dot(d, d);
            let (cos_x, cos_y) = (dot(n, d) / d2.sqrt(), -dot(normal, d) / d2.sqrt());
            sum += w(cos_x, cos_y) / (PI * d2) * cell;
        }
    }
    sum
}

/// An off-axis patch perpendicular to its receiver: the rectangle `x ∈ [0.3, 1.5]`,
/// `y ∈ [0, 1]` in the plane `z = −0.7`, facing +Z, seen from a receiver at the origin facing
/// +Y. Here `cos θ_x ≠ cos θ_y` everywhere, so a formula that squares either cosine misses.
pub(crate) const PERPENDICULAR_PATCH: [[f64; 3]; 4] = [
    [0.3, 0.0, -0.7],
    [1.5, 0.0, -0.7],
    [1.5, 1.0, -0.7],
    [0.3, 1.0, -0.7],
];

/// The form factor from the receiver of [`PERPENDICULAR_PATCH`] to the patch, by Lambert's
/// contour formula. Checks, on the way, that a midpoint grid of `cos θ_x cos θ_y` agrees and
/// that each one-cosine variant is more than 15 % off (measured: `cos² θ_x` 19 % low,
/// `cos² θ_y` 84 % high), so that a test allowing 15 % or less catches either.
pub(crate) fn perpendicular_form_factor() -> f64 {
    let (x, n) = ([0.0; 3], [0.0, 1.0, 0.0]);
    let f = form_factor_polygon(x, n, &PERPENDICULAR_PATCH);
    let grid = |w: fn(f64, f64) -> f64| form_factor_grid(x, n, &PERPENDICULAR_PATCH, 600, w);
    let both = grid(|cx, cy| cx * cy);
    assert!((both - f).abs() < 1e-5 * f, "grid {both} vs Lambert {f}");
    let receiver_squared = grid(|cx, _| cx * cx);
    let light_squared = grid(|_, cy| cy * cy);
    assert!(receiver_squared < 0.85 * f, "{receiver_squared} vs {f}");
    assert!(light_squared > 1.15 * f, "{light_squared} vs {f}");
    f
}

/// The lit patch of [`PERPENDICULAR_PATCH`], of albedo `rho_l`, under a directional light of
/// intensity `e` arriving at `arccos(cos_l)` from its normal.
pub(crate) fn lit_perpendicular_patch(e: f32, rho_l: f32) -> (Scene, f64) {
    let [c0, c1, _, c3] = PERPENDICULAR_PATCH.map(|c| Vec3::from(c.map(|x| x as f32)));
    let patch = rect(c0, c1 - c0, c3 - c0, rho_l);
    let direction = Vec3::new(0.3, -0.2, -1.0);
    let cos_l = 1.0 / direction.length() as f64;
    let light = Light::Directional {
        direction: direction.into(),
        color: [1.0; 3],
        intensity: e,
    };
    (scene_of(vec![patch], vec![light]), cos_l)
}

/// Lambert's contour formula gives Howell's C-11 value on a parallel rectangle with a corner
/// above the receiver, and the midpoint grid converges to both.
#[test]
fn lamberts_contour_formula_is_the_corner_formula_on_a_parallel_rectangle() {
    let (x, n) = ([0.0; 3], [0.0, 1.0, 0.0]);
    let parallel = [
        [0.0, 1.0, 0.0],
        [0.5, 1.0, 0.0],
        [0.5, 1.0, 0.9],
        [0.0, 1.0, 0.9],
    ];
    let lambert = form_factor_polygon(x, n, &parallel);
    let howell = form_factor_corner(0.5, 0.9, 1.0);
    assert!((lambert - howell).abs() < 1e-12, "{lambert} vs {howell}");
    let grid = form_factor_grid(x, n, &parallel, 400, |cx, cy| cx * cy);
    assert!((grid - howell).abs() < 1e-5 * howell, "{grid} vs {howell}");
}
