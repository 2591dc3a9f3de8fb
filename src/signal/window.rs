//! Segment windows. Hann is *periodic* (the DFT-even form, N+1-point symmetric Hann with
//! the last point dropped), which is what `scipy.signal.get_window('hann', n)` and hence
//! `scipy.signal.welch` use; a symmetric one would shift the density scaling slightly.

use std::f64::consts::PI;

/// The taper applied to each segment before its FFT.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Window {
    /// Periodic Hann: w[n] = ½ − ½·cos(2πn/N), n = 0..N−1.
    #[default]
    Hann,
    /// Rectangular: all ones (no taper).
    Boxcar,
}

impl Window {
    /// The `n` window values. A 1-point window is `[1.0]` for either kind (as scipy).
    pub fn values(self, n: usize) -> Vec<f64> {
        match self {
            _ if n == 1 => vec![1.0],
            Window::Boxcar => vec![1.0; n],
            Window::Hann => (0..n)
                .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / n as f64).cos())
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn periodic_hann_is_symmetric_about_n_over_2_and_starts_at_zero() {
        // Exact properties of the periodic form: w[0] = 0, w[N/2] = 1, w[k] = w[N−k].
        for n in [8usize, 9, 64] {
            let w = Window::Hann.values(n);
            assert_eq!(w.len(), n);
            assert_eq!(w[0], 0.0);
            for k in 1..n {
                assert!((w[k] - w[n - k]).abs() < 1e-15, "n={n} k={k}");
            }
        }
        assert!((Window::Hann.values(8)[4] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn hann_sum_is_half_n_and_boxcar_is_ones() {
        // Σ periodic Hann = N/2 exactly (the cosine sums to zero over a full period).
        let w = Window::Hann.values(100);
        assert!((w.iter().sum::<f64>() - 50.0).abs() < 1e-12);
        assert_eq!(Window::Boxcar.values(3), vec![1.0; 3]);
        assert_eq!(Window::Hann.values(1), vec![1.0]);
        assert!(Window::Hann.values(0).is_empty());
    }
}
