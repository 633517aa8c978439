#!/bin/bash
# Data-parallel training on this machine (docs/training.md, "Several processes"): samples/s of one
# process with 2 threads against 2 processes (mpirun) with 1 thread each, for the driving model and
# the gaze network, the bytes each rank sends per step, and a projection to 8 and 32 nodes from the
# measured time per shard and the exchange's size. The runs that must give the same model are
# checked to (cmp of the model files).
# usage: bench/mpi_train.sh [--build DIR] [--seconds S] [--epochs E] [--gbit G] [--work DIR] [--keep]
#   S: seconds per simulated drive (5 drives at 10 fps; default 200, 10,000 frames)
#   G: the cluster's link in Gbit/s for the projection (default 10)
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=$here/build
seconds=200
epochs=2
gbit=10
work=""
keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --epochs) epochs=$2; shift 2 ;;
    --gbit) gbit=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    -h|--help) sed -n 2,10p "$0"; exit 0 ;;
    *) echo "mpi_train.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
[ -n "$work" ] || work=$(mktemp -d /tmp/gazedrop-mpi.XXXXXX)
mkdir -p "$work"
[ "$keep" = 1 ] || trap 'rm -rf "$work"' EXIT
gd=$build/gazedrop
py=/usr/bin/python3
mpi="mpirun --oversubscribe"
[ "$(id -u)" = 0 ] && mpi="$mpi --allow-run-as-root"

echo "mpi_train: simulating 5 drives of $seconds s at 10 fps" >&2
"$gd" sim --out "$work/ds" --seconds "$seconds" --seed 1 --fps 10 --json --quiet >"$work/sim.json"

# run NAME LAUNCHER ARGS...: one training; its JSON in $work/NAME.json, its wall time in NAME.wall
run() {
  local name=$1 launcher=$2
  shift 2
  echo "mpi_train: $name" >&2
  local t0 t1
  t0=$(date +%s.%N)
  $launcher "$gd" "$@" --out "$work/$name.gdm" --json --quiet >"$work/$name.json"
  t1=$(date +%s.%N)
  $py -c "print($t1 - $t0)" >"$work/$name.wall"
}
train="train $work/ds --epochs $epochs --batch 64"
run classic "" $train --threads 2
run k8_np1 "" $train --threads 2 --shards 8
run k8_np2 "$mpi -np 2" $train --threads 1
run k2_np1 "" $train --threads 2 --shards 2
run k2_np2 "$mpi -np 2" $train --threads 1 --shards 2
gaze="gaze train $work/ds --epochs 1 --batch 16"
run gaze_k2_np1 "" $gaze --threads 2 --shards 2
run gaze_k2_np2 "$mpi -np 2" $gaze --threads 1 --shards 2

same() { cmp -s "$work/$1.gdm" "$work/$2.gdm" && echo "same" || echo "DIFFERENT"; }
echo "models: k8 np1 vs np2 $(same k8_np1 k8_np2); k2 np1 vs np2 $(same k2_np1 k2_np2); gaze k2 np1 vs np2 $(same gaze_k2_np1 gaze_k2_np2)"

$py - "$work" "$gbit" <<'PY'
import json, math, sys
work, gbit = sys.argv[1], float(sys.argv[2])
def load(n):
    d = json.load(open(f"{work}/{n}.json"))
    d["wall"] = float(open(f"{work}/{n}.wall").read())
    return d
def driving_rate(d):  # samples/s over the training (steps and validation), the preparation left out
    s = sum(d[k]["train_frames"] * d[k]["epochs_run"] for k in ("follow", "overtake"))
    return s / d["seconds"]
def gaze_rate(d):
    return d["train_frames"] * d["epochs_run"] / d["seconds"]
rows = [("classic", "1 process x 2 threads, 1 shard", driving_rate),
        ("k8_np1", "1 process x 2 threads, 8 shards", driving_rate),
        ("k8_np2", "2 processes x 1 thread, 8 shards", driving_rate),
        ("k2_np1", "1 process x 2 threads, 2 shards", driving_rate),
        ("k2_np2", "2 processes x 1 thread, 2 shards", driving_rate),
        ("gaze_k2_np1", "gaze: 1 process x 2 threads, 2 shards", gaze_rate),
        ("gaze_k2_np2", "gaze: 2 processes x 1 thread, 2 shards", gaze_rate)]
base = driving_rate(load("classic"))
print(f"{'run':42s} {'samples/s':>10s} {'vs classic':>10s} {'wall s':>7s} {'bytes sent/rank/step':>21s}")
for name, label, rate in rows:
    d = load(name)
    r = rate(d)
    sent = d.get("processes", {}).get("bytes_sent_per_rank_per_step", 0)
    rel = f"{r / base:.2f}" if not name.startswith("gaze") else ""
    print(f"{label:42s} {r:10.0f} {rel:>10s} {d['wall']:7.1f} {sent:21d}")
# Projection: nodes like this one (2 cores), 8 samples per shard and one shard per node (batch 8N),
# each step = one shard's forward and backward + log2 N rounds of one record each way.
k8 = load("k8_np1")
t_shard = 8 / driving_rate(k8)  # s per shard of 8 samples, validation included
gz = load("gaze_k2_np1")
t_gshard = 8 / gaze_rate(gz)    # gaze: shards of 8 of its batch 16
bw, lat = gbit * 1e9 / 8, 20e-6
print(f"\nprojection ({gbit:g} Gbit/s links, {lat*1e6:.0f} us per message; one shard of 8 samples per node):")
print(f"{'nodes':>5s} {'batch':>6s} {'driving samples/s':>18s} {'speed-up':>9s} {'comm share':>10s} {'gaze samples/s':>15s} {'speed-up':>9s}")
for n in (1, 2, 8, 32):
    rounds = int(math.log2(n))
    comm = rounds * (1004512 / bw + lat)
    gcomm = rounds * ((1809760 + 171296) / bw + 2 * lat)
    step, gstep = t_shard + comm, t_gshard + gcomm
    print(f"{n:5d} {8*n:6d} {8*n/step:18.0f} {8*n/step/driving_rate(k8):9.1f} {comm/step:10.2f} {8*n/gstep:15.1f} {8*n/gstep/gaze_rate(gz):9.1f}")
PY
