#!/usr/bin/python3
"""Fixation statistics of eye-tracker recordings with a Tobii-style I-VT filter, side by side.

Inputs (any number, any mix):
  - a gazedrop drive folder or its gaze.csv (t,x,y,valid; x,y in [0,1] of the frame);
  - a folder of drives (e.g. a `gazedrop sim --out` folder): every drive in it;
  - DR(eye)VE's etg_samples.txt (frame_etg frame_gar X Y event_type code; 60 Hz);
  - a mean gaze map PNG (DR(eye)VE's mean_gt.png, on the roof camera): its spread only.

Degrees. gazedrop x, y are converted through the simulator's pinhole camera (core/sim/camera.hpp):
focal f = (W/2) / tan(hfov/2) pixels with hfov = 60 deg and W x H from drive.json (320 x 160 when
absent); the gaze direction of image point (u, v) = (x W, y H) is (u - W/2, v - H/2, f).
DR(eye)VE's X, Y are pixels of the eye-tracking glasses' scene video (SMI ETG 2w, 960 x 720); its
docs give no field of view, so we assume the SMI spec sheet's 60 deg horizontal (f = 831 px, which
makes the vertical 46.8 deg against the sheet's 46), same pinhole model. Angles between samples
are angles between these direction vectors; the spread is the sd (and 5-95% range) of the
horizontal and vertical angles atan((u - cx) / f), atan((v - cy) / f).

Detector (docs/simulator.md, "The gaze model"): a 3-sample moving median of the angles (where the
sample and both neighbours are valid), sample-to-sample angular velocity, a sample belongs to a
fixation when it and its predecessor are valid and the velocity is below 30 deg/s; a fixation is a
run of such samples lasting at least 60 ms (duration = span + one sample period). No gap filling
and no merging. Rate = fixations / recording duration.

Spread (docs/simulator.md, "Spread"): sd of the valid samples' horizontal and vertical angles, their
ratio y/x (independent of the field of view for a pinhole), and the vertical 5/50/95% points
(down = positive: "below" = p95 - p50, "above" = p50 - p5). DR(eye)VE's samples are eye-in-head (the
glasses turn with the head); its mean_gt.png is gaze-in-car (fixations registered onto the roof
camera, summed as Gaussians). For a map the sd is the map's as a density, given raw and with the
smoothing kernel removed (sd^2 - k^2), k bounded by the map's own core: the half-maximum width of
the peak / 2.355 (a kernel cannot be wider than the narrowest blob it made). Its degrees assume the
roof camera's horizontal field of view (--map-hfov, 60 deg by default: DR(eye)VE documents none). Invalid: valid = 0 (gazedrop), or a Blink
event, NaN or a point outside the scene frame (DR(eye)VE). For DR(eye)VE the tracker's own
Fixation events (runs of Fixation rows) are reported too.

  /usr/bin/python3 tools/gaze_events.py /tmp/g ../shared/realdata/dreyeve/01/etg_samples.txt [--json]
"""
import argparse
import json
import math
import os
import sys

import numpy as np

SIM_HFOV_DEG = 60.0           # core/sim/camera.hpp CameraSpec::hfov_deg
SIM_DEFAULT_SIZE = (320, 160)
ETG_SIZE = (960, 720)         # SMI ETG 2w scene camera, 720p
ETG_HFOV_DEG = 60.0           # assumption: SMI spec sheet (60 x 46 deg)


class Recording:
    def __init__(self, name, t, u, v, valid, width, hfov_deg, height, events=None):
        self.name = name
        self.t = t
        self.valid = valid
        f = 0.5 * width / math.tan(math.radians(0.5 * hfov_deg))
        self.ax = np.degrees(np.arctan((u - 0.5 * width) / f))   # horizontal angle, deg
        self.ay = np.degrees(np.arctan((v - 0.5 * height) / f))  # vertical angle (down), deg
        self.events = events  # tracker's own event labels, or None


def read_gazedrop(path):
    drive = path if os.path.isdir(path) else os.path.dirname(path)
    csv = os.path.join(path, "gaze.csv") if os.path.isdir(path) else path
    width, height = SIM_DEFAULT_SIZE
    meta = os.path.join(drive, "drive.json")
    if os.path.exists(meta):
        with open(meta) as f:
            m = json.load(f)
        width, height = int(m.get("width", width)), int(m.get("height", height))
    d = np.genfromtxt(csv, delimiter=",", names=True, dtype=float)
    valid = (d["valid"] == 1) & np.isfinite(d["x"]) & np.isfinite(d["y"])
    valid &= (d["x"] >= 0) & (d["x"] <= 1) & (d["y"] >= 0) & (d["y"] <= 1)
    x = np.where(valid, d["x"], 0.5) * width
    y = np.where(valid, d["y"], 0.5) * height
    return Recording(os.path.basename(os.path.normpath(drive)), d["t"], x, y, valid, width, SIM_HFOV_DEG, height)


def read_etg(path):
    rows = []
    with open(path) as f:
        next(f)
        for line in f:
            p = line.split()
            if len(p) >= 5:
                rows.append((float(p[2]), float(p[3]), p[4], float(p[5]) if len(p) > 5 else math.nan))
    x = np.array([r[0] for r in rows])
    y = np.array([r[1] for r in rows])
    ev = np.array([r[2] for r in rows])
    code = np.array([r[3] for r in rows])
    t = (code - code[0]) * 1e-6 if np.all(np.isfinite(code)) else np.arange(len(rows)) / 60.0  # code: tracker clock, us
    w, h = ETG_SIZE
    valid = (ev != "Blink") & np.isfinite(x) & np.isfinite(y) & (x >= 0) & (x < w) & (y >= 0) & (y < h)
    name = "dreyeve_" + os.path.basename(os.path.dirname(os.path.abspath(path)))
    return Recording(name, t, np.where(valid, x, w / 2), np.where(valid, y, h / 2), valid, w, ETG_HFOV_DEG, h, ev)


def expand(path):
    """Recordings of one command-line input."""
    if os.path.isfile(path) and path.lower().endswith(".png"):
        return ["map"]
    if os.path.isfile(path):
        with open(path) as f:
            head = f.readline()
        return [read_etg(path)] if head.startswith("frame_etg") else [read_gazedrop(path)]
    if os.path.exists(os.path.join(path, "gaze.csv")):
        return [read_gazedrop(path)]
    subs = sorted(s for s in os.listdir(path) if os.path.exists(os.path.join(path, s, "gaze.csv")))
    if not subs:
        sys.exit(f"gaze_events: no gaze.csv or etg_samples.txt in {path}")
    return [read_gazedrop(os.path.join(path, s)) for s in subs]


def read_png_gray(path):
    """An 8-bit, non-interlaced PNG as a float array (the first channel), with numpy and zlib only."""
    import struct
    import zlib
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"gaze_events: {path}: not a PNG")
    p, idat = 8, b""
    while p < len(data):
        n, = struct.unpack(">I", data[p:p + 4])
        kind, body = data[p + 4:p + 8], data[p + 8:p + 8 + n]
        p += 12 + n
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
    ch = {0: 1, 2: 3, 4: 2, 6: 4}[ctype]
    if depth != 8 or interlace:
        sys.exit(f"gaze_events: {path}: only 8-bit non-interlaced PNGs")
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, w * ch + 1)
    out = np.zeros((h, w * ch), np.int64)
    prev = np.zeros(w * ch, np.int64)
    for r in range(h):
        f, line = raw[r, 0], raw[r, 1:].astype(np.int64)
        if f == 0:
            cur = line
        elif f == 2:
            cur = (line + prev) & 255
        else:  # sub, average, paeth: sequential along the row
            cur = np.zeros_like(line)
            for i in range(len(line)):
                a = cur[i - ch] if i >= ch else 0
                b = prev[i]
                c = prev[i - ch] if i >= ch else 0
                if f == 1:
                    pr = a
                elif f == 3:
                    pr = (a + b) // 2
                else:
                    pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                    pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[i] = (line[i] + pr) & 255
        out[r] = cur
        prev = cur
    return out.reshape(h, w, ch)[:, :, 0].astype(float)


def map_stats(path, hfov_deg):
    """Spread of a mean gaze map (a density over the image), raw and without its kernel."""
    m = read_png_gray(path)
    h, w = m.shape
    p = m / m.sum()
    ys, xs = np.mgrid[0:h, 0:w]
    mx, my = (p * xs).sum(), (p * ys).sum()
    sx, sy = math.sqrt((p * (xs - mx) ** 2).sum()), math.sqrt((p * (ys - my) ** 2).sum())
    py_, px_ = np.unravel_index(np.argmax(m), m.shape)
    half_x = np.flatnonzero(m[py_] >= m.max() / 2)
    half_y = np.flatnonzero(m[:, px_] >= m.max() / 2)
    k = min(half_x[-1] - half_x[0] + 1, half_y[-1] - half_y[0] + 1) / 2.3548  # kernel sd bound, px
    f = 0.5 * w / math.tan(math.radians(0.5 * hfov_deg))
    deg = lambda px: math.degrees(math.atan(px / f))
    cy = np.cumsum(p.sum(axis=1))
    q = [deg(float(np.searchsorted(cy, a)) - 0.5 * h) for a in (0.05, 0.5, 0.95)]
    dx, dy = math.sqrt(max(sx * sx - k * k, 0)), math.sqrt(max(sy * sy - k * k, 0))
    return {
        "name": os.path.basename(os.path.dirname(os.path.abspath(path))) + "/" + os.path.basename(path),
        "map": True, "map_hfov_deg": hfov_deg, "kernel_sd_px_max": round(k, 1),
        "x_sd_deg": round(deg(sx), 2), "y_sd_deg": round(deg(sy), 2), "y_x_ratio": round(sy / sx, 3),
        "x_sd_deg_dekernel": round(deg(dx), 2), "y_sd_deg_dekernel": round(deg(dy), 2),
        "y_x_ratio_dekernel": round(dy / dx, 3),
        "y_below_deg": round(q[2] - q[1], 2), "y_above_deg": round(q[1] - q[0], 2),
    }


def directions(ax, ay):
    """Unit gaze vectors of horizontal/vertical angles (deg), as a pinhole camera sees them."""
    tx, ty = np.tan(np.radians(ax)), np.tan(np.radians(ay))
    n = np.sqrt(tx * tx + ty * ty + 1)
    return np.stack([tx / n, ty / n, 1 / n], axis=1)


def ivt(t, ax, ay, valid, threshold=30.0, min_duration=0.060, median=True):
    """Fixation durations (s) of a Tobii-style I-VT filter (see the module docstring)."""
    fx, fy = ax.copy(), ay.copy()
    inner = valid[1:-1] & valid[:-2] & valid[2:] & median
    for a, out in ((ax, fx), (ay, fy)):
        med = np.median(np.stack([a[:-2], a[1:-1], a[2:]]), axis=0)
        out[1:-1] = np.where(inner, med, a[1:-1])
    d = directions(fx, fy)
    cosang = np.clip(np.sum(d[1:] * d[:-1], axis=1), -1, 1)
    dt = np.diff(t)
    with np.errstate(divide="ignore", invalid="ignore"):
        vel = np.degrees(np.arccos(cosang)) / dt
    slow = np.zeros(len(t), bool)
    slow[1:] = valid[1:] & valid[:-1] & (dt > 0) & (vel < threshold)
    period = float(np.median(dt))
    return runs(t, slow, period, min_duration)


def runs(t, mask, period, min_duration=0.0):
    """Durations of the maximal runs of True in mask (span + one sample period), >= min_duration."""
    m = np.concatenate([[False], mask, [False]]).astype(np.int8)
    starts = np.flatnonzero(np.diff(m) == 1)
    ends = np.flatnonzero(np.diff(m) == -1) - 1
    dur = t[ends] - t[starts] + period
    return dur[dur >= min_duration - 1e-9]


def stats(r, median=True):
    total = float(r.t[-1] - r.t[0] + np.median(np.diff(r.t)))
    fix = ivt(r.t, r.ax, r.ay, r.valid, median=median)
    vx, vy = r.ax[r.valid], r.ay[r.valid]
    s = {
        "name": r.name,
        "seconds": round(total, 2),
        "samples": int(len(r.t)),
        "rate_hz": round(float(1 / np.median(np.diff(r.t))), 2),
        "invalid_share": round(float(1 - r.valid.mean()), 4),
        "fixations": int(len(fix)),
        "fixation_median_s": round(float(np.median(fix)), 4) if len(fix) else None,
        "fixations_per_s": round(len(fix) / total, 3),
        "fixation_time_share": round(float(fix.sum() / total), 3),
        "x_sd_deg": round(float(np.std(vx)), 2),
        "y_sd_deg": round(float(np.std(vy)), 2),
        "x_5_95_deg": [round(float(q), 2) for q in np.percentile(vx, [5, 95])],
        "y_5_95_deg": [round(float(q), 2) for q in np.percentile(vy, [5, 95])],
        "y_x_ratio": round(float(np.std(vy) / np.std(vx)), 3),
        "y_below_deg": round(float(np.percentile(vy, 95) - np.median(vy)), 2),
        "y_above_deg": round(float(np.median(vy) - np.percentile(vy, 5)), 2),
    }
    if r.events is not None:
        own = runs(r.t, r.events == "Fixation", float(np.median(np.diff(r.t))))
        s["tracker_fixations"] = int(len(own))
        s["tracker_fixation_median_s"] = round(float(np.median(own)), 4)
        s["tracker_fixations_per_s"] = round(len(own) / total, 3)
    return s


def table(all_stats):
    rows = [("seconds", "seconds", "{:.1f}"), ("invalid share", "invalid_share", "{:.1%}"),
            ("fixations", "fixations", "{}"), ("median fixation s", "fixation_median_s", "{:.3f}"),
            ("fixations/s", "fixations_per_s", "{:.2f}"), ("time in fixations", "fixation_time_share", "{:.0%}"),
            ("x sd deg", "x_sd_deg", "{:.2f}"), ("y sd deg", "y_sd_deg", "{:.2f}"),
            ("x 5-95% deg", "x_5_95_deg", "{0[0]:.1f}..{0[1]:.1f}"), ("y 5-95% deg", "y_5_95_deg", "{0[0]:.1f}..{0[1]:.1f}"),
            ("y sd / x sd", "y_x_ratio", "{:.2f}"), ("y below median deg", "y_below_deg", "{:.1f}"),
            ("y above median deg", "y_above_deg", "{:.1f}"),
            ("map: kernel sd <= px", "kernel_sd_px_max", "{:.0f}"),
            ("map: x sd -kernel deg", "x_sd_deg_dekernel", "{:.2f}"), ("map: y sd -kernel deg", "y_sd_deg_dekernel", "{:.2f}"),
            ("map: y/x -kernel", "y_x_ratio_dekernel", "{:.2f}"),
            ("tracker: median fix s", "tracker_fixation_median_s", "{:.3f}"),
            ("tracker: fixations/s", "tracker_fixations_per_s", "{:.2f}")]
    width = max(12, max(len(s["name"]) for s in all_stats) + 1)
    out = ["{:<24}".format("") + "".join(f"{s['name']:>{width}}" for s in all_stats)]
    for label, key, fmt in rows:
        if not any(key in s for s in all_stats):
            continue
        cells = "".join(f"{(fmt.format(s[key]) if s.get(key) is not None else '-'):>{width}}" for s in all_stats)
        out.append(f"{label:<24}{cells}")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("inputs", nargs="+", help="drive folders, gaze.csv files, folders of drives, etg_samples.txt")
    ap.add_argument("--json", action="store_true", help="print a JSON list instead of the table")
    ap.add_argument("--map-hfov", type=float, default=60.0,
                    help="horizontal field of view of a mean map's camera, deg (DR(eye)VE's roof camera: undocumented)")
    ap.add_argument("--no-median", action="store_true",
                    help="skip the 3-sample median (a robustness check: real gaze hardly changes without it)")
    a = ap.parse_args()
    all_stats = []
    for p in a.inputs:
        for r in expand(p):
            if r == "map":
                all_stats.append(map_stats(p, a.map_hfov))
                continue
            s = stats(r, median=not a.no_median)
            if len(a.inputs) > 1 and os.path.isdir(p) and not os.path.exists(os.path.join(p, "gaze.csv")):
                s["name"] = os.path.basename(os.path.normpath(p)) + "/" + s["name"]  # tell folders apart
            all_stats.append(s)
    print(json.dumps(all_stats, indent=1) if a.json else table(all_stats))


if __name__ == "__main__":
    main()
