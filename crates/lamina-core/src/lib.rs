//! # lamina-core
//!
//! The GPU-free half of Lamina: scenes and their loaders, the `#[repr(C)]` layouts shared with
//! WGSL, colour conversions, image metrics and the exact CPU references that the GPU output is
//! tested against.
//!
//! Nothing here touches a GPU, so it builds and tests in seconds.

pub mod color;
pub mod error;
pub mod geometry;
pub mod gi;
pub mod layout;
pub mod metrics;
pub mod reference;
pub mod scene;

pub use error::{Error, Result};
