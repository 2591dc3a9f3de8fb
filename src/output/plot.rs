//! SVG line plots for reports: spectra on log axes, time histories on linear ones, with
//! vertical markers (modal frequencies, wheel-passing rates) and a legend.
//!
//! Built on plotters' SVG backend with an embedded font (DejaVu Sans, license in
//! `DejaVuSans.LICENSE`) used only to measure text for layout, so no fontconfig or
//! freetype is needed; the SVG names `sans-serif` and viewers render it.
//! The axes are our own [`Axis`] coordinate: one type for linear and log scales, with
//! ticks at decades (or 1-2-5 steps) labelled readably, which plotters' log scale does
//! not do by default.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontStyle, register_font};
use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

/// One line of a figure; points are (x[i], y[i]) for the common length.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Draw a dot at every point (the cases of a sweep), not only the line between them.
    pub points: bool,
}

/// A labelled vertical line at `x`, e.g. a modal frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    pub x: f64,
    pub label: String,
}

/// A figure of line series. Points that are not finite, or not positive on a log axis,
/// are skipped (the line breaks there); markers outside the x range are left out.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
    pub markers: Vec<Marker>,
    /// Fixed x range (lo < hi, both > 0 on a log axis); `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// A log y axis reaches at most this many decades below the largest value shown: a
    /// spectrum's numerical tail beyond its band (1e-21 under a 1e-3 peak) does not
    /// squeeze its content into the top of the plot. `None`: down to the smallest value.
    pub y_decades: Option<f64>,
}

/// Why a figure was not written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("x range {lo}..{hi} is not increasing{}", if *.log { " and positive (log axis)" } else { "" })]
    BadRange { lo: f64, hi: f64, log: bool },
    #[error("the embedded font could not be loaded")]
    Font,
    #[error("{}: {message}", path.display())]
    Draw {
        path: std::path::PathBuf,
        message: String,
    },
}

/// How far a spectrum's log axis reaches below its peak [decades]: a road's content spans
/// about four (ISO 8608's n⁻² over two decades of n), a ride's response some more; what
/// lies eight decades down is leakage and rounding, not content.
pub const SPECTRUM_DECADES: f64 = 8.0;

const WIDTH_PX: u32 = 960;
const HEIGHT_PX: u32 = 600;
const FONT: &str = "sans-serif";
/// Distinguishable line colours (the "tab10" palette).
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Registers the embedded font under `sans-serif` once per process.
fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        register_font(FONT, FontStyle::Normal, include_bytes!("DejaVuSans.ttf")).is_ok()
    });
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

/// One axis, linear or log10, over `lo..hi` (both > 0 when `log`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
}

impl Axis {
    /// The value in the axis' own linear space (log10 on a log axis).
    fn to_lin(self, v: f64) -> f64 {
        if self.log { v.log10() } else { v }
    }

    fn value_of_lin(self, u: f64) -> f64 {
        if self.log { 10f64.powf(u) } else { u }
    }

    /// Whether `v` can be shown on this axis at all.
    fn accepts(self, v: f64) -> bool {
        v.is_finite() && (!self.log || v > 0.0)
    }

    fn lin_range(self) -> (f64, f64) {
        (self.to_lin(self.lo), self.to_lin(self.hi))
    }

    /// Major ticks (≤ `max` of them) and, if `minor`, the minor ticks as well.
    fn ticks(self, max: usize, minor: bool) -> Vec<f64> {
        if max == 0 {
            return Vec::new();
        }
        if self.log {
            let (a, b) = self.lin_range();
            let (k0, k1) = (a.ceil() as i32, b.floor() as i32);
            let decades = (k1 - k0 + 1).max(0) as usize;
            if decades >= 2 {
                let every = decades.div_ceil(max).max(1) as i32;
                if every == 1 {
                    let mantissas: &[u32] = if minor {
                        &[1, 2, 3, 4, 5, 6, 7, 8, 9]
                    } else {
                        &[1]
                    };
                    return self.log_ticks(a.floor() as i32, k1, 1, mantissas);
                }
                // Every `every`-th decade, at multiples of it (1e-6, 1e-4, …).
                let first = k0 + (every - k0.rem_euclid(every)) % every;
                return self.log_ticks(first, k1, every, &[1]);
            }
            // Less than two decades: 1-2-5 steps, else fall back to linear ticks.
            let t = self.log_ticks(a.floor() as i32, k1, 1, &[1, 2, 5]);
            if t.len() >= 2 && t.len() <= max {
                return t;
            }
        }
        linear_ticks(self.lo, self.hi, max, minor)
    }

    /// m·10^k within the range for k = k0, k0 + every, … ≤ k1.
    fn log_ticks(self, k0: i32, k1: i32, every: i32, mantissas: &[u32]) -> Vec<f64> {
        let mut t = Vec::new();
        let mut k = k0;
        while k <= k1 {
            for &m in mantissas {
                // Parsing "me k" gives the double nearest to m·10^k (powi drifts: 9.99e-5).
                if let Ok(v) = format!("{m}e{k}").parse::<f64>()
                    && v >= self.lo * (1.0 - 1e-12)
                    && v <= self.hi * (1.0 + 1e-12)
                {
                    t.push(v);
                }
            }
            k += every;
        }
        t
    }
}

/// Multiples of the smallest 1-2-5 step giving at most `max` ticks in lo..hi; with
/// `minor`, that step subdivided (by 5, or 4 for a 2-step).
fn linear_ticks(lo: f64, hi: f64, max: usize, minor: bool) -> Vec<f64> {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) || max == 0 {
        return Vec::new();
    }
    let mut exp = (span / max as f64).log10().floor() as i32 - 1;
    let (step, mantissa) = loop {
        let p = 10f64.powi(exp);
        let found = [1.0, 2.0, 5.0]
            .into_iter()
            .find(|m| ((hi / (m * p)).floor() - (lo / (m * p)).ceil() + 1.0) <= max as f64);
        if let Some(m) = found {
            break (m * p, m);
        }
        exp += 1;
    };
    let step = if minor {
        step / if mantissa == 2.0 { 4.0 } else { 5.0 }
    } else {
        step
    };
    let (i0, i1) = ((lo / step).ceil() as i64, (hi / step).floor() as i64);
    (i0..=i1).map(|i| tidy(i as f64 * step)).collect()
}

/// Rounds away binary noise (0.30000000000000004 → 0.3) by a round trip through 12
/// significant digits.
fn tidy(v: f64) -> f64 {
    format!("{v:.11e}").parse().unwrap_or(v)
}

/// A tick label: plain decimals from 0.001 to 99999, else "2.5e-5" style, without
/// trailing zeros.
pub fn tick_label(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        let s = format!("{v:.6}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        let s = format!("{v:.3e}");
        match s.split_once('e') {
            Some((m, e)) => {
                let m = if m.contains('.') {
                    m.trim_end_matches('0').trim_end_matches('.')
                } else {
                    m
                };
                format!("{m}e{e}")
            }
            None => s,
        }
    }
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, (p0, p1): (i32, i32)) -> i32 {
        let (a, b) = self.lin_range();
        let t = ((self.to_lin(*v) - a) / (b - a)).clamp(-4.0, 5.0);
        let t = if t.is_nan() { 0.0 } else { t };
        (p0 as f64 + t * (p1 - p0) as f64).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            // Light grid lines: the minor ticks (the major ones are drawn over them).
            let t = self.ticks(hint.bold_points(), true);
            if t.len() <= hint.max_num_points() {
                t
            } else {
                Vec::new()
            }
        } else {
            self.ticks(hint.max_num_points(), false)
        }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

/// The axis fitted to `values` (those the axis accepts), padded by 4 % of the span in
/// the axis' own space; a degenerate span is widened to a decade (log) or ±1 (linear).
fn fit_axis(values: impl Iterator<Item = f64>, log: bool) -> Axis {
    let probe = Axis {
        lo: 1.0,
        hi: 10.0,
        log,
    };
    let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|&v| probe.accepts(v)) {
        let u = probe.to_lin(v);
        a = a.min(u);
        b = b.max(u);
    }
    if a > b {
        return if log {
            probe
        } else {
            Axis {
                lo: 0.0,
                hi: 1.0,
                log,
            }
        };
    }
    if b - a <= f64::EPSILON * a.abs().max(1.0) {
        let half = if log { 0.5 } else { 1.0f64.max(a.abs() * 0.1) };
        a -= half;
        b += half;
    }
    let pad = 0.04 * (b - a);
    Axis {
        lo: probe.value_of_lin(a - pad),
        hi: probe.value_of_lin(b + pad),
        log,
    }
}

/// Clips the polyline `pts` (in axis-linear coordinates) to the box; returns the visible
/// runs. Each segment is cut with Liang–Barsky.
fn clip_runs(
    pts: &[(f64, f64)],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: (f64, f64)| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1;
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    if let [only] = pts
        && inside(*only)
    {
        return vec![vec![*only]];
    }
    for w in pts.windows(2) {
        let (p, q) = (w[0], w[1]);
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut visible = true;
        for (den, num) in [
            (-dx, p.0 - x0),
            (dx, x1 - p.0),
            (-dy, p.1 - y0),
            (dy, y1 - p.1),
        ] {
            if den == 0.0 {
                if num < 0.0 {
                    visible = false;
                }
            } else {
                let r = num / den;
                if den < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if !visible || t0 > t1 {
            if !current.is_empty() {
                runs.push(std::mem::take(&mut current));
            }
            continue;
        }
        let a = (p.0 + t0 * dx, p.1 + t0 * dy);
        let b = (p.0 + t1 * dx, p.1 + t1 * dy);
        if current.last() != Some(&a) {
            if !current.is_empty() {
                runs.push(std::mem::take(&mut current));
            }
            current.push(a);
        }
        current.push(b);
        if t1 < 1.0 {
            runs.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        runs.push(current);
    }
    runs
}

/// A series' drawable runs in axis-linear coordinates: broken at points the axes cannot
/// show, then clipped to the plot box.
fn series_runs(s: &Series, xa: Axis, ya: Axis) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut run = Vec::new();
    for (&x, &y) in s.x.iter().zip(&s.y) {
        if xa.accepts(x) && ya.accepts(y) {
            run.push((xa.to_lin(x), ya.to_lin(y)));
        } else if !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    runs.push(run);
    runs.iter()
        .flat_map(|r| clip_runs(r, xa.lin_range(), ya.lin_range()))
        .collect()
}

/// The x and y axes of `fig`.
fn axes(fig: &Figure) -> Result<(Axis, Axis), PlotError> {
    let xa = match fig.x_range {
        Some((lo, hi)) => {
            let a = Axis {
                lo,
                hi,
                log: fig.log_x,
            };
            if !(a.accepts(lo) && a.accepts(hi) && lo < hi) {
                return Err(PlotError::BadRange {
                    lo,
                    hi,
                    log: fig.log_x,
                });
            }
            a
        }
        None => fit_axis(
            fig.series.iter().flat_map(|s| s.x.iter().copied()),
            fig.log_x,
        ),
    };
    // y fits the points whose x is shown, above the floor `y_decades` sets.
    let in_x = |x: f64| xa.accepts(x) && x >= xa.lo && x <= xa.hi;
    let ys: Vec<f64> = fig
        .series
        .iter()
        .flat_map(|s| {
            s.x.iter()
                .zip(&s.y)
                .filter(move |(x, _)| in_x(**x))
                .map(|(_, y)| *y)
        })
        .collect();
    let floor = match fig.y_decades {
        Some(d) if fig.log_y => {
            let top = ys
                .iter()
                .copied()
                .filter(|y| y.is_finite())
                .fold(0.0, f64::max);
            top * 10f64.powf(-d)
        }
        _ => f64::NEG_INFINITY,
    };
    Ok((
        xa,
        fit_axis(ys.into_iter().filter(|&y| y >= floor), fig.log_y),
    ))
}

/// Writes `fig` to `path` as a 960×600 SVG.
pub fn write_svg(fig: &Figure, path: &Path) -> Result<(), PlotError> {
    let mut svg = String::new();
    draw_svg(fig, path, &mut svg)?;
    // Whole or not at all (`output::atomic`).
    super::atomic::write_file(path, svg.as_bytes()).map_err(|e| PlotError::Draw {
        path: path.to_owned(),
        message: e.source.to_string(),
    })
}

/// Marker labels' font size (plotters' units) and the pitch of their rows [px].
const MARKER_FONT: f64 = 16.0;
const MARKER_ROW_PX: i32 = 18;
/// Clearance between two labels in one row [px].
const LABEL_GAP_PX: f64 = 6.0;
/// Legend font size, row pitch and the sample line's length [px].
const LEGEND_FONT: f64 = 17.0;
const LEGEND_ROW_PX: i32 = 24;
const LEGEND_SAMPLE_PX: i32 = 28;

/// Where a marker's label goes: its left edge [px] and its row (0 at the top).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelSpot {
    pub left: f64,
    pub row: usize,
}

/// Places labels of `width` beside markers at pixel `x` (each `(x, width)`) within
/// `lo..hi`: right of its marker, or left of it where the right side would cross `hi`;
/// in the first row where it clears every label already there by [`LABEL_GAP_PX`].
/// Markers are taken from left to right, so a crowd stacks downwards in order.
pub fn place_labels(labels: &[(f64, f64)], (lo, hi): (f64, f64)) -> Vec<LabelSpot> {
    let mut order: Vec<usize> = (0..labels.len()).collect();
    order.sort_by(|&a, &b| labels[a].0.total_cmp(&labels[b].0).then(a.cmp(&b)));
    let mut rows: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut spots = vec![LabelSpot { left: 0.0, row: 0 }; labels.len()];
    for i in order {
        let (x, w) = labels[i];
        let right_side = x + 4.0;
        let left = if right_side + w <= hi {
            right_side
        } else {
            (x - 4.0 - w).max(lo)
        };
        let span = (left - LABEL_GAP_PX, left + w + LABEL_GAP_PX);
        let free = |row: &Vec<(f64, f64)>| row.iter().all(|&(a, b)| span.1 <= a || b <= span.0);
        let row = match rows.iter().position(free) {
            Some(r) => r,
            None => {
                rows.push(Vec::new());
                rows.len() - 1
            }
        };
        rows[row].push((left, left + w));
        spots[i] = LabelSpot { left, row };
    }
    spots
}

/// Width of `text` in the embedded font at `size` [px] (the font is registered).
fn text_width(text: &str, size: f64) -> f64 {
    (FONT, size)
        .into_font()
        .box_size(text)
        .map_or(0.6 * size * text.chars().count() as f64, |(w, _)| w as f64)
}

/// Width of the legend column right of the plot: the longest label, its sample and
/// margins; none without series.
fn legend_width(fig: &Figure) -> u32 {
    let widest = fig
        .series
        .iter()
        .map(|s| text_width(&s.label, LEGEND_FONT))
        .fold(0.0, f64::max);
    if fig.series.is_empty() {
        0
    } else {
        (widest + (LEGEND_SAMPLE_PX + 28) as f64).ceil() as u32
    }
}

/// Draws `fig` as SVG into `svg`; `path` names the figure in errors. The legend sits in a
/// column right of the plot, so it covers no line; marker labels are placed in rows by
/// [`place_labels`], so none covers another.
fn draw_svg(fig: &Figure, path: &Path, svg: &mut String) -> Result<(), PlotError> {
    ensure_font()?;
    let (xa, ya) = axes(fig)?;
    let draw_err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.to_owned(),
        message: e.to_string(),
    };
    let root = SVGBackend::with_string(svg, (WIDTH_PX, HEIGHT_PX)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| draw_err(&e))?;
    let titled = root
        .titled(&fig.title, (FONT, 28))
        .map_err(|e| draw_err(&e))?;
    let legend_w = legend_width(fig).min(WIDTH_PX / 2);
    let (plot_area, _) = titled.split_horizontally(WIDTH_PX - legend_w);
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(16)
        .x_label_area_size(52)
        .y_label_area_size(80)
        .build_cartesian_2d(xa, ya)
        .map_err(|e| draw_err(&e))?;
    let fmt = |v: &f64| tick_label(*v);
    chart
        .configure_mesh()
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .x_labels(10)
        .y_labels(8)
        .x_label_formatter(&fmt)
        .y_label_formatter(&fmt)
        .label_style((FONT, 17))
        .axis_desc_style((FONT, 19))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(200, 200, 200))
        .draw()
        .map_err(|e| draw_err(&e))?;

    // The plot box in the root's pixels.
    let (px_x, px_y) = chart.plotting_area().get_pixel_range();
    let (y_top, y_bottom) = (ya.hi, ya.lo);
    let marker_style = ShapeStyle::from(&RGBColor(90, 90, 90)).stroke_width(1);
    let marker_font = (FONT, MARKER_FONT).into_font().color(&RGBColor(60, 60, 60));
    let shown: Vec<&Marker> = fig
        .markers
        .iter()
        .filter(|m| xa.accepts(m.x) && m.x >= xa.lo && m.x <= xa.hi)
        .collect();
    let spots = place_labels(
        &shown
            .iter()
            .map(|m| {
                (
                    chart.backend_coord(&(m.x, y_top)).0 as f64,
                    text_width(&m.label, MARKER_FONT),
                )
            })
            .collect::<Vec<_>>(),
        (px_x.start as f64, px_x.end as f64),
    );
    for (m, spot) in shown.iter().zip(&spots) {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(m.x, y_bottom), (m.x, y_top)],
                marker_style,
            )))
            .map_err(|e| draw_err(&e))?;
        root.draw(&Text::new(
            m.label.clone(),
            (
                spot.left.round() as i32,
                px_y.start + 4 + MARKER_ROW_PX * spot.row as i32,
            ),
            marker_font.clone(),
        ))
        .map_err(|e| draw_err(&e))?;
    }

    let legend_x = px_x.end + 24;
    let legend_font = (FONT, LEGEND_FONT)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (i, s) in fig.series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let style = ShapeStyle::from(&color).stroke_width(2);
        for run in series_runs(s, xa, ya) {
            let pts = run
                .iter()
                .map(|&(u, v)| (xa.value_of_lin(u), ya.value_of_lin(v)));
            chart
                .draw_series(LineSeries::new(pts, style))
                .map_err(|e| draw_err(&e))?;
        }
        if s.points {
            let inside = s.x.iter().zip(&s.y).filter(|&(&x, &y)| {
                xa.accepts(x)
                    && ya.accepts(y)
                    && (xa.lo..=xa.hi).contains(&x)
                    && (ya.lo..=ya.hi).contains(&y)
            });
            chart
                .draw_series(inside.map(|(&x, &y)| Circle::new((x, y), 4, color.filled())))
                .map_err(|e| draw_err(&e))?;
        }
        // The legend row: the line's sample (and dot), then the label.
        let y = px_y.start + 12 + LEGEND_ROW_PX * i as i32;
        root.draw(&PathElement::new(
            vec![(legend_x, y), (legend_x + LEGEND_SAMPLE_PX, y)],
            style,
        ))
        .map_err(|e| draw_err(&e))?;
        if s.points {
            root.draw(&Circle::new(
                (legend_x + LEGEND_SAMPLE_PX / 2, y),
                4,
                color.filled(),
            ))
            .map_err(|e| draw_err(&e))?;
        }
        root.draw(&Text::new(
            s.label.clone(),
            (legend_x + LEGEND_SAMPLE_PX + 8, y),
            legend_font.clone(),
        ))
        .map_err(|e| draw_err(&e))?;
    }
    root.present().map_err(|e| draw_err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(1e-5), "1e-5");
        assert_eq!(tick_label(2.5e-7), "2.5e-7");
        assert_eq!(tick_label(0.001), "0.001");
        assert_eq!(tick_label(0.30000000000000004), "0.3");
        assert_eq!(tick_label(100.0), "100");
        assert_eq!(tick_label(1e6), "1e6");
        assert_eq!(tick_label(0.0), "0");
    }

    #[test]
    fn log_ticks_are_exact_decades() {
        let a = Axis {
            lo: 3e-6,
            hi: 0.2,
            log: true,
        };
        assert_eq!(a.ticks(10, false), vec![1e-5, 1e-4, 1e-3, 1e-2, 1e-1]);
        // Within one decade: 1-2-5 steps.
        let b = Axis {
            lo: 1.5,
            hi: 30.0,
            log: true,
        };
        assert_eq!(b.ticks(10, false), vec![2.0, 5.0, 10.0, 20.0]);
        let c = Axis {
            lo: -0.1,
            hi: 1.05,
            log: false,
        };
        assert_eq!(c.ticks(8, false), vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
    }

    #[test]
    fn non_positive_points_break_a_log_line() {
        let s = Series {
            label: "s".into(),
            x: vec![1.0, 2.0, 3.0, 4.0, 5.0],
            y: vec![1.0, 2.0, 0.0, 4.0, 5.0],
            points: false,
        };
        let ax = Axis {
            lo: 0.5,
            hi: 10.0,
            log: true,
        };
        assert_eq!(series_runs(&s, ax, ax).len(), 2);
    }

    /// Two labels 10 px apart share no row; one that clears them goes back to the top
    /// row; one that would cross the right edge goes left of its marker.
    #[test]
    fn labels_stack_only_where_they_would_touch() {
        let spots = place_labels(
            &[(100.0, 60.0), (110.0, 60.0), (300.0, 60.0), (890.0, 60.0)],
            (80.0, 900.0),
        );
        assert_eq!((spots[0].row, spots[1].row, spots[2].row), (0, 1, 0));
        assert_eq!(spots[0].left, 104.0);
        assert_eq!(spots[3].left, 890.0 - 4.0 - 60.0);
        // No two spots in a row overlap, gaps included.
        for (i, a) in spots.iter().enumerate() {
            for b in &spots[i + 1..] {
                assert!(a.row != b.row || (a.left - b.left).abs() >= 60.0 + LABEL_GAP_PX);
            }
        }
    }

    #[test]
    fn clipping_cuts_at_the_box() {
        let runs = clip_runs(
            &[(-1.0, 0.5), (1.0, 0.5), (3.0, 0.5)],
            (0.0, 2.0),
            (0.0, 1.0),
        );
        assert_eq!(runs, vec![vec![(0.0, 0.5), (1.0, 0.5), (2.0, 0.5)]]);
    }

    fn temp_dir(tag: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "trackdyn-plot-{tag}-{}-{}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap_or_default()
                .as_nanos()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn linear_empty_and_invalid_figures() {
        let dir = temp_dir("lin");
        // No series at all: axes only, no legend, still an SVG.
        let empty = Figure {
            title: "nothing".into(),
            ..Figure::default()
        };
        write_svg(&empty, &dir.join("empty.svg")).unwrap();
        // Linear axes with negative values and a NaN gap.
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.05).collect();
        let mut y: Vec<f64> = t
            .iter()
            .map(|t| (3.0 * t).sin() * (-0.2 * t).exp())
            .collect();
        y[50] = f64::NAN;
        let fig = Figure {
            title: "hull pitch".into(),
            x_label: "time [s]".into(),
            y_label: "pitch [rad]".into(),
            series: vec![Series {
                label: "pitch".into(),
                x: t,
                y,
                points: true,
            }],
            markers: vec![Marker {
                x: 4.0,
                label: "bump".into(),
            }],
            ..Figure::default()
        };
        let path = dir.join("lin.svg");
        write_svg(&fig, &path).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.contains("hull pitch") && svg.contains("bump") && svg.contains("\n-0.4\n"));
        let bad = Figure {
            log_x: true,
            x_range: Some((0.0, 10.0)),
            ..fig
        };
        assert!(matches!(
            write_svg(&bad, &dir.join("bad.svg")),
            Err(PlotError::BadRange { .. })
        ));
        if std::env::var_os("TRACKDYN_KEEP_PLOT").is_none() {
            let _ = std::fs::remove_dir_all(&dir);
        }
    }

    #[test]
    fn writes_a_log_log_psd_with_legend_and_markers() {
        let dir = temp_dir("psd");
        let path = dir.join("psd.svg");
        let f: Vec<f64> = (0..400).map(|i| i as f64 * 0.25).collect();
        // A resonance at 2 Hz on a falling background; DC (f = 0) must be skipped.
        let psd = |f0: f64, scale: f64| -> Vec<f64> {
            f.iter()
                .map(|&x| scale * 1e-3 / (1.0 + x * x) / ((1.0 - (x / f0).powi(2)).powi(2) + 0.04))
                .collect()
        };
        let fig = Figure {
            title: "Hull vertical acceleration PSD".into(),
            x_label: "frequency [Hz]".into(),
            y_label: "PSD [(m/s²)²/Hz]".into(),
            log_x: true,
            log_y: true,
            series: vec![
                Series {
                    label: "front seat".into(),
                    x: f.clone(),
                    y: psd(2.0, 1.0),
                    points: false,
                },
                Series {
                    label: "rear seat".into(),
                    x: f.clone(),
                    y: psd(3.1, 0.3),
                    points: false,
                },
                Series {
                    label: "empty".into(),
                    x: vec![],
                    y: vec![],
                    points: false,
                },
            ],
            markers: vec![
                Marker {
                    x: 2.0,
                    label: "bounce 2.0 Hz".into(),
                },
                Marker {
                    x: 3.1,
                    label: "pitch 3.1 Hz".into(),
                },
            ],
            x_range: Some((0.1, 100.0)),
            y_decades: None,
        };
        write_svg(&fig, &path).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        for text in [
            "Hull vertical acceleration PSD",
            "front seat",
            "rear seat",
            "bounce 2.0 Hz",
            "pitch 3.1 Hz",
            "frequency [Hz]",
            "\n10\n",
            "\n1e-6\n",
        ] {
            assert!(svg.contains(text), "missing {text}");
        }
        assert!(!svg.contains("9.99"), "unreadable tick label");
        if std::env::var_os("TRACKDYN_KEEP_PLOT").is_none() {
            let _ = std::fs::remove_dir_all(&dir);
        } else {
            eprintln!("kept {}", path.display());
        }
    }
}
