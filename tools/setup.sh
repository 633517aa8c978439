#!/bin/sh
# Installs, from Debian's archive, exactly what gazedrop's build and tests need. Idempotent, and
# quiet when everything is already installed. Needs root only when something is missing.
# libopenblas0-pthread makes OpenBLAS the system BLAS, as on many machines (python3-numpy pulls it
# in): the TUI's job tests must pass beside its thread pool and fork handler (docs/review-tui.md).
set -eu
# g++ brings ASan and UBSan (libasan8, libubsan1) for the sanitizer run of .ci/run, whose fuzz
# corpus replays need no clang; clang-format (14) checks the formatting there. `--fuzz` adds clang
# and libFuzzer for tools/fuzz.sh (docs/testing.md). ffmpeg (the command; OpenCV already brings its
# libraries) makes the variable-frame-rate video that a video-drive test needs: OpenCV's VideoWriter
# can only write a constant rate. Open MPI (libopenmpi-dev, openmpi-bin) builds and tests the
# data-parallel training (docs/training.md, "Several processes").
pkgs="g++ cmake make pkg-config libopencv-dev libeigen3-dev libncurses-dev nlohmann-json3-dev libcli11-dev
      libgtest-dev libgmock-dev libbenchmark-dev tmux libopenblas0-pthread clang-format ffmpeg libopenmpi-dev openmpi-bin"
[ "${1:-}" = --fuzz ] && pkgs="$pkgs clang-14 libclang-rt-14-dev"
missing=""
for p in $pkgs; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
if [ "$(id -u)" != 0 ]; then
  echo "tools/setup.sh: these packages are missing:$missing; run me as root (or with sudo) to install them" >&2
  exit 1
fi
echo "tools/setup.sh: installing$missing" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
# shellcheck disable=SC2086
apt-get install -y -qq --no-install-recommends $missing >/dev/null
