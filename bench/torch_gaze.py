#!/usr/bin/python3
"""The gaze network in PyTorch, for speed only: bench/compare_torch.sh --gaze runs it beside
bench_gaze_net, in the anchor's setup (jemalloc, one BLAS thread, torch.set_num_threads).

The generator is built from a gaze model file's architecture.layers (docs/model-format.md, the
layer list gazedrop writes) and loaded with its weights; the discriminator, which is not stored,
from docs/gaze-network.md ("Architecture"). Workloads, as in bench/bench_gaze_net.cpp: the
generator's inference at batch 1 and 16, and a Pix2Pix training step at batch 16 (the generator
forward with its dropout, the discriminator's BCE on the real and generated pairs and its Adam step,
then the generator's 100 x L1 + cGAN through the updated discriminator, without the discriminator's
weight gradients, and its Adam step).
Prints one JSON object: {workload: {"img_per_s", "median_s", "clean_blocks", "noisy"}}.
usage: torch_gaze.py MODEL.gdm [--threads N] [--repeats R]
"""
import argparse, json, os, statistics, sys, time

import torch
import torch.nn.functional as F

FOREIGN_MAX = 0.15  # cores other processes may use during a block that still counts

# The model file's container, read as docs/model-format.md defines it (magic, sizes, CRC).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools"))
from torch_golden import read_model_file  # noqa: E402


class Generator(torch.nn.Module):
    """Runs the layer list in order; a concat takes the output of the named block (its last layer
    before the next convolution) as the skip, first."""

    def __init__(self, layers):
        super().__init__()
        self.layers = layers
        self.mods = torch.nn.ModuleDict()
        for l in layers:
            t = l["type"]
            if t == "conv2d":
                self.mods[l["name"]] = torch.nn.Conv2d(l["in_channels"], l["out_channels"], l["kernel"],
                                                       l["stride"], l["padding"])
            elif t == "conv_transpose2d":
                self.mods[l["name"]] = torch.nn.ConvTranspose2d(l["in_channels"], l["out_channels"], l["kernel"],
                                                                l["stride"], l["padding"])
            elif t == "instance_norm":
                self.mods[l["name"]] = torch.nn.InstanceNorm2d(l["channels"], eps=l["eps"], affine=l["affine"])

    def forward(self, x):
        saved, block = {}, None
        for l in self.layers:
            t = l["type"]
            if t in ("conv2d", "conv_transpose2d"):
                if block is not None:
                    saved[block] = x
                block = l["name"]
                x = self.mods[l["name"]](x)
            elif t == "instance_norm":
                x = self.mods[l["name"]](x)
            elif t == "leaky_relu":
                x = F.leaky_relu(x, l["slope"])
            elif t == "relu":
                x = F.relu(x)
            elif t == "dropout":
                x = F.dropout(x, l["p"], self.training)
            elif t == "concat":
                x = torch.cat([saved[l["skip"]], x], 1)
            elif t == "sigmoid":
                x = torch.sigmoid(x)
            else:
                sys.exit(f"unknown layer type {t}")
        return x


class Discriminator(torch.nn.Module):
    def __init__(self, widths=(16, 32, 64)):
        super().__init__()
        a, b, c = widths
        self.c1 = torch.nn.Conv2d(2, a, 4, 2, 1)
        self.c2, self.n2 = torch.nn.Conv2d(a, b, 4, 2, 1), torch.nn.InstanceNorm2d(b, affine=True)
        self.c3, self.n3 = torch.nn.Conv2d(b, c, 4, 2, 1), torch.nn.InstanceNorm2d(c, affine=True)
        self.c4 = torch.nn.Conv2d(c, 1, 4, 1, 1)

    def forward(self, x, m):
        y = F.leaky_relu(self.c1(torch.cat([x, m], 1)), 0.2)
        y = F.leaky_relu(self.n2(self.c2(y)), 0.2)
        y = F.leaky_relu(self.n3(self.c3(y)), 0.2)
        return self.c4(y)


def busy():
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return (v[0] + v[1] + v[2] + v[5] + v[6] + v[7]) / os.sysconf("SC_CLK_TCK")


def own():
    t = os.times()
    return t.user + t.system


def bench(fn, repeats, block=0.4):
    t0, n = time.perf_counter(), 0
    while n < 3 or time.perf_counter() - t0 < 1.0:
        fn()
        n += 1
    iters = max(1, int(block / ((time.perf_counter() - t0) / n)))
    clean, every = [], []
    while len(clean) < repeats and len(every) < 4 * repeats:
        b0, o0, w0 = busy(), own(), time.perf_counter()
        for _ in range(iters):
            fn()
        dt = time.perf_counter() - w0
        foreign = max(0.0, ((busy() - b0) - (own() - o0)) / dt)
        every.append(dt / iters)
        if foreign <= FOREIGN_MAX:
            clean.append(dt / iters)
    use = clean if len(clean) >= max(3, repeats // 2) else every
    return {"median_s": statistics.median(use), "clean_blocks": len(clean), "noisy": use is every}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("model")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=7)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(1)
    header, arrays = read_model_file(a.model)
    tensors = {k: torch.from_numpy(v) for k, v in arrays.items()}
    arch = header["architecture"]
    g = Generator(arch["layers"])
    g.load_state_dict({k: tensors["generator/" + k.split(".", 1)[1]] for k in g.state_dict()})
    c, h, w = arch["input"]
    out = {}
    g.eval()
    for b in (1, 16):
        x = torch.rand(b, c, h, w) * 2 - 1
        with torch.inference_mode():
            t = bench(lambda: g(x), a.repeats)
        out[f"gaze_infer_b{b}"] = dict(t, img_per_s=b / t["median_s"])
    n = 16
    g.train()
    d = Discriminator()
    opt_g = torch.optim.Adam(g.parameters(), lr=2e-4, betas=(0.5, 0.999))
    opt_d = torch.optim.Adam(d.parameters(), lr=2e-4, betas=(0.5, 0.999))
    x = torch.rand(n, c, h, w) * 2 - 1
    target = torch.rand(n, 1, h, w)
    bce = torch.nn.BCEWithLogitsLoss()

    def step():
        fake = g(x)
        opt_d.zero_grad()
        zr, zf = d(x, target), d(x, fake.detach())
        (0.5 * (bce(zr, torch.ones_like(zr)) + bce(zf, torch.zeros_like(zf)))).backward()
        opt_d.step()
        opt_g.zero_grad()
        d.requires_grad_(False)  # as Pix2Pix's set_requires_grad(netD, False): no D weight gradients
        zg = d(x, fake)
        (100 * F.l1_loss(fake, target) + bce(zg, torch.ones_like(zg))).backward()
        d.requires_grad_(True)
        opt_g.step()

    t = bench(step, a.repeats)
    out[f"gaze_train_b{n}"] = dict(t, img_per_s=n / t["median_s"])
    print(json.dumps(out))


if __name__ == "__main__":
    main()
