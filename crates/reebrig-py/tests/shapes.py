"""Procedural test meshes (numpy only): closed, genus 0, with limbs."""

import numpy as np


def sphere_grid(n_lat: int, n_lon: int):
    """A UV sphere: unit directions (n, 3) and triangles (m, 3), closed."""
    verts = [[0.0, 1.0, 0.0]]
    for i in range(1, n_lat):
        t = np.pi * i / n_lat
        for j in range(n_lon):
            p = 2 * np.pi * j / n_lon
            verts.append([np.sin(t) * np.cos(p), np.cos(t), np.sin(t) * np.sin(p)])
    verts.append([0.0, -1.0, 0.0])
    faces = []
    ring = lambda i, j: 1 + (i - 1) * n_lon + (j % n_lon)
    for j in range(n_lon):
        faces.append([0, ring(1, j + 1), ring(1, j)])
    for i in range(1, n_lat - 1):
        for j in range(n_lon):
            a, b = ring(i, j), ring(i, j + 1)
            c, d = ring(i + 1, j), ring(i + 1, j + 1)
            faces += [[a, b, d], [a, d, c]]
    last = len(verts) - 1
    for j in range(n_lon):
        faces.append([last, ring(n_lat - 1, j), ring(n_lat - 1, j + 1)])
    return np.array(verts), np.array(faces, dtype=np.int64)


def star(n_lat: int = 24, n_lon: int = 48, limbs: int = 4):
    """A sphere with `limbs` long bumps (a starfish): vertices float64
    (n, 3), faces int64 (m, 3). The limbs point along evenly spread
    directions in the x-z plane."""
    d, f = sphere_grid(n_lat, n_lon)
    r = np.full(len(d), 0.6)
    for k in range(limbs):
        a = 2 * np.pi * k / limbs
        axis = np.array([np.cos(a), 0.15, np.sin(a)])
        axis /= np.linalg.norm(axis)
        r += 1.4 * np.clip(d @ axis, 0, None) ** 6
    return d * r[:, None], f


def write_obj(path, vertices, faces) -> None:
    """An OBJ file of the mesh (1-based faces), every coordinate exact."""
    with open(path, "w") as out:
        for v in vertices:
            out.write("v %r %r %r\n" % tuple(float(x) for x in v))
        for t in faces:
            out.write("f %d %d %d\n" % tuple(int(i) + 1 for i in t))
