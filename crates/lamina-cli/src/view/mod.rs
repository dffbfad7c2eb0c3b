//! `lamina view`: an interactive window on the same renderer `lamina render` uses.
//!
//! A winit window with a wgpu surface. Each frame the library's [`lamina::Renderer::submit`]
//! records and submits the frame without reading anything back; a full-screen pass ([`blit`])
//! copies [`lamina::Renderer::output_texture`] onto the surface in whatever format the surface
//! reports, and egui draws the panel ([`panel`]) on top. The statistics arrive a few frames
//! late through [`lamina::Renderer::poll_stats`], so the window never waits for the GPU's
//! counters. Only the depth-complexity view reads the lists back each frame (a stall), since
//! it needs every pixel's list length.
//!
//! A change of the GI mode, its settings or the debug view rebuilds only the GI passes
//! ([`lamina::Renderer::set_gi`]; the scene is uploaded again only when mode shadowed first
//! needs its blocker triangles). A change of size or of another renderer setting rebuilds the
//! [`lamina::Renderer`] (targets and buffers; its pipelines come from the device's cache) and
//! uploads the scene again; nothing else is rebuilt. Animated scenes (`mecha`, `moving`) are rebuilt for the animation time each frame
//! unless paused.
//!
//! `--tour` lets the camera go round the scene by itself ([`tour`]).
//!
//! For tests and scripts: `--frames N` exits after N frames, `--screenshot` saves the last
//! frame's image, `--test-resize`/`--test-technique`/`--test-cycles` resize the window and
//! switch the technique mid-run and print the resident memory after each cycle.

mod animation;
mod app;
mod args;
mod blit;
mod camera;
mod frame;
mod heat;
mod input;
mod panel;
mod present;
mod screenshot;
mod script;
mod settings;
mod stats;
mod surface;
mod tour;
mod viewer;

pub use app::run;
pub use args::ViewArgs;
