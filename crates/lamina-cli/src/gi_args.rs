//! The GI flags `lamina bench` shares with `lamina render`: each one overrides the scene's
//! `[gi]` table, which overrides [`GiSettings::default`].

use clap::Args;
use lamina_core::gi::{GatherMode, GiMode, GiSettings};
use lamina_core::scene::Scene;

/// `gi` with mode off, and a note on stderr saying why, when its mode is only the default for a
/// lit scene (neither a `--gi` flag, `asked`, nor the scene asked for it) and `ctx`'s adapter
/// cannot run GI (wgpu's GL backend, for one); else `gi`. A GI that was asked for is refused by
/// the library with the capabilities it lacks. `lamina render` and `lamina view` both use it.
pub fn without_unsupported_default(
    asked: bool,
    scene: &Scene,
    ctx: &lamina::gpu::Context,
    gi: GiSettings,
) -> GiSettings {
    let missing = lamina::gi::support::missing_on(&ctx.adapter);
    if asked || scene.gi.is_some() || gi.mode == GiMode::Off || missing.is_empty() {
        return gi;
    }
    eprintln!(
        "note: GI off, not the default {} for a lit scene: '{}' cannot run GI: {}",
        gi.mode,
        ctx.info.name,
        crate::errors::missing_text(&missing)
    );
    GiSettings {
        mode: GiMode::Off,
        ..gi
    }
}

/// The GI settings a scene asks for: its own (a scene TOML's `[gi]` table, or a built-in GI
/// scene's), else the defaults with mode `shadowed` when it has lights and `off` when it has
/// none. `lamina render`, `lamina view` and `lamina bench --gi` start from these.
pub fn scene_default(scene: &Scene) -> GiSettings {
    scene.gi.unwrap_or(GiSettings {
        mode: if scene.lights.is_empty() {
            GiMode::Off
        } else {
            GiMode::Shadowed
        },
        ..GiSettings::default()
    })
}

/// GI settings given on the command line; unset flags keep the base value.
#[derive(Args, Debug, Clone, Default)]
pub struct GiArgs {
    /// Which VPLs each pixel gathers: `pyramid`, the whole map of every light (texels nearest
    /// the pixel's projection, flux-weighted blocks around them, 32² flux-weighted cells
    /// elsewhere), or `local`, the talk's K×K kernel around the projection alone [default:
    /// pyramid, or the scene's].
    #[arg(long, value_name = "MODE", value_parser = GatherMode::from_name)]
    pub gather: Option<GatherMode>,
    /// RSM width and height in texels, per light [default: 512, or the scene's].
    #[arg(long, value_name = "N")]
    pub rsm_size: Option<u32>,
    /// RSM kernel width K: each pixel gathers the K×K texels around its projection
    /// [default: 80, or the scene's].
    #[arg(long, value_name = "K")]
    pub kernel: Option<u32>,
    /// Dither N: the gather visits 1 kernel texel in N×N, by screen position mod N, scaled by
    /// N² [default: 4, or the scene's].
    #[arg(long, value_name = "N")]
    pub dither: Option<u32>,
    /// Indirect shadow rays per pixel toward kernel texels [default: 9, or the scene's].
    #[arg(long, value_name = "N")]
    pub rays: Option<u32>,
    /// Blocker grid cells per axis (G of G³) [default: 32, or the scene's].
    #[arg(long, value_name = "G")]
    pub grid: Option<u32>,
    /// Blocker triangles the grid bins, at most: each blocker mesh (opaque, or transparent and
    /// filtering the light) is replaced by a simplified copy (meshoptimizer), its share of N in
    /// proportion to its triangles, at least 12 each; a scene under N is binned exactly. A
    /// filtering mesh over its share is also drawn as that copy into the lights'
    /// transmittance maps. 1 to 50000000 [default: 8192, or the scene's].
    #[arg(long, value_name = "N")]
    pub blocker_budget: Option<u32>,
    /// The gather runs at the frame size divided by D per axis, then a joint bilateral
    /// upsample brings it to the frame; 1 to 16, or auto: 2 (a quarter of the pixels, as the
    /// talk) up to 640×400, above it the most that keeps the pass at least 320×200 (1280×800:
    /// 4) [default: auto, or the scene's].
    #[arg(long, value_name = "D|auto", value_parser = lamina_core::gi::Divisor::from_name)]
    pub gather_divisor: Option<lamina_core::gi::Divisor>,
    /// The indirect shadow's rays start from the frame size divided by D per axis, then the
    /// same upsample; 1 to 16, or auto as --gather-divisor [default: auto, or the scene's].
    #[arg(long, value_name = "D|auto", value_parser = lamina_core::gi::Divisor::from_name)]
    pub shadow_divisor: Option<lamina_core::gi::Divisor>,
    /// Transparent meshes stay out of the light: no coloured shadows, tinted bounce,
    /// transparent blockers or lit glass; the technique alone draws them, as in the talk
    /// [default: they take part, or the scene's].
    #[arg(long)]
    pub no_transparent_light: bool,
    /// Whether the N×N low-resolution pixels the upsample averages share the indirect-shadow
    /// rays out (true: each traces ⌈rays / N²⌉ at most) or each traces all of them (false).
    /// Pyramid gather only; the local kernel never shares [default: false, or the scene's].
    #[arg(long, value_name = "BOOL")]
    pub shared_rays: Option<bool>,
    /// Whether the indirect-shadow rays are drawn from the receiver's own gather taps in
    /// proportion to their light (true: far less noise in the indirect shadow, every ray walks,
    /// at most 16 rays) or aim one per stratum of the reduced VPL map (false). Pyramid gather
    /// only, not with --shared-rays [default: false, or the scene's].
    #[arg(long, value_name = "BOOL")]
    pub importance_rays: Option<bool>,
    /// Russian roulette for the indirect shadow (pyramid gather): a ray whose share of its
    /// pixel's light is below R × the mean share walks the grid only with probability
    /// share / (R × mean), weighted to stay unbiased; 0 walks every ray. 0 to 16 [default:
    /// 0.5, or the scene's].
    #[arg(long, value_name = "R", allow_negative_numbers = true)]
    pub shadow_roulette: Option<f32>,
    /// Direct-shadow filter K: percentage-closer filtering with K×K bilinear shadow-map taps
    /// one texel apart, a penumbra K texels wide; 1 is one hard tap. 1 to 9 [default: 3, or
    /// the scene's].
    #[arg(long, value_name = "K")]
    pub shadow_filter: Option<u32>,
}

impl GiArgs {
    /// `base` with every given flag applied, and `mode` when given; validated.
    pub fn apply(&self, base: GiSettings, mode: Option<GiMode>) -> Result<GiSettings, String> {
        let settings = GiSettings {
            mode: mode.unwrap_or(base.mode),
            gather: self.gather.unwrap_or(base.gather),
            rsm_size: self.rsm_size.unwrap_or(base.rsm_size),
            kernel: self.kernel.unwrap_or(base.kernel),
            dither: self.dither.unwrap_or(base.dither),
            rays: self.rays.unwrap_or(base.rays),
            shared_rays: self.shared_rays.unwrap_or(base.shared_rays),
            importance_rays: self.importance_rays.unwrap_or(base.importance_rays),
            shadow_roulette: self.shadow_roulette.unwrap_or(base.shadow_roulette),
            grid: self.grid.unwrap_or(base.grid),
            blocker_budget: self.blocker_budget.unwrap_or(base.blocker_budget),
            gather_divisor: self.gather_divisor.unwrap_or(base.gather_divisor),
            shadow_divisor: self.shadow_divisor.unwrap_or(base.shadow_divisor),
            transparent_light: base.transparent_light && !self.no_transparent_light,
            shadow_filter: self.shadow_filter.unwrap_or(base.shadow_filter),
            ..base
        };
        settings.validate()?;
        Ok(settings)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lamina_core::gi::Divisor;

    #[test]
    fn flags_override_the_base_and_are_validated() {
        let args = GiArgs {
            kernel: Some(40),
            ..GiArgs::default()
        };
        let base = GiSettings {
            rays: 4,
            ..GiSettings::default()
        };
        let s = args.apply(base, Some(GiMode::Shadowed)).expect("valid");
        assert_eq!((s.kernel, s.rays, s.mode), (40, 4, GiMode::Shadowed));
        let bad = GiArgs {
            grid: Some(0),
            ..GiArgs::default()
        };
        assert!(bad.apply(base, None).unwrap_err().contains("grid"));
        let budget = GiArgs {
            blocker_budget: Some(500),
            ..GiArgs::default()
        };
        assert_eq!(budget.apply(base, None).expect("valid").blocker_budget, 500);
        let divisors = GiArgs {
            gather_divisor: Some(Divisor::Fixed(1)),
            shadow_divisor: Some(Divisor::Auto),
            ..GiArgs::default()
        };
        let s = divisors.apply(base, None).expect("valid");
        assert_eq!(
            (s.gather_divisor, s.shadow_divisor),
            (Divisor::Fixed(1), Divisor::Auto)
        );
        assert!(s.transparent_light);
        let dark_glass = GiArgs {
            no_transparent_light: true,
            ..GiArgs::default()
        };
        assert!(
            !dark_glass
                .apply(base, None)
                .expect("valid")
                .transparent_light
        );
        for shared in [false, true] {
            let args = GiArgs {
                shared_rays: Some(shared),
                ..GiArgs::default()
            };
            assert_eq!(args.apply(base, None).expect("valid").shared_rays, shared);
        }
        for importance in [false, true] {
            let args = GiArgs {
                importance_rays: Some(importance),
                ..GiArgs::default()
            };
            assert_eq!(
                args.apply(base, None).expect("valid").importance_rays,
                importance
            );
        }
        let clash = GiArgs {
            importance_rays: Some(true),
            shared_rays: Some(true),
            ..GiArgs::default()
        };
        assert!(clash.apply(base, None).unwrap_err().contains("shared-rays"));
        let zero = GiArgs {
            shadow_divisor: Some(Divisor::Fixed(0)),
            ..GiArgs::default()
        };
        assert!(zero
            .apply(base, None)
            .unwrap_err()
            .contains("shadow-divisor"));
        let hard = GiArgs {
            shadow_filter: Some(1),
            ..GiArgs::default()
        };
        assert_eq!(hard.apply(base, None).expect("valid").shadow_filter, 1);
        let bad = GiArgs {
            shadow_filter: Some(0),
            ..GiArgs::default()
        };
        assert!(bad
            .apply(base, None)
            .unwrap_err()
            .contains("shadow-filter = 0"));
    }
}
