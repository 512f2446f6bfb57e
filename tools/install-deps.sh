#!/usr/bin/env bash
# Installs kplan's build and test dependencies from Debian bookworm packages.
# Idempotent: packages already present are skipped, so re-running is cheap.
#
#   tools/install-deps.sh              build and test dependencies
#   tools/install-deps.sh build-only   only what compiling the binaries needs
#                                      (the Dockerfile's builder stage)
#   tools/install-deps.sh image        also what deploy/test-image.sh needs
#   tools/install-deps.sh fuzz         also clang and libFuzzer for
#                                      tools/fuzz.sh (not in the default set:
#                                      the LLVM toolchain is a large download)
set -euo pipefail

BUILD=(
  build-essential cmake pkg-config
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libabsl-dev libspdlog-dev prometheus-cpp-dev libcli11-dev
)
# python3-venv, -pip, -setuptools and -wheel: the Python caller installs
# as a package (pip install --no-build-isolation client/python, in a venv).
TEST=(
  git libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-yaml python3-grpcio python3-protobuf nodejs openssl
  python3-venv python3-pip python3-setuptools python3-wheel
)
FUZZ=(clang-14 libclang-rt-14-dev libfuzzer-14-dev)
PACKAGES=("${BUILD[@]}" "${TEST[@]}")
# npm: Debian's nodejs needs the npm package; NodeSource's bundles npm and
# conflicts with it.
command -v npm >/dev/null || PACKAGES+=(npm)
for group in "$@"; do
  case "$group" in
    build-only) PACKAGES=("${BUILD[@]}") ;;
    image) PACKAGES+=(buildah debootstrap fuse-overlayfs uidmap) ;;
    fuzz) PACKAGES+=("${FUZZ[@]}") ;;
    *) echo "install-deps: unknown group $group (known: build-only, image, fuzz)" >&2
       exit 2 ;;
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
