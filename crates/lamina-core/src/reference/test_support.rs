//! Scenes and closed forms that the tests of both indirect-light references ([R1](super::indirect)
//! and [R2](super::one_bounce)) build on.

use crate::scene::{Camera, Light, Mesh, Scene, DEFAULT_BACKGROUND};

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

/// The form factor from a differential area to a parallel rectangle `a × b` at distance `d`
/// whose corner lies on the area's normal (Howell's catalogue, C-11):
/// `1/(2π) [A/√(1+A²) atan(B/√(1+A²)) + B/√(1+B²) atan(A/√(1+B²))]`, `A = a/d`, `B = b/d`.
pub(crate) fn form_factor_corner(a: f64, b: f64, d: f64) -> f64 {
    let (a, b) = (a / d, b / d);
    let (sa, sb) = ((1.0 + a * a).sqrt(), (1.0 + b * b).sqrt());
    (a / sa * (b / sa).atan() + b / sb * (a / sb).atan()) / (2.0 * std::f64::consts::PI)
}
