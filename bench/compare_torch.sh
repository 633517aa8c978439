#!/bin/bash
# gazedrop's PilotNet engine next to the PyTorch anchor, in one run (docs/nn-speed.md: the machine is noisy,
# compare ratios measured side by side, never absolute figures from different runs).
# usage: bench/compare_torch.sh [--build DIR] [--threads "1 2"] [--repetitions N] [--rounds R] [--json FILE]
# For each thread count: BUILD_DIR/bench_nn (inference batch 1/32/256, MC T=50 for 1 and 16 images,
# training batch 64; N repetitions each, default 5), then ../shared/bench/torch-anchor THREADS right
# after it; then one table per thread count: both figures, the ratio gazedrop / torch (> 1: gazedrop is
# faster), gazedrop's GFLOP/s and fraction of the measured peak (216 GFLOP/s per core), torch's GFLOP/s.
# Like the anchor's harness, gazedrop's figure is the median of the clean repetitions (other processes
# used < 0.15 cores meanwhile); "NOISY" when none was clean (the median of all is shown then).
# --rounds R repeats the pair (gazedrop, then torch) R times per thread count and prints each round
# and, when R > 1, the median ratio per workload over the rounds where both sides were clean (over
# all rounds when none was). --json FILE saves every figure (both sides, per thread count and round).
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=$here/build
threads="1 2"
reps=5
rounds=1
json=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --repetitions) reps=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --json) json=$2; shift 2 ;;
    -h|--help) sed -n 2,16p "$0"; exit 0 ;;
    *) echo "compare_torch.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
anchor=${TORCH_ANCHOR:-$here/../shared/bench/torch-anchor}
[ -x "$build/bench_nn" ] || { echo "compare_torch.sh: $build/bench_nn not found (cmake --build $build --target bench_nn)" >&2; exit 1; }
[ -x "$anchor" ] || { echo "compare_torch.sh: torch anchor $anchor not found" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for t in $threads; do
  for r in $(seq 1 "$rounds"); do
    echo "== $t thread(s), round $r: gazedrop (load average $(cut -d' ' -f1-3 /proc/loadavg))" >&2
    "$build/bench_nn" --benchmark_filter="BM_(infer|mc_T50|train)/threads:$t/" \
      --benchmark_repetitions="$reps" --benchmark_min_time=0.5 --benchmark_format=json \
      --benchmark_out="$out/gd${t}_$r.json" --benchmark_out_format=json >/dev/null
    echo "== $t thread(s), round $r: torch anchor (load average $(cut -d' ' -f1-3 /proc/loadavg))" >&2
    "$anchor" "$t" --json "$out/torch${t}_$r.json" \
      --only infer_eval_b1,infer_eval_b32,infer_eval_b256,mc_T50_n1,mc_T50_n16,train_b64 >&2
  done
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
/usr/bin/python3 - "$out" "$json" "$rounds" $threads <<'PY'
import json, statistics, sys
out, json_path, rounds, threads = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:]
# (label, gazedrop benchmark, gazedrop counter, torch key, torch field, higher is better)
rows = [("eval batch 1, ms/image", "BM_infer/threads:{t}/batch:1/", "ms/batch", "infer_eval_b1", None, False),
        ("eval batch 32, img/s", "BM_infer/threads:{t}/batch:32/", "img/s", "infer_eval_b32", "imgs_per_s", True),
        ("eval batch 256, img/s", "BM_infer/threads:{t}/batch:256/", "img/s", "infer_eval_b256", "imgs_per_s", True),
        ("MC T=50, 1 image, ms/image", "BM_mc_T50/threads:{t}/images:1/", "ms/img", "mc_T50_n1", "ms_per_image", False),
        ("MC T=50, 16 images, ms/image", "BM_mc_T50/threads:{t}/images:16/", "ms/img", "mc_T50_n16", "ms_per_image", False),
        ("training batch 64, samples/s", "BM_train/threads:{t}/batch:64/", "img/s", "train_b64", "imgs_per_s", True)]
saved = {}
for t in threads:
  saved[t] = []
  for rnd in range(1, rounds + 1):
    gd = json.load(open(f"{out}/gd{t}_{rnd}.json"))["benchmarks"]
    torch = json.load(open(f"{out}/torch{t}_{rnd}.json"))["results"]
    def ours(prefix, key):
        runs = [b for b in gd if b["name"].startswith(prefix) and b.get("run_type") == "iteration"]
        clean = [b for b in runs if b["foreign"] < 0.15]
        use = clean or runs
        med = lambda k: statistics.median(b[k] for b in use)
        return med(key), med("GFLOP/s"), med("peak"), f"{len(clean)}/{len(runs)}" + ("" if clean else " NOISY"), bool(clean)
    print(f"\n{t} thread(s)" + (f", round {rnd}" if rounds > 1 else ""))
    print(f"{'workload':30s} {'gazedrop':>9s} {'clean':>9s} {'torch':>9s} {'clean':>9s} {'ratio':>6s}"
          f" {'GFLOP/s':>8s} {'peak':>5s} {'torch GFLOP/s':>13s}")
    for label, prefix, key, tkey, tfield, higher in rows:
        value, gflops, peak, clean, gclean = ours(prefix.format(t=t), key)
        r = torch[tkey]
        ref = r[tfield] if tfield else r["median_s"] * 1e3
        tclean = f"{r['clean_blocks']}/{r['total_blocks']}" + (" NOISY" if r.get("noisy") else "")
        ratio = value / ref if higher else ref / value
        print(f"{label:30s} {value:9.2f} {clean:>9s} {ref:9.2f} {tclean:>9s} {ratio:6.2f} {gflops:8.1f}"
              f" {peak:5.2f} {r['gflops']:13.1f}")
        saved[t].append({"round": rnd, "workload": label, "gazedrop": value, "gazedrop_clean": clean,
                         "torch": ref, "torch_clean": tclean, "ratio": ratio, "gazedrop_gflops": gflops,
                         "gazedrop_peak_fraction": peak, "torch_gflops": r["gflops"],
                         "both_clean": gclean and not r.get("noisy")})
  if rounds > 1:
    print(f"\n{t} thread(s), median over rounds (both sides clean / rounds)")
    for label, *_ in rows:
        mine = [x for x in saved[t] if x["workload"] == label]
        good = [x for x in mine if x["both_clean"]] or mine
        print(f"{label:30s} ratio {statistics.median(x['ratio'] for x in good):6.2f}"
              f"  GFLOP/s {statistics.median(x['gazedrop_gflops'] for x in good):7.1f}"
              f"  peak {statistics.median(x['gazedrop_peak_fraction'] for x in good):5.2f}"
              f"  ({sum(x['both_clean'] for x in mine)}/{len(mine)} clean)")
print("\nratio = gazedrop / torch for throughput, torch / gazedrop for times: > 1 means gazedrop is faster")
if json_path:
    with open(json_path, "w") as f:
        json.dump({"threads": saved}, f, indent=1)
PY
