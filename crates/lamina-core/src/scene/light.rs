//! Light sources, and the light a scene gets when it names none.

/// A light source. Intensities are in arbitrary linear units; `color × intensity` is the radiance scale.
#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    /// Light from infinitely far away, travelling along `direction`.
    Directional {
        /// Direction the light travels (need not be normalised).
        direction: [f32; 3],
        /// Linear RGB colour.
        color: [f32; 3],
        /// Scale applied to `color`.
        intensity: f32,
    },
    /// An omnidirectional point light with inverse-square fall-off.
    Point {
        /// World position.
        position: [f32; 3],
        /// Linear RGB colour.
        color: [f32; 3],
        /// Scale applied to `color`.
        intensity: f32,
    },
    /// A spot light: a point light restricted to a cone around `direction`.
    Spot {
        /// World position.
        position: [f32; 3],
        /// Axis of the cone (need not be normalised).
        direction: [f32; 3],
        /// Linear RGB colour.
        color: [f32; 3],
        /// Scale applied to `color`.
        intensity: f32,
        /// Half angle of the cone, in degrees.
        cone_degrees: f32,
    },
}

/// The light given to scenes that name none: white, from above and in front.
pub fn default_light() -> Light {
    Light::Directional {
        direction: [-0.3, -1.0, -0.4],
        color: [1.0, 1.0, 1.0],
        intensity: 1.5,
    }
}
