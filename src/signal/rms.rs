//! Time-domain statistics of a record: the numbers a spectrum's integral is checked
//! against (Parseval) and the plain "how big is it" of a signal.

use super::{SignalError, check_samples};

/// Arithmetic mean.
pub fn mean(x: &[f64]) -> Result<f64, SignalError> {
    check_samples(x)?;
    Ok(x.iter().sum::<f64>() / x.len() as f64)
}

/// Root mean square √(Σx²/N), mean included (subtract it first for the AC part).
pub fn rms(x: &[f64]) -> Result<f64, SignalError> {
    check_samples(x)?;
    Ok((x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rms_and_mean_of_small_records() {
        assert_eq!(mean(&[1.0, 2.0, 6.0]), Ok(3.0));
        assert_eq!(rms(&[3.0, -3.0]), Ok(3.0));
        assert_eq!(rms(&[]), Err(SignalError::Empty));
        assert!(matches!(
            mean(&[1.0, f64::NAN]),
            Err(SignalError::NonFinite { index: 1, .. })
        ));
    }
}
