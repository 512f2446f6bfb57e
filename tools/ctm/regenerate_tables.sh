#!/usr/bin/env bash
# Rebuilds the CTM tables shipped in data/ctm/ with the exact commands that
# produced them (data/ctm/README.md lists their CPU time). Every table is a
# deterministic function of its commands, whatever the thread count; a table
# grown from several samples (seeds) is built part by part and merged, which
# gives the shipped file byte for byte.
#
#   tools/ctm/regenerate_tables.sh [KPLAN_CTM [OUT_DIR [TABLE...]]]
#
# KPLAN_CTM defaults to build/bin/kplan-ctm, OUT_DIR to data/ctm; TABLE names
# (e.g. kplan-b4-d12) restrict the run to those tables.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
ctm="${1:-$root/build/bin/kplan-ctm}"
out="${2:-$root/data/ctm}"
shift $(( $# < 2 ? $# : 2 ))
mkdir -p "$out"

# name | arguments of kplan-ctm build [; arguments of the next part ...]
TABLES=(
  "kplan-b2-d12|--states 5 --symbols 2 --exhaustive --max_steps 500 --max_length 12"
  "kplan-b3-d12|--states 4 --symbols 3 --samples 2982739968 --seed 1 --max_steps 2000 --max_length 12"
  "kplan-b4-d12|--states 4 --symbols 4 --samples 5563482112 --seed 1 --max_steps 2000 --max_length 12;--states 4 --symbols 4 --samples 6785728512 --seed 2 --max_steps 2000 --max_length 12;--states 4 --symbols 4 --samples 58776682496 --seed 3 --max_steps 2000 --max_length 12"
  "kplan-b5-d12|--states 4 --symbols 5 --samples 13051297792 --seed 1 --max_steps 2000 --max_length 12"
  "kplan-b6-d11|--states 4 --symbols 6 --samples 2331705344 --seed 1 --max_steps 2000 --max_length 11"
  "kplan-b7-d11|--states 4 --symbols 7 --samples 2234908672 --seed 1 --max_steps 2000 --max_length 11"
  "kplan-b8-d11|--states 4 --symbols 8 --samples 2162819072 --seed 1 --max_steps 2000 --max_length 11"
  "kplan-b9-d11|--states 4 --symbols 9 --samples 1994457088 --seed 1 --max_steps 2000 --max_length 11"
)

parts_dir="$(mktemp -d)"
trap 'rm -rf "$parts_dir"' EXIT
for entry in "${TABLES[@]}"; do
  name="${entry%%|*}"
  IFS=';' read -r -a parts <<< "${entry#*|}"
  if [ $# -gt 0 ] && [[ " $* " != *" $name "* ]]; then continue; fi
  if [ "${#parts[@]}" -eq 1 ]; then
    echo "== $name: kplan-ctm build ${parts[0]}"
    # shellcheck disable=SC2086
    "$ctm" build ${parts[0]} --out "$out/$name.kctm"
    continue
  fi
  files=()
  for i in "${!parts[@]}"; do
    echo "== $name, part $i: kplan-ctm build ${parts[$i]}"
    # shellcheck disable=SC2086
    "$ctm" build ${parts[$i]} --out "$parts_dir/$name.$i.kctm"
    files+=("$parts_dir/$name.$i.kctm")
  done
  echo "== $name: kplan-ctm merge of ${#files[@]} parts"
  "$ctm" merge "${files[@]}" --out "$out/$name.kctm"
done
