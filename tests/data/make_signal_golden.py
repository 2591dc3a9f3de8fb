#!/usr/bin/env python3
"""Golden data for tests/signal_scipy.rs: scipy.signal's welch, spectrogram and detrend
on deterministic inputs.

Rerun from the repository root:
    python3 tests/data/make_signal_golden.py
It rewrites tests/data/signal_golden.json. Made with scipy 1.17.1 and numpy 2.4.6 (the
versions are also stored in the JSON). The inputs come from numpy's PCG64 with the seed
below; they are stored in the JSON too, so the Rust test never regenerates them.

Floats are written with repr (shortest round-trip form, i.e. full double precision).
"""
import json
import pathlib
import warnings

import numpy as np
import scipy
import scipy.signal as sig

FS_HZ = 200.0
N = 4096
SEED = 20240531

rng = np.random.default_rng(SEED)
t = np.arange(N) / FS_HZ
noise = rng.standard_normal(N)
# Sines (one on a bin of the 256-point grid, one between bins), the noise and a trend.
x = (1.5 * np.sin(2 * np.pi * 12.5 * t)
     + 0.4 * np.sin(2 * np.pi * 31.7 * t + 0.3)
     + 0.5 * noise
     + 0.8 + 0.25 * t)

# scipy's window names: 'hann' and 'boxcar' via get_window (periodic, fftbins=True).
WELCH_CASES = [
    # name, nperseg, noverlap, window, detrend, scaling
    ("hann_256_50_constant_density", 256, 128, "hann", "constant", "density"),
    ("hann_256_0_constant_density", 256, 0, "hann", "constant", "density"),
    ("hann_256_90_linear_density", 256, 230, "hann", "linear", "density"),
    ("hann_255_50_none_density", 255, 127, "hann", False, "density"),
    ("hann_1000_50_linear_spectrum", 1000, 500, "hann", "linear", "spectrum"),
    ("boxcar_256_50_constant_density", 256, 128, "boxcar", "constant", "density"),
    ("boxcar_301_90_none_spectrum", 301, 270, "boxcar", False, "spectrum"),
    ("boxcar_512_0_linear_density", 512, 0, "boxcar", "linear", "density"),
    ("hann_129_0_constant_spectrum", 129, 0, "hann", "constant", "spectrum"),
    ("hann_2048_75_constant_density", 2048, 1536, "hann", "constant", "density"),
]


def floats(a):
    return [float(v) for v in np.asarray(a).ravel()]


def detrend_name(d):
    return "none" if d is False else d


cases = []
for name, nperseg, noverlap, window, detrend, scaling in WELCH_CASES:
    f, p = sig.welch(x, fs=FS_HZ, window=window, nperseg=nperseg, noverlap=noverlap,
                     detrend=detrend, scaling=scaling)
    cases.append(dict(name=name, input="x", segment_len=nperseg, overlap=noverlap,
                      window=window, detrend=detrend_name(detrend), scaling=scaling,
                      freq_hz=floats(f), density=floats(p)))

# A record shorter than the segment: scipy shrinks nperseg to len(x) (with a warning).
short = x[:100]
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    # noverlap=None: scipy refuses an explicit overlap ≥ the shrunk segment; with one
    # segment the overlap does not matter, and the Rust side is given 128 to check that.
    f, p = sig.welch(short, fs=FS_HZ, window="hann", nperseg=256, noverlap=None,
                     detrend="constant", scaling="density")
cases.append(dict(name="short_record_shrinks_segment", input="x_first_100",
                  segment_len=256, overlap=128, window="hann", detrend="constant",
                  scaling="density", freq_hz=floats(f), density=floats(p)))

# Parseval check input: the noise alone, scipy's defaults at 256.
f, p = sig.welch(noise, fs=FS_HZ, nperseg=256)
cases.append(dict(name="noise_hann_256_50_constant_density", input="noise",
                  segment_len=256, overlap=128, window="hann", detrend="constant",
                  scaling="density", freq_hz=floats(f), density=floats(p)))

f, ts, sxx = sig.spectrogram(x, fs=FS_HZ, window="hann", nperseg=128, noverlap=64,
                             detrend="constant", scaling="density", mode="psd")
spectrogram = dict(input="x", segment_len=128, overlap=64, window="hann",
                   detrend="constant", scaling="density", freq_hz=floats(f),
                   times_s=floats(ts),
                   # density[segment][bin], the transpose of scipy's Sxx[bin][segment]
                   density=[floats(col) for col in sxx.T])

seg = x[:1000]
detrend = dict(input="x_first_1000",
               constant=floats(sig.detrend(seg, type="constant")),
               linear=floats(sig.detrend(seg, type="linear")))

golden = dict(
    generator="tests/data/make_signal_golden.py",
    scipy=scipy.__version__, numpy=np.__version__, seed=SEED,
    fs_hz=FS_HZ, x=floats(x), noise=floats(noise),
    welch=cases, spectrogram=spectrogram, detrend=detrend)

out = pathlib.Path(__file__).with_name("signal_golden.json")
# json writes floats with repr: 17 significant digits where needed, exact round trip.
out.write_text(json.dumps(golden, separators=(",", ":")) + "\n")
print(f"wrote {out} ({out.stat().st_size / 1e6:.2f} MB)")
