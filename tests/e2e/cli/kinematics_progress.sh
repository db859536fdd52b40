#!/usr/bin/env bash
# Progress of `kinelog kinematics` on a long session (a 10-minute walk recorded by the
# simulated logger, in a session directory): with stderr not a terminal, one line per
# stage, in order, and no carriage returns; with -q, none of them (the summary stays);
# on a terminal (through script(1)), each stage's line rewritten with its percent, ending
# at 100 %, and no more rewrites than the rate limit allows.
# Usage: kinematics_progress.sh BIN_DIR OUT_DIR SCRIPT
# SCRIPT is script(1)'s path; empty: the terminal part is skipped, and after the other parts
# pass the exit status is 77 (ctest's SKIP_RETURN_CODE), so the skip shows.
set -euo pipefail
bin=$1
out=$2
script=${3-}
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }

"$bin/kinelog-sim" calibration-captures -d "$out/calibration" --seed 5 >/dev/null
"$bin/kinelog-sim" walk --duration 600 --seed 5 -o "$out/walk.csv" >/dev/null
"$bin/kinelog-sim" record --capture "$out/walk.csv" --flash "$out/flash.img" --press 0.5 599.5 --quiet
"$bin/kinelog" unpack "$out/flash.img" -o "$out" >/dev/null
dir=$(ls -d "$out"/session-* | head -n 1)
"$bin/kinelog" calibrate "$out"/calibration/*.csv -o "$dir" >/dev/null

# 1. Not a terminal: a log line per stage.
"$bin/kinelog" kinematics "$dir" 2>"$out/log.txt"
cat "$out/log.txt"
if grep -q $'\r' "$out/log.txt"; then fail "carriage returns in a log"; fi
stages=("decoding" "calibrating" "integrating" "filtering, computing, writing .*kinematics.csv")
line=0
for s in "${stages[@]}"; do
    n=$(grep -n "^kinematics: .*$s" "$out/log.txt" | head -n 1 | cut -d: -f1)
    [ -n "$n" ] || fail "no line for the stage '$s'"
    [ "$n" -gt "$line" ] || fail "stage '$s' out of order (line $n, after line $line)"
    [ "$(grep -c "^kinematics: .*$s" "$out/log.txt")" -eq 1 ] || fail "stage '$s' printed more than once"
    line=$n
done
# The long stages say how many frames they work on: the whole session.
frames=$(sed -n 's/.*"frames": *\([0-9]*\).*/\1/p' "$dir/session.json")
[ -n "$frames" ] || fail "no frame count in session.json"
grep -q "^kinematics: calibrating.*($frames frames)" "$out/log.txt" || fail "calibrating does not name $frames frames"
grep -q "^kinematics: $frames frames at" "$out/log.txt" || fail "no summary of $frames frames"

# 2. -q: the summary only.
"$bin/kinelog" kinematics "$dir" -q 2>"$out/quiet.txt"
[ "$(wc -l < "$out/quiet.txt")" -eq 1 ] || fail "-q printed more than the summary: $(cat "$out/quiet.txt")"
grep -q "^kinematics: $frames frames at" "$out/quiet.txt" || fail "-q lost the summary"

# 3. A terminal: rewritten lines with percentages, rate-limited.
if [ -z "$script" ]; then
    echo "SKIPPED: the terminal part (no script(1); Debian's bsdutils)"
    exit 77
fi
start=$(date +%s.%N)
"$script" -qec "'$bin/kinelog' kinematics '$dir' -o '$out/tty-kinematics.csv'" /dev/null >"$out/tty.txt"
end=$(date +%s.%N)
tr '\r' '\n' < "$out/tty.txt" > "$out/tty-lines.txt"
for s in "${stages[@]:1}"; do
    grep -a -q "^kinematics: .*$s.* 100% *$" "$out/tty-lines.txt" ||
        fail "terminal: stage '$s' does not reach 100%"
done
rewrites=$(tr -cd '\r' < "$out/tty.txt" | wc -c)
# Each stage draws its line when it starts and when it ends; in between at most four
# times a second; the terminal adds one carriage return to every newline.
limit=$(awk -v a="$start" -v b="$end" -v n="${#stages[@]}" 'BEGIN { printf "%d", 3 * n + 2 + 4 * (b - a) + 1 }')
echo "terminal: $rewrites carriage returns in $(awk -v a="$start" -v b="$end" 'BEGIN { print b - a }') s (limit $limit)"
[ "$rewrites" -le "$limit" ] || fail "terminal: $rewrites rewrites exceed the rate limit ($limit)"
cmp -s "$out/tty-kinematics.csv" "$dir/kinematics.csv" || fail "the output differs with progress on a terminal"
echo "ok"
