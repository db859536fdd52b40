#!/usr/bin/env bash
# Sets up, checks the formatting, builds everything and runs every test: the normal build (host tool,
# simulator, firmware, QEMU self-test), the host tool alone (it must link neither
# umockdev nor GoogleTest) and the host/simulator tests again under
# AddressSanitizer + UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

./scripts/setup.sh

echo "== format: every C/C++ source follows .clang-format"
./scripts/check-format.sh

# ccache (from setup.sh) lets the host-only build take the default build's objects: paths
# below the checkout are hashed relative to it, and the build directory (which would
# otherwise be hashed with the debug information) is left out, so the same source with the
# same flags is one cache entry for every build directory of this checkout.
export CMAKE_C_COMPILER_LAUNCHER=ccache CMAKE_CXX_COMPILER_LAUNCHER=ccache
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=true

# Every test must run here: a tool some test needs (numpy/scipy, chromium, script(1)) missing
# fails the configure instead of skipping the test (docs/testing.md, "Missing tools").
echo "== build: default preset"
cmake --preset default -DKINELOG_REQUIRE_ALL_TESTS=ON
cmake --build --preset default -j "$jobs"
echo "== build: host-only preset (the host tool without simulator, tests or firmware)"
started=$SECONDS
# GoogleTest must not even be looked for; umockdev is not with KINELOG_BUILD_SIM=OFF.
cmake --preset host-only -DCMAKE_DISABLE_FIND_PACKAGE_GTest=ON
cmake --build --preset host-only -j "$jobs"
link_line=$(grep -A2 '^build bin/kinelog:' build-host-only/build.ninja | grep 'LINK_LIBRARIES =') ||
    { echo "test.sh: no link line of bin/kinelog in build-host-only/build.ninja" >&2; exit 1; }
needed=$(readelf -d build-host-only/bin/kinelog | grep NEEDED)
if grep -Eiq 'umockdev|gtest|gmock' <<<"$link_line$needed"; then
    echo "test.sh: the host-only kinelog links umockdev or GoogleTest:" >&2
    echo "$link_line" >&2
    echo "$needed" >&2
    exit 1
fi
echo "host-only: kinelog links neither umockdev nor GoogleTest ($((SECONDS - started)) s)"

echo "== test: default preset"
ctest --preset default -j "$jobs"

echo "== build: asan preset (host + simulator under ASan/UBSan)"
cmake --preset asan -DKINELOG_REQUIRE_ALL_TESTS=ON
cmake --build --preset asan -j "$jobs"
echo "== test: asan preset"
ctest --preset asan -j "$jobs"

echo "== fuzz: flash-image decoder, bounded (fuzz preset, clang + libFuzzer)"
cmake --preset fuzz
cmake --build --preset fuzz -j "$jobs" --target fuzz_log_decoder
mkdir -p build-fuzz/corpus/log_decoder
# Seeds: flash images the simulator writes (whole sectors), so the bounded run reaches the
# sector and record decoding; new inputs go to the first directory.
rm -rf build-fuzz/seeds/log_decoder
fuzz/make_seed_corpus.sh build/bin build-fuzz/seeds/log_decoder
build-fuzz/bin/fuzz_log_decoder -max_total_time=60 -max_len=65536 -rss_limit_mb=2048 \
    -print_final_stats=1 build-fuzz/corpus/log_decoder build-fuzz/seeds/log_decoder

echo "== fuzz: USB request parser (device side), bounded"
cmake --build --preset fuzz -j "$jobs" --target fuzz_usb_request
mkdir -p build-fuzz/corpus/usb_request
build-fuzz/bin/fuzz_usb_request -max_total_time=30 -max_len=8192 -rss_limit_mb=2048 \
    -print_final_stats=1 build-fuzz/corpus/usb_request
