"""Rig a mesh loaded with trimesh and draw its skeleton over the mesh in
three views (front, side, top) with matplotlib.

    pip install ./crates/reebrig-py trimesh matplotlib
    python crates/reebrig-py/examples/rig_and_draw.py MESH [-o skeleton.png] [--glb rig.glb]

Any option of reebrig.rig can be given as --option NAME=VALUE (the CLI's
names and values), for instance --option template=none.
"""

import argparse

import matplotlib

matplotlib.use("Agg")  # files only, no window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import trimesh  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

import reebrig  # noqa: E402

# (title, horizontal axis, vertical axis) of each view, Y up.
VIEWS = [("front (x, y)", 0, 1), ("side (z, y)", 2, 1), ("top (x, z)", 0, 2)]


def draw(ax, V, F, rig, title, h, v):
    """One view: the mesh's triangles in grey, bones in red, joints as dots."""
    tris = V[F][:, :, [h, v]]
    ax.add_collection(PolyCollection(tris, facecolor="0.85", edgecolor="0.75",
                                     linewidth=0.1))
    P, parents = rig.joint_positions, rig.parents
    for j, p in enumerate(parents):
        if p >= 0:
            ax.plot(P[[j, p], h], P[[j, p], v], color="tab:red", linewidth=2)
    ax.scatter(P[:, h], P[:, v], s=14, color="black", zorder=3)
    ax.set_title(title)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.axis("off")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("mesh")
    ap.add_argument("-o", "--output", default="skeleton.png")
    ap.add_argument("--glb", help="also write the skinned GLB")
    ap.add_argument("--option", action="append", default=[], metavar="NAME=VALUE")
    a = ap.parse_args()
    options = dict(o.split("=", 1) for o in a.option)

    # process=False keeps the file's vertices as they are (no merging), so
    # the weights' rows are the file's vertices.
    mesh = trimesh.load(a.mesh, force="mesh", process=False)
    V = np.asarray(mesh.vertices, dtype=np.float64)
    F = np.asarray(mesh.faces, dtype=np.int64)
    rig = reebrig.rig(V, F, **options)
    m = rig.morphology
    print(f"{a.mesh}: {len(V)} vertices, {len(rig.joint_names)} joints, class {m['class']}, "
          f"template {m['template']}, {sum(rig.timings.values()):.2f} s")

    fig, axes = plt.subplots(1, 3, figsize=(12, 4.5))
    for ax, (title, h, v) in zip(axes, VIEWS):
        draw(ax, V, F, rig, title, h, v)
    fig.suptitle(f"{a.mesh.rsplit('/', 1)[-1]}: {len(rig.joint_names)} joints ({m['class']})")
    fig.tight_layout()
    fig.savefig(a.output, dpi=110)
    print(f"wrote {a.output}")
    if a.glb:
        rig.write_glb(a.glb)
        print(f"wrote {a.glb}")


if __name__ == "__main__":
    main()
