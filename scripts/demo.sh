#!/usr/bin/env bash
# Sets up, builds and runs the main job end to end on the simulated logger: the simulated
# KL-1 logger records the paper's +-1 g poses and gyro rotations of a subject's strips, one
# short session each; the subject stands quietly, then walks the paper's five treadmill
# speeds, each trial a session (a button press starts and one stops each); the sessions
# are downloaded over the emulated USB bus with `kinelog download` into one session
# directory each; the pose sessions give the calibration (`kinelog calibrate`), and the
# walking sessions are turned into kinematics by the method of Mayagoitia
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
echo "== 1. calibration poses, each recorded on the logger as a short session between two presses"
echo "   (+-1 g per strip, the strips still, 90 and 180 deg rotations about the gyro axis)"
image="$out/logger-flash.img"
"$bin/kinelog-sim" calibration-captures -d "$out/calibration" --seed "$seed" >/dev/null
recorded=0
poses=()   # what `kinelog calibrate` is told of each pose session: DIR=STRIP:POSE[:DEG]
record() { # record CAPTURE from a press 0.2 s in to a press 0.2 s before its end
    local end cont=()
    end=$(awk -F, '/^[0-9]/ { t = $1 } END { printf "%.2f", t - 0.2 }' "$1")
    [ "$recorded" = 0 ] || cont=(--continue)
    "$bin/kinelog-sim" record --capture "$1" --flash "$image" "${cont[@]}" \
        --subject SIM-07 --leg right --press 0.2 "$end" --quiet
    recorded=$((recorded + 1))
}
meta() { sed -n "s/^# calibration\.$1: //p" "$2"; }
for capture in "$out"/calibration/*.csv; do
    record "$capture"
    deg=$(meta rotation_deg "$capture")
    poses+=("$out/sessions/session-$recorded=$(meta strip "$capture"):$(meta pose "$capture")${deg:+:$deg}")
done
echo "   ${#poses[@]} pose sessions recorded"

echo "== 2. recording: quiet standing, then each speed on the treadmill, one session per trial"
walks=()
for speed in "${speeds[@]}"; do
    trial="$out/trials/walk-${speed}kmh"
    "$bin/kinelog-sim" walk --speed "$speed" --seed "$seed" --duration 40 --stand "$stand_s" \
        -o "$trial.capture.csv" --truth "$trial.truth.csv" --truth-lowpass 3 >/dev/null
    # The logger records the trial from the press at $press_s to a press 0.5 s before its end.
    "$bin/kinelog-sim" record --capture "$trial.capture.csv" --flash "$image" --continue \
        --subject SIM-07 --leg right --press "$press_s" 39.5 --quiet
    recorded=$((recorded + 1))
    walks+=("$out/sessions/session-$recorded")
    echo "   $speed km/h: 40 s recorded"
done

echo "== 3. download over the emulated USB bus (kinelog-sim attach runs kinelog download against it)"
# `kinelog download` makes one session directory per session (session.klog, session.json).
"$bin/kinelog-sim" attach --image "$image" -- "$bin/kinelog" download -q -o "$out/sessions" >/dev/null
count=$(ls -d "$out"/sessions/session-* | wc -l)
if [ "$count" -ne "$recorded" ]; then
    echo "demo: recorded $recorded sessions, downloaded $count" >&2
    exit 1
fi
echo "   $count sessions downloaded into $out/sessions"

echo "== 4. calibration from the downloaded pose sessions, into every walking session"
"$bin/kinelog" calibrate "${poses[@]}" -o "$out/calibration.json" "${walks[@]/#/--into=}" |
    grep -v '^wrote .*/session-'

echo "== 5. per walking session: kinematics, comparison with the truth"
summary="$out/summary.txt"
: > "$summary"
angles=()
# The three angles' RMS against the session's reference, for the angles table.
rms_of() {
    "$bin/kinelog" compare "$dir/reference.csv" "$1" --trim 1 -q shank.angle -q thigh.angle \
        -q knee.angle | awk '$1 ~ /\.angle$/ { printf " %8.4f", $4 }'
}
for i in "${!speeds[@]}"; do
    speed=${speeds[$i]}
    dir=${walks[$i]}
    # The truth is on the trial's clock; the session's starts at the press.
    awk -F, -v t0="$press_s" 'BEGIN { OFS = "," }
        /^#/ || /^time_s/ { print; next }
        $1 + 1e-9 >= t0 { $1 = sprintf("%.4f", $1 - t0); print }' \
        "$out/trials/walk-${speed}kmh.truth.csv" > "$dir/reference.csv"
    "$bin/kinelog" kinematics "$dir" --static-window "$static_window_s" 2>/dev/null
    "$bin/kinelog" compare "$dir/reference.csv" "$dir/kinematics.csv" --trim 1 --json -o "$dir/compare.json"
    {
        echo "--- $speed km/h ($(basename "$dir"))"
        "$bin/kinelog" compare "$dir/reference.csv" "$dir/kinematics.csv" --trim 1 --paper "$speed" |
            sed -n '/^the paper/,$p'
    } >> "$summary"
    # The paper's angles (the gyro integrated from the static period) beside the default
    # fused ones, for contrast: on a trial of seconds both hold; over hours only the fused.
    "$bin/kinelog" kinematics "$dir" --static-window "$static_window_s" --angle paper \
        -o "$dir/kinematics-paper-angles.csv" 2>/dev/null
    angles+=("$(printf '%-5s' "$speed")$(rms_of "$dir/kinematics.csv")   $(rms_of "$dir/kinematics-paper-angles.csv")")
done

echo "== 6. report"
report=$("$bin/kinelog" report "${walks[@]}" --speed "${speeds[@]}" --trim 1 -q \
    --title "kinelog demo: simulated subject, five treadmill speeds" -o "$out/report.html")
echo
echo "== summary: sensors against the simulated truth (units rad, rad/s, m/s^2, rad/s^2)"
cat "$summary"
echo
echo "== angles: RMS against the truth (rad), fused (the default) and the paper's (--angle paper)"
echo "      ------------ fused -----------   ------------ paper -----------"
echo "km/h     shank    thigh     knee      shank    thigh     knee"
printf '%s\n' "${angles[@]}"
echo
echo "Sessions (downloaded, one directory each): $out/sessions"
echo "Report: $report"
