//! A full 2-D isotropic ISO 8608 surface ("a 2D isotropic field from a
//! 2D FFT"): z(x, y) = Σ_k Σ_j A_kj cos(2π(n_k x + m_j y) + φ_kj), with n_k = k/L the 1-D
//! bins of the line synthesis and m_j = j/W the bins across a periodic width W.
//!
//! The 2-D spectrum of an isotropic surface whose line PSD is Gd(n) ∝ n^−w is
//! S₂(n, m) ∝ (n² + m²)^−(w+1)/2; its integral over m is Gd(n)/2 (two-sided in m). Each
//! across-bin j gets the fraction f_kj of that integral over its cell [m_j ± Δm/2], computed
//! exactly by the substitution m = n·tanθ (∫ (n² + m²)^−(w+1)/2 dm = n^−w ∫ cos^{w−1}θ dθ),
//! and the fractions of a column are normalized to 1: A_kj² = A_k²·f_kj. So the PSD along
//! every line y = const is exactly the 1-D target whatever W, and W only sets how well the
//! coherence between lines follows the continuous (Kamash–Robson) one. The n = k bins are
//! done by one inverse complex FFT across y per k, then one inverse real FFT along x per row
//! kept (only rows within `MARGIN_M` of the tracks are stored).

use super::grid::Grid2;
use super::iso8608::{IsoSpec, cosines, inverse_real_fft, lay_out, rng, uniform};
use realfft::num_complex::Complex;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// How far beyond each track centre line the field is stored [m]; further out the edge
/// row's heights hold (with zero cross slope).
pub const MARGIN_M: f64 = 1.0;

/// The periodic width W across [m]: at least 20 m and 8 track widths, so the images of the
/// periodic field sit far from the other track.
fn period_across(track_width_m: f64) -> f64 {
    (8.0 * track_width_m).max(20.0)
}

/// F(θ) = ∫₀^θ cos^{w−1}t dt on [−π/2, π/2]: the closed form sin θ for w = 2, else a
/// table (trapezoidal rule on 20 000 panels, interpolated linearly; error ~1e-9).
struct CosPowerCdf {
    w: f64,
    table: Vec<f64>,
}

const CDF_PANELS: usize = 20_000;

impl CosPowerCdf {
    fn new(w: f64) -> Self {
        let mut table = Vec::new();
        if w != 2.0 {
            let h = PI / CDF_PANELS as f64;
            let f = |i: usize| (-0.5 * PI + i as f64 * h).cos().max(0.0).powf(w - 1.0);
            // Integrable end singularity for w < 1: the end values are capped by the next.
            let f_end = |i: usize| if f(i).is_finite() { f(i) } else { f(1) };
            table.push(0.0);
            let mut acc = 0.0;
            for i in 0..CDF_PANELS {
                let (a, b) = if i == 0 {
                    (f_end(0), f(1))
                } else if i + 1 == CDF_PANELS {
                    (f(i), f_end(CDF_PANELS))
                } else {
                    (f(i), f(i + 1))
                };
                acc += 0.5 * h * (a + b);
                table.push(acc);
            }
        }
        CosPowerCdf { w, table }
    }

    /// F(θ) up to a constant.
    fn at(&self, theta: f64) -> f64 {
        if self.w == 2.0 {
            return theta.sin();
        }
        let u = ((theta + 0.5 * PI) / PI * CDF_PANELS as f64).clamp(0.0, CDF_PANELS as f64);
        let i = (u.floor() as usize).min(CDF_PANELS - 1);
        let t = u - i as f64;
        self.table[i] * (1.0 - t) + self.table[i + 1] * t
    }
}

/// Builds the field's grid: rows at y = j·dy for |y| ≤ track_width/2 + `MARGIN_M` (the
/// track centre lines on rows), x as the line synthesis lays it out (lead-in, tapers).
pub(crate) fn build(spec: &IsoSpec, track_width_m: f64) -> Grid2 {
    let (n, period) = spec.samples();
    let half = 0.5 * track_width_m;
    // Across spacing: at most 1/(4·n_max) (four rows per shortest wavelength) and 5 cm, with
    // the track centre lines on rows.
    let dy_target = (0.25 / spec.band_cpm.1).min(0.05);
    let dy = half / (half / dy_target).ceil();
    let ny_period = {
        let m = (period_across(track_width_m) / dy).ceil() as usize;
        m + m % 2
    };
    let width = ny_period as f64 * dy;
    let keep = ((half + MARGIN_M) / dy).ceil() as isize;
    let rows: Vec<usize> = (-keep..=keep)
        .map(|r| r.rem_euclid(ny_period as isize) as usize)
        .collect();

    let mut r = rng(spec.seed, 1);
    let fft = FftPlanner::<f64>::new().plan_fft_inverse(ny_period);
    let cos = cosines(spec);
    // spectra[row][k]: the half spectrum along x of each kept row.
    let mut spectra = vec![vec![Complex::new(0.0, 0.0); n / 2 + 1]; rows.len()];
    let mut column = vec![Complex::new(0.0, 0.0); ny_period];
    let dm = 1.0 / width;
    let cdf = CosPowerCdf::new(spec.waviness);
    for &(k, a) in &cos {
        let nk = k as f64 / period;
        let mut fractions: Vec<f64> = (0..ny_period)
            .map(|j| {
                let jm = if j < ny_period / 2 {
                    j as f64
                } else {
                    j as f64 - ny_period as f64
                };
                let (lo, hi) = ((jm - 0.5) * dm, (jm + 0.5) * dm);
                cdf.at((hi / nk).atan()) - cdf.at((lo / nk).atan())
            })
            .collect();
        let total: f64 = fractions.iter().sum();
        fractions.iter_mut().for_each(|f| *f /= total);
        for (c, f) in column.iter_mut().zip(&fractions) {
            *c = Complex::from_polar(0.5 * a * f.sqrt(), 2.0 * PI * uniform(&mut r));
        }
        fft.process(&mut column);
        for (s, &row) in spectra.iter_mut().zip(&rows) {
            s[k] = column[row];
        }
    }
    let mut z = Vec::new();
    let mut x0 = 0.0;
    let mut nx = 0;
    for s in spectra {
        let line = inverse_real_fft(s, n);
        let (first, laid) = lay_out(&line, spec.spacing_m, spec.lead_in_m, spec.taper_m);
        x0 = first;
        nx = laid.len();
        z.extend(laid);
    }
    Grid2::new(
        x0,
        spec.spacing_m,
        nx,
        -(keep as f64) * dy,
        dy,
        rows.len(),
        z,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tabulated path against the closed form sin b − sin a of the w = 2 case, run
    /// with w = 2 + 1e-12 (1e-8: the linear interpolation of the table).
    #[test]
    fn cell_integral() {
        let table = CosPowerCdf::new(2.0 + 1e-12);
        for (a, b) in [(-1.2, 0.3), (0.0, 1.5), (1.0, 1.55), (-1.57, 1.56)] {
            let s = table.at(b) - table.at(a);
            assert!((s - (b.sin() - a.sin())).abs() < 1e-8, "{s}");
        }
    }
}
