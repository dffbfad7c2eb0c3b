//! Image error metrics between two RGBA8 images of the same size (alpha ignored).

/// How far apart two images are, per channel, on the 0..=255 scale.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImageError {
    /// Largest absolute channel difference.
    pub max_abs: u8,
    /// Root mean square channel difference.
    pub rmse: f64,
    /// Peak signal-to-noise ratio in dB (infinite for identical images).
    pub psnr: f64,
    /// Share of pixels, in percent, with any channel off by more than one step (1/255).
    pub pct_pixels_off: f64,
    /// Index of the first pixel with the largest difference.
    pub worst_pixel: usize,
}

/// Compares the RGB channels of two RGBA8 buffers. Returns `None` when their lengths differ or
/// are not whole pixels.
pub fn compare_rgba8(a: &[u8], b: &[u8]) -> Option<ImageError> {
    compare_pixels(a, b, |_| true)
}

/// [`compare_rgba8`] over the pixels `keep` selects (one flag per pixel, row-major), e.g. the
/// surfaces of a frame without its background, whose matching black would dilute the RMSE;
/// [`ImageError::worst_pixel`] indexes the whole image. `None` when the lengths differ, are not
/// whole pixels, `keep` has another length, or it keeps no pixel.
pub fn compare_rgba8_where(a: &[u8], b: &[u8], keep: &[bool]) -> Option<ImageError> {
    if keep.len() * 4 != a.len() {
        return None;
    }
    compare_pixels(a, b, |i| keep[i])
}

fn compare_pixels(a: &[u8], b: &[u8], keep: impl Fn(usize) -> bool) -> Option<ImageError> {
    if a.len() != b.len() || !a.len().is_multiple_of(4) || a.is_empty() {
        return None;
    }
    let mut err = ImageError::default();
    let (mut sum_sq, mut off, mut pixels) = (0f64, 0usize, 0usize);
    for (i, (pa, pb)) in a.chunks_exact(4).zip(b.chunks_exact(4)).enumerate() {
        if !keep(i) {
            continue;
        }
        pixels += 1;
        let mut pixel_max = 0u8;
        for k in 0..3 {
            let d = pa[k].abs_diff(pb[k]);
            pixel_max = pixel_max.max(d);
            sum_sq += f64::from(d) * f64::from(d);
        }
        if pixel_max > 1 {
            off += 1;
        }
        if pixel_max > err.max_abs {
            err.max_abs = pixel_max;
            err.worst_pixel = i;
        }
    }
    if pixels == 0 {
        return None;
    }
    err.rmse = (sum_sq / (pixels * 3) as f64).sqrt();
    err.psnr = if err.rmse == 0.0 {
        f64::INFINITY
    } else {
        20.0 * (255.0 / err.rmse).log10()
    };
    err.pct_pixels_off = 100.0 * off as f64 / pixels as f64;
    Some(err)
}

/// A heat map of the per-pixel largest channel difference `d` (RGB only), as opaque RGBA8:
/// black where `d = 0`; otherwise, with `t = min(d / scale, 1)` (a `scale` of 0 counts as 1),
/// red `64 + 382·min(t, ½)` (dark red for the smallest difference, full red at `scale / 2`) and
/// green `510·max(t − ½, 0)` (yellow at `scale` steps and beyond), both truncated; blue is 0.
pub fn difference_heat_map(a: &[u8], b: &[u8], scale: u8) -> Vec<u8> {
    let scale = f32::from(scale.max(1));
    a.chunks_exact(4)
        .zip(b.chunks_exact(4))
        .flat_map(|(pa, pb)| {
            let d = (0..3).map(|k| pa[k].abs_diff(pb[k])).max().unwrap_or(0);
            let t = (f32::from(d) / scale).min(1.0);
            let red = if d == 0 {
                0
            } else {
                (64.0 + 191.0 * t.min(0.5) * 2.0) as u8
            };
            let green = ((t - 0.5).max(0.0) * 2.0 * 255.0) as u8;
            [red, green, 0, 255]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mask_keeps_only_its_pixels() {
        // Pixel 0 matches, pixel 1 is off by 6 in red, pixel 2 by 30 in blue.
        let a = [10, 20, 30, 255, 16, 0, 0, 255, 0, 0, 30, 255];
        let b = [10, 20, 30, 255, 10, 0, 0, 255, 0, 0, 0, 255];
        let two = compare_rgba8_where(&a, &b, &[true, true, false]).unwrap();
        assert_eq!((two.max_abs, two.worst_pixel), (6, 1));
        assert!((two.rmse - (36.0f64 / 6.0).sqrt()).abs() < 1e-12);
        assert_eq!(two.pct_pixels_off, 50.0);
        let last = compare_rgba8_where(&a, &b, &[false, false, true]).unwrap();
        assert_eq!((last.max_abs, last.worst_pixel), (30, 2));
        assert!((last.rmse - (900.0f64 / 3.0).sqrt()).abs() < 1e-12);
        let all = compare_rgba8(&a, &b).unwrap();
        assert_eq!(
            compare_rgba8_where(&a, &b, &[true; 3]).unwrap().rmse,
            all.rmse
        );
        assert!((all.rmse - (936.0f64 / 9.0).sqrt()).abs() < 1e-12);
        assert_eq!(compare_rgba8_where(&a, &b, &[false; 3]), None);
        assert_eq!(compare_rgba8_where(&a, &b, &[true; 2]), None);
    }

    #[test]
    fn identical_images_have_no_error() {
        let a = vec![10, 20, 30, 255, 40, 50, 60, 255];
        let e = compare_rgba8(&a, &a).unwrap();
        assert_eq!(e.max_abs, 0);
        assert_eq!(e.rmse, 0.0);
        assert!(e.psnr.is_infinite());
        assert_eq!(e.pct_pixels_off, 0.0);
    }

    #[test]
    fn differences_are_measured_per_channel() {
        let a = [0, 0, 0, 255, 0, 0, 0, 255];
        let b = [3, 0, 0, 0, 1, 0, 0, 255];
        let e = compare_rgba8(&a, &b).unwrap();
        assert_eq!(e.max_abs, 3);
        assert_eq!(e.worst_pixel, 0);
        assert!((e.rmse - (10.0f64 / 6.0).sqrt()).abs() < 1e-12);
        assert_eq!(e.pct_pixels_off, 50.0);
        assert!(compare_rgba8(&a, &b[..4]).is_none());
    }

    /// One RGBA8 pixel per entry.
    fn pixels(p: &[[u8; 4]]) -> Vec<u8> {
        p.concat()
    }

    /// Buffers that are not whole pixels, or hold none, or differ in length are refused; a
    /// whole pixel of equal length is not.
    #[test]
    fn only_equal_whole_pixel_buffers_are_compared() {
        assert!(compare_rgba8(&[0; 6], &[0; 6]).is_none(), "1.5 pixels");
        assert!(compare_rgba8(&[], &[]).is_none(), "no pixel");
        assert!(
            compare_rgba8(&[0; 8], &[0; 4]).is_none(),
            "2 against 1 pixel"
        );
        assert!(compare_rgba8(&[0; 4], &[0; 4]).is_some());
    }

    /// A pixel is "off" when its largest channel difference exceeds one step: differences of
    /// 0, 1, 2 and 200 (in red, green, blue and green) leave 2 of 4 pixels off, 50 %.
    #[test]
    fn a_pixel_is_off_beyond_one_step() {
        let a = pixels(&[[10, 10, 10, 255]; 4]);
        let b = pixels(&[
            [10, 10, 10, 0],
            [11, 10, 10, 255],
            [10, 10, 12, 255],
            [10, 210, 10, 255],
        ]);
        let e = compare_rgba8(&a, &b).unwrap();
        assert_eq!(e.pct_pixels_off, 50.0);
        assert_eq!(e.max_abs, 200);
        assert_eq!(e.worst_pixel, 3);
    }

    /// The worst pixel is the *first* with the largest difference: pixels 1 and 3 both differ
    /// by 7 (after a smaller one), so it is pixel 1.
    #[test]
    fn the_worst_pixel_is_the_first_of_a_tie() {
        let a = pixels(&[[0, 0, 0, 255]; 4]);
        let b = pixels(&[
            [2, 0, 0, 255],
            [0, 7, 0, 255],
            [0, 0, 5, 255],
            [7, 0, 0, 255],
        ]);
        let e = compare_rgba8(&a, &b).unwrap();
        assert_eq!((e.max_abs, e.worst_pixel), (7, 1));
    }

    /// PSNR = 20 log10(255 / RMSE): every channel one step off gives RMSE 1 and
    /// 20 log10 255 = 48.1308 dB; every channel 51 off, RMSE 51 and 20 log10 5 = 13.9794 dB;
    /// everything 255 off, 0 dB.
    #[test]
    fn psnr_is_the_closed_form_of_the_rmse() {
        for (step, rmse, psnr) in [
            (1u8, 1.0, 48.130_803_6),
            (51, 51.0, 13.979_400_1),
            (255, 255.0, 0.0),
        ] {
            let a = pixels(&[[0, 0, 0, 255]; 3]);
            let b = pixels(&[[step, step, step, 255]; 3]);
            let e = compare_rgba8(&a, &b).unwrap();
            assert_eq!(e.rmse, rmse, "step {step}");
            assert!((e.psnr - psnr).abs() < 1e-6, "step {step}: {} dB", e.psnr);
        }
    }

    /// The ramp of [`difference_heat_map`] at `scale` 8, by hand: d = 1 is t = 1/8, red
    /// 64 + 382/8 = 111.75; d = 2 (t = 1/4), red 159.5; d = 4 (t = ½), full red; d = 6
    /// (t = ¾), green 127.5; d = 8 and beyond, yellow. The difference is the largest of R, G,
    /// B (alpha ignored).
    #[test]
    fn the_heat_map_ramps_from_dark_red_to_yellow() {
        let a = pixels(&[[100, 100, 100, 255]; 7]);
        let b = pixels(&[
            [100, 100, 100, 0],
            [101, 100, 100, 255],
            [100, 98, 101, 255],
            [100, 100, 104, 255],
            [94, 103, 100, 255],
            [100, 108, 100, 255],
            [0, 100, 255, 255],
        ]);
        let expected = [
            [0, 0, 0, 255],
            [111, 0, 0, 255],
            [159, 0, 0, 255],
            [255, 0, 0, 255],
            [255, 127, 0, 255],
            [255, 255, 0, 255],
            [255, 255, 0, 255],
        ];
        assert_eq!(difference_heat_map(&a, &b, 8), pixels(&expected));
    }

    /// A `scale` of 0 counts as 1: any difference is yellow at once.
    #[test]
    fn a_zero_heat_map_scale_counts_as_one() {
        let a = pixels(&[[5, 5, 5, 255], [5, 5, 5, 255]]);
        let b = pixels(&[[5, 5, 5, 255], [5, 6, 5, 255]]);
        let expected = pixels(&[[0, 0, 0, 255], [255, 255, 0, 255]]);
        assert_eq!(difference_heat_map(&a, &b, 0), expected);
    }
}
