"""The Python API on procedural meshes: dtypes and shapes, invariants of
the rig, options as the CLI takes them, errors, files written."""

import inspect
import math
from pathlib import Path

import numpy as np
import pytest

import reebrig
from shapes import star, write_obj


@pytest.fixture(scope="module")
def mesh():
    return star()


@pytest.fixture(scope="module")
def rigged(mesh):
    V, F = mesh
    return reebrig.rig(V, F)


def test_read_mesh_keeps_the_files_vertices_in_order(tmp_path, mesh):
    V, F = mesh
    p = tmp_path / "star.obj"
    write_obj(p, V, F)
    V2, F2 = reebrig.read_mesh(p)
    assert V2.dtype == np.float64 and V2.shape == V.shape
    assert F2.dtype == np.int64 and F2.shape == F.shape
    np.testing.assert_array_equal(V2, V)
    np.testing.assert_array_equal(F2, F)


def test_polygons_are_split_into_triangles(tmp_path):
    p = tmp_path / "quad.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
    V, F = reebrig.read_mesh(str(p))
    assert V.shape == (4, 3) and F.shape == (2, 3)
    assert set(F.ravel()) == {0, 1, 2, 3}


def test_rig_arrays_have_the_documented_dtypes_and_shapes(rigged, mesh):
    r = rigged
    n, j = len(mesh[0]), len(r.joint_names)
    assert j >= 2
    assert all(isinstance(s, str) for s in r.joint_names)
    assert len(set(r.joint_names)) == j
    assert r.joint_positions.dtype == np.float64 and r.joint_positions.shape == (j, 3)
    assert r.parents.dtype == np.int64 and r.parents.shape == (j,)
    assert r.weights.dtype == np.float32 and r.weights.shape == (n, j)
    assert r.weight_indices.dtype == np.int64 and r.weight_indices.shape == (n, 4)
    assert r.weight_values.dtype == np.float32 and r.weight_values.shape == (n, 4)


def test_parents_form_a_tree_rooted_at_minus_one(rigged):
    parents = rigged.parents
    assert list(parents).count(-1) == 1
    for start in range(len(parents)):
        seen, j = set(), start
        while parents[j] != -1:
            assert j not in seen, "cycle"
            seen.add(j)
            j = parents[j]
            assert 0 <= j < len(parents)


def test_weights_are_the_four_influences_spread_over_the_joints(rigged):
    r = rigged
    w, idx, val = r.weights, r.weight_indices, r.weight_values
    assert (val >= 0).all() and (w >= 0).all()
    np.testing.assert_allclose(val.sum(axis=1), 1.0, atol=1e-5)
    np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-5)
    assert ((idx >= 0) & (idx < w.shape[1])).all()
    dense = np.zeros_like(w)
    for k in range(4):
        np.add.at(dense, (np.arange(len(idx)), idx[:, k]), val[:, k])
    np.testing.assert_array_equal(dense, w)
    assert ((w > 0).sum(axis=1) <= 4).all()


def test_morphology_timings_and_dict(rigged):
    r = rigged
    m = r.morphology
    assert {"class", "template", "head"} <= set(m)
    stages = {"condition", "proxy", "features", "field", "reeb", "simplify", "embed",
              "morphology", "skin"}
    assert set(r.timings) <= stages and "field" in r.timings
    assert all(t >= 0 for t in r.timings.values())
    d = r.to_dict()
    assert [jt["name"] for jt in d["joints"]] == r.joint_names
    assert [(-1 if jt["parent"] is None else jt["parent"]) for jt in d["joints"]] == list(r.parents)
    assert d["morphology"] == m and d["timings"] == r.timings
    assert np.array_equal(np.array(d["weights"]["indices"]), r.weight_indices)
    assert r.path[0] in ("direct", "proxy")
    assert "joints" in repr(r)


def test_options_by_python_value_and_by_cli_text_agree(mesh):
    V, F = mesh
    a = reebrig.rig(V, F, template="none", beta=0.02, root=(0.0, 0.0, 0.0), sigma=0.1)
    b = reebrig.rig(V, F, template="none", beta="0.02", root="0:0:0", sigma="0.1")
    assert a.joint_names == b.joint_names
    np.testing.assert_array_equal(a.joint_positions, b.joint_positions)
    np.testing.assert_array_equal(a.weights, b.weights)


def test_defaults_given_explicitly_change_nothing(mesh, rigged):
    V, F = mesh
    given = {name: d for name, d, _ in reebrig.OPTIONS if d is not None}
    r = reebrig.rig(V, F, **given)
    assert r.joint_names == rigged.joint_names
    np.testing.assert_array_equal(r.joint_positions, rigged.joint_positions)
    np.testing.assert_array_equal(r.weights, rigged.weights)


def test_template_none_keeps_the_generic_skeleton(mesh):
    V, F = mesh
    r = reebrig.rig(V, F, template="none")
    assert r.morphology["template"] == "none"


def test_other_dtypes_are_converted(mesh, rigged):
    V, F = mesh
    r = reebrig.rig(V.astype(np.float32).astype(np.float64), F.astype(np.int32))
    assert len(r.joint_names) == len(rigged.joint_names)
    r2 = reebrig.rig(V.tolist(), F.tolist())
    np.testing.assert_array_equal(r2.weights, rigged.weights)


def test_help_lists_every_option_and_its_default():
    sig = inspect.signature(reebrig.rig)
    for name, default, _ in reebrig.OPTIONS:
        assert sig.parameters[name].default == default
        assert name in reebrig.rig.__doc__
    assert "features" in inspect.signature(reebrig.rig_file).parameters
    for name in ("features", "head", "alpha", "beta", "template", "names", "weights", "proxy", "up"):
        assert name in sig.parameters


def test_an_unknown_option_is_a_type_error_naming_it(mesh):
    V, F = mesh
    with pytest.raises(TypeError, match="'alpah'"):
        reebrig.rig(V, F, alpah=0.1)
    with pytest.raises(TypeError, match="'colour'"):
        reebrig.rig_file("x.obj", colour="red")


@pytest.mark.parametrize(
    "options, message",
    [
        ({"beta": 2}, r"beta: \"2\": use a number in \[0, 1\]"),
        ({"template": "dragon"}, "auto, quadruped, biped, none"),
        ({"alpha": -1.0}, "auto or a number"),
        ({"root": (1, 2)}, "point"),
        ({"features": [0, "x"]}, "features"),
        ({"up": "w"}, "y, z"),
        ({"source": 1, "head": 2}, "source or head"),
        ({"beta": True}, "not a bool"),
    ],
)
def test_a_bad_option_value_is_a_reebrig_error(mesh, options, message):
    V, F = mesh
    with pytest.raises(reebrig.ReebrigError, match=message) as e:
        reebrig.rig(V, F, **options)
    assert isinstance(e.value, ValueError)


def test_bad_meshes_are_reebrig_errors_with_the_librarys_message(mesh):
    V, F = mesh
    bad = F.copy()
    bad[7, 1] = len(V) + 5
    with pytest.raises(reebrig.ReebrigError, match=f"face 7 refers to vertex {len(V) + 5}"):
        reebrig.rig(V, bad)
    bad[7, 1] = -1
    with pytest.raises(reebrig.ReebrigError, match="face 7 refers to vertex -1"):
        reebrig.rig(V, bad)
    nan = V.copy()
    nan[3, 2] = np.nan
    with pytest.raises(reebrig.ReebrigError, match="vertex 3 has a non-finite coordinate"):
        reebrig.rig(nan, F)
    with pytest.raises(reebrig.ReebrigError, match="no usable face"):
        reebrig.rig(V, np.zeros((0, 3), dtype=np.int64))
    with pytest.raises(reebrig.ReebrigError):
        reebrig.rig([], [])
    with pytest.raises(reebrig.ReebrigError, match=r"\(n, 3\)"):
        reebrig.rig(V[:, :2], F)
    with pytest.raises(reebrig.ReebrigError, match="integer"):
        reebrig.rig(V, F.astype(np.float64))


def test_missing_and_unreadable_files(tmp_path):
    missing = tmp_path / "nope.obj"
    for call in (reebrig.read_mesh, reebrig.rig_file):
        with pytest.raises(FileNotFoundError, match="nope.obj"):
            call(missing)
    junk = tmp_path / "junk.obj"
    junk.write_text("v 0 0 0\nv 1 0 0\nf 1 2 9\n")
    with pytest.raises(reebrig.ReebrigError, match="junk.obj") as e:
        reebrig.rig_file(junk)
    assert "out of range" in str(e.value)
    empty = tmp_path / "empty.ply"
    empty.write_bytes(b"")
    with pytest.raises(reebrig.ReebrigError, match="empty"):
        reebrig.read_mesh(empty)
    with pytest.raises(FileNotFoundError):
        reebrig.eval(tmp_path / "a.txt", tmp_path / "b.txt")


def test_random_garbage_never_crashes_the_interpreter():
    rng = np.random.default_rng(5)
    for k in range(30):
        n = int(rng.integers(0, 12))
        V = rng.normal(size=(n, 3))
        F = rng.integers(-2, n + 2, size=(int(rng.integers(0, 10)), 3))
        try:
            reebrig.rig(V, F)
        except reebrig.ReebrigError:
            pass


def test_files_written(tmp_path, rigged):
    r = rigged
    r.write_glb(tmp_path / "a.glb")
    assert (tmp_path / "a.glb").read_bytes()[:4] == b"glTF"
    r.write_bvh(tmp_path / "a.bvh", animation=True)
    text = (tmp_path / "a.bvh").read_text()
    assert text.startswith("HIERARCHY") and "MOTION" in text
    r.write_json(str(tmp_path / "a.json"))
    import json

    d = json.loads((tmp_path / "a.json").read_text())
    assert [j["name"] for j in d["joints"]] == r.joint_names
    np.testing.assert_array_equal(np.array(d["weights"]["weights"], dtype=np.float32), r.weight_values)
    with pytest.raises(reebrig.ReebrigError, match="no_such_dir"):
        r.write_glb(tmp_path / "no_such_dir" / "a.glb")


def test_rig_txt_round_trip_through_eval(tmp_path, rigged, mesh):
    V, F = mesh
    p = tmp_path / "pred.txt"
    rigged.write_rig_txt(p)
    for other in (rigged, p):
        m = reebrig.eval(p, other, mesh=(V, F))
        for k in ("cd_j2j", "cd_j2b", "cd_b2b"):
            assert m[k] == pytest.approx(0, abs=1e-12), k
        assert m["joints_pred"] == m["joints_ref"] == len(rigged.joint_names)
        assert m["skin_precision"] == 1 and m["skin_recall"] == 1
        assert m["skin_l1"] == pytest.approx(0, abs=1e-9)
        assert 0 <= m["bones_inside"] <= 1
    keys = {"cd_j2j", "cd_j2b", "cd_b2b", "joints_pred", "joints_ref", "bones_inside",
            "max_children", "skin_precision", "skin_recall", "skin_l1", "skin_deformation"}
    assert set(m) == keys


def test_eval_of_a_moved_skeleton_measures_the_move(rigged, mesh):
    V, F = mesh
    pos = rigged.joint_positions
    side = float((V.max(axis=0) - V.min(axis=0)).max())
    shift = np.array([0.01 * side, 0, 0])
    moved = (pos + shift, rigged.parents, rigged.joint_names)
    m = reebrig.eval(moved, rigged, mesh=(V, F))
    # Every joint moved by 1 % of the longest side; its nearest joint of the
    # other rig is at most that far.
    assert 0 < m["cd_j2j"] <= 0.01 + 1e-12
    assert m["skin_precision"] is None
    # A parent index beyond the joints is named as such.
    with pytest.raises(reebrig.ReebrigError, match="parent"):
        reebrig.eval((pos, [len(pos)] * len(pos), rigged.joint_names), rigged)


STAGES = ["condition", "proxy", "features", "field", "reeb", "simplify", "embed", "morphology", "skin"]


def test_progress_names_the_stages_in_order_and_changes_nothing(mesh, rigged):
    V, F = mesh
    seen = []
    r = reebrig.rig(V, F, progress=seen.append)
    assert seen[0] == "condition" and seen[-1] == "skin"
    # In order, except that a rerun from the head starts again at a later stage.
    ranks = [STAGES.index(s) for s in seen]
    assert all(b > a or b >= STAGES.index("features") for a, b in zip(ranks, ranks[1:]))
    assert set(STAGES) - {"proxy"} <= set(seen)
    assert r.joint_names == rigged.joint_names
    assert np.array_equal(r.weights, rigged.weights)


def test_an_exception_in_progress_is_raised_after_one_call(tmp_path, mesh):
    V, F = mesh
    calls = []

    def stop(stage):
        calls.append(stage)
        raise KeyboardInterrupt(f"stopped at {stage}")

    with pytest.raises(KeyboardInterrupt, match="stopped at condition"):
        reebrig.rig(V, F, progress=stop)
    assert calls == ["condition"]
    path = tmp_path / "m.obj"
    write_obj(path, V, F)
    with pytest.raises(KeyboardInterrupt):
        reebrig.rig_file(path, progress=stop)
