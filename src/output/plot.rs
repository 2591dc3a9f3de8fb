//! SVG line plots for reports: spectra on log axes, time histories on linear ones, with
//! vertical markers (modal frequencies, wheel-passing rates) and a legend.
//!
//! Built on plotters' SVG backend with an embedded font (DejaVu Sans, license in
//! `DejaVuSans.LICENSE`) used only to measure text for layout, so no fontconfig or
//! freetype is needed; the SVG names `sans-serif` and viewers render it.
//! The axes are our own [`Axis`] coordinate: one type for linear and log scales, with
//! ticks at decades (or 1-2-5 steps) labelled readably, which plotters' log scale does
//! not do by default.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontStyle, register_font};
use std::path::Path;
use std::sync::OnceLock;

mod axis;
mod labels;

use axis::fit_axis;
pub use axis::{Axis, tick_label};
pub use labels::{LabelSpot, place_labels};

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
/// Legend font size, row pitch and the sample line's length [px].
const LEGEND_FONT: f64 = 17.0;
const LEGEND_ROW_PX: i32 = 24;
const LEGEND_SAMPLE_PX: i32 = 28;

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
