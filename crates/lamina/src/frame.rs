//! The old home of the renderer and the shared raster pieces, kept for one release so that code
//! written against it still builds: everything here is re-exported from
//! [`crate::renderer`], [`crate::raster`] and [`crate::oit`].

pub use crate::oit::{DepthTest, MsaaNodes, MsaaResolve, MAX_TILES};
pub use crate::raster::formats::{depth_stencil_format, DEPTH_FORMAT, HDR_FORMAT, OUTPUT_FORMAT};
pub use crate::raster::fullscreen::{fullscreen_pass, fullscreen_pass_into, fullscreen_pipeline};
pub use crate::raster::pass::PassInputs;
pub use crate::raster::scene_pipeline::{
    draw_opaque_meshes, MeshPipelines, SceneDepth, ScenePipeline, SceneStencil,
};
pub use crate::raster::targets::Targets;
pub use crate::renderer::{
    FrameOutput, FrameReport, ListCapture, Renderer, Settings, STATS_FRAMES_IN_FLIGHT,
};
