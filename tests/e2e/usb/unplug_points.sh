#!/bin/sh
# `kinelog download` resumed after unplugs at several points (the emulated device
# vanishes after N bytes of bulk IN, the listing's included; the tool keeps whole
# CRC-checked 4 KiB chunks): after the first sector, a few sectors in, deep in the
# session and again during its resume, and in the last chunk. Each time the kept part must be
# the session's start and the resumed file bit-identical to the flash bytes. Then a kept
# part with one byte flipped inside it (as a disk or an editor might): the resume must
# notice and fetch that page again, never finish a file that silently differs.
set -eu
bin=$1 image=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work" && cd "$work"
"$bin/kinelog-sim" attach --image "$image" -- "$bin/kinelog" sessions > listing.txt
line=$(awk '$1 == 3 && $NF ~ /^0x/' listing.txt)
offset=$(echo "$line" | awk '{print $NF}')
bytes=$(echo "$line" | awk '{print $(NF-1)}')
sh "$here/session_bytes.sh" "$image" "$offset" "$bytes" > want-3
part=out/session-3/session.klog.part

# cut AFTER: download session 3 with the cable pulled after AFTER bulk IN bytes; must fail
# keeping a partial file that is the session's start; prints the kept size.
cut() {
    if "$bin/kinelog-sim" attach --image "$image" --unplug-after-bytes "$1" -- \
           "$bin/kinelog" download -o out --session 3 2> cut.err; then
        echo "download succeeded although the logger was unplugged after $1 bytes" >&2; exit 1
    fi
    grep -q "run the same download again to resume" cut.err || { cat cut.err >&2; exit 1; }
    test -f "$part" && test ! -f out/session-3/session.klog
    kept=$(wc -c < "$part")
    test "$kept" -gt 0 && test "$kept" -lt "$bytes"
    head -c "$kept" want-3 | cmp - "$part"
}
# resume FROM: the next download must say it resumes at FROM and finish bit-identical.
resume() {
    "$bin/kinelog-sim" attach --image "$image" -- "$bin/kinelog" download -o out --session 3 \
        2> resume.err
    grep -q "resuming at byte $1 " resume.err || { cat resume.err >&2; exit 1; }
    cmp out/session-3/session.klog want-3
    test ! -f "$part"
}
page_floor() { echo $(( $1 - $1 % 256 )); }

for after in 6000 70000 1000000 $((bytes - 2000)); do
    rm -rf out
    cut "$after"
    first=$kept
    if [ "$after" = 1000000 ]; then  # unplugged again during the resume
        cut 600000
        echo "unplug after $after bytes, then during the resume: kept $first, then $kept"
    else
        echo "unplug after $after bytes: kept $kept of $bytes"
    fi
    resume "$(page_floor "$kept")"
done

# A flipped byte inside the kept part (in a samples record of the second sector).
rm -rf out
cut 600000
flip=$((4096 + 3 * 256 + 100))
test "$kept" -gt $((flip + 4096))
orig=$(od -An -tu1 -j "$flip" -N1 "$part" | tr -d ' ')
printf "$(printf '\\%03o' $((orig ^ 0x10)))" |
    dd of="$part" bs=1 seek="$flip" conv=notrunc 2> /dev/null
head -c "$kept" want-3 | cmp -s - "$part" && { echo "the byte did not flip" >&2; exit 1; }
resume "$(page_floor "$flip")"
grep -q "byte $(page_floor "$flip") on fails its check" resume.err
echo "unplug_points: a byte flipped at $flip of the kept $kept: fetched again from" \
     "$(page_floor "$flip"), the session bit-identical ($bytes bytes)"
