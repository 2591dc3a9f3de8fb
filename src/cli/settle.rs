//! `trackdyn settle`: the static equilibrium and its report.

use super::*;
use trackdyn::input::InputError;
use trackdyn::output::Table;
use trackdyn::scenario::settle::SettleReport;
use trackdyn::scenario::study::starting_state;

pub(super) fn settle_summary(r: &SettleReport) -> String {
    let steps = if r.dt_max > r.dt {
        format!("{} steps of {:.3e} … {:.3e} s", r.steps, r.dt, r.dt_max)
    } else {
        format!("{} steps of {:.3e} s", r.steps, r.dt)
    };
    let newton = r.newton.map_or(String::new(), |n| {
        format!(
            ", then {} Newton corrections ({:.2e} → {:.2e} of the weight)",
            n.iterations,
            n.residual_start_n / r.total_weight_n,
            n.residual_end_n / r.total_weight_n
        )
    });
    let dynamics = r.dynamics.as_ref().map_or(String::new(), |d| {
        format!(
            ", then {:.2} s of free dynamics ({} steps; fastest at the end {} at {:.2e} m/s)",
            d.duration_s, d.steps, d.max_speed_body, d.max_speed_mps
        )
    });
    let target = r.target_tension.map_or(String::new(), |m| {
        format!(
            "; tensioner force {:.1} N for span 1 at {:.1} N (target {:.1} N, {} settles)",
            m.force_n, m.tension_n, m.target_n, m.settles
        )
    });
    format!(
        "settled in {:.2} s ({steps}{newton}{dynamics}{target}): residual {:.2e} of the weight (on {}), ground force {:.1} N of {:.1} N weight",
        r.t_settle, r.residual, r.residual_body, r.ground_force_n, r.total_weight_n
    )
}

pub(super) fn settle(path: &Path, args: &ScenarioArgs, format: Format) -> Result<()> {
    let scenario = load_scenario(path, args)?;
    let started = std::time::Instant::now();
    let scenario = super::progress::with_bar(args.quiet, &scenario.name, || {
        trackdyn::scenario::target::resolve(&scenario)
    })?;
    let p = scenario.prepare()?;
    if p.vehicle.is_none() {
        return Err(InputError::invalid(
            path,
            "rig",
            "settle needs a Vehicle rig (a StraightChain starts at its exact equilibrium)",
        )
        .into());
    }
    let (_, report) =
        super::progress::with_bar(args.quiet, &scenario.name, || starting_state(&scenario, &p))?;
    let report = report.expect("a vehicle settles");
    eprintln!(
        "{} in {:.2} s wall",
        settle_summary(&report),
        started.elapsed().as_secs_f64()
    );
    let converged = || {
        if report.converged {
            Ok(())
        } else {
            Err(anyhow::anyhow!(
                "the settle did not converge: residual {:.3e} of the weight (on {}) after {:.3} s, above the tolerance {:.1e} (settle.residual_tolerance); lengthen settle.duration_s",
                report.residual,
                report.residual_body,
                report.t_settle,
                report.residual_tolerance
            ))
        }
    };
    if format == Format::Json {
        print_json(&report)?;
        return converged();
    }
    outln!("{}: static equilibrium\n", report.scenario);
    outln!(
        "weight {:.1} N, ground force {:.1} N ({:+.3} %), residual {:.2e}",
        report.total_weight_n,
        report.ground_force_n,
        100.0 * (report.ground_force_n / report.total_weight_n - 1.0),
        report.residual
    );
    outln!(
        "hull: z {:.4} m, pitch {:.5} rad; tensioner {:.1} N\n",
        report.hull.z_m,
        report.hull.pitch_rad,
        report.tensioner_force_n
    );
    let mut w = Table::new(["side", "wheel", "load [N]", "arm angle [deg]"]);
    for x in &report.wheels {
        w.row([
            x.side.clone(),
            x.name.clone(),
            format!("{:.1}", x.normal_force_n),
            format!("{:.3}", x.arm_angle_rad.to_degrees()),
        ]);
    }
    outln!("{w}");
    let mut t = Table::new([
        "span",
        "from",
        "to",
        "shoes",
        "length [m]",
        "tension [N]",
        "min [N]",
        "max [N]",
    ]);
    for s in &report.spans {
        t.row([
            s.span.index.to_string(),
            s.span.from.clone(),
            s.span.to.clone(),
            s.span.shoes.to_string(),
            format!("{:.4}", s.span.length_m),
            format!("{:.1}", s.span.tension_n),
            format!("{:.1}", s.tension_min_n),
            format!("{:.1}", s.tension_max_n),
        ]);
    }
    outln!("{t}");
    let l = &report.lower_run;
    outln!(
        "lower run ({} links below the sprocket–idler line): tension {:.1} N mean, {:.1} … {:.1} N\n",
        l.links,
        l.tension_mean_n,
        l.tension_min_n,
        l.tension_max_n
    );
    let mut i = Table::new([
        "side",
        "tensioner",
        "travel [mm]",
        "from wrap [mm]",
        "tensioner [N]",
        "upper run [N]",
        "lower run [N]",
        "track pull [N]",
        "error [%]",
    ]);
    for b in &report.idlers {
        i.row([
            b.side.clone(),
            b.tensioner_kind.to_string(),
            format!("{:.2}", 1e3 * b.travel_m),
            format!("{:+.2}", 1e3 * (b.travel_m - b.wrap_travel_m)),
            format!("{:.1}", b.tensioner_force_n),
            format!("{:.1}", b.upper_run_tension_n),
            format!("{:.1}", b.lower_run_tension_n),
            format!("{:.1}", b.track_pull_n),
            format!("{:.3}", 100.0 * b.relative_error),
        ]);
    }
    out!("{i}");
    converged()
}
