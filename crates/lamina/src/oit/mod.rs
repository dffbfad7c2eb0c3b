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
pub mod embed;
pub mod linked_list;
pub mod precalc;
pub mod sort;
pub mod technique;
pub mod unsorted;
pub mod weighted_blended;

pub use config::BuildInputs;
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
        self.refuse_unless_empty(adapter.get_info().name, self.missing_on(adapter))
    }

    /// [`Self::check_support`] on `ctx`'s adapter, and every feature it needs enabled on `ctx`'s
    /// device.
    pub fn check_device(self, ctx: &Context) -> Result<()> {
        self.check_support(&ctx.adapter)?;
        let missing = requirements::missing_on_device(ctx.device.features(), &self.requirements());
        self.refuse_unless_empty(ctx.info.name.clone(), missing)
    }

    fn refuse_unless_empty(self, adapter: String, missing: Vec<Missing>) -> Result<()> {
        if missing.is_empty() {
            return Ok(());
        }
        Err(crate::Error::Unsupported {
            adapter,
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
    settings.technique.check_device(ctx)?;
    let inputs = BuildInputs {
        ctx,
        layouts,
        targets,
        config: settings,
    };
    Ok(match settings.technique {
        TechniqueKind::LinkedList => Box::new(linked_list::LinkedList::new(&inputs)?),
        TechniqueKind::Unsorted => Box::new(unsorted::Unsorted::new(&inputs)?),
        TechniqueKind::DepthPeeling => Box::new(depth_peeling::DepthPeeling::new(&inputs)?),
        TechniqueKind::DualDepthPeeling => {
            Box::new(dual_depth_peeling::DualDepthPeeling::new(&inputs)?)
        }
        TechniqueKind::BucketDepthPeeling => {
            Box::new(bucket_depth_peeling::BucketDepthPeeling::new(&inputs)?)
        }
        TechniqueKind::Precalc => Box::new(precalc::Precalc::new(&inputs)?),
        TechniqueKind::WeightedBlended => {
            Box::new(weighted_blended::WeightedBlended::new(&inputs)?)
        }
    })
}
