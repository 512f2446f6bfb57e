#!/usr/bin/env bash
# tools/ctm/build_sharded.sh gives the one-process kplan-ctm build byte for
# byte: straight through, after one shard was stopped with a checkpoint,
# and after the whole run was stopped by --time_budget; a rerun skips the
# finished shards; a work folder of another build is refused.
#   test_build_sharded.sh KPLAN_CTM REPO_ROOT WORK_DIR
set -euo pipefail
kplan_ctm=$1
root=$2
work=$3
twin=$root/tools/ctm/build_sharded.sh
rm -rf "$work"
mkdir -p "$work"

failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
check() {  # NAME COMMAND...: runs it, expecting status 0
  local name=$1 rc=0; shift
  "$@" || rc=$?
  if [ "$rc" -eq 0 ]; then echo "ok: $name"; else fail "$name (status $rc)"; fi
}

# (4,3), 2^21 machines: 32 chunks of 65,536, 8 per shard of 4; under a second.
sample=(--states 4 --symbols 3 --samples 2097152 --seed 7 --max_steps 2000
        --max_length 12)
"$kplan_ctm" build "${sample[@]}" --threads 2 --out "$work/one.kctm" > "$work/one.log" 2>&1

run_twin() {  # OUT [FLAGS...]: the twin on the sample, 4 shards, 2 at a time
  local out=$1 rc=0; shift
  "$twin" --kplan-ctm "$kplan_ctm" "${sample[@]}" --shards 4 --jobs 2 \
    --out "$out" "$@" > "${out%.kctm}.out" 2>&1 || rc=$?
  sed 's/^/  | /' "${out%.kctm}.out"
  return $rc
}

# Straight through.
check "4 shards, 2 at a time, exit 0" run_twin "$work/straight.kctm"
check "straight: identical to the one-process build" \
  cmp "$work/one.kctm" "$work/straight.kctm"
check "straight: shard tables and a build record in the work folder" \
  test -f "$work/straight.shards/shard-3.kctm" -a -f "$work/straight.shards/build.txt"
for i in 0 1 2 3; do
  check "straight: no checkpoint left for shard $i" \
    test ! -e "$work/straight.shards/shard-$i.ckpt.kctm"
done

# 20 shards of 1 or 2 chunks, merged 8 at a time, then the 3 parts.
rc=0
"$twin" --kplan-ctm "$kplan_ctm" "${sample[@]}" --shards 20 --jobs 2 \
  --out "$work/twenty.kctm" > "$work/twenty.out" 2>&1 || rc=$?
check "20 shards, exit 0" test "$rc" -eq 0
check "20 shards: identical to the one-process build" \
  cmp "$work/one.kctm" "$work/twenty.kctm"
check "20 shards: no merge parts left" test ! -e "$work/twenty.shards/merge"

# A rerun skips the finished shards and merges again.
check "rerun of a finished build, exit 0" run_twin "$work/straight.kctm"
check "rerun: no shard started" \
  bash -c "! grep -q started '$work/straight.out'"
check "rerun: identical" cmp "$work/one.kctm" "$work/straight.kctm"

# One shard stopped with a checkpoint (as a preempted pod is), then the
# twin run: it resumes that shard and runs the three others. The shard's
# command is the twin's, with a time budget too short for its 8 chunks.
resume=$work/resume.shards
mkdir -p "$resume"
stopped=0
for budget in 10ms 30ms 100ms 300ms 1s 3s; do  # slower under sanitizers
  rc=0
  "$kplan_ctm" build "${sample[@]}" --threads 1 --shard 1/4 \
    --checkpoint "$resume/shard-1.ckpt.kctm" --time_budget "$budget" \
    --out "$resume/shard-1.kctm" > "$work/stop.log" 2>&1 || rc=$?
  if [ "$rc" -eq 75 ] && [ -f "$resume/shard-1.ckpt.kctm" ]; then
    stopped=1
    echo "ok: shard 1/4 stopped by --time_budget $budget (exit 75, checkpoint written)"
    break
  fi
  [ "$rc" -eq 75 ] || [ "$rc" -eq 0 ] || { cat "$work/stop.log" >&2; break; }
  rm -f "$resume/shard-1.kctm"
done
[ "$stopped" -eq 1 ] || fail "shard 1/4 was not stopped with a checkpoint"
check "resume: the twin finishes, exit 0" run_twin "$work/resume.kctm"
check "resume: shard 1 continued from its checkpoint" \
  grep -q "shard 1/4: started from its checkpoint" "$work/resume.out"
check "resume: its log says so" \
  grep -q "continuing from $resume/shard-1.ckpt.kctm" "$resume/shard-1.log"
check "resume: identical to the one-process build" \
  cmp "$work/one.kctm" "$work/resume.kctm"

# The whole run stopped by --time_budget (exit 75, nothing merged), then
# run again with the same command until done.
rc=0
run_twin "$work/budget.kctm" --time_budget 10ms || rc=$?
if [ "$rc" -eq 75 ]; then echo "ok: --time_budget 10ms stops the run (exit 75)"
else fail "--time_budget 10ms: exit $rc, not 75"; fi
check "stopped run: no table written" test ! -e "$work/budget.kctm"
check "stopped run: the rerun finishes, exit 0" run_twin "$work/budget.kctm"
check "stopped run: identical to the one-process build" \
  cmp "$work/one.kctm" "$work/budget.kctm"

# The work folder of another build is refused (exit 2), shards untouched.
rc=0
"$twin" --kplan-ctm "$kplan_ctm" "${sample[@]}" --seed 8 --shards 4 --jobs 2 \
  --work "$work/straight.shards" --out "$work/other.kctm" > "$work/other.out" 2>&1 || rc=$?
if [ "$rc" -eq 2 ] && grep -q "holds the shards of another build" "$work/other.out"; then
  echo "ok: another build's work folder is refused (exit 2)"
else
  fail "another build's work folder: exit $rc"; cat "$work/other.out" >&2
fi
check "refused: nothing written" test ! -e "$work/other.kctm"

# Usage errors exit 2.
rc=0
"$twin" --kplan-ctm "$kplan_ctm" "${sample[@]}" --shards 0 --out "$work/x.kctm" 2> /dev/null || rc=$?
if [ "$rc" -eq 2 ]; then echo "ok: --shards 0 is a usage error"; else fail "--shards 0: exit $rc"; fi

if [ "$failures" -gt 0 ]; then
  echo "$failures checks failed"
  exit 1
fi
echo "all checks passed"
