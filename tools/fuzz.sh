#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, clang-14, ASan+UBSan) into
# build-fuzz/ and runs each on a scratch copy of its seed corpus, so the
# repository is never modified. Prints, per target, the executions, exec/s,
# corpus growth and findings (crashes, leaks, timeouts, out-of-memory), and
# exits 1 on any finding, with the input that caused it.
#
#   tools/fuzz.sh [--time SECONDS | --runs N] [--jobs N] [TARGET...]
#
# --time: seconds per target (default 60); --runs: executions per target;
# --jobs: targets fuzzed at once (default: the number of cores).
# TARGET: automaton_spec, complexity, ctm_table, grid_world, rpc (default:
# all). KPLAN_FUZZ_KEEP=1 keeps the scratch directory (the grown corpora).
set -euo pipefail
cd "$(dirname "$0")/.."

limit=(-max_total_time=60)
jobs=$(nproc)
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --time) limit=(-max_total_time="$2"); shift 2 ;;
    --runs) limit=(-runs="$2"); shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    -*) echo "fuzz: unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
case "$jobs" in
  ''|*[!0-9]*|0) echo "fuzz: --jobs wants a positive integer, got '$jobs'" >&2; exit 2 ;;
esac
all=(automaton_spec complexity ctm_table grid_world rpc)
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
for t in "${targets[@]}"; do
  if [ ! -d "tests/fuzz/corpus/$t" ]; then
    echo "fuzz: unknown target $t (known: ${all[*]})" >&2
    exit 2
  fi
done

./tools/install-deps.sh fuzz
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$(nproc)" --target "${targets[@]/#/fuzz_}"

scratch=$(mktemp -d "${TMPDIR:-/tmp}/kplan-fuzz.XXXXXX")
if [ "${KPLAN_FUZZ_KEEP:-0}" != 1 ]; then
  trap 'rm -rf "$scratch"' EXIT
fi

# A final-stats value from a libFuzzer log ("stat::name: value").
fuzz_stat() { sed -n "s/^stat::$1: *//p" "$2" | tail -1; }

# Runs one target; writes its table row to $dir/row and its findings to
# $dir/report (empty when there are none).
fuzz_one() {
  local t="$1" dir="$scratch/$1"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  cp -r "tests/fuzz/corpus/$t/." "$dir/corpus/"
  local seeds log status=0
  seeds=$(find "$dir/corpus" -type f | wc -l)
  log="$dir/fuzz.log"
  echo "fuzz: $t (${limit[*]}, $seeds seeds)"
  # -timeout: an input slower than this is a finding; -rss_limit_mb bounds
  # the process's memory (the core targets skip inputs that are valid but
  # merely large). rpc, the service with small caps: 1 s, and 256 MB for the
  # whole process's RSS and for any one allocation. ASan's quarantine of
  # freed blocks is cut from 256 MB to 16 MB for it, or the quarantine alone
  # would take the process past 256 MB (docs/reliability.md).
  local caps=(-timeout=10 -rss_limit_mb=2048) asan="${ASAN_OPTIONS:-}"
  if [ "$t" = rpc ]; then
    caps=(-timeout=1 -rss_limit_mb=256 -malloc_limit_mb=256)
    asan="quarantine_size_mb=16${asan:+:$asan}"
  fi
  ASAN_OPTIONS="$asan" "./build-fuzz/fuzz/fuzz_$t" "${limit[@]}" \
    "${caps[@]}" -print_final_stats=1 -artifact_prefix="$dir/artifacts/" \
    "$dir/corpus" >"$log" 2>&1 || status=$?
  local crashes leaks other execs rate units
  crashes=$(find "$dir/artifacts" -name 'crash-*' | wc -l)
  leaks=$(find "$dir/artifacts" -name 'leak-*' | wc -l)
  other=$(find "$dir/artifacts" \( -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
  execs=$(fuzz_stat number_of_executed_units "$log")
  rate=$(fuzz_stat average_exec_per_sec "$log")
  units=$(find "$dir/corpus" -type f | wc -l)
  printf '%-16s %12s %9s %9s %8s %6s %14s\n' "$t" "${execs:-?}" \
    "${rate:-?}" "$seeds->$units" "$crashes" "$leaks" "$other" >"$dir/row"
  : >"$dir/report"
  if [ "$status" -ne 0 ] || [ "$crashes$leaks$other" != 000 ]; then
    {
      echo "fuzz: $t FAILED (exit status $status); end of its log:"
      tail -60 "$log"
      for f in "$dir"/artifacts/*; do
        [ -f "$f" ] || continue
        echo "fuzz: input $(basename "$f") (base64; add it to" \
          "tests/fuzz/corpus/$t/ once fixed):"
        base64 -w0 "$f"
        echo
      done
    } >"$dir/report"
  fi
}

# At most $jobs targets at once (each libFuzzer run is one process).
running=0
for t in "${targets[@]}"; do
  if [ "$running" -ge "$jobs" ]; then
    wait -n
    running=$((running - 1))
  fi
  fuzz_one "$t" &
  running=$((running + 1))
done
wait

failed=0
rows=()
for t in "${targets[@]}"; do
  rows+=("$(cat "$scratch/$t/row")")
  if [ -s "$scratch/$t/report" ]; then
    failed=1
    cat "$scratch/$t/report" >&2
  fi
done

echo
printf '%-16s %12s %9s %9s %8s %6s %14s\n' target executions exec/s corpus \
  crashes leaks "timeouts/ooms"
printf '%s\n' "${rows[@]}"
if [ "$failed" -ne 0 ]; then
  echo "fuzz: findings above" >&2
  exit 1
fi
echo "fuzz: no findings"
