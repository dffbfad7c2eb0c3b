//! # Lamina
//!
//! Per-pixel linked lists built on the GPU straight from the rasterizer (Yang, Hensley, Grün and
//! Thibieroz, EGSR 2010), and exact order-independent transparency built on them, on wgpu.
//!
//! ```no_run
//! # fn main() -> lamina::Result<()> {
//! let ctx = lamina::gpu::Context::new(None)?;
//! let scene = lamina_core::scene::resolve("default")?;
//! let mut renderer = lamina::Renderer::new(&ctx, lamina::Settings::default())?;
//! let gpu_scene = renderer.upload(&ctx, &scene)?;
//! let frame = renderer.render(&ctx, &gpu_scene, &scene.camera)?;
//! lamina::image::write_png(std::path::Path::new("out.png"), frame.width, frame.height, &frame.rgba8)?;
//! # Ok(()) }
//! ```

//! # Layers
//!
//! Modules only look down (see `docs/architecture.md`): [`gpu`] (L0: device, binding helpers,
//! readback, timers, adapter requirements) → [`shaders`] and [`raster`] (L1: WGSL composition;
//! targets, scene pipelines, full-screen passes, blend states) → [`ppll`] (L2: the linked-list
//! building block) → [`oit`] and [`gi`] (L3: the techniques and GI passes) → [`renderer`] (L4:
//! the frame that composes them).

pub mod error;
#[deprecated(note = "the frame's pieces moved: use `lamina::renderer` and `lamina::raster`")]
pub mod frame;
pub mod gi;
pub mod gpu;
pub mod image;
pub mod oit;
pub mod ppll;
pub mod raster;
pub mod renderer;
pub mod shaders;
pub mod soak;

pub use error::{Error, Result, Setting};
pub use oit::sort::SortMethod;
pub use oit::{DepthTest, MsaaNodes, MsaaResolve, TechniqueKind, TransparencyStats};
pub use ppll::{Alloc, NodeLayout};
pub use raster::scene::GpuScene;
pub use renderer::{
    FrameOutput, FrameReport, ListCapture, Renderer, Settings, STATS_FRAMES_IN_FLIGHT,
};
