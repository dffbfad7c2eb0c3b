//! Deep stacks of faint layers (α ≤ 0.05), where the fragments past the nearest 64 still show in
//! 8 bits, against the documented rule (`docs/linked-list-oit.md`, "Beyond 64 fragments"): the
//! nearest 64 composited exactly, the rest merged into one order-independent layer behind them.
//! The rule is written out here independently of `lamina_core::reference`; every sort of
//! linked-list and precalc must meet it, and an image that dropped the tail would not.

use crate::common;

use common::{assert_close, context, render, settings, uniform_image};
use lamina::Settings;
use lamina_core::metrics::compare_rgba8;
use lamina_core::scene::procedural::{self, QuadLayer};

/// The documented number of fragments a resolve keeps exactly.
const KEPT: usize = 64;

/// `count` layers at distinct depths over [−20, −1] in shuffled draw order, random colours and
/// alphas in [0.01, 0.05].
fn faint_layers(count: usize, seed: u64) -> Vec<QuadLayer> {
    procedural::random_quad_layers(count, seed)
        .into_iter()
        .map(|l| QuadLayer {
            // random_quad_layers draws α in [0.1, 0.9]; map it onto [0.01, 0.05].
            alpha: 0.01 + 0.04 * (l.alpha - 0.1) / 0.8,
            ..l
        })
        .collect()
}

/// "Over" of straight-alpha `c` with alpha `a` on `behind`.
fn over(c: [f32; 3], a: f32, behind: [f32; 3]) -> [f32; 3] {
    std::array::from_fn(|k| a * c[k] + (1.0 - a) * behind[k])
}

/// The documented resolve of a quad stack: sort nearest first (largest z), composite the nearest
/// `kept` exactly, and merge the others into one layer of colour `Σα·c / Σα` and alpha
/// `1 − Π(1 − α)` right behind them, over `background`. With `tail = false` the others are
/// dropped instead (what a resolve that forgot them would show).
fn documented(layers: &[QuadLayer], background: [f32; 3], kept: usize, tail: bool) -> [f32; 3] {
    let mut sorted = layers.to_vec();
    sorted.sort_by(|a, b| b.z.total_cmp(&a.z));
    let split = kept.min(sorted.len());
    let mut behind = background;
    if tail && split < sorted.len() {
        let rest = &sorted[split..];
        let mut premultiplied = [0.0f64; 3];
        let mut alpha_sum = 0.0f64;
        let mut transmittance = 1.0f64;
        for l in rest {
            for (p, &c) in premultiplied.iter_mut().zip(&l.color) {
                *p += f64::from(l.alpha) * f64::from(c);
            }
            alpha_sum += f64::from(l.alpha);
            transmittance *= 1.0 - f64::from(l.alpha);
        }
        let mean = premultiplied.map(|p| (p / alpha_sum) as f32);
        behind = over(mean, (1.0 - transmittance) as f32, behind);
    }
    sorted[..split]
        .iter()
        .rev()
        .fold(behind, |c, l| over(l.color, l.alpha, c))
}

#[test]
fn faint_80_and_200_layer_stacks_keep_their_nearest_64_and_merge_a_visible_tail() {
    let ctx = context();
    assert_eq!(lamina::oit::linked_list::MAX_SORTED as usize, KEPT);
    let (w, h) = (16, 16);
    let pixels = (w * h) as usize;
    for (count, seed) in [(80usize, 31u64), (200, 32)] {
        let layers = faint_layers(count, seed);
        assert!(layers.iter().all(|l| l.alpha <= 0.05));
        let mut scene = procedural::quad_stack(&layers);
        // A black background, so that the tail (of mean colour about 0.5) stands out against
        // what it covers, in the dark range where sRGB has the most steps.
        scene.background = [0.0; 3];
        let rule = documented(&layers, scene.background, KEPT, true);
        // The library's reference implements the same rule.
        let library = lamina_core::reference::quad_stack(&layers, scene.background, KEPT);
        for k in 0..3 {
            assert!(
                (rule[k] - library[k]).abs() < 1e-5,
                "{rule:?} vs {library:?}"
            );
        }
        let expected = uniform_image(rule, pixels);
        // The test can fail: dropping the tail is off by more than the bound. Measured: 80
        // layers 4/255 (16 behind the 64), 200 layers 15/255 (136 behind).
        let dropped = uniform_image(documented(&layers, scene.background, KEPT, false), pixels);
        let dropped_err = compare_rgba8(&dropped, &expected).expect("same size");
        eprintln!(
            "{count} faint layers: the dropped tail is off by {}",
            dropped_err.max_abs
        );
        assert!(
            dropped_err.max_abs > 2,
            "{count} layers: the tail must show (dropping it is off by {})",
            dropped_err.max_abs
        );
        for (technique, sort) in common::sorted_resolves() {
            let frame = render(
                &ctx,
                &scene,
                Settings {
                    technique,
                    sort,
                    pool_fragments: Some((pixels * count) as u64),
                    ..settings(w, h)
                },
            );
            assert_eq!(frame.stats.fragments_dropped, 0);
            assert_eq!(frame.stats.max_list_length as usize, count);
            assert_eq!(frame.stats.pixels_over_limit, w * h);
            let err = assert_close(
                &format!("faint_{count}_{technique}_{sort}"),
                w,
                h,
                &frame.rgba8,
                &expected,
                // Bound: measured + 1/255 (measured 0 for every technique and sort on lavapipe, AMD EPYC host).
                1,
            );
            eprintln!(
                "{count} faint layers, {technique} {sort}: max {} rmse {:.3}",
                err.max_abs, err.rmse
            );
        }
    }
}
