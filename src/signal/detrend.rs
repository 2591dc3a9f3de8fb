//! Trend removal with `scipy.signal.detrend` semantics: `Constant` subtracts the mean,
//! `Linear` the least-squares straight line through the samples (index as abscissa).
//! Welch applies it per segment, so a slow drift does not leak into the lowest bins.

/// What [`detrend`] removes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Detrend {
    /// Leave the samples alone.
    None,
    /// Subtract the mean (scipy's default for `welch` and `spectrogram`).
    #[default]
    Constant,
    /// Subtract the least-squares line.
    Linear,
}

/// Removes the trend `kind` from `x` in place. An empty slice is left as it is; a single
/// sample becomes zero under `Constant` and `Linear`.
pub fn detrend(x: &mut [f64], kind: Detrend) {
    let n = x.len();
    if n == 0 || kind == Detrend::None {
        return;
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    if kind == Detrend::Constant || n < 2 {
        x.iter_mut().for_each(|v| *v -= mean);
        return;
    }
    // Centred abscissa keeps the normal equations well conditioned for long segments.
    let t_mid = (n - 1) as f64 / 2.0;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, v) in x.iter().enumerate() {
        let t = i as f64 - t_mid;
        sxy += t * (v - mean);
        sxx += t * t;
    }
    let slope = sxy / sxx;
    for (i, v) in x.iter_mut().enumerate() {
        *v -= mean + slope * (i as f64 - t_mid);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_detrend_of_an_exact_line_is_zero() {
        // A line is its own least-squares fit: residuals at rounding level (1e-12 abs).
        let mut x: Vec<f64> = (0..1000).map(|i| 3.5 - 0.02 * i as f64).collect();
        detrend(&mut x, Detrend::Linear);
        assert!(x.iter().all(|v| v.abs() < 1e-12), "{:?}", &x[..4]);
    }

    #[test]
    fn constant_detrend_gives_zero_mean_and_none_keeps_samples() {
        let orig = vec![1.0, 2.0, 4.0, 9.0];
        let mut x = orig.clone();
        detrend(&mut x, Detrend::None);
        assert_eq!(x, orig);
        detrend(&mut x, Detrend::Constant);
        assert_eq!(x, vec![-3.0, -2.0, 0.0, 5.0]);
        let mut one = vec![7.0];
        detrend(&mut one, Detrend::Linear);
        assert_eq!(one, vec![0.0]);
        detrend(&mut [], Detrend::Linear);
    }

    #[test]
    fn linear_detrend_keeps_what_is_orthogonal_to_a_line() {
        // [1, −1, −1, 1] has zero mean and zero slope: it must come back unchanged.
        let mut x = vec![1.0, -1.0, -1.0, 1.0];
        detrend(&mut x, Detrend::Linear);
        assert_eq!(x, vec![1.0, -1.0, -1.0, 1.0]);
    }
}
