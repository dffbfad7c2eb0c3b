//! The blocker triangles of a scene in one storage buffer, in world space, each with the
//! fraction of light it passes: what the blocker grid ([`super::grid`](crate::gi::grid)) bins
//! and the indirect shadow rays ([`super::trace`](crate::gi::trace)) test (Yang & McKee,
//! SIGGRAPH 2010 course, "indirect shadows"; Gruen, GPU Pro 2).
//!
//! Every mesh that the opaque pass draws blocks light and passes none (transmittance 0):
//! opaque and alpha-masked meshes (a masked mesh blocks with its whole triangles; the grid has
//! no texture to test), and unlit ones. Transparent meshes that filter light
//! ([`Mesh::filter_transmittance`]: over `1 − α`, multiply `1 − α + α·c` per channel) block
//! with their transmittance, so a shadow ray keeps the product of the layers it crosses
//! (`docs/indirect-illumination.md`, "Light through transparent surfaces"); transparent meshes
//! that pass all light (additive) are not blockers. Triangles keep the scene's order, mesh
//! after mesh, so triangle `i` here is triangle `i` of [`blocker_triangles`] on the CPU.
//!
//! The buffer is built at upload; a scene that moves calls [`BlockerTriangles::update`] each
//! frame, which rewrites the buffer in place (and reallocates only when it must grow).
//!
//! # Blocker proxies
//!
//! The renderer does not upload the full meshes: [`BlockerTriangles::from_proxies`] uploads a
//! simplified copy of each blocker mesh under the scene's triangle budget
//! ([`GiSettings::blocker_budget`](lamina_core::gi::GiSettings::blocker_budget);
//! [`lamina_core::scene::proxy`]), built by [`blocker_proxies`] through a
//! [`ProxyCache`] so that a scene uploaded again every frame is simplified again only where a
//! mesh's triangles change. A scene under its budget is uploaded exactly as
//! [`blocker_triangles`] gives it.

use crate::gpu::Context;
use crate::{Error, Result};
use lamina_core::geometry::{grid_bounds, Triangle};
use lamina_core::scene::proxy::{Proxies, ProxyCache};
use lamina_core::scene::{Mesh, Scene};

/// One blocker triangle as the shaders read it (`BlockerTriangle` in `grid_types.wgsl`): three
/// world-space corners, and in their `w` the red, green and blue fractions of light the
/// triangle passes (0 for an opaque one).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuTriangle {
    /// Corner 0 (xyz).
    pub a: [f32; 4],
    /// Corner 1 (xyz).
    pub b: [f32; 4],
    /// Corner 2 (xyz).
    pub c: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<GpuTriangle>() == 48);

impl GpuTriangle {
    /// The shader layout of an opaque triangle's corners (transmittance 0).
    pub fn new(triangle: Triangle) -> Self {
        Self::filter(triangle, OPAQUE)
    }

    /// The shader layout of a triangle that passes `transmittance` of the light per channel.
    pub fn filter([a, b, c]: Triangle, transmittance: [f32; 3]) -> Self {
        let w = |p: glam::Vec3, t: f32| [p.x, p.y, p.z, t];
        Self {
            a: w(a, transmittance[0]),
            b: w(b, transmittance[1]),
            c: w(c, transmittance[2]),
        }
    }
}

/// The transmittance of an opaque blocker: it passes no light.
pub const OPAQUE: [f32; 3] = [0.0; 3];

/// The fraction of light per channel that `mesh` passes when it blocks indirect light: 0 for
/// a mesh the opaque pass draws, [`Mesh::filter_transmittance`] for a transparent one that
/// filters; `None` when it is no blocker (a transparent mesh that passes all light).
pub fn blocker_transmittance(mesh: &Mesh) -> Option<[f32; 3]> {
    if mesh.is_transparent() {
        mesh.filter_transmittance()
    } else {
        Some(OPAQUE)
    }
}

/// True when `mesh` blocks indirect light, fully or as a filter ([`blocker_transmittance`]).
pub fn is_blocker(mesh: &Mesh) -> bool {
    blocker_transmittance(mesh).is_some()
}

/// The blocker triangles of `scene` in world space, mesh after mesh in scene order.
pub fn blocker_triangles(scene: &Scene) -> Vec<Triangle> {
    scene
        .meshes
        .iter()
        .filter(|m| is_blocker(m))
        .flat_map(|m| {
            m.indices.chunks_exact(3).filter_map(|t| {
                let corner = |i: u32| m.positions.get(i as usize).map(|&p| glam::Vec3::from(p));
                Some([corner(t[0])?, corner(t[1])?, corner(t[2])?])
            })
        })
        .collect()
}

/// The blocker meshes of `scene` ([`is_blocker`]), in scene order; without the transparent
/// filters when `filters` is false ([`lamina_core::gi::GiSettings::transparent_light`] off).
pub fn blocker_meshes(scene: &Scene, filters: bool) -> Vec<&Mesh> {
    blocker_places(scene, filters)
        .map(|i| &scene.meshes[i])
        .collect()
}

/// The places in `scene.meshes` of its [`blocker_meshes`] with `filters`, in order.
pub fn blocker_places(scene: &Scene, filters: bool) -> impl Iterator<Item = usize> + '_ {
    scene
        .meshes
        .iter()
        .enumerate()
        .filter(move |(_, m)| is_blocker(m) && (filters || !m.is_transparent()))
        .map(|(i, _)| i)
}

/// The transmittance of each triangle of `proxies` (built from [`blocker_meshes`] of
/// `scene` with the same `filters`): its mesh's [`blocker_transmittance`], repeated for the
/// mesh's proxy triangles.
pub fn proxy_transmittances(scene: &Scene, filters: bool, proxies: &Proxies) -> Vec<[f32; 3]> {
    blocker_meshes(scene, filters)
        .iter()
        .zip(&proxies.meshes)
        .flat_map(|(mesh, proxy)| {
            let t = blocker_transmittance(mesh).unwrap_or(OPAQUE);
            std::iter::repeat_n(t, proxy.triangles as usize)
        })
        .collect()
}

/// The blocker proxies of `scene` ([`blocker_meshes`] with `filters`) under `budget`
/// triangles, through `cache`: a simplified copy of each blocker mesh over its share, the
/// others exact, mesh after mesh in scene order.
pub fn blocker_proxies(
    scene: &Scene,
    budget: u32,
    filters: bool,
    cache: &mut ProxyCache,
) -> Proxies {
    cache.build(&blocker_meshes(scene, filters), budget)
}

/// The blocker triangles of a scene on the GPU.
pub struct BlockerTriangles {
    /// `array<BlockerTriangle>` (storage, read-only in the shaders); at least one triangle long.
    pub buffer: wgpu::Buffer,
    /// Triangles in use (the first `count` of `buffer`).
    pub count: u32,
    /// Triangles of the full blocker meshes these stand for: `count` when they are exact, more
    /// when they are proxies ([`Self::from_proxies`]).
    pub source_count: u64,
    /// The blocker grid's bounds for these triangles ([`grid_bounds`]: their bounds padded by
    /// 1e-3 of the diagonal); `None` when there are none.
    pub grid_bounds: Option<([f32; 3], [f32; 3])>,
}

impl BlockerTriangles {
    /// Uploads the blocker triangles of `scene`.
    pub fn from_scene(ctx: &Context, scene: &Scene) -> Result<Self> {
        Self::from_triangles(ctx, &blocker_triangles(scene))
    }

    /// Uploads opaque `triangles` (world space).
    pub fn from_triangles(ctx: &Context, triangles: &[Triangle]) -> Result<Self> {
        Self::from_filters(ctx, triangles, &[])
    }

    /// Uploads `triangles` (world space) with the fraction of light each passes; triangles
    /// past the end of `transmittances` are opaque.
    pub fn from_filters(
        ctx: &Context,
        triangles: &[Triangle],
        transmittances: &[[f32; 3]],
    ) -> Result<Self> {
        let (buffer, count) = Self::allocate(ctx, triangles.len())?;
        let mut out = Self {
            buffer,
            count,
            source_count: u64::from(count),
            grid_bounds: None,
        };
        out.write(ctx, triangles, transmittances);
        Ok(out)
    }

    /// Uploads blocker proxies ([`blocker_proxies`]) with their triangles' transmittances
    /// ([`proxy_transmittances`]), remembering how many triangles they stand for.
    pub fn from_proxies(
        ctx: &Context,
        proxies: &Proxies,
        transmittances: &[[f32; 3]],
    ) -> Result<Self> {
        let mut out = Self::from_filters(ctx, &proxies.triangles, transmittances)?;
        out.source_count = proxies.source_triangles();
        Ok(out)
    }

    /// Replaces the triangles with opaque `triangles` (a moving scene, once per frame):
    /// rewrites the buffer in place, reallocating it only when `triangles` no longer fit.
    pub fn update(&mut self, ctx: &Context, triangles: &[Triangle]) -> Result<()> {
        if triangles.len() as u64 * TRIANGLE_BYTES > self.buffer.size() {
            self.buffer = Self::allocate(ctx, triangles.len())?.0;
        }
        self.write(ctx, triangles, &[]);
        self.source_count = triangles.len() as u64;
        Ok(())
    }

    /// Bytes the buffer holds.
    pub fn memory_bytes(&self) -> u64 {
        self.buffer.size()
    }

    fn allocate(ctx: &Context, triangles: usize) -> Result<(wgpu::Buffer, u32)> {
        let count = u32::try_from(triangles).map_err(|_| too_many(triangles as u64, ctx))?;
        let bytes = u64::from(count.max(1)) * TRIANGLE_BYTES;
        if bytes > binding_limit(ctx) {
            return Err(too_many(u64::from(count), ctx));
        }
        let buffer = ctx.scoped("allocating the blocker triangles", || {
            ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("gi.blockers.triangles"),
                size: bytes,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        })?;
        Ok((buffer, count))
    }

    fn write(&mut self, ctx: &Context, triangles: &[Triangle], transmittances: &[[f32; 3]]) {
        let gpu: Vec<GpuTriangle> = triangles
            .iter()
            .enumerate()
            .map(|(i, &t)| GpuTriangle::filter(t, transmittances.get(i).copied().unwrap_or(OPAQUE)))
            .collect();
        if !gpu.is_empty() {
            ctx.queue
                .write_buffer(&self.buffer, 0, bytemuck::cast_slice(&gpu));
        }
        self.count = gpu.len() as u32;
        self.grid_bounds = grid_bounds(triangles).map(|(lo, hi)| (lo.into(), hi.into()));
    }
}

/// Bytes per triangle in the buffer.
const TRIANGLE_BYTES: u64 = std::mem::size_of::<GpuTriangle>() as u64;

fn binding_limit(ctx: &Context) -> u64 {
    let limits = ctx.limits();
    limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size)
}

fn too_many(count: u64, ctx: &Context) -> Error {
    Error::PoolTooLarge {
        needed: count.saturating_mul(TRIANGLE_BYTES),
        limit: binding_limit(ctx),
    }
}
