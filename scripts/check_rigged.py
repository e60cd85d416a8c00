#!/usr/bin/env python3
"""Floors on the artist-rigged characters: reads the JSON of
`reebrig eval --dataset DIR --json FILE` and fails (exit 1) when the rigs got
worse than the floors below, measured on ../shared/rigged with the defaults
and kept with a margin, so that a change that makes the skeletons worse is
seen in CI. The floors are a ratchet: raise them when the figures improve.

Usage: check_rigged.py EVAL_JSON
"""
import json
import sys

# Means over the characters (fractions of the longest side, as eval writes).
# Measured with the defaults: 33 of 41, 0.0387, 0.928, 7, 0 (the issue's
# targets: 39, 0.030, 0.95, 0, 0).
FLOORS = {
    "class_right_min": 33,      # characters whose class matches MANIFEST.tsv
    "cd_j2b_max": 0.0400,       # mean CD-J2B
    "bones_inside_min": 0.92,   # mean fraction of bone points inside
    "joints_off_2x_max": 7,     # characters with a joint count not within half..double
    "fans_max": 0,              # bipeds and quadrupeds with a joint of more than 5 children
}


def main(path):
    data = json.load(open(path))
    rows, means = data["rows"], data["means"]
    failed = [r["name"] for r in rows if r.get("error")]
    fans = [
        r["name"]
        for r in rows
        if r.get("class_ref") in ("biped", "quadruped") and (r.get("max_children") or 0) > 5
    ]
    found = {
        "class_right": means["class_right"],
        "cd_j2b": means["cd_j2b"],
        "bones_inside": means["bones_inside"],
        "joints_off_2x": means["joints_off_2x"],
        "fans": len(fans),
    }
    print("rigged characters:", json.dumps(found), "fans:", " ".join(fans) or "none")
    problems = []
    if failed:
        problems.append(f"not rigged: {', '.join(failed)}")
    if found["class_right"] < FLOORS["class_right_min"]:
        problems.append(f"class right on {found['class_right']} (floor {FLOORS['class_right_min']})")
    if found["cd_j2b"] is None or found["cd_j2b"] > FLOORS["cd_j2b_max"]:
        problems.append(f"mean CD-J2B {found['cd_j2b']} (at most {FLOORS['cd_j2b_max']})")
    if found["bones_inside"] is None or found["bones_inside"] < FLOORS["bones_inside_min"]:
        problems.append(f"bones inside {found['bones_inside']} (floor {FLOORS['bones_inside_min']})")
    if found["joints_off_2x"] > FLOORS["joints_off_2x_max"]:
        problems.append(
            f"{found['joints_off_2x']} joint counts over 2x off (at most {FLOORS['joints_off_2x_max']})"
        )
    if found["fans"] > FLOORS["fans_max"]:
        problems.append(f"{found['fans']} fans on bipeds and quadrupeds (at most {FLOORS['fans_max']})")
    for p in problems:
        print("error:", p, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1]))
