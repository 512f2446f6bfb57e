#!/usr/bin/env bash
# Builds the kplan image from the unchanged top-level Dockerfile and
# smoke-tests it, without a Docker engine or a registry:
#   1. makes the base images debian:bookworm and debian:bookworm-slim
#      locally with debootstrap (once; they are kept in buildah's storage),
#   2. builds the Dockerfile with buildah (chroot isolation),
#   3. starts the image's entrypoint on a free loopback port, runs the
#      image's HEALTHCHECK command, checks that it serves every table of
#      the install tree (/usr/local/share/kplan/ctm) and runs a complexity
#      request against it,
#   4. reports the image size.
# Needs root (debootstrap, buildah). Work files go to $KPLAN_IMAGE_WORK.
# The image is built in Docker format: OCI images drop HEALTHCHECK.
set -euo pipefail
cd "$(dirname "$0")/.."
./tools/install-deps.sh image

export STORAGE_DRIVER=vfs  # works without overlay support in the sandbox
work=${KPLAN_IMAGE_WORK:-/var/tmp/kplan-image}
mirror=${KPLAN_DEBIAN_MIRROR:-http://deb.debian.org/debian}
image=localhost/kplan:test
mkdir -p "$work"

have_image() { buildah inspect --type image "$1" >/dev/null 2>&1; }

# A Debian base image from a debootstrap root file system. The slim variant
# drops documentation and locales, as Debian's -slim images do.
make_base() {
  local name=$1 slim=$2 rootfs=$work/rootfs
  have_image "$name" && return 0
  if [ ! -x "$rootfs/bin/bash" ]; then
    echo "test-image: debootstrap bookworm into $rootfs"
    rm -rf "$rootfs.tmp"
    debootstrap --variant=minbase bookworm "$rootfs.tmp" "$mirror" >"$work/debootstrap.log"
    rm -rf "$rootfs.tmp/var/cache/apt/archives/"*.deb
    mv "$rootfs.tmp" "$rootfs"
  fi
  local ctr
  ctr=$(buildah from scratch)
  buildah copy --quiet "$ctr" "$rootfs" / >/dev/null
  if [ "$slim" = 1 ]; then
    buildah run --isolation chroot "$ctr" -- sh -c \
      'rm -rf /usr/share/doc/* /usr/share/man/* /usr/share/info/* /usr/share/locale/*'
  fi
  buildah config --env PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    --cmd /bin/bash "$ctr"
  buildah commit --quiet "$ctr" "$name" >/dev/null
  buildah rm "$ctr" >/dev/null
  echo "test-image: made base image $name"
}
make_base docker.io/library/debian:bookworm 0
make_base docker.io/library/debian:bookworm-slim 1

echo "test-image: building $image from Dockerfile"
start=$(date +%s)
buildah bud --isolation chroot --format docker --pull-never --layers -f Dockerfile -t "$image" . \
  >"$work/build.log" 2>&1 || { tail -50 "$work/build.log"; exit 1; }
echo "test-image: built in $(( $(date +%s) - start )) s"

# Run the image's own entrypoint and environment, on a free port.
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
buildah inspect --type image "$image" >"$work/inspect.json"
mapfile -t entrypoint < <(python3 -c '
import json, sys
print("\n".join(json.load(open(sys.argv[1]))["OCIv1"]["config"]["Entrypoint"]))' "$work/inspect.json")
healthcheck=$(python3 -c '
import json, sys
test = json.load(open(sys.argv[1]))["Docker"]["config"]["Healthcheck"]["Test"]
print(test[1] if test[0] == "CMD-SHELL" else " ".join(test[1:]))' "$work/inspect.json")
ctr=$(buildah from "$image")
cleanup() {
  # buildah ends the server with SIGKILL and exits 1 then; that status must
  # not become the script's (the checks above already passed or failed).
  if [ -n "${server_pid:-}" ]; then
    kill -TERM "$server_pid" 2>/dev/null || true
    wait "$server_pid" 2>/dev/null || true
  fi
  buildah rm "$ctr" >/dev/null 2>&1 || true
}
trap cleanup EXIT
exec 3< <(exec buildah run --isolation chroot --env FLAGS_host=127.0.0.1 --env FLAGS_port="$port" \
  --env FLAGS_metrics_port=0 \
  "$ctr" -- "${entrypoint[@]}" 2>"$work/server.log")
server_pid=$!
while read -r line <&3; do
  echo "test-image: $line"
  case $line in *"listening on"*) break ;; esac
done
[[ $line == *"listening on"* ]] || { cat "$work/server.log"; exit 1; }

in_image() { buildah run --isolation chroot --env FLAGS_port="$port" "$ctr" -- "$@"; }
echo "test-image: HEALTHCHECK: $healthcheck"
in_image sh -c "$healthcheck"
in_image kplan tables --server=127.0.0.1:"$port"
# The server found the install tree's tables next to its folder, with no
# --ctm_dir: it serves every table file of /usr/local/share/kplan/ctm.
served=$(in_image kplan tables --server=127.0.0.1:"$port" | awk 'NR > 1' | wc -l)
shipped=$(in_image sh -c 'ls /usr/local/share/kplan/ctm | grep -c -e "\.kctm$" -e "\.tsv$"')
if [ "$served" -eq 0 ] || [ "$served" != "$shipped" ]; then
  echo "test-image: serves $served tables, /usr/local/share/kplan/ctm holds $shipped"
  cat "$work/server.log"
  exit 1
fi
# kplan-ctm (the table build Jobs' tool) runs in the image and reads a
# shipped table.
first=$(in_image sh -c 'ls /usr/local/share/kplan/ctm/*.kctm | head -1')
in_image kplan-ctm info "$first" > /dev/null
table=$(in_image kplan tables --server=127.0.0.1:"$port" | awk 'NR > 1 && $2 == 4 {print $1; exit}')
if [ -n "$table" ]; then
  in_image kplan complexity --server=127.0.0.1:"$port" --table="$table" 000000000111111111
else
  echo "test-image: the image has no alphabet-4 table; checking LZ76 instead"
  in_image kplan complexity --server=127.0.0.1:"$port" --estimator=lz76 0001101001000101
fi
# The non-root user from the Dockerfile.
[ "$(in_image id -u)" = 10001 ] || { echo "test-image: not running as uid 10001"; exit 1; }
echo "test-image: image size $(buildah images --format '{{.Size}}' "$image")"
echo "test-image: OK"
