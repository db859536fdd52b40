#!/usr/bin/env bash
# The README's demo (scripts/demo.sh) on the programs already built, run twice into the
# same directory (the second run must not fail on what the first left). After each run:
# status 0; the summary holds the paper's Table 2 block of each of the five speeds with its
# four quantities, each at or better than the paper's; the paper's figures in the summary
# (from `kinelog compare --paper`) equal those in the report's Table 2 (both from
# paper_results.hpp); the output ends with the report's path, and the report exists with
# its Table 2. And the summary's own RMS and CMC are not the program's word alone: each speed's
# four are recomputed with numpy from the session's reference.csv and kinematics.csv
# (tests/e2e/report/metrics.py, docs/reference.md's formulas, the lag from compare.json) and
# must be the printed ones rounded to their last printed digit.
# Usage: demo_check.sh REPO_ROOT BIN_DIR OUT_DIR [RUNS [PYTHON3]]   (RUNS: 2, or 1; PYTHON3:
# Debian's, with numpy, default /usr/bin/python3)
set -euo pipefail
root=$1
bin=$2
out=$3
runs=${4:-2}
python=${5:-/usr/bin/python3}
fail() { echo "FAIL (run $run): $*"; exit 1; }
speeds=(1.4 2.1 2.7 3.6 4.6)
quantities=(shank.angle shank.omega knee.acc_t shank.alpha)

for run in $(seq 1 "$runs"); do
    log="$out.run$run.txt"
    rm -f "$log"
    start=$(date +%s)
    KINELOG_DEMO_BIN=$bin "$root/scripts/demo.sh" "$out" >"$log" 2>&1 || { cat "$log"; fail "demo.sh failed"; }
    echo "run $run: $(( $(date +%s) - start )) s"
    summary=$(sed -n '/^== summary/,$p' "$log")
    [ -n "$summary" ] || { cat "$log"; fail "no summary"; }
    paper_in_summary=()
    for speed in "${speeds[@]}"; do
        block=$(printf '%s\n' "$summary" | awk -v s="--- $speed km/h" 'index($0, s) == 1 { on = 1; next } /^--- / { on = 0 } on')
        printf '%s\n' "$block" | grep -q "^the paper's Table 2 at $speed km/h" || fail "no Table 2 block at $speed km/h"
        session=$(printf '%s\n' "$summary" | sed -n "s/^--- $speed km\/h (\(session-[0-9]*\))$/\1/p")
        dir="$out/sessions/$session"
        [ -n "$session" ] && [ -s "$dir/compare.json" ] || fail "$speed km/h: no session directory named in the summary"
        lag=$("$python" -c 'import json, sys; print(repr(json.load(open(sys.argv[1]))["lag_s"]))' "$dir/compare.json") ||
            fail "$python cannot read $dir/compare.json (Debian's python3 with numpy: scripts/setup.sh)"
        recomputed=$("$python" "$root/tests/e2e/report/metrics.py" "$dir/reference.csv" "$dir/kinematics.csv" 1 "$lag") ||
            fail "$speed km/h: metrics.py failed"
        for q in "${quantities[@]}"; do
            row=$(printf '%s\n' "$block" | awk -v q="$q" '$1 == q')
            [ -n "$row" ] || fail "$speed km/h: no $q line"
            # quantity, paper RMS, paper CMC, this RMS, this CMC, at or better
            [ "$(echo "$row" | awk '{ print NF }')" -eq 6 ] || fail "$speed km/h: malformed line '$row'"
            [ "$(echo "$row" | awk '{ print $6 }')" = yes ] || fail "$speed km/h: $q worse than the paper: '$row'"
            paper_in_summary+=("$(echo "$row" | awk '{ printf "%.6g %.6g", $2, $3 }')")
            # This trial's RMS (printed %.4g) and CMC (%.4f) against numpy's, to half a unit
            # in the last printed place (what rounding to that place allows).
            mine=$(printf '%s\n' "$recomputed" | awk -v q="$q" '$1 == q { print $2, $4 }')
            [ -n "$mine" ] || fail "$speed km/h: metrics.py has no $q"
            echo "$row $mine" | awk '{
                rms = $4; cmc = $5; want_rms = $7; want_cmc = $8
                unit = 10 ^ (int(log(want_rms < 0 ? -want_rms : want_rms) / log(10) + 100) - 100 - 3)
                d = rms - want_rms; if (d < 0) d = -d
                c = cmc - want_cmc; if (c < 0) c = -c
                exit !(d <= 0.5 * unit * (1 + 1e-6) && c <= 0.5e-4 * (1 + 1e-6)) }' ||
                fail "$speed km/h: $q summary RMS, CMC '$(echo "$row" | awk '{ print $4, $5 }')', numpy $mine"
        done
    done
    last=$(tail -n 1 "$log")
    case $last in
        "Report: "*) report=${last#Report: } ;;
        *) fail "the output does not end with the report's path: '$last'" ;;
    esac
    [ -s "$report" ] || fail "no report at $report"
    mapfile -t paper_in_report < <(awk '/<table id=table2>/,/<\/table>/' "$report" |
        grep -o '<td>[0-9.e+-]* ([0-9.]*)</td>' | sed 's/<td>\(.*\) (\(.*\))<\/td>/\1 \2/' |
        awk '{ printf "%.6g %.6g\n", $1, $2 }')
    [ "${#paper_in_report[@]}" -eq "${#paper_in_summary[@]}" ] ||
        fail "the report's Table 2 has ${#paper_in_report[@]} paper cells, the summary ${#paper_in_summary[@]}"
    for i in "${!paper_in_summary[@]}"; do
        [ "${paper_in_summary[$i]}" = "${paper_in_report[$i]}" ] ||
            fail "paper value $i: summary '${paper_in_summary[$i]}', report '${paper_in_report[$i]}'"
    done
    echo "run $run: ${#speeds[@]} speeds x ${#quantities[@]} quantities at or better than the paper, RMS and CMC as numpy recomputes them; report $report"
done
echo ok
