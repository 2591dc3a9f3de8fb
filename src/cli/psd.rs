//! `trackdyn psd`: the Welch PSD of a logged signal.

use super::*;
use trackdyn::output::Table;

/// `psd` in JSON.
#[derive(serde::Serialize)]
struct PsdReport {
    log: String,
    topic: String,
    field: String,
    from_s: f64,
    to_s: f64,
    sample_rate_hz: f64,
    segment_s: f64,
    overlap: f64,
    mean: f64,
    rms: f64,
    rms_psd: f64,
    peaks: Vec<trackdyn::signal::welch::Peak>,
    freq_hz: Vec<f64>,
    density: Vec<f64>,
}

pub(super) fn psd(
    path: &Path,
    topic: &str,
    field: &str,
    window_s: f64,
    overlap: f64,
    from: Option<f64>,
    format: Format,
) -> Result<()> {
    use trackdyn::signal::{self, WelchOptions};
    let log = trackdyn::output::log_read::Log::open(path)?;
    let mut series = log.series(topic, field)?;
    if let Some(t) = from {
        series = series.from(t);
    }
    let n = series.values.len();
    if n < 4 {
        return Err(usage("--from", format!("only {n} samples to analyse")).into());
    }
    let fs = series.rate_hz();
    let opts = WelchOptions::from_seconds(window_s, overlap, fs)
        .map_err(|e| usage("--window/--overlap", e.to_string()))?;
    let mean = signal::mean(&series.values)?;
    let centred: Vec<f64> = series.values.iter().map(|v| v - mean).collect();
    let spectrum = signal::welch(&centred, fs, &opts)?;
    let report = PsdReport {
        log: path.display().to_string(),
        topic: topic.into(),
        field: field.into(),
        from_s: series.t_s[0],
        to_s: series.t_s[n - 1],
        sample_rate_hz: fs,
        segment_s: opts.segment_len.min(n) as f64 / fs,
        overlap,
        mean,
        rms: signal::rms(&centred)?,
        rms_psd: spectrum.rms(),
        peaks: spectrum.peaks(0.0, 8),
        freq_hz: spectrum.freq_hz,
        density: spectrum.density,
    };
    if format == Format::Json {
        return print_json(&report);
    }
    outln!(
        "{} {} {}: {} samples at {:.1} Hz, t = {:.3} … {:.3} s; Welch {:.2} s segments, {:.0} % overlap (Hann, constant detrend)",
        report.log,
        topic,
        field,
        n,
        fs,
        report.from_s,
        report.to_s,
        report.segment_s,
        100.0 * overlap
    );
    outln!(
        "mean {:.6e}, RMS {:.6e} (time) / {:.6e} (∫PSD)\n",
        report.mean,
        report.rms,
        report.rms_psd
    );
    let mut t = Table::new(["peak", "freq [Hz]", "PSD [unit²/Hz]"]);
    for (i, p) in report.peaks.iter().enumerate() {
        t.row([
            format!("{}", i + 1),
            format!("{:.4}", p.freq_hz),
            format!("{:.4e}", p.density),
        ]);
    }
    out!("{t}");
    Ok(())
}
