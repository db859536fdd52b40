#!/usr/bin/python3
"""The offline kinematics pipeline in numpy/scipy, for the peer figure of
kinelog-bench-kinematics: the same steps on the same recording (the capture CSV the
benchmark writes, its walking part repeated to the requested duration).

Steps: calibration to physical units, static period (quietest 2 s window, hop 0.5 s),
gyro re-zero, trapezoidal integration, the integration constant of Eq. 7, sosfiltfilt
(butter 6, 3 Hz) of all twelve channels, Eq. 2-4, knee acceleration, every 2nd sample.

Usage: kinematics_numpy.py CAPTURE.csv CALIBRATION.txt PREFIX_FRAMES TOTAL_FRAMES
Prints: frames_per_s=<x> peak_rss_mib=<y> seconds=<z> checksum=<c>
"""
import resource
import sys
import time

import numpy as np
from scipy.integrate import cumulative_trapezoid
from scipy.signal import butter, sosfiltfilt

cap_path, cal_path, prefix, total = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
raw = np.loadtxt(cap_path, delimiter=",", comments="#", skiprows=1, ndmin=2)
cal = np.loadtxt(cal_path)  # rows: offset gain per capture channel; shank r1 r2; thigh r1 r2; g 0
fs = 1.0 / (raw[1, 0] - raw[0, 0])
volts_chunk = raw[:, 1:]
loop = volts_chunk[prefix:]
reps = (total - prefix + len(loop) - 1) // len(loop)
volts = np.concatenate([volts_chunk[:prefix], np.tile(loop, (reps, 1))])[:total]
del raw

t0 = time.perf_counter()
offset, gain = cal[:10, 0], cal[:10, 1]
geo = [cal[10, 0], cal[10, 1], cal[11, 0], cal[11, 1]]
g = cal[12, 0]
phys = (volts - offset) * gain  # (N, 10)
n = len(phys)
W = int(round(2.0 * fs))
hop = W // 4
# Static period: per hop window, gyro rms about the mean and gravity check.
starts = np.arange(0, n - W + 1, hop)
def win_stats(x):
    c = np.concatenate([[0.0], np.cumsum(x)])
    c2 = np.concatenate([[0.0], np.cumsum(x * x)])
    s = c[starts + W] - c[starts]
    s2 = c2[starts + W] - c2[starts]
    m = s / W
    return m, np.sqrt(np.maximum(s2 / W - m * m, 0.0))
score = np.zeros(len(starts))
ok = np.ones(len(starts), dtype=bool)
means = []
for seg in range(2):
    b = seg * 5
    m, sd = win_stats(phys[:, b + 4])
    means.append(m)
    score += sd
    for p in range(2):
        mag = np.hypot(phys[:, b + 2 * p], phys[:, b + 2 * p + 1])
        mm, _ = win_stats(mag)
        ok &= np.abs(mm / g - 1.0) <= 0.10
score[~ok] = np.inf
best = int(np.argmin(score))
a = starts[best]
sos = butter(6, 3.0, fs=fs, output="sos")
chans = []
angles = []
for seg in range(2):
    b = seg * 5
    w = phys[:, b + 4] - means[seg][best]
    integ = cumulative_trapezoid(w, dx=1.0 / fs, initial=0.0)
    st = slice(a, a + W)
    mt = (phys[st, b].mean() + phys[st, b + 2].mean()) / 2
    mr = (phys[st, b + 1].mean() + phys[st, b + 3].mean()) / 2
    off = np.arctan2(mt, mr) - integ[st].mean()
    f = [sosfiltfilt(sos, phys[:, b + k]) for k in range(4)] + [sosfiltfilt(sos, w)]
    angles.append(sosfiltfilt(sos, integ) + off)
    chans.append(f)
out = {}
for seg, name in enumerate(("shank", "thigh")):
    r1, r2 = geo[2 * seg], geo[2 * seg + 1]
    t1, r1s, t2, r2s, om = chans[seg]
    out[name + ".alpha"] = (t2 - t1) / (r2 - r1)
    out[name + ".omega"] = om
    out[name + ".angle"] = angles[seg]
    if seg == 0:
        s0t = (r2 * t1 - r1 * t2) / (r2 - r1)
        s0r = (r2 * r1s - r1 * r2s) / (r2 - r1)
        phi = angles[0]
        at = s0t - g * np.sin(phi)
        ar = s0r - g * np.cos(phi)
        out["knee.acc_t"], out["knee.acc_r"] = at, ar
        out["knee.acc_x"] = at * np.cos(phi) - ar * np.sin(phi)
        out["knee.acc_y"] = at * np.sin(phi) + ar * np.cos(phi)
out["knee.angle"] = out["thigh.angle"] - out["shank.angle"]
step = int(round(fs / 50.0))
dec = {k: v[::step] for k, v in out.items()}
seconds = time.perf_counter() - t0
checksum = float(np.mean(dec["shank.angle"]))
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
print("frames_per_s=%.6g peak_rss_mib=%.1f seconds=%.3f checksum=%.17g" % (n / seconds, peak, seconds, checksum))
