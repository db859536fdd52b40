#!/usr/bin/python3
"""The numbers in a report are the comparison of its two CSVs, recomputed here with numpy
(metrics.py, from docs/reference.md) rather than by the program: each row's RMS, % p2p, CMC
and the peak-to-peak it divides by in the report's table equal the recomputed figures to
the report's printed precision. The one figure taken from the program is the alignment's lag
(`kinelog compare --json`, which must be the one the report prints).
Usage: KINELOG REPORT REF EST TRIM [TRIAL]. Exit 0 when all agree."""
import json
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import metrics  # noqa: E402


def main():
    kinelog, report, ref, est, trim = sys.argv[1:6]
    trial = sys.argv[6] if len(sys.argv) > 6 else None  # the trial's label, for a page of several
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "compare.json")
        subprocess.run([kinelog, "compare", ref, est, "--trim", trim, "--json", "-o", out],
                       check=True, capture_output=True)
        with open(out, encoding="utf-8") as f:
            comparison = json.load(f)
    lag, rate = comparison["lag_s"], comparison["rate_hz"]
    html = open(report, encoding="utf-8").read()
    if trial is not None:
        start = html.find('<table class=comparison data-trial="%s">' % trial)
        if start < 0:
            print("no comparison table of trial '%s' in %s" % (trial, report))
            return 1
        html = html[html.rfind("<p class=note>Aligned on", 0, start):html.find("</table>", start)]
    bad = 0
    m = re.search(r"estimate lag ([-+0-9.]+) s", html)
    if not m or float(m.group(1)) != round(lag, 4):
        print("FAIL lag: compare %.6f s, report %s" % (lag, m and m.group(1)))
        bad += 1
    print("lag %+.6f s (%.2f samples at %g Hz), from kinelog compare" % (lag, lag * rate, rate))
    shown = {}
    for m in re.finditer(r'<tr data-quantity="([^"]+)">.*?<td class=rms>([^<]*)</td><td class=percent>([^<]*)'
                         r'</td><td class=cmc>([^<]*)</td><td class=p2p>([^<]*)</td>', html):
        shown[m.group(1)] = (m.group(2), m.group(3), m.group(4), m.group(5))
    computed = metrics.metrics(ref, est, float(trim), lag)
    if not computed or not shown:
        print("nothing to compare: %d rows recomputed, the report shows %d" % (len(computed), len(shown)))
        return 1
    for q, (rms, percent, cmc, _, p2p) in computed.items():
        s = shown.get(q)
        # The report prints RMS and the percent's divisor (the mean stride peak-to-peak, or the
        # trial's without strides) to 6 significant digits, % to 3, CMC to 4 decimals.
        ok = (s is not None and metrics.close(s[0], rms, 6) and metrics.close(s[1], percent, 3)
              and (s[2] == "undefined" if cmc is None else s[2] != "undefined"
                   and abs(float(s[2]) - cmc) <= 0.5e-4 * (1 + 1e-6))
              and metrics.close(s[3], p2p, 6))
        bad += not ok
        print(("ok   " if ok else "FAIL ") + "%-12s numpy %.6g %.3g %s %.6g  report %s"
              % (q, rms, percent, "undefined" if cmc is None else "%.4f" % cmc, p2p, s))
    if set(shown) != set(computed):
        print("FAIL rows differ: recomputed %s, report %s" % (sorted(computed), sorted(shown)))
        bad += 1
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
