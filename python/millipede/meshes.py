"""Triangle meshes for obstacles: a box, an icosphere, a random rock, a Wavefront OBJ file,
and a point-inside test (a mesh obstacle is a surface; these say where its solid would be).

All lengths in metres. Every function returns a :class:`millipede.Mesh` (validated: finite
vertices, indices in range, no triangle of zero area) or NumPy arrays.
"""

from __future__ import annotations

import math

import numpy as np

from millipede._checks import (
    MAX_TEXT_BYTES,
    FileFormatError,
    clip,
    decode_text,
    path_argument,
    read_limited,
    real_argument,
)
from millipede._core import Mesh

__all__ = ["box", "icosphere", "rock", "load_obj", "winding_number", "inside"]

ROCK_SIZE = (1e-4, 100.0)  # [m]: the radius a rock may have
ROCK_FLATNESS = (1e-3, 10.0)  # its squash in z


def box(center, half_extents, yaw: float = 0.0) -> Mesh:
    """The surface of a box: centre [m], half extents [m] along its own axes, turned by
    ``yaw`` [rad] about z (the same box as ``Box(center, half_extents, yaw)``): 8 vertices,
    12 triangles wound counter-clockwise seen from outside."""
    c, s = math.cos(yaw), math.sin(yaw)
    v = []
    for k in range(8):
        x, y, z = [(1 if k & bit else -1) * h for bit, h in zip((1, 2, 4), half_extents)]
        v.append((center[0] + c * x - s * y, center[1] + s * x + c * y, center[2] + z))
    t = [
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ]
    return Mesh(vertices=np.array(v, dtype=float), triangles=np.array(t))


def _icosphere(subdivisions: int):
    """Unit icosphere: vertices (n, 3) on the unit sphere, triangles (m, 3) wound outward."""
    g = (1.0 + math.sqrt(5.0)) / 2.0
    v = [
        (-1, g, 0),
        (1, g, 0),
        (-1, -g, 0),
        (1, -g, 0),
        (0, -1, g),
        (0, 1, g),
        (0, -1, -g),
        (0, 1, -g),
        (g, 0, -1),
        (g, 0, 1),
        (-g, 0, -1),
        (-g, 0, 1),
    ]
    verts = [np.array(p, dtype=float) / np.linalg.norm(p) for p in v]
    tris = [
        (0, 11, 5),
        (0, 5, 1),
        (0, 1, 7),
        (0, 7, 10),
        (0, 10, 11),
        (1, 5, 9),
        (5, 11, 4),
        (11, 10, 2),
        (10, 7, 6),
        (7, 1, 8),
        (3, 9, 4),
        (3, 4, 2),
        (3, 2, 6),
        (3, 6, 8),
        (3, 8, 9),
        (4, 9, 5),
        (2, 4, 11),
        (6, 2, 10),
        (8, 6, 7),
        (9, 8, 1),
    ]
    for _ in range(subdivisions):
        mid = {}

        def middle(i, j, mid=mid):
            key = (min(i, j), max(i, j))
            if key not in mid:
                p = verts[i] + verts[j]
                verts.append(p / np.linalg.norm(p))
                mid[key] = len(verts) - 1
            return mid[key]

        new = []
        for a, b, c in tris:
            ab, bc, ca = middle(a, b), middle(b, c), middle(c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        tris = new
    return np.array(verts), np.array(tris)


def icosphere(center, radius: float, subdivisions: int = 2) -> Mesh:
    """A sphere of ``radius`` [m] at ``center`` [m] as a geodesic mesh: 20 * 4**subdivisions
    triangles (default 2: 320, within 1.2% of the sphere's radius)."""
    if not radius > 0:
        raise ValueError(f"icosphere radius must be > 0 (got {radius})")
    v, t = _icosphere(int(subdivisions))
    return Mesh(vertices=np.asarray(center, dtype=float) + radius * v, triangles=t)


def rock(
    center, size: float, rng: np.random.Generator, roughness: float = 0.3, flatness: float = 0.6, subdivisions: int = 1
) -> Mesh:
    """A random rock: an icosphere of radius ``size`` [m] (80 triangles at the default
    subdivisions = 1) whose vertices are moved in or out by up to ``roughness`` of it, and
    squashed in z by ``flatness``; star-shaped about ``center`` [m], so closed and without
    self-intersection, but not convex. Drawn from ``rng``. ``size`` in [1e-4, 100] m,
    ``roughness`` in [0, 0.95], ``flatness`` in [1e-3, 10] (ValueError naming the argument
    outside; TypeError for one that is not a real number)."""
    size = real_argument(size, "rock size", minimum=ROCK_SIZE[0], maximum=ROCK_SIZE[1])
    roughness = real_argument(roughness, "rock roughness", minimum=0.0, maximum=0.95)
    flatness = real_argument(flatness, "rock flatness", minimum=ROCK_FLATNESS[0], maximum=ROCK_FLATNESS[1])
    v, t = _icosphere(int(subdivisions))
    v = v * (size * (1.0 + roughness * rng.uniform(-1.0, 1.0, len(v))))[:, None]
    v[:, 2] *= flatness
    return Mesh(vertices=np.asarray(center, dtype=float) + v, triangles=t)


def load_obj(path, scale: float = 1.0, offset=(0.0, 0.0, 0.0)) -> Mesh:
    """A Wavefront OBJ file's surface (its ``v`` and ``f`` lines; polygons split into fans;
    texture and normal indices ignored), times ``scale`` (default 1) plus ``offset`` [m]
    (default 0). The file must be a regular file of at most 256 MiB of UTF-8 text (a folder,
    /dev/zero or a larger file is refused before it is read). Raises FileNotFoundError, or
    :class:`millipede.FileFormatError` naming the file and the line of a bad vertex or face
    (a face index not among the vertices so far, a vertex without 3 finite numbers), or of
    a mesh that is not valid."""
    path = path_argument(path, "load_obj: path")
    scale = real_argument(scale, "load_obj: scale", positive=True)
    try:
        offset = np.asarray(offset, dtype=float).reshape(3)
    except (TypeError, ValueError):
        raise TypeError(f"load_obj: offset must be 3 real numbers, got {offset!r}"[:300]) from None
    if not np.all(np.isfinite(offset)):
        raise ValueError(f"load_obj: offset must be finite, got {offset.tolist()}")
    text = decode_text(read_limited(path, MAX_TEXT_BYTES, "OBJ file"), path, "OBJ file")
    verts, tris = [], []
    for number, line in enumerate(text.splitlines(), start=1):
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            try:
                v = [float(x) for x in parts[1:4]]
            except ValueError:
                v = []
            if len(v) != 3 or not all(math.isfinite(x) for x in v):
                raise FileFormatError(
                    f"{path}: line {number}: a vertex must have 3 finite numbers, got {clip(line, 120)!r}"
                )
            verts.append(v)
        elif parts[0] == "f":
            idx = []
            for p in parts[1:]:
                try:
                    i = int(p.split("/")[0])
                except ValueError:
                    raise FileFormatError(
                        f"{path}: line {number}: face index {clip(p, 60)!r} is not an integer"
                    ) from None
                i = i - 1 if i > 0 else len(verts) + i  # 1-based, or negative: from the end
                if not 0 <= i < len(verts):
                    raise FileFormatError(
                        f"{path}: line {number}: face index {clip(p, 60)} is not among the {len(verts)} vertices so far"
                    )
                idx.append(i)
            if len(idx) < 3:
                raise FileFormatError(f"{path}: line {number}: a face needs at least 3 vertices, got {len(idx)}")
            tris += [[idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1)]
    vertices = np.asarray(verts, dtype=float).reshape(-1, 3) * scale + offset
    if not np.all(np.isfinite(vertices)):
        raise FileFormatError(f"{path}: a vertex times scale {scale:g} is not finite")
    try:
        return Mesh(vertices=vertices, triangles=np.asarray(tris, dtype=np.int64).reshape(-1, 3))
    except (ValueError, TypeError) as e:
        raise FileFormatError(f"{path}: not a valid mesh: {clip(str(e))}") from None


def winding_number(mesh: Mesh, points) -> np.ndarray:
    """The generalised winding number of a closed mesh about each point (k, 3) [m]: +-1
    inside, 0 outside (Van Oosterom and Strackee's solid angle, summed over triangles)."""
    p = np.atleast_2d(np.asarray(points, dtype=float))
    v = mesh.vertices[mesh.triangles]  # (m, 3, 3)
    a, b, c = (v[None, :, k, :] - p[:, None, :] for k in range(3))
    la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
    det = np.einsum("kmi,kmi->km", a, np.cross(b, c))
    den = (
        la * lb * lc
        + np.einsum("kmi,kmi->km", a, b) * lc
        + np.einsum("kmi,kmi->km", a, c) * lb
        + np.einsum("kmi,kmi->km", b, c) * la
    )
    return np.arctan2(det, den).sum(axis=1) / (2.0 * math.pi)


def inside(mesh: Mesh, points) -> np.ndarray:
    """Whether each point (k, 3) [m] is inside the closed mesh (|winding number| > 1/2)."""
    return np.abs(winding_number(mesh, points)) > 0.5
