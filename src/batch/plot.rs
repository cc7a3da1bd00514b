//! `--plot FILE.png`: the distributions of a sweep, one box plot per
//! planner for steps, replans, expansions and planning time; with
//! `--vary`, below them a panel per varied field: the share of runs placed
//! and the share that collided, per bin of the field's range.
//!
//! Drawn with plotters into a pixel buffer and encoded with the `image`
//! crate we already use, with a font compiled in (DejaVu Sans Mono, see
//! `fonts/LICENSE-DejaVu.txt`): plotters' own font loading needs
//! fontconfig and FreeType on the machine, which a CI runner may lack.

use super::bins;
use super::result::SweepResult;
use super::stats::RunRow;
use super::vary::Vary;
use crate::batch::BatchError;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::path::Path;
use std::sync::OnceLock;

/// The compiled-in font.
static FONT: &[u8] = include_bytes!("fonts/DejaVuSansMono.ttf");
/// The family name the charts ask for.
const FAMILY: &str = "sans-serif";
/// Image size, pixels.
const SIZE: (u32, u32) = (1200, 900);
/// Height of a row of `--vary` panels (two per row), pixels.
const VARY_ROW: u32 = 450;

/// A plotted quantity: title, unit and how to read it from one run.
type Panel = (&'static str, &'static str, fn(&RunRow) -> f64);

/// The quantities plotted.
const PANELS: [Panel; 4] = [
    ("steps", "lattice moves", |r| r.steps as f64),
    ("replans", "replans", |r| r.replans as f64),
    ("expansions", "expansions", |r| r.expansions as f64),
    ("planning time", "ms", |r| r.plan_time_s * 1e3),
];

/// Draws `result`'s distributions into the PNG `path`.
pub fn distributions(result: &SweepResult, path: &Path) -> Result<(), BatchError> {
    let fail = |e: &dyn std::fmt::Display| BatchError::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    font().map_err(|e| fail(&e))?;
    let (w, h) = size(result);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    draw(result, &mut buf).map_err(|e| fail(&e))?;
    let image = image::RgbImage::from_raw(w, h, buf).ok_or_else(|| fail(&"buffer size"))?;
    let png = crate::export::png(&image).map_err(|e| fail(&e))?;
    // Whole or not at all, as the sweep's other outputs.
    Ok(crate::export::write_result(path, png)?)
}

/// Registers the font once per process (plotters keeps a global table).
fn font() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            register_font(FAMILY, FontStyle::Normal, FONT)
                .map_err(|_| "the built-in font does not load".to_string())
        })
        .clone()
}

/// [`SIZE`], taller by a row of panels per two varied fields.
fn size(result: &SweepResult) -> (u32, u32) {
    let rows = result.sweep.vary.len().div_ceil(2) as u32;
    (SIZE.0, SIZE.1 + rows * VARY_ROW)
}

fn draw(result: &SweepResult, buf: &mut [u8]) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::with_buffer(buf, size(result)).into_drawing_area();
    root.fill(&WHITE)?;
    let s = &result.sweep;
    let rates: Vec<String> = result
        .stats
        .iter()
        .map(|p| format!("{} {:.0}% placed", p.planner, 100.0 * p.success_rate))
        .collect();
    let title = format!(
        "{}: {} layouts of {} boxes, {} sensor; {}",
        s.scene,
        s.layouts,
        s.obstacles,
        s.sensor,
        rates.join(", ")
    );
    let root = root.titled(&title, (FAMILY, 22))?;
    let (root, below) = if s.vary.is_empty() {
        (root, None)
    } else {
        let (top, bottom) = root.split_vertically(SIZE.1 - 30);
        (top, Some(bottom))
    };
    if let Some(below) = below {
        let rows = s.vary.len().div_ceil(2);
        let cols = s.vary.len().min(2);
        for (area, vary) in below.split_evenly((rows, cols)).iter().zip(&s.vary) {
            rate_panel(result, vary, area)?;
        }
    }
    let names: Vec<&str> = s.planners.iter().map(|p| p.name()).collect();
    for (area, (name, unit, value)) in root.split_evenly((2, 2)).iter().zip(PANELS) {
        let per_planner: Vec<(&str, Vec<f64>)> = names
            .iter()
            .map(|&p| {
                let v = result
                    .rows
                    .iter()
                    .filter(|r| r.planner.name() == p)
                    .map(value)
                    .collect();
                (p, v)
            })
            .collect();
        let top = per_planner
            .iter()
            .flat_map(|(_, v)| v.iter().copied())
            .fold(0.0f64, f64::max);
        let top = if top > 0.0 { top * 1.08 } else { 1.0 } as f32;
        let mut chart = ChartBuilder::on(area)
            .caption(name, (FAMILY, 18))
            .margin(12)
            .x_label_area_size(30)
            .y_label_area_size(70)
            .build_cartesian_2d(names[..].into_segmented(), 0f32..top)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .light_line_style(RGBColor(238, 238, 238))
            .x_label_formatter(&|v| match v {
                SegmentValue::Exact(s) | SegmentValue::CenterOf(s) => s.to_string(),
                SegmentValue::Last => String::new(),
            })
            .y_label_formatter(&|y| format!("{y:.0}"))
            .y_desc(unit)
            .label_style((FAMILY, 14))
            .draw()?;
        for (k, (p, v)) in per_planner.iter().enumerate() {
            if v.is_empty() {
                continue;
            }
            let color = Palette99::pick(k).to_rgba();
            let key = names.iter().find(|n| *n == p).expect("planner is a name");
            chart.draw_series(v.iter().map(|&y| {
                Circle::new(
                    (SegmentValue::CenterOf(key), y as f32),
                    3,
                    color.mix(0.35).filled(),
                )
            }))?;
            chart.draw_series(std::iter::once(
                Boxplot::new_vertical(SegmentValue::CenterOf(key), &Quartiles::new(v))
                    .width(60)
                    .whisker_width(0.6)
                    .style(color.stroke_width(2)),
            ))?;
        }
    }
    root.present()?;
    Ok(())
}

/// One `--vary` panel: per planner (its colour), the share placed (solid
/// line, filled dots) and the share that collided (thin line, crosses)
/// in each bin of the field, drawn at the bin's centre; empty bins are
/// skipped.
fn rate_panel<DB: DrawingBackend>(
    result: &SweepResult,
    vary: &Vary,
    area: &DrawingArea<DB, plotters::coord::Shift>,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let (lo, hi) = (vary.min.as_f64() as f32, vary.max.as_f64() as f32);
    let pad = if hi > lo {
        (hi - lo) * 0.04
    } else {
        0.5_f32.max(lo.abs() * 0.1)
    };
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("placed (solid) and collided (crosses) vs {}", vary.field),
            (FAMILY, 18),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(70)
        .build_cartesian_2d((lo - pad)..(hi + pad), 0f32..105f32)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .x_desc(vary.field.as_str())
        .y_desc("% of runs")
        .y_label_formatter(&|y| format!("{y:.0}"))
        .label_style((FAMILY, 14))
        .draw()?;
    for (k, planner) in result.sweep.planners.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        let points: Vec<(f32, f32, f32)> = bins::planner_bins(result, vary, planner)
            .iter()
            .filter(|b| b.runs > 0)
            .map(|b| {
                let x = (0.5 * (b.lo + b.hi)) as f32;
                let n = b.runs as f32;
                (
                    x,
                    100.0 * b.placed as f32 / n,
                    100.0 * b.collided as f32 / n,
                )
            })
            .collect();
        let placed: Vec<(f32, f32)> = points.iter().map(|&(x, p, _)| (x, p)).collect();
        let collided: Vec<(f32, f32)> = points.iter().map(|&(x, _, c)| (x, c)).collect();
        chart
            .draw_series(std::iter::once(PathElement::new(
                placed.clone(),
                color.stroke_width(2),
            )))?
            .label(format!("{planner} placed"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
            });
        chart.draw_series(placed.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                collided.clone(),
                color.stroke_width(1),
            )))?
            .label(format!("{planner} collided"))
            .legend(move |(x, y)| Cross::new((x + 8, y), 4, color.stroke_width(2)));
        chart.draw_series(
            collided
                .iter()
                .map(|&p| Cross::new(p, 5, color.stroke_width(2))),
        )?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::MiddleRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .label_font((FAMILY, 13))
        .draw()?;
    Ok(())
}
