"""Peer benchmark: the same analysis as `cargo bench --bench dsp -- welch_third_octave` in numpy.

A careful numpy implementation of Hann-window Welch 1/3-octave band levels: one-hour triaxial
signal at 1024 Hz, 16 s windows with 50 % overlap, periodic Hann, rfft of all segments in one
batched call, one-sided PSD scaling 2|X|^2/(N*S2), and band sums through a precomputed
(bins x bands) weight matrix with fractional edge-bin weights (the same rule as metrovib's
`dsp::bandmap`). Single-threaded (set OMP/OPENBLAS threads to 1 before importing numpy).

Usage: python3 tests/bench/numpy_welch.py [--hours 1.0] [--repeat 3] [--window 16]
Prints samples per second (3 axes x samples / wall time) of the best repeat.
"""
import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import numpy as np  # noqa: E402


def band_weights(fs, nfft, n_lo=0, n_hi=24):
    df = fs / nfft
    f = np.arange(nfft // 2 + 1) * df
    w = np.zeros((f.size, n_hi - n_lo + 1))
    for j, n in enumerate(range(n_lo, n_hi + 1)):
        fm = 10.0 ** (n / 10.0)
        f1, f2 = fm * 10 ** (-1 / 20), fm * 10 ** (1 / 20)
        lo = np.maximum(f - df / 2, f1)
        hi = np.minimum(f + df / 2, f2)
        w[:, j] = np.clip(hi - lo, 0, None) / df
    return w


def analyse(x, fs, seg_s=16.0, overlap=0.5, w=None):
    nfft = int(seg_s * fs)
    hop = int(nfft * (1 - overlap))
    win = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(nfft) / nfft)
    s2 = np.sum(win ** 2)
    nseg = 1 + (x.shape[-1] - nfft) // hop
    idx = np.arange(nfft)[None, :] + hop * np.arange(nseg)[:, None]
    out = []
    for axis in x:
        segs = axis[idx] * win
        spec = np.fft.rfft(segs, axis=-1)
        p = (spec.real ** 2 + spec.imag ** 2).mean(axis=0) * (2.0 / (nfft * s2))
        p[0] /= 2
        p[-1] /= 2
        out.append(p @ w)
    return np.array(out)


def peer_args(default_repeat):
    """The command line shared by the peer scripts: --hours, --repeat, --window."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--hours", type=float, default=1.0)
    ap.add_argument("--repeat", type=int, default=default_repeat)
    ap.add_argument("--window", type=float, default=16.0, help="Welch window, s")
    return ap.parse_args()


def test_signal(hours, fs=1024.0):
    """The benches' signal: triaxial standard normal, seed 42, float32."""
    rng = np.random.default_rng(42)
    return rng.standard_normal((3, int(hours * 3600 * fs))).astype(np.float32)


def best_time(repeat, fn):
    """Best wall time of `repeat` calls of fn(), and the last result."""
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main():
    a = peer_args(3)
    fs = 1024.0
    x = test_signal(a.hours, fs)
    n = x.shape[1]
    w = band_weights(fs, int(a.window * fs))
    best, bands = best_time(a.repeat, lambda: analyse(x, fs, seg_s=a.window, w=w))
    print(f"numpy welch 1/3-octave: {3 * n / best / 1e6:.1f} million samples/s "
          f"({a.hours} h triaxial at 1024 Hz, {a.window:g} s windows, best of {a.repeat}: {best:.2f} s); "
          f"band sum check {bands.sum():.4f}")


if __name__ == "__main__":
    main()
