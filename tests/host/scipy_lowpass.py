#!/usr/bin/python3
"""The kinematics acceptance's filtered truth, made by scipy rather than by the project's
own filter: every column but the first (time) of a kinematics CSV low-passed by
scipy.signal.sosfiltfilt (its defaults: odd padding, 3 x ntaps) with
scipy.signal.butter(ORDER, FC, fs=rate, output='sos'), the rate taken from the time column.
Metadata lines ("# ...") and the header are copied, one metadata line is added; the time
field of each row is copied as written.
Usage: scipy_lowpass.py IN.csv OUT.csv FC_HZ [ORDER (6)]"""
import sys

import numpy as np
from scipy import signal


def main():
    src, dst, fc = sys.argv[1], sys.argv[2], float(sys.argv[3])
    order = int(sys.argv[4]) if len(sys.argv) > 4 else 6
    meta, header, times, rows = [], None, [], []
    with open(src, encoding="utf-8") as f:
        for line in f:
            line = line.rstrip("\n")
            if not line:
                continue
            if line.startswith("#"):
                meta.append(line)
            elif header is None:
                header = line
            else:
                fields = line.split(",")
                times.append(fields[0])
                rows.append([float(v) for v in fields[1:]])
    if header is None or len(rows) < 2:
        print("%s: no rows to filter" % src)
        return 1
    t = np.array([float(v) for v in times])
    fs = (len(t) - 1) / (t[-1] - t[0])
    sos = signal.butter(order, fc, fs=fs, output="sos")
    filtered = signal.sosfiltfilt(sos, np.array(rows), axis=0)
    with open(dst, "w", encoding="utf-8") as out:
        for line in meta:
            out.write(line + "\n")
        out.write("# truth_lowpass: %g Hz, order %d, zero phase (scipy %s)\n"
                  % (fc, order, __import__("scipy").__version__))
        out.write(header + "\n")
        for time, row in zip(times, filtered):
            out.write(time + "," + ",".join(repr(float(v)) for v in row) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
