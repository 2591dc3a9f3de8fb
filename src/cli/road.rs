//! `trackdyn road`: a road's profiles, PSD and ISO 8608 class.

use super::*;
use trackdyn::output::Table;
use trackdyn::road::Road;
use trackdyn::road::spectrum::RoadSummary;

/// Writes both track profiles over the road's extent at its spacing as CSV.
pub(super) fn export_profile(road: &Road, path: &Path) -> Result<()> {
    use std::io::Write;
    let (a, b) = road.extent_m();
    let p = road.profile(a, b, road.spacing_m());
    // Streamed to the partial name, renamed once complete (`output::atomic`).
    let partial = trackdyn::output::atomic::partial_path(path);
    let named = |e: std::io::Error| anyhow::anyhow!("{}: cannot write: {e}", path.display());
    let mut out = std::io::BufWriter::new(std::fs::File::create(&partial).map_err(named)?);
    let mut done = trackdyn::output::atomic::Pending::default();
    done.add_written(path);
    writeln!(out, "x_m,z_left_m,z_right_m").map_err(named)?;
    for i in 0..p.x_m.len() {
        // Shortest round-trip formatting: read back, the numbers are the same bits.
        writeln!(out, "{},{},{}", p.x_m[i], p.z_left_m[i], p.z_right_m[i]).map_err(named)?;
    }
    out.into_inner()
        .map_err(|e| named(e.into_error()))?
        .sync_all()
        .map_err(named)?;
    done.commit()?;
    eprintln!(
        "exported {} rows ({} to {} m every {} m) to {}",
        p.x_m.len(),
        a,
        b,
        road.spacing_m(),
        path.display()
    );
    Ok(())
}

pub(super) fn road_summary(
    path: &Path,
    export: Option<&Path>,
    plot: Option<&Path>,
    format: Format,
) -> Result<()> {
    let started = std::time::Instant::now();
    let road = Road::load(path)?;
    eprintln!(
        "{}: built in {:.1} ms",
        road.name(),
        started.elapsed().as_secs_f64() * 1e3
    );
    if let Some(out) = export {
        export_profile(&road, out)?;
    }
    let s = trackdyn::road::spectrum::summarize(&road)?;
    if let Some(out) = plot {
        trackdyn::output::plot::write_svg(&trackdyn::road::spectrum::psd_figure(&s), out)?;
        eprintln!("wrote the PSD plot to {}", out.display());
    }
    match format {
        Format::Json => print_json(&s),
        Format::Table => {
            out!("{}", road_table(&s));
            Ok(())
        }
    }
}

pub(super) fn opt_e(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.4e}"))
}

pub(super) fn road_table(s: &RoadSummary) -> String {
    let mut out = format!(
        "{}: {} road, {:.2} m; analysed {:.2}–{:.2} m every {} m\n",
        s.name, s.kind, s.length_m, s.analysed_from_m, s.analysed_to_m, s.spacing_m
    );
    out += &format!(
        "Welch: {:.2} m segments ({} averages), {:.0} % overlap, {} window, {} detrend\n",
        s.welch.segment_m,
        s.welch.averages,
        100.0 * s.welch.overlap,
        s.welch.window,
        s.welch.detrend
    );
    out += &format!(
        "RMS height (about the least-squares line): left {:.4} m, right {:.4} m\n\n",
        s.rms_m.left, s.rms_m.right
    );
    let class = |c: Option<trackdyn::road::iso8608::Class>| c.map_or("-", |c| c.letter());
    out += &format!(
        "ISO 8608 class {} (fit over {:.3}–{:.3} cycles/m): Gd(n0) = {} m^3 with w = 2; free fit w = {}, Gd(n0) = {} m^3\n",
        class(s.class),
        s.fit_band_cpm.0,
        s.fit_band_cpm.1,
        opt_e(s.gd_n0_m3),
        s.waviness.map_or("-".into(), |w| format!("{w:.3}")),
        opt_e(s.gd_n0_free_w_m3)
    );
    if let Some(t) = &s.target {
        out += &format!(
            "target: class {}, Gd(n0) = {:.4e} m^3, w = {}, band {}–{} cycles/m\n",
            t.class.letter(),
            t.gd_n0_m3,
            t.waviness,
            t.band_cpm.0,
            t.band_cpm.1
        );
    }
    let mut t = Table::new([
        "octave [cycles/m]",
        "left [m^3]",
        "right [m^3]",
        "target [m^3]",
        "left - target [dB]",
        "right - target [dB]",
    ]);
    for o in &s.octaves {
        let db = |v: f64| {
            o.target_m3
                .map_or("-".into(), |g| format!("{:+.2}", 10.0 * (v / g).log10()))
        };
        t.row([
            format!("{}", o.centre_cpm),
            format!("{:.4e}", o.left_m3),
            format!("{:.4e}", o.right_m3),
            opt_e(o.target_m3),
            db(o.left_m3),
            db(o.right_m3),
        ]);
    }
    out += &format!("\n{t}");
    out
}
