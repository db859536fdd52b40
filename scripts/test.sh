#!/usr/bin/env bash
# Sets up, builds everything and runs every test: the normal build (host tool,
# simulator, firmware, QEMU self-test) and the host/simulator tests again under
# AddressSanitizer + UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

./scripts/setup.sh

echo "== build: default preset"
cmake --preset default
cmake --build --preset default -j "$jobs"
echo "== test: default preset"
ctest --preset default -j "$jobs"

echo "== build: asan preset (host + simulator under ASan/UBSan)"
cmake --preset asan
cmake --build --preset asan -j "$jobs"
echo "== test: asan preset"
ctest --preset asan -j "$jobs"
