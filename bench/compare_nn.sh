#!/bin/bash
# gazedrop's PilotNet engine next to the PyTorch anchor, in one run (PERF.md: compare ratios only).
# usage: bench/compare_nn.sh [BUILD_DIR=build] [THREADS=2]
# Runs BUILD_DIR/bench_nn (inference batch 32, MC T=50 for 1 and 16 images, training batch 64; 7
# repetitions each), then ../shared/bench/torch-anchor THREADS right after it, and prints both and the
# ratios gazedrop / torch (> 1: gazedrop is faster). Like the anchor's harness, gazedrop's figure is the
# median of the clean repetitions (other processes used < 0.15 cores meanwhile); "NOISY" when none was.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
threads=${2:-2}
anchor=${TORCH_ANCHOR:-$here/../shared/bench/torch-anchor}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
"$build/bench_nn" --benchmark_filter="BM_(infer/threads:$threads/batch:32|mc_T50/threads:$threads|train/threads:$threads)/" \
  --benchmark_repetitions=7 --benchmark_min_time=1 --benchmark_format=json --benchmark_out="$out/gd.json" \
  --benchmark_out_format=json >/dev/null
"$anchor" "$threads" --json "$out/torch.json" --only infer_eval_b32,mc_T50_n1,mc_T50_n16,train_b64 >&2
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
/usr/bin/python3 - "$out/gd.json" "$out/torch.json" "$threads" <<'PY'
import json, statistics, sys
gd = json.load(open(sys.argv[1]))["benchmarks"]
torch = json.load(open(sys.argv[2]))["results"]
t = sys.argv[3]
def ours(prefix, key):
    runs = [b for b in gd if b["name"].startswith(prefix) and b.get("run_type") == "iteration"]
    clean = [b for b in runs if b["foreign"] < 0.15]
    use = clean or runs
    v = [b[key] for b in use]
    return statistics.median(v), f"{len(clean)}/{len(runs)}" + ("" if clean else " NOISY")
rows = [("eval batch 32, img/s", f"BM_infer/threads:{t}/batch:32/", "img/s", "infer_eval_b32", "imgs_per_s", True),
        ("MC T=50, 1 image, ms/image", f"BM_mc_T50/threads:{t}/images:1/", "ms/img", "mc_T50_n1", "ms_per_image", False),
        ("MC T=50, 16 images, ms/image", f"BM_mc_T50/threads:{t}/images:16/", "ms/img", "mc_T50_n16", "ms_per_image", False),
        ("training batch 64, samples/s", f"BM_train/threads:{t}/batch:64/", "img/s", "train_b64", "imgs_per_s", True)]
print(f"{'workload (' + t + ' threads)':32s} {'gazedrop':>9s} {'clean':>9s} {'torch':>9s} {'clean':>9s} {'ratio':>6s}")
for label, prefix, key, tkey, tfield, higher_better in rows:
    med, clean = ours(prefix, key)
    r = torch[tkey]
    ref = r[tfield]
    tclean = f"{r['clean_blocks']}/{r['total_blocks']}" + (" NOISY" if r.get("noisy") else "")
    ratio = med / ref if higher_better else ref / med
    print(f"{label:32s} {med:9.1f} {clean:>9s} {ref:9.1f} {tclean:>9s} {ratio:6.2f}")
PY
