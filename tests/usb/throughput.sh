#!/bin/sh
# Throughput benchmark: the whole 16 MiB image through libusb and the paced emulated
# bus (19 x 64-byte packets per 1 ms frame). Passes at >= 90 % of the 1.216 MB/s
# full-speed bulk ceiling, and checks that no frame carried more than 19 packets.
set -eu
bin=$1 image=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work"
"$bin/kinelog-sim" attach --stats --image "$image" -- \
    "$bin/kinelog" download -q --image whole.img > result.txt 2> bus.txt
cat result.txt bus.txt
cmp whole.img "$image"
percent=$(sed -n 's/.*MB\/s (\([0-9.]*\) % of the 1.216.*/\1/p' result.txt)
busiest=$(sed -n 's/.*busiest frame \([0-9]*\) packets.*/\1/p' bus.txt)
test -n "$percent" && test -n "$busiest"
test "$busiest" -le 19 || { echo "a frame carried $busiest packets (> 19)" >&2; exit 1; }
awk -v p="$percent" 'BEGIN { exit !(p >= 90.0) }' || { echo "throughput $percent % < 90 %" >&2; exit 1; }
echo "throughput: $percent % of the full-speed bulk ceiling, at most $busiest packets per frame"
