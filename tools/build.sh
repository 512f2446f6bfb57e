#!/usr/bin/env bash
# Installs the dependencies (Debian packages) and builds kplan into build/.
# Binaries land in build/bin (kplan-server, kplan), tests in build/tests.
set -euo pipefail
cd "$(dirname "$0")/.."
./tools/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE="${KPLAN_BUILD_TYPE:-RelWithDebInfo}"
cmake --build build -j "$(nproc)"
