#!/usr/bin/env bash
# Sets up, builds and runs the main job: a simulated subject is calibrated with the
# paper's +-1 g poses and gyro rotations, then walks the paper's five treadmill speeds;
# each trial's sensor signals go through calibration and the kinematics of Mayagoitia et
# al. (2002) and are compared with the simulator's truth as the paper compared with its
# optical system (Table 2: RMS, % of peak-to-peak, CMC).
#
# Usage: scripts/demo.sh [OUTPUT_DIR]   (default out/demo; rewritten on every run)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/demo}
seed=${KINELOG_DEMO_SEED:-7}
speeds=(1.4 2.1 2.7 3.6 4.6)

./scripts/setup.sh
cmake --preset default >/dev/null
cmake --build --preset default -j "$(nproc)" >/dev/null
bin=build/bin

rm -rf "$out"
mkdir -p "$out"
echo "== 1. calibration: +-1 g poses per strip, a static gyro capture, 90 and 180 deg rotations"
"$bin/kinelog-sim" calibration-captures -d "$out/calibration" --seed "$seed" >/dev/null
"$bin/kinelog" calibrate "$out"/calibration/*.csv -o "$out/calibration.json"

summary="$out/summary.txt"
: > "$summary"
for speed in "${speeds[@]}"; do
    trial="$out/walk-${speed}kmh"
    echo "== 2. walking at $speed km/h: capture, kinematics, comparison with the truth"
    "$bin/kinelog-sim" walk --speed "$speed" --seed "$seed" --duration 40 \
        -o "$trial.capture.csv" --truth "$trial.truth.csv" --truth-lowpass 3
    "$bin/kinelog" kinematics "$trial.capture.csv" -c "$out/calibration.json" \
        -o "$trial.kinematics.csv"
    "$bin/kinelog" compare "$trial.truth.csv" "$trial.kinematics.csv" --trim 1 \
        --json -o "$trial.compare.json"
    {
        echo "--- $speed km/h"
        "$bin/kinelog" compare "$trial.truth.csv" "$trial.kinematics.csv" --trim 1 |
            grep -E '^(quantity|shank\.angle|shank\.omega|knee\.acc_t|shank\.alpha) '
    } >> "$summary"
done

cat <<'PAPER' >> "$summary"

The paper's Table 2 (mean RMS over 10 subjects, CMC in brackets):
speed   shank angle     shank omega     knee acc_t      shank alpha
1.4     0.0478 (0.984)  0.164 (0.995)   0.585 (0.936)   1.58 (0.987)
2.1     0.0235 (0.998)  0.215 (0.995)   0.786 (0.950)   2.32 (0.986)
2.7     0.0295 (0.996)  0.272 (0.995)   0.961 (0.962)   2.90 (0.989)
3.6     0.0333 (0.995)  0.352 (0.994)   1.439 (0.954)   3.83 (0.988)
4.6     0.0238 (0.999)  0.434 (0.993)   2.161 (0.944)   5.34 (0.986)
PAPER
echo
echo "== summary: sensors against the simulated truth (units rad, rad/s, m/s^2, rad/s^2)"
cat "$summary"
echo
echo "Files of this run: $out (calibration, captures, truth, kinematics, comparisons as JSON)"
