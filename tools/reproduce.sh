#!/usr/bin/env bash
# Regenerates docs/reproduction.md and docs/reproduction/*.svg: the paper's
# Section V (COPS, SCAP hard and soft) and the exact R - beta*K solver, run
# through a freshly started kplan-server and the kplan CLI.
#
#   ./tools/reproduce.sh              # build (./tools/build.sh), then run
#   ./tools/reproduce.sh --no-build   # use the binaries in build/bin as they are
#   ./tools/reproduce.sh --quick      # the small room only (seconds): writes
#                                     # into a temporary or --work folder, not
#                                     # docs/; exit 1 if a claim fails or a
#                                     # run errors (CI runs this)
#   ./tools/reproduce.sh --render-only RESULTS   # redraw from a results file
#
# Other flags go to tools/reproduce/report.py (see --help there), e.g.
# --work DIR to keep the raw jsonl outputs and results.json, --bin DIR for
# other binaries than build/bin. KPLAN_SHARED_DIR points at the reference
# data (default ../shared); without it the runs with the published 4-symbol
# table are skipped. Needs python3 (standard library only).
set -euo pipefail
cd "$(dirname "$0")/.."
build=1
bin=build/bin
render_only=0
args=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --no-build) build=0 ;;
    --bin) bin="$2"; args+=("--bin" "$2"); shift ;;
    --bin=*) bin="${1#--bin=}"; args+=("$1") ;;
    --render-only|--render-only=*|--strip|--strip=*)
      render_only=1; build=0; args+=("$1") ;;
    *) args+=("$1") ;;
  esac
  shift
done
command -v python3 >/dev/null || { echo "reproduce: python3 is needed" >&2; exit 1; }
if [[ $render_only == 0 ]]; then
  if [[ $build == 1 ]]; then
    ./tools/build.sh
  fi
  for b in "$bin/kplan" "$bin/kplan-server"; do
    [[ -x $b ]] || { echo "reproduce: $b missing; run without --no-build" >&2; exit 1; }
  done
fi
exec python3 -B tools/reproduce/report.py "${args[@]+"${args[@]}"}"
