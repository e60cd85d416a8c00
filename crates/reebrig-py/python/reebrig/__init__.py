"""reebrig: automatic rigging of 3-D characters, with numpy in and out.

Give it a triangle mesh of an animal, a human, a hand or an octopus; it
computes a harmonic function whose extrema sit at the tips of the limbs, the
Reeb graph of that function, and from it a skeleton inside the shape, skin
weights, and files that animation tools open (skinned glTF GLB, BVH, JSON,
RigNet text). No GPU, no trained network.

    import reebrig
    V, F = reebrig.read_mesh("horse.obj")      # float64 (n, 3), int64 (m, 3)
    r = reebrig.rig(V, F, template="auto")     # or reebrig.rig_file("horse.obj")
    r.joint_names, r.joint_positions, r.parents, r.weights
    r.write_glb("horse.glb")

Every computation runs without the GIL: other Python threads keep running
and several threads rig several meshes at once. ``python -m reebrig.batch``
rigs a whole folder on Ray (see ``reebrig.batch``).

Errors: :class:`ReebrigError` (a ``ValueError``) with the library's message
for bad input; ``TypeError`` for an unknown option; ``FileNotFoundError``
for a missing file.
"""

from __future__ import annotations

import inspect
import os
from typing import Any, Callable, Dict, Optional, Sequence, Tuple, Union

import numpy as np

from . import _reebrig
from ._reebrig import ReebrigError, Rig

__all__ = [
    "OPTIONS",
    "ReebrigError",
    "Rig",
    "eval",
    "read_mesh",
    "rig",
    "rig_file",
    "skin",
]

__version__: str = _reebrig.__version__

#: Every option of :func:`rig` and :func:`rig_file`: ``(name, default, help)``,
#: the CLI's flags (``--spatial-beta`` is ``spatial_beta``); a default of
#: ``None`` means automatic.
OPTIONS: Tuple[Tuple[str, Optional[str], str], ...] = tuple(_reebrig.OPTIONS)
_NAMES = frozenset(name for name, _, _ in OPTIONS)

PathLike = Union[str, "os.PathLike[str]"]


def _number(name: str, x: Any) -> str:
    if isinstance(x, (bool, np.bool_)):
        raise ReebrigError(f"{name}: {x!r}: give a number, not a bool")
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if isinstance(x, (float, np.floating)):
        return repr(float(x))
    raise ReebrigError(f"{name}: {x!r} is not a number")


def _point(name: str, p: Any) -> str:
    coords = list(p)
    if len(coords) != 3:
        raise ReebrigError(f"{name}: {p!r} is not a point (x, y, z)")
    return ":".join(_number(name, c) for c in coords)


def _option_text(name: str, value: Any) -> str:
    """An option's value as the CLI writes it: strings as they are,
    numbers, a point ``(x, y, z)``, a list of vertex ids or of points."""
    if isinstance(value, str):
        return value
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        if name == "features":
            if all(isinstance(x, (list, tuple, np.ndarray)) for x in value):
                return ",".join(_point(name, x) for x in value)
            return ",".join(_number(name, x) for x in value)
        return _point(name, value)
    if name == "root":
        raise ReebrigError(f"{name}: {value!r}: give a point (x, y, z)")
    return _number(name, value)


def _pairs(function: str, options: Dict[str, Any]) -> list:
    pairs = []
    for name, value in options.items():
        if name not in _NAMES:
            raise TypeError(f"{function}() got an unexpected keyword argument '{name}'")
        if value is None:
            continue
        pairs.append((name, _option_text(name, value)))
    return pairs


def read_mesh(path: PathLike) -> Tuple[np.ndarray, np.ndarray]:
    """Reads a mesh file (OBJ, OFF, PLY, STL, glTF, GLB).

    Returns ``(V, F)``: V float64 (n, 3), F int64 (m, 3), in the file's own
    vertex order (polygons split into triangles). Raises
    ``FileNotFoundError`` for a missing file, :class:`ReebrigError` naming
    the file and the place at fault for a file that cannot be read.
    """
    return _reebrig.read_mesh(os.fspath(path))


Progress = Optional[Callable[[str], Any]]


def rig(vertices: Any, faces: Any, *, progress: Progress = None, **options: Any) -> Rig:
    """Rigs a mesh: skeleton, skin weights, morphology.

    ``vertices``: (n, 3) float64 array (other float dtypes are converted);
    ``faces``: (m, 3) integer array of vertex indices. The options are the
    CLI's (``reebrig rig --help``), each a string as on the command line or
    the Python value (a number, a point ``(x, y, z)``, a list of vertex ids
    or of points); ``None`` keeps the default. The weights have one row per
    vertex as given.

    ``progress``: called with each stage's name (``condition``, ``proxy``,
    ``features``, ``field``, ``reeb``, ``simplify``, ``embed``,
    ``morphology``, ``skin``, in that order; ``proxy`` only on the proxy
    path, and a stage may come again when the pipeline reruns from the
    head) as the stage starts, on the calling thread. An exception it
    raises is raised by ``rig`` once the pipeline is done (it is not called
    again after one).
    """
    pairs = _pairs("rig", options)
    return _reebrig.rig(*_mesh_arrays(vertices, faces), pairs, progress)


def _mesh_arrays(vertices: Any, faces: Any) -> Tuple[np.ndarray, np.ndarray]:
    """V as contiguous float64 and F as contiguous int64, what the native
    module takes; faces that are not integers are an error."""
    v = np.ascontiguousarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    if f.dtype.kind not in "iu" and f.size:
        raise ReebrigError(f"faces must be integer vertex indices, got dtype {f.dtype}")
    f = np.ascontiguousarray(f, dtype=np.int64)
    # An empty list has shape (0,): as (0, 3), the library says what is missing.
    v = v.reshape(0, 3) if v.size == 0 else v
    f = f.reshape(0, 3) if f.size == 0 else f
    return v, f


def rig_file(path: PathLike, *, progress: Progress = None, **options: Any) -> Rig:
    """Reads and rigs a mesh file, with the options and ``progress`` of :func:`rig`."""
    pairs = _pairs("rig_file", options)
    return _reebrig.rig_file(os.fspath(path), pairs, progress)


Skeleton = Union[PathLike, Tuple[Any, Sequence[int], Sequence[str]]]


def _rig_arg(x: Any) -> Any:
    if isinstance(x, Rig):
        return x
    if isinstance(x, (str, os.PathLike)):
        return os.fspath(x)
    if isinstance(x, tuple) and len(x) == 3:
        positions, parents, names = x
        return (
            np.ascontiguousarray(positions, dtype=np.float64),
            [int(p) for p in parents],
            [str(n) for n in names],
        )
    return x


def eval(  # noqa: A001 (the CLI's command name)
    pred: Union[Rig, Skeleton],
    ref: Union[Rig, Skeleton],
    mesh: Union[None, PathLike, Tuple[Any, Any]] = None,
) -> Dict[str, Any]:
    """RigNet's measures between a predicted and a reference rig, as
    ``reebrig eval PRED REF --mesh MESH --json -`` prints them.

    ``pred``, ``ref``: a :class:`Rig`, a rig file (RigNet ``.txt``, ``.tgf``,
    reebrig's ``.json``) or a tuple ``(positions, parents, names)``;
    ``mesh``: the mesh both rig (a path or ``(V, F)``): its longest side
    normalises the distances, and it gives ``bones_inside``.

    Keys: ``cd_j2j``, ``cd_j2b``, ``cd_b2b`` (fractions of the longest
    side), ``joints_pred``, ``joints_ref``, ``bones_inside``,
    ``max_children``, ``skin_precision``, ``skin_recall``, ``skin_l1``
    (``None`` when a measure cannot be computed).
    """
    m: Any = mesh
    if isinstance(mesh, (str, os.PathLike)):
        m = os.fspath(mesh)
    elif isinstance(mesh, tuple):
        v, f = mesh
        m = (
            np.ascontiguousarray(v, dtype=np.float64),
            np.ascontiguousarray(f, dtype=np.int64),
        )
    return _reebrig.eval(_rig_arg(pred), _rig_arg(ref), m)


def skin(
    vertices: Any,
    faces: Any,
    skeleton: Skeleton,
    *,
    max_influences: int = 4,
    tip_weights: bool = False,
) -> np.ndarray:
    """Skin weights of a mesh for a given skeleton (the CLI's ``reebrig skin``):
    (n, j) float32, one row per vertex summing to 1, the columns in the
    skeleton's joint order.

    ``skeleton``: a rig file's path (RigNet ``.txt``, ``.tgf``, reebrig's
    ``.json``, a skinned ``.glb``) or a tuple ``(positions, parents, names)``
    (parents -1 at the root). A joint weights the bones from it to its
    children; a tip (no child) gets none unless ``tip_weights``. At most
    ``max_influences`` (1 to 4) joints per vertex. The skeleton must be in
    the mesh's frame and units: a skeleton far outside the mesh or much
    smaller than it raises ``ReebrigError``.
    """
    v, f = _mesh_arrays(vertices, faces)
    if isinstance(skeleton, Rig):
        skeleton = (skeleton.joint_positions, skeleton.parents, skeleton.joint_names)
    return _reebrig.skin(
        v, f, _rig_arg(skeleton), max_influences=int(max_influences), tip_weights=bool(tip_weights)
    )


def _document_options() -> None:
    """Puts the options and their defaults in the signatures and
    docstrings of :func:`rig` and :func:`rig_file` (``help(reebrig.rig)``)."""
    kw = inspect.Parameter.KEYWORD_ONLY
    params = [inspect.Parameter("progress", kw, default=None)]
    params += [inspect.Parameter(name, kw, default=default) for name, default, _ in OPTIONS]
    lines = ["", "Options (the CLI's; default in brackets, none: automatic):", ""]
    for name, default, help_text in OPTIONS:
        lines.append(f"    {name} [{default if default is not None else 'none'}]: {help_text}")
    table = "\n".join(lines)
    for fn, first in ((rig, ["vertices", "faces"]), (rig_file, ["path"])):
        pos = [inspect.Parameter(p, inspect.Parameter.POSITIONAL_OR_KEYWORD) for p in first]
        fn.__signature__ = inspect.Signature(pos + params)  # type: ignore[attr-defined]
        fn.__doc__ = (fn.__doc__ or "") + table + "\n"


_document_options()
