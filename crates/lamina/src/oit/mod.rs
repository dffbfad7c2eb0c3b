//! Order-independent transparency techniques (L3), one folder each, all behind
//! [`Transparency`].
//!
//! [`TechniqueKind`] names them for the command line and reports whether an adapter can run
//! each one, so callers can fall back instead of failing mid-frame. Techniques know the raster
//! layer and the linked-list building block below them, never the renderer above; modules in
//! this folder import each other directly, never through this file.

pub mod bucket_depth_peeling;
pub mod config;
pub mod depth_peeling;
pub mod dual_depth_peeling;
pub mod linked_list;
pub mod precalc;
pub mod sort;
pub mod technique;
pub mod unsorted;
pub mod weighted_blended;

pub use config::{Config, DepthTest, MsaaNodes, MsaaResolve, MAX_TILES};
pub use technique::{TechniqueKind, Transparency, TransparencyStats};

use crate::gpu::requirements::{self, Missing, Requirement};
use crate::gpu::Context;
use crate::raster::scene::SceneLayouts;
use crate::raster::targets::Targets;
use crate::Result;

impl TechniqueKind {
    /// What an adapter needs to run the technique.
    pub fn requirements(self) -> Vec<Requirement> {
        let own: &[Requirement] = match self {
            TechniqueKind::LinkedList => linked_list::REQUIREMENTS,
            TechniqueKind::Unsorted => &[],
            TechniqueKind::DepthPeeling => depth_peeling::REQUIREMENTS,
            TechniqueKind::DualDepthPeeling => dual_depth_peeling::REQUIREMENTS,
            TechniqueKind::BucketDepthPeeling => bucket_depth_peeling::REQUIREMENTS,
            TechniqueKind::Precalc => precalc::REQUIREMENTS,
            TechniqueKind::WeightedBlended => weighted_blended::REQUIREMENTS,
        };
        let inherited: &[Requirement] = match self {
            TechniqueKind::Precalc => linked_list::REQUIREMENTS,
            _ => &[],
        };
        inherited.iter().chain(own).copied().collect()
    }

    /// What `adapter` lacks to run the technique (empty when it can run it).
    pub fn missing_on(self, adapter: &wgpu::Adapter) -> Vec<Missing> {
        requirements::missing(adapter, &self.requirements())
    }

    /// `Ok` when `adapter` can run the technique, else [`crate::Error::Unsupported`] naming
    /// every missing capability.
    pub fn check_support(self, adapter: &wgpu::Adapter) -> Result<()> {
        let missing = self.missing_on(adapter);
        if missing.is_empty() {
            return Ok(());
        }
        Err(crate::Error::Unsupported {
            adapter: adapter.get_info().name,
            technique: self.name().into(),
            missing,
        })
    }
}

/// Builds the technique `settings.technique` for `targets`.
pub fn create(
    ctx: &Context,
    layouts: &SceneLayouts,
    targets: &Targets,
    settings: &Config,
) -> Result<Box<dyn Transparency>> {
    Ok(match settings.technique {
        TechniqueKind::LinkedList => Box::new(linked_list::LinkedList::new(
            ctx, layouts, targets, settings,
        )?),
        TechniqueKind::Unsorted => Box::new(unsorted::Unsorted::new(ctx, layouts, targets)?),
        TechniqueKind::DepthPeeling => Box::new(depth_peeling::DepthPeeling::new(
            ctx, layouts, targets, settings,
        )?),
        TechniqueKind::DualDepthPeeling => Box::new(dual_depth_peeling::DualDepthPeeling::new(
            ctx, layouts, targets, settings,
        )?),
        TechniqueKind::BucketDepthPeeling => Box::new(
            bucket_depth_peeling::BucketDepthPeeling::new(ctx, layouts, targets, settings)?,
        ),
        TechniqueKind::Precalc => Box::new(precalc::Precalc::new(ctx, layouts, targets, settings)?),
        TechniqueKind::WeightedBlended => Box::new(weighted_blended::WeightedBlended::new(
            ctx, layouts, targets, settings,
        )?),
    })
}
