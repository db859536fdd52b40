#!/bin/sh
# The logger is unplugged mid-download (the emulated device vanishes after 300000 bytes
# of bulk IN): the download must fail with a clear message, keep the partial file, and
# the next download must resume from it and finish bit-identical to the image.
set -eu
bin=$1 image=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work"
dd if="$image" bs=4096 skip=70 count=200 status=none > want-2
if "$bin/kinelog-sim" attach --image "$image" --unplug-after-bytes 300000 -- \
       "$bin/kinelog" download -o out --session 2 2> cut.err; then
    echo "download succeeded although the logger was unplugged" >&2; exit 1
fi
cat cut.err
grep -q "disconnected" cut.err
grep -q "run the same download again to resume" cut.err
test -f out/session-2.klog.part
test ! -f out/session-2.klog
kept=$(wc -c < out/session-2.klog.part)
echo "partial file kept: $kept bytes"
test "$kept" -gt 0
test "$kept" -lt 819200
# What was kept is exactly the start of the session.
head -c "$kept" want-2 | cmp - out/session-2.klog.part
"$bin/kinelog-sim" attach --image "$image" -- "$bin/kinelog" download -o out --session 2 2> resume.err
cat resume.err
grep -q "resuming at byte $kept" resume.err
cmp out/session-2.klog want-2
test ! -f out/session-2.klog.part
echo "unplug_resume: resumed at $kept and finished bit-identical"
