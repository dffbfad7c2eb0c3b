//! R2's image: the indirect light of a frame computed on the CPU by
//! [`lamina_core::reference::one_bounce`] (one bounce with exact visibility on both legs, no RSM
//! and no kernel), for the GI bench's quality column and `lamina render --reference-samples`.

use lamina_core::reference::indirect::{cpu_receivers, cpu_receivers_at};
use lamina_core::reference::one_bounce::{
    one_bounce, one_bounce_reporting, Estimate, Estimator, OneBounceSettings,
};
use lamina_core::scene::Scene;

/// R2's settings: `samples` samples per pixel, half cosine-weighted rays and half area
/// samples combined by the balance heuristic ([`Estimator::Combined`]: area samples alone are
/// unbounded next to a lit surface, and at 4096 samples left neighbouring pixels of the
/// `thin-wall` wall's foot 5 and 255 sRGB8 steps apart), a fixed seed.
fn r2_settings(samples: u32) -> OneBounceSettings {
    OneBounceSettings {
        samples,
        estimator: Estimator::Combined,
        seed: 1,
    }
}

/// The estimates' radiance as sRGB8 RGBA.
fn srgb8(estimates: &[Estimate]) -> Vec<u8> {
    let linear: Vec<[f32; 3]> = estimates.iter().map(|e| e.radiance).collect();
    lamina_core::color::linear_rgb_to_srgb8_image(&linear)
}

/// R2's `indirect` view of `scene` from its camera at `width × height` (sRGB8 RGBA), with
/// `samples` samples per pixel, calling `done(n)` as each `n` more pixels are finished.
pub fn r2_view(
    scene: &Scene,
    (width, height): (u32, u32),
    samples: u32,
    done: &(dyn Fn(usize) + Sync),
) -> Vec<u8> {
    let receivers = cpu_receivers(scene, &scene.camera, width, height);
    srgb8(&one_bounce_reporting(
        scene,
        &receivers,
        &r2_settings(samples),
        done,
    ))
}

/// R2 at some pixels of a frame: its `indirect` view there and its own noise.
pub struct R2Pixels {
    /// sRGB8 RGBA, one pixel each, in the order asked for.
    pub rgba8: Vec<u8>,
    /// The root mean square over the pixels' channels of R2's standard error, in sRGB8 steps
    /// (each channel's error carried through the sRGB curve at its value): what R2's own
    /// noise adds to an RMSE against it, so that RMSEs closer than about this are not told
    /// apart.
    pub noise: f64,
}

/// R2's `indirect` view of `scene` from its camera in a `frame`-sized image at `pixels` only,
/// in their order, with `samples` samples per pixel.
pub fn r2_at(scene: &Scene, frame: (u32, u32), pixels: &[[u32; 2]], samples: u32) -> R2Pixels {
    let receivers = cpu_receivers_at(scene, &scene.camera, frame, pixels);
    let estimates = one_bounce(scene, &receivers, &r2_settings(samples));
    R2Pixels {
        rgba8: srgb8(&estimates),
        noise: srgb8_noise(&estimates),
    }
}

/// The RMS of the estimates' standard errors in sRGB8 steps: per channel, half the sRGB
/// distance between value ± error (the error below zero clipped at zero).
fn srgb8_noise(estimates: &[Estimate]) -> f64 {
    use lamina_core::color::linear_to_srgb;
    let steps = |v: f32| f64::from(linear_to_srgb(v.clamp(0.0, 1.0))) * 255.0;
    let (sum, count) = estimates
        .iter()
        .flat_map(|e| (0..3).map(move |c| (e.radiance[c], e.std_error[c])))
        .fold((0.0f64, 0usize), |(sum, count), (v, s)| {
            let half = 0.5 * (steps(v + s) - steps(v - s));
            (sum + half * half, count + 1)
        });
    if count == 0 {
        return 0.0;
    }
    (sum / count as f64).sqrt()
}

/// A `columns × rows` lattice of pixels spread evenly over a `frame`-sized image, row-major:
/// pixel (⌊(i + ½) · width / columns⌋, ⌊(j + ½) · height / rows⌋), so each stands for the
/// centre of an equal block of the frame. `None` where the lattice is finer than the frame.
pub fn pixel_lattice(frame: (u32, u32), (columns, rows): (u32, u32)) -> Option<Vec<[u32; 2]>> {
    if columns == 0 || rows == 0 || columns > frame.0 || rows > frame.1 {
        return None;
    }
    let at = |i: u32, parts: u32, size: u32| {
        ((2 * u64::from(i) + 1) * u64::from(size) / (2 * u64::from(parts))) as u32
    };
    Some(
        (0..rows)
            .flat_map(|j| {
                (0..columns).map(move |i| [at(i, columns, frame.0), at(j, rows, frame.1)])
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::{pixel_lattice, srgb8_noise};
    use lamina_core::reference::one_bounce::Estimate;

    #[test]
    fn r2_noise_is_the_standard_error_through_the_srgb_curve() {
        let exact = Estimate {
            radiance: [0.5; 3],
            std_error: [0.0; 3],
        };
        assert_eq!(srgb8_noise(&[exact]), 0.0);
        // At 0.5 the sRGB curve's slope is 1.055 / 2.4 · 0.5^(1/2.4 − 1) = 0.659: an error of
        // 0.01 is 0.00659 · 255 = 1.68 steps.
        let noisy = Estimate {
            radiance: [0.5; 3],
            std_error: [0.01; 3],
        };
        let n = srgb8_noise(&[noisy]);
        assert!((n - 1.68).abs() < 0.01, "{n}");
        // Half the channels noisy: the RMS over channels is 1/√2 of it.
        let half = srgb8_noise(&[noisy, exact]);
        assert!((half - n / 2f64.sqrt()).abs() < 1e-9, "{half}");
    }

    #[test]
    fn the_lattice_centres_equal_blocks_and_refuses_to_be_finer_than_the_frame() {
        assert_eq!(
            pixel_lattice((8, 4), (2, 2)).unwrap(),
            vec![[2, 1], [6, 1], [2, 3], [6, 3]]
        );
        let all = pixel_lattice((5, 3), (5, 3)).unwrap();
        assert_eq!(all.len(), 15);
        assert!(all
            .iter()
            .enumerate()
            .all(|(k, p)| *p == [k as u32 % 5, k as u32 / 5]));
        let wide = pixel_lattice((1280, 800), (96, 60)).unwrap();
        assert_eq!(wide[0], [6, 6]);
        assert_eq!(wide[wide.len() - 1], [1273, 793]);
        assert_eq!(pixel_lattice((4, 4), (5, 1)), None);
        assert_eq!(pixel_lattice((4, 4), (1, 0)), None);
    }
}
