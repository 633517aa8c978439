#!/usr/bin/python3
"""Golden values for gazedrop's NN engine from an independent implementation (PyTorch).

usage: /usr/bin/python3 tools/torch_golden.py MODEL.gdm OUT_DIR
       (MODEL.gdm from `build/nn_golden_model MODEL.gdm`; OUT_DIR is normally tests/data/nn)

Reads a gazedrop model file using only docs/model-format.md, builds PilotNet-gray and modulated dropout
from docs/method.md in torch (float64; independently of gazedrop's C++ code), and writes
OUT_DIR/golden.bin (float32 little-endian arrays) and OUT_DIR/golden.json (their index, plus scalars):
inputs, gaze maps, keep maps, the uniforms and frozen masks, outputs in train-with-mask and
deterministic modes, the MSE loss against a target and the gradients of every parameter of `follow`.
tests/nn/test_golden.cpp compares gazedrop against it; CI never needs torch.
"""
import json
import struct
import sys
import zlib

import numpy as np
import torch
import torch.nn.functional as F

MAGIC = b"\x89GDM\r\n\x1a\n"
BATCH = 3
DATA_SEED = 4


def read_model_file(path):
    """The container of docs/model-format.md: returns (header, {name: float32 array})."""
    data = open(path, "rb").read()
    if data[:8] != MAGIC:
        sys.exit(f"{path}: magic: not a gazedrop model file")
    version, h, b = struct.unpack_from("<IIQ", data, 8)
    if version != 1:
        sys.exit(f"{path}: version: expected 1, found {version}")
    s = 24 + h + (64 - (24 + h) % 64) % 64
    if len(data) != s + b + 4:
        sys.exit(f"{path}: size: expected {s + b + 4} bytes, found {len(data)}")
    (stored,) = struct.unpack_from("<I", data, s + b)
    if stored != zlib.crc32(data[: s + b]):
        sys.exit(f"{path}: crc32 mismatch")
    header = json.loads(data[24 : 24 + h].decode("utf-8"))
    tensors = {}
    for t in header["tensors"]:
        assert t["dtype"] == "float32"
        count = int(np.prod(t["shape"]))
        assert t["bytes"] == 4 * count and t["offset"] + t["bytes"] <= b
        tensors[t["name"]] = np.frombuffer(data, "<f4", count, s + t["offset"]).reshape(t["shape"]).copy()
    return header, tensors


class PilotNetGray(torch.nn.Module):
    """Built from the model file's architecture.layers (conv2d / relu / modulated_dropout / flatten / dense)."""

    def __init__(self, layers):
        super().__init__()
        self.layers = layers
        self.mods = torch.nn.ModuleDict()
        for l in layers:
            if l["type"] == "conv2d":
                assert l["padding"] == 0
                self.mods[l["name"]] = torch.nn.Conv2d(l["in_channels"], l["out_channels"], l["kernel"], l["stride"])
            elif l["type"] == "dense":
                self.mods[l["name"]] = torch.nn.Linear(l["in_features"], l["out_features"])

    def forward(self, x, multipliers):
        """multipliers: {dropout layer name: (N,1,H,W)} = the mask M (train) or K (deterministic)."""
        for l in self.layers:
            t = l["type"]
            if t in ("conv2d", "dense"):
                x = self.mods[l["name"]](x)
            elif t == "relu":
                x = F.relu(x)
            elif t == "flatten":
                x = torch.flatten(x, 1)
            elif t == "modulated_dropout":
                m = multipliers[l["name"]]
                assert m.shape[2:] == x.shape[2:], (m.shape, x.shape)
                x = x * m  # one map per sample for every channel; no 1/K rescaling
            else:
                raise ValueError(t)
        return x


def keep_map(gaze, size, dp):
    """Algorithm 1 step 1: K = (1-dp) + dp * (R - min R) / (max R - min R + 1e-8), R = bilinear(G)."""
    r = F.interpolate(gaze, size=size, mode="bilinear", align_corners=False)
    lo = r.amin(dim=(1, 2, 3), keepdim=True)
    hi = r.amax(dim=(1, 2, 3), keepdim=True)
    return (1 - dp) + dp * (r - lo) / (hi - lo + 1e-8)


def gaze_maps(n, gen):
    """Gaussian blobs (sum 1) at 66x200; the last map is constant (uniform dropout)."""
    yy = torch.arange(66, dtype=torch.float64).view(66, 1)
    xx = torch.arange(200, dtype=torch.float64).view(1, 200)
    maps = []
    for i in range(n - 1):
        cy, cx = (torch.rand(2, generator=gen, dtype=torch.float64) * torch.tensor([66.0, 200.0])).tolist()
        s = 8 + 20 * torch.rand(1, generator=gen, dtype=torch.float64).item()
        m = torch.exp(-((yy - cy) ** 2 + (xx - cx) ** 2) / (2 * s * s))
        maps.append(m / m.sum())
    maps.append(torch.full((66, 200), 1.0 / (66 * 200), dtype=torch.float64))
    return torch.stack(maps).unsqueeze(1).float()  # stored as float32: both sides use these values


def load_network(header, tensors, prefix):
    net = PilotNetGray(header["architecture"]["layers"]).double()
    state = {}
    for name, p in net.named_parameters():
        key = prefix + "/" + name.split(".", 1)[1]  # mods.conv1.weight -> follow/conv1.weight
        assert tuple(tensors[key].shape) == tuple(p.shape), (key, tensors[key].shape, p.shape)
        state[name] = torch.from_numpy(tensors[key]).double()
    net.load_state_dict(state)
    return net


def params_crc32(header, tensors, prefix):
    crc = 0
    for t in header["tensors"]:
        if t["name"].startswith(prefix + "/"):
            crc = zlib.crc32(tensors[t["name"]].astype("<f4").tobytes(), crc)
    return crc


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    model_path, out_dir = sys.argv[1], sys.argv[2]
    header, tensors = read_model_file(model_path)
    assert header["kind"] == "driving" and header["architecture"]["name"] == "pilotnet-gray"
    dp = float(header["dropout"]["dp"])
    follow = load_network(header, tensors, "follow")
    overtake = load_network(header, tensors, "overtake")

    gen = torch.Generator().manual_seed(DATA_SEED)
    n = BATCH
    images = (torch.rand(n, 1, 66, 200, generator=gen) - 0.5).float()
    gaze = gaze_maps(n, gen)
    targets = (torch.randn(n, generator=gen) * 5).float()
    k1 = keep_map(gaze.double(), (31, 98), dp)
    k2 = keep_map(gaze.double(), (14, 47), dp)
    u1 = torch.rand(n, 1, 31, 98, generator=gen).float()
    u2 = torch.rand(n, 1, 14, 47, generator=gen).float()
    m1 = (k1 > u1.double()).double()  # train: M = (K > U), shape (N,1,H,W), shared by the channels
    m2 = (k2 > u2.double()).double()

    x = images.double()
    y_train = follow(x, {"md1": m1, "md2": m2}).view(n)
    loss = F.mse_loss(y_train, targets.double())
    follow.zero_grad()
    loss.backward()
    with torch.no_grad():
        y_det = follow(x, {"md1": k1, "md2": k2}).view(n)  # deterministic: F * K
        y_det_overtake = overtake(x, {"md1": k1, "md2": k2}).view(n)

    arrays = {
        "images": images, "gaze": gaze, "targets": targets, "keep1": k1, "keep2": k2,
        "uniform1": u1, "uniform2": u2, "mask1": m1, "mask2": m2,
        "y_train": y_train.detach(), "y_det": y_det, "y_det_overtake": y_det_overtake,
    }
    for name, p in follow.named_parameters():
        arrays["grad/" + name.split(".", 1)[1]] = p.grad
    index, blob = {}, bytearray()
    for name, a in arrays.items():
        a = a.detach().to(torch.float32).contiguous().numpy().astype("<f4")
        index[name] = {"shape": list(a.shape), "offset": len(blob)}
        blob += a.tobytes()
    meta = {
        "about": "written by tools/torch_golden.py from a model file of build/nn_golden_model; float32 LE arrays in golden.bin",
        "torch": torch.__version__,
        "dtype_of_computation": "float64",
        "dp": dp,
        "loss_mse": loss.item(),
        "follow_params_crc32": params_crc32(header, tensors, "follow"),
        "overtake_params_crc32": params_crc32(header, tensors, "overtake"),
        "model_file_crc32": struct.unpack_from("<I", open(model_path, "rb").read()[-4:])[0],
        "arrays": index,
    }
    with open(f"{out_dir}/golden.bin", "wb") as f:
        f.write(blob)
    with open(f"{out_dir}/golden.json", "w") as f:
        json.dump(meta, f, indent=1)
        f.write("\n")
    print(f"{out_dir}/golden.bin: {len(blob)} bytes, loss {loss.item():.9g}, y_train {y_train.tolist()}, y_det {y_det.tolist()}")


if __name__ == "__main__":
    main()
