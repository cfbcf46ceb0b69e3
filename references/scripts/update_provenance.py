#!/usr/bin/python3
"""Rewrite provenance.json after cornell_reference.sh has rendered and combined the runs.

  update_provenance.py PROVENANCE.json SCENE.json RUNS.tsv COMPARE.json MEAN.exr MEAN_COMMAND
      THREADS LOAD_BEFORE LOAD_AFTER [FURNACE.exr]

RUNS.tsv: one line per run: seed, spp, exit code, start and end (s since the epoch), command.
COMPARE.json: what compare_means.py --json wrote.  Versions, hashes, times and the date are
refreshed; every other field of PROVENANCE.json (settings, checks, furnace tables) is kept.
"""
import datetime
import hashlib
import json
import os
import platform
import subprocess
import sys

import numpy
import OpenImageIO as oiio


def sha256(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def run(*cmd):
    return subprocess.run(cmd, capture_output=True, text=True).stdout


def deb(pkg):
    return run("dpkg-query", "-W", "-f=${Version}", pkg)


def exr_attrs(path):
    inp = oiio.ImageInput.open(path)
    spec = inp.spec()
    inp.close()
    return {a.name: spec.getattribute(a.name) for a in spec.extra_attribs}


def seconds(hms):
    """Blender's 'RenderTime' stamp, [[hh:]mm:]ss.ss -> seconds"""
    return round(sum(float(x) * 60 ** i for i, x in enumerate(reversed(hms.split(":")))), 2)


def main():
    (prov_path, scene, runs_tsv, compare, mean_exr, mean_cmd, threads, load_before,
     load_after) = sys.argv[1:10]
    fur = sys.argv[10] if len(sys.argv) > 10 and sys.argv[10] else None
    P = json.load(open(prov_path)) if os.path.exists(prov_path) else {}
    old_date, old_mean = P.get("date"), P.get("image_mean")
    res = json.load(open(compare))
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    version = [l for l in run("blender", "--version").splitlines() if l.strip()]
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")),
               platform.processor())
    sj = json.load(open(scene))
    meshes = sorted({os.path.normpath(os.path.join(os.path.dirname(scene), s["file"]))
                     for s in sj["shapes"] if s["type"] == "mesh"})

    runs = []
    for line in open(runs_tsv):
        seed, spp, rc, t0, t1, cmd = line.rstrip("\n").split("\t")
        exr = cmd.split(" -- ")[1].split()[1]
        runs.append({"seed": int(seed), "spp": int(spp), "exit_code": int(rc), "command": cmd,
                     "output": exr, "output_sha256": sha256(exr),
                     "wall_seconds": round(float(t1) - float(t0), 2),
                     "cycles_render_seconds": seconds(exr_attrs(exr)["RenderTime"])})
    w, h = (int(x) for x in runs[0]["command"].split("--size ")[1].split()[0].split("x"))

    P.update({
        "renderer": "Blender Cycles",
        "version": version[0] if version else None,
        "blender_version_output": version,
        "package": "blender " + deb("blender"),
        "date": now,
        "machine": {"cpu": cpu, "cores": os.cpu_count(), "threads_used": int(threads),
                    "load_average_before": load_before, "load_average_after": load_after},
        "scene": scene,
        "scene_sha256": sha256(scene),
        "mesh_sha256": {m: sha256(m) for m in meshes},
        "script": "references/scripts/cycles_scene.py",
        "script_sha256": sha256("references/scripts/cycles_scene.py"),
        "resolution": [w, h],
        "spp_per_run": runs[0]["spp"],
        "runs_K": len(runs),
        "spp_total": sum(r["spp"] for r in runs),
        "seeds": [r["seed"] for r in runs],
        "runs": runs,
        "runs_note": "the per-run EXRs are not committed (only their hashes above); "
                     "cornell_reference.sh writes them to references/cornell-box/runs/. Blender stamps "
                     "the date and render time into each EXR header, so every new run has a new hash.",
        "combination_software": {"python": platform.python_version(), "OpenImageIO": oiio.VERSION_STRING,
                                 "numpy": numpy.__version__,
                                 "packages": {p: deb(p) for p in ("python3-openimageio", "python3-numpy")},
                                 "compare_means_sha256": sha256("references/scripts/compare_means.py")},
        "image_mean": {c: {"mean": v["mean"], "standard_error": v["se_pixel"],
                           "standard_error_from_run_means": v["se_runs"]}
                       for c, v in res["cycles_image_mean"].items()},
        "run_image_means": res["cycles_run_image_means"],
        "mean_image": {"file": mean_exr, "sha256": sha256(mean_exr), "command": mean_cmd},
        "reproduce": "bash references/scripts/cornell_reference.sh [FURNACE.exr]  (from the repository root)",
    })
    fc = P.get("furnace_comparison")
    if fc is not None and old_mean is not None and any(
            abs(old_mean[c]["mean"] - v["mean"]) > 1e-9 * v["mean"] for c, v in P["image_mean"].items()):
        fc.setdefault("note_on_older_tables",
                      "tables other than 'latest' compare with the Cycles reference of %s (image mean %s), "
                      "not with the one of %s" % (old_date, {c: v["mean"] for c, v in old_mean.items()}, now))
    if fur:
        meta = {k: v for k, v in exr_attrs(fur).items() if k.startswith("furnace:")}
        P.setdefault("furnace_comparison", {})["latest"] = {
            "date": now, "furnace_exr": fur, "furnace_exr_sha256": sha256(fur), "furnace_metadata": meta,
            "image_mean": res["furnace_image_mean"], "vs_cycles": res["comparison"],
            "regions": res["regions"]}
    with open(prov_path + ".tmp", "w") as f:
        json.dump(P, f, indent=1)
    os.replace(prov_path + ".tmp", prov_path)
    print("provenance: %s, %d runs, Cycles image mean %s" % (
        prov_path, len(runs), ", ".join("%s %.6f" % (c, v["mean"]) for c, v in P["image_mean"].items())))


main()
