#!/bin/bash
# Runs one libFuzzer target for SECONDS (docs/testing.md): builds it if needed into build-fuzz/
# (clang-14, -DGAZEDROP_FUZZ=ON), seeds it from tests/fuzz/corpus/TARGET/ and, when present, from
# excerpts of ../shared/realdata (made here at run time, never committed), and saves crashes, hangs
# (> 1 s) and out-of-memory inputs (> 2 GB) to build-fuzz/findings/TARGET/. New coverage goes to
# build-fuzz/corpus/TARGET/; copy an input that found something into tests/fuzz/corpus/TARGET/.
#   tools/fuzz.sh TARGET SECONDS [--stop] [libFuzzer flags...]   (--stop: stop at the first finding)
#   tools/fuzz.sh --list
set -euo pipefail
cd "$(dirname "$0")/.."
targets=$(sed -n '/^set(GAZEDROP_FUZZ_TARGETS/,/)/p' tests/fuzz/CMakeLists.txt |
          sed 's/^set(GAZEDROP_FUZZ_TARGETS//; s/)//' | tr -s ' \n' '\n' | grep -v '^$')
if [ "${1:-}" = --list ]; then echo "$targets"; exit 0; fi
if [ $# -lt 2 ] || ! grep -qx -- "$1" <<<"$targets"; then
  echo "usage: tools/fuzz.sh TARGET SECONDS [--stop] [libFuzzer flags...]; targets:" $targets >&2
  exit 2
fi
target=$1 seconds=$2
shift 2
stop=0
if [ "${1:-}" = --stop ]; then stop=1; shift; fi

build=build-fuzz
if [ ! -f $build/CMakeCache.txt ]; then
  CC=clang-14 CXX=clang++-14 cmake -S . -B $build -DCMAKE_BUILD_TYPE=Fuzz -DGAZEDROP_FUZZ=ON \
    -DGAZEDROP_BUILD_BENCH=OFF >/dev/null
fi
cmake --build $build --target fuzz_$target -j"${FUZZ_JOBS:-2}" >/dev/null

case $target in
  driving_model|gaze_model|gaze_maps) max_len=65536 ;;  # a tiny gaze network is ~40 KB
  *) max_len=16384 ;;
esac

# Real recordings as extra seeds, cut to max_len (their licences do not all allow committing them).
real=../shared/realdata
seeds=$build/realdata-seeds/$target
mkdir -p "$seeds"
excerpt() { [ -f "$real/$1" ] && head -c $max_len "$real/$1" >"$seeds/$(basename "$1")" || true; }
case $target in
  import_udacity)   excerpt udacity/driving_log.csv ;;
  import_pupil)     excerpt pupil/gaze_positions.csv ;;
  import_tobii_csv) excerpt tobii/4Ctest.csv ;;
  import_dreyeve)   excerpt dreyeve/01/etg_samples.txt ;;
  import_datad)     excerpt datad/feature_0.csv ;;
  gaze_maps)        [ -f "$real/dreyeve/01/mean_gt.png" ] && cp "$real/dreyeve/01/mean_gt.png" "$seeds/" || true ;;
esac

mkdir -p $build/corpus/$target $build/findings/$target
# The harnesses of the readers that take a path write each input as a file: on a tmpfs that costs no
# disk writes (the same reader code runs; docs/testing.md, "Speed").
if [ -z "${TMPDIR:-}" ] && [ -d /dev/shm ] && [ -w /dev/shm ]; then export TMPDIR=/dev/shm; fi
# ASan's allocation stacks (malloc_context_size) and a 256 MB quarantine cost a third of the
# executions of these small inputs; a finding is reproduced with its stacks by replay_TARGET.
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:malloc_context_size=0:quarantine_size_mb=16}
keep_going=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
[ $stop = 1 ] && keep_going=()
exec $build/fuzz_$target "${keep_going[@]}" -max_len=$max_len -timeout=1 -rss_limit_mb=2048 \
  -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix=$build/findings/$target/ "$@" \
  $build/corpus/$target tests/fuzz/corpus/$target "$seeds"
