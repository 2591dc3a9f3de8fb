//! Short-time spectra with `scipy.signal.spectrogram` conventions (mode `psd`): the
//! periodograms that [`welch`](super::welch()) would average, kept one per segment, and
//! time-stamped at segment centres. scipy's own defaults differ from Welch's (a Tukey
//! window, 1/8 overlap); pass the options explicitly to compare.

use super::welch::{Plan, for_each_periodogram};
use super::{SignalError, WelchOptions};

/// One one-sided spectrum per segment.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Spectrogram {
    /// Segment centres, s from the first sample: (start + segment_len/2)/fs.
    pub times_s: Vec<f64>,
    pub freq_hz: Vec<f64>,
    /// `density[segment][bin]` (scipy's `Sxx` is the transpose, `[bin][segment]`).
    pub density: Vec<Vec<f64>>,
}

/// The spectrogram of `x` sampled at `fs_hz`; segments and scaling as in
/// [`welch`](super::welch()).
pub fn spectrogram(x: &[f64], fs_hz: f64, opts: &WelchOptions) -> Result<Spectrogram, SignalError> {
    let plan = Plan::new(x, fs_hz, opts)?;
    let mut density = Vec::with_capacity(plan.segments);
    let freq_hz = for_each_periodogram(x, fs_hz, opts, &plan, |_, p| density.push(p.to_vec()))?;
    let half = plan.segment_len as f64 / 2.0;
    let times_s = (0..plan.segments)
        .map(|k| ((k * plan.step) as f64 + half) / fs_hz)
        .collect();
    Ok(Spectrogram {
        times_s,
        freq_hz,
        density,
    })
}
