//! R2, the independent one-bounce diffuse reference: Monte Carlo integration of the rendering
//! equation's first bounce over the scene's surfaces, with exact visibility everywhere.
//!
//! # Why it exists
//!
//! [R1](super::indirect) is exact about what it computes, but it computes the renderer's own
//! shortcut: the light of the reflective-shadow-map (RSM) texels in a kernel around the
//! receiver's projection into each light's map (Dachsbacher & Stamminger, I3D 2005, cited here
//! only for contrast). A receiver outside a light's view, or far from the lit surface in map
//! space, gets nothing from R1 however much light reaches it. A GPU test against R1 can only
//! show that the GPU implements the shortcut; a test against R2 shows how far the shortcut is
//! from the light. R2 shares nothing with it: no RSM, no kernel, no VPLs, no distance guard.
//!
//! # What it computes
//!
//! For a receiver `x` with unit normal `n_x` and albedo `ρ_x`, the one-bounce indirect
//! irradiance
//!
//! ```text
//! E_ind(x) = ∫ over the opaque surfaces y of  L_o(y → x) cos θ_x cos θ_y / |x − y|² V(x, y) dA_y
//! L_o(y)   = ρ_y / π × E_dir(y)
//! E_dir(y) = π × Σ_lights radiance_l(y) × max(0, n_y · ω_l(y)) × V(light l, y)
//! ```
//!
//! reported as the outgoing radiance `ρ_x / π × E_ind(x)` (as [`super::indirect::indirect`]
//! reports it, so that R1 and R2 compare value for value). `radiance_l` and `ω_l` are the
//! renderer's light models ([`light_sample`], from `sample_light` in
//! `crates/lamina/src/shaders/common.wgsl`); the factor π turns Lamina's radiance scale (π
//! folded in, see [`crate::gi`]) into irradiance, so that `L_o(y) = ρ_y Σ radiance_l cos θ_l`
//! is the direct radiance `shade()` draws at `y` without the ambient term. Both visibilities
//! are exact segment tests against a [`Bvh`] of the blocker triangles (those of
//! [`super::indirect::blocker_bvh`]).
//!
//! Light models, sample counts and seeds aside, R2 takes no parameter: no distance guard, no
//! map resolution. Its only approximation is its noise.
//!
//! # Estimators and noise
//!
//! [`Estimator::Hemisphere`] (the default) casts cosine-weighted rays from `x` (pdf
//! `cos θ_x / π`): each sample is `π L_o(y)` at the closest hit `y`, so every sample is bounded
//! and the variance is finite everywhere, also next to the lit surface. [`Estimator::Area`]
//! picks a surface triangle in proportion to its area and a uniform point on it (pdf `1/A`):
//! each sample is `A L_o cos θ_x cos θ_y / d² V`, which has less noise for small or distant
//! lit surfaces but is unbounded close to them. Both are unbiased; they share the light model
//! and nothing else, so their agreement is itself a check. [`Estimator::Combined`] draws half
//! its samples each way and weighs them by the balance heuristic (Veach & Guibas, "Optimally
//! Combining Sampling Techniques for Monte Carlo Rendering", SIGGRAPH 1995): a pair of one
//! direction from each strategy gives `Σ f(ω) / (p_hemisphere(ω) + p_area(ω))`, `f = L_o cos
//! θ_x` per unit solid angle and `p_area(ω) = d² / (A cos θ_y)` the area pdf in solid angle.
//! Each sample is then bounded by what the better strategy for its direction would give, so it
//! keeps the area samples' low noise on small lit surfaces and the hemisphere's bound next to
//! large ones (a floor meeting a lit wall, where area samples alone leave neighbouring pixels
//! 5 and 255 sRGB8 steps apart at 4096 samples).
//!
//! Every receiver gets its own deterministic stream of a PCG32 generator (O'Neill 2014),
//! seeded from [`OneBounceSettings::seed`] and the receiver's index, so that a result does not
//! depend on the thread count. Each [`Estimate`] carries its own standard error, the sample
//! standard deviation over `√N`: the noise to allow for when comparing.
//!
//! # Which surfaces take part
//!
//! Transparent meshes ([`crate::scene::Mesh::is_transparent`]) neither reflect nor block; they
//! **filter**: light crossing them keeps their transmittance ([`super::filters`]: over
//! `1 − α`, multiply `1 − α + α·c` per channel, additive all), the product over every layer
//! crossed, on both legs — light to surface (`E_dir(y)` and the direct irradiance) and surface
//! to receiver (each sample of `E_ind(x)`). The GPU filters only the first leg
//! (`docs/indirect-illumination.md`, "Light through transparent surfaces"), so GPU tests
//! compare scenes whose second leg crosses no filter. Invisible stencil writers block but do
//! not reflect; unlit meshes reflect (albedo = base colour, lit by
//! the lights) but receive nothing. Surfaces are two-sided Lambertian: a side reflects the light
//! that reaches that side. The albedo is the material's base colour: **textures and alpha masks
//! are ignored**, so compare on untextured scenes. The ambient term is not light and is not
//! reflected. The `cos θ_y` of the area measure uses the triangle's geometric normal; `E_dir`
//! uses the interpolated vertex normal, as `shade()` does.

use super::filters::Filters;
use super::indirect::{
    cpu_receivers, is_surface, parallel_map_reporting, triangles_of, Receiver, RAY_OFFSET,
};
use crate::geometry::{Aabb, Bvh};
use crate::scene::{Camera, Light, Scene};
use glam::Vec3;
use std::f32::consts::PI;

/// How R2 draws its samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Estimator {
    /// Cosine-weighted rays from the receiver to the closest surface (bounded samples).
    #[default]
    Hemisphere,
    /// Uniform points on the surfaces, triangles picked in proportion to their area.
    Area,
    /// Half the samples each way, weighed by the balance heuristic (see the module docs).
    Combined,
}

/// The sample count, estimator and seed of R2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OneBounceSettings {
    /// Samples per receiver (at least 2 are taken, so that the standard error exists); with
    /// [`Estimator::Combined`], half of them from each strategy, in pairs.
    pub samples: u32,
    /// Which estimator draws them.
    pub estimator: Estimator,
    /// Seed of every receiver's random stream.
    pub seed: u64,
}

impl Default for OneBounceSettings {
    fn default() -> Self {
        Self {
            samples: 1024,
            estimator: Estimator::Hemisphere,
            seed: 0x5eed_0f12,
        }
    }
}

/// R2 at one receiver: the indirect radiance and its standard error, linear RGB.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Estimate {
    /// The estimate of `ρ_x / π × E_ind(x)` (see the [module docs](self)).
    pub radiance: [f32; 3],
    /// The standard error of `radiance`, per channel.
    pub std_error: [f32; 3],
}

/// What a light delivers at a point: the unit direction toward the light and the radiance
/// scale before the receiving cos θ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit direction from the point toward the light.
    pub to_light: Vec3,
    /// `colour × intensity`, over `d²` for point and spot lights, times the spot's edge.
    pub radiance: Vec3,
}

/// The renderer's light model, written out again from `sample_light` in
/// `crates/lamina/src/shaders/common.wgsl`: a directional light delivers `colour × intensity`
/// from against its direction; point and spot lights divide it by `max(d², 1e-8)`; a spot light
/// multiplies by `smoothstep(cos(cone) − 0.02, cos(cone), c)`, `c` the cosine between its axis
/// and the direction from the light to the point. A zero direction or axis counts as straight
/// down (as the host's light upload normalises it).
pub fn light_sample(light: &Light, point: Vec3) -> LightSample {
    let rgb = |c: [f32; 3], s: f32| Vec3::from(c) * s;
    match *light {
        Light::Directional {
            direction,
            color,
            intensity,
        } => LightSample {
            to_light: -Vec3::from(direction).normalize_or(Vec3::NEG_Y),
            radiance: rgb(color, intensity),
        },
        Light::Point {
            position,
            color,
            intensity,
        } => {
            let d = Vec3::from(position) - point;
            let d2 = d.length_squared().max(1e-8);
            LightSample {
                to_light: d / d2.sqrt(),
                radiance: rgb(color, intensity / d2),
            }
        }
        Light::Spot {
            position,
            direction,
            color,
            intensity,
            cone_degrees,
        } => {
            let d = Vec3::from(position) - point;
            let d2 = d.length_squared().max(1e-8);
            let to_light = d / d2.sqrt();
            let axis = Vec3::from(direction).normalize_or(Vec3::NEG_Y);
            let edge = cone_degrees.to_radians().cos();
            let (edge0, edge1) = (edge - crate::gi::SPOT_EDGE_COSINE, edge);
            let t = ((-to_light.dot(axis) - edge0) / (edge1 - edge0)).clamp(0.0, 1.0);
            LightSample {
                to_light,
                radiance: rgb(color, intensity / d2 * (t * t * (3.0 - 2.0 * t))),
            }
        }
    }
}

/// A small PCG32 generator (O'Neill 2014, `pcg32` with the reference multiplier).
#[derive(Clone, Debug)]
struct Pcg32 {
    state: u64,
    increment: u64,
}

impl Pcg32 {
    /// Stream `stream` of seed `seed`.
    fn new(seed: u64, stream: u64) -> Self {
        let mut rng = Self {
            state: 0,
            increment: (stream << 1) | 1,
        };
        rng.next_u32();
        rng.state = rng.state.wrapping_add(seed);
        rng.next_u32();
        rng
    }

    fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(self.increment);
        let shifted = (((old >> 18) ^ old) >> 27) as u32;
        shifted.rotate_right((old >> 59) as u32)
    }

    /// Uniform in `[0, 1)`.
    fn next_f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
    }
}

/// One blocker triangle as R2 needs it.
#[derive(Clone, Copy, Debug)]
struct Face {
    /// False for invisible stencil writers: they block but reflect nothing.
    surface: bool,
    /// Base colour.
    albedo: Vec3,
    /// Unit geometric normal (counter-clockwise front).
    normal: Vec3,
    /// Vertex normals (zero where the mesh has none).
    vertex_normals: [Vec3; 3],
}

/// One direction drawn toward a surface point `y`: the integrand of `E_ind` per unit solid
/// angle, `f = L_o(y) cos θ_x` times the filters on the way (zero where nothing lit is seen or
/// `y` is hidden), and the density of that direction under each strategy (per unit solid angle;
/// only meaningful where `f` is not zero).
#[derive(Clone, Copy, Debug)]
struct Draw {
    integrand: Vec3,
    hemisphere_pdf: f32,
    area_pdf: f32,
}

impl Draw {
    const NOTHING: Draw = Draw {
        integrand: Vec3::ZERO,
        hemisphere_pdf: 1.0,
        area_pdf: 1.0,
    };

    /// `f / pdf` for one density, zero where `f` is.
    fn over(&self, pdf: f32) -> Vec3 {
        if self.integrand == Vec3::ZERO {
            return Vec3::ZERO;
        }
        self.integrand / pdf
    }
}

/// R2 over one scene: the blocker BVH, the surface triangles and their area distribution.
/// Build it once and evaluate it at any receivers.
pub struct OneBounce<'a> {
    scene: &'a Scene,
    bvh: Bvh,
    filters: Filters,
    faces: Vec<Face>,
    /// Surface triangles of positive area (indices into `faces`) and their running area.
    area_faces: Vec<u32>,
    area_cdf: Vec<f64>,
    bounds: Aabb,
}

impl<'a> OneBounce<'a> {
    /// Collects the scene's blocker triangles (every mesh that is not transparent, in the
    /// order of [`super::indirect::blocker_bvh`]) and its surface triangles.
    pub fn new(scene: &'a Scene) -> Self {
        let (triangles, owners) = triangles_of(scene, |m| !m.is_transparent());
        let mut faces = Vec::with_capacity(triangles.len());
        let (mut area_faces, mut area_cdf) = (Vec::new(), Vec::new());
        let mut total = 0.0f64;
        let mut bounds = Aabb::EMPTY;
        for (i, (tri, &(m, first))) in triangles.iter().zip(&owners).enumerate() {
            let mesh = &scene.meshes[m as usize];
            let cross = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
            let vertex_normals = [0, 1, 2].map(|k| {
                let v = mesh.indices[(first + k) as usize] as usize;
                mesh.normals.get(v).map_or(Vec3::ZERO, |&n| Vec3::from(n))
            });
            let c = mesh.material.base_color;
            let face = Face {
                surface: is_surface(mesh),
                albedo: Vec3::new(c[0], c[1], c[2]),
                normal: cross.normalize_or_zero(),
                vertex_normals,
            };
            let area = 0.5 * cross.length() as f64;
            if face.surface && area.is_finite() && area > 0.0 {
                total += area;
                area_faces.push(i as u32);
                area_cdf.push(total);
            }
            if tri.iter().all(|p| p.is_finite()) {
                bounds = bounds.union(Aabb::of_triangle(tri));
            }
            faces.push(face);
        }
        Self {
            scene,
            bvh: Bvh::new(triangles),
            filters: Filters::new(scene),
            faces,
            area_faces,
            area_cdf,
            bounds,
        }
    }

    /// The total area of the reflecting surfaces.
    pub fn surface_area(&self) -> f64 {
        self.area_cdf.last().copied().unwrap_or(0.0)
    }

    /// A length that takes a segment from `p` out of the scene's bounds in any direction.
    fn reach(&self, p: Vec3) -> f32 {
        if self.bounds.min.cmpgt(self.bounds.max).any() {
            return 1.0;
        }
        let half = (self.bounds.max - self.bounds.min).length() * 0.5;
        (self.bounds.center() - p).length() + half + 1.0
    }

    /// The direct irradiance `E_dir = π Σ radiance_l max(0, n·ω_l) V` (physical units) at
    /// `point` on a surface of unit normal `normal`, from every light of the scene, each seen
    /// through an exact shadow segment from `point + normal × RAY_OFFSET` to the light (for a
    /// directional light, out of the scene's bounds) and filtered by the transparent layers
    /// that segment crosses ([`Filters::along`]).
    pub fn direct_irradiance(&self, point: Vec3, normal: Vec3) -> Vec3 {
        self.direct_from(point, normal, normal)
    }

    /// [`Self::direct_irradiance`] with the shadow segment leaving along `offset_normal`.
    fn direct_from(&self, point: Vec3, normal: Vec3, offset_normal: Vec3) -> Vec3 {
        let from = point + offset_normal * RAY_OFFSET;
        let mut e = Vec3::ZERO;
        for light in &self.scene.lights {
            let s = light_sample(light, point);
            let cos = normal.dot(s.to_light);
            if cos <= 0.0 || s.radiance.max_element() <= 0.0 {
                continue;
            }
            let to = match *light {
                Light::Point { position, .. } | Light::Spot { position, .. } => {
                    Vec3::from(position)
                }
                Light::Directional { .. } => from + s.to_light * self.reach(from),
            };
            if !self.bvh.segment_blocked(from, to) {
                e += s.radiance * cos * self.filters.along(from, to);
            }
        }
        e * PI
    }

    /// `L_o(y)` of face `index` at `y`, on its side that faces `toward` (a direction away from
    /// the surface), and that side's geometric normal.
    fn outgoing(&self, index: u32, y: Vec3, weights: [f32; 3], toward: Vec3) -> (Vec3, Vec3) {
        let face = &self.faces[index as usize];
        let side = if face.normal.dot(toward) < 0.0 {
            -face.normal
        } else {
            face.normal
        };
        let interpolated: Vec3 = (0..3).map(|k| face.vertex_normals[k] * weights[k]).sum();
        let shading = interpolated.try_normalize().unwrap_or(side);
        let shading = if shading.dot(side) < 0.0 {
            -shading
        } else {
            shading
        };
        let e = self.direct_from(y, shading, side);
        (face.albedo / PI * e, side)
    }

    /// The area pdf, per unit solid angle at `x`, of a point at distance² `d2` on a surface
    /// whose normal makes cosine `cos_y` with the direction back to `x`.
    fn area_pdf(&self, d2: f32, cos_y: f32) -> f32 {
        d2 / (self.surface_area() as f32 * cos_y)
    }

    /// One sample of `E_ind` at `x` (unit normal `n`) with the hemisphere estimator.
    fn hemisphere_sample(&self, x: Vec3, n: Vec3, rng: &mut Pcg32) -> Vec3 {
        let draw = self.hemisphere_draw(x, n, rng);
        draw.over(draw.hemisphere_pdf)
    }

    /// A cosine-weighted direction from `x` (unit normal `n`) and what it sees.
    fn hemisphere_draw(&self, x: Vec3, n: Vec3, rng: &mut Pcg32) -> Draw {
        let (u1, u2) = (rng.next_f32(), rng.next_f32());
        let r = u1.sqrt();
        let phi = 2.0 * PI * u2;
        let (t, b) = n.any_orthonormal_pair();
        let dir = (t * (r * phi.cos()) + b * (r * phi.sin()) + n * (1.0 - u1).max(0.0).sqrt())
            .normalize();
        let origin = x + n * RAY_OFFSET;
        let Some((index, hit)) = self.bvh.closest_hit(origin, dir, f32::INFINITY) else {
            return Draw::NOTHING;
        };
        if !self.faces[index as usize].surface {
            return Draw::NOTHING;
        }
        let y = origin + dir * hit.t;
        let weights = [1.0 - hit.u - hit.v, hit.u, hit.v];
        let (lo, side) = self.outgoing(index, y, weights, -dir);
        let cos_x = n.dot(dir);
        let cos_y = side.dot(-dir);
        if lo == Vec3::ZERO || cos_x <= 0.0 || cos_y <= 0.0 {
            return Draw::NOTHING;
        }
        Draw {
            integrand: lo * cos_x * self.filters.along(origin, y),
            hemisphere_pdf: cos_x / PI,
            area_pdf: self.area_pdf(hit.t * hit.t, cos_y),
        }
    }

    /// One sample of `E_ind` at `x` (unit normal `n`) with the area estimator.
    fn area_sample(&self, x: Vec3, n: Vec3, rng: &mut Pcg32) -> Vec3 {
        let draw = self.area_draw(x, n, rng);
        draw.over(draw.area_pdf)
    }

    /// One sample of `E_ind` at `x` (unit normal `n`) with the combined estimator: a direction
    /// from each strategy, each weighed by the balance heuristic.
    fn combined_sample(&self, x: Vec3, n: Vec3, rng: &mut Pcg32) -> Vec3 {
        let hemisphere = self.hemisphere_draw(x, n, rng);
        let area = self.area_draw(x, n, rng);
        [hemisphere, area]
            .iter()
            .map(|d| d.over(d.hemisphere_pdf + d.area_pdf))
            .sum()
    }

    /// A uniform point on the surfaces (triangles picked in proportion to their area) and what
    /// it sends `x` (unit normal `n`).
    fn area_draw(&self, x: Vec3, n: Vec3, rng: &mut Pcg32) -> Draw {
        let total = self.surface_area();
        if total <= 0.0 {
            return Draw::NOTHING;
        }
        let pick = rng.next_f32() as f64 * total;
        let k = self
            .area_cdf
            .partition_point(|&c| c <= pick)
            .min(self.area_faces.len() - 1);
        let index = self.area_faces[k];
        let [p0, p1, p2] = self.bvh.triangles()[index as usize];
        let (u1, u2) = (rng.next_f32(), rng.next_f32());
        let s = u1.sqrt();
        let weights = [1.0 - s, s * (1.0 - u2), s * u2];
        let y = p0 * weights[0] + p1 * weights[1] + p2 * weights[2];
        let d = y - x;
        let d2 = d.length_squared();
        if d2.is_nan() || d2 <= 0.0 {
            return Draw::NOTHING;
        }
        let dir = d / d2.sqrt();
        let cos_x = n.dot(dir);
        if cos_x <= 0.0 {
            return Draw::NOTHING;
        }
        let (lo, side) = self.outgoing(index, y, weights, -dir);
        let cos_y = side.dot(-dir);
        if cos_y <= 0.0 || lo == Vec3::ZERO {
            return Draw::NOTHING;
        }
        let (from, to) = (x + n * RAY_OFFSET, y + side * RAY_OFFSET);
        if self.bvh.segment_blocked(from, to) {
            return Draw::NOTHING;
        }
        Draw {
            integrand: lo * cos_x * self.filters.along(from, to),
            hemisphere_pdf: cos_x / PI,
            area_pdf: self.area_pdf(d2, cos_y),
        }
    }

    /// R2 at one receiver, with random stream `stream` (the receiver's index in
    /// [`one_bounce`]). An unlit receiver gets zero, as in R1.
    pub fn estimate(
        &self,
        receiver: &Receiver,
        settings: &OneBounceSettings,
        stream: u64,
    ) -> Estimate {
        let Some(n) = receiver.normal.try_normalize() else {
            return Estimate::default();
        };
        if !receiver.lit {
            return Estimate::default();
        }
        let mut rng = Pcg32::new(settings.seed, stream);
        let count = match settings.estimator {
            Estimator::Combined => settings.samples / 2,
            _ => settings.samples,
        }
        .max(2);
        let (mut sum, mut sum2) = ([0.0f64; 3], [0.0f64; 3]);
        for _ in 0..count {
            let f = match settings.estimator {
                Estimator::Hemisphere => self.hemisphere_sample(receiver.position, n, &mut rng),
                Estimator::Area => self.area_sample(receiver.position, n, &mut rng),
                Estimator::Combined => self.combined_sample(receiver.position, n, &mut rng),
            };
            for c in 0..3 {
                sum[c] += f[c] as f64;
                sum2[c] += (f[c] as f64).powi(2);
            }
        }
        let count = count as f64;
        let mut out = Estimate::default();
        for c in 0..3 {
            let scale = receiver.albedo[c] as f64 / std::f64::consts::PI;
            let mean = sum[c] / count;
            let variance = ((sum2[c] - count * mean * mean) / (count - 1.0)).max(0.0);
            out.radiance[c] = (scale * mean) as f32;
            out.std_error[c] = (scale.abs() * (variance / count).sqrt()) as f32;
        }
        out
    }
}

/// R2 at explicit receivers (position, normal, albedo; `None` and unlit receivers get zero):
/// the outgoing indirect radiance `ρ_x / π × E_ind(x)` with its standard error, receiver `i`
/// on random stream `i`.
pub fn one_bounce(
    scene: &Scene,
    receivers: &[Option<Receiver>],
    settings: &OneBounceSettings,
) -> Vec<Estimate> {
    one_bounce_reporting(scene, receivers, settings, &|_| {})
}

/// [`one_bounce`], calling `done(n)` from the worker threads each time `n` more receivers are
/// finished (for a progress bar: R2 at 4096 samples takes minutes over a large frame).
pub fn one_bounce_reporting(
    scene: &Scene,
    receivers: &[Option<Receiver>],
    settings: &OneBounceSettings,
    done: &(dyn Fn(usize) + Sync),
) -> Vec<Estimate> {
    let r2 = OneBounce::new(scene);
    parallel_map_reporting(
        receivers.len(),
        |i| {
            receivers[i]
                .as_ref()
                .map_or(Estimate::default(), |r| r2.estimate(r, settings, i as u64))
        },
        done,
    )
}

/// R2 at the surfaces a `width × height` frame through `camera` sees, row-major, top row first:
/// the receivers of [`cpu_receivers`] (R1's G-buffer, one ray per pixel centre) through
/// [`one_bounce`]. Background pixels get zero.
pub fn one_bounce_image(
    scene: &Scene,
    camera: &Camera,
    width: u32,
    height: u32,
    settings: &OneBounceSettings,
) -> Vec<Estimate> {
    one_bounce(
        scene,
        &cpu_receivers(scene, camera, width, height),
        settings,
    )
}

#[cfg(test)]
mod tests;
