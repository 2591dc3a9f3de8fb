//! Roads against theory: the ISO 8608 PSD law and classes, the isotropic two-track
//! coherence, C1 continuity of every kind with its exact gradient, determinism, the sine's
//! heights, CSV profiles.

use realfft::RealFftPlanner;
use realfft::num_complex::Complex;
use std::path::Path;
use trackdyn::engine::contact::ground::Surface;
use trackdyn::input::parse_ron_str;
use trackdyn::road::iso8608::Class;
use trackdyn::road::iso8608::gd;
use trackdyn::road::spectrum::summarize;
use trackdyn::road::{Road, RoadKind, RoadSpec};
use trackdyn::signal::{Detrend, WelchOptions, welch};

fn roads_dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/roads"))
}

fn load(name: &str) -> Road {
    Road::load(&roads_dir().join(name)).unwrap()
}

fn spec_of(text: &str) -> RoadSpec {
    let spec: RoadSpec = parse_ron_str(text, Path::new("inline.ron")).unwrap();
    let mut c = trackdyn::input::Checker::default();
    spec.check(&mut c);
    c.finish(Path::new("inline.ron")).unwrap();
    spec
}

/// An ISO road of `class` with a given seed, length and tracks, band 0.01–10 cycles/m at
/// 2 cm, 10 m lead-in.
fn iso(class: Class, seed: u64, length_m: f64, tracks: &str, taper_m: f64) -> Road {
    iso_band(class, seed, length_m, tracks, taper_m, 10.0, 0.02)
}

fn iso_band(
    class: Class,
    seed: u64,
    length_m: f64,
    tracks: &str,
    taper_m: f64,
    n_max: f64,
    spacing_m: f64,
) -> Road {
    spec_of(&format!(
        "Road(name: \"t\", kind: Iso8608(class: {}, band_cpm: (0.01, {n_max}), length_m: {length_m}, \
         spacing_m: {spacing_m}, seed: {seed}, tracks: {tracks}, lead_in_m: 10.0, taper_m: {taper_m}))",
        class.letter()
    ))
    .build(roads_dir())
    .unwrap()
}

/// Every road file checks and builds.
#[test]
fn every_road_file_builds() {
    let mut n = 0;
    for e in std::fs::read_dir(roads_dir()).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "ron") {
            let road = Road::load(&p).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(road.half_track_width_m(), 1.27, "{}", p.display());
            n += 1;
        }
    }
    assert_eq!(n, 11);
}

/// `ceiling_m` bounds the road (the contacts skip points above it): every road file and a
/// 2-D surface sampled every 5 mm along both tracks and between them stay at or below it;
/// the bound is not loose by more than the node range (checked on the class-H road).
#[test]
fn ceiling_bounds_every_road() {
    use trackdyn::engine::contact::ground::Surface;
    let mut roads: Vec<Road> = [
        "flat",
        "sine_meshing",
        "iso8608_e",
        "iso8608_h",
        "iso8608_d_short",
    ]
    .iter()
    .map(|n| load(&format!("{n}.ron")))
    .collect();
    roads.push(iso(Class::H, 3, 40.0, "Surface2d", 2.0));
    for road in &roads {
        let (x0, x1) = road.extent_m();
        let ceiling = road.ceiling_m();
        let mut highest = f64::NEG_INFINITY;
        for k in 0..=((x1 - x0) / 0.005) as usize {
            for y in [-1.27, -0.5, 0.0, 0.7, 1.27] {
                highest = highest.max(road.height(x0 + 0.005 * k as f64, y));
            }
        }
        assert!(
            highest <= ceiling,
            "{}: {highest} above {ceiling}",
            road.name()
        );
        assert!(
            ceiling - highest <= (highest.abs() + 1e-12) * 3.0,
            "{}: loose",
            road.name()
        );
    }
}

/// The sine road at known points: flat before 10 m and after 290 m; past the one-wavelength
/// fade-in z = A·sin(2π(x − 10)/λ), so A at a quarter wavelength and 0 at whole ones; in
/// the fade-in the smoothstep weight (at s = λ/4: w = 3/16 − 2/64 = 0.15625). 1e-12 m.
#[test]
fn sine_heights_at_known_points() {
    let road = load("sine_meshing.ron");
    let (a, l) = (0.04, 0.1579);
    let z = |x: f64| road.height(x, 0.3);
    for x in [-5.0, 0.0, 9.99, 10.0, 290.0, 290.01, 400.0] {
        assert_eq!(z(x), 0.0, "x = {x}");
    }
    for m in [1.0, 7.0, 1000.0, 1700.0] {
        let x = 10.0 + m * l;
        assert!((z(x + 0.25 * l) - a).abs() < 1e-12);
        assert!((z(x + 0.75 * l) + a).abs() < 1e-12);
        assert!(z(x).abs() < 1e-12);
    }
    assert!((z(10.0 + 0.25 * l) - 0.15625 * a).abs() < 1e-12);
    assert_eq!(road.height(50.0, 1.27), road.height(50.0, -1.27));
}

/// Gradient of the surface = central finite difference of its height (step 1e-6 m;
/// tolerance 1e-4: where the step straddles a grid node the difference errs by h·|Δz″|/2,
/// and class H over a 10 cycles/m band has a curvature rms of (2π)²·n0·√(Gd(n0)·n_max³/3)
/// = 37 m⁻¹, peaks near 150 m⁻¹; its slopes are O(1), so a wrong derivative shows), and
/// height and gradient continuous across junctions and grid nodes (from 1e-9 m on either
/// side: 1e-8 m and 1e-5).
fn assert_c1(road: &Road, xs: &[f64], ys: &[f64]) {
    let h = 1e-6;
    for &x in xs {
        for &y in ys {
            let (_, [gx, gy]) = road.height_and_gradient(x, y);
            let fx = (road.height(x + h, y) - road.height(x - h, y)) / (2.0 * h);
            let fy = (road.height(x, y + h) - road.height(x, y - h)) / (2.0 * h);
            assert!(
                (gx - fx).abs() < 1e-4 && (gy - fy).abs() < 1e-4,
                "{}: gradient ({gx}, {gy}) vs differences ({fx}, {fy}) at ({x}, {y})",
                road.name()
            );
            for (dx, dy) in [(1e-9, 0.0), (0.0, 1e-9)] {
                let (za, ga) = road.height_and_gradient(x - dx, y - dy);
                let (zb, gb) = road.height_and_gradient(x + dx, y + dy);
                assert!(
                    (za - zb).abs() < 1e-8
                        && (ga[0] - gb[0]).abs() < 1e-5
                        && (ga[1] - gb[1]).abs() < 1e-5,
                    "{}: jump at ({x}, {y})",
                    road.name()
                );
            }
        }
    }
}

/// Points at junctions, on grid nodes, mid-cell, and in between, plus the track lines.
fn probe_x(road: &Road) -> Vec<f64> {
    let (a, b) = road.extent_m();
    let (c, d) = road.body_m();
    let dx = road.spacing_m();
    let mut xs = vec![a - 1.0, a, c, d, b, b + 1.0];
    for k in 0..300 {
        let x = a + (b - a) * k as f64 / 299.0;
        xs.extend([x, (x / dx).round() * dx, ((x / dx).floor() + 0.5) * dx]);
    }
    xs
}

const PROBE_Y: [f64; 9] = [-3.0, -1.27, -1.0, -0.3, 0.0, 0.77, 1.27, 2.0, 2.3];

#[test]
fn every_kind_is_c1() {
    for name in [
        "flat.ron",
        "sine_meshing.ron",
        "iso8608_h.ron",
        "iso8608_d_short.ron",
    ] {
        let road = load(name);
        assert_c1(&road, &probe_x(&road), &PROBE_Y);
    }
    // Identical tracks, a 2-D surface, a grade.
    for tracks in ["Identical", "Surface2d"] {
        let road = iso(Class::H, 3, 40.0, tracks, 2.0);
        assert_c1(&road, &probe_x(&road), &PROBE_Y);
    }
    let mut spec = spec_of(&std::fs::read_to_string(roads_dir().join("sine_meshing.ron")).unwrap());
    spec.trend = Some(trackdyn::road::Trend { grade: -0.0074 });
    let road = spec.build(roads_dir()).unwrap();
    assert_c1(&road, &[9.0, 10.0, 10.1, 289.9, 290.0], &PROBE_Y);
    assert!(
        (road.height(100.0, 0.0) - (-0.74 + load("sine_meshing.ron").height(100.0, 0.0))).abs()
            < 1e-12
    );
    // A CSV profile on irregular x.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("road_c1");
    std::fs::create_dir_all(&dir).unwrap();
    let mut csv = String::from("x,z_left,z_right\n");
    for k in 0..200 {
        let x = k as f64 * 0.1 + 0.02 * (k % 3) as f64;
        csv += &format!(
            "{x},{},{}\n",
            (x * 1.3).sin() * 0.05,
            (x * 0.7).cos() * 0.03
        );
    }
    std::fs::write(dir.join("p.csv"), csv).unwrap();
    let road = spec_of("Road(name: \"p\", kind: Profile(csv: \"p.csv\"))")
        .build(&dir)
        .unwrap();
    assert_c1(&road, &probe_x(&road), &PROBE_Y);
}

/// The random part fades in from the flat lead-in: exactly 0 with zero slope up to one
/// grid cell before 10 m (the last cell's cubic already leans towards the first random
/// node), 0 at 10 m, nonzero after the taper; both tracks.
#[test]
fn iso_lead_in_is_flat() {
    let road = load("iso8608_e.ron");
    for x in [-1.0, 0.0, 5.0, 9.98] {
        for y in [-1.27, 0.0, 1.27] {
            assert_eq!(road.height_and_gradient(x, y), (0.0, [0.0, 0.0]));
        }
    }
    assert!(road.height(10.0, 1.27).abs() < 1e-6);
    assert!(road.height(20.0, 1.27) != 0.0 && road.height(20.0, -1.27) != 0.0);
    assert_eq!(road.extent_m(), (0.0, 317.5));
}

/// Same seed → bit-identical profiles; another seed → a different road.
#[test]
fn synthesis_is_deterministic() {
    for tracks in ["Isotropic", "Surface2d"] {
        let a = iso(Class::D, 11, 60.0, tracks, 2.0).profile(0.0, 70.0, 0.01);
        let b = iso(Class::D, 11, 60.0, tracks, 2.0).profile(0.0, 70.0, 0.01);
        let c = iso(Class::D, 12, 60.0, tracks, 2.0).profile(0.0, 70.0, 0.01);
        let bits = |v: &[f64]| v.iter().map(|z| z.to_bits()).collect::<Vec<u64>>();
        assert_eq!(bits(&a.z_left_m), bits(&b.z_left_m));
        assert_eq!(bits(&a.z_right_m), bits(&b.z_right_m));
        assert_ne!(a.z_left_m, c.z_left_m);
        assert_ne!(a.z_left_m, a.z_right_m);
    }
}

/// Half spectra (bins 0..N/2) of both track lines over one period of the random part
/// (sampled on its grid nodes, where the road is the synthesis exactly but for the
/// two-cell tapers).
fn period_spectra(road: &Road, spacing: f64) -> (Vec<Complex<f64>>, Vec<Complex<f64>>) {
    let (a, b) = road.extent_m();
    let n = ((b - a - 10.0) / spacing).round() as usize;
    let p = road.profile(10.0, 10.0 + (n - 1) as f64 * spacing, spacing);
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let go = |mut v: Vec<f64>| {
        let mut out = fft.make_output_vec();
        fft.process(&mut v, &mut out).unwrap();
        out
    };
    (go(p.z_left_m), go(p.z_right_m))
}

/// Squared coherence of the two tracks, estimated from 16 seeds × the synthesis bins of
/// an octave band [n/√2, n·√2) on 2000 m roads (band 0.01–2 cycles/m at 0.1 m, where the
/// coherence lives), against the isotropic model γ(n)² = ((2πnB)·K₁(2πnB))² averaged the
/// way the estimator weights the bins (|Σ A_k²γ_k| / Σ A_k², squared; A_k² ∝ n_k^−2).
/// The estimate scatters by σ ≈ 2γ(1 − γ²)^{3/2}/√(2M) ≤ 0.013 with M ≈ 16·0.7·2000·n
/// ≥ 670 bins: tolerance 0.04 (3σ) for the line synthesis, which has γ built in bin by
/// bin; 0.05 for the 2-D field, whose across-spectrum is discretized on 1/20.3 m cells
/// (measured 0.596 against 0.601 for a 2-D FFT field).
#[test]
fn isotropic_coherence() {
    let b = 2.54;
    let (length, dx) = (2000.0, 0.1);
    for (tracks, tol) in [("Isotropic", 0.04), ("Surface2d", 0.05)] {
        let roads: Vec<_> = (0..16)
            .map(|s| {
                let road = iso_band(Class::E, 100 + s, length, tracks, 2.0 * dx, 2.0, dx);
                period_spectra(&road, dx)
            })
            .collect();
        for n in [0.03, 0.06, 0.1, 0.2, 0.4] {
            let (lo, hi) = (n / 2f64.sqrt(), n * 2f64.sqrt());
            let (mut sl, mut sr, mut x) = (0.0, 0.0, Complex::new(0.0, 0.0));
            let (mut wg, mut w) = (0.0, 0.0);
            for (l, r) in &roads {
                for k in 0..l.len() {
                    let nk = k as f64 / length;
                    if nk >= lo && nk < hi {
                        sl += l[k].norm_sqr();
                        sr += r[k].norm_sqr();
                        x += l[k] * r[k].conj();
                        wg += trackdyn::road::coherence::isotropic(nk, b, 2.0) / (nk * nk);
                        w += 1.0 / (nk * nk);
                    }
                }
            }
            let est = x.norm_sqr() / (sl * sr);
            let model = (wg / w).powi(2);
            println!("{tracks}: octave at n = {n}: γ² estimated {est:.4}, model {model:.4}");
            assert!(
                (est - model).abs() < tol,
                "{tracks} at n = {n}: γ² {est} vs {model}"
            );
        }
    }
}

/// A profile written as CSV and read back as a `Profile` road has the same heights on the
/// nodes (shortest round-trip formatting: exact) and, between them, agrees to the
/// interpolation (the same Catmull–Rom cubic on the same nodes: 1e-12 m).
#[test]
fn csv_round_trip() {
    let road = load("iso8608_d_short.ron");
    let p = road.profile(0.0, 40.0, 0.02);
    let mut csv = String::from("x_m,z_left_m,z_right_m\n");
    for i in 0..p.x_m.len() {
        csv += &format!("{},{},{}\n", p.x_m[i], p.z_left_m[i], p.z_right_m[i]);
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("road_csv");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("d.csv"), csv).unwrap();
    let back = spec_of("Road(name: \"d\", kind: Profile(csv: \"d.csv\"))")
        .build(&dir)
        .unwrap();
    assert!(matches!(
        spec_of("Road(name: \"d\", kind: Profile(csv: \"d.csv\"))").kind,
        RoadKind::Profile(_)
    ));
    let q = back.profile(0.0, 40.0, 0.02);
    assert_eq!(p, q);
    for k in 0..2000 {
        let x = 0.013 + k as f64 * 0.0197;
        for y in [-1.27, 0.4, 1.27] {
            assert!(
                (road.height(x, y) - back.height(x, y)).abs() < 1e-12,
                "x = {x}"
            );
        }
    }
}

/// A road file that names no `tracks` gets the isotropic pair the docs promise: the same
/// heights as `tracks: Isotropic`, and tracks that differ (which `Identical`'s do not).
#[test]
fn a_road_without_tracks_is_isotropic() {
    let text = |tracks: &str| {
        format!(
            "Road(name: \"t\", kind: Iso8608(class: E, band_cpm: (0.01, 10.0), length_m: 60.0, \
             spacing_m: 0.02, seed: 3{tracks}, lead_in_m: 10.0, taper_m: 5.0))"
        )
    };
    let build = |tracks: &str| spec_of(&text(tracks)).build(roads_dir()).unwrap();
    let (unnamed, isotropic, identical) = (
        build(""),
        build(", tracks: Isotropic"),
        build(", tracks: Identical"),
    );
    let xs = (0..2000).map(|k| 12.0 + 0.0237 * k as f64);
    let (mut across, mut across_identical) = (0.0_f64, 0.0_f64);
    for x in xs {
        for y in [-1.27, 1.27] {
            assert_eq!(unnamed.height(x, y), isotropic.height(x, y), "x = {x}");
        }
        across = across.max((unnamed.height(x, 1.27) - unnamed.height(x, -1.27)).abs());
        across_identical =
            across_identical.max((identical.height(x, 1.27) - identical.height(x, -1.27)).abs());
    }
    assert!(
        across > 1e-3,
        "the isotropic tracks differ: {across} m at most"
    );
    assert_eq!(across_identical, 0.0);
}

/// ISO 8608 acceptance: for every class A–H, the Welch PSD of generated roads (500 m at
/// 2 cm, 8 seeds, both tracks: 16 spectra averaged; 100 m segments, 50 % overlap, Hann,
/// linear detrend) averaged over each octave band of [0.05, 2] cycles/m lies within ±1 dB
/// of Gd(n) averaged over the same bins (ISO 8608:2016's law with the class's mean Gd(n0),
/// w = 2), and the class estimate of their mean PSD is the class. The expected scatter of a band average is about 4/√(16·8·bins) ≲ 0.3 dB, the
/// Hann window's leakage on an n^−2 slope +0.2 dB in the lowest octave, so 1 dB fails only
/// on a real error (a factor 2 in A_k is 3 dB, a wrong Δn or one-sided/two-sided mix-up
/// more).
#[test]
fn psd_follows_each_class_law() {
    let edges = [0.05, 0.1, 0.2, 0.4, 0.8, 1.6, 2.0];
    for class in Class::ALL {
        let mut sum: Vec<f64> = Vec::new();
        let mut freq = Vec::new();
        for seed in 0..8 {
            // Seeds of their own per class: each class is an independent check.
            let seed = 1000 + 10 * class.index() as u64 + seed;
            let road = iso(class, seed, 500.0, "Isotropic", 5.0);
            let (a, b) = road.body_m();
            let p = road.profile(a, b, 0.02);
            let opts = WelchOptions {
                detrend: Detrend::Linear,
                ..WelchOptions::new(5000)
            };
            for z in [&p.z_left_m, &p.z_right_m] {
                let s = welch(z, 50.0, &opts).unwrap();
                if sum.is_empty() {
                    sum = vec![0.0; s.density.len()];
                    freq = s.freq_hz.clone();
                }
                sum.iter_mut()
                    .zip(&s.density)
                    .for_each(|(a, d)| *a += d / 16.0);
            }
        }
        let mut worst: f64 = 0.0;
        for w in edges.windows(2) {
            let bins: Vec<usize> = (0..freq.len())
                .filter(|&k| freq[k] >= w[0] && freq[k] < w[1])
                .collect();
            let psd = bins.iter().map(|&k| sum[k]).sum::<f64>() / bins.len() as f64;
            let law = bins
                .iter()
                .map(|&k| gd(freq[k], class.gd_n0_m3(), 2.0))
                .sum::<f64>()
                / bins.len() as f64;
            let db = 10.0 * (psd / law).log10();
            assert!(
                db.abs() < 1.0,
                "class {}: octave [{}, {}) cycles/m off by {db:+.2} dB",
                class.letter(),
                w[0],
                w[1]
            );
            worst = worst.max(db.abs());
        }
        let fit = trackdyn::road::iso8608::fit_class(&freq, &sum, (0.05, 2.83)).unwrap();
        println!(
            "class {}: worst octave {worst:.2} dB; fitted Gd(n0) {:+.2} dB, class {}",
            class.letter(),
            10.0 * (fit.gd_n0_m3 / class.gd_n0_m3()).log10(),
            fit.class.letter()
        );
        assert_eq!(fit.class, class);
    }
}

/// The class estimate of `trackdyn road` recovers each road file's class (one 500 m road
/// per class; 317.5 m for E): the fitted Gd(n0) lies in the class's [lower, upper) range,
/// which spans ±3 dB around the mean it was made with.
#[test]
fn class_estimate_recovers_the_class() {
    for class in Class::ALL {
        let road = load(&format!("iso8608_{}.ron", class.letter().to_lowercase()));
        let s = summarize(&road).unwrap();
        let gd0 = s.gd_n0_m3.unwrap();
        println!(
            "{}: class {:?}, Gd(n0) {gd0:.4e} m³ ({:+.2} dB), w {:.3}",
            road.name(),
            s.class,
            10.0 * (gd0 / class.gd_n0_m3()).log10(),
            s.waviness.unwrap()
        );
        assert_eq!(s.class, Some(class));
        assert_eq!(s.target.unwrap().class, class);
    }
}
