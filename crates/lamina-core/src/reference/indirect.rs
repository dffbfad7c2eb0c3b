//! The CPU reference of one-bounce indirect light from reflective shadow maps ("R1, exact RSM"):
//! what the GPU gather and indirect shadow are tested against (Dachsbacher & Stamminger, I3D
//! 2005; Yang & McKee, SIGGRAPH 2010 course; Gruen, GPU Pro 2).
//!
//! Everything is ray cast through a [`Bvh`] instead of rasterized:
//!
//! - [`cpu_rsm`] casts one ray per RSM texel centre, from the light's near plane to its far
//!   plane ([`LightProjection::texel_segment`]), and turns what it hits into a [`Vpl`]: world
//!   position, the interpolated vertex normal flipped to face the light, and the flux
//!   `Φ = albedo × E × A⊥` ([`light_radiance_at`], [`LightProjection::texel_area`]).
//! - [`cpu_receivers`] casts one ray per pixel centre (pixel `(x, y)` at `(x + 0.5, y + 0.5)`,
//!   NDC y up, between the camera's near and far planes) and keeps what the G-buffer keeps: the
//!   position, the interpolated normal flipped to face the eye (as `shade()` does), the albedo,
//!   and whether the surface is lit.
//! - [`indirect`] sums, at every lit receiver, the VPL term of [`crate::gi`] over **every**
//!   texel of its `K × K` kernel of every light, optionally keeping only the VPLs that an exact
//!   segment test ([`Bvh::segment_blocked`]) finds visible. [`indirect_dithered`] is the
//!   gather's estimator: the dithered 1-in-`N²` subset, scaled by `N²`.
//!
//! # Which meshes take part
//!
//! As in the GPU passes: transparent meshes ([`Mesh::is_transparent`]) are in nothing;
//! invisible stencil writers are not surfaces (they draw no depth) but, like every mesh the
//! opaque pass draws, they block ([`blocker_bvh`] has the same triangles, in the same order, as
//! the GPU's blocker buffer); unlit meshes are surfaces and reflectors (albedo = base colour)
//! but receive no light. The reference reads the material's base colour only: textures and
//! alpha masks are ignored, so compare it with the GPU on untextured scenes.

use crate::geometry::{Bvh, Triangle};
use crate::gi::{direction_to_light, light_radiance_at, GiSettings, LightProjection};
use crate::scene::{Camera, Light, Mesh, Scene, Stencil};
use glam::Vec3;
use std::f32::consts::PI;

/// How far shadow segments start and end off their surfaces, along each surface's normal, in
/// world units: the receiver end moves along the receiver's normal, the VPL end along the
/// VPL's.
pub const RAY_OFFSET: f32 = 1e-3;

/// What the G-buffer holds at one pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Receiver {
    /// World position.
    pub position: Vec3,
    /// Unit normal, facing the eye.
    pub normal: Vec3,
    /// Linear albedo `ρ_p`.
    pub albedo: Vec3,
    /// False for unlit surfaces, which receive no light.
    pub lit: bool,
}

/// One virtual point light: an RSM texel that saw a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vpl {
    /// World position.
    pub position: Vec3,
    /// Unit normal, facing the light.
    pub normal: Vec3,
    /// Flux `Φ = albedo × E × A⊥`, linear RGB.
    pub flux: Vec3,
}

/// One light's reflective shadow map.
#[derive(Clone, Debug, PartialEq)]
pub struct RsmImage {
    /// Width and height in texels.
    pub size: u32,
    /// The light's projection.
    pub projection: LightProjection,
    /// `size × size` texels, row-major, top row first; `None` where the light saw no surface.
    pub texels: Vec<Option<Vpl>>,
}

/// Which VPLs [`indirect`] counts.
#[derive(Clone, Copy, Debug)]
pub enum Visibility<'a> {
    /// Every VPL of the kernel: the gather's light, without indirect shadows.
    Unshadowed,
    /// Only VPLs whose open segment to the receiver (both ends moved [`RAY_OFFSET`] along their
    /// normals) no blocker triangle meets: the light after indirect shadows.
    Exact(&'a Bvh),
}

/// True when the mesh is drawn into the G-buffer and the RSM.
pub(super) fn is_surface(mesh: &Mesh) -> bool {
    !mesh.is_transparent()
        && !matches!(
            mesh.material.stencil,
            Some(Stencil::Write {
                invisible: true,
                ..
            })
        )
}

/// The world-space triangles of the meshes that pass `keep`, mesh after mesh, with the mesh
/// and the first index of each.
pub(super) fn triangles_of(
    scene: &Scene,
    keep: impl Fn(&Mesh) -> bool,
) -> (Vec<Triangle>, Vec<(u32, u32)>) {
    let mut triangles = Vec::new();
    let mut owners = Vec::new();
    for (m, mesh) in scene.meshes.iter().enumerate() {
        if !keep(mesh) {
            continue;
        }
        for (k, tri) in mesh.indices.chunks_exact(3).enumerate() {
            let corner = |i: u32| mesh.positions.get(i as usize).map(|&p| Vec3::from(p));
            if let (Some(a), Some(b), Some(c)) = (corner(tri[0]), corner(tri[1]), corner(tri[2])) {
                triangles.push([a, b, c]);
                owners.push((m as u32, 3 * k as u32));
            }
        }
    }
    (triangles, owners)
}

/// The BVH of a scene's blocker triangles: every mesh that is not transparent, mesh after
/// mesh in scene order (the GPU blocker buffer's order).
pub fn blocker_bvh(scene: &Scene) -> Bvh {
    Bvh::new(triangles_of(scene, |m| !m.is_transparent()).0)
}

/// The surfaces the G-buffer and the RSM see, ready for ray casting.
struct Surfaces<'a> {
    scene: &'a Scene,
    bvh: Bvh,
    owners: Vec<(u32, u32)>,
}

/// What a ray hit: position, interpolated unit normal (not yet flipped), albedo, lit.
struct SurfacePoint {
    position: Vec3,
    normal: Vec3,
    albedo: Vec3,
    lit: bool,
}

impl<'a> Surfaces<'a> {
    fn new(scene: &'a Scene) -> Self {
        let (triangles, owners) = triangles_of(scene, is_surface);
        Self {
            scene,
            bvh: Bvh::new(triangles),
            owners,
        }
    }

    /// The nearest surface on the segment `a..b` (excluding `a`, including points up to `b`).
    fn first_hit(&self, a: Vec3, b: Vec3) -> Option<SurfacePoint> {
        let (index, hit) = self.bvh.closest_hit(a, b - a, 1.0f32.next_up())?;
        let (m, first) = self.owners[index as usize];
        let mesh = &self.scene.meshes[m as usize];
        let ids = [0, 1, 2].map(|k| mesh.indices[(first + k) as usize] as usize);
        let w = [1.0 - hit.u - hit.v, hit.u, hit.v];
        let blend =
            |attr: &[[f32; 3]]| -> Vec3 { (0..3).map(|k| Vec3::from(attr[ids[k]]) * w[k]).sum() };
        let position = blend(&mesh.positions);
        let [p0, p1, p2] = self.bvh.triangles()[index as usize];
        let geometric = (p1 - p0).cross(p2 - p0).normalize_or(Vec3::Y);
        let normal = blend(&mesh.normals).try_normalize().unwrap_or(geometric);
        let c = mesh.material.base_color;
        Some(SurfacePoint {
            position,
            normal,
            albedo: Vec3::new(c[0], c[1], c[2]),
            lit: !mesh.material.unlit,
        })
    }
}

/// `f` over `0..count`, split over the machine's cores ([`parallel_map_reporting`], reporting
/// nothing).
pub(super) fn parallel_map<R: Send + Default + Clone>(
    count: usize,
    f: impl Fn(usize) -> R + Sync,
) -> Vec<R> {
    parallel_map_reporting(count, f, &|_| {})
}

/// Items a worker of [`parallel_map_reporting`] takes at a time.
const PARALLEL_BLOCK: usize = 64;

/// `f` over `0..count` on the machine's threads (at most 16), which take blocks of
/// [`PARALLEL_BLOCK`] indices as they come free, so that uneven items (a frame's background
/// rows and its busy ones) keep every thread busy to the end. `f(i)` alone decides item `i`,
/// so the result does not depend on the thread count. After each block a worker calls
/// `done(n)`, `n` the items it finished.
pub(super) fn parallel_map_reporting<R: Send + Default + Clone>(
    count: usize,
    f: impl Fn(usize) -> R + Sync,
    done: &(dyn Fn(usize) + Sync),
) -> Vec<R> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(16);
    let next = AtomicUsize::new(0);
    let mut out = vec![R::default(); count];
    let parts: Vec<Vec<(usize, R)>> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                let (f, next) = (&f, &next);
                s.spawn(move || {
                    let mut part = Vec::new();
                    loop {
                        let first = next.fetch_add(PARALLEL_BLOCK, Ordering::Relaxed);
                        if first >= count {
                            return part;
                        }
                        let block = first..(first + PARALLEL_BLOCK).min(count);
                        let n = block.len();
                        part.extend(block.map(|i| (i, f(i))));
                        done(n);
                    }
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| {
                w.join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
            })
            .collect()
    });
    for (i, r) in parts.into_iter().flatten() {
        out[i] = r;
    }
    out
}

/// The RSM of `light` under `projection`, `size × size` texels, by ray casting (see the
/// [module docs](self)).
pub fn cpu_rsm(scene: &Scene, projection: &LightProjection, light: &Light, size: u32) -> RsmImage {
    let surfaces = Surfaces::new(scene);
    let texels = parallel_map((size as usize).pow(2), |i| {
        let texel = [i as u32 % size, i as u32 / size];
        let (near, far) = projection.texel_segment(texel, size);
        let hit = surfaces.first_hit(near, far)?;
        let to_light = direction_to_light(light, hit.position.into());
        let normal = if hit.normal.dot(to_light) < 0.0 {
            -hit.normal
        } else {
            hit.normal
        };
        let distance = match *light {
            Light::Directional { .. } => 1.0,
            Light::Point { position, .. } | Light::Spot { position, .. } => {
                (Vec3::from(position) - hit.position).length()
            }
        };
        let e = Vec3::from(light_radiance_at(light, hit.position.into()));
        let area = projection.texel_area(texel, size, distance);
        Some(Vpl {
            position: hit.position,
            normal,
            flux: hit.albedo * e * area,
        })
    });
    RsmImage {
        size,
        projection: *projection,
        texels,
    }
}

/// What the G-buffer of a `width × height` frame through `camera` holds, row-major, top row
/// first; `None` where no surface covers the pixel centre (see the [module docs](self)).
pub fn cpu_receivers(
    scene: &Scene,
    camera: &Camera,
    width: u32,
    height: u32,
) -> Vec<Option<Receiver>> {
    let pixels: Vec<[u32; 2]> = (0..height)
        .flat_map(|y| (0..width).map(move |x| [x, y]))
        .collect();
    cpu_receivers_at(scene, camera, (width, height), &pixels)
}

/// What the G-buffer of a `width × height` frame through `camera` holds at `pixels` (x, y
/// each), in their order; `None` where no surface covers the pixel centre.
pub fn cpu_receivers_at(
    scene: &Scene,
    camera: &Camera,
    (width, height): (u32, u32),
    pixels: &[[u32; 2]],
) -> Vec<Option<Receiver>> {
    let surfaces = Surfaces::new(scene);
    let inverse = camera
        .view_projection(width as f32 / height.max(1) as f32)
        .inverse();
    let eye = Vec3::from(camera.eye);
    parallel_map(pixels.len(), |i| {
        let [x, y] = pixels[i];
        let nx = (x as f32 + 0.5) / width as f32 * 2.0 - 1.0;
        let ny = 1.0 - (y as f32 + 0.5) / height as f32 * 2.0;
        let near = inverse.project_point3(Vec3::new(nx, ny, 0.0));
        let far = inverse.project_point3(Vec3::new(nx, ny, 1.0));
        let hit = surfaces.first_hit(near, far)?;
        let normal = if hit.normal.dot(eye - hit.position) < 0.0 {
            -hit.normal
        } else {
            hit.normal
        };
        Some(Receiver {
            position: hit.position,
            normal,
            albedo: hit.albedo,
            lit: hit.lit,
        })
    })
}

/// The texels of a receiver's `K × K` kernel in one RSM: its centre texel and the offsets
/// `−K/2 ..= K − K/2 − 1` per axis, clipped to the map; `None` when the receiver projects
/// outside the map.
fn kernel(
    rsm: &RsmImage,
    position: Vec3,
    k: u32,
) -> Option<([i64; 2], std::ops::RangeInclusive<i64>)> {
    let centre = rsm.projection.rsm_texel(position.into(), rsm.size)?;
    let k = k as i64;
    Some((centre.map(|c| c as i64), -(k / 2)..=k - k / 2 - 1))
}

/// The VPL term of [`crate::gi`] without `ρ_p / π`: `Φ sat(N_p·D) sat(N_L·−D) / max(d², r_min²)`.
fn vpl_term(receiver: &Receiver, vpl: &Vpl, r_min2: f32) -> Vec3 {
    let d = vpl.position - receiver.position;
    let d2 = d.length_squared();
    if d2.is_nan() || d2 <= 0.0 {
        return Vec3::ZERO;
    }
    let dir = d / d2.sqrt();
    let cos_p = receiver.normal.dot(dir).max(0.0);
    let cos_l = vpl.normal.dot(-dir).max(0.0);
    vpl.flux * (cos_p * cos_l / d2.max(r_min2))
}

/// `ρ_p / π × Σ` of the VPL term over the kernel texels of every RSM whose offsets pass `keep`
/// (and, with [`Visibility::Exact`], whose segments are clear).
fn receiver_sum(
    receiver: &Receiver,
    rsms: &[RsmImage],
    settings: &GiSettings,
    visibility: Visibility,
    keep: impl Fn(i64, i64) -> bool,
) -> Vec3 {
    if !receiver.lit {
        return Vec3::ZERO;
    }
    let r_min2 = settings.distance_guard * settings.distance_guard;
    let mut sum = Vec3::ZERO;
    for rsm in rsms {
        let Some((centre, offsets)) = kernel(rsm, receiver.position, settings.kernel) else {
            continue;
        };
        let size = rsm.size as i64;
        for oy in offsets.clone() {
            let ty = centre[1] + oy;
            if !(0..size).contains(&ty) {
                continue;
            }
            for ox in offsets.clone() {
                let tx = centre[0] + ox;
                if !(0..size).contains(&tx) || !keep(ox, oy) {
                    continue;
                }
                let Some(vpl) = &rsm.texels[(ty * size + tx) as usize] else {
                    continue;
                };
                let term = vpl_term(receiver, vpl, r_min2);
                if term == Vec3::ZERO {
                    continue;
                }
                if let Visibility::Exact(bvh) = visibility {
                    let from = receiver.position + receiver.normal * RAY_OFFSET;
                    let to = vpl.position + vpl.normal * RAY_OFFSET;
                    if bvh.segment_blocked(from, to) {
                        continue;
                    }
                }
                sum += term;
            }
        }
    }
    sum * receiver.albedo / PI
}

/// The indirect radiance of [`crate::gi`] at every receiver: `ρ_p / π × Σ_VPL Φ sat(N_p·D)
/// sat(N_L·−D) / max(d², r_min²)` over **every** texel of each light's `K × K` kernel
/// (`settings.kernel` and `settings.distance_guard`; the mode, dither and ray count are not
/// used). Background and unlit receivers get zero.
///
/// With [`Visibility::Unshadowed`] this is the `indirect` view of mode `indirect`; with
/// [`Visibility::Exact`] it is that of mode `shadowed` with exact visibility, and the
/// difference of the two is the light the `blocked` view shows.
pub fn indirect(
    receivers: &[Option<Receiver>],
    rsms: &[RsmImage],
    settings: &GiSettings,
    visibility: Visibility,
) -> Vec<[f32; 3]> {
    parallel_map(receivers.len(), |i| {
        receivers[i].as_ref().map_or([0.0; 3], |r| {
            receiver_sum(r, rsms, settings, visibility, |_, _| true).into()
        })
    })
}

/// The light of **every** lit texel of every map at every receiver, unshadowed: `ρ_p / π × Σ`
/// of the VPL term over all of each RSM's texels, wherever the receiver projects (no kernel;
/// `settings.distance_guard` only). It is what the pyramid gather
/// (`lamina_core::gi::GatherMode::Pyramid`) approximates by lumping far texels into blocks and
/// cells, and what its shadow rays' unshadowed sum estimates texel by texel. Background and
/// unlit receivers get zero.
pub fn every_texel(
    receivers: &[Option<Receiver>],
    rsms: &[RsmImage],
    settings: &GiSettings,
) -> Vec<[f32; 3]> {
    let r_min2 = settings.distance_guard * settings.distance_guard;
    parallel_map(receivers.len(), |i| {
        let Some(r) = receivers[i].as_ref().filter(|r| r.lit) else {
            return [0.0; 3];
        };
        let sum: Vec3 = rsms
            .iter()
            .flat_map(|rsm| rsm.texels.iter().flatten())
            .map(|vpl| vpl_term(r, vpl, r_min2))
            .sum();
        (sum * r.albedo / PI).into()
    })
}

/// The gather's estimator of the unshadowed [`indirect`] light: at a receiver of screen
/// position `(sx, sy)` (its index in a `width`-wide row-major image: `sx = i mod width`,
/// `sy = i / width`, at the gather's resolution) only the kernel offsets `(ox, oy)` with
/// `(ox − sx) mod N = 0` and `(oy − sy) mod N = 0` count (`N = settings.dither`), and the sum is
/// scaled by `N²`. Averaged over an `N × N` block of screen positions at one receiver it is
/// exactly the full kernel: every offset falls in exactly one of the `N²` subsets.
pub fn indirect_dithered(
    receivers: &[Option<Receiver>],
    width: u32,
    rsms: &[RsmImage],
    settings: &GiSettings,
) -> Vec<[f32; 3]> {
    let n = settings.dither.max(1) as i64;
    let width = width.max(1) as usize;
    parallel_map(receivers.len(), |i| {
        let (sx, sy) = ((i % width) as i64, (i / width) as i64);
        receivers[i].as_ref().map_or([0.0; 3], |r| {
            let keep =
                |ox: i64, oy: i64| (ox - sx).rem_euclid(n) == 0 && (oy - sy).rem_euclid(n) == 0;
            (receiver_sum(r, rsms, settings, Visibility::Unshadowed, keep) * (n * n) as f32).into()
        })
    })
}

#[cfg(test)]
mod tests;
