//! Growing the node pool, or the tiles, after a frame that overflowed it.

use super::settings::Settings;
use crate::gpu::Context;
use crate::oit::MAX_TILES;
use crate::oit::{self, TechniqueKind, TransparencyStats};
use crate::Result;

use super::setup::Renderer;

impl Renderer {
    /// After a frame whose fragments did not all fit in the pool (blended or dropped), grows the
    /// node pool geometrically (doubling until it holds what the frame asked for), never past the
    /// adapter's binding and buffer limits, by rebuilding the technique with the new capacity.
    /// Returns the new capacity, if any.
    pub(super) fn grow_pool(
        &mut self,
        ctx: &Context,
        stats: &TransparencyStats,
    ) -> Result<(Option<u64>, Option<u32>)> {
        let adapter_max = crate::ppll::max_capacity_for(&ctx.limits(), self.settings.node_layout);
        let max = self
            .settings
            .pool_limit
            .map_or(adapter_max, |l| l.clamp(1, adapter_max));
        let has_pool = stats.capacity > 0;
        if !self.settings.pool_growth || !has_pool || stats.fragments_dropped == 0 {
            return Ok((None, None));
        }
        if stats.capacity >= max {
            return self.grow_tiles(ctx, stats).map(|tiles| (None, tiles));
        }
        // Paged allocation may leave part of each covered pixel's last page empty.
        let slots = u64::from(self.settings.width)
            * u64::from(self.settings.height)
            * u64::from(self.settings.msaa);
        let needed = self
            .settings
            .alloc
            .nodes_for(stats.fragments_requested, slots);
        let mut capacity = stats.capacity.max(1);
        while capacity < needed && capacity < max {
            capacity = capacity.saturating_mul(2);
        }
        let capacity = capacity.min(max);
        let settings = Settings {
            pool_fragments: Some(capacity),
            ..self.settings.clone()
        };
        self.technique = oit::create(ctx, &self.layouts, &self.targets, &settings.oit_config())?;
        self.settings = settings;
        Ok((Some(capacity), None))
    }

    /// With the pool at its limit, splits linked-list's work into more screen tiles: enough
    /// that each would hold the frame's fragments if they were spread evenly, at least double
    /// the current number, at most [`MAX_TILES`] (and one per row).
    pub(super) fn grow_tiles(
        &mut self,
        ctx: &Context,
        stats: &TransparencyStats,
    ) -> Result<Option<u32>> {
        let most = MAX_TILES.min(self.settings.height);
        if self.settings.technique != TechniqueKind::LinkedList || self.settings.tiles >= most {
            return Ok(None);
        }
        let even = stats.fragments_requested.div_ceil(stats.capacity.max(1));
        let tiles = (u64::from(self.settings.tiles) * 2)
            .max(even)
            .min(u64::from(most)) as u32;
        let settings = Settings {
            tiles,
            ..self.settings.clone()
        };
        self.technique = oit::create(ctx, &self.layouts, &self.targets, &settings.oit_config())?;
        self.settings = settings;
        Ok(Some(tiles))
    }
}
