#!/usr/bin/env bash
# Sets up, builds and runs the main job end to end on the simulated logger: a simulated
# subject's strips are calibrated with the paper's +-1 g poses and gyro rotations; the
# subject stands quietly, then walks the paper's five treadmill speeds while the simulated
# KL-1 logger records each trial as a session (a button press starts and one stops each);
# the sessions are downloaded over the emulated USB bus with `kinelog download` into one
# session directory each, are calibrated, turned into kinematics by the method of Mayagoitia
# et al. (2002) and compared with the simulator's truth as the paper compared with its
# optical system (Table 2: RMS, % of peak-to-peak, CMC); one HTML report holds it all.
#
# Usage: scripts/demo.sh [OUTPUT_DIR]   (default out/demo; rewritten on every run)
# With KINELOG_DEMO_BIN=DIR it uses the programs already built in DIR and skips the
# setup and the build (what the test `demo.end_to_end` does after the build).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/demo}
seed=${KINELOG_DEMO_SEED:-7}
speeds=(1.4 2.1 2.7 3.6 4.6)
press_s=0.5   # the button press that starts each trial's session, in the trial's time
stand_s=6     # the subject stands still this long at the start of each trial (the static period)
# The gyro offsets are re-zeroed over this much of the standing: a longer average than the
# default 2 s window lowers the offset error that integration turns into angle drift.
static_window_s=4

if [ -n "${KINELOG_DEMO_BIN:-}" ]; then
    bin=$KINELOG_DEMO_BIN
    for p in kinelog kinelog-sim; do
        [ -x "$bin/$p" ] || { echo "demo: KINELOG_DEMO_BIN: no $bin/$p" >&2; exit 1; }
    done
else
    ./scripts/setup.sh
    cmake --preset default >/dev/null
    cmake --build --preset default -j "$(nproc)" >/dev/null
    bin=build/bin
fi

rm -rf "$out"
mkdir -p "$out/trials" "$out/sessions"
echo "== 1. calibration: +-1 g poses per strip, a static gyro capture, 90 and 180 deg rotations"
"$bin/kinelog-sim" calibration-captures -d "$out/calibration" --seed "$seed" >/dev/null
"$bin/kinelog" calibrate "$out"/calibration/*.csv -o "$out/calibration.json"

echo "== 2. recording: quiet standing, then each speed on the treadmill, one session per trial"
image="$out/logger-flash.img"
first=1
for speed in "${speeds[@]}"; do
    trial="$out/trials/walk-${speed}kmh"
    "$bin/kinelog-sim" walk --speed "$speed" --seed "$seed" --duration 40 --stand "$stand_s" \
        -o "$trial.capture.csv" --truth "$trial.truth.csv" --truth-lowpass 3 >/dev/null
    # The logger records the trial from the press at $press_s to a press 0.5 s before its end.
    cont=()
    [ "$first" = 1 ] || cont=(--continue)
    first=0
    "$bin/kinelog-sim" record --capture "$trial.capture.csv" --flash "$image" "${cont[@]}" \
        --subject SIM-07 --leg right --press "$press_s" 39.5 --quiet
    echo "   $speed km/h: 40 s recorded"
done

echo "== 3. download over the emulated USB bus (kinelog-sim attach runs kinelog download against it)"
# `kinelog download` makes one session directory per session (session.klog, session.json).
"$bin/kinelog-sim" attach --image "$image" -- "$bin/kinelog" download -o "$out/sessions"
mapfile -t sessions < <(ls -d "$out"/sessions/session-* | sort -t- -k2 -n)
if [ "${#sessions[@]}" -ne "${#speeds[@]}" ]; then
    echo "demo: expected ${#speeds[@]} sessions, downloaded ${#sessions[@]}" >&2
    exit 1
fi

echo "== 4. per session: the calibration, kinematics, comparison with the truth"
summary="$out/summary.txt"
: > "$summary"
for i in "${!speeds[@]}"; do
    speed=${speeds[$i]}
    dir=${sessions[$i]}
    # The truth is on the trial's clock; the session's starts at the press.
    awk -F, -v t0="$press_s" 'BEGIN { OFS = "," }
        /^#/ || /^time_s/ { print; next }
        $1 + 1e-9 >= t0 { $1 = sprintf("%.4f", $1 - t0); print }' \
        "$out/trials/walk-${speed}kmh.truth.csv" > "$dir/reference.csv"
    "$bin/kinelog" kinematics "$dir" -c "$out/calibration.json" --static-window "$static_window_s" 2>/dev/null
    "$bin/kinelog" compare "$dir/reference.csv" "$dir/kinematics.csv" --trim 1 --json -o "$dir/compare.json"
    {
        echo "--- $speed km/h ($(basename "$dir"))"
        "$bin/kinelog" compare "$dir/reference.csv" "$dir/kinematics.csv" --trim 1 --paper "$speed" |
            sed -n '/^the paper/,$p'
    } >> "$summary"
done

echo "== 5. report"
report=$("$bin/kinelog" report "${sessions[@]}" --speed "${speeds[@]}" --trim 1 -q \
    --title "kinelog demo: simulated subject, five treadmill speeds" -o "$out/report.html")
echo
echo "== summary: sensors against the simulated truth (units rad, rad/s, m/s^2, rad/s^2)"
cat "$summary"
echo
echo "Sessions (downloaded, one directory each): $out/sessions"
echo "Report: $report"
