#!/usr/bin/env bash
# Installs the dependencies, builds kplan, starts kplan-server on a free
# loopback port, and through the kplan CLI: checks its health, lists its
# tables, estimates a few complexities, and streams COPS on the paper's small
# room (10 x 10, start (1,1), goal (10,10), T = 17), printing the room with
# the first trajectory. Then stops the server.
set -euo pipefail
cd "$(dirname "$0")/.."
./tools/build.sh

server_flags=(--host=127.0.0.1 --port=0 --metrics_port=0 --log_level=warn)
table=""
actions=4
if [ -f data/ctm/kplan-b5-d12.kctm ]; then
  table="kplan-b5-d12"  # the paper's setting: 5 actions, 5-symbol table
  actions=5
elif [ -f data/ctm/kplan-b4-d12.kctm ]; then
  table="kplan-b4-d12"
elif [ -f ../shared/ctm/ctm-b4-d12.tsv ]; then
  echo "demo: data/ctm/ has no tables yet; using the published tables in ../shared/ctm/"
  server_flags+=(--ctm_dir=../shared/ctm)
  table="ctm-b4-d12"
else
  echo "demo: no CTM tables found (neither data/ctm/*.kctm nor ../shared/ctm/);"
  echo "demo: BDM needs a table, so this demo shows the LZ76 estimator only."
fi

# The server prints "kplan-server listening on HOST:PORT" once it serves.
exec 3< <(exec ./build/bin/kplan-server "${server_flags[@]}")
server_pid=$!
trap 'kill -TERM "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true' EXIT
# An earlier "metrics on" line gives the Prometheus endpoint.
while read -r line <&3; do
  case $line in
    *"metrics on"*) metrics=${line##* } ;;
    *"listening on"*) break ;;
  esac
done
address=${line##* }
echo "demo: kplan-server is listening on $address"

kplan=(./build/bin/kplan --server="$address")
"${kplan[@]}" health
echo
"${kplan[@]}" tables
echo
# Action sequences of the paper's 10x10 room (0 right, 1 down, 2 left, 3 up):
# batches, alternation, and an irregular walk.
sequences=(000000000111111111 010101010101010101 001011010110100111 013012302130120312)
if [ -n "$table" ]; then
  echo "BDM (recursive partition, block 12, min length 2) with table $table, in bits:"
  values=$("${kplan[@]}" complexity --table="$table" --partition=recursive --block=12 --min_length=2 "${sequences[@]}")
else
  echo "LZ76 phrase counts:"
  values=$("${kplan[@]}" complexity --estimator=lz76 "${sequences[@]}")
fi
paste <(printf '%s\n' "${sequences[@]}") <(printf '%s\n' "$values")

if [ -n "$table" ]; then
  echo
  echo "COPS on the paper's small room with $actions actions and table $table"
  echo "(sequences stream in as they are found):"
  "${kplan[@]}" cops --preset=eval1 --grid=10 --actions="$actions" \
    --table="$table" --k=8
fi
