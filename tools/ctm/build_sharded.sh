#!/usr/bin/env bash
# Builds a sampled CTM table as SHARDS shard builds run as local processes,
# JOBS at a time, then merges them: the local twin of the Kubernetes Indexed
# Job in deploy/k8s/ctm-build (the same kplan-ctm build command per shard,
# the same file names; docs/ctm-build.md). The merged table equals the
# one-process `kplan-ctm build` of the same sample byte for byte.
#
#   tools/ctm/build_sharded.sh --states N --symbols M --samples K
#       [--first_sample B] [--seed X] [--max_steps S] [--max_length L]
#       --shards N [--jobs P] [--work DIR] [--checkpoint_interval 5m]
#       [--time_budget D] [--kplan-ctm PATH] --out FILE.kctm
#
# Shard I is built with --threads 1 --shard I/N into DIR/shard-I.kctm, with
# its checkpoint DIR/shard-I.ckpt.kctm and its log DIR/shard-I.log. DIR
# (default: FILE without .kctm, plus .shards) records the build's parameters
# in DIR/build.txt and is refused for another build.
#
# Resumable: a rerun of the same command skips the finished shards and
# continues the stopped ones from their checkpoints. --time_budget D stops
# each shard after D of this run. Ctrl-C or SIGTERM stops the running shards
# (each writes its checkpoint); the shards never started stay to do.
#
# Exit status, as kplan-ctm build's: 0 when FILE is written; 75 when shards
# were stopped (run the same command again to continue); 1 on errors (a
# shard or the merge failed: see the shard's log); 2 on usage errors.
set -euo pipefail

usage() {
  sed -n '/^#   tools/,/^#       \[--time_budget/s/^# \{0,3\}//p' "$0"
  echo "(more at the top of $0 and in docs/ctm-build.md)"
  exit 0
}
die_usage() { echo "build_sharded: $*" >&2; exit 2; }

kplan_ctm=""
out=""
work=""
shards=""
jobs=1
# kplan-ctm build's flags, passed to every shard when given.
declare -A opt=()
while [ $# -gt 0 ]; do
  flag=$1
  case "$flag" in
    --*=*) value=${flag#*=}; flag=${flag%%=*}; shift ;;
    --help|-h) usage ;;
    --*) [ $# -ge 2 ] || die_usage "$flag needs a value"
         value=$2; shift 2 ;;
    *) die_usage "unexpected argument $flag" ;;
  esac
  case "$flag" in
    --kplan-ctm|--kplan_ctm) kplan_ctm=$value ;;
    --out) out=$value ;;
    --work) work=$value ;;
    --shards) shards=$value ;;
    --jobs) jobs=$value ;;
    --states|--symbols|--samples|--first_sample|--seed|--max_steps|--max_length|--checkpoint_interval|--time_budget)
      opt[$flag]=$value ;;
    *) die_usage "unknown flag $flag" ;;
  esac
done

for flag in --states --symbols --samples; do
  [ -n "${opt[$flag]:-}" ] || die_usage "$flag is required"
done
[ -n "$out" ] || die_usage "--out is required"
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || die_usage "--shards needs a positive count"
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || die_usage "--jobs needs a positive count"
if [ -z "$kplan_ctm" ]; then
  here=$(cd "$(dirname "$0")/../.." && pwd)
  if [ -x "$here/build/bin/kplan-ctm" ]; then
    kplan_ctm=$here/build/bin/kplan-ctm
  else
    kplan_ctm=$(command -v kplan-ctm || true)
  fi
fi
if [ -z "$kplan_ctm" ] || [ ! -x "$kplan_ctm" ]; then
  die_usage "no kplan-ctm binary (give --kplan-ctm PATH)"
fi
[ -n "$work" ] || work="${out%.kctm}.shards"
[[ "$out" == *.kctm ]] || die_usage "--out must be a .kctm file (counts)"

# The sample's flags, which make the shards of one build (a work folder
# holds one build only), and those of this run only.
build_args=()
for flag in --states --symbols --samples --first_sample --seed --max_steps --max_length; do
  [ -z "${opt[$flag]:-}" ] || build_args+=("$flag" "${opt[$flag]}")
done
run_args=()
for flag in --checkpoint_interval --time_budget; do
  [ -z "${opt[$flag]:-}" ] || run_args+=("$flag" "${opt[$flag]}")
done
stamp="kplan-ctm build ${build_args[*]} --threads 1 --shard I/$shards"
mkdir -p "$work"
if [ -f "$work/build.txt" ]; then
  if [ "$(cat "$work/build.txt")" != "$stamp" ]; then
    echo "build_sharded: $work holds the shards of another build:" >&2
    echo "  $(cat "$work/build.txt")" >&2
    echo "use another --work folder, or delete $work" >&2
    exit 2
  fi
else
  echo "$stamp" > "$work/build.txt"
fi

# The shard command: the Job's (deploy/k8s/ctm-build/shards-job.yaml).
start_shard() {
  local i=$1
  # Its own session: a Ctrl-C reaches this script only, which then stops
  # each shard with one SIGTERM (a second signal would kill a shard before
  # it writes its checkpoint).
  setsid "$kplan_ctm" build "${build_args[@]}" --threads 1 \
    --shard "$i/$shards" --checkpoint "$work/shard-$i.ckpt.kctm" \
    "${run_args[@]}" --out "$work/shard-$i.kctm" >> "$work/shard-$i.log" 2>&1 &
  running[$!]=$i
  started[$i]=$SECONDS
  echo "shard $i/$shards: started${resumed[$i]:+ from its checkpoint}"
}

declare -A running=()
started=()
resumed=()
todo=()
done_before=0
for ((i = 0; i < shards; i++)); do
  if [ -f "$work/shard-$i.kctm" ]; then
    done_before=$((done_before + 1))
  else
    todo+=("$i")
    [ -f "$work/shard-$i.ckpt.kctm" ] && resumed[$i]=1
  fi
done
if [ "$done_before" -gt 0 ]; then
  echo "build_sharded: $done_before of $shards shards done before this run"
fi

stopping=0
on_signal() {
  stopping=1
  for pid in "${!running[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
}
trap on_signal INT TERM

stopped=()
failed=()
next=0
while :; do
  while [ "$stopping" -eq 0 ] && [ "$next" -lt "${#todo[@]}" ] &&
        [ "${#running[@]}" -lt "$jobs" ]; do
    start_shard "${todo[next]}"
    next=$((next + 1))
  done
  [ "${#running[@]}" -gt 0 ] || break
  unset finished
  set +e
  wait -n -p finished "${!running[@]}"
  rc=$?
  set -e
  # A signal interrupted the wait: on_signal has run, wait again.
  [ -n "${finished:-}" ] || continue
  i=${running[$finished]}
  unset "running[$finished]"
  took=$((SECONDS - started[$i]))
  case "$rc" in
    0) echo "shard $i/$shards: done in ${took}s" ;;
    75) echo "shard $i/$shards: stopped after ${took}s, checkpoint written"
        stopped+=("$i") ;;
    *) echo "shard $i/$shards: failed with status $rc (log $work/shard-$i.log):" >&2
       tail -n 5 "$work/shard-$i.log" | sed 's/^/  /' >&2
       failed+=("$i") ;;
  esac
done
trap - INT TERM

not_started=$((${#todo[@]} - next))
if [ "${#failed[@]}" -gt 0 ]; then
  echo "build_sharded: shards ${failed[*]} failed" >&2
  exit 1
fi
if [ "${#stopped[@]}" -gt 0 ] || [ "$not_started" -gt 0 ]; then
  echo "build_sharded: stopped: ${#stopped[@]} shards with a checkpoint," \
       "$not_started not started; run the same command again to continue" >&2
  exit 75
fi

# As the merge Job does: kplan-ctm merge holds every table it is given in
# memory, so 8 at a time into DIR/merge/, then those parts, and so on (the
# same file as one merge of all).
merge_failed() { echo "build_sharded: merging the shards of $work failed" >&2; exit 1; }
files=()
for ((i = 0; i < shards; i++)); do files+=("$work/shard-$i.kctm"); done
rm -rf "$work/merge"
level=1
while [ "${#files[@]}" -gt 8 ]; do
  mkdir -p "$work/merge/$level"
  parts=()
  for ((k = 0; k * 8 < ${#files[@]}; k++)); do
    part=$work/merge/$level/part-$k.kctm
    "$kplan_ctm" merge "${files[@]:k * 8:8}" --out "$part" > /dev/null || merge_failed
    parts+=("$part")
  done
  files=("${parts[@]}")
  level=$((level + 1))
done
"$kplan_ctm" merge "${files[@]}" --out "$out" || merge_failed
rm -rf "$work/merge"
