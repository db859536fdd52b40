#!/usr/bin/env python3
"""The simulated logger's clock drift recovered end to end (docs/simulated-logger.md, "Clock").

  clock_drift.py train OUT.csv --start S --period T --pulses N --first I
      writes the reference sync train, generated here from docs/sync.md's definition of the
      code (not from the project's table), on the reference clock;
  clock_drift.py check ALIGN.json ADC_DUMP.csv FRAMES.csv REFERENCE.csv --ppm P
                 --temperature C [--drift-tol PPM] [--offset-tol S]
      compares what `kinelog align` recovered with the truth of the simulated world: within
      the acceptance's limits (default 0.1 ppm, 0.1 ms) and within the worst case that the
      session stamps' resolution allows (below).

The truth. Virtual time is the logger's HSE clock, running (1 + e) x reference time with
e = (P + 1.09e-4 ppm/C^3 (C - 25)^3) 1e-6. A session's time s is the logger's time base
minus frame 0's scan centre, so reference = L / (1 + e) = (s + c0) / (1 + e), where c0 is
frame 0's scan centre on the logger's clock: `kinelog align`'s fit
reference = offset + (1 + drift) s has drift = 1 / (1 + e) - 1 and offset = c0 / (1 + e).
c0 comes from the simulator's ADC dump, not from the log: the dump block whose codes sum
to the session's first frame (and whose next blocks give the next frames) is frame 0, and
its 16 scans were triggered at first_trigger_us + k x 625 us, centred 7.5 scan periods
after the first.

The worst case. Each session stamp lies within (-1 us, +60 ns] of its edge (the TIM8
capture's resolution; the reference edges are exact to the nanosecond), so with errors
|e_i| <= 1 us (+1 ns) at session times x_i (align fits reference time against session time:
an error in x acts as (1 + drift) times it in y), the least-squares slope is off by at most
1 us x sum|x_i - xm| / Sxx and the intercept by 1 us x sum|1/n - xm (x_i - xm) / Sxx|:
with x_i the shared pulses' true session times, bounds that no rounding can exceed.
"""
import argparse
import csv
import json
import sys

SCAN_PERIOD_S = 625e-6
SCANS = 16
CHANNELS = 11  # ten sensors and the battery, scan-major in the dump
HSE_CUBIC_PPM_PER_C3 = 1.09e-4
STAMP_ERROR_S = 1.0e-6 + 1e-9  # the capture's (-1 us, +60 ns], and the ns of scheduling


def code_bits(count):
    """docs/sync.md: x^10 + x^7 + 1, Fibonacci form, a right-shifting 10-bit register
    seeded with 1; bit i is the register's low bit, the feedback from stages 0 and 3."""
    reg = 1
    bits = []
    for _ in range(count):
        bits.append(reg & 1)
        fb = (reg ^ (reg >> 3)) & 1
        reg = (reg >> 1) | (fb << 9)
    return bits


def write_train(args):
    bits = code_bits(1023)
    with open(args.out, "w") as f:
        f.write("# sync.period_s: %.9g\n" % args.period)
        f.write("# source: tests/e2e/drift/clock_drift.py (reference clock)\n")
        f.write("time_s,level\n")
        for n in range(args.pulses):
            place = (args.first + n) % 1023
            width = (0.4 if bits[place] else 0.2) * args.period
            t = args.start + n * args.period
            f.write("%.9f,1\n%.9f,0\n" % (t, t + width))
    return 0


def read_frames(path, count):
    """The first `count` frames' ten sensor counts (and battery when present)."""
    rows = []
    with open(path) as f:
        lines = [line for line in f if line.strip() and not line.startswith("#")]
    reader = csv.reader(lines)
    header = next(reader)
    for row in reader:
        rows.append([int(float(v)) for v in row[1:]])
        if len(rows) == count:
            break
    return header, rows


def dump_sums(path):
    out = []
    with open(path) as f:
        reader = csv.reader(line for line in f if not line.startswith("#"))
        header = next(reader)
        for row in reader:
            run, block, queued, first = int(row[0]), int(row[1]), int(row[2]), int(row[3])
            codes = [int(v) for v in row[4:]]
            sums = [sum(codes[s * CHANNELS + c] for s in range(SCANS)) for c in range(CHANNELS)]
            out.append((run, block, queued, first, sums))
    return header, out


def reference_starts(path):
    starts = []
    with open(path) as f:
        lines = [line for line in f if line.strip() and not line.startswith("#")]
    for row in csv.DictReader(lines):
        if row["level"].strip() == "1":
            starts.append(float(row["time_s"]))
    return starts


def worst_case(xs):
    """Bounds on the slope (1/s) and the intercept (s) of a least-squares line when every
    y is off by at most STAMP_ERROR_S."""
    n = len(xs)
    xm = sum(xs) / n
    sxx = sum((x - xm) ** 2 for x in xs)
    slope = STAMP_ERROR_S * sum(abs(x - xm) for x in xs) / sxx
    intercept = STAMP_ERROR_S * sum(abs(1.0 / n - xm * (x - xm) / sxx) for x in xs)
    return slope, intercept


def check(args):
    e = (args.ppm + HSE_CUBIC_PPM_PER_C3 * (args.temperature - 25.0) ** 3) * 1e-6
    with open(args.align) as f:
        fit = json.load(f)
    drift_ppm = fit["drift_ppm"]
    offset_s = fit["offset_s"]
    _, frames = read_frames(args.frames, 20)
    _, blocks = dump_sums(args.dump)
    width = len(frames[0])
    match = [i for i in range(len(blocks) - len(frames))
             if all(blocks[i + k][4][:width] == frames[k] for k in range(len(frames)))]
    if len(match) != 1:
        print("FAIL: %d ADC dump blocks match the session's first %d frames (want 1)"
              % (len(match), len(frames)))
        return 1
    first_trigger_us = blocks[match[0]][3]
    centre_logger_s = first_trigger_us * 1e-6 + (SCANS - 1) / 2.0 * SCAN_PERIOD_S
    true_drift_ppm = (1.0 / (1.0 + e) - 1.0) * 1e6
    true_offset_s = centre_logger_s / (1.0 + e)
    d_err = drift_ppm - true_drift_ppm
    o_err = offset_s - true_offset_s
    # Session time of each reference pulse start: x = reference x (1 + e) - c0; align fits
    # the shared ones (every pulse falls inside the session here).
    xs = [t * (1.0 + e) - centre_logger_s for t in reference_starts(args.reference)]
    xs = [x for x in xs if x >= 0.0]
    if fit.get("shared_pulses") != len(xs):
        print("FAIL: align shared %s pulses, the session saw %d of the reference's"
              % (fit.get("shared_pulses"), len(xs)))
        return 1
    slope_bound, intercept_bound = worst_case(xs)
    # The fit's slope is 1 + drift: its error in ppm is the slope's x 1e6 (to within e).
    drift_bound_ppm = slope_bound * 1e6
    drift_limit = min(args.drift_tol, drift_bound_ppm)
    offset_limit = min(args.offset_tol, intercept_bound)
    print("logger HSE %+.4f ppm against the reference (%+.4f ppm at 25 C, %.1f C)"
          % (e * 1e6, args.ppm, args.temperature))
    print("frame 0: dump block %d of run %d, first trigger %d us (logger), scan centre %.7f s "
          "reference" % (blocks[match[0]][1], blocks[match[0]][0], first_trigger_us,
                         true_offset_s))
    print("drift:  recovered %+.4f ppm, true %+.4f ppm, error %+.4f ppm (acceptance %.3f ppm, "
          "worst case of 1 us stamps over %d pulses spanning %.1f s: %.4f ppm)"
          % (drift_ppm, true_drift_ppm, d_err, args.drift_tol, len(xs), xs[-1] - xs[0],
             drift_bound_ppm))
    print("offset: recovered %.7f s, true %.7f s, error %+.2f us (acceptance %.1f us, worst "
          "case of 1 us stamps: %.2f us)"
          % (offset_s, true_offset_s, o_err * 1e6, args.offset_tol * 1e6, intercept_bound * 1e6))
    print("align: %d shared pulses, residuals rms %.2f us, max %.2f us"
          % (fit["shared_pulses"], fit["residual_rms_s"] * 1e6, fit["residual_max_s"] * 1e6))
    ok = abs(d_err) <= drift_limit and abs(o_err) <= offset_limit
    print("PASS" if ok else "FAIL", "clock drift recovered end to end")
    return 0 if ok else 1


def main():
    p = argparse.ArgumentParser()
    sub = p.add_subparsers(dest="verb", required=True)
    t = sub.add_parser("train")
    t.add_argument("out")
    t.add_argument("--start", type=float, required=True)
    t.add_argument("--period", type=float, required=True)
    t.add_argument("--pulses", type=int, required=True)
    t.add_argument("--first", type=int, default=0)
    c = sub.add_parser("check")
    c.add_argument("align")
    c.add_argument("dump")
    c.add_argument("frames")
    c.add_argument("reference")
    c.add_argument("--ppm", type=float, required=True)
    c.add_argument("--temperature", type=float, default=25.0)
    c.add_argument("--drift-tol", type=float, default=0.1)
    c.add_argument("--offset-tol", type=float, default=1e-4)
    args = p.parse_args()
    return write_train(args) if args.verb == "train" else check(args)


if __name__ == "__main__":
    sys.exit(main())
