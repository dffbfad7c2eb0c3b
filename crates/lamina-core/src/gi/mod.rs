//! Settings and conventions of one-bounce indirect illumination with indirect shadows
//! (Yang & McKee, SIGGRAPH 2010 Advances course; Gruen, GPU Pro 2; Dachsbacher & Stamminger,
//! "Reflective Shadow Maps", I3D 2005).
//!
//! # Radiometric convention
//!
//! Lamina's direct light is `albedo × radiance × cos θ` (a light's `color × intensity` is the
//! radiance scale, π folded in). Each reflective-shadow-map (RSM) texel is a virtual point light
//! (VPL) at world position `P_L` with unit normal `N_L` and flux
//! `Φ = albedo_L × radiance × A⊥`, where `A⊥` is the texel's area seen from the light: the texel's
//! footprint on the light's image plane for a directional light, and `d² × Ω_texel` for a spot
//! light or a face of a point light's cube map (`Ω_texel` the texel's solid angle), so the cos θ
//! of the lit surface cancels.
//!
//! The indirect radiance a VPL adds at a receiver `P_p` with unit normal `N_p` and albedo `ρ_p`
//! is the talk's term with the physical constants made explicit:
//!
//! ```text
//! L_ind = ρ_p / π × Σ_VPL Φ × sat(N_p·D) × sat(N_L·(−D)) / max(|P_L − P_p|², r_min²)
//! ```
//!
//! with `D = (P_L − P_p) / |P_L − P_p|` and `r_min` = [`GiSettings::distance_guard`], which keeps
//! the term finite next to a VPL. The VPL set of a receiver is the `K × K` kernel of texels
//! centred on the receiver's projection into the RSM ([`GiSettings::kernel`], clamped to the
//! map). The gather sums the dithered subset of one in `N × N` of those texels (offsets congruent
//! to the screen position modulo `N`) and scales by `N²`, which keeps it unbiased. The indirect
//! shadow traces [`GiSettings::rays`] of the kernel's texels and subtracts the light of those it
//! finds blocked, scaled by the same rule, then clamps at zero.
//!
//! Where each light's RSM looks (one map per directional or spot light, six cube faces per point
//! light: [`light_views`]), and the `A⊥` of its texels, is [`LightProjection`].

mod divisor;
mod projection;

pub use divisor::{Divisor, AUTO_MIN, AUTO_TARGET, MAX_DIVISOR};

pub use projection::{
    cube_face, direction_to_light, light_radiance_at, light_views, spot_reach_degrees, view_count,
    LightProjection, ProjectionKind, CUBE_FACES, CUBE_FACE_FOV, CUBE_NEAR_FRACTION,
    MAX_HALF_FOV_DEGREES, SPOT_EDGE_COSINE,
};

use crate::scene::proxy::{DEFAULT_BLOCKER_BUDGET, MAX_BLOCKER_BUDGET};
use std::fmt;

/// Which indirect light a frame computes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum GiMode {
    /// Direct light only. The library's default; `lamina render` picks `shadowed` for scenes
    /// with lights.
    #[default]
    Off,
    /// Direct plus one bounce of indirect light, without indirect shadows.
    Indirect,
    /// Direct plus one bounce of indirect light minus the light the blocker grid finds blocked.
    Shadowed,
}

impl GiMode {
    /// Every mode, in CLI order.
    pub const ALL: [GiMode; 3] = [GiMode::Off, GiMode::Indirect, GiMode::Shadowed];

    /// The CLI and TOML name.
    pub fn name(self) -> &'static str {
        match self {
            GiMode::Off => "off",
            GiMode::Indirect => "indirect",
            GiMode::Shadowed => "shadowed",
        }
    }

    /// Parses a CLI or TOML name.
    pub fn from_name(name: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| format!("unknown GI mode `{name}` (expected off, indirect or shadowed)"))
    }
}

impl fmt::Display for GiMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which VPLs a receiver gathers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum GatherMode {
    /// The talk's local kernel: the `K × K` RSM texels around the receiver's projection into
    /// each light's map. A receiver outside a light's view gets nothing from it.
    Local,
    /// The whole map for every receiver: the RSM reduced to [`VPL_CELLS`]² flux-weighted cells
    /// per light (one VPL each), the cells around the receiver's projection replaced by their
    /// blocks ([`vpl_block`]) and the blocks nearest it by their full-resolution texels. Every
    /// lit texel reaches every receiver.
    #[default]
    Pyramid,
}

/// Cells per side of the reduced VPL map of [`GatherMode::Pyramid`] (fewer when the RSM is
/// smaller).
pub const VPL_CELLS: u32 = 32;

/// Probes per axis of the lattice that lights transparent surfaces with GI on (lit glass:
/// `lamina::gi::glass_light`), over the transparent meshes' bounds.
pub const GLASS_PROBES: u32 = 8;

/// RSM texels per side of a block, the pyramid gather's middle level between texels and cells of
/// `cell` texels a side: the largest divisor of `cell` not above √cell (4 for 16, 2 for 8 and 4,
/// 1 — no middle level — for 3 or less), so blocks tile cells and each level is about the same
/// factor coarser than the one below.
pub fn vpl_block(cell: u32) -> u32 {
    (1..=cell)
        .take_while(|b| b * b <= cell)
        .filter(|b| cell.is_multiple_of(*b))
        .last()
        .unwrap_or(1)
}

impl GatherMode {
    /// Every mode, in CLI order.
    pub const ALL: [GatherMode; 2] = [GatherMode::Local, GatherMode::Pyramid];

    /// The CLI and TOML name.
    pub fn name(self) -> &'static str {
        match self {
            GatherMode::Local => "local",
            GatherMode::Pyramid => "pyramid",
        }
    }

    /// Parses a CLI or TOML name.
    pub fn from_name(name: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| format!("unknown gather `{name}` (expected local or pyramid)"))
    }
}

impl fmt::Display for GatherMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What a frame shows: the final image or one of the GI debug views.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum OutputView {
    /// Everything: direct + indirect − blocked, then transparency.
    #[default]
    Final,
    /// Direct light only (with direct shadows), opaque geometry only.
    Direct,
    /// The indirect radiance the current mode adds (`indirect`: unshadowed; `shadowed`: with
    /// the blocked light subtracted), opaque geometry only.
    Indirect,
    /// The indirect radiance the blocker grid found blocked.
    Blocked,
    /// A heat map of blocker triangles per grid cell, along each pixel's view ray.
    Grid,
}

impl OutputView {
    /// Every view, in CLI order.
    pub const ALL: [OutputView; 5] = [
        OutputView::Final,
        OutputView::Direct,
        OutputView::Indirect,
        OutputView::Blocked,
        OutputView::Grid,
    ];

    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            OutputView::Final => "final",
            OutputView::Direct => "direct",
            OutputView::Indirect => "indirect",
            OutputView::Blocked => "blocked",
            OutputView::Grid => "grid",
        }
    }

    /// Parses a CLI name.
    pub fn from_name(name: &str) -> Result<Self, String> {
        Self::ALL.into_iter().find(|v| v.name() == name).ok_or_else(|| {
            format!("unknown output view `{name}` (expected final, direct, indirect, blocked or grid)")
        })
    }
}

impl fmt::Display for OutputView {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The settings of the indirect illumination passes. Every field is also a CLI flag and a key
/// of a scene TOML's `[gi]` table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GiSettings {
    /// Which indirect light to compute.
    pub mode: GiMode,
    /// Which VPLs each receiver gathers (and its shadow rays aim at).
    pub gather: GatherMode,
    /// RSM width and height in texels, per light (the talk: at least 512²).
    pub rsm_size: u32,
    /// Kernel width `K` in RSM texels: a receiver's VPLs are the `K × K` texels around its
    /// projection (the talk: at least 80×80); with [`GatherMode::Pyramid`], the full-resolution
    /// window around the projection, rounded to whole cells.
    pub kernel: u32,
    /// Dither `N`: the gather visits one texel in `N × N` of the kernel, chosen by screen
    /// position modulo `N`, and scales by `N²`.
    pub dither: u32,
    /// Shadow rays per receiver and RSM layer toward kernel texels (the talk: 9): one per
    /// stratum of its VPLs. With [`Self::shared_rays`] and the pyramid gather, the `N × N`
    /// low-resolution pixels the upsample averages share them out, each tracing `⌈rays / N²⌉`
    /// at most; otherwise every low-resolution pixel traces all of them. With
    /// [`Self::importance_rays`], rays per receiver for all the lights together.
    pub rays: u32,
    /// The pyramid trace's Russian roulette: a ray whose share of its pixel's unshadowed sum is
    /// below this fraction of the mean share walks the grid with probability share / (this ×
    /// mean), its blocked light then counted 1/probability times (unbiased; a ray that carries
    /// little light rarely walks). 0: every ray walks. 0 to 16.
    pub shadow_roulette: f32,
    /// The indirect shadow's rays are shared out over the upsample's `N × N` window
    /// (interleaved sampling, as the talk's dithered gather) rather than all traced at every
    /// low-resolution pixel. Pyramid gather only: the local kernel's strata differ per pixel.
    pub shared_rays: bool,
    /// The pyramid's indirect-shadow rays are drawn from the receiver's own gather taps in
    /// proportion to the light each brings (weighted reservoir sampling over `rays` groups of
    /// them, at most [`MAX_IMPORTANCE_RAYS`], for all the lights together) instead of one per
    /// stratum of each light's reduced map:
    /// far less noise in the blocked fraction, but every ray walks the grid (the strata rays
    /// skip the unlit and play [`Self::shadow_roulette`]). Pyramid gather only, not shared.
    pub importance_rays: bool,
    /// Blocker grid cells per axis, `G` of `G³` (the talk: 32).
    pub grid: u32,
    /// The gather runs at the frame size divided by this per axis (2: a quarter of the pixels;
    /// [`Divisor::Auto`] by default).
    pub gather_divisor: Divisor,
    /// The indirect shadow runs at the frame size divided by this per axis
    /// ([`Divisor::Auto`] by default).
    pub shadow_divisor: Divisor,
    /// Smallest VPL–receiver distance in the `1/d²` term, in world units (`r_min`).
    pub distance_guard: f32,
    /// Blocker triangles the grid bins, at most (plus [`MIN_PROXY_TRIANGLES`] per mesh): each
    /// blocker mesh (opaque, or transparent and filtering the light) is replaced by a
    /// simplified copy, its share of this budget in proportion to its triangles
    /// ([`crate::scene::proxy`]; the talk traced about 6,000). A scene under the budget is
    /// binned exactly. A filtering mesh over its share is also drawn as that copy into the
    /// lights' transmittance maps.
    ///
    /// [`MIN_PROXY_TRIANGLES`]: crate::scene::proxy::MIN_PROXY_TRIANGLES
    pub blocker_budget: u32,
    /// Transparent meshes take part in the light: they filter it (coloured direct shadows,
    /// tinted bounce), block indirect shadow rays by their transmittance, and receive the one
    /// bounce (lit glass). Off, they are drawn by the transparency technique alone, as the talk
    /// had it.
    pub transparent_light: bool,
    /// Direct-shadow filter width `k`: percentage-closer filtering (Reeves, Salesin & Cook,
    /// SIGGRAPH 1987) with `k × k` bilinear taps one shadow-map texel apart, so the light
    /// across a straight occluder edge ramps linearly over `k` texels (the GI composite,
    /// `lamina::gi::composite`, says how each texel is tested). 1 is one hard (nearest) tap.
    pub shadow_filter: u32,
}

impl Default for GiSettings {
    fn default() -> Self {
        Self {
            mode: GiMode::Off,
            gather: GatherMode::Pyramid,
            rsm_size: 512,
            kernel: 80,
            dither: 4,
            rays: 9,
            shared_rays: false,
            importance_rays: false,
            shadow_roulette: DEFAULT_SHADOW_ROULETTE,
            grid: 32,
            gather_divisor: Divisor::Auto,
            shadow_divisor: Divisor::Auto,
            distance_guard: 0.1,
            blocker_budget: DEFAULT_BLOCKER_BUDGET,
            transparent_light: true,
            shadow_filter: DEFAULT_SHADOW_FILTER,
        }
    }
}

/// Largest accepted RSM size per axis.
pub const MAX_RSM_SIZE: u32 = 4096;
/// Largest accepted grid resolution per axis.
pub const MAX_GRID: u32 = 128;
/// Largest accepted shadow ray count per pixel.
pub const MAX_RAYS: u32 = 256;
/// Most [`GiSettings::rays`] with [`GiSettings::importance_rays`] (a receiver keeps one
/// reservoir per ray in registers; `MAX_GROUPS` in `importance_rays.wgsl`).
pub const MAX_IMPORTANCE_RAYS: u32 = 16;
/// The default [`GiSettings::shadow_roulette`]: rays below half the mean share play it.
pub const DEFAULT_SHADOW_ROULETTE: f32 = 0.5;
/// Largest accepted [`GiSettings::shadow_roulette`].
pub const MAX_SHADOW_ROULETTE: f32 = 16.0;
/// The default [`GiSettings::shadow_filter`]: 3 × 3 taps, a penumbra 3 texels wide.
pub const DEFAULT_SHADOW_FILTER: u32 = 3;
/// Largest accepted [`GiSettings::shadow_filter`] (81 taps per light and fragment).
pub const MAX_SHADOW_FILTER: u32 = 9;

impl GiSettings {
    /// Checks every field's range and says which is wrong and what is allowed.
    pub fn validate(&self) -> Result<(), String> {
        let check = |name: &str, value: u32, min: u32, max: u32| {
            if value < min || value > max {
                Err(format!(
                    "GI setting {name} = {value} is out of range {min}..={max}"
                ))
            } else {
                Ok(())
            }
        };
        check("rsm-size", self.rsm_size, 1, MAX_RSM_SIZE)?;
        check("kernel", self.kernel, 1, self.rsm_size)?;
        check("dither", self.dither, 1, self.kernel)?;
        check("rays", self.rays, 1, MAX_RAYS)?;
        if self.importance_rays {
            if self.gather != GatherMode::Pyramid {
                return Err(format!(
                    "GI setting importance-rays needs the pyramid gather, whose taps the rays are \
                     drawn from; --gather {} has its own kernel rays",
                    self.gather
                ));
            }
            if self.shared_rays {
                return Err(
                    "GI settings importance-rays and shared-rays do not go together: \
                            importance rays are drawn per receiver"
                        .to_owned(),
                );
            }
            if self.rays > MAX_IMPORTANCE_RAYS {
                return Err(format!(
                    "GI setting rays = {} is out of range 1..={MAX_IMPORTANCE_RAYS} with \
                     importance-rays (one reservoir per ray)",
                    self.rays
                ));
            }
        }
        check("grid", self.grid, 1, MAX_GRID)?;
        self.gather_divisor.check("gather-divisor")?;
        self.shadow_divisor.check("shadow-divisor")?;
        if self.shadow_filter == 0 || self.shadow_filter > MAX_SHADOW_FILTER {
            return Err(format!(
                "GI setting shadow-filter = {} is out of range 1..={MAX_SHADOW_FILTER} \
                 (direct-shadow taps per side: 1 hard, k a k×k filter; default \
                 {DEFAULT_SHADOW_FILTER})",
                self.shadow_filter
            ));
        }
        if self.blocker_budget == 0 || self.blocker_budget > MAX_BLOCKER_BUDGET {
            return Err(format!(
                "GI setting blocker-budget = {} is out of range 1..={MAX_BLOCKER_BUDGET} \
                 (blocker triangles the grid bins; default {DEFAULT_BLOCKER_BUDGET})",
                self.blocker_budget
            ));
        }
        if !(0.0..=MAX_SHADOW_ROULETTE).contains(&self.shadow_roulette) {
            return Err(format!(
                "GI setting shadow-roulette = {} is out of range 0..={MAX_SHADOW_ROULETTE} (the \
                 share of the mean ray below which a shadow ray may skip its walk; 0: none \
                 skips; default {DEFAULT_SHADOW_ROULETTE})",
                self.shadow_roulette
            ));
        }
        if !(self.distance_guard.is_finite() && self.distance_guard > 0.0) {
            return Err(format!(
                "GI setting distance-guard = {} must be a positive number",
                self.distance_guard
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_tile_cells_and_sit_between_texels_and_cells() {
        let blocks: Vec<u32> = [1, 2, 3, 4, 6, 8, 12, 16, 32, 64]
            .into_iter()
            .map(vpl_block)
            .collect();
        assert_eq!(blocks, [1, 1, 1, 2, 2, 2, 3, 4, 4, 8]);
        for cell in 1..=64 {
            let b = vpl_block(cell);
            assert!(cell.is_multiple_of(b), "cell {cell}");
            assert!(
                b * b <= cell && (b + 1..=cell).all(|d| !cell.is_multiple_of(d) || d * d > cell)
            );
        }
    }

    #[test]
    fn defaults_are_the_talks_and_valid() {
        let s = GiSettings::default();
        assert_eq!((s.rsm_size, s.kernel, s.rays, s.grid), (512, 80, 9, 32));
        assert_eq!(s.shadow_filter, DEFAULT_SHADOW_FILTER);
        assert_eq!(s.validate(), Ok(()));
    }

    #[test]
    fn importance_rays_need_the_pyramid_unshared_and_at_most_their_reservoirs() {
        let importance = GiSettings {
            importance_rays: true,
            ..GiSettings::default()
        };
        assert_eq!(importance.validate(), Ok(()));
        let most = GiSettings {
            rays: MAX_IMPORTANCE_RAYS,
            ..importance
        };
        assert_eq!(most.validate(), Ok(()));
        for (bad, named) in [
            (
                GiSettings {
                    gather: GatherMode::Local,
                    ..importance
                },
                "pyramid",
            ),
            (
                GiSettings {
                    shared_rays: true,
                    ..importance
                },
                "shared-rays",
            ),
            (
                GiSettings {
                    rays: MAX_IMPORTANCE_RAYS + 1,
                    ..importance
                },
                "rays = 17",
            ),
        ] {
            let message = bad.validate().unwrap_err();
            assert!(message.contains(named), "{message}");
            assert!(!message.contains("  "), "{message}");
        }
        // Without importance rays, the same settings are fine.
        let strata = GiSettings {
            gather: GatherMode::Local,
            rays: MAX_IMPORTANCE_RAYS + 1,
            ..GiSettings::default()
        };
        assert_eq!(strata.validate(), Ok(()));
    }

    #[test]
    fn out_of_range_settings_name_the_field() {
        let bad = GiSettings {
            kernel: 600,
            ..GiSettings::default()
        };
        let message = bad.validate().unwrap_err();
        assert!(message.contains("kernel"), "{message}");
        let bad = GiSettings {
            distance_guard: f32::NAN,
            ..GiSettings::default()
        };
        assert!(bad.validate().unwrap_err().contains("distance-guard"));
        for roulette in [-0.1, MAX_SHADOW_ROULETTE + 1.0, f32::NAN, f32::INFINITY] {
            let bad = GiSettings {
                shadow_roulette: roulette,
                ..GiSettings::default()
            };
            assert!(
                bad.validate().unwrap_err().contains("shadow-roulette"),
                "{roulette}"
            );
        }
        for roulette in [0.0, DEFAULT_SHADOW_ROULETTE, MAX_SHADOW_ROULETTE] {
            let good = GiSettings {
                shadow_roulette: roulette,
                ..GiSettings::default()
            };
            assert_eq!(good.validate(), Ok(()), "{roulette}");
        }
        for budget in [0, MAX_BLOCKER_BUDGET + 1, u32::MAX] {
            let bad = GiSettings {
                blocker_budget: budget,
                ..GiSettings::default()
            };
            let message = bad.validate().unwrap_err();
            assert!(message.contains("blocker-budget"), "{message}");
        }
        let most = GiSettings {
            blocker_budget: MAX_BLOCKER_BUDGET,
            ..GiSettings::default()
        };
        assert_eq!(most.validate(), Ok(()));
        for taps in [0, MAX_SHADOW_FILTER + 1, u32::MAX] {
            let bad = GiSettings {
                shadow_filter: taps,
                ..GiSettings::default()
            };
            let message = bad.validate().unwrap_err();
            assert!(message.contains("shadow-filter"), "{message}");
        }
        for taps in [1, MAX_SHADOW_FILTER] {
            let fine = GiSettings {
                shadow_filter: taps,
                ..GiSettings::default()
            };
            assert_eq!(fine.validate(), Ok(()));
        }
    }

    #[test]
    fn names_round_trip() {
        for m in GiMode::ALL {
            assert_eq!(GiMode::from_name(m.name()), Ok(m));
        }
        for v in OutputView::ALL {
            assert_eq!(OutputView::from_name(v.name()), Ok(v));
        }
        assert!(GiMode::from_name("on").is_err());
    }
}
