#!/usr/bin/env python3
"""Checks a `reebrig batch` report against ../shared/meshes/MANIFEST.tsv.

Every mesh that is clean and closed as published (closed=yes,
edge_manifold=yes, one component) must have been rigged; the others are
reported (they should rig too, through conditioning, but a failure there is
listed, not fatal). Every rigged mesh with a volume must have at least
INSIDE_FLOOR of its joints inside the mesh as read (the report's "inside",
by the winding number); a flat or open sheet, which the report
says has "no volume", is exempt. Prints one line per failure and
"N passed, N failed".

Usage: check_batch.py REPORT_JSON MANIFEST_TSV
"""
import csv
import json
import sys

# On the 40 shared meshes the lowest is
# tosca_michael0 at 0.91, whose head is open (winding number 0.2-0.4 in
# it); all others are at 0.93 or more.
INSIDE_FLOOR = 0.85


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    report = {r["file"]: r for r in json.load(open(sys.argv[1]))["files"]}
    with open(sys.argv[2], newline="") as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    passed = failed = 0
    for row in rows:
        name = row["file"]
        clean = row["closed"] == "yes" and row["edge_manifold"] == "yes" and row["components"] == "1"
        r = report.get(name)
        if r is None:
            print(f"{name}: missing from the batch report")
            failed += 1
            continue
        if r["ok"] and r.get("joints", 0) >= 2:
            flat = any("no volume" in w for w in r.get("warnings", []))
            if not flat and r.get("inside", 0.0) < INSIDE_FLOOR:
                print(f"{name}: only {r.get('inside', 0.0):.2f} of its joints inside the mesh "
                      f"(floor {INSIDE_FLOOR})")
                failed += 1
                continue
            passed += 1
        elif clean:
            print(f"{name}: clean closed mesh not rigged: {r.get('error', 'fewer than 2 joints')}")
            failed += 1
        else:
            print(f"{name}: (dirty mesh) not rigged: {r.get('error', 'fewer than 2 joints')}")
            passed += 1
    print(f"batch check: {passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
