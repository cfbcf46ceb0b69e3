#!/usr/bin/python3
"""Combine K independent Cycles runs into a reference and compare it with a furnace EXR.

  /usr/bin/python3 references/scripts/compare_means.py SCENE.json OUT_DIR CYCLES_RUN.exr...
      [--furnace F.exr] [--json RESULT.json]

Needs Debian's python3-openimageio and python3-numpy (hence /usr/bin/python3).
Writes OUT_DIR/cycles-mean.exr (32-bit float, ZIP): R, G, B = mean of the K runs,
variance.R/G/B = variance of that mean per pixel, estimated from the spread of the runs
(sample variance / K).

Standard errors of the image mean (average over all pixels, per channel):
  * Cycles, "pixel": sqrt(sum_p var_p) / N with var_p from the K runs (K-1 dof per pixel, pixels
    assumed independent) - the main estimate;
  * Cycles, "runs": sd(image means of the K runs) / sqrt(K) - a cross-check with only K-1 dof;
  * furnace: sqrt(sum_p variance_p) / N from its variance.R/G/B channels.
Region means use masks from ray casting the scene's camera through the 4 corners of every pixel:
a pixel belongs to shape S if all four corner rays first hit S; other pixels are "(light edge)" if
a corner sees the (first) emitter, else "(other edges)"; "(all but light+edge)" is the image without
the emitter and its edge pixels (whose noise dominates furnace's error with uniform pixel sampling).
"""
import argparse
import json
import math
import os

import numpy as np
import OpenImageIO as oiio

C = "RGB"
VAR = ["variance." + c for c in C]


def read_exr(path, names):
    """The named channels of an EXR as a float64 array of shape (height, width, len(names))."""
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise SystemExit("%s: %s" % (path, oiio.geterror()))
    chans = list(inp.spec().channelnames)
    pixels = inp.read_image(oiio.FLOAT)
    inp.close()
    missing = [n for n in names if n not in chans]
    if missing:
        raise SystemExit("%s: no channel(s) %s" % (path, ", ".join(missing)))
    return pixels[:, :, [chans.index(n) for n in names]].astype(np.float64)


def write_exr(path, pixels, names):
    h, w, n = pixels.shape
    spec = oiio.ImageSpec(w, h, n, oiio.FLOAT)
    spec.channelnames = tuple(names)
    spec.attribute("compression", "zip")
    spec.attribute("DateTime", "")   # no time stamp: the same runs give the same bytes
    out = oiio.ImageOutput.create(path)
    if out is None or not out.open(path, spec) or not out.write_image(np.ascontiguousarray(pixels, np.float32)):
        raise SystemExit("%s: %s" % (path, out.geterror() if out else oiio.geterror()))
    out.close()


# ---------------------------------------------------------------- region masks by ray casting
def dot(a, b): return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]
def cross(a, b): return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                                  a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                                  a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)
def unit(a): return a / np.sqrt(dot(a, a))[..., None]


def load_triangles(sj, base):
    """[(shape index, v0, v1, v2)]: quads split (v0,v1,v2),(v0,v2,v3), OBJ faces fan-triangulated."""
    tris = []
    for k, s in enumerate(sj["shapes"]):
        if s["type"] in ("quad", "triangle"):
            v = s["vertices"]
            tris += [(k, v[0], v[j], v[j + 1]) for j in range(1, len(v) - 1)]
        elif s["type"] == "mesh":
            verts = []
            for line in open(os.path.join(base, s["file"])):
                p = line.split()
                if p and p[0] == "v":
                    verts.append([float(x) for x in p[1:4]])
                elif p and p[0] == "f":
                    idx = [int(t.split("/")[0]) for t in p[1:]]
                    idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
                    tris += [(k, verts[idx[0]], verts[idx[j]], verts[idx[j + 1]])
                             for j in range(1, len(idx) - 1)]
    return [(k, np.array(a, float), np.array(b, float), np.array(c, float)) for k, a, b, c in tris]


def first_hit(o, d, tris):
    """Index of the shape each ray o + t d (d: array (..., 3)) hits first, -1 for none
    (Moeller-Trumbore; on equal t the earlier triangle wins)."""
    best = np.full(d.shape[:-1], np.inf)
    shape = np.full(d.shape[:-1], -1)
    with np.errstate(divide="ignore", invalid="ignore"):
        for k, a, b, c in tris:
            e1, e2, s = b - a, c - a, o - a
            p = cross(d, e2)
            det = dot(e1, p)
            inv = 1.0 / det
            u = dot(s, p) * inv
            q = cross(s, e1)
            v = dot(d, q) * inv
            t = dot(e2, q) * inv
            hit = ((np.abs(det) >= 1e-12) & (u >= 0) & (u <= 1) & (v >= 0) & (u + v <= 1)
                   & (t > 1e-9) & (t < best))
            best[hit], shape[hit] = t[hit], k
    return shape


def region_masks(scene_path, w, h):
    """{region name: boolean mask of shape (h, w)}"""
    sj = json.load(open(scene_path))
    tris = load_triangles(sj, os.path.dirname(scene_path))
    names = [s.get("name", "shape%d" % k) for k, s in enumerate(sj["shapes"])]
    cam = sj["camera"]
    eye = np.array(cam["eye"], float)
    f = unit(np.array(cam["target"], float) - eye)
    r = unit(cross(f, np.array(cam.get("up", [0, 1, 0]), float)))
    u = cross(r, f)
    th = math.tan(math.radians(cam["fov"]) / 2)
    sx = (2.0 * np.arange(w + 1) / w - 1.0) * th * (w / h)
    sy = (1.0 - 2.0 * np.arange(h + 1) / h) * th
    d = unit(f + sx[None, :, None] * r + sy[:, None, None] * u)   # corner rays, (h+1, w+1, 3)
    g = first_hit(eye, d, tris)
    corners = np.stack([g[:-1, :-1], g[:-1, 1:], g[1:, :-1], g[1:, 1:]])
    whole = (corners[0] >= 0) & (corners == corners[0]).all(axis=0)
    emissive = {n for n, m in sj["materials"].items() if m["type"] == "emission"}
    light = next((k for k, s in enumerate(sj["shapes"]) if s["material"] in emissive), -2)
    light_edge = ~whole & (corners == light).any(axis=0)
    masks = {names[k]: whole & (corners[0] == k) for k in np.unique(corners[0][whole])}
    masks["(light edge)"] = light_edge
    masks["(other edges)"] = ~whole & ~light_edge
    masks["(all but light+edge)"] = ~light_edge & ~(whole & (corners[0] == light))
    return {n: m for n, m in masks.items() if m.any()}


# ---------------------------------------------------------------- statistics
def stats(img, var, mask):
    """per channel (mean, standard error of the mean) over the pixels in mask"""
    n = mask.sum()
    return {c: (img[mask, i].sum() / n, math.sqrt(var[mask, i].sum()) / n) for i, c in enumerate(C)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("outdir")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--furnace")
    ap.add_argument("--json")
    a = ap.parse_args()
    K = len(a.runs)
    imgs = np.stack([read_exr(p, list(C)) for p in a.runs])          # (K, h, w, 3)
    _, h, w, _ = imgs.shape
    N = w * h
    mean = imgs.sum(axis=0) / K
    var = ((imgs - mean) ** 2).sum(axis=0) / (K - 1) / K
    write_exr(os.path.join(a.outdir, "cycles-mean.exr"), np.concatenate([mean, var], axis=2),
              list(C) + VAR)

    result = {"K": K, "runs": [os.path.basename(p) for p in a.runs], "pixels": N}
    run_means = imgs.reshape(K, N, 3).sum(axis=1) / N
    result["cycles_run_image_means"] = [dict(zip(C, rm)) for rm in run_means]
    cyc = {}
    for i, c in enumerate(C):
        m = mean[..., i].sum() / N
        sd = math.sqrt(((run_means[:, i] - m) ** 2).sum() / (K - 1))
        cyc[c] = {"mean": float(m), "se_pixel": math.sqrt(var[..., i].sum()) / N,
                  "se_runs": sd / math.sqrt(K)}
    result["cycles_image_mean"] = cyc
    print("Cycles image mean (K=%d runs):" % K)
    for c in C:
        print("  %s %.6f  se(pixel) %.6f  se(runs) %.6f" % (c, cyc[c]["mean"], cyc[c]["se_pixel"],
                                                          cyc[c]["se_runs"]))
    if a.furnace:
        fd = read_exr(a.furnace, list(C) + VAR)
        assert fd.shape[:2] == (h, w), "image sizes differ"
        fimg, fvar = fd[..., :3], fd[..., 3:]
        fm = {c: {"mean": float(fimg[..., i].sum() / N), "se": math.sqrt(fvar[..., i].sum()) / N}
              for i, c in enumerate(C)}
        result["furnace_image_mean"] = fm
        result["furnace_exr"] = a.furnace
        print("furnace image mean:")
        cmp_ = {}
        for c in C:
            d = fm[c]["mean"] - cyc[c]["mean"]
            se = math.sqrt(fm[c]["se"] ** 2 + cyc[c]["se_pixel"] ** 2)
            cmp_[c] = {"diff": d, "rel_diff": d / cyc[c]["mean"], "combined_se": se, "z": d / se,
                       "agree_within_1se": abs(d) <= se, "agree_within_3se": abs(d) <= 3 * se}
            print("  %s %.6f  se %.6f   furnace - cycles = %+.6f (%+.3f %%), combined se %.6f, z = %+.2f"
                  % (c, fm[c]["mean"], fm[c]["se"], d, 100 * d / cyc[c]["mean"], se, d / se))
        result["comparison"] = cmp_
        masks = region_masks(a.scene, w, h)
        regions = {}
        print("regions (pixels wholly covered by one shape):")
        for name in sorted(masks, key=lambda n: -masks[n].sum()):
            mask = masks[name]
            sc, sf = stats(mean, var, mask), stats(fimg, fvar, mask)
            cols = np.nonzero(mask.any(axis=0))[0]
            reg = {"pixels": int(mask.sum()), "columns": [int(cols[0]), int(cols[-1])]}
            line = "  %-20s %5d px, cols %3d-%3d:" % (name, reg["pixels"], cols[0], cols[-1])
            for c in C:
                d = sf[c][0] - sc[c][0]
                se = math.hypot(sf[c][1], sc[c][1])
                reg[c] = {"cycles": sc[c][0], "cycles_se": sc[c][1], "furnace": sf[c][0],
                          "furnace_se": sf[c][1], "rel_diff": d / sc[c][0] if sc[c][0] else None,
                          "z": d / se if se else None}
                line += "  %s cy %.5f fu %.5f (%+.2f%%, z %+.1f)" % (
                    c, sc[c][0], sf[c][0], 100 * d / sc[c][0] if sc[c][0] else 0, d / se if se else 0)
            regions[name] = reg
            print(line)
        result["regions"] = regions
    if a.json:
        with open(a.json, "w") as f:
            json.dump(result, f, indent=1)


main()
