#!/usr/bin/env python3
"""Check `reebrig info --json` against ../shared/meshes/MANIFEST.tsv.

Usage: check_manifest.py REEBRIG_BINARY [MESH_DIR]

MESH_DIR defaults to ../shared/meshes beside the checkout (the folder that
holds MANIFEST.tsv). For every file listed in MANIFEST.tsv it runs
`REEBRIG_BINARY info FILE --json` and compares, for the mesh *as read*
(top-level keys, before welding):

  vertices, faces, components, closed (yes/no), boundary_edges,
  non_manifold_edges (manifest: nonmanifold_edges), duplicate_positions
  (manifest: dup_positions), non_triangle_faces (manifest: non_tri_faces),
  and genus.

Genus values of the manifest:
  "n/a"                  -> our genus must be null (the mesh is open or
                            non-manifold, so no genus is defined).
  "3"                    -> our genus must be 3.
  "0 (per comp: 0,0,0,0)"-> total 0, and the per-component genera (as a
                            multiset) must be 0,0,0,0.
  "0.5*", "-0.5 (per comp: 0,-0.5)*"
                         -> starred: the Euler formula (2 C - chi) / 2 applied
                            to a closed, edge-manifold mesh that has a
                            non-manifold vertex (a pinch), where no genus is
                            defined. We require our genus to be null AND our
                            own Euler value (2 C - chi) / 2 (and per component
                            (2 - chi_c) / 2, as a multiset) to equal the
                            manifest's numbers: the same mesh, read the same
                            way, explained differently.

Prints one line per mesh and "N passed, N failed"; exits 1 on any mismatch,
2 on bad usage or a missing manifest.
"""

import json
import os
import subprocess
import sys


def parse_genus(text):
    """-> (starred, total or None, per-component list or None)."""
    t = text.strip()
    if t == "n/a":
        return False, None, None
    starred = t.endswith("*")
    t = t.rstrip("*").strip()
    per = None
    if "(" in t:
        head, rest = t.split("(", 1)
        rest = rest.rstrip(")").strip()
        if rest.startswith("per comp:"):
            per = [float(x) for x in rest[len("per comp:"):].split(",")]
        t = head.strip()
    return starred, float(t), per


def check(row, info):
    """List of mismatch strings (empty when the mesh passes)."""
    bad = []

    def cmp(key, ours, theirs):
        if ours != theirs:
            bad.append(f"{key}: got {ours}, manifest {theirs}")

    cmp("vertices", info["vertices"], int(row["vertices"]))
    cmp("faces", info["faces"], int(row["faces"]))
    cmp("components", info["components"], int(row["components"]))
    cmp("closed", "yes" if info["closed"] else "no", row["closed"])
    cmp("boundary_edges", info["boundary_edges"], int(row["boundary_edges"]))
    cmp("non_manifold_edges", info["non_manifold_edges"], int(row["nonmanifold_edges"]))
    cmp("duplicate_positions", info["duplicate_positions"], int(row["dup_positions"]))
    cmp("non_triangle_faces", info["non_triangle_faces"], int(row["non_tri_faces"]))

    starred, total, per = parse_genus(row["genus"])
    genus = info["genus"]
    comps = info.get("per_component", [])
    if total is None:
        cmp("genus", genus, None)
    elif not starred:
        cmp("genus", genus, int(total))
        if per is not None:
            ours = sorted((c["genus"] for c in comps), key=lambda g: (g is None, g or 0))
            cmp("genus per component", ours, sorted(int(x) for x in per))
    else:
        cmp("genus (starred: must be undefined)", genus, None)
        euler = (2 * info["components"] - info["euler_characteristic"]) / 2
        cmp("Euler value (2C - chi)/2", euler, total)
        if per is not None:
            ours = sorted((2 - c["euler_characteristic"]) / 2 for c in comps)
            cmp("Euler value per component", ours, sorted(per))
    return bad


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    binary = argv[1]
    here = os.path.dirname(os.path.abspath(__file__))
    mesh_dir = argv[2] if len(argv) > 2 else os.path.join(here, "..", "..", "shared", "meshes")
    manifest = os.path.join(mesh_dir, "MANIFEST.tsv")
    if not os.path.isfile(manifest):
        print(f"error: {manifest} not found; give the mesh folder as second argument", file=sys.stderr)
        return 2
    with open(manifest, encoding="utf-8") as f:
        lines = [l.rstrip("\n") for l in f if l.strip()]
    header = lines[0].split("\t")
    rows = [dict(zip(header, l.split("\t"))) for l in lines[1:]]

    passed = failed = 0
    for row in rows:
        name = row["file"]
        path = os.path.join(mesh_dir, name)
        proc = subprocess.run([binary, "info", path, "--json"], capture_output=True, text=True)
        if proc.returncode != 0:
            failed += 1
            msg = proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else ""
            print(f"FAIL {name}: exit code {proc.returncode}: {msg}")
            continue
        try:
            info = json.loads(proc.stdout)
        except json.JSONDecodeError as e:
            failed += 1
            print(f"FAIL {name}: output is not JSON ({e})")
            continue
        bad = check(row, info)
        if bad:
            failed += 1
            print(f"FAIL {name}: " + "; ".join(bad))
        else:
            passed += 1
            g = "null" if info["genus"] is None else info["genus"]
            cond = info.get("conditioned") or {}
            cg = cond.get("genus")
            print(
                f"ok   {name}: V {info['vertices']} F {info['faces']} C {info['components']} "
                f"closed {'yes' if info['closed'] else 'no'} genus {g} (manifest {row['genus']}); "
                f"conditioned C {cond.get('components')} genus {'null' if cg is None else cg}"
            )
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
