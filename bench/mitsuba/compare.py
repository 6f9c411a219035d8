#!/usr/bin/env python3
"""Compare two linear EXRs of the one-sphere scene (lumo's `single_sphere`:
camera at (0, 0, 4) looking at the origin, vfov 35°, square image).

    python compare.py TEST.exr REFERENCE.exr          # agreement (one JSON line)
    python compare.py --noise SEED_A.exr SEED_B.exr   # noise of one render

Run with the Mitsuba venv (it reads EXR with mi.Bitmap, numpy for the rest).

Agreement: per-channel means over the whole image, over the "facing" pixels
(sphere hit by the pixel-centre ray at n·v > --min-cos, as lumo-core's
`Scene::pixels_facing`) and over the "centre" pixels (n·v > 0.9), the ratio
TEST/REFERENCE of each, and the relative RMSE √(Σ|t−r|²/Σ|r|²) over the whole
image and over the facing pixels (lumo compare's definition).

Noise: over the facing pixels, √(Σ|a−b|² / 2 / Σ|(a+b)/2|²): the relative
RMSE of ONE render against the truth, estimated from two independent seeds
(a − b has twice one render's variance).
"""

import argparse
import json
import math

import numpy as np


def read_exr(path):
    import mitsuba as mi

    if mi.variant() is None:
        mi.set_variant("scalar_rgb")
    a = np.array(mi.Bitmap(path), dtype=np.float64)
    return a[..., :3]


def facing_cos(n, vfov_deg=35.0, dist=4.0):
    """n·v at each pixel centre of an n×n image of the unit sphere (NaN: miss)."""
    t = math.tan(math.radians(vfov_deg) / 2)
    c = (np.arange(n) + 0.5) * (2.0 / n) - 1.0
    a = c[None, :] * t  # x right
    b = -c[:, None] * t  # y up (row 0 = top)
    d = np.stack(np.broadcast_arrays(a, b, -np.ones_like(a * b)), -1)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    o = np.array([0.0, 0.0, dist])
    bb = d @ o
    disc = bb * bb - (o @ o - 1.0)
    hit = disc > 0
    s = -bb - np.sqrt(np.where(hit, disc, 0.0))
    p = o + s[..., None] * d
    cos = np.sum(p * -d, axis=-1)  # normal = p on the unit sphere
    return np.where(hit & (s > 0), cos, np.nan)


def stats(t, r, min_cos):
    n = t.shape[0]
    cos = facing_cos(n)
    facing = np.nan_to_num(cos, nan=-1) > min_cos
    centre = np.nan_to_num(cos, nan=-1) > 0.9

    def means(mask):
        return [t[mask].mean(0).tolist(), r[mask].mean(0).tolist()]

    def rel_rmse(mask):
        d = t[mask] - r[mask]
        return float(math.sqrt(np.sum(d * d) / np.sum(r[mask] ** 2)))

    out = {"pixels": {"image": int(n * n), "facing": int(facing.sum()), "centre": int(centre.sum())}}
    for name, mask in [("image", np.ones((n, n), bool)), ("facing", facing), ("centre", centre)]:
        mt, mr = means(mask)
        out[name] = {
            "test_mean": [round(x, 6) for x in mt],
            "ref_mean": [round(x, 6) for x in mr],
            "ratio": [round(a / b, 4) if b else None for a, b in zip(mt, mr)],
        }
    out["rel_rmse_image"] = round(rel_rmse(np.ones((n, n), bool)), 5)
    out["rel_rmse_facing"] = round(rel_rmse(facing), 5)
    return out


def noise(a, b, min_cos):
    cos = facing_cos(a.shape[0])
    m = np.nan_to_num(cos, nan=-1) > min_cos
    d = a[m] - b[m]
    mean = (a[m] + b[m]) / 2
    return {"noise": round(float(math.sqrt(np.sum(d * d) / 2 / np.sum(mean * mean))), 6), "pixels": int(m.sum())}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("a")
    p.add_argument("b")
    p.add_argument("--noise", action="store_true", help="a, b: two seeds of one render")
    p.add_argument("--min-cos", type=float, default=0.35)
    args = p.parse_args()
    a, b = read_exr(args.a), read_exr(args.b)
    if a.shape != b.shape or a.shape[0] != a.shape[1]:
        raise SystemExit(f"compare.py: need two square images of one size, got {a.shape} and {b.shape}")
    r = noise(a, b, args.min_cos) if args.noise else stats(a, b, args.min_cos)
    print(json.dumps({"a": args.a, "b": args.b, **r}))


if __name__ == "__main__":
    main()
