#!/bin/bash
# The gaze network (Pix2Pix U-Net generator, PatchGAN discriminator) next to PyTorch, in one run
# (docs/nn-speed.md, "The gaze network"): for each thread count, bench_gaze_net (the generator's
# inference at batch 1 and 16, the training step at batch 16), then bench/torch_gaze.py on the same
# network, built from a gaze model file's layer list, in the torch anchor's fastest setup (jemalloc
# that never returns memory, one OpenBLAS thread, torch.set_num_threads); then both figures and the
# ratio gazedrop / torch (> 1: gazedrop is faster). Figures are medians of the repetitions that other
# processes left alone (< 0.15 cores); "NOISY" when none was.
# usage: bench/compare_torch_gaze.sh [--build DIR] [--threads "1 2"] [--model GAZE.gdm] [--repetitions N]
# Needs Debian's python3-torch and libjemalloc2 (../shared/bench/torch-anchor installs them).
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=$here/build
threads="1 2"
model=$here/sample_data/models/gaze.gdm
reps=5
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --model) model=$2; shift 2 ;;
    --repetitions) reps=$2; shift 2 ;;
    -h|--help) sed -n 2,10p "$0"; exit 0 ;;
    *) echo "compare_torch_gaze.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
py=/usr/bin/python3  # Debian's, with python3-torch
"$py" -c 'import torch' 2>/dev/null || { echo "compare_torch_gaze.sh: $py has no torch (apt-get install python3-torch)" >&2; exit 1; }
[ -x "$build/bench_gaze_net" ] || { echo "compare_torch_gaze.sh: $build/bench_gaze_net not found" >&2; exit 1; }
jem=$(ldconfig -p | awk '/libjemalloc\.so\.2 /{print $NF; exit}')
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for t in $threads; do
  echo "== $t thread(s): gazedrop (load average $(cut -d' ' -f1-3 /proc/loadavg))" >&2
  "$build/bench_gaze_net" --benchmark_filter="/threads:$t/" --benchmark_repetitions="$reps" \
    --benchmark_format=json 2>/dev/null >"$out/gd$t.json"
  echo "== $t thread(s): torch" >&2
  env -u OPENBLAS_CORETYPE MALLOC_CONF=dirty_decay_ms:-1,muzzy_decay_ms:-1 ${jem:+LD_PRELOAD=$jem} \
    OMP_NUM_THREADS="$t" OPENBLAS_NUM_THREADS=1 "$py" "$here/bench/torch_gaze.py" "$model" --threads "$t" \
    >"$out/torch$t.json"
  "$py" - "$out/gd$t.json" "$out/torch$t.json" "$t" <<'PY'
import json, statistics, sys
gd, torch, t = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), sys.argv[3]
runs = {}
for b in gd["benchmarks"]:
    if b.get("run_type") == "iteration":
        runs.setdefault(b["run_name"], []).append(b)
print(f"\n{t} thread(s)")
print(f"{'workload':28s} {'gazedrop img/s':>15s} {'torch img/s':>12s} {'ratio':>6s} {'GFLOP/s':>8s}")
for name, key in ((f"BM_gaze_infer/threads:{t}/batch:1", "gaze_infer_b1"),
                  (f"BM_gaze_infer/threads:{t}/batch:16", "gaze_infer_b16"),
                  (f"BM_gaze_train/threads:{t}/batch:16", "gaze_train_b16")):
    reps = runs.get(name + "/real_time", [])
    clean = [r for r in reps if r["foreign"] < 0.15]
    use = clean or reps
    g = statistics.median(r["img/s"] for r in use)
    gf = statistics.median(r["GFLOP/s"] for r in use)
    tr = torch[key]
    note = (" NOISY" if not clean else "") + (" torch NOISY" if tr["noisy"] else "")
    print(f"{key:28s} {g:15.1f} {tr['img_per_s']:12.1f} {g / tr['img_per_s']:6.2f} {gf:8.1f}{note}")
PY
done
