#!/usr/bin/env python3
"""Times scipy's sparse direct solvers on the reduced harmonic matrices
written by the field benchmark, to compare them with
faer, the solver the crate uses.

    REEBRIG_BENCH_ONESHOT=1 REEBRIG_BENCH_MTX=/tmp/mtx cargo bench --bench field
    python3 scripts/bench_scipy.py /tmp/mtx

Prints, per matrix: spsolve (factor + 1 solve), splu factor, 1 solve and
20 solves (a 20-column right-hand side), in CPU ms, best of `--repeat`
runs. Run with OMP_NUM_THREADS=1 for a one-core comparison.
Matrices above `--max-n` rows are skipped (SuperLU needs > 6 GB at 1M).
"""
import argparse
import glob
import os
import time

import numpy as np
import scipy.io
import scipy.sparse as sp
import scipy.sparse.linalg as spla


def best(f, repeat):
    """Best process CPU time in ms (the machine is shared: CPU time, not
    wall time, is comparable with the Rust benchmark's thread CPU time)."""
    t = float("inf")
    out = None
    for _ in range(repeat):
        t0 = time.process_time()
        out = f()
        t = min(t, time.process_time() - t0)
    return t * 1e3, out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--max-n", type=int, default=300_000)
    a = ap.parse_args()
    files = sorted(glob.glob(os.path.join(a.dir, "field_*.mtx")),
                   key=lambda p: int(p.split("_")[-1].split(".")[0]))
    print("| n | spsolve ms | splu factor ms | 1 solve ms | 20 solves ms | permc |")
    print("|---|---|---|---|---|---|")
    for p in files:
        A = scipy.io.mmread(p).tocsc()  # symmetric: mmread expands both triangles
        n = A.shape[0]
        if n > a.max_n:
            print(f"| {n} | skipped | | | | |")
            continue
        b = np.ones(n)
        B = np.ones((n, 20))
        for permc in ["MMD_AT_PLUS_A", "COLAMD"]:
            t_sp, x = best(lambda: spla.spsolve(A, b, permc_spec=permc), a.repeat)
            r = np.linalg.norm(A @ x - b) / np.linalg.norm(b)
            assert r < 1e-8, r
            t_f, lu = best(lambda: spla.splu(A, permc_spec=permc), a.repeat)
            t_1, _ = best(lambda: lu.solve(b), a.repeat)
            t_20, _ = best(lambda: lu.solve(B), a.repeat)
            print(f"| {n} | {t_sp:.1f} | {t_f:.1f} | {t_1:.1f} | {t_20:.1f} | {permc} |")


if __name__ == "__main__":
    main()
