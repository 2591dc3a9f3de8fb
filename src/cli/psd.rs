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
    /// Where the log is damaged: the PSD is of what comes before. Absent for an intact log.
    #[serde(skip_serializing_if = "Option::is_none")]
    damaged: Option<trackdyn::output::log_stream::Damage>,
}

#[allow(clippy::too_many_arguments)] // the command's options, one each
pub(super) fn psd(
    path: &Path,
    topic: &str,
    field: &str,
    window_s: f64,
    overlap: f64,
    from: Option<f64>,
    format: Format,
    strict: bool,
) -> Result<()> {
    use trackdyn::signal::{self, WelchOptions};
    let log = trackdyn::output::log_read::Log::open(path)?;
    let computed = || -> Result<(PsdReport, usize)> {
        let mut series = log.series(topic, field)?;
        if let Some(t) = from {
            series = series.from(t);
        }
        let series = series.uniform();
        let n = series.values.len();
        if n < 4 {
            let few = "too few for a PSD (4 at least)";
            return Err(match from {
                Some(t) => usage(
                    "--from",
                    format!("only {n} samples from t = {t} s on: {few}"),
                ),
                None => InputError::invalid(
                    path,
                    format!("{topic} {field}"),
                    format!("the log has only {n} samples: {few}"),
                ),
            }
            .into());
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
            damaged: log.damage().cloned(),
        };
        Ok((report, n))
    };
    // The log is read first, then its damage is known: on a damaged log an error from it
    // says where the log stopped.
    let computed = computed();
    let (report, n) = check_damage(path, log.damage(), strict, computed)?;
    if format == Format::Json {
        print_json(&report)?;
        return partial(path, log.damage());
    }
    outln!(
        "{} {} {}: {} samples at {:.1} Hz, t = {:.3} … {:.3} s; Welch {:.2} s segments, {:.0} % overlap (Hann, constant detrend)",
        report.log,
        topic,
        field,
        n,
        report.sample_rate_hz,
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
    partial(path, log.damage())
}
