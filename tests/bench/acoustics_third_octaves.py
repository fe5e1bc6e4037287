"""Peer benchmark: acoustic-toolbox (the maintained fork of python-acoustics) `third_octaves`.

The same signal as `tests/bench/numpy_welch.py` and `cargo bench --bench dsp` (one-hour
triaxial 1024 Hz standard normal, seed 42) analysed as Welch 1/3-octave band powers: each
16 s segment (50 % overlap, periodic Hann) goes through `acoustic_toolbox.signal.third_octaves`
for the bands 1-250 Hz (n = 0..24), and the band powers (not levels) are averaged over the
segments and divided by mean(w^2) (the scaling of numpy_welch.py). `third_octaves` itself has no
Welch averaging and no window, hence the loop; it does a full complex FFT and a brick-wall
(bins x bands) sum per call.

Usage: pip install acoustic-toolbox; python3 tests/bench/acoustics_third_octaves.py
       [--hours 1.0] [--repeat 1] [--window 16]
Prints samples per second (3 axes x samples / wall time) of the best repeat. Single-threaded.
"""
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import numpy as np  # noqa: E402
from acoustic_toolbox.signal import third_octaves  # noqa: E402
from numpy_welch import best_time, peer_args, test_signal  # noqa: E402 (same directory)

CENTRES = np.array([10.0 ** (n / 10.0) for n in range(0, 25)])


def analyse(x, fs, seg_s, overlap=0.5):
    nfft = int(seg_s * fs)
    hop = int(nfft * (1 - overlap))
    win = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(nfft) / nfft)
    s2_mean = np.mean(win ** 2)  # windowed power / mean(w^2): the same scaling as numpy_welch.py
    out = []
    for axis in x:
        nseg = 1 + (axis.size - nfft) // hop
        acc = np.zeros(CENTRES.size)
        for s in range(nseg):
            seg = axis[s * hop:s * hop + nfft] * win
            _, level = third_octaves(seg, fs, frequencies=CENTRES, ref=1.0)
            acc += 10.0 ** (level / 10.0)
        out.append(acc / (nseg * s2_mean))
    return np.array(out)


def main():
    a = peer_args(1)
    fs = 1024.0
    x = test_signal(a.hours, fs)
    n = x.shape[1]
    best, bands = best_time(a.repeat, lambda: analyse(x, fs, a.window))
    print(f"acoustic-toolbox third_octaves: {3 * n / best / 1e6:.2f} million samples/s "
          f"({a.hours} h triaxial at 1024 Hz, {a.window:g} s Welch windows, best of {a.repeat}: {best:.2f} s); "
          f"band sum check {bands.sum():.4f}")


if __name__ == "__main__":
    main()
