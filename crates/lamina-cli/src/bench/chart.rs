//! Pictures of a run: a grouped bar chart (ms per technique per scene), a line chart for
//! `--sweep layers`, and depth-complexity heat maps.
//!
//! Charts are drawn with `plotters` into an RGB buffer and written with the `png` crate. Text
//! goes through plotters' `ab_glyph` backend, which needs a TrueType font registered at run time:
//! [`load_font`] takes `$LAMINA_FONT` or the first of [`FONT_CANDIDATES`] that exists (Debian:
//! `apt-get install fonts-dejavu-core`).

use super::measure::DepthComplexity;
use super::report::{AdapterJson, SceneRun};
use anyhow::{anyhow, bail, Context as _, Result};
use lamina::TechniqueKind;
use plotters::chart::MeshStyle;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Chart size in pixels.
pub const CHART_SIZE: (u32, u32) = (960, 540);

/// Height of the legend band below a heat map, in pixels.
pub const HEATMAP_LEGEND_HEIGHT: u32 = 28;

/// Environment variable naming a TrueType font for chart text.
pub const FONT_ENV: &str = "LAMINA_FONT";

/// Where [`load_font`] looks for a font when `$LAMINA_FONT` is unset.
pub const FONT_CANDIDATES: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/freefont/FreeSans.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
    "/Library/Fonts/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

/// The family name charts ask plotters for.
pub(super) const FAMILY: &str = "sans-serif";

/// Registers a TrueType font with plotters, once per process. Fails with an install hint when
/// none is found, so a run that wants pictures fails before it spends time measuring.
pub fn load_font() -> Result<()> {
    static LOADED: OnceLock<std::result::Result<PathBuf, String>> = OnceLock::new();
    LOADED
        .get_or_init(|| register_font().map_err(|e| format!("{e:#}")))
        .as_ref()
        .map(|_| ())
        .map_err(|e| anyhow!("{e}"))
}

fn register_font() -> Result<PathBuf> {
    let path = match std::env::var_os(FONT_ENV).filter(|v| !v.is_empty()) {
        Some(p) => PathBuf::from(p),
        None => FONT_CANDIDATES
            .iter()
            .map(PathBuf::from)
            .find(|p| p.is_file())
            .ok_or_else(|| {
                anyhow!(
                    "charts and heat maps need a TrueType font for their labels and none was found \
                     (looked for {}); install one (Debian/Ubuntu: apt-get install fonts-dejavu-core) \
                     or set {FONT_ENV}=/path/to/font.ttf",
                    FONT_CANDIDATES.join(", ")
                )
            })?,
    };
    let bytes = std::fs::read(&path)
        .with_context(|| format!("reading the chart font {} (${FONT_ENV})", path.display()))?;
    // plotters keeps fonts for the life of the process and asks for 'static bytes.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font(FAMILY, FontStyle::Normal, bytes)
        .map_err(|_| anyhow!("{} is not a TrueType/OpenType font", path.display()))?;
    Ok(path)
}

/// A stable colour per technique, so charts of different runs match.
pub fn technique_color(t: TechniqueKind) -> RGBColor {
    const PALETTE: [RGBColor; 7] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(127, 127, 127),
    ];
    let i = TechniqueKind::ALL.iter().position(|&k| k == t).unwrap_or(0);
    PALETTE[i % PALETTE.len()]
}

pub(super) fn draw_error(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!("drawing the chart: {e}")
}

/// Gives a mesh whose y axis is the median frame time its description, millisecond labels and
/// the chart's fonts, and draws it.
fn draw_frame_time_mesh<X>(
    mesh: &mut MeshStyle<'_, '_, X, LogCoord<f64>, BitMapBackend<'_>>,
) -> Result<()>
where
    X: Ranged + ValueFormatter<X::ValueType>,
{
    mesh.y_desc("median frame time (ms, log scale)")
        .y_label_formatter(&|v| crate::bench::report::ms(*v))
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 14))
        .draw()
        .map_err(draw_error)
}

/// Writes an RGB8 buffer as a PNG.
pub fn write_rgb_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<()> {
    let write = || -> Result<()> {
        let file = std::fs::File::create(path)?;
        let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(rgb)?;
        writer.finish()?;
        Ok(())
    };
    write().with_context(|| format!("writing {}", path.display()))
}

/// A chart series: its colour, its label, and `(scene index, ms)` points.
type Series = (RGBColor, String, Vec<(usize, f64)>);

/// The colour of a row key: the technique's, darkened for a sort other than the default.
fn key_color((technique, sort): super::report::RowKey) -> RGBColor {
    let RGBColor(r, g, b) = technique_color(technique);
    match sort {
        Some(s) if s != lamina::SortMethod::default() => RGBColor(r / 2, g / 2, b / 2),
        _ => RGBColor(r, g, b),
    }
}

/// The median of each technique (and sort) that ran, per scene.
fn series(scenes: &[SceneRun]) -> Vec<Series> {
    super::report::row_keys(scenes)
        .into_iter()
        .map(|(key, label)| {
            let points = scenes
                .iter()
                .enumerate()
                .filter_map(|(i, s)| {
                    let row = s.rows.iter().find(|r| r.key() == key)?;
                    let ms = row.timed()?.median_ms;
                    ms.is_finite().then_some((i, ms))
                })
                .collect();
            (key_color(key), label, points)
        })
        .filter(|(_, _, points): &Series| !points.is_empty())
        .collect()
}

/// The series legend every chart draws, boxed at `position`.
pub(super) fn draw_legend<'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, CT>,
    position: SeriesLabelPosition,
) -> Result<()> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 14))
        .draw()
        .map_err(draw_error)
}

/// A chart's caption: what it shows, on which adapter, and a warning for CPU implementations.
pub(super) fn title(adapter: &AdapterJson, what: &str) -> String {
    let cpu = if adapter.is_cpu() {
        " (CPU implementation: ratios only)"
    } else {
        ""
    };
    format!("{what} on {} / {}{cpu}", adapter.name, adapter.backend)
}

/// A grouped bar chart: one group per scene, one bar per technique, median frame ms on a
/// The smallest positive time of `series` (1 µs when there is none) and the largest (at least
/// the smallest), in ms.
fn time_range(series: &[Series]) -> (f64, f64) {
    let times = || {
        series
            .iter()
            .flat_map(|(_, _, p)| p.iter().map(|&(_, ms)| ms))
    };
    let y_min = times().filter(|&ms| ms > 0.0).fold(f64::INFINITY, f64::min);
    let y_min = if y_min.is_finite() { y_min } else { 1e-3 };
    (y_min, times().fold(0.0f64, f64::max).max(y_min))
}

/// logarithmic axis.
pub fn bar_chart(path: &Path, adapter: &AdapterJson, scenes: &[SceneRun]) -> Result<()> {
    let (w, h) = CHART_SIZE;
    let series = series(scenes);
    if series.is_empty() {
        bail!("no technique ran, so there is nothing to chart");
    }
    let n_tech = series.len();
    // Times of techniques and scenes span orders of magnitude: a logarithmic axis keeps the
    // small bars readable. Bars start at half the smallest time; the top 40 % of the axis stays
    // free for the legend.
    let (y_min, y_max) = time_range(&series);
    let y_lo = 0.5 * y_min;
    let decades = (1.2 * y_max / y_lo).log10().max(1.0);
    let y_hi = y_lo * 10f64.powf(decades / 0.6);
    let labels: Vec<String> = scenes.iter().map(|s| s.label.clone()).collect();
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        let n = scenes.len() as f64;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                title(adapter, "lamina bench: median frame time"),
                (FAMILY, 18),
            )
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(-0.5f64..n - 0.5, (y_lo..y_hi).log_scale())
            .map_err(draw_error)?;
        let formatter = |v: &f64| {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 {
                labels.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        let mut mesh = chart.configure_mesh();
        mesh.disable_x_mesh()
            .x_labels(2 * scenes.len() + 2)
            .x_label_formatter(&formatter);
        draw_frame_time_mesh(&mut mesh)?;
        let group = 0.8;
        let bar = group / n_tech as f64;
        for (k, (color, label, points)) in series.iter().enumerate() {
            let color = *color;
            chart
                .draw_series(points.iter().map(|&(i, ms)| {
                    let x0 = i as f64 - group / 2.0 + k as f64 * bar;
                    Rectangle::new(
                        [(x0 + 0.05 * bar, y_lo), (x0 + 0.95 * bar, ms.max(y_lo))],
                        color.filled(),
                    )
                }))
                .map_err(draw_error)?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 12, y + 5)], color.filled())
                });
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        root.present().map_err(draw_error)?;
    }
    write_rgb_png(path, w, h, &buf)
}

/// A line chart for `--sweep layers`: median frame ms against the layer count, one line per
/// technique, both axes logarithmic.
pub fn sweep_chart(path: &Path, adapter: &AdapterJson, scenes: &[SceneRun]) -> Result<()> {
    let (w, h) = CHART_SIZE;
    let series = series(scenes);
    if series.is_empty() {
        bail!("no technique ran, so there is nothing to chart");
    }
    let layers: Vec<f64> = scenes
        .iter()
        .map(|s| f64::from(s.layers.unwrap_or(1)))
        .collect();
    let n_max = layers.iter().copied().fold(1.0f64, f64::max);
    let (y_min, y_max) = time_range(&series);
    let (y_lo, y_hi) = (0.5 * y_min, (3.0 * y_max).max(10.0 * y_min));
    // Label powers of two (and the largest count) rather than every count of a fine sweep.
    let mut ticks: Vec<f64> = layers
        .iter()
        .copied()
        .filter(|&n| (n as u64).is_power_of_two() || n == n_max)
        .collect();
    ticks.dedup();
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title(adapter, "lamina bench --sweep layers"), (FAMILY, 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(
                (0.8f64..n_max * 1.25).log_scale().with_key_points(ticks),
                (y_lo..y_hi).log_scale(),
            )
            .map_err(draw_error)?;
        let mut mesh = chart.configure_mesh();
        mesh.x_label_formatter(&|v| format!("{v:.0}"))
            .x_desc("screen-covering transparent layers");
        draw_frame_time_mesh(&mut mesh)?;
        for (color, label, points) in &series {
            let color = *color;
            let xy: Vec<(f64, f64)> = points.iter().map(|&(i, ms)| (layers[i], ms)).collect();
            chart
                .draw_series(LineSeries::new(xy.clone(), color.stroke_width(2)))
                .map_err(draw_error)?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
                });
            chart
                .draw_series(xy.into_iter().map(|p| Circle::new(p, 3, color.filled())))
                .map_err(draw_error)?;
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        root.present().map_err(draw_error)?;
    }
    write_rgb_png(path, w, h, &buf)
}

/// The heat map colour of `t` in `0..=1`: dark violet through blue, green and yellow to red.
pub fn ramp(t: f32) -> [u8; 3] {
    const STOPS: [[f32; 3]; 5] = [
        [60.0, 20.0, 130.0],
        [30.0, 110.0, 210.0],
        [40.0, 180.0, 110.0],
        [240.0, 210.0, 40.0],
        [235.0, 50.0, 30.0],
    ];
    let t = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f32;
    let i = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - i as f32;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    [0, 1, 2].map(|k| (a[k] + (b[k] - a[k]) * f).round() as u8)
}

/// Background of pixels no transparent fragment covers.
const UNCOVERED: [u8; 3] = [20, 20, 24];

/// Writes a depth-complexity heat map: `width × (height + HEATMAP_LEGEND_HEIGHT)` pixels, the
/// fragments per pixel on [`ramp`] scaled to the scene's maximum, uncovered pixels near black,
/// and below it a legend band with the ramp labelled 1 and the maximum.
pub fn heat_map(path: &Path, width: u32, height: u32, c: &DepthComplexity) -> Result<()> {
    if c.counts.len() != (width as usize) * (height as usize) {
        bail!(
            "the depth-complexity image has {} pixels, not {width}×{height}",
            c.counts.len()
        );
    }
    let full_h = height + HEATMAP_LEGEND_HEIGHT;
    let mut buf = vec![0u8; (width * full_h * 3) as usize];
    let max = c.max.max(1) as f32;
    let color = |count: u32| {
        if count == 0 {
            UNCOVERED
        } else if c.max <= 1 {
            ramp(1.0)
        } else {
            ramp((count - 1) as f32 / (max - 1.0))
        }
    };
    for (px, &count) in buf.chunks_exact_mut(3).zip(&c.counts) {
        px.copy_from_slice(&color(count));
    }
    // Legend: the ramp from 1 to max across the band, then labels under it.
    let (x0, x1) = (
        4u32.min(width / 4),
        width.saturating_sub(4u32.min(width / 4)),
    );
    let span = x1.saturating_sub(x0).max(1);
    for y in height..full_h {
        for x in 0..width {
            let i = ((y * width + x) * 3) as usize;
            let in_bar = (height + 3..height + 11).contains(&y) && (x0..x1).contains(&x);
            let rgb = if in_bar {
                ramp((x - x0) as f32 / span as f32)
            } else {
                UNCOVERED
            };
            buf[i..i + 3].copy_from_slice(&rgb);
        }
    }
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, full_h)).into_drawing_area();
        let style = |pos| {
            TextStyle::from((FAMILY, 12).into_font())
                .color(&WHITE)
                .pos(pos)
        };
        let y = (height + 12) as i32;
        root.draw(&Text::new(
            "1".to_string(),
            (x0 as i32, y),
            style(Pos::new(HPos::Left, VPos::Top)),
        ))
        .map_err(draw_error)?;
        root.draw(&Text::new(
            c.max.to_string(),
            (x1 as i32, y),
            style(Pos::new(HPos::Right, VPos::Top)),
        ))
        .map_err(draw_error)?;
        if width >= 220 {
            root.draw(&Text::new(
                format!("fragments per pixel (mean {:.2})", c.mean),
                ((width / 2) as i32, y),
                style(Pos::new(HPos::Center, VPos::Top)),
            ))
            .map_err(draw_error)?;
        }
        root.present().map_err(draw_error)?;
    }
    write_rgb_png(path, width, full_h, &buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ramp_runs_from_violet_to_red() {
        assert_eq!(ramp(0.0), [60, 20, 130]);
        assert_eq!(ramp(1.0), [235, 50, 30]);
        assert_eq!(ramp(-3.0), ramp(0.0));
        assert_eq!(ramp(7.0), ramp(1.0));
    }

    #[test]
    fn every_technique_has_its_own_colour() {
        let colors: Vec<RGBColor> = TechniqueKind::ALL
            .iter()
            .map(|&t| technique_color(t))
            .collect();
        for (i, a) in colors.iter().enumerate() {
            for b in &colors[i + 1..] {
                assert_ne!(a, b);
            }
        }
    }
}
