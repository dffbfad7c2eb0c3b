//! Adapter enumeration, capability reports and the choice of adapter.

use super::requirements::{self, Requirement};
use crate::{Error, Result};

/// Environment variable naming the adapter to use (a case-insensitive substring of its name).
pub const ADAPTER_ENV: &str = "LAMINA_ADAPTER";

/// What one adapter offers Lamina.
#[derive(Clone, Debug)]
pub struct AdapterReport {
    /// Name, backend, driver.
    pub info: wgpu::AdapterInfo,
    /// Optional features Lamina uses, with whether the adapter has them.
    pub features: Vec<(&'static str, bool)>,
    /// Limits Lamina depends on, with the adapter's values.
    pub limits: Vec<(&'static str, u64)>,
}

/// Every adapter on every backend the instance has.
pub fn enumerate(instance: &wgpu::Instance) -> Vec<wgpu::Adapter> {
    pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()))
}

/// Describes what `adapter` offers: the optional features and limits Lamina uses (which
/// techniques it can run is [`crate::oit::TechniqueKind::missing_on`]).
pub fn adapter_report(adapter: &wgpu::Adapter) -> AdapterReport {
    let features = adapter.features();
    let limits = adapter.limits();
    let downlevel = adapter.get_downlevel_capabilities();
    AdapterReport {
        info: adapter.get_info(),
        features: vec![
            (
                "SHADER_EARLY_DEPTH_TEST",
                features.contains(wgpu::Features::SHADER_EARLY_DEPTH_TEST),
            ),
            (
                "TIMESTAMP_QUERY",
                features.contains(wgpu::Features::TIMESTAMP_QUERY),
            ),
            (
                "FRAGMENT_WRITABLE_STORAGE (downlevel)",
                downlevel
                    .flags
                    .contains(wgpu::DownlevelFlags::FRAGMENT_WRITABLE_STORAGE),
            ),
        ],
        limits: vec![
            (
                "max_texture_dimension_2d",
                limits.max_texture_dimension_2d.into(),
            ),
            (
                "max_storage_buffer_binding_size",
                limits.max_storage_buffer_binding_size,
            ),
            ("max_buffer_size", limits.max_buffer_size),
            (
                "max_storage_buffers_per_shader_stage",
                limits.max_storage_buffers_per_shader_stage.into(),
            ),
        ],
    }
}

/// Picks the adapter: `name` (or `$LAMINA_ADAPTER`) as a case-insensitive substring of the
/// adapter name; otherwise the best adapter that meets `requirements`, preferring discrete,
/// then integrated, virtual and CPU devices, and Vulkan over other backends.
pub fn choose_adapter(
    instance: &wgpu::Instance,
    name: Option<&str>,
    requirements: &[Requirement],
) -> Result<wgpu::Adapter> {
    let adapters = enumerate(instance);
    if adapters.is_empty() {
        return Err(Error::NoAdapter(super::INSTALL_HINT.into()));
    }
    let wanted = name
        .map(str::to_owned)
        .or_else(|| std::env::var(ADAPTER_ENV).ok().filter(|s| !s.is_empty()));
    if let Some(wanted) = wanted {
        let needle = wanted.to_lowercase();
        let names: Vec<String> = adapters
            .iter()
            .map(|a| {
                let i = a.get_info();
                format!("{} ({:?})", i.name, i.backend)
            })
            .collect();
        return adapters
            .into_iter()
            .find(|a| a.get_info().name.to_lowercase().contains(&needle))
            .ok_or_else(|| {
                Error::NoAdapter(format!(
                    "no adapter's name contains '{wanted}'; available: {}",
                    names.join(", ")
                ))
            });
    }
    adapters
        .into_iter()
        .filter(|a| requirements::missing(a, requirements).is_empty())
        .min_by_key(rank)
        .ok_or_else(|| {
            Error::NoAdapter(format!(
                "{} (adapters exist, but none has what Lamina needs: {})",
                super::INSTALL_HINT,
                requirements
                    .iter()
                    .map(|r| r.why)
                    .collect::<Vec<_>>()
                    .join("; ")
            ))
        })
}

/// Lower is better.
fn rank(adapter: &wgpu::Adapter) -> (u8, u8) {
    let info = adapter.get_info();
    let device = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    };
    let backend = match info.backend {
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 0,
        _ => 1,
    };
    (device, backend)
}
