#!/usr/bin/env bash
# Installs the dependencies, builds kplan with a sanitizer and runs the whole
# test suite under it (CMakePresets.json; see docs/reliability.md).
#
#   tools/sanitize.sh asan   AddressSanitizer + UBSan + LeakSanitizer,
#                            into build-asan/
#   tools/sanitize.sh tsan   ThreadSanitizer, into build-tsan/
#
# The integration tests start the instrumented kplan-server and kplan, so
# they run under the sanitizer too; a report in any of them fails the test.
# Extra arguments go to ctest (e.g. -R server_test).
set -euo pipefail
cd "$(dirname "$0")/.."

preset="${1:-}"
case "$preset" in
  asan|tsan) shift ;;
  *) echo "usage: tools/sanitize.sh asan|tsan [CTEST_ARGS...]" >&2; exit 2 ;;
esac

./tools/install-deps.sh
start=$(date +%s)
cmake --preset "$preset"
cmake --build --preset "$preset" -j "$(nproc)"
built=$(date +%s)
status=0
ctest --preset "$preset" -j "$(nproc)" "$@" || status=$?
end=$(date +%s)
echo "sanitize $preset: build $((built - start)) s, tests $((end - built)) s"
exit "$status"
