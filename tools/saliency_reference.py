#!/usr/bin/python3
"""Reference values for gazedrop's saliency metrics (tests/gaze/test_saliency_reference.cpp).

An independent implementation, written from the definitions of the MIT saliency benchmark code
(github.com/cvzoya/saliency, code_forMetrics: KLdiv.m, CC.m, NSS.m, similarity.m, AUC_Judd.m) and
docs/method.md, not from gazedrop's C++. It writes tests/data/gaze/saliency_reference.json: small maps,
fixation points and the expected KL, CC, NSS, SIM and AUC-Judd, which the C++ test compares against.
CI never runs this script; rerun it only when the cases change:

    /usr/bin/python3 tools/saliency_reference.py            # writes the fixture
    /usr/bin/python3 tools/saliency_reference.py --check    # recomputes and compares with the committed file

Conventions pinned by gazedrop (core/gaze/saliency_metrics.hpp) that the MIT code leaves as NaN or random:
AUC-Judd has no jitter; a constant estimated map gives CC = 0, NSS = 0 and AUC-Judd = 0.5; SIM takes a
constant non-zero map as uniform; a point (x, y) in [0,1] falls in pixel (floor(y*H), floor(x*W)) clamped to
the last row/column, points outside [0,1] are dropped, and several points in one pixel count once (the MIT
fixation map is binary). P (estimated) is resized to Q's (real) size bilinearly with half-pixel centres
(torch's interpolate(align_corners=False) rule; cross-checked with torch when it is installed).
Needs numpy only (Debian's python3-numpy).
"""
import argparse
import json
import math
import os
import sys

import numpy as np

EPS = 2.2204e-16
HERE = os.path.dirname(os.path.abspath(__file__))
FIXTURE = os.path.join(HERE, "..", "tests", "data", "gaze", "saliency_reference.json")


# ---- resizing: torch's bilinear rule (align_corners=False), written out ----------------------------------
def _source_index(n_out, n_in):
    scale = n_in / n_out
    src = np.maximum((np.arange(n_out) + 0.5) * scale - 0.5, 0.0)
    i0 = np.floor(src).astype(np.int64)
    i0 = np.minimum(i0, n_in - 1)
    i1 = np.where(i0 < n_in - 1, i0 + 1, i0)
    lam = src - i0
    return i0, i1, lam


def resize(m, shape):
    h, w = shape
    if m.shape == (h, w):
        return m.copy()
    r0, r1, ly = _source_index(h, m.shape[0])
    c0, c1, lx = _source_index(w, m.shape[1])
    top = m[r0][:, c0] * (1 - lx) + m[r0][:, c1] * lx
    bottom = m[r1][:, c0] * (1 - lx) + m[r1][:, c1] * lx
    return top * (1 - ly)[:, None] + bottom * ly[:, None]


def check_resize_against_torch(maps):
    try:
        import torch
        import torch.nn.functional as F
    except Exception:
        print("torch not available: bilinear resize not cross-checked", file=sys.stderr)
        return
    worst = 0.0
    for src, shape in maps:
        t = torch.from_numpy(src)[None, None]
        ref = F.interpolate(t, size=shape, mode="bilinear", align_corners=False)[0, 0].numpy()
        worst = max(worst, float(np.max(np.abs(ref - resize(src, shape)))))
    print(f"bilinear resize vs torch: max abs difference {worst:.3g}", file=sys.stderr)
    assert worst < 1e-12, worst


# ---- the metrics, from their definitions -----------------------------------------------------------------
def is_constant(m):
    return m.max() == m.min()


def kl(q, p):
    p = p / p.sum() if p.any() else p
    q = q / q.sum() if q.any() else q
    return float(np.sum(q * np.log(EPS + q / (p + EPS))))


def cc(q, p):
    if is_constant(q) or is_constant(p):
        return 0.0
    a = (p - p.mean()) / p.std(ddof=1)
    b = (q - q.mean()) / q.std(ddof=1)
    return float(np.corrcoef(a.ravel(), b.ravel())[0, 1])


def sim(q, p):
    def norm(m):
        if not m.any():
            return m
        if is_constant(m):
            return np.full(m.shape, 1.0 / m.size)
        m = (m - m.min()) / (m.max() - m.min())
        return m / m.sum()
    return float(np.sum(np.minimum(norm(p), norm(q))))


def nss(p, fix):
    if not fix.any():
        return None
    if is_constant(p):
        return 0.0
    z = (p - p.mean()) / p.std(ddof=1)
    return float(np.mean(z[fix]))


def auc_judd(p, fix):
    if not fix.any() or fix.all():
        return None
    if is_constant(p):
        return 0.5
    s = ((p - p.min()) / (p.max() - p.min())).ravel()
    f = fix.ravel()
    s_fix = s[f]
    n_fix, n_pix = len(s_fix), len(s)
    thresholds = np.sort(s_fix)[::-1]
    tp = np.zeros(n_fix + 2)
    fp = np.zeros(n_fix + 2)
    tp[-1] = fp[-1] = 1.0
    for i, t in enumerate(thresholds, start=1):
        above = int(np.sum(s >= t))
        tp[i] = i / n_fix
        fp[i] = (above - i) / (n_pix - n_fix)
    return float(np.sum((fp[1:] - fp[:-1]) * (tp[1:] + tp[:-1]) / 2))  # trapz(fp, tp)


def fixation_mask(points, shape):
    h, w = shape
    fix = np.zeros(shape, dtype=bool)
    if points is None:
        return fix
    for x, y in points:
        if 0 <= x <= 1 and 0 <= y <= 1:
            fix[min(h - 1, math.floor(y * h)), min(w - 1, math.floor(x * w))] = True
    return fix


def expected_warnings(q, p, points, fix):
    """Issue kinds per metric, as documented in core/gaze/saliency_metrics.hpp."""
    def flat(m):
        return ["empty_map"] if not m.any() else (["constant_map"] if is_constant(m) else [])
    w = {"kl": [], "cc": [], "sim": [], "nss": [], "auc_judd": []}
    if not q.any():
        w["kl"].append("empty_map")
    if not p.any():
        w["kl"].append("empty_map")
    w["cc"] = flat(q) + flat(p)
    w["sim"] = flat(q) + flat(p)
    if points is None or not fix.any():
        w["nss"] = ["no_fixations"]
        w["auc_judd"] = ["no_fixations"]
    else:
        outside = ["fixations_outside"] if any(not (0 <= x <= 1 and 0 <= y <= 1) for x, y in points) else []
        w["nss"] = outside + flat(p)
        w["auc_judd"] = outside + (["every_pixel_fixated"] if fix.all() else flat(p))
    return w


# ---- the cases ---------------------------------------------------------------------------------------------
def gaussians(shape, centres, sigma):
    h, w = shape
    rows, cols = np.mgrid[0:h, 0:w]
    m = np.zeros(shape)
    for cx, cy, weight in centres:
        m += weight * np.exp(-(((cols + 0.5) - cx * w) ** 2 + ((rows + 0.5) - cy * h) ** 2) / (2 * (sigma * w) ** 2))
    return m


def rounded(m, decimals=6):
    return np.round(m, decimals)  # short decimals: the JSON text gives both sides the same doubles


def cases():
    rng = np.random.RandomState(20190406)
    pts = lambda n, lo=0.0, hi=1.0: [[round(float(x), 4), round(float(y), 4)] for x, y in rng.uniform(lo, hi, (n, 2))]
    out = []

    def add(name, real, est, points):
        out.append((name, rounded(real), rounded(est), points))

    add("random_same_size", rng.uniform(0, 1, (6, 8)), rng.uniform(0, 1, (6, 8)), pts(12))
    g_real = gaussians((16, 32), [(0.45, 0.4, 1.0), (0.7, 0.45, 0.4)], 0.06)
    g_est = gaussians((16, 32), [(0.5, 0.42, 1.0)], 0.1)
    add("gaussians_same_size", g_real, g_est, pts(20, 0.35, 0.55))
    add("upsample_estimated", gaussians((8, 12), [(0.4, 0.5, 1.0)], 0.1), rng.uniform(0, 1, (5, 7)), pts(9))
    add("downsample_estimated_non_integer", gaussians((6, 10), [(0.6, 0.3, 1.0)], 0.15),
        rng.uniform(0, 1, (13, 27)), pts(7))
    ties_points = [[0.1, 0.1], [0.12, 0.14], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5], [0.55, 0.52], [0.9, 0.2],
                   [0.3, 0.8], [0.7, 0.6], [0.2, 0.4]]
    add("ties_and_duplicate_fixations", rng.randint(0, 4, (7, 9)).astype(float),
        rng.randint(0, 4, (7, 9)).astype(float), ties_points)
    sparse = rng.uniform(0, 1, (8, 8)) * (rng.uniform(0, 1, (8, 8)) > 0.7)
    add("sparse_estimated_with_zeros", rng.uniform(0, 1, (8, 8)), sparse, pts(10))
    base = gaussians((10, 20), [(0.3, 0.5, 1.0)], 0.08)
    add("estimated_empty", base, np.zeros((10, 20)), pts(5, 0.2, 0.4))
    add("real_empty", np.zeros((10, 20)), base, pts(5))
    add("estimated_constant", base, np.full((10, 20), 0.7), pts(5, 0.2, 0.4))
    add("real_constant", np.full((10, 20), 3.0), base, None)
    add("identical", base, base, pts(6, 0.2, 0.4))
    left = np.zeros((10, 20)); left[:, :8] = gaussians((10, 20), [(0.2, 0.5, 1.0)], 0.05)[:, :8]
    right = np.zeros((10, 20)); right[:, 12:] = gaussians((10, 20), [(0.8, 0.5, 1.0)], 0.05)[:, 12:]
    add("disjoint", left, right, pts(6, 0.1, 0.3))
    add("points_partly_outside", base, g_est[:10, :20], [[-0.1, 0.5], [0.3, 0.5], [0.31, 0.52], [1.2, 0.1], [0.4, 1.5]])
    add("points_all_outside", base, g_est[:10, :20], [[-0.1, 0.5], [1.01, 0.2]])
    add("every_pixel_fixated", np.array([[1.0, 2.0], [3.0, 4.0]]), np.array([[4.0, 1.0], [2.0, 2.0]]),
        [[0.25, 0.25], [0.75, 0.25], [0.25, 0.75], [0.75, 0.75]])
    add("single_row_upsampled_to_grid", gaussians((5, 9), [(0.5, 0.5, 1.0)], 0.2), rng.uniform(0, 1, (1, 4)), pts(4))
    return out


def compute(name, real, est, points):
    p = resize(est, real.shape)
    fix = fixation_mask(points, real.shape)
    return {
        "name": name,
        "real": real.tolist(),
        "estimated": est.tolist(),
        "points": points,
        "fixated_pixels": int(fix.sum()),
        "expected": {"kl": kl(real, p), "cc": cc(real, p), "sim": sim(real, p),
                     "nss": nss(p, fix) if points is not None else None,
                     "auc_judd": auc_judd(p, fix) if points is not None else None},
        "warnings": expected_warnings(real, p, points, fix),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare with the committed fixture instead of writing it")
    ap.add_argument("--out", default=FIXTURE)
    args = ap.parse_args()
    cs = cases()
    check_resize_against_torch([(est, real.shape) for _, real, est, _ in cs] +
                               [(np.arange(35.0).reshape(5, 7), (11, 3)), (np.arange(12.0).reshape(3, 4), (3, 4))])
    doc = {"format": "gazedrop-saliency-reference/1",
           "generator": "tools/saliency_reference.py",
           "eps": EPS,
           "cases": [compute(*c) for c in cs]}
    if args.check:
        with open(args.out) as f:
            old = json.load(f)
        if old != doc:
            print("saliency_reference.json differs from a fresh computation", file=sys.stderr)
            return 1
        print("saliency_reference.json is up to date")
        return 0
    with open(args.out, "w") as f:
        json.dump(doc, f, separators=(",", ":"))
        f.write("\n")
    print(f"wrote {os.path.relpath(args.out)}: {len(doc['cases'])} cases, {os.path.getsize(args.out)} bytes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
