#!/usr/bin/python3
"""RMS error, percent of the mean stride peak-to-peak and Kadaba's CMC of two kinematics
CSVs, recomputed with numpy from docs/reference.md "Comparison", independently of
`kinelog compare`: the tests compare the program's figures (in the report, in the demo's
summary) with these. The lag is the one input taken from the program (its alignment is
not recomputed).

Usage: metrics.py REF EST TRIM LAG_S     prints one line per quantity:
       quantity rms percent cmc ref_peak_to_peak percent_divisor"""
import math
import sys

import numpy as np


def read_kinematics(path):
    """(times, {quantity: values}) of a kinematics CSV; an empty field is unknown (NaN)."""
    header, rows = None, []
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            fields = line.split(",")
            if header is None:
                header = fields
                continue
            rows.append([float(v) if v else math.nan for v in fields])
    data = np.array(rows)
    return data[:, 0], {name: data[:, k] for k, name in enumerate(header) if k > 0}


def on_grid(times, values, grid):
    """Linear interpolation on a uniform series, NaN outside it (1e-6 sample of slack)."""
    rate = (len(times) - 1) / (times[-1] - times[0])
    pos = (grid - times[0]) * rate
    last = len(times) - 1
    out = np.full(len(grid), math.nan)
    inside = (pos >= -1e-6) & (pos <= last + 1e-6)
    p = np.clip(pos[inside], 0.0, last)
    i = np.minimum(np.floor(p).astype(int), last - 1)
    frac = p - i
    out[inside] = values[i] + frac * (values[i + 1] - values[i])
    return out, rate


def stride_starts(x):
    """Where x rises through its mean after having been a fifth of its range below it."""
    known = x[~np.isnan(x)]
    mean, lo, hi = known.mean(), known.min(), known.max()
    starts, armed = [], False
    for i, v in enumerate(x):
        if math.isnan(v):
            continue
        if v < mean - 0.2 * (hi - lo):
            armed = True
        elif armed and v >= mean:
            starts.append(i)
            armed = False
    return starts


def kadaba_cmc(curves):
    """Kadaba et al. (1989) CMC of N curves over T common times (rows: curves)."""
    n, t = curves.shape
    within = ((curves - curves.mean(axis=0)) ** 2).sum() / (t * (n - 1))
    total = ((curves - curves.mean()) ** 2).sum() / (n * t - 1)
    ratio = within / total
    return math.sqrt(1.0 - ratio) if total > 0 and ratio <= 1.0 else None


def metrics(ref_path, est_path, trim, lag):
    t_ref, ref = read_kinematics(ref_path)
    t_est, est = read_kinematics(est_path)
    rate = min((len(t) - 1) / (t[-1] - t[0]) for t in (t_ref, t_est))
    start = max(t_ref[0], t_est[0] - lag) + trim
    end = min(t_ref[-1], t_est[-1] - lag) - trim
    grid = start + np.arange(int(math.floor((end - start) * rate * (1 + 1e-9))) + 1) / rate
    strides_on = on_grid(t_ref, ref["shank.angle"], grid)[0]
    starts = stride_starts(strides_on)
    out = {}
    for q in ref:
        if q not in est:
            continue
        a = on_grid(t_ref, ref[q], grid)[0]
        b = on_grid(t_est, est[q], grid + lag)[0]
        both = ~np.isnan(a) & ~np.isnan(b)
        if both.sum() < 3:
            continue
        rms = math.sqrt(np.mean((a[both] - b[both]) ** 2))
        p2p = a[both].max() - a[both].min()
        ranges = []
        for s0, s1 in zip(starts, starts[1:]):
            seg = np.where(both[s0:s1], a[s0:s1], math.nan)
            if 2 * np.count_nonzero(~np.isnan(seg)) >= s1 - s0:
                ranges.append(np.nanmax(seg) - np.nanmin(seg))
        basis = np.mean(ranges) if ranges else p2p
        out[q] = (rms, 100.0 * rms / basis, kadaba_cmc(np.vstack([a[both], b[both]])), p2p, basis)
    return out


def close(shown, value, digits):
    """Whether the text `shown` is `value` printed to `digits` significant digits (or as
    'undefined' for None): within half a unit in the last printed place."""
    if value is None or shown == "undefined":
        return value is None and shown == "undefined"
    v = float(shown)
    unit = 10.0 ** (math.floor(math.log10(abs(value))) - digits + 1) if value != 0 else 0.0
    return abs(v - value) <= 0.5 * unit * (1 + 1e-6)


def main():
    ref, est, trim, lag = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
    for q, (rms, percent, cmc, p2p, basis) in metrics(ref, est, trim, lag).items():
        print("%s %.9g %.9g %s %.9g %.9g"
              % (q, rms, percent, "undefined" if cmc is None else "%.9f" % cmc, p2p, basis))
    return 0


if __name__ == "__main__":
    sys.exit(main())
