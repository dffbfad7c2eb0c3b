//! The pyramid gather's reduced VPL maps against a reduction of the same RSM on the CPU: every
//! cell and every block holds the summed flux of the lit RSM texels it covers, at their
//! flux-weighted mean position, so no light is lost or moved between the gather's levels.

use crate::common;

use common::{context, gpu_rsm_and_vpls, Texels, VplLevelTexels};
use lamina_core::gi::vpl_block;

/// Relative error an `Rgba16Float` flux keeps (11 significant bits, twice over).
const FLUX_REL: f32 = 2e-3;
/// Positions are `Rgba32Float` means of the same texels; the sums run in another order (metres).
const POSITION_ABS: f32 = 1e-5;

/// The CPU's VPL of unit `(ux, uy)` of a level of `unit`-texel units over a `size²` RSM layer:
/// summed flux and flux-weighted mean position, `None` where no texel is lit.
fn cpu_vpl(
    position: &[[f32; 4]],
    flux: &[[f32; 4]],
    size: u32,
    unit: u32,
    (ux, uy): (u32, u32),
) -> Option<([f32; 3], [f32; 3])> {
    let (mut sum, mut at, mut weight) = ([0.0f64; 3], [0.0f64; 3], 0.0f64);
    for y in uy * unit..((uy + 1) * unit).min(size) {
        for x in ux * unit..((ux + 1) * unit).min(size) {
            let i = (y * size + x) as usize;
            if position[i][3] < 0.5 {
                continue;
            }
            let w = f64::from(flux[i][0] + flux[i][1] + flux[i][2]);
            for c in 0..3 {
                sum[c] += f64::from(flux[i][c]);
                at[c] += f64::from(position[i][c]) * w;
            }
            weight += w;
        }
    }
    (weight > 0.0).then(|| (sum.map(|v| v as f32), at.map(|v| (v / weight) as f32)))
}

/// Compares one level with the CPU's reduction of `rsm` (position, flux): returns the worst
/// relative flux error and the worst position error, after checking that both agree on which
/// units are lit.
fn check_level(level: &VplLevelTexels, rsm: (&Texels, &Texels), size: u32) -> (f32, f32) {
    let (mut flux_err, mut position_err) = (0.0f32, 0.0f32);
    let (mut lit, mut total_gpu, mut total_cpu) = (0, 0.0f64, 0.0f64);
    for uy in 0..level.side {
        for ux in 0..level.side {
            let i = (uy * level.side + ux) as usize;
            let gpu_lit = level.position[i][3] > 0.5;
            let cpu = cpu_vpl(rsm.0, rsm.1, size, level.unit, (ux, uy));
            assert_eq!(
                gpu_lit,
                cpu.is_some(),
                "unit ({ux}, {uy}) of {}: lit on the GPU {gpu_lit}",
                level.unit
            );
            let Some((flux, at)) = cpu else { continue };
            lit += 1;
            let scale = flux.iter().fold(0.0f32, |m, &f| m.max(f));
            for c in 0..3 {
                flux_err = flux_err.max((level.flux[i][c] - flux[c]).abs() / scale);
                position_err = position_err.max((level.position[i][c] - at[c]).abs());
                total_gpu += f64::from(level.flux[i][c]);
                total_cpu += f64::from(flux[c]);
            }
        }
    }
    assert!(lit > 0, "no lit unit at {} texels", level.unit);
    let conserved = ((total_gpu - total_cpu) / total_cpu).abs() as f32;
    assert!(
        conserved <= FLUX_REL,
        "level of {} texels: total flux off by {conserved}",
        level.unit
    );
    (flux_err, position_err)
}

/// Measured on lavapipe, `cornell` (one spot): RSM 128² (32² cells of 4, 64² blocks of 2) and
/// 512² (32² cells of 16, 128² blocks of 4): worst relative flux error 9.4e-4 (f16 outputs),
/// worst position error 5.7e-6 m (cells of 16² texels at 512²); the lit units agree exactly.
#[test]
fn every_level_holds_the_flux_and_mean_position_of_its_texels() {
    let ctx = context();
    let scene = lamina_core::scene::procedural::builtin("cornell").expect("cornell");
    for size in [128, 512] {
        let ((position, _, flux), levels) = gpu_rsm_and_vpls(&ctx, &scene, size, 1);
        let cell = size / 32;
        let units: Vec<(u32, u32)> = levels.iter().map(|l| (l.side, l.unit)).collect();
        let block = vpl_block(cell);
        assert_eq!(units, [(32, cell), (size / block, block)], "RSM {size}");
        for level in &levels {
            let (flux_err, position_err) = check_level(level, (&position, &flux), size);
            eprintln!(
                "RSM {size}, units of {}: flux {flux_err:.2e}, position {position_err:.2e}",
                level.unit
            );
            assert!(flux_err <= FLUX_REL, "flux off by {flux_err}");
            assert!(
                position_err <= POSITION_ABS,
                "position off by {position_err}"
            );
        }
    }
}
