"""Rig every mesh of a folder on Ray Data, locally or on a cluster.

    python -m reebrig.batch INPUT_DIR OUTPUT_DIR [--ray ADDRESS] [--num-cpus N] [--timeout S]

For each mesh file ``NAME.EXT`` of INPUT_DIR (OBJ, OFF, PLY, STL, glTF, GLB,
as ``reebrig batch``), writes ``OUTPUT_DIR/NAME.glb`` and
``OUTPUT_DIR/NAME.json`` (the files of ``reebrig rig NAME.EXT -o NAME.glb
--json NAME.json``), and one report in two single files,
``OUTPUT_DIR/report.csv`` and ``OUTPUT_DIR/report.parquet``: a row per
input file, sorted by file, with the columns ``file``, ``class``,
``joints``, ``seconds`` and ``error`` (empty on success).

A mesh that cannot be read or rigged is a row with its error, never a
failed job; a mesh that takes longer than ``--timeout`` seconds is stopped
(its rigging process is killed) and the rest go on. Each Ray worker rigs in
a child process of its own (restarted after a timeout or a crash), one
mesh at a time on one CPU.

Without ``--ray`` a local Ray is started (``--num-cpus`` CPUs, default all);
with ``--ray ADDRESS`` (``auto``, ``HOST:6379`` or ``ray://HOST:10001``) the
job runs on that cluster, where INPUT_DIR and OUTPUT_DIR must be paths every
node sees (a shared file system); see ``docs/cluster.md``.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import select
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Dict, List, Optional

EXTENSIONS = (".obj", ".off", ".ply", ".stl", ".gltf", ".glb")
COLUMNS = ("file", "class", "joints", "seconds", "error")


def mesh_files(input_dir: Path) -> List[Path]:
    """The mesh files of a folder (by extension, any case), sorted."""
    return sorted(
        p for p in input_dir.iterdir() if p.is_file() and p.suffix.lower() in EXTENSIONS
    )


def rig_one(path: str, output_dir: str) -> Dict[str, Any]:
    """Rigs one mesh with the default options and writes NAME.glb and
    NAME.json: the report row (``error`` empty on success)."""
    import reebrig

    p = Path(path)
    start = time.perf_counter()
    row: Dict[str, Any] = {"file": p.name, "class": None, "joints": None, "error": ""}
    try:
        r = reebrig.rig_file(p)
        out = Path(output_dir)
        r.write_glb(out / f"{p.stem}.glb")
        r.write_json(out / f"{p.stem}.json")
        row["class"] = r.morphology.get("class")
        row["joints"] = len(r.joint_names)
    except Exception as e:  # every failure is a row, the batch goes on
        row["error"] = f"{type(e).__name__}: {e}"
    row["seconds"] = time.perf_counter() - start
    return row


def _serve(output_dir: str) -> None:
    """The rigging child: reads one JSON path per line on stdin, answers
    one JSON row per line. Standard output is kept for the answers only."""
    import reebrig  # noqa: F401 (imported before "ready": not timed)

    answers = os.fdopen(os.dup(sys.stdout.fileno()), "w", buffering=1)
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())
    answers.write("ready\n")
    for line in sys.stdin:
        answers.write(json.dumps(rig_one(json.loads(line), output_dir)) + "\n")


class Rigger:
    """A Ray Data callable: rigs each row's ``path`` in a child process,
    stopped after ``timeout`` seconds (``None``: no limit)."""

    def __init__(self, output_dir: str, timeout: Optional[float]):
        self.output_dir = output_dir
        self.timeout = timeout
        self.child: Optional[subprocess.Popen] = None

    def _start(self) -> subprocess.Popen:
        env = dict(os.environ)
        # One mesh per CPU: Ray gives this worker one CPU.
        env.setdefault("RAYON_NUM_THREADS", "1")
        child = subprocess.Popen(
            [sys.executable, "-m", "reebrig.batch", "--serve", self.output_dir],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            env=env,
        )
        # Its start (Python, numpy, reebrig) is not counted in a mesh's time.
        assert child.stdout is not None
        child.stdout.readline()
        return child

    def _stop(self) -> None:
        if self.child is not None:
            self.child.kill()
            self.child.wait()
            self.child = None

    def __call__(self, row: Dict[str, Any]) -> Dict[str, Any]:
        path = row["path"]
        start = time.perf_counter()
        if self.child is None or self.child.poll() is not None:
            self.child = self._start()
        child = self.child
        assert child.stdin is not None and child.stdout is not None
        failure = {"file": Path(path).name, "class": None, "joints": None}
        try:
            child.stdin.write((json.dumps(path) + "\n").encode())
            child.stdin.flush()
            ready, _, _ = select.select([child.stdout], [], [], self.timeout)
            line = child.stdout.readline() if ready else None
        except OSError:
            line = b""
        if line is None:
            self._stop()
            return {**failure, "seconds": time.perf_counter() - start,
                    "error": f"timed out after {self.timeout:g} s; stopped"}
        if not line:
            code = child.wait()
            self.child = None
            return {**failure, "seconds": time.perf_counter() - start,
                    "error": f"the rigging process died (exit code {code}); this is a bug, please report it"}
        return json.loads(line)

    def __del__(self) -> None:
        self._stop()


def _atomic_write(path: Path, write) -> None:
    """Writes through a temporary file in the same folder, then renames."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def write_reports(rows: List[Dict[str, Any]], output_dir: Path) -> None:
    """report.csv and report.parquet, one row per file, sorted by file."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rows = sorted(rows, key=lambda r: r["file"])

    def csv_out(tmp: str) -> None:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            w = csv.DictWriter(f, fieldnames=COLUMNS, extrasaction="ignore")
            w.writeheader()
            for r in rows:
                w.writerow({k: ("" if r.get(k) is None else r[k]) for k in COLUMNS})

    schema = pa.schema(
        [("file", pa.string()), ("class", pa.string()), ("joints", pa.int64()),
         ("seconds", pa.float64()), ("error", pa.string())]
    )
    table = pa.Table.from_pylist([{k: r.get(k) for k in COLUMNS} for r in rows], schema=schema)
    _atomic_write(output_dir / "report.csv", csv_out)
    _atomic_write(output_dir / "report.parquet", lambda tmp: pq.write_table(table, tmp))


def run(input_dir: Path, output_dir: Path, ray_address: Optional[str] = None,
        num_cpus: Optional[int] = None, timeout: Optional[float] = None) -> List[Dict[str, Any]]:
    """Rigs every mesh of ``input_dir`` on Ray; returns the report rows."""
    import ray

    files = mesh_files(input_dir)
    output_dir.mkdir(parents=True, exist_ok=True)
    if not ray.is_initialized():
        if ray_address:
            ray.init(address=ray_address, log_to_driver=False)
        else:
            ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
    rows: List[Dict[str, Any]] = []
    if files:
        cpus = int(ray.cluster_resources().get("CPU", 1))
        workers = max(1, min(len(files), num_cpus or cpus, cpus))
        ctx = ray.data.DataContext.get_current()
        ctx.enable_progress_bars = False
        ds = ray.data.from_items(
            [{"path": str(p.resolve())} for p in files],
            override_num_blocks=min(len(files), 10_000),
        )
        ds = ds.map(
            Rigger,
            fn_constructor_kwargs={"output_dir": str(output_dir.resolve()), "timeout": timeout},
            compute=ray.data.ActorPoolStrategy(size=workers),
            num_cpus=1,
        )
        rows = ds.take_all()
    write_reports(rows, output_dir)
    return rows


def main(argv: Optional[List[str]] = None) -> int:
    """The command line; exit code 0 when the batch ran (whatever the
    meshes gave), 2 for a bad command line, 3 for a missing INPUT_DIR."""
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--serve"] and len(argv) == 2:
        _serve(argv[1])
        return 0
    ap = argparse.ArgumentParser(
        prog="python -m reebrig.batch",
        description="Rig every mesh of INPUT_DIR on Ray Data: NAME.glb, NAME.json, report.csv, report.parquet.",
    )
    ap.add_argument("input_dir", type=Path, metavar="INPUT_DIR")
    ap.add_argument("output_dir", type=Path, metavar="OUTPUT_DIR")
    ap.add_argument("--ray", metavar="ADDRESS", default=None,
                    help="a Ray cluster (auto, HOST:6379, ray://HOST:10001); default: a local Ray")
    ap.add_argument("--num-cpus", type=int, default=None, metavar="N",
                    help="CPUs of the local Ray, or meshes rigged at once on a cluster (default: all)")
    ap.add_argument("--timeout", type=float, default=600.0, metavar="S",
                    help="stop a mesh after S seconds, the rest go on (default: 600; 0: no limit)")
    ap.add_argument("--quiet", action="store_true", help="no summary line")
    a = ap.parse_args(argv)
    if not a.input_dir.is_dir():
        print(f"error: {a.input_dir}: not a folder", file=sys.stderr)
        return 3
    if a.num_cpus is not None and a.num_cpus < 1:
        ap.error("--num-cpus: use a whole number >= 1")
    timeout = a.timeout if a.timeout and a.timeout > 0 else None
    start = time.perf_counter()
    rows = run(a.input_dir, a.output_dir, a.ray, a.num_cpus, timeout)
    failed = sum(1 for r in rows if r["error"])
    if not a.quiet:
        print(
            f"batch: {len(rows) - failed} rigged, {failed} failed in {time.perf_counter() - start:.1f} s; "
            f"reports in {a.output_dir / 'report.csv'}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
