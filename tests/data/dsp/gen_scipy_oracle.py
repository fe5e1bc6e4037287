"""Generates the SciPy oracle files used by tests/dsp_scipy_oracle.rs (SciPy 1.17.1).

butter_response.csv: |H| in dB relative to |H(f_m)| of scipy.signal.butter band-passes
(prototype order 3 and 2, -3 dB edges at the IEC 61260-1 base-10 band edges, pre-warped by
passing fs) at the rates metrovib's filter bank uses, plus the 12th-order anti-alias low-pass
(cut-off 0.18*R) at unit rate.

welch_psd.csv: scipy.signal.welch of a deterministic test signal (periodic Hann, nperseg=2048,
noverlap=1024, detrend='constant', scaling='density') at fs = 1024 Hz.

Run: python3 gen_scipy_oracle.py   (writes both files next to this script)
"""
import numpy as np
from scipy import signal

rows = ["kind,n,order,rate,f,db"]
for n, rate in [(0, 32.0), (10, 256.0), (20, 1024.0)]:
    fm = 10 ** (n / 10)
    f1, f2 = fm * 10 ** (-1 / 20), fm * 10 ** (1 / 20)
    for order in (3, 2):
        sos = signal.butter(order, [f1, f2], btype="bandpass", fs=rate, output="sos")
        freqs = np.geomspace(fm / 50, rate / 2 * 0.999, 400)
        _, h = signal.sosfreqz(sos, worN=np.append(freqs, fm), fs=rate)
        db = 20 * np.log10(np.abs(h[:-1]) / np.abs(h[-1]))
        rows += [f"bp,{n},{order},{rate},{f:.12g},{d:.9f}" for f, d in zip(freqs, db)]
sos = signal.butter(12, 0.18, btype="lowpass", fs=1.0, output="sos")
freqs = np.linspace(0.001, 0.499, 300)
_, h = signal.sosfreqz(sos, worN=freqs, fs=1.0)
rows += [f"aa,0,12,1.0,{f:.12g},{20 * np.log10(abs(v)):.9f}" for f, v in zip(freqs, h)]
open("butter_response.csv", "w").write("\n".join(rows) + "\n")

fs = 1024.0
t = np.arange(20480) / fs
x = (np.sin(2 * np.pi * 3.3 * t) + 0.5 * np.sin(2 * np.pi * 47.1 * t)
     + 0.01 * np.sin(2 * np.pi * (5 * t + 4 * t * t)) + 0.2).astype(np.float32)
f, g = signal.welch(x.astype(np.float64), fs=fs, window="hann", nperseg=2048, noverlap=1024,
                    detrend="constant", scaling="density")
open("welch_psd.csv", "w").write(
    "k,f,g\n" + "\n".join(f"{k},{fk:.12g},{gk:.12e}" for k, (fk, gk) in enumerate(zip(f, g))) + "\n")
