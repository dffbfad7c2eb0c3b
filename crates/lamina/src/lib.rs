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

pub mod error;
pub mod frame;
pub mod gi;
pub mod gpu;
pub mod gpu_scene;
pub mod image;
pub mod oit;
pub mod ppll;
pub mod shader;
pub mod soak;

pub use error::{Error, Result};
pub use frame::{
    DepthTest, FrameOutput, FrameReport, ListCapture, MsaaNodes, MsaaResolve, Renderer, Settings,
    STATS_FRAMES_IN_FLIGHT,
};
pub use gpu_scene::GpuScene;
pub use oit::sort::SortMethod;
pub use oit::{TechniqueKind, TransparencyStats};
pub use ppll::{Alloc, NodeLayout};
