//! The shared raster layer (L1): the frame's targets and formats, the pipelines that draw scene
//! meshes and full-screen triangles, blend states, and the scene as the GPU holds it. Every
//! transparency technique ([`crate::oit`]) and GI pass ([`crate::gi`]) draws through it; it
//! knows none of them.
//!
//! Modules inside this folder import each other directly, never through this file.

pub mod blend;
pub mod formats;
pub mod fullscreen;
pub mod glass_probes;
pub mod opaque_copy;
pub mod opaque_triangles;
pub mod pass;
pub mod scene;
pub mod scene_pipeline;
pub mod targets;

pub use formats::{depth_stencil_format, DEPTH_FORMAT, HDR_FORMAT, OUTPUT_FORMAT};
pub use pass::PassInputs;
pub use scene::{GpuMesh, GpuScene, SceneLayouts};
pub use scene_pipeline::{MeshPipelines, SceneDepth, ScenePipeline, SceneStencil};
pub use targets::{ScreenTarget, Targets};
