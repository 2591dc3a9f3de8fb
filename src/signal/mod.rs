//! Signal processing for simulated and measured records: spectra (Welch, spectrogram),
//! frequency-response estimates from two spectra, time-domain statistics and the
//! ISO 2631-1 frequency weightings.
//!
//! Welch and the spectrogram follow `scipy.signal` conventions exactly (one-sided,
//! segments stepping by `segment_len − overlap`, trailing partial segment dropped, each
//! segment detrended then windowed) so results can be compared with Python tools; the
//! golden test `tests/signal_scipy.rs` holds them to scipy's numbers. No crate does
//! this trustworthily, so the code is ours, on `realfft`.
//!
//! "Hz" throughout means cycles per unit of the sampling variable: for a spatial signal
//! (a road profile sampled every metre fraction) pass samples per metre as `fs_hz` and
//! read frequencies as cycles/m and densities as unit²/(cycles/m).
//!
//! - [`window`]: Hann (periodic, as scipy's default) and boxcar.
//! - [`detrend`]: remove nothing, the mean or the least-squares line.
//! - [`welch`]: averaged periodogram, [`Spectrum`] and its integrals and peaks.
//! - [`spectrogram`]: one periodogram per segment.
//! - [`rms`]: time-domain mean and RMS.
//! - [`frf`]: |H(f)| from an output and an input spectrum.
//! - [`iso2631`]: Wk/Wd/Wf weightings, the weighting filter and the comfort metrics.

pub mod detrend;
pub mod frf;
pub mod iso2631;
pub mod rms;
pub mod spectrogram;
pub mod welch;
pub mod window;

pub use detrend::{Detrend, detrend};
pub use frf::frf;
pub use iso2631::{Metrics, Weighting};
pub use rms::{mean, rms};
pub use spectrogram::{Spectrogram, spectrogram};
pub use welch::{Peak, Scaling, Spectrum, WelchOptions, welch};
pub use window::Window;

/// Why a signal could not be processed. Every variant is about the caller's input; none
/// is a bug to panic on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    #[error("the signal is empty")]
    Empty,
    #[error("sample {index} is not a finite number ({value})")]
    NonFinite { index: usize, value: f64 },
    #[error("the sampling rate must be a positive finite number, got {fs_hz}")]
    BadRate { fs_hz: f64 },
    #[error("the segment length must be at least 1 sample")]
    ZeroSegment,
    #[error("the overlap ({overlap} samples) must be less than the segment ({segment_len})")]
    OverlapTooLarge { overlap: usize, segment_len: usize },
    #[error("the overlap ratio must be in [0, 1), got {ratio}")]
    BadOverlapRatio { ratio: f64 },
    #[error(
        "the segment duration must be positive and give at least one sample, got {segment_s} s at {fs_hz} Hz"
    )]
    BadSegmentDuration { segment_s: f64, fs_hz: f64 },
    #[error(
        "{weighting:?} weighting needs fs ≥ {min_hz} Hz (2.5 × its band limit f2), got {fs_hz} Hz"
    )]
    RateTooLow {
        weighting: Weighting,
        fs_hz: f64,
        min_hz: f64,
    },
    #[error("FFT failed: {0}")]
    Fft(String),
}

/// `Ok` for a positive finite sampling rate.
pub(crate) fn check_rate(fs_hz: f64) -> Result<(), SignalError> {
    if fs_hz.is_finite() && fs_hz > 0.0 {
        Ok(())
    } else {
        Err(SignalError::BadRate { fs_hz })
    }
}

/// `Ok` for a non-empty signal of finite samples.
pub(crate) fn check_samples(x: &[f64]) -> Result<(), SignalError> {
    if x.is_empty() {
        return Err(SignalError::Empty);
    }
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SignalError::NonFinite {
            index,
            value: x[index],
        }),
        None => Ok(()),
    }
}
