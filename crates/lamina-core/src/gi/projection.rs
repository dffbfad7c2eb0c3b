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
//!   horizontal field of view twice the cone with its smooth edge ([`spot_reach_degrees`];
//!   capped at `2 × MAX_HALF_FOV_DEGREES`), so every surface the spot lights is in its map.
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

/// How far below `cos(cone)` a spot light's smooth edge reaches, in cosine: its radiance is
/// `smoothstep(cos(cone) − SPOT_EDGE_COSINE, cos(cone), cos(angle off the axis))` (as
/// `common.wgsl`'s `sample_light`).
pub const SPOT_EDGE_COSINE: f32 = 0.02;

/// The half angle, in degrees, out to which a spot light of cone `cone_degrees` sheds any light:
/// the cone and its smooth edge ([`SPOT_EDGE_COSINE`]).
pub fn spot_reach_degrees(cone_degrees: f32) -> f32 {
    (cone_degrees.to_radians().cos() - SPOT_EDGE_COSINE)
        .max(-1.0)
        .acos()
        .to_degrees()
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
                let half = spot_reach_degrees(cone_degrees)
                    .min(MAX_HALF_FOV_DEGREES)
                    .to_radians();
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
/// `smoothstep(cos(cone) − SPOT_EDGE_COSINE, cos(cone), cos(angle off the axis))`.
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
            scale(
                color,
                intensity * smoothstep(edge - SPOT_EDGE_COSINE, edge, c) / d2,
            )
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
mod tests;
