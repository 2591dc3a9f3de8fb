//! The sweep's SVG figures: each family's tracked modes against the first parameter, the
//! ride metrics, and the cases' acceleration PSDs over each other.

use super::SweepReport;
use crate::modal::ModeClass;
use crate::modal::track::Track;
use crate::output::plot::{Figure, Series};
use crate::output::ride_report::ride_report;
use crate::scenario::overrides::SetValue;
use std::path::PathBuf;

impl SweepReport {
    /// The x values of the plots: the first parameter's numbers (scaled), else the case
    /// numbers; and its axis label.
    fn x_axis(&self) -> (Vec<f64>, String) {
        let p = &self.sweep.parameters[0];
        let scale = p.plot_scale.unwrap_or(1.0);
        let x: Option<Vec<f64>> = self
            .cases
            .iter()
            .map(|c| match &c.values[&p.path] {
                SetValue::Int(i) => Some(*i as f64 * scale),
                SetValue::Float(f) => Some(f * scale),
                _ => None,
            })
            .collect();
        match x {
            Some(x) => (x, p.label.clone().unwrap_or_else(|| p.path.clone())),
            None => (
                (0..self.cases.len()).map(|i| i as f64).collect(),
                "case".into(),
            ),
        }
    }

    /// The mode-frequency figures, one per family (and span), named by their file.
    pub fn mode_figures(&self) -> Vec<(String, Figure)> {
        let (x, x_label) = self.x_axis();
        let mut families: Vec<(String, String, Vec<&Track>)> = Vec::new();
        for t in &self.tracks {
            let (file, title) = match (t.class, t.span) {
                (ModeClass::VerticalBending, Some(s)) => (
                    format!("modes_vertical_s{s}"),
                    format!("Span {s}, vertical bending"),
                ),
                (c, _) => (
                    format!("modes_{}", c.label().replace(' ', "_")),
                    capital(c.label()),
                ),
            };
            match families.iter_mut().find(|f| f.0 == file) {
                Some(f) => f.2.push(t),
                None => families.push((file, title, vec![t])),
            }
        }
        families
            .into_iter()
            .map(|(file, title, tracks)| {
                let series = tracks
                    .iter()
                    .map(|t| Series {
                        label: t
                            .harmonic
                            .map_or(t.track_id.clone(), |h| format!("harmonic {h}")),
                        x: x.clone(),
                        y: t.points
                            .iter()
                            .map(|p| p.as_ref().map_or(f64::NAN, |p| p.freq_hz))
                            .collect(),
                        points: true,
                    })
                    .collect();
                let fig = Figure {
                    title: format!("{title}: frequency against {}", short(&x_label)),
                    x_label: x_label.clone(),
                    y_label: "frequency [Hz]".into(),
                    series,
                    ..Figure::default()
                };
                (file, fig)
            })
            .collect()
    }

    /// RMS and Wk-weighted RMS of the hull's vertical acceleration against the parameter.
    pub fn ride_figure(&self) -> Option<Figure> {
        if !self.has_rides() {
            return None;
        }
        let (x, x_label) = self.x_axis();
        let series = [
            ("RMS", "accel_z_rms"),
            ("Wk-weighted RMS (ISO 2631-1)", "accel_z_rms_weighted_wk"),
        ]
        .into_iter()
        .map(|(label, key)| Series {
            label: label.into(),
            x: x.clone(),
            y: self
                .cases
                .iter()
                .map(|c| self.ride(c, key).unwrap_or(f64::NAN))
                .collect(),
            points: true,
        })
        .collect();
        Some(Figure {
            title: format!("Hull vertical acceleration against {}", short(&x_label)),
            x_label,
            y_label: "acceleration RMS [m/s²]".into(),
            series,
            ..Figure::default()
        })
    }

    /// Every case's acceleration PSD over each other, from the cases' logs in `dirs`.
    pub fn psd_figure(&self, dirs: &[PathBuf]) -> Option<Figure> {
        if !self.has_rides() {
            return None;
        }
        let series = self
            .cases
            .iter()
            .filter_map(|c| {
                let log = dirs
                    .iter()
                    .map(|d| d.join(format!("{}.mcap", c.name)))
                    .find(|p| p.exists())?;
                let log = crate::output::log_read::Log::open(&log).ok()?;
                // The study's 10 s segments (90 % overlap), shorter on a short ride.
                let steady_s = self.ride(c, "duration_s")?;
                let r = ride_report(&log, (0.25 * steady_s).min(10.0), 0.9).ok()?;
                Some(Series {
                    label: c.name.clone(),
                    x: r.accel_z_psd.freq_hz,
                    y: r.accel_z_psd.value,
                    points: false,
                })
            })
            .collect();
        Some(Figure {
            title: "Hull vertical acceleration PSD per case".into(),
            x_label: "frequency [Hz]".into(),
            y_label: "PSD [(m/s²)²/Hz]".into(),
            log_x: true,
            log_y: true,
            series,
            y_decades: Some(crate::output::plot::SPECTRUM_DECADES),
            ..Figure::default()
        })
    }
}

fn capital(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map_or(String::new(), |f| f.to_uppercase().chain(c).collect())
}

/// An axis label without its unit, for a title.
fn short(label: &str) -> &str {
    label.split(" [").next().unwrap_or(label).trim()
}
