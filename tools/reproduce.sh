#!/usr/bin/env bash
# Regenerates docs/reproduction.md and docs/reproduction/*.svg: the paper's
# Section V (COPS, SCAP hard and soft) and the exact R - beta*K solver, run
# through a freshly started kplan-server and the kplan CLI.
#
#   ./tools/reproduce.sh              # build (./tools/build.sh), then run
#   ./tools/reproduce.sh --no-build   # use the binaries in build/bin as they are
#
# Other flags go to tools/reproduce/report.py (see --help there), e.g.
# --work DIR to keep the raw jsonl outputs. KPLAN_SHARED_DIR points at the
# reference data (default ../shared); without it the runs with the published
# 4-symbol table are skipped. Needs python3 (standard library only).
set -euo pipefail
cd "$(dirname "$0")/.."
build=1
args=()
for a in "$@"; do
  case "$a" in
    --no-build) build=0 ;;
    *) args+=("$a") ;;
  esac
done
if [[ $build == 1 ]]; then
  ./tools/build.sh
fi
for b in build/bin/kplan build/bin/kplan-server; do
  [[ -x $b ]] || { echo "reproduce: $b missing; run without --no-build" >&2; exit 1; }
done
command -v python3 >/dev/null || { echo "reproduce: python3 is needed" >&2; exit 1; }
exec python3 tools/reproduce/report.py "${args[@]+"${args[@]}"}"
