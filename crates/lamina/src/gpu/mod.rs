//! The GPU context: instance, adapter choice, device, queue and error capture.
//!
//! Every wgpu error is routed into [`Error`]: [`Context::scoped`] wraps work in validation,
//! out-of-memory and internal error scopes. On a device Lamina opened itself
//! ([`Context::open`]), an uncaptured-error handler also records anything that escapes a scope,
//! and the device-lost callback records a lost device. On an app's own device
//! ([`Context::from_device`]) Lamina installs neither: the app keeps its handlers, and Lamina's
//! work is checked by its error scopes alone.

mod adapter;
pub mod binding;
pub mod profiler;
pub mod readback;
pub mod readback_ring;
pub mod requirements;

pub use adapter::{adapter_report, choose_adapter, enumerate, AdapterReport, ADAPTER_ENV};
use requirements::Requirement;

use crate::{Error, Result};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// The install hint printed when no adapter is found.
pub const INSTALL_HINT: &str =
    "no usable GPU adapter was found. On a machine without a GPU driver, \
install a software Vulkan driver (Debian/Ubuntu: `sudo apt-get install mesa-vulkan-drivers`), \
then check with `lamina info`";

/// Errors recorded outside any error scope, and the device-lost reason.
#[derive(Default)]
struct Faults {
    uncaptured: Vec<String>,
    lost: Option<String>,
}

/// An open device on a chosen adapter.
pub struct Context {
    /// The adapter the device was opened on.
    pub adapter: wgpu::Adapter,
    /// The logical device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Adapter name, backend and driver, for reports.
    pub info: wgpu::AdapterInfo,
    faults: Arc<Mutex<Faults>>,
    /// False for an app's device ([`Context::from_device`]), whose handlers Lamina leaves alone.
    owns_device: bool,
    render_pipelines: Mutex<HashMap<String, wgpu::RenderPipeline>>,
    shader_modules: Mutex<HashMap<String, wgpu::ShaderModule>>,
    compute_pipelines: Mutex<HashMap<String, wgpu::ComputePipeline>>,
}

impl Context {
    /// Opens a device on the adapter chosen by [`choose_adapter`]: `name` if given, else the
    /// `LAMINA_ADAPTER` environment variable, else the best adapter that meets `requirements`
    /// (`Context::new` asks for what linked-list OIT needs).
    ///
    /// Without a name, the primary backends (Vulkan, Metal, DX12) are tried first and GL only
    /// when they offer no usable adapter, since initialising EGL on a headless machine is slow
    /// and noisy. A name, or `WGPU_BACKEND`, searches every (or the named) backend.
    pub fn with_requirements(name: Option<&str>, requirements: &[Requirement]) -> Result<Self> {
        let named = name.is_some() || std::env::var_os(ADAPTER_ENV).is_some_and(|v| !v.is_empty());
        let adapter = if named || wgpu::Backends::from_env().is_some() {
            choose_adapter(&instance(), name, requirements)?
        } else {
            choose_adapter(&instance_with(wgpu::Backends::PRIMARY), None, requirements).or_else(
                |_| choose_adapter(&instance_with(wgpu::Backends::GL), None, requirements),
            )?
        };
        Self::open(adapter)
    }

    /// Opens a device on `adapter`, enabling the optional features Lamina can use and the
    /// adapter's full limits (large node pools need its real storage-buffer limits).
    pub fn open(adapter: wgpu::Adapter) -> Result<Self> {
        let limits = adapter.limits();
        Self::open_with_limits(adapter, limits)
    }

    /// [`Self::open`] with `limits` instead of the adapter's (each at most the adapter's): a
    /// device as constrained as an embedding application's, or as a smaller adapter's. Every
    /// size check of the renderer reads [`Self::limits`], so it answers as that adapter would.
    pub fn open_with_limits(adapter: wgpu::Adapter, limits: wgpu::Limits) -> Result<Self> {
        let info = adapter.get_info();
        let wanted = wgpu::Features::SHADER_EARLY_DEPTH_TEST
            | wgpu::Features::TIMESTAMP_QUERY
            | wgpu::Features::FLOAT32_BLENDABLE
            // The frame's depth-stencil buffer keeps f32 depth when the device has this.
            | wgpu::Features::DEPTH32FLOAT_STENCIL8
            // Linked-list OIT's subgroup allocation (ppll::Alloc::Subgroup).
            | wgpu::Features::SUBGROUP
            // Depth peeling's tie-break between fragments at equal depth.
            | wgpu::Features::PRIMITIVE_INDEX;
        let desc = wgpu::DeviceDescriptor {
            label: Some("lamina.device"),
            required_features: adapter.features() & wanted,
            required_limits: limits,
            ..Default::default()
        };
        let (device, queue) =
            pollster::block_on(adapter.request_device(&desc)).map_err(|e| Error::Gpu {
                what: format!("opening a device on '{}'", info.name),
                message: e.to_string(),
            })?;
        let faults = Arc::new(Mutex::new(Faults::default()));
        let sink = Arc::clone(&faults);
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut f) = sink.lock() {
                f.uncaptured.push(e.to_string());
            }
        }));
        let sink = Arc::clone(&faults);
        device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut f) = sink.lock() {
                f.lost = Some(if message.is_empty() {
                    format!("{reason:?}")
                } else {
                    format!("{reason:?}: {message}")
                });
            }
        });
        Ok(Self::assemble(adapter, device, queue, faults, true))
    }

    /// A context on a device and queue that an app opened itself on `adapter`.
    ///
    /// Lamina neither replaces the device's uncaptured-error handler nor its device-lost
    /// callback: every GPU call it makes runs inside [`Self::scoped`], whose error scopes catch
    /// its own errors, and errors of the app's own work stay the app's. What Lamina can use is
    /// what the app enabled: techniques are checked against the device's features
    /// ([`crate::oit::TechniqueKind::check_device`]) and sized by its limits, not the adapter's.
    ///
    /// ```no_run
    /// # fn app_device() -> (wgpu::Adapter, wgpu::Device, wgpu::Queue) { unimplemented!() }
    /// let (adapter, device, queue) = app_device(); // the app's own, with its own handlers
    /// let ctx = lamina::gpu::Context::from_device(&adapter, &device, &queue);
    /// lamina::oit::TechniqueKind::LinkedList.check_device(&ctx)?;
    /// # Ok::<(), lamina::Error>(())
    /// ```
    pub fn from_device(
        adapter: &wgpu::Adapter,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Self {
        Self::assemble(
            adapter.clone(),
            device.clone(),
            queue.clone(),
            Arc::default(),
            false,
        )
    }

    fn assemble(
        adapter: wgpu::Adapter,
        device: wgpu::Device,
        queue: wgpu::Queue,
        faults: Arc<Mutex<Faults>>,
        owns_device: bool,
    ) -> Self {
        Self {
            info: adapter.get_info(),
            adapter,
            device,
            queue,
            faults,
            owns_device,
            render_pipelines: Mutex::default(),
            shader_modules: Mutex::default(),
            compute_pipelines: Mutex::default(),
        }
    }

    /// True when Lamina opened the device itself and installed its error handlers; false on an
    /// app's device ([`Self::from_device`]).
    pub fn owns_device(&self) -> bool {
        self.owns_device
    }

    /// True when the device was opened with `feature`.
    pub fn has(&self, feature: wgpu::Features) -> bool {
        self.device.features().contains(feature)
    }

    /// The device's limits.
    pub fn limits(&self) -> wgpu::Limits {
        self.device.limits()
    }

    /// Runs `f` inside validation, out-of-memory and internal error scopes and returns the first
    /// error any of them caught (or, on a device Lamina opened, one recorded outside a scope, or
    /// a lost device) as
    /// [`Error::Gpu`] / [`Error::DeviceLost`].
    pub fn scoped<T>(&self, what: &str, f: impl FnOnce() -> T) -> Result<T> {
        self.check_faults()?;
        let internal = self.device.push_error_scope(wgpu::ErrorFilter::Internal);
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let value = f();
        // Scopes pop innermost first; an out-of-memory error is the root cause of the validation
        // errors that follow it (objects built on a failed allocation are invalid), so it wins.
        let [validation, oom, internal] =
            [validation.pop(), oom.pop(), internal.pop()].map(pollster::block_on);
        if let Some(e) = oom {
            return Err(Error::OutOfMemory {
                what: what.to_owned(),
                message: e.to_string(),
            });
        }
        if let Some(e) = validation.or(internal) {
            return Err(Error::Gpu {
                what: what.to_owned(),
                message: e.to_string(),
            });
        }
        self.check_faults()?;
        Ok(value)
    }

    /// The render pipeline cached under `key`, built with `build` the first time it is asked for.
    ///
    /// Renderers come and go (a resize, a new technique, a soak run) but their pipelines are the
    /// same for the same key, so they are built once per device. This also keeps memory flat on
    /// drivers that do not return all of a destroyed pipeline's memory (lavapipe keeps about
    /// 0.45 MiB per pipeline). `key` must name everything that shapes the pipeline.
    pub fn render_pipeline(
        &self,
        key: String,
        build: impl FnOnce() -> wgpu::RenderPipeline,
    ) -> wgpu::RenderPipeline {
        cached(&self.render_pipelines, key, build)
    }

    /// The shader module compiled earlier under `key`, if any (see [`Self::render_pipeline`]).
    pub fn cached_shader_module(&self, key: &str) -> Option<wgpu::ShaderModule> {
        self.shader_modules.lock().ok()?.get(key).cloned()
    }

    /// Keeps a module that compiled cleanly for later [`Self::cached_shader_module`] calls.
    pub fn keep_shader_module(&self, key: &str, module: &wgpu::ShaderModule) {
        if let Ok(mut map) = self.shader_modules.lock() {
            map.insert(key.to_owned(), module.clone());
        }
    }

    /// [`Self::render_pipeline`] for compute pipelines.
    pub fn compute_pipeline(
        &self,
        key: String,
        build: impl FnOnce() -> wgpu::ComputePipeline,
    ) -> wgpu::ComputePipeline {
        cached(&self.compute_pipelines, key, build)
    }

    /// Returns an error if the device was lost or an error escaped every scope.
    pub fn check_faults(&self) -> Result<()> {
        let mut f = self
            .faults
            .lock()
            .map_err(|_| Error::DeviceLost("error state poisoned".into()))?;
        if let Some(lost) = &f.lost {
            return Err(Error::DeviceLost(lost.clone()));
        }
        if !f.uncaptured.is_empty() {
            let message = f.uncaptured.drain(..).collect::<Vec<_>>().join("; ");
            return Err(Error::Gpu {
                what: "running GPU work".into(),
                message,
            });
        }
        Ok(())
    }

    /// Blocks until all submitted work is done (or 60 s pass).
    pub fn wait_idle(&self) -> Result<()> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: Some(std::time::Duration::from_secs(60)),
            })
            .map_err(|e| Error::Readback(e.to_string()))?;
        self.check_faults()
    }

    /// Checks a render size against the adapter: non-zero and within `max_texture_dimension_2d`.
    pub fn check_size(&self, width: u32, height: u32) -> Result<()> {
        check_size(width, height, self.limits().max_texture_dimension_2d)
    }
}

fn cached<T: Clone>(
    cache: &Mutex<HashMap<String, T>>,
    key: String,
    build: impl FnOnce() -> T,
) -> T {
    match cache.lock() {
        Ok(mut map) => map.entry(key).or_insert_with(build).clone(),
        // A poisoned cache only loses sharing, never correctness.
        Err(_) => build(),
    }
}

/// Rejects zero sizes and sizes over `max_dimension`.
pub fn check_size(width: u32, height: u32, max_dimension: u32) -> Result<()> {
    let fail = |reason: String| {
        Err(Error::InvalidSize {
            width,
            height,
            reason,
        })
    };
    if width == 0 || height == 0 {
        return fail("width and height must be at least 1".into());
    }
    if width > max_dimension || height > max_dimension {
        return fail(format!(
            "the adapter's max_texture_dimension_2d is {max_dimension}"
        ));
    }
    Ok(())
}

/// An instance on `backends`, honouring wgpu's other environment variables (`WGPU_DEBUG`, ...).
pub fn instance_with(backends: wgpu::Backends) -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends,
        ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
    })
}

/// An instance on every backend (`WGPU_BACKEND` narrows it), for listing adapters.
pub fn instance() -> wgpu::Instance {
    instance_with(wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all()))
}
