"""reebrig.skin: weights for a given skeleton, as the CLI's `reebrig skin`
computes them; invariants of the rows, the skeleton's joint order, errors."""

import subprocess

import numpy as np
import pytest

import reebrig
from shapes import star, write_obj


@pytest.fixture(scope="module")
def mesh():
    return star()


@pytest.fixture(scope="module")
def skeleton(mesh):
    V, F = mesh
    r = reebrig.rig(V, F)
    return (r.joint_positions, r.parents, r.joint_names)


def test_rows_sum_to_one_with_at_most_four_joints_and_tips_get_none(mesh, skeleton):
    V, F = mesh
    W = reebrig.skin(V, F, skeleton)
    positions, parents, names = skeleton
    assert W.dtype == np.float32 and W.shape == (len(V), len(names))
    assert np.all(W >= 0)
    assert np.allclose(W.sum(axis=1), 1, atol=1e-5)
    assert (np.count_nonzero(W, axis=1) <= 4).all()
    tips = [j for j in range(len(names)) if j not in set(int(p) for p in parents)]
    assert tips and np.all(W[:, tips] == 0)
    assert (np.count_nonzero(reebrig.skin(V, F, skeleton, max_influences=1), axis=1) == 1).all()
    T = reebrig.skin(V, F, skeleton, tip_weights=True)
    assert T[:, tips].sum() > 0


def test_the_skeletons_joint_order_is_kept(mesh, skeleton):
    V, F = mesh
    positions, parents, names = skeleton
    order = np.arange(len(names))[::-1]
    new_of_old = {int(o): k for k, o in enumerate(order)}
    rev = (
        positions[order],
        [-1 if parents[o] < 0 else new_of_old[int(parents[o])] for o in order],
        [names[o] for o in order],
    )
    W = reebrig.skin(V, F, skeleton)
    R = reebrig.skin(V, F, rev)
    assert np.allclose(R, W[:, order], atol=1e-6)


def test_equals_the_cli(tmp_path, mesh, skeleton, reebrig_bin):
    V, F = mesh
    write_obj(tmp_path / "m.obj", V, F)
    positions, parents, names = skeleton
    lines = [f"joints {n} {float(p[0])!r} {float(p[1])!r} {float(p[2])!r}" for n, p in zip(names, positions)]
    lines.append(f"root {names[int(np.where(np.asarray(parents) < 0)[0][0])]}")
    lines += [f"hier {names[int(p)]} {n}" for n, p in zip(names, parents) if p >= 0]
    (tmp_path / "s.txt").write_text("\n".join(lines) + "\n")
    subprocess.run(
        [reebrig_bin, "skin", str(tmp_path / "m.obj"), "--skeleton", str(tmp_path / "s.txt"),
         "-o", str(tmp_path / "out.glb"), "--rig-txt", str(tmp_path / "out.txt"), "-q"],
        check=True,
    )
    cli = np.zeros((len(V), len(names)))
    index = {n: j for j, n in enumerate(names)}
    for line in (tmp_path / "out.txt").read_text().splitlines():
        f = line.split()
        if f and f[0] == "skin":
            for k in range(2, len(f), 2):
                cli[int(f[1]), index[f[k]]] = float(f[k + 1])
    W = reebrig.skin(V, F, str(tmp_path / "s.txt"))
    assert np.allclose(W, cli, atol=1e-5)


def test_bad_skeletons_are_reebrig_errors(mesh, skeleton, tmp_path):
    V, F = mesh
    positions, parents, names = skeleton
    with pytest.raises(reebrig.ReebrigError, match="units"):
        reebrig.skin(V, F, (positions * 0.01, parents, names))
    with pytest.raises(reebrig.ReebrigError):
        reebrig.skin(V, F, (positions, [-1] * len(names), names))
    with pytest.raises(reebrig.ReebrigError, match="max_influences"):
        reebrig.skin(V, F, skeleton, max_influences=5)
    with pytest.raises(FileNotFoundError):
        reebrig.skin(V, F, str(tmp_path / "missing.txt"))
