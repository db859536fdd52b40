#!/bin/sh
# The logger is unplugged mid-download (the emulated device vanishes after 300000 bytes
# of bulk IN): the download must fail with a clear message, keep the partial file, and
# the next download must resume from it and finish bit-identical to the image.
set -eu
bin=$1 image=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work" && cd "$work"
"$bin/kinelog-sim" attach --image "$image" -- "$bin/kinelog" sessions > listing.txt
# The newest session (the longest after the first), several MiB.
line=$(awk '$1 == 3 && $NF ~ /^0x/' listing.txt)
offset=$(echo "$line" | awk '{print $NF}')
bytes=$(echo "$line" | awk '{print $(NF-1)}')
sh "$here/session_bytes.sh" "$image" "$offset" "$bytes" > want-3
if "$bin/kinelog-sim" attach --image "$image" --unplug-after-bytes 300000 -- \
       "$bin/kinelog" download -o out --session 3 2> cut.err; then
    echo "download succeeded although the logger was unplugged" >&2; exit 1
fi
cat cut.err
grep -q "disconnected" cut.err
grep -q "run the same download again to resume" cut.err
test -f out/session-3/session.klog.part
test ! -f out/session-3/session.klog
kept=$(wc -c < out/session-3/session.klog.part)
echo "partial file kept: $kept of $bytes bytes"
test "$kept" -gt 0
test "$kept" -lt "$bytes"
# What was kept is exactly the start of the session.
head -c "$kept" want-3 | cmp - out/session-3/session.klog.part
"$bin/kinelog-sim" attach --image "$image" -- "$bin/kinelog" download -o out --session 3 2> resume.err
cat resume.err
grep -q "resuming at byte $((kept - kept % 256)) " resume.err
cmp out/session-3/session.klog want-3
test ! -f out/session-3/session.klog.part
echo "unplug_resume: resumed at $kept and finished bit-identical ($bytes bytes)"
