"""Skin weights on each artist character's OWN skeleton, against the
artist's weights: `reebrig skin` (and optionally Blender's bone heat) then
`reebrig eval` per character; a table and the means and medians.

    python3 scripts/skin_eval.py --reebrig BIN [--data /work/shared/rigged]
        [--out DIR] [--skin-args "--tip-weights"] [--blender PYTHON]
        [--blender-args "--tips"] [--markdown FILE]

--blender PYTHON: a Python with bpy (Blender as a module) that runs
scripts/blender_bone_heat.py on every character (results cached in
DIR/blender/NAME.txt: delete them to run again). Measures: skin precision,
recall and L1 (RigNet's), skin_deformation (% of the longest side, seeded
random poses: see crates/reebrig/src/eval/deform.rs), and the seconds of
the whole `reebrig skin` process.
"""

import argparse
import json
import os
import shlex
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def names(data):
    out = []
    for f in sorted(os.listdir(data)):
        if f.endswith("_rig.txt") and os.path.exists(os.path.join(data, f[: -len("_rig.txt")] + ".obj")):
            out.append(f[: -len("_rig.txt")])
    return out


def evaluate(reebrig, pred, ref, mesh):
    r = subprocess.run([reebrig, "eval", pred, ref, "--mesh", mesh, "--json", "-"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        return {"error": r.stderr.strip()}
    return json.loads(r.stdout)


def run_reebrig(a, name, out):
    mesh = os.path.join(a.data, name + ".obj")
    rig = os.path.join(a.data, name + "_rig.txt")
    txt = os.path.join(out, name + ".txt")
    cmd = [a.reebrig, "skin", mesh, "--skeleton", rig, "-o", os.path.join(out, name + ".glb"),
           "--rig-txt", txt, "-q"] + shlex.split(a.skin_args)
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    if r.returncode != 0:
        return {"error": r.stderr.strip()}
    m = evaluate(a.reebrig, txt, rig, mesh)
    m["seconds"] = seconds
    return m


def run_blender(a, name, out):
    mesh = os.path.join(a.data, name + ".obj")
    rig = os.path.join(a.data, name + "_rig.txt")
    txt = os.path.join(out, name + ".txt")
    if not os.path.exists(txt):
        cmd = [a.blender, os.path.join(HERE, "blender_bone_heat.py"), mesh, rig, txt,
               "--time", os.path.join(out, "times.tsv")] + shlex.split(a.blender_args)
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            return {"error": r.stderr.strip()[-300:]}
    return evaluate(a.reebrig, txt, rig, mesh)


KEYS = [("skin_precision", 100, "prec %"), ("skin_recall", 100, "rec %"), ("skin_l1", 1, "L1"),
        ("skin_deformation", 100, "deform %")]


def num(v, key, scale):
    """Three decimals for L1, two for the deformation %, one for the rest."""
    digits = 3 if scale == 1 else 2 if key == "skin_deformation" else 1
    return f"{v * scale:.{digits}f}"


def fmt(m, key, scale):
    v = m.get(key)
    return "-" if v is None else num(v, key, scale)


def summary(rows, label):
    lines = []
    for stat in ("mean", "median"):
        cells = []
        for key, scale, _ in KEYS:
            vals = [r[label][key] for r in rows if r[label].get(key) is not None]
            if not vals:
                cells.append("-")
                continue
            v = statistics.mean(vals) if stat == "mean" else statistics.median(vals)
            cells.append(num(v, key, scale))
        lines.append((stat, cells))
    return lines


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--reebrig", required=True)
    p.add_argument("--data", default="/work/shared/rigged")
    p.add_argument("--out", default="/tmp/skin_eval")
    p.add_argument("--skin-args", default="")
    p.add_argument("--blender")
    p.add_argument("--blender-args", default="")
    p.add_argument("--markdown")
    a = p.parse_args()
    os.makedirs(os.path.join(a.out, "reebrig"), exist_ok=True)
    os.makedirs(os.path.join(a.out, "blender"), exist_ok=True)
    rows = []
    for name in names(a.data):
        row = {"name": name, "reebrig": run_reebrig(a, name, os.path.join(a.out, "reebrig"))}
        if a.blender:
            row["blender"] = run_blender(a, name, os.path.join(a.out, "blender"))
        rows.append(row)
        print(name, json.dumps({k: row[k].get("skin_l1", row[k].get("error")) for k in row if k != "name"}),
              file=sys.stderr)
    labels = ["reebrig"] + (["blender"] if a.blender else [])
    head = "| character | " + " | ".join(f"{l} {k[2]}" for l in labels for k in KEYS) + " | reebrig s |"
    lines = [head, "|" + "---|" * (2 + len(labels) * len(KEYS))]
    for r in rows:
        cells = []
        for l in labels:
            if "error" in r[l]:
                cells += ["error"] + ["-"] * (len(KEYS) - 1)
            else:
                cells += [fmt(r[l], k, s) for k, s, _ in KEYS]
        secs = r["reebrig"].get("seconds")
        lines.append(f"| {r['name']} | " + " | ".join(cells) + f" | {secs:.2f} |" if secs else
                     f"| {r['name']} | " + " | ".join(cells) + " | - |")
    sums = [summary(rows, l) for l in labels]
    for i, stat in enumerate(("mean", "median")):
        cells = [c for s in sums for c in s[i][1]]
        lines.append(f"| **{stat}** | " + " | ".join(cells) + " | |")
    text = "\n".join(lines) + "\n"
    print(text)
    if a.markdown:
        with open(a.markdown, "w") as f:
            f.write(text)
    with open(os.path.join(a.out, "rows.json"), "w") as f:
        json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
