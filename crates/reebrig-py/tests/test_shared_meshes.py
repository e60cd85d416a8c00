"""On the shared meshes ($REEBRIG_SHARED_MESHES), the package gives what
the CLI ($REEBRIG_BIN) gives: the same files byte for byte, the same
joints and weights in the arrays, the same measures from eval."""

import json
import subprocess

import numpy as np
import pytest

import reebrig
from rigjson import untimed

OPTION_SETS = [
    ({}, []),
    (
        {"template": "none", "beta": 0.02, "up": "z", "scale": 0.01, "weights": "blend"},
        ["--template", "none", "--beta", "0.02", "--up", "z", "--scale", "0.01", "--weights", "blend"],
    ),
]


def cli_rig(bin_, mesh, out, flags):
    out.mkdir(parents=True, exist_ok=True)
    subprocess.run(
        [bin_, "rig", str(mesh), "-o", str(out / "r.glb"), "--json", str(out / "r.json"),
         "--rig-txt", str(out / "r.txt"), "--bvh", str(out / "r.bvh"), "--quiet", *flags],
        check=True,
    )


def py_rig(mesh, out, options):
    out.mkdir(parents=True, exist_ok=True)
    r = reebrig.rig_file(mesh, **options)
    r.write_glb(out / "r.glb")
    r.write_json(out / "r.json")
    r.write_rig_txt(out / "r.txt")
    r.write_bvh(out / "r.bvh")
    return r


@pytest.mark.parametrize("k", range(len(OPTION_SETS)))
def test_rig_equals_the_clis_files_and_json(k, small_shared_meshes, reebrig_bin, tmp_path):
    options, flags = OPTION_SETS[k]
    for mesh in small_shared_meshes:
        cli, py = tmp_path / mesh.stem / "cli", tmp_path / mesh.stem / "py"
        cli_rig(reebrig_bin, mesh, cli, flags)
        r = py_rig(mesh, py, options)
        for name in ("r.glb", "r.txt", "r.bvh"):
            assert (cli / name).read_bytes() == (py / name).read_bytes(), f"{mesh.name} {name}"
        # The JSON: the same text but for the morphology's first-pass time.
        d, e = (untimed(json.loads((x / "r.json").read_text())) for x in (cli, py))
        assert d == e, mesh.name
        strip = lambda x: [l for l in (x / "r.json").read_text().splitlines()
                           if not l.startswith('  "morphology"')]
        assert strip(cli) == strip(py), mesh.name
        assert [j["name"] for j in d["joints"]] == r.joint_names, mesh.name
        parents = [-1 if j["parent"] is None else j["parent"] for j in d["joints"]]
        np.testing.assert_array_equal(parents, r.parents)
        np.testing.assert_array_equal(np.array(d["weights"]["indices"]), r.weight_indices)
        np.testing.assert_array_equal(
            np.array(d["weights"]["weights"], dtype=np.float32), r.weight_values
        )
        assert d["morphology"] == untimed({"morphology": r.morphology})["morphology"]
        if not options:
            # The default frame: the JSON's positions are the rig's own.
            np.testing.assert_array_equal(np.array([j["position"] for j in d["joints"]]),
                                          r.joint_positions)


def test_read_mesh_matches_the_manifests_counts(small_shared_meshes, shared_meshes):
    lines = (shared_meshes / "MANIFEST.tsv").read_text().splitlines()
    header = lines[0].split("\t")
    rows = {r["file"]: r for r in (dict(zip(header, l.split("\t"))) for l in lines[1:])}
    for mesh in small_shared_meshes:
        V, F = reebrig.read_mesh(mesh)
        assert V.shape == (int(rows[mesh.name]["vertices"]), 3), mesh.name
        assert F.dtype == np.int64 and F.min() >= 0 and F.max() < len(V)


def test_eval_equals_the_clis_json(small_shared_meshes, reebrig_bin, tmp_path):
    mesh = small_shared_meshes[0]
    a, b = tmp_path / "a", tmp_path / "b"
    cli_rig(reebrig_bin, mesh, a, [])
    cli_rig(reebrig_bin, mesh, b, ["--template", "none", "--alpha", "0.05"])
    out = subprocess.run(
        [reebrig_bin, "eval", str(a / "r.txt"), str(b / "r.txt"), "--mesh", str(mesh),
         "--json", "-"],
        check=True, capture_output=True, text=True,
    ).stdout
    assert reebrig.eval(a / "r.txt", b / "r.txt", mesh=mesh) == json.loads(out)
    # A Rig is compared as its RigNet text.
    r = reebrig.rig_file(mesh)
    assert reebrig.eval(r, b / "r.txt", mesh=mesh) == json.loads(out)
