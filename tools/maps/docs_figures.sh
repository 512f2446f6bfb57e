#!/usr/bin/env bash
# Regenerates the example maps in data/maps/ (kplan-mapgen, fixed seeds), the
# figures in docs/maps/ and the scenario table of docs/maps.md (printed on
# stdout as Markdown), with a kplan-server of its own on a free loopback
# port and the shipped 4-symbol table. Needs ./tools/build.sh first.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=build/bin
table=kplan-b4-d12
# Every search: exact mode, at most 20 M nodes and 2 GiB.
search=(cops --actions=4 --table="$table" --mode=exact --max_nodes=20000000
        --max_memory_bytes=2147483648)

"$bin/kplan-mapgen" --kind=maze --corridor_width=3 --width=64 --height=64 \
  --seed=1 --out=data/maps/maze3-64.map --scen=data/maps/maze3-64.scen \
  --problems=10 --scen_seed=1
"$bin/kplan-mapgen" --kind=rooms --width=64 --height=64 --seed=1 \
  --out=data/maps/rooms-64.map --scen=data/maps/rooms-64.scen \
  --problems=10 --scen_seed=1
"$bin/kplan-mapgen" --kind=random --width=64 --height=64 --seed=1 \
  --out=data/maps/random-64.map --scen=data/maps/random-64.scen \
  --problems=10 --scen_seed=1

exec 3< <(exec "$bin/kplan-server" --host=127.0.0.1 --port=0 \
  --metrics_port=-1 --log_level=warn)
server_pid=$!
trap 'kill -TERM "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true' EXIT
while read -r line <&3; do
  case $line in *"listening on"*) break ;; esac
done
kplan=("$bin/kplan" --server="${line##* }")

# One problem per map, drawn with the three simplest shortest paths found
# and the plain breadth-first search's path.
"${kplan[@]}" "${search[@]}" --scen=data/maps/maze3-64.scen --scen_index=1 \
  --k=3 --svg=docs/maps/maze3-64.svg >/dev/null
"${kplan[@]}" "${search[@]}" --scen=data/maps/rooms-64.scen --scen_index=8 \
  --k=3 --svg=docs/maps/rooms-64.svg >/dev/null
"${kplan[@]}" "${search[@]}" --scen=data/maps/random-64.scen --scen_index=5 \
  --k=3 --svg=docs/maps/random-64.svg >/dev/null

# The batch over one scenario file, as a Markdown table.
"${kplan[@]}" --format=jsonl "${search[@]}" --scen=data/maps/rooms-64.scen |
python3 -c '
import json, sys
print("| # | start | goal | moves | simplest: bits | turns | BFS: bits | turns | nodes | s | stop |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for line in sys.stdin:
    r = json.loads(line)
    cell = lambda c: "(%d,%d)" % (c["x"], c["y"])
    if r.get("error"):
        print("| %s | %s | %s | error: %s |" % (r["index"], cell(r["start"]),
              cell(r["goal"]), r["error"]["message"]))
        continue
    s = r.get("simplest") or {}
    found = bool(s.get("actions"))
    print("| %s | %s | %s | %d | %s | %s | %.1f | %d | %s | %.2f | %s |" % (
        r["index"], cell(r["start"]), cell(r["goal"]), r["shortest_moves"],
        "%.1f" % s["complexity"] if found else "none",
        r["simplest_turns"] if found else "-",
        r["bfs_path"]["complexity"], r["bfs_turns"], r["nodes_expanded"],
        r["elapsed_seconds"], r["stop_reason"].replace("STOP_REASON_", "")))
'
