//! The plots' axes: one coordinate type for linear and log10 scales, with ticks at
//! decades (or 1-2-5 steps) labelled readably, and the fit of an axis to the data.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use std::ops::Range;

/// One axis, linear or log10, over `lo..hi` (both > 0 when `log`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
}

impl Axis {
    /// The value in the axis' own linear space (log10 on a log axis).
    pub(super) fn to_lin(self, v: f64) -> f64 {
        if self.log { v.log10() } else { v }
    }

    pub(super) fn value_of_lin(self, u: f64) -> f64 {
        if self.log { 10f64.powf(u) } else { u }
    }

    /// Whether `v` can be shown on this axis at all.
    pub(super) fn accepts(self, v: f64) -> bool {
        v.is_finite() && (!self.log || v > 0.0)
    }

    pub(super) fn lin_range(self) -> (f64, f64) {
        (self.to_lin(self.lo), self.to_lin(self.hi))
    }

    /// Major ticks (≤ `max` of them) and, if `minor`, the minor ticks as well.
    pub(super) fn ticks(self, max: usize, minor: bool) -> Vec<f64> {
        if max == 0 {
            return Vec::new();
        }
        if self.log {
            let (a, b) = self.lin_range();
            let (k0, k1) = (a.ceil() as i32, b.floor() as i32);
            let decades = (k1 - k0 + 1).max(0) as usize;
            if decades >= 2 {
                let every = decades.div_ceil(max).max(1) as i32;
                if every == 1 {
                    let mantissas: &[u32] = if minor {
                        &[1, 2, 3, 4, 5, 6, 7, 8, 9]
                    } else {
                        &[1]
                    };
                    return self.log_ticks(a.floor() as i32, k1, 1, mantissas);
                }
                // Every `every`-th decade, at multiples of it (1e-6, 1e-4, …).
                let first = k0 + (every - k0.rem_euclid(every)) % every;
                return self.log_ticks(first, k1, every, &[1]);
            }
            // Less than two decades: 1-2-5 steps, else fall back to linear ticks.
            let t = self.log_ticks(a.floor() as i32, k1, 1, &[1, 2, 5]);
            if t.len() >= 2 && t.len() <= max {
                return t;
            }
        }
        linear_ticks(self.lo, self.hi, max, minor)
    }

    /// m·10^k within the range for k = k0, k0 + every, … ≤ k1.
    fn log_ticks(self, k0: i32, k1: i32, every: i32, mantissas: &[u32]) -> Vec<f64> {
        let mut t = Vec::new();
        let mut k = k0;
        while k <= k1 {
            for &m in mantissas {
                // Parsing "me k" gives the double nearest to m·10^k (powi drifts: 9.99e-5).
                if let Ok(v) = format!("{m}e{k}").parse::<f64>()
                    && v >= self.lo * (1.0 - 1e-12)
                    && v <= self.hi * (1.0 + 1e-12)
                {
                    t.push(v);
                }
            }
            k += every;
        }
        t
    }
}

/// Multiples of the smallest 1-2-5 step giving at most `max` ticks in lo..hi; with
/// `minor`, that step subdivided (by 5, or 4 for a 2-step).
fn linear_ticks(lo: f64, hi: f64, max: usize, minor: bool) -> Vec<f64> {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) || max == 0 {
        return Vec::new();
    }
    let mut exp = (span / max as f64).log10().floor() as i32 - 1;
    let (step, mantissa) = loop {
        let p = 10f64.powi(exp);
        let found = [1.0, 2.0, 5.0]
            .into_iter()
            .find(|m| ((hi / (m * p)).floor() - (lo / (m * p)).ceil() + 1.0) <= max as f64);
        if let Some(m) = found {
            break (m * p, m);
        }
        exp += 1;
    };
    let step = if minor {
        step / if mantissa == 2.0 { 4.0 } else { 5.0 }
    } else {
        step
    };
    let (i0, i1) = ((lo / step).ceil() as i64, (hi / step).floor() as i64);
    (i0..=i1).map(|i| tidy(i as f64 * step)).collect()
}

/// Rounds away binary noise (0.30000000000000004 → 0.3) by a round trip through 12
/// significant digits.
fn tidy(v: f64) -> f64 {
    format!("{v:.11e}").parse().unwrap_or(v)
}

/// A tick label: plain decimals from 0.001 to 99999, else "2.5e-5" style, without
/// trailing zeros.
pub fn tick_label(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        let s = format!("{v:.6}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        let s = format!("{v:.3e}");
        match s.split_once('e') {
            Some((m, e)) => {
                let m = if m.contains('.') {
                    m.trim_end_matches('0').trim_end_matches('.')
                } else {
                    m
                };
                format!("{m}e{e}")
            }
            None => s,
        }
    }
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, (p0, p1): (i32, i32)) -> i32 {
        let (a, b) = self.lin_range();
        let t = ((self.to_lin(*v) - a) / (b - a)).clamp(-4.0, 5.0);
        let t = if t.is_nan() { 0.0 } else { t };
        (p0 as f64 + t * (p1 - p0) as f64).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            // Light grid lines: the minor ticks (the major ones are drawn over them).
            let t = self.ticks(hint.bold_points(), true);
            if t.len() <= hint.max_num_points() {
                t
            } else {
                Vec::new()
            }
        } else {
            self.ticks(hint.max_num_points(), false)
        }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

/// The axis fitted to `values` (those the axis accepts), padded by 4 % of the span in
/// the axis' own space; a degenerate span is widened to a decade (log) or ±1 (linear).
pub(super) fn fit_axis(values: impl Iterator<Item = f64>, log: bool) -> Axis {
    let probe = Axis {
        lo: 1.0,
        hi: 10.0,
        log,
    };
    let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|&v| probe.accepts(v)) {
        let u = probe.to_lin(v);
        a = a.min(u);
        b = b.max(u);
    }
    if a > b {
        return if log {
            probe
        } else {
            Axis {
                lo: 0.0,
                hi: 1.0,
                log,
            }
        };
    }
    if b - a <= f64::EPSILON * a.abs().max(1.0) {
        let half = if log { 0.5 } else { 1.0f64.max(a.abs() * 0.1) };
        a -= half;
        b += half;
    }
    let pad = 0.04 * (b - a);
    Axis {
        lo: probe.value_of_lin(a - pad),
        hi: probe.value_of_lin(b + pad),
        log,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(1e-5), "1e-5");
        assert_eq!(tick_label(2.5e-7), "2.5e-7");
        assert_eq!(tick_label(0.001), "0.001");
        assert_eq!(tick_label(0.30000000000000004), "0.3");
        assert_eq!(tick_label(100.0), "100");
        assert_eq!(tick_label(1e6), "1e6");
        assert_eq!(tick_label(0.0), "0");
    }

    #[test]
    fn log_ticks_are_exact_decades() {
        let a = Axis {
            lo: 3e-6,
            hi: 0.2,
            log: true,
        };
        assert_eq!(a.ticks(10, false), vec![1e-5, 1e-4, 1e-3, 1e-2, 1e-1]);
        // Within one decade: 1-2-5 steps.
        let b = Axis {
            lo: 1.5,
            hi: 30.0,
            log: true,
        };
        assert_eq!(b.ticks(10, false), vec![2.0, 5.0, 10.0, 20.0]);
        let c = Axis {
            lo: -0.1,
            hi: 1.05,
            log: false,
        };
        assert_eq!(c.ticks(8, false), vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
    }
}
