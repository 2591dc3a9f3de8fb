//! The analytic chain models reproduce the reference study's printed tables from parameters.
//!
//! Invariant: every analytic frequency the study prints (Tables 2.7–2.11, 2.13, 2.15) is
//! recomputed by `trackdyn::analytic` from the study's inputs (and, where the thesis does not
//! state an input, the interpretation that reproduces it) to its printed two decimals:
//! `|computed − printed| ≤ 0.01 Hz` or a relative error of at most 0.2 %. A wrong formula,
//! unit conversion, sign in the stiffness matrix or boundary condition moves at least one
//! value far outside that band.
//!
//! The data are a trimmed copy of the project's thesis reference (see the `source` note of
//! `tests/data/thesis_analytic.json`). No printed result is used as an input, except the
//! string tensions of Tables 2.6 and 2.8 (the study's inputs for its string model) and the
//! beam rigidity EJ, which is backed out of Table 2.13 because the study's own derivation
//! does not reproduce it.

use std::f64::consts::PI;

use serde::Deserialize;
use trackdyn::analytic::{
    DiscreteChain, LumpedSupport, beam_hz, string_hz, torsion_chain_hz, torsion_shaft_hz,
};

const ABS_TOL_HZ: f64 = 0.01;
const REL_TOL: f64 = 2e-3;

// ---- the reference data (trimmed copy of the thesis reference) -----------------------

#[derive(Deserialize)]
struct Reference {
    inputs: Inputs,
    analytic: Analytic,
    reproduced_interpretations: Interpretations,
}

#[derive(Deserialize)]
struct Inputs {
    #[serde(rename = "table_2.2")]
    table_2_2: SegmentTable,
    track_pad_properties: PadProperties,
}

#[derive(Deserialize)]
struct SegmentTable {
    rows: Spans<Segment>,
}

#[derive(Deserialize)]
struct Spans<T> {
    #[serde(alias = "string_1")]
    segment_1: T,
    #[serde(alias = "string_2")]
    segment_2: T,
}

impl<T> Spans<T> {
    fn both(&self) -> [&T; 2] {
        [&self.segment_1, &self.segment_2]
    }
}

#[derive(Deserialize)]
struct Segment {
    n_pads: usize,
    #[serde(rename = "length")]
    length_mm: f64,
    #[serde(rename = "segment_mass")]
    segment_mass_kg: f64,
}

/// Printed pad properties in the part frame (x longitudinal, y vertical, z lateral).
#[derive(Deserialize)]
struct PadProperties {
    mass: Value,
    #[serde(rename = "inertia")]
    inertia_kg_mm2: Inertia,
    #[serde(rename = "translational_stiffness")]
    k_trans_n_per_mm: TransStiffness,
    #[serde(rename = "rotational_stiffness")]
    k_rot_nmm_per_deg: RotStiffness,
    #[serde(rename = "pad_length")]
    pad_length_mm: Value,
}

#[derive(Deserialize)]
struct Value {
    value: f64,
}

#[derive(Deserialize)]
#[serde(rename_all = "PascalCase")]
struct Inertia {
    izz: f64,
}

#[derive(Deserialize)]
struct TransStiffness {
    ky: f64,
    kz: f64,
}

#[derive(Deserialize)]
struct RotStiffness {
    krx: f64,
    kry: f64,
    krz: f64,
}

#[derive(Deserialize)]
struct Analytic {
    #[serde(rename = "table_2.6")]
    table_2_6: Spans<Vec<f64>>,
    #[serde(rename = "table_2.7")]
    table_2_7: Spans<StringSpan>,
    #[serde(rename = "table_2.8")]
    table_2_8: Spans<StringSpan>,
    #[serde(rename = "table_2.9")]
    table_2_9: SegmentSummary,
    #[serde(rename = "table_2.10")]
    table_2_10: SegmentSummary,
    #[serde(rename = "table_2.11")]
    table_2_11: Frequencies,
    #[serde(rename = "table_2.13")]
    table_2_13: Frequencies,
    #[serde(rename = "table_2.15")]
    table_2_15: LateralSummary,
}

/// One string span: a row of harmonics per tension (lengths come from Table 2.2).
#[derive(Deserialize)]
struct StringSpan {
    #[serde(default, rename = "tension_string_ATV")]
    tension_atv_n: Vec<f64>,
    f: Vec<Vec<f64>>,
}

#[derive(Deserialize)]
struct SegmentSummary {
    continuous_1: Vec<f64>,
    continuous_2: Vec<f64>,
    discrete: Vec<f64>,
}

#[derive(Deserialize)]
struct Frequencies {
    f: Vec<f64>,
}

#[derive(Deserialize)]
struct LateralSummary {
    euler_bernoulli: Vec<f64>,
    discrete: Vec<f64>,
}

#[derive(Deserialize)]
struct Interpretations {
    discrete_vertical: VerticalInterpretation,
    torsion: TorsionInterpretation,
    euler_bernoulli: BeamInterpretation,
    discrete_lateral: LateralInterpretation,
}

#[derive(Deserialize)]
struct VerticalInterpretation {
    #[serde(rename = "I_kg_m2")]
    inertia_kg_m2: f64,
    #[serde(rename = "T_N")]
    tension_n: Spans<f64>,
}

#[derive(Deserialize)]
struct TorsionInterpretation {
    #[serde(rename = "I_kg_m2")]
    inertia_kg_m2: f64,
    n: usize,
}

#[derive(Deserialize)]
struct BeamInterpretation {
    #[serde(rename = "EJ_required_N_m2")]
    ej_n_m2: f64,
}

#[derive(Deserialize)]
struct LateralInterpretation {
    #[serde(rename = "I_kg_m2")]
    inertia_kg_m2: f64,
    #[serde(rename = "T_N")]
    tension_n: f64,
    #[serde(rename = "k_s_N_per_m")]
    k_support_n_per_m: f64,
    spring_pads: Vec<usize>,
}

fn reference() -> Reference {
    serde_json::from_str(include_str!("data/thesis_analytic.json"))
        .expect("tests/data/thesis_analytic.json matches the test's schema")
}

// ---- SI parameters -------------------------------------------------------------------

fn n_mm_per_deg_to_nm_per_rad(k: f64) -> f64 {
    k * 1e-3 * 180.0 / PI
}

/// Span length (m) and the two densities the study uses (kg/m): the global
/// `(m_1 + m_2)/(L_1 + L_2)` (Table 2.7) and the span's own `m_i/L_i` (Table 2.8).
struct Span {
    length_m: f64,
    own_density_kg_per_m: f64,
}

fn spans(r: &Reference) -> [Span; 2] {
    let rows = &r.inputs.table_2_2.rows;
    [&rows.segment_1, &rows.segment_2].map(|s| Span {
        length_m: s.length_mm * 1e-3,
        own_density_kg_per_m: s.segment_mass_kg / (s.length_mm * 1e-3),
    })
}

fn global_density_kg_per_m(r: &Reference) -> f64 {
    let rows = &r.inputs.table_2_2.rows;
    (rows.segment_1.segment_mass_kg + rows.segment_2.segment_mass_kg)
        / ((rows.segment_1.length_mm + rows.segment_2.length_mm) * 1e-3)
}

/// The vertical discrete chain of one span: pin hinge `krz`, transverse spring `ky`, and the
/// study's shoe inertia 0.025 kg·m² (its factor-10 conversion of 2.5e5 kg·mm², which the
/// tables need; see `inconsistencies`).
fn vertical_chain(r: &Reference, shoes: usize, tension_n: f64) -> DiscreteChain {
    let pad = &r.inputs.track_pad_properties;
    DiscreteChain {
        shoes,
        pitch_m: pad.pad_length_mm.value * 1e-3,
        mass_kg: pad.mass.value,
        inertia_kg_m2: r.reproduced_interpretations.discrete_vertical.inertia_kg_m2,
        k_trans_n_per_m: pad.k_trans_n_per_mm.ky * 1e3,
        k_rot_nm_per_rad: n_mm_per_deg_to_nm_per_rad(pad.k_rot_nmm_per_deg.krz),
        tension_n,
        supports: Vec::new(),
    }
}

/// The lateral discrete chain of the whole upper run: lateral hinge `kry`, spring `kz`, the
/// 31 shoes of both spans and the support roller as a lumped spring (its rate is not printed).
fn lateral_chain(r: &Reference) -> DiscreteChain {
    let pad = &r.inputs.track_pad_properties;
    let rows = &r.inputs.table_2_2.rows;
    let lateral = &r.reproduced_interpretations.discrete_lateral;
    DiscreteChain {
        shoes: rows.segment_1.n_pads + rows.segment_2.n_pads,
        pitch_m: pad.pad_length_mm.value * 1e-3,
        mass_kg: pad.mass.value,
        inertia_kg_m2: lateral.inertia_kg_m2,
        k_trans_n_per_m: pad.k_trans_n_per_mm.kz * 1e3,
        k_rot_nm_per_rad: n_mm_per_deg_to_nm_per_rad(pad.k_rot_nmm_per_deg.kry),
        tension_n: lateral.tension_n,
        supports: lateral
            .spring_pads
            .iter()
            .map(|&shoe| LumpedSupport {
                shoe,
                stiffness_n_per_m: lateral.k_support_n_per_m,
            })
            .collect(),
    }
}

// ---- comparison ------------------------------------------------------------------------

/// Compares `computed` with `printed` harmonic by harmonic and prints the largest absolute
/// (Hz) and relative deviations. Panics, naming every offending harmonic, if one is outside
/// both bands.
fn assert_reproduces(table: &str, column: &str, computed: &[f64], printed: &[f64]) {
    assert!(
        computed.len() >= printed.len(),
        "Table {table} {column}: {} computed values for {} printed",
        computed.len(),
        printed.len()
    );
    let mut failures = Vec::new();
    let (mut max_dev_hz, mut max_rel) = (0.0_f64, 0.0_f64);
    for (i, (&c, &p)) in computed.iter().zip(printed).enumerate() {
        let dev_hz = (c - p).abs();
        max_dev_hz = max_dev_hz.max(dev_hz);
        max_rel = max_rel.max(dev_hz / p.abs());
        if dev_hz > ABS_TOL_HZ + 1e-9 && dev_hz > REL_TOL * p.abs() {
            failures.push(format!(
                "Table {table} {column} harmonic {}: computed {c:.4} Hz, printed {p:.2} Hz",
                i + 1
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    println!(
        "Table {table} {column}: max |computed − printed| = {max_dev_hz:.4} Hz, \
         max relative {:.3} %",
        100.0 * max_rel
    );
}

// ---- the tables ------------------------------------------------------------------------

/// Table 2.7: strings at the calculated tensions of Table 2.6, global density 465/4.61 kg/m.
#[test]
fn table_2_7_string_calculated_tension() {
    let r = reference();
    let mu = global_density_kg_per_m(&r);
    let tensions = r.analytic.table_2_6.both();
    for (s, (table, span)) in r
        .analytic
        .table_2_7
        .both()
        .into_iter()
        .zip(spans(&r))
        .enumerate()
    {
        assert_eq!(
            table.f.len(),
            tensions[s].len(),
            "one row per Table 2.6 tension"
        );
        for (&t, printed) in tensions[s].iter().zip(&table.f) {
            let f = string_hz(span.length_m, t, mu, printed.len());
            assert_reproduces("2.7", &format!("string {} T = {t} N", s + 1), &f, printed);
        }
    }
}

/// Table 2.8: strings at the ATV upper-run tensions with per-span densities 270/2.69 and
/// 195/1.92 kg/m.
#[test]
fn table_2_8_string_atv_tension() {
    let r = reference();
    for (s, (table, span)) in r
        .analytic
        .table_2_8
        .both()
        .into_iter()
        .zip(spans(&r))
        .enumerate()
    {
        assert_eq!(
            table.f.len(),
            table.tension_atv_n.len(),
            "one row per ATV tension"
        );
        for (&t, printed) in table.tension_atv_n.iter().zip(&table.f) {
            let f = string_hz(span.length_m, t, span.own_density_kg_per_m, printed.len());
            assert_reproduces("2.8", &format!("string {} T = {t} N", s + 1), &f, printed);
        }
    }
}

/// Tables 2.9 and 2.10: the continuous columns (the strings of Tables 2.7 and 2.8 at the
/// 15 kN tensions, to 16 and 10 harmonics) and the discrete vertical MDOF column.
#[test]
fn tables_2_9_and_2_10_vertical_bending() {
    let r = reference();
    let a = &r.analytic;
    let mu = global_density_kg_per_m(&r);
    let summaries = [&a.table_2_9, &a.table_2_10];
    let segments = r.inputs.table_2_2.rows.both();
    let discrete_tension_n = r
        .reproduced_interpretations
        .discrete_vertical
        .tension_n
        .both();
    let spans = spans(&r);
    for (s, table) in ["2.9", "2.10"].into_iter().enumerate() {
        let (summary, span) = (summaries[s], &spans[s]);

        let t_calculated = a.table_2_6.both()[s][0];
        let h = summary.continuous_1.len();
        let f = string_hz(span.length_m, t_calculated, mu, h);
        assert_reproduces(table, "continuous 1", &f, &summary.continuous_1);

        let t_atv = a.table_2_8.both()[s].tension_atv_n[0];
        let h = summary.continuous_2.len();
        let f = string_hz(span.length_m, t_atv, span.own_density_kg_per_m, h);
        assert_reproduces(table, "continuous 2", &f, &summary.continuous_2);

        let shoes = segments[s].n_pads;
        let f = vertical_chain(&r, shoes, *discrete_tension_n[s]).frequencies_hz();
        assert_eq!(f.len(), 2 * shoes - 2, "2n − 2 DOFs after the pinned ends");
        assert_reproduces(
            table,
            "discrete",
            &f[..summary.discrete.len()],
            &summary.discrete,
        );
    }
}

/// Table 2.11: the study's continuous torsion shaft over the 31-shoe upper run.
#[test]
fn table_2_11_torsion_shaft() {
    let r = reference();
    let torsion = &r.reproduced_interpretations.torsion;
    let k_t = n_mm_per_deg_to_nm_per_rad(r.inputs.track_pad_properties.k_rot_nmm_per_deg.krx);
    let printed = &r.analytic.table_2_11.f;
    let f = torsion_shaft_hz(k_t, torsion.inertia_kg_m2, torsion.n, printed.len());
    assert_reproduces("2.11", "shaft", &f, printed);
}

/// Tables 2.13 and 2.15 (Euler–Bernoulli column): the bare pinned–pinned beam over the whole
/// upper run (4.61 m, global density). EJ is the one input NOT derived: the study's
/// equivalent-stiffness derivation does not reproduce its numbers, so EJ ≈ 1.856e5 N·m² is
/// backed out of them (`reproduced_interpretations.euler_bernoulli`). This test therefore
/// checks the beam formula and the i² growth, not the study's EJ.
#[test]
fn tables_2_13_and_2_15_euler_bernoulli() {
    let r = reference();
    let [span_1, span_2] = spans(&r);
    let length_m = span_1.length_m + span_2.length_m;
    let mu = global_density_kg_per_m(&r);
    let ej = r.reproduced_interpretations.euler_bernoulli.ej_n_m2;
    for (table, printed) in [
        ("2.13", &r.analytic.table_2_13.f),
        ("2.15", &r.analytic.table_2_15.euler_bernoulli),
    ] {
        let f = beam_hz(length_m, ej, mu, 0.0, printed.len());
        assert_reproduces(table, "Euler–Bernoulli", &f, printed);
    }
}

/// Table 2.15 (discrete column): the lateral MDOF chain of 31 shoes with the support roller
/// as a 2.0e5 N/m spring on shoe 14.
#[test]
fn table_2_15_lateral_discrete() {
    let r = reference();
    let chain = lateral_chain(&r);
    let printed = &r.analytic.table_2_15.discrete;
    let f = chain.frequencies_hz();
    assert_eq!(
        f.len(),
        2 * chain.shoes - 2,
        "2n − 2 DOFs after the pinned ends"
    );
    assert_reproduces("2.15", "discrete", &f[..printed.len()], printed);
}

// ---- properties ------------------------------------------------------------------------

/// The tension's geometric stiffness T·l is positive semi-definite, so every frequency of the
/// vertical chain rises (strictly, by more than 1e-9 relative) over the four ATV tensions.
#[test]
fn vertical_frequencies_rise_with_tension() {
    let r = reference();
    let segment = &r.inputs.table_2_2.rows.segment_1;
    let spectra: Vec<Vec<f64>> = r
        .analytic
        .table_2_8
        .segment_1
        .tension_atv_n
        .iter()
        .map(|&t| vertical_chain(&r, segment.n_pads, t).frequencies_hz())
        .collect();
    assert_eq!(spectra.len(), 4);
    for pair in spectra.windows(2) {
        for (mode, (lo, hi)) in pair[0].iter().zip(&pair[1]).enumerate() {
            assert!(
                hi > &(lo * (1.0 + 1e-9)),
                "mode {} did not rise: {lo} -> {hi} Hz",
                mode + 1
            );
        }
    }
}

/// The exact discrete torsion chain against the study's shaft formula, 31 shoes.
///
/// The chain is 3.29 % (h1) to 2.16 % (h5) above the shaft, so NOT within 1 %. Its closed
/// form is `(n/(n−1))·sinc(rπ/(2(n−1)))` times the shaft's (a fixed–fixed chain of n − 1
/// springs: `ω_r = 2·sqrt(k_t/I)·sin(rπ/(2(n−1)))`, against the shaft's `rπ·sqrt(k_t/I)/n`):
/// holding both end shoes leaves an elastic span of (n−1)·l, not n·l (+3.33 %), and the
/// discrete dispersion takes back up to 1.14 % by h5. The eigen-solution must give that
/// ratio to 1e-9 relative; against a shaft of the elastic span (n−1 = 30 shoes) the chain
/// is then within 1.2 % for h1–h5.
#[test]
fn torsion_chain_against_the_shaft_formula() {
    let r = reference();
    let torsion = &r.reproduced_interpretations.torsion;
    let k_t = n_mm_per_deg_to_nm_per_rad(r.inputs.track_pad_properties.k_rot_nmm_per_deg.krx);
    let n = torsion.n;
    let chain = torsion_chain_hz(k_t, torsion.inertia_kg_m2, n);
    let shaft = torsion_shaft_hz(k_t, torsion.inertia_kg_m2, n, 5);
    let elastic_span_shaft = torsion_shaft_hz(k_t, torsion.inertia_kg_m2, n - 1, 5);
    for h in 0..5 {
        let above = chain[h] / shaft[h] - 1.0;
        println!(
            "torsion h{}: chain {:.3} Hz, shaft {:.3} Hz, +{:.2} %",
            h + 1,
            chain[h],
            shaft[h],
            100.0 * above
        );
        let x = (h + 1) as f64 * std::f64::consts::PI / (2.0 * (n - 1) as f64);
        let closed_form = n as f64 / (n - 1) as f64 * x.sin() / x;
        assert!(
            ((1.0 + above) / closed_form - 1.0).abs() < 1e-9,
            "h{}: chain {} Hz is {:.4} % above the shaft's {} Hz, the closed form {:.4} %",
            h + 1,
            chain[h],
            100.0 * above,
            shaft[h],
            100.0 * (closed_form - 1.0)
        );
        let off = (chain[h] / elastic_span_shaft[h] - 1.0).abs();
        assert!(
            off < 0.012,
            "h{}: chain {} Hz vs (n−1)-shoe shaft {} Hz",
            h + 1,
            chain[h],
            elastic_span_shaft[h]
        );
    }
}

/// The SI parameters this test derives from the printed inputs are the ones recorded as
/// reproducing the tables (to 1e-12 relative), and the two non-printed discrete-model
/// choices are as documented: vertical I = Izz/1e7 (the study's factor-10 slip), lateral
/// I = Izz/1e6.
#[test]
fn derived_parameters_match_the_reproducing_interpretation() {
    let r = reference();
    let json: serde_json::Value =
        serde_json::from_str(include_str!("data/thesis_analytic.json")).expect("valid JSON");
    let interp = &json["reproduced_interpretations"];
    let close = |a: f64, key: &str, b: &serde_json::Value| {
        let b = b.as_f64().unwrap_or(f64::NAN);
        assert!(
            (a / b - 1.0).abs() < 1e-12,
            "{key}: derived {a}, recorded {b}"
        );
    };
    let vertical = vertical_chain(&r, 18, 0.0);
    let v = &interp["discrete_vertical"];
    close(vertical.k_trans_n_per_m, "vertical k", &v["k_N_per_m"]);
    close(
        vertical.k_rot_nm_per_rad,
        "vertical k_t",
        &v["kt_Nm_per_rad"],
    );
    close(vertical.pitch_m, "pitch", &v["l_m"]);
    close(vertical.mass_kg, "mass", &v["m_kg"]);
    let izz = r.inputs.track_pad_properties.inertia_kg_mm2.izz;
    close(izz * 1e-7, "vertical I", &v["I_kg_m2"]);

    let lateral = lateral_chain(&r);
    let l = &interp["discrete_lateral"];
    close(lateral.k_trans_n_per_m, "lateral k", &l["k_N_per_m"]);
    close(lateral.k_rot_nm_per_rad, "lateral k_t", &l["kt_Nm_per_rad"]);
    close(lateral.shoes as f64, "lateral shoes", &l["n_pads"]);
    close(izz * 1e-6, "lateral I", &l["I_kg_m2"]);
    close(
        n_mm_per_deg_to_nm_per_rad(r.inputs.track_pad_properties.k_rot_nmm_per_deg.krx),
        "torsion k_t",
        &interp["torsion"]["kt_Nm_per_rad"],
    );
    close(
        global_density_kg_per_m(&r),
        "global μ",
        &interp["string_analytic_tension"]["mu_kg_per_m"],
    );
    for (s, span) in spans(&r).iter().enumerate() {
        close(
            span.own_density_kg_per_m,
            "span μ",
            &interp["string_atv_tension"]["mu_kg_per_m"][s],
        );
    }
}
