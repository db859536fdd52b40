#!/usr/bin/env bash
# Sets up, builds and runs the main job: the demo of the simulated logger.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
cmake --preset default >/dev/null
cmake --build --preset default -j "$(nproc)"
exec ./build/bin/kinelog demo "$@"
