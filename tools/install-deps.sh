#!/usr/bin/env bash
# Installs kplan's build and test dependencies from Debian bookworm packages.
# Idempotent: packages already present are skipped, so re-running is cheap.
#
#   tools/install-deps.sh          build and test dependencies
#   tools/install-deps.sh image    also what deploy/test-image.sh needs
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libabsl-dev libspdlog-dev libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-yaml
)
for group in "$@"; do
  case "$group" in
    image) PACKAGES+=(buildah debootstrap fuse-overlayfs uidmap) ;;
    *) echo "install-deps: unknown group $group (known: image)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
