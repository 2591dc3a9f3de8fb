//! Welch's averaged periodogram, with `scipy.signal.welch` conventions exactly:
//! one-sided, segments of `segment_len` stepping by `segment_len − overlap`, a trailing
//! partial segment dropped, each segment detrended then windowed, no zero padding, the
//! periodograms averaged by their mean, and every bin but DC and (even length) Nyquist
//! doubled so the one-sided density integrates to the mean square.

use super::{Detrend, SignalError, Window, check_rate, check_samples, detrend};
use realfft::RealFftPlanner;

/// How each periodogram is normalised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scaling {
    /// Power spectral density, unit²/Hz: |X|²/(fs·Σw²). Its integral is the mean square.
    #[default]
    Density,
    /// Power spectrum, unit²: |X|²/(Σw)². A sine's peak bin reads its mean square.
    Spectrum,
}

/// Segmenting and normalisation of [`welch`] and [`spectrogram`](super::spectrogram()).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WelchOptions {
    /// Samples per segment (also the FFT length: no zero padding).
    pub segment_len: usize,
    /// Samples shared by consecutive segments; less than `segment_len`.
    pub overlap: usize,
    pub window: Window,
    pub detrend: Detrend,
    pub scaling: Scaling,
}

impl WelchOptions {
    /// scipy's defaults for a given segment length: half overlap, Hann, constant
    /// detrend, density.
    pub fn new(segment_len: usize) -> Self {
        Self {
            segment_len,
            overlap: segment_len / 2,
            window: Window::Hann,
            detrend: Detrend::Constant,
            scaling: Scaling::Density,
        }
    }

    /// Segments of `segment_s` seconds (rounded to whole samples) overlapping by
    /// `overlap_ratio` of a segment (rounded down), with the defaults of [`Self::new`].
    /// The resolution is then 1/`segment_s` Hz.
    pub fn from_seconds(
        segment_s: f64,
        overlap_ratio: f64,
        fs_hz: f64,
    ) -> Result<Self, SignalError> {
        check_rate(fs_hz)?;
        if !(0.0..1.0).contains(&overlap_ratio) {
            return Err(SignalError::BadOverlapRatio {
                ratio: overlap_ratio,
            });
        }
        let samples = segment_s * fs_hz;
        if !(samples.is_finite() && samples.round() >= 1.0) {
            return Err(SignalError::BadSegmentDuration { segment_s, fs_hz });
        }
        let segment_len = samples.round() as usize;
        let overlap = ((overlap_ratio * segment_len as f64).floor() as usize).min(segment_len - 1);
        Ok(Self {
            overlap,
            ..Self::new(segment_len)
        })
    }
}

/// A one-sided spectrum on a uniform grid from 0 to fs/2.
///
/// `density` is unit²/Hz for [`Scaling::Density`] and unit² for [`Scaling::Spectrum`]
/// (the integral methods only make sense for the former). For a spatial signal sampled
/// at `fs` samples per metre, `freq_hz` is in cycles/m and `density` in unit²/(cycles/m).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Spectrum {
    pub freq_hz: Vec<f64>,
    pub density: Vec<f64>,
}

/// A local maximum of a spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    pub freq_hz: f64,
    pub density: f64,
}

impl Spectrum {
    /// ∫ density df over [f_lo, f_hi] ∩ the grid, by the trapezoid rule on the bins,
    /// the end pieces cut at the limits with linear interpolation (so on grid points it is
    /// exactly `scipy.integrate.trapezoid`). Zero for an empty or reversed band.
    pub fn integral(&self, f_lo: f64, f_hi: f64) -> f64 {
        let (f, p) = (&self.freq_hz, &self.density);
        let mut sum = 0.0;
        for i in 1..f.len().min(p.len()) {
            let (a, b) = (f[i - 1].max(f_lo), f[i].min(f_hi));
            if b <= a {
                continue;
            }
            let at = |x: f64| p[i - 1] + (p[i] - p[i - 1]) * (x - f[i - 1]) / (f[i] - f[i - 1]);
            sum += 0.5 * (at(a) + at(b)) * (b - a);
        }
        sum
    }

    /// √∫ density df over the whole grid: the RMS of the (detrended) signal, by Parseval.
    pub fn rms(&self) -> f64 {
        self.integral(f64::NEG_INFINITY, f64::INFINITY).sqrt()
    }

    /// Up to `count` interior local maxima at or above `min_freq_hz`, highest first.
    /// A flat top counts once, at its middle bin.
    pub fn peaks(&self, min_freq_hz: f64, count: usize) -> Vec<Peak> {
        let p = &self.density;
        let n = p.len().min(self.freq_hz.len());
        let mut found = Vec::new();
        let mut i = 1;
        while i + 1 < n {
            if p[i] > p[i - 1] {
                let mut j = i;
                while j + 1 < n && p[j + 1] == p[i] {
                    j += 1;
                }
                if j + 1 < n && p[j + 1] < p[i] {
                    let mid = (i + j) / 2;
                    if self.freq_hz[mid] >= min_freq_hz {
                        found.push(Peak {
                            freq_hz: self.freq_hz[mid],
                            density: p[mid],
                        });
                    }
                }
                i = j + 1;
            } else {
                i += 1;
            }
        }
        found.sort_by(|a, b| b.density.total_cmp(&a.density));
        found.truncate(count);
        found
    }

    /// The density at `f_hz` by linear interpolation between bins; `None` outside the
    /// grid (no extrapolation).
    pub fn interpolate_at(&self, f_hz: f64) -> Option<f64> {
        let (f, p) = (&self.freq_hz, &self.density);
        let n = f.len().min(p.len());
        if n == 0 || !(f_hz >= f[0] && f_hz <= f[n - 1]) {
            return None;
        }
        let k = f[..n].partition_point(|&v| v <= f_hz);
        if k >= n {
            return Some(p[n - 1]);
        }
        let k = k.max(1);
        let t = (f_hz - f[k - 1]) / (f[k] - f[k - 1]);
        Some(p[k - 1] + t * (p[k] - p[k - 1]))
    }
}

/// The validated segmenting of one record.
pub(super) struct Plan {
    pub segment_len: usize,
    pub step: usize,
    pub segments: usize,
}

impl Plan {
    /// Checks the input and options. A record shorter than a segment shrinks the segment
    /// to the record (scipy does the same, with a warning); the overlap is then clamped
    /// below it, which changes nothing as only one segment fits.
    pub fn new(x: &[f64], fs_hz: f64, opts: &WelchOptions) -> Result<Self, SignalError> {
        check_samples(x)?;
        check_rate(fs_hz)?;
        if opts.segment_len == 0 {
            return Err(SignalError::ZeroSegment);
        }
        if opts.overlap >= opts.segment_len {
            return Err(SignalError::OverlapTooLarge {
                overlap: opts.overlap,
                segment_len: opts.segment_len,
            });
        }
        let segment_len = opts.segment_len.min(x.len());
        let overlap = opts.overlap.min(segment_len - 1);
        let step = segment_len - overlap;
        Ok(Self {
            segment_len,
            step,
            segments: (x.len() - overlap) / step,
        })
    }
}

/// Calls `each(k, periodogram)` for segment k = 0, 1, …: the scaled, one-sided
/// (doubled) periodogram of that segment. Returns the frequency grid.
pub(super) fn for_each_periodogram(
    x: &[f64],
    fs_hz: f64,
    opts: &WelchOptions,
    plan: &Plan,
    mut each: impl FnMut(usize, &[f64]),
) -> Result<Vec<f64>, SignalError> {
    let n = plan.segment_len;
    let w = opts.window.values(n);
    let scale = match opts.scaling {
        Scaling::Density => 1.0 / (fs_hz * w.iter().map(|v| v * v).sum::<f64>()),
        Scaling::Spectrum => 1.0 / w.iter().sum::<f64>().powi(2),
    };
    let bins = n / 2 + 1;
    // Bins 1.. are doubled, except the last when it is Nyquist (even n).
    let doubled_end = if n.is_multiple_of(2) { bins - 1 } else { bins };
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut seg = fft.make_input_vec();
    let mut spec = fft.make_output_vec();
    let mut power = vec![0.0; bins];
    for k in 0..plan.segments {
        let start = k * plan.step;
        seg.copy_from_slice(&x[start..start + n]);
        detrend(&mut seg, opts.detrend);
        seg.iter_mut().zip(&w).for_each(|(s, wi)| *s *= wi);
        fft.process(&mut seg, &mut spec)
            .map_err(|e| SignalError::Fft(e.to_string()))?;
        for (i, (pw, c)) in power.iter_mut().zip(&spec).enumerate() {
            let d = if (1..doubled_end).contains(&i) {
                2.0
            } else {
                1.0
            };
            *pw = d * scale * c.norm_sqr();
        }
        each(k, &power);
    }
    Ok((0..bins).map(|i| i as f64 * fs_hz / n as f64).collect())
}

/// Welch's PSD estimate of `x` sampled at `fs_hz` (samples per second, or per metre for
/// a spatial signal). See the module doc for the conventions.
pub fn welch(x: &[f64], fs_hz: f64, opts: &WelchOptions) -> Result<Spectrum, SignalError> {
    let plan = Plan::new(x, fs_hz, opts)?;
    let mut sum = vec![0.0; plan.segment_len / 2 + 1];
    let freq_hz = for_each_periodogram(x, fs_hz, opts, &plan, |_, p| {
        sum.iter_mut().zip(p).for_each(|(s, v)| *s += v);
    })?;
    let m = plan.segments as f64;
    Ok(Spectrum {
        freq_hz,
        density: sum.into_iter().map(|s| s / m).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn grid(p: &[f64]) -> Spectrum {
        Spectrum {
            freq_hz: (0..p.len()).map(|i| i as f64).collect(),
            density: p.to_vec(),
        }
    }

    #[test]
    fn sine_on_a_bin_reads_its_mean_square_in_spectrum_scaling() {
        // A 10 Hz sine of amplitude 2 (mean square 2) on bin 10 of a 1 s boxcar segment:
        // power spectrum = 2 at 10 Hz exactly (to rounding, 1e-12), zero elsewhere.
        let fs = 128.0;
        let x: Vec<f64> = (0..1280)
            .map(|i| 2.0 * (2.0 * PI * 10.0 * i as f64 / fs).sin())
            .collect();
        let opts = WelchOptions {
            window: Window::Boxcar,
            scaling: Scaling::Spectrum,
            ..WelchOptions::new(128)
        };
        let s = welch(&x, fs, &opts).unwrap();
        assert_eq!(s.freq_hz.len(), 65);
        assert!((s.density[10] - 2.0).abs() < 1e-12);
        assert!(s.density[11].abs() < 1e-12);
        let pk = s.peaks(0.0, 3);
        assert_eq!(pk[0].freq_hz, 10.0);
    }

    #[test]
    fn short_record_shrinks_the_segment_and_bad_options_are_errors() {
        let x = [1.0, -1.0, 2.0, 0.5, 0.0];
        let s = welch(&x, 1.0, &WelchOptions::new(256)).unwrap();
        assert_eq!(s.freq_hz.len(), 3);
        assert_eq!(
            welch(&[], 1.0, &WelchOptions::new(4)),
            Err(SignalError::Empty)
        );
        assert!(matches!(
            welch(&x, 0.0, &WelchOptions::new(4)),
            Err(SignalError::BadRate { .. })
        ));
        let o = WelchOptions {
            overlap: 4,
            ..WelchOptions::new(4)
        };
        assert!(matches!(
            welch(&x, 1.0, &o),
            Err(SignalError::OverlapTooLarge { .. })
        ));
        assert!(WelchOptions::from_seconds(0.0, 0.5, 100.0).is_err());
        assert!(WelchOptions::from_seconds(1.0, 1.0, 100.0).is_err());
        let o = WelchOptions::from_seconds(2.0, 0.5, 100.0).unwrap();
        assert_eq!((o.segment_len, o.overlap), (200, 100));
    }

    #[test]
    fn integral_interpolation_and_peaks_on_a_small_grid() {
        let s = grid(&[0.0, 2.0, 2.0, 1.0, 3.0, 0.0]);
        // Trapezoid over bins 0..5: 1 + 2 + 1.5 + 2 + 1.5 = 8.
        assert!((s.integral(0.0, 5.0) - 8.0).abs() < 1e-15);
        // Half of bin 0–1 (area of the triangle 0..0.5 = 0.25) cut by interpolation.
        assert!((s.integral(0.0, 0.5) - 0.25).abs() < 1e-15);
        assert_eq!(s.integral(3.0, 2.0), 0.0);
        assert_eq!(s.interpolate_at(3.5), Some(2.0));
        assert_eq!(s.interpolate_at(5.0), Some(0.0));
        assert_eq!(s.interpolate_at(5.1), None);
        let pk = s.peaks(0.0, 5);
        // Peaks: bin 4 (3.0) and the flat top 1–2 at its middle bin 1 (2.0).
        assert_eq!(pk.len(), 2);
        assert_eq!((pk[0].freq_hz, pk[1].freq_hz), (4.0, 1.0));
        assert_eq!(s.peaks(2.0, 5).len(), 1);
    }
}
