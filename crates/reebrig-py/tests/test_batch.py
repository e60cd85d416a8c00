"""`python -m reebrig.batch` on a local Ray: a row per file, failures as
rows, a mesh over the time limit stopped while the rest go on, the files
of the CLI."""

import csv
import os
import subprocess
import sys

import pytest

import reebrig
from reebrig import batch
from rigjson import read_untimed
from shapes import star, write_obj

pa = pytest.importorskip("pyarrow")  # installed with ray[data] by ci.sh
import pyarrow.parquet as pq  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_batch_of_shared_meshes_and_a_broken_file(small_shared_meshes, tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    for m in small_shared_meshes:
        os.symlink(m, src / m.name)
    (src / "broken.obj").write_text("v 0 0 0\nf 1 2 3\n")
    (src / "notes.txt").write_text("not a mesh")
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "reebrig.batch", str(src), str(out), "--num-cpus", "2"],
        capture_output=True, text=True, timeout=900,
    )
    assert proc.returncode == 0, proc.stderr
    rows = read_csv(out / "report.csv")
    names = sorted([m.name for m in small_shared_meshes] + ["broken.obj"])
    assert [r["file"] for r in rows] == names
    assert list(rows[0]) == ["file", "class", "joints", "seconds", "error"]
    table = pq.read_table(out / "report.parquet").to_pylist()
    assert [r["file"] for r in table] == names
    for r, t in zip(rows, table):
        assert r["error"] == t["error"]
        assert float(r["seconds"]) == pytest.approx(t["seconds"])
        if r["file"] == "broken.obj":
            assert "broken.obj" in r["error"] and r["joints"] == "" and t["joints"] is None
            assert not (out / "broken.glb").exists()
            continue
        assert r["error"] == "", r
        assert int(r["joints"]) == t["joints"] >= 2
        stem = r["file"].rsplit(".", 1)[0]
        assert (out / f"{stem}.glb").read_bytes()[:4] == b"glTF"
        # The batch's JSON is the one rig_file gives (one thread or two).
        mine = tmp_path / f"{stem}.json"
        got = reebrig.rig_file(src / r["file"])
        got.write_json(mine)
        assert read_untimed(out / f"{stem}.json") == read_untimed(mine), stem
        assert r["class"] == got.morphology["class"]


def test_a_mesh_over_the_time_limit_is_stopped_and_the_rest_go_on(tmp_path):
    ray = pytest.importorskip("ray")
    src = tmp_path / "in"
    src.mkdir()
    write_obj(src / "a_small.obj", *star(n_lat=12, n_lon=24))
    write_obj(src / "b_huge.obj", *star(n_lat=400, n_lon=800))
    write_obj(src / "c_small.obj", *star(n_lat=14, n_lon=28, limbs=4))
    out = tmp_path / "out"
    try:
        rows = batch.run(src, out, num_cpus=1, timeout=2.0)
    finally:
        ray.shutdown()
    by_file = {r["file"]: r for r in rows}
    assert by_file["b_huge.obj"]["error"].startswith("timed out after 2 s")
    for f in ("a_small.obj", "c_small.obj"):
        assert by_file[f]["error"] == "" and by_file[f]["joints"] >= 2, by_file[f]
    assert [r["file"] for r in read_csv(out / "report.csv")] == sorted(by_file)


def test_the_command_line_refuses_a_missing_folder(tmp_path):
    assert batch.main([str(tmp_path / "nope"), str(tmp_path / "out")]) == 3
    with pytest.raises(SystemExit) as e:
        batch.main([str(tmp_path), str(tmp_path / "out"), "--num-cpus", "x"])
    assert e.value.code == 2
