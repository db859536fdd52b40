#!/bin/sh
# End to end through the real libusb: download every session of the test image from the
# simulated logger and check each file is byte-identical to the sectors of the image
# that hold the session (make_test_image.py: session 1 = sectors 30..69, session 2 =
# 70..269, session 3 = 4090..4095 then 0..23, wrapping). Then the whole image.
set -eu
bin=$1 image=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work"
sector() { dd if="$image" bs=4096 skip="$1" count="$2" status=none; }
"$bin/kinelog-sim" attach --image "$image" -- "$bin/kinelog" download -o out
sector 30 40 > want-1
sector 70 200 > want-2
{ sector 4090 6; sector 0 24; } > want-3
for s in 1 2 3; do cmp "out/session-$s.klog" "want-$s"; done
ls out
# Nothing is overwritten silently: a second run skips complete files...
"$bin/kinelog-sim" attach --image "$image" -- "$bin/kinelog" download -o out 2> second.err
grep -q "already complete, skipped" second.err
# ...and refuses to replace one that differs.
printf 'x' >> out/session-2.klog
if "$bin/kinelog-sim" attach --image "$image" -- "$bin/kinelog" download -o out --session 2 2> third.err; then
    echo "a differing file was overwritten" >&2; exit 1
fi
grep -q "not overwriting" third.err
"$bin/kinelog-sim" attach --image "$image" -- "$bin/kinelog" download -o out --session 2 --overwrite
cmp out/session-2.klog want-2
# The whole log area as one image.
"$bin/kinelog-sim" attach --image "$image" -- "$bin/kinelog" download -q --image whole.img
cmp whole.img "$image"
echo "download: all sessions and the whole image bit-identical"
