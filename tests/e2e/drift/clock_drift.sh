#!/bin/sh
# End to end: a simulated logger whose HSE crystal runs +37.5 ppm fast at 25 C, at 5 C (the
# AT-cut cubic adds -0.872 ppm), records a session while a reference sync train (2 Hz, 80
# pulses, on the reference clock) drives its SYNC input; the session is downloaded from the
# flash image over the emulated USB bus, and `kinelog align` on the downloaded file must
# recover the drift within 0.1 ppm and the offset within 0.1 ms of the simulated world's
# truth (clock_drift.py), and within what 1 us stamps allow in the worst case.
#
# Length: the stamps are good to (-1 us, +60 ns], so a least-squares slope over evenly
# spaced pulses spanning D seconds is off by at most 3 x 1 us / D; for 0.1 ppm, D >= 30 s.
# The train spans 39.5 s (worst case 0.08 ppm; the expected error, independent uniform
# stamp errors, is 1 us / (D sqrt(n)) = 0.003 ppm).
set -eu
bin=$1 python=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
ppm=37.5 temperature=5
rm -rf "$work" && mkdir -p "$work" && cd "$work"
"$python" "$here/clock_drift.py" train reference_sync.csv --start 3.0000004 --period 0.5 \
    --pulses 80 --first 300
"$bin/kinelog-sim" synth -o synth.csv --seconds 60
"$bin/kinelog-sim" record --capture synth.csv --flash flash.img --sync-edges reference_sync.csv \
    --clock-ppm "$ppm" --temperature "$temperature" --press 1 --press 46 --duration 47 \
    --dump-adc adc.csv
"$bin/kinelog-sim" attach --image flash.img -- "$bin/kinelog" download -o out > download.out 2>&1 ||
    { cat download.out; exit 1; }
test -f out/session-1/session.klog
"$bin/kinelog" align out/session-1/session.klog reference_sync.csv
"$bin/kinelog" align out/session-1/session.klog reference_sync.csv --json > align.json
"$bin/kinelog" export --counts -o frames.csv out/session-1/session.klog
"$python" "$here/clock_drift.py" check align.json adc.csv frames.csv reference_sync.csv \
    --ppm "$ppm" --temperature "$temperature"
