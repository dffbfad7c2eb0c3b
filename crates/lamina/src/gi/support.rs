//! What an adapter needs for the GI passes, as data ([`REQUIREMENTS`]), checked before any of
//! them is built.

use super::{GBUFFER_NORMAL_FORMAT, GBUFFER_POSITION_FORMAT, LIGHT_FORMAT, RSM_POSITION_FORMAT};
use crate::gpu::requirements::{self, Missing, Requirement};
use crate::{Error, Result};
use lamina_core::gi::GiMode;

/// What an adapter needs for GI in any mode but off.
pub const REQUIREMENTS: &[Requirement] = &[
    Requirement::downlevel(
        wgpu::DownlevelFlags::COMPUTE_SHADERS,
        "the gather, grid, trace and upsample are compute passes",
    ),
    Requirement::format(
        GBUFFER_POSITION_FORMAT,
        wgpu::TextureUsages::RENDER_ATTACHMENT,
        "the G-buffer and the RSM render world positions into Rgba32Float targets",
    ),
    Requirement::format(
        RSM_POSITION_FORMAT,
        wgpu::TextureUsages::STORAGE_BINDING,
        "the VPL map writes positions into an Rgba32Float storage texture",
    ),
    Requirement::format(
        LIGHT_FORMAT,
        wgpu::TextureUsages::STORAGE_BINDING,
        "the gather, trace and upsample write Rgba16Float storage textures",
    ),
    Requirement::format(
        GBUFFER_NORMAL_FORMAT,
        wgpu::TextureUsages::RENDER_ATTACHMENT,
        "the G-buffer and the RSM render normals, albedo and flux into Rgba16Float targets",
    ),
];

/// What `adapter` lacks to run GI (empty when it can).
pub fn missing_on(adapter: &wgpu::Adapter) -> Vec<Missing> {
    requirements::missing(adapter, REQUIREMENTS)
}

/// `Ok` when GI is off or `adapter` can run it, else [`Error::Unsupported`] naming every missing
/// capability.
pub fn check_support(adapter: &wgpu::Adapter, mode: GiMode) -> Result<()> {
    let missing = missing_on(adapter);
    if mode == GiMode::Off || missing.is_empty() {
        return Ok(());
    }
    Err(Error::Unsupported {
        adapter: adapter.get_info().name,
        technique: format!("GI {mode}"),
        missing,
    })
}
