//! Light projections for reflective shadow maps (Dachsbacher & Stamminger, I3D 2005; Yang &
//! McKee, SIGGRAPH 2010): where each light's RSM looks, how a world point maps to an RSM texel,
//! and the area `A⊥` each texel stands for, which turns a texel into a VPL of known flux.
//!
//! Every party (the GPU RSM pass, the GPU gather, the CPU references) builds its RSM from the
//! same [`LightProjection`], so their texels are the same texels.
//!
//! # Implementation details
//!
//! - **Directional**: an orthographic projection along the light's direction whose window is the
//!   tight rectangle around the eight corners of the scene bounds seen from the light, and whose
//!   depth range covers them. `A⊥ = (width / size) × (height / size)`.
//! - **Spot**: a perspective projection from the light along its cone axis, vertical and
//!   horizontal field of view `2 × cone` (capped at `2 × MAX_HALF_FOV_DEGREES`).
//! - **Point**: a cube map, six square 90° perspective projections from the light along ±X, ±Y
//!   and ±Z ([`CUBE_FACES`], [`light_views`]): the omnidirectional shadow map of Gerasimov
//!   ("Omnidirectional Shadow Mapping", GPU Gems, 2004), each face also an RSM. Every direction
//!   from the light falls in exactly one face, that of its largest component ([`cube_face`]), so
//!   the faces' texels tile the sphere of directions: their solid angles add up to 4π and a
//!   point light inside a closed room lights, shadows and bounces in every direction. A face
//!   whose whole view misses the scene bounds has no projection (an empty layer).
//! - Perspective `A⊥ = d² × Ω_texel` with `Ω_texel = (2 tan(fov/2) / size)² × cos³ α`, `α` the
//!   angle of the texel centre off the axis and `d` the light–texel distance.
//! - Depth is wgpu's 0..1; the near and far planes of both kinds enclose the scene bounds
//!   (the perspective near plane stays at least `far × 1e-4` in front of a spot light, and
//!   [`CUBE_NEAR_FRACTION`] `× far` in front of a point light).
//! - Texel addressing: `uv = (ndc.x × 0.5 + 0.5, 0.5 − ndc.y × 0.5)`, texel `floor(uv × size)`.

use crate::scene::Light;
use glam::{Mat4, Vec3, Vec4};

/// The faces of a point light's cube map, in RSM layer order: `(the axis the face looks along,
/// the face view's up)`. Each face is a square 90° perspective view from the light (the six
/// views of a cube environment map, Greene 1986, used as shadow maps as in Gerasimov, GPU
/// Gems 2004); `composite.wgsl`'s `cube_face` picks them in this order.
pub const CUBE_FACES: [([f32; 3], [f32; 3]); 6] = [
    ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
    ([-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
    ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
    ([0.0, -1.0, 0.0], [0.0, 0.0, 1.0]),
    ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
    ([0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
];

/// The field of view of a cube map face: 90°.
pub const CUBE_FACE_FOV: f32 = std::f32::consts::FRAC_PI_2;

/// The nearest a cube map face's near plane comes to the light, as a fraction of its far
/// plane. A light inside the scene bounds has geometry all around it, so the near plane cannot
/// follow the bounds; at a spot light's `1e-4` a wall at the far plane has a 32-bit float depth
/// that rounds to 1 (the cleared depth) and is never drawn. At `1e-2` the farthest surface
/// keeps about 170 float steps below 1; surfaces nearer the light than 1 % of the face's far
/// distance are clipped.
pub const CUBE_NEAR_FRACTION: f32 = 1e-2;

/// The cube map face ([`CUBE_FACES`] index) that sees direction `d` from the light: the axis of
/// `d`'s largest component by magnitude, ties going to X before Y before Z, and a zero
/// component counting as positive. `cube_face` in `composite.wgsl` is the same rule.
pub fn cube_face(d: Vec3) -> usize {
    let a = d.abs();
    let (axis, positive) = if a.x >= a.y && a.x >= a.z {
        (0, d.x >= 0.0)
    } else if a.y >= a.z {
        (1, d.y >= 0.0)
    } else {
        (2, d.z >= 0.0)
    };
    2 * axis + usize::from(!positive)
}

/// How many RSM views (array layers) `light` has: six cube faces for a point light, one map
/// for a directional or spot light.
pub fn view_count(light: &Light) -> usize {
    match light {
        Light::Point { .. } => CUBE_FACES.len(),
        Light::Directional { .. } | Light::Spot { .. } => 1,
    }
}

/// The RSM views of `light` over a scene whose bounds are `scene_min..scene_max`, one per
/// array layer ([`view_count`] of them): [`LightProjection::for_light`] for a directional or
/// spot light, the six faces of [`LightProjection::cube_face`] for a point light. A view is
/// `None` where there is nothing to project (see those functions).
pub fn light_views(
    light: &Light,
    scene_min: [f32; 3],
    scene_max: [f32; 3],
) -> Vec<Option<LightProjection>> {
    match *light {
        Light::Point { position, .. } => (0..CUBE_FACES.len())
            .map(|face| LightProjection::cube_face(position, face, scene_min, scene_max))
            .collect(),
        Light::Directional { .. } | Light::Spot { .. } => {
            vec![LightProjection::for_light(light, scene_min, scene_max)]
        }
    }
}

/// The largest half field of view of a spot light's projection, in degrees: spot cones wider
/// than this are covered only within this half angle.
pub const MAX_HALF_FOV_DEGREES: f32 = 80.0;

/// The shape of a [`LightProjection`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ProjectionKind {
    /// Orthographic (directional lights): the window's extent in world units.
    Orthographic {
        /// World-space width of the window (along the light view's +X).
        width: f32,
        /// World-space height of the window (along the light view's +Y).
        height: f32,
    },
    /// Perspective (spot and point lights), square, looking along the light view's −Z.
    Perspective {
        /// Full field of view, both vertical and horizontal, in radians.
        fov: f32,
    },
}

/// Where one light's reflective shadow map looks: see the module docs (`projection.rs`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightProjection {
    /// World → clip (wgpu depth 0..1).
    pub view_proj: Mat4,
    /// World → light view (right-handed, looking down −Z).
    pub view: Mat4,
    /// Orthographic or perspective, with its extent.
    pub kind: ProjectionKind,
}

impl LightProjection {
    /// The projection of the one RSM of a directional or spot `light` over a scene whose
    /// bounds are `scene_min..scene_max`.
    ///
    /// `None` when there is nothing to project: non-finite or inverted bounds, a light whose
    /// direction is zero or not finite, a spot light whose whole scene lies behind it, or a
    /// point light, which has six views instead ([`light_views`], [`Self::cube_face`]).
    pub fn for_light(light: &Light, scene_min: [f32; 3], scene_max: [f32; 3]) -> Option<Self> {
        let (min, max) = valid_bounds(scene_min, scene_max)?;
        let center = (min + max) * 0.5;
        let corners = corners(min, max);
        match *light {
            Light::Directional { direction, .. } => {
                let dir = unit(direction)?;
                let radius = ((max - min).length() * 0.5).max(1e-3);
                let eye = center - dir * (2.0 * radius);
                let view = Mat4::look_at_rh(eye, center, up_for(dir));
                let (lo, hi) = view_space_box(&view, &corners);
                // Never a zero-area window: a flat scene seen edge-on still gets a sliver.
                let pad = radius * 1e-4;
                let (x0, x1) = (lo.x - pad, hi.x + pad);
                let (y0, y1) = (lo.y - pad, hi.y + pad);
                // View space looks down −Z: depth is −z.
                let near = (-hi.z - pad).max(0.0);
                let far = -lo.z + pad;
                let projection = Mat4::orthographic_rh(x0, x1, y0, y1, near, far);
                Some(Self {
                    view_proj: projection * view,
                    view,
                    kind: ProjectionKind::Orthographic {
                        width: x1 - x0,
                        height: y1 - y0,
                    },
                })
            }
            Light::Spot {
                position,
                direction,
                cone_degrees,
                ..
            } => {
                let eye = Vec3::from(position);
                let dir = unit(direction)?;
                if !eye.is_finite() || !cone_degrees.is_finite() || cone_degrees <= 0.0 {
                    return None;
                }
                let half = cone_degrees.min(MAX_HALF_FOV_DEGREES).to_radians();
                Self::perspective(eye, dir, up_for(dir), 2.0 * half, 1e-4, &corners)
            }
            Light::Point { .. } => None,
        }
    }

    /// Face `face` ([`CUBE_FACES`] index) of the cube map of a point light at `position` over
    /// a scene whose bounds are `scene_min..scene_max`: a square 90° perspective view along the
    /// face's axis, with the face's up, whose depth range covers the bounds. `None` for
    /// non-finite or inverted bounds, a position that is not finite, a face index past 5, or a
    /// face whose whole view lies behind the light (the bounds are all on the other side).
    pub fn cube_face(
        position: [f32; 3],
        face: usize,
        scene_min: [f32; 3],
        scene_max: [f32; 3],
    ) -> Option<Self> {
        let (min, max) = valid_bounds(scene_min, scene_max)?;
        let eye = Vec3::from(position);
        let (axis, up) = CUBE_FACES.get(face)?;
        if !eye.is_finite() {
            return None;
        }
        let (axis, up) = (Vec3::from(*axis), Vec3::from(*up));
        Self::perspective(
            eye,
            axis,
            up,
            CUBE_FACE_FOV,
            CUBE_NEAR_FRACTION,
            &corners(min, max),
        )
    }

    /// A square perspective projection from `eye` along `dir` (with `up`) whose depth range
    /// covers `corners`, its near plane at least `near_fraction` of its far plane.
    fn perspective(
        eye: Vec3,
        dir: Vec3,
        up: Vec3,
        fov: f32,
        near_fraction: f32,
        corners: &[Vec3; 8],
    ) -> Option<Self> {
        let view = Mat4::look_at_rh(eye, eye + dir, up);
        let depths = corners.map(|c| (c - eye).dot(dir));
        let far_depth = depths.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let near_depth = depths.iter().copied().fold(f32::INFINITY, f32::min);
        if far_depth.is_nan() || far_depth <= 0.0 {
            return None;
        }
        let far = far_depth * (1.0 + 1e-3) + 1e-4;
        let near = (near_depth * (1.0 - 1e-3)).max(far * near_fraction);
        let projection = Mat4::perspective_rh(fov, 1.0, near, far);
        Some(Self {
            view_proj: projection * view,
            view,
            kind: ProjectionKind::Perspective { fov },
        })
    }

    /// The RSM coordinate of a world point, `(ndc.x × 0.5 + 0.5, 0.5 − ndc.y × 0.5)`, or `None`
    /// when the point projects outside the map (or lies behind a perspective light).
    /// Depth is not checked: the depth range covers the scene bounds.
    pub fn rsm_uv(&self, world: [f32; 3]) -> Option<[f32; 2]> {
        let clip = self.view_proj * Vec4::from((Vec3::from(world), 1.0));
        if clip.w.is_nan() || clip.w <= 0.0 {
            return None;
        }
        let (x, y) = (clip.x / clip.w, clip.y / clip.w);
        if !((-1.0..=1.0).contains(&x) && (-1.0..=1.0).contains(&y)) {
            return None;
        }
        Some([x * 0.5 + 0.5, 0.5 - y * 0.5])
    }

    /// The texel of a `size × size` map that a world point falls in: `floor(uv × size)`,
    /// clamped to the map (uv = 1 falls in the last texel).
    pub fn rsm_texel(&self, world: [f32; 3], size: u32) -> Option<[u32; 2]> {
        let uv = self.rsm_uv(world)?;
        let s = size as f32;
        Some(uv.map(|u| ((u * s).floor() as u32).min(size.saturating_sub(1))))
    }

    /// `A⊥` of `texel` in a `size × size` map, for a VPL at `distance` from the light (ignored
    /// for an orthographic projection): the texel's footprint on the light's image plane
    /// (orthographic) or `distance² × Ω_texel` (perspective). See the module docs (`projection.rs`).
    pub fn texel_area(&self, texel: [u32; 2], size: u32, distance: f32) -> f32 {
        let s = size.max(1) as f32;
        match self.kind {
            ProjectionKind::Orthographic { width, height } => (width / s) * (height / s),
            ProjectionKind::Perspective { fov } => {
                let t = (fov * 0.5).tan();
                let [x, y] = texel_ndc(texel, size);
                // The texel centre's direction in view space is (x·t, y·t, −1).
                let cos_alpha = 1.0 / (1.0 + (x * t).powi(2) + (y * t).powi(2)).sqrt();
                let omega = (2.0 * t / s).powi(2) * cos_alpha.powi(3);
                distance * distance * omega
            }
        }
    }

    /// The world-space ray through the centre of `texel` of a `size × size` map: the point on
    /// the near plane and the unit direction toward the far plane.
    pub fn texel_ray(&self, texel: [u32; 2], size: u32) -> (Vec3, Vec3) {
        let (near, far) = self.texel_segment(texel, size);
        (near, (far - near).normalize_or_zero())
    }

    /// The segment through the centre of `texel` of a `size × size` map from the near plane to
    /// the far plane, in world space: what the light's rasterizer sees at that texel.
    pub fn texel_segment(&self, texel: [u32; 2], size: u32) -> (Vec3, Vec3) {
        let [x, y] = texel_ndc(texel, size);
        let inverse = self.view_proj.inverse();
        (
            inverse.project_point3(Vec3::new(x, y, 0.0)),
            inverse.project_point3(Vec3::new(x, y, 1.0)),
        )
    }
}

/// The NDC of the centre of `texel` in a `size × size` map (y up).
fn texel_ndc(texel: [u32; 2], size: u32) -> [f32; 2] {
    let s = size.max(1) as f32;
    let u = (texel[0] as f32 + 0.5) / s;
    let v = (texel[1] as f32 + 0.5) / s;
    [u * 2.0 - 1.0, 1.0 - v * 2.0]
}

/// The radiance scale `E` a light delivers at `world`, as `shade()` in `common.wgsl` computes it
/// (before the cos θ of the receiving surface): `colour × intensity` for a directional light,
/// divided by `d²` for point and spot lights, and for a spot light times the cone's smoothstep
/// `smoothstep(cos(cone) − 0.02, cos(cone), cos(angle off the axis))`.
pub fn light_radiance_at(light: &Light, world: [f32; 3]) -> [f32; 3] {
    let scale = |c: [f32; 3], s: f32| c.map(|x| x * s);
    match *light {
        Light::Directional {
            color, intensity, ..
        } => scale(color, intensity),
        Light::Point {
            position,
            color,
            intensity,
        } => {
            let d2 = (Vec3::from(world) - Vec3::from(position))
                .length_squared()
                .max(1e-8);
            scale(color, intensity / d2)
        }
        Light::Spot {
            position,
            direction,
            color,
            intensity,
            cone_degrees,
        } => {
            let d = Vec3::from(world) - Vec3::from(position);
            let d2 = d.length_squared().max(1e-8);
            let axis = Vec3::from(direction).normalize_or(Vec3::NEG_Y);
            let c = (d / d2.sqrt()).dot(axis);
            let edge = cone_degrees.to_radians().cos();
            scale(color, intensity * smoothstep(edge - 0.02, edge, c) / d2)
        }
    }
}

/// The unit direction from `world` toward `light` (for a directional light, against its travel).
pub fn direction_to_light(light: &Light, world: [f32; 3]) -> Vec3 {
    match *light {
        Light::Directional { direction, .. } => -Vec3::from(direction).normalize_or(Vec3::NEG_Y),
        Light::Point { position, .. } | Light::Spot { position, .. } => {
            (Vec3::from(position) - Vec3::from(world)).normalize_or_zero()
        }
    }
}

/// WGSL's `smoothstep`.
fn smoothstep(edge0: f32, edge1: f32, x: f32) -> f32 {
    let t = ((x - edge0) / (edge1 - edge0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// `d` normalised, or `None` when it is zero or not finite.
fn unit(d: [f32; 3]) -> Option<Vec3> {
    Vec3::from(d).try_normalize()
}

/// `(min, max)` when the bounds are finite and not inverted.
fn valid_bounds(scene_min: [f32; 3], scene_max: [f32; 3]) -> Option<(Vec3, Vec3)> {
    let (min, max) = (Vec3::from(scene_min), Vec3::from(scene_max));
    (min.is_finite() && max.is_finite() && min.cmple(max).all()).then_some((min, max))
}

/// An up vector not parallel to `dir`.
fn up_for(dir: Vec3) -> Vec3 {
    if dir.y.abs() > 0.99 {
        Vec3::Z
    } else {
        Vec3::Y
    }
}

/// The eight corners of the box `min..max`.
fn corners(min: Vec3, max: Vec3) -> [Vec3; 8] {
    std::array::from_fn(|i| {
        Vec3::new(
            if i & 1 == 0 { min.x } else { max.x },
            if i & 2 == 0 { min.y } else { max.y },
            if i & 4 == 0 { min.z } else { max.z },
        )
    })
}

/// The view-space bounds of `points`.
fn view_space_box(view: &Mat4, points: &[Vec3; 8]) -> (Vec3, Vec3) {
    points.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), &p| {
            let v = view.transform_point3(p);
            (lo.min(v), hi.max(v))
        },
    )
}

#[cfg(test)]
mod tests {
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
            ProjectionKind::Perspective {
                fov: 60f32.to_radians()
            }
        );
        // A point on the cone, rotated about the view's x axis, lands on the map's top or
        // bottom edge.
        let side = axis.cross(Vec3::Y).normalize();
        let edge = glam::Quat::from_axis_angle(side, 30f32.to_radians() * 0.999) * axis;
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
}
