//! Frequency-response magnitude from two auto-spectra, |H(f)| = √(S_out/S_in): the
//! transmissibility of a ride (seat acceleration over road input, say) when only PSDs
//! are at hand. It ignores phase and coherence, so it is an estimate for a linear,
//! noise-free path.

use super::Spectrum;

/// |H| on the output's frequency grid. The input PSD is linearly interpolated onto that
/// grid; bins outside the input's range, or where the input is not positive, are dropped
/// (not zero-filled), so the result may have fewer bins than `output`.
pub fn frf(output: &Spectrum, input: &Spectrum) -> Spectrum {
    let mut h = Spectrum::default();
    for (&f, &out) in output.freq_hz.iter().zip(&output.density) {
        if let Some(inp) = input.interpolate_at(f)
            && inp > 0.0
            && out >= 0.0
            && out.is_finite()
        {
            h.freq_hz.push(f);
            h.density.push((out / inp).sqrt());
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratio_on_output_grid_drops_bins_without_input() {
        let input = Spectrum {
            freq_hz: vec![1.0, 2.0, 3.0],
            density: vec![0.0, 4.0, 2.0],
        };
        let output = Spectrum {
            freq_hz: vec![0.5, 1.0, 1.5, 2.5, 3.5],
            density: vec![1.0, 1.0, 8.0, 27.0, 1.0],
        };
        let h = frf(&output, &input);
        // 0.5 and 3.5 outside the input, 1.0 has zero input; 1.5 → √(8/2), 2.5 → √(27/3).
        assert_eq!(h.freq_hz, vec![1.5, 2.5]);
        assert_eq!(h.density, vec![2.0, 3.0]);
    }
}
