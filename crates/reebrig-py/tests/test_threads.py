"""The GIL is released while a mesh is rigged: another Python thread
keeps running, and two threads rig two meshes at the same time."""

import threading

import numpy as np

import reebrig
from shapes import star


def _big():
    # Large enough that a rig takes a good fraction of a second.
    return star(n_lat=90, n_lon=180)


def test_another_python_thread_runs_while_a_mesh_is_rigged():
    V, F = _big()
    ticks = []
    done = threading.Event()

    def counter():
        while not done.is_set():
            ticks.append(1)
            done.wait(0.001)

    t = threading.Thread(target=counter)
    t.start()
    try:
        before = len(ticks)
        reebrig.rig(V, F)
        during = len(ticks) - before
    finally:
        done.set()
        t.join()
    # With the GIL held for the whole rig, the counter could not tick at
    # all between the two reads (the call is one bytecode of this thread).
    assert during >= 10, during


def test_two_threads_rig_two_meshes_at_once():
    meshes = [_big(), star(n_lat=80, n_lon=160, limbs=3)]
    results = [None, None]
    barrier = threading.Barrier(2)

    def work(k):
        barrier.wait()
        V, F = meshes[k]
        results[k] = reebrig.rig(V, F)

    reebrig._reebrig.concurrency(reset=True)
    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    running, peak = reebrig._reebrig.concurrency()
    assert running == 0
    # Both rigs were inside the library, without the GIL, at one moment.
    assert peak == 2, peak
    # And each thread's result is the one a lone call gives.
    for k in range(2):
        alone = reebrig.rig(*meshes[k])
        assert results[k].joint_names == alone.joint_names
        np.testing.assert_array_equal(results[k].weights, alone.weights)


def test_progress_from_a_worker_thread_while_the_main_thread_polls():
    # What the Blender extension does: rig on a thread, read its stage from
    # the main thread meanwhile.
    V, F = _big()
    stage = ["starting"]
    seen, polled = [], []
    out = {}

    def progress(s):
        stage[0] = s
        seen.append((threading.get_ident(), s))

    t = threading.Thread(target=lambda: out.setdefault("rig", reebrig.rig(V, F, progress=progress)))
    t.start()
    while t.is_alive():
        polled.append(stage[0])
        t.join(0.005)
    assert {ident for ident, _ in seen} == {t.ident}
    assert [s for _, s in seen][-1] == "skin" and len(polled) >= 10
    assert set(polled) - {"starting"} <= {s for _, s in seen}
    assert out["rig"].joint_names == reebrig.rig(V, F).joint_names
