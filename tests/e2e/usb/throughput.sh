#!/bin/sh
# Throughput benchmark: the whole 16 MiB image through libusb and the paced emulated
# bus (19 x 64-byte packets per 1 ms frame, in real time). The test times the download
# itself: the bytes of the file it received over the wall time of the `kinelog download`
# process (started and stopped inside the attach, so the simulator's start-up is not
# counted against it, but the tool's identify and set-up are), and passes at >= 90 % of
# the 1.216 MB/s full-speed bulk ceiling; it also checks that no frame carried more than
# 19 packets. The tool's own figure is printed beside it, not judged. The bus runs in
# real time, so a loaded machine steals frames from it: like any benchmark it takes the
# best of up to three runs, and prints every run.
set -eu
bin=$1 image=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work"
ceiling=1216000
best=0
for run in 1 2 3; do
    "$bin/kinelog-sim" attach --stats --image "$image" -- /bin/sh -c \
        'date +%s%N > t0; "$1" download -q --image whole.img > result.txt; rc=$?; date +%s%N > t1; exit $rc' \
        sh "$bin/kinelog" 2> bus.txt
    cmp whole.img "$image"
    bytes=$(wc -c < whole.img)
    ns=$(( $(cat t1) - $(cat t0) ))
    percent=$(awk -v b="$bytes" -v ns="$ns" -v c="$ceiling" \
        'BEGIN { printf "%.1f", 100.0 * b / (ns / 1e9) / c }')
    echo "run $run: $bytes bytes in $ns ns measured by the test: $percent % of 1.216 MB/s"
    echo "  the tool says: $(cat result.txt)"
    cat bus.txt
    busiest=$(sed -n 's/.*busiest frame \([0-9]*\) packets.*/\1/p' bus.txt)
    test -n "$busiest" && test "$ns" -gt 0
    test "$busiest" -le 19 || { echo "a frame carried $busiest packets (> 19)" >&2; exit 1; }
    best=$(awk -v a="$best" -v b="$percent" 'BEGIN { print (b > a) ? b : a }')
    rm -f whole.img t0 t1
    awk -v p="$best" 'BEGIN { exit !(p >= 90.0) }' && break
done
awk -v p="$best" 'BEGIN { exit !(p >= 90.0) }' || { echo "throughput $best % < 90 %" >&2; exit 1; }
echo "throughput: best $best % of the full-speed bulk ceiling (measured by the test)," \
     "at most 19 packets per frame"
