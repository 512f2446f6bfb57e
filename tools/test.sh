#!/usr/bin/env bash
# Installs the dependencies, builds kplan and runs the whole test suite.
# Tests that need the reference data in ../shared skip (with a message)
# when it is absent; set KPLAN_SHARED_DIR to use another location.
set -euo pipefail
cd "$(dirname "$0")/.."
./tools/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)"
