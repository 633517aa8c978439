#!/bin/bash
# The commands end to end against the kernels they run, in one run (docs/speed.md): each figure
# beside its reference from the same run and their ratio, since this machine is noisy.
# usage: bench/run_all.sh [--build DIR] [--seconds S] [--work DIR] [--keep]
#   train:  gazedrop train on a simulated dataset (5 drives of S s at 10 fps; default S = 400, 20,000
#           frames), samples/s over its whole run (decode, crop, gaze maps, augmentation, batching,
#           validation) vs BM_train (2 threads, batch 64)
#   eval:   gazedrop eval --mc 50 on the same dataset, frames/s vs BM_mc_T50 (2 threads, 16 images)
#   gaze:   gazedrop gaze train (1 epoch) samples/s vs BM_gaze_train, and gaze estimate frames/s (the
#           whole command: decoding and writing the caches included) vs BM_gaze_infer (2 threads, batch 16)
#   sim:    gazedrop sim's frames/s, and the share of a frame's render + PNG encode spent encoding
#           (bench_sim: BM_sim_render vs BM_png_encode at the simulator's level)
#   tui:    bench_tui_latency's key-to-screen p99 while MC and a retraining run; the first screen of
#           a 100,000-frame drive (frames.csv only) in tmux
#   video:  bench_video's jump and step (see docs/drive-format.md, "Video drives")
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=$here/build
seconds=400
work=""
keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    -h|--help) sed -n 2,17p "$0"; exit 0 ;;
    *) echo "run_all.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
[ -n "$work" ] || work=$(mktemp -d /tmp/gazedrop-run-all.XXXXXX)
mkdir -p "$work"
[ "$keep" = 1 ] || trap 'rm -rf "$work"' EXIT
gd=$build/gazedrop
py=/usr/bin/python3  # Debian's, for the JSON (no packages needed)
now() { date +%s.%N; }
jget() { $py -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2], {}, {'d': d}))" "$1" "$2"; }
bm() {  # bm BINARY FILTER COUNTER: the median of 3 repetitions of one benchmark's counter
  "$build/$1" --benchmark_filter="$2" --benchmark_repetitions=3 --benchmark_format=json 2>/dev/null >"$work/bm.json"
  $py - "$work/bm.json" "$3" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
rows = [b for b in d["benchmarks"] if b.get("aggregate_name") == "median"]
print(rows[0][sys.argv[2]] if rows else "nan")
PY
}
rows=()
row() { rows+=("$(printf '%-34s %12s %-26s %12s %-18s %6s' "$1" "$2" "$3" "$4" "$5" "$6")"); }
ratio() { $py -c "import sys; a,b=float(sys.argv[1]),float(sys.argv[2]); print(f'{a/b:.2f}' if b else 'n/a')" "$1" "$2"; }

echo "run_all: simulating 5 drives of $seconds s at 10 fps in $work/ds" >&2
t0=$(now)
"$gd" sim --out "$work/ds" --seconds "$seconds" --seed 1 --fps 10 --json --quiet >"$work/sim.json"
t1=$(now)
frames=$(jget "$work/sim.json" "d['frames']")
sim_fps=$($py -c "print(f'{$frames/($t1-$t0):.1f}')")
render_ns=$(bm bench_sim 'BM_sim_render/0$' real_time)
png_ns=$(bm bench_sim 'BM_png_encode/9/1$' real_time)  # the simulator's level 9 with RLE
png_share=$($py -c "print(f'{$png_ns/($png_ns+$render_ns):.2f}')")
row "sim: frames/s" "$sim_fps" "" "" "PNG share of a frame" "$png_share"

echo "run_all: training (2 epochs, batch 64)" >&2
t0=$(now)
"$gd" train "$work/ds" --out "$work/m.gdm" --epochs 2 --batch 64 --json --quiet >"$work/train.json"
t1=$(now)
samples=$(jget "$work/train.json" "d['follow']['train_frames']*d['follow']['epochs_run']+d['overtake']['train_frames']*d['overtake']['epochs_run']")
train_s=$(jget "$work/train.json" "d['seconds']")
train_rate=$($py -c "print(f'{$samples/$train_s:.0f}')")
wall_rate=$($py -c "print(f'{$samples/($t1-$t0):.0f}')")
bm_train=$(bm bench_nn 'BM_train/threads:2/batch:64' 'img/s')
row "train: samples/s (epochs+validation)" "$train_rate" "BM_train 2 thr, batch 64" "$(printf %.0f "$bm_train")" "ratio (>= 0.85)" "$(ratio "$train_rate" "$bm_train")"
row "train: samples/s (the whole command)" "$wall_rate" "BM_train 2 thr, batch 64" "$(printf %.0f "$bm_train")" "ratio" "$(ratio "$wall_rate" "$bm_train")"

echo "run_all: eval --mc 50" >&2
t0=$(now)
"$gd" eval "$work/ds" --model "$work/m.gdm" --mc 50 --json --quiet >"$work/eval.json"
t1=$(now)
eval_frames=$(jget "$work/eval.json" "d['seen']['frames']+d['unseen']['frames']")
eval_rate=$($py -c "print(f'{$eval_frames/($t1-$t0):.1f}')")
bm_mc=$(bm bench_nn 'BM_mc_T50/threads:2/images:16' 'img/s')
row "eval --mc 50: frames/s" "$eval_rate" "BM_mc_T50 2 thr, 16 img" "$(printf %.1f "$bm_mc")" "ratio (>= 0.80)" "$(ratio "$eval_rate" "$bm_mc")"

echo "run_all: gaze train (1 epoch, batch 16) and gaze estimate" >&2
"$gd" gaze train "$work/ds" --out "$work/g.gdm" --epochs 1 --batch 16 --json --quiet >"$work/gtrain.json"
gtrain_rate=$(jget "$work/gtrain.json" "d['train_frames']*d['epochs_run']/d['seconds']")
bm_gtrain=$(bm bench_gaze_net 'BM_gaze_train/threads:2/batch:16' 'img/s')
row "gaze train: samples/s" "$(printf %.1f "$gtrain_rate")" "BM_gaze_train 2 thr, b16" "$(printf %.1f "$bm_gtrain")" "ratio (>= 0.80)" "$(ratio "$gtrain_rate" "$bm_gtrain")"
t0=$(now)
"$gd" gaze estimate "$work/ds" --model "$work/g.gdm" --force --json --quiet >"$work/gest.json"
t1=$(now)
gest_rate=$($py -c "import json; print(json.load(open('$work/gest.json'))['frames_estimated']/($t1-$t0))")
bm_ginfer=$(bm bench_gaze_net 'BM_gaze_infer/threads:2/batch:16' 'img/s')
row "gaze estimate: frames/s" "$(printf %.1f "$gest_rate")" "BM_gaze_infer 2 thr, b16" "$(printf %.1f "$bm_ginfer")" "ratio (>= 0.80)" "$(ratio "$gest_rate" "$bm_ginfer")"

echo "run_all: the TUI" >&2
p99=$(bm bench_tui_latency 'BM_key_to_screen' p99_ms)
row "tui: key-to-screen p99 ms" "$(printf %.1f "$p99")" "target" "20" "" ""
big=$work/big/D100k
mkdir -p "$big"
$py - "$big" <<'PY'
import json, sys
d = sys.argv[1]
n = 100000
with open(d + "/frames.csv", "w") as f:
    f.write("frame,t,steering,speed,overtake_button\n")
    for i in range(n):
        f.write(f"{i},{i / 20},{(i % 400 - 200) / 100},25,{1 if i % 5000 < 300 else 0}\n")
json.dump({"format": "gazedrop-drive/1", "name": "D100k", "track": "T1", "fps": 20, "frame_count": n,
           "width": 320, "height": 160, "frames": "none", "steering_unit": "deg", "source": "run_all.sh"},
          open(d + "/drive.json", "w"))
PY
sock=gd-run-all-$$
t0=$(now)
tmux -L "$sock" new-session -d -s r -x 160 -y 50 "env TERM=tmux-256color LANG=C.UTF-8 $gd review $big; sleep 5"
first=""
for _ in $(seq 1 300); do
  if tmux -L "$sock" capture-pane -p -t r 2>/dev/null | grep -q "Frame 0 / 99999"; then first=$(now); break; fi
  sleep 0.02
done
tmux -L "$sock" send-keys -t r q 2>/dev/null || true
tmux -L "$sock" kill-server 2>/dev/null || true
first_s=$([ -n "$first" ] && $py -c "print(f'{$first-$t0:.2f}')" || echo "none in 6 s")
row "tui: first screen, 100k frames, s" "$first_s" "target" "1" "" ""

echo "run_all: video (bench_video; a 1-hour video is made once and kept in /tmp)" >&2
jump=$(bm bench_video 'BM_video_jump' real_time)
step=$(bm bench_video 'BM_video_step' real_time)
row "video: jump ms (1 h, 30 fps, 640x360)" "$(printf %.1f "$jump")" "target" "100" "step ms" "$(printf %.2f "$step")"

printf '%-34s %12s %-26s %12s %-18s %6s\n' "workload" "figure" "reference" "ref figure" "" ""
printf '%s\n' "${rows[@]}"
