//! `trackdyn ride-report`: the ride analysis of a run's log.

use super::*;
use trackdyn::output::Table;

pub(super) fn ride_report(
    path: &Path,
    plot: Option<&Path>,
    window_s: f64,
    overlap: f64,
    format: Format,
    strict: bool,
) -> Result<()> {
    use trackdyn::output::ride_report;
    if !(window_s.is_finite() && window_s > 0.0 && (0.0..1.0).contains(&overlap)) {
        return Err(usage(
            "--window/--overlap",
            format!(
                "need a positive window and an overlap in [0, 1), got {window_s} s and {overlap}"
            ),
        )
        .into());
    }
    let log = trackdyn::output::log_read::Log::open(path)?;
    let r = ride_report::ride_report(&log, window_s, overlap);
    let r = check_damage(path, log.damage(), strict, r)?;
    if let Some(dir) = plot {
        for file in ride_report::write_plots(&r, dir)? {
            eprintln!("wrote {}", file.display());
        }
    }
    if format == Format::Json {
        print_json(&r)?;
        return partial(path, log.damage());
    }
    outln!(
        "{} (`{}`): ride analysed over t = {:.2} … {:.2} s at {:.3} m/s mean, {:.0} Hz samples",
        r.log,
        r.scenario,
        r.from_s,
        r.to_s,
        r.mean_speed_mps,
        r.sample_rate_hz
    );
    outln!(
        "CG vertical acceleration: RMS {:.4} m/s² (time), {:.4} m/s² (∫PSD, {:.1} s segments)",
        r.accel_z_rms,
        r.accel_z_rms_psd,
        r.psd_segment_s
    );
    match &r.accel_z_weighted_wk {
        Some(w) => outln!(
            "ISO 2631-1 Wk: a_w {:.4} m/s², crest factor {:.2}, MTVV {:.4} m/s², VDV {:.4} m/s^1.75",
            w.rms,
            w.crest_factor,
            w.mtvv,
            w.vdv
        ),
        None => outln!("ISO 2631-1 Wk: not computed (the signal rate is below 250 Hz)"),
    }
    if let Some(f) = r.meshing_hz {
        outln!("tooth meshing at the mean sprocket speed: {f:.3} Hz");
    }
    let mut t = Table::new(["PSD peak", "freq [Hz]", "PSD [(m/s²)²/Hz]"]);
    for (i, p) in r.psd_peaks.iter().enumerate() {
        t.row([
            format!("{}", i + 1),
            format!("{:.3}", p.freq_hz),
            format!("{:.4e}", p.density),
        ]);
    }
    out!("\n{t}");
    if !r.modal.is_empty() {
        let frf = r.frf.as_ref().map(|h| trackdyn::signal::Spectrum {
            freq_hz: h.freq_hz.clone(),
            density: h.value.clone(),
        });
        let mut t = Table::new([
            "t [s]",
            "mode",
            "#",
            "freq [Hz]",
            "zeta [%]",
            "|H| there [(m/s²)/m]",
            "classified there",
        ]);
        for m in &r.modal {
            let gain = frf
                .as_ref()
                .and_then(|h| h.interpolate_at(m.freq_hz))
                .map_or("-".into(), |g| format!("{g:.3}"));
            t.row([
                format!("{:.1}", m.t),
                m.label.clone(),
                m.mode_index.to_string(),
                format!("{:.3}", m.freq_hz),
                format!("{:.3}", 100.0 * m.damping_ratio),
                gain,
                m.class.replace('_', " "),
            ]);
        }
        out!("\n{t}");
        if r.modal.iter().any(|m| m.track_id.is_some()) {
            outln!(
                "(span harmonics found by the tracks `modal` follows: the upper run's motion by \
                 MAC from instant to instant)"
            );
        } else {
            outln!(
                "(span harmonics matched by their labels at each instant: the log carries no \
                 mode tracks)"
            );
        }
    }
    for m in &r.modal_missing {
        outln!("absent at t = {:.1} s: {}: {}", m.t, m.label, m.reason);
    }
    if r.frf.is_none() {
        outln!("\nno road profile in the log: no road PSD or FRF");
    }
    partial(path, log.damage())
}
