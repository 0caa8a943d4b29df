"""A live 3D view of a World in a web browser, and playback of a saved recording (viser).

``serve(world)`` starts a web server (viser, the optional extra ``millipede[viewer]``) that
draws every millipede of the world: its body (nodes and links), legs (stance and swing in two
colours), antennas (red while touching), the brain mode in control over its head; the
obstacles (boxes, spheres, cylinders, meshes), the food not eaten yet and the ground (a grid,
or the height field as a surface). A panel shows the simulated time, the real-time factor
reached and each millipede's mode, with controls: pause/resume, speed (the real-time factor
asked for), step (a given number of physics steps, or recording samples) and follow (on by
default: the camera keeps its offset to the first millipede as it walks).

The world is stepped in a background thread paced to real time times ``speed`` (World.step
releases the GIL, so the web server keeps serving); a frame is sent about 30 times a second.
When the simulation cannot keep up, the factor reached is shown, not faked.

With ``recording=...`` nothing is simulated: the frames come from a saved history (a
millipede.Recorder, a path to an .npz with the same-named arrays, or a ``Recording`` object)
and the world only supplies the scene (ground, obstacles, food).

    python -m millipede.viewer --demo --port 8080      # a demo world, no scenario file needed
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import threading
import time as _time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from millipede._core import (
    Box,
    Cylinder,
    Mesh,
    Millipede,
    MillipedeParams,
    Sphere,
    World,
    WorldParams,
    headings_from_positions,
    leg_geometry,
)

__all__ = [
    "BODY_COLOR",
    "Camera",
    "CreatureFrame",
    "Frame",
    "Playback",
    "Viewer",
    "default_camera",
    "demo_world",
    "frame_of_world",
    "main",
    "serve",
]

#: Colour of the body (nodes and links), RGB 0-255. The browser test looks for it.
BODY_COLOR = (214, 96, 20)
HEAD_COLOR = (150, 40, 10)
STANCE_COLOR = (90, 50, 20)
SWING_COLOR = (235, 190, 60)
ANTENNA_COLOR = (60, 60, 60)
TOUCH_COLOR = (230, 20, 20)
FOOD_COLOR = (40, 170, 60)
OBSTACLE_COLOR = (120, 135, 160)
GROUND_COLOR = (205, 200, 185)
TERRAIN_COLOR = (175, 160, 130)

_EXTRA_HINT = "pip install 'millipede[viewer]' (or: pip install viser)"


def _require_viser():
    """Imports viser, or raises ImportError naming the extra that provides it."""
    try:
        import viser  # noqa: PLC0415
    except ImportError as e:
        raise ImportError(f"millipede.viewer needs the optional package viser: {_EXTRA_HINT}") from e
    return viser


# ---------------------------------------------------------------------------------------
# frames: what is drawn at one instant


@dataclass
class CreatureFrame:
    """One millipede at one instant. Positions [m], world frame, z up; index 0 = head."""

    positions: np.ndarray
    """Node positions, (N, 3)."""
    hips: np.ndarray | None
    """Hip of each leg, (N, 2, 3) (column 0 = left), or None for a legless body."""
    feet: np.ndarray | None
    """Foot of each leg, (N, 2, 3), or None."""
    stance: np.ndarray | None
    """Whether each foot is on the ground, (N, 2) bool, or None."""
    antennas: np.ndarray | None
    """Antennas as segments, (2, 2, 3): [left, right] x [base, tip], or None."""
    touch: np.ndarray
    """Whether each antenna touches, (2,) bool."""
    mode: str
    """The brain mode in control ('none' without a brain)."""


@dataclass
class Frame:
    """Everything that moves, at simulated time ``time`` [s]."""

    time: float
    creatures: list[CreatureFrame]
    food: np.ndarray
    """Food not eaten yet: (K, 3) rows (x [m], y [m], amount)."""


def _antennas(head: np.ndarray, heading: float, params: MillipedeParams) -> np.ndarray:
    """The two antenna segments from the head, at +-antenna_angle off its heading (as the
    brain's touch sense places them: horizontal, antenna_length long)."""
    out = np.empty((2, 2, 3))
    for s, sign in enumerate((1.0, -1.0)):
        a = heading + sign * params.antenna_angle
        out[s, 0] = head
        out[s, 1] = head + params.antenna_length * np.array([math.cos(a), math.sin(a), 0.0])
    return out


def _creature_of(m: Millipede) -> CreatureFrame:
    pos = np.array(m.positions)
    if m.has_legs:
        hips, feet = m.leg_geometry()
        stance = np.array(m.leg_stance, dtype=bool)
    else:
        hips = feet = stance = None
    return CreatureFrame(
        positions=pos,
        hips=hips,
        feet=feet,
        stance=stance,
        antennas=_antennas(pos[0], float(m.headings[0]), m.params) if m.has_brain else None,
        touch=np.array(m.antenna_touch, dtype=bool),
        mode=m.brain_mode if m.has_brain else "none",
    )


def _food_of(world: World) -> np.ndarray:
    food = world.food
    if not food:
        return np.zeros((0, 3))
    return np.array([(f.position[0], f.position[1], f.amount) for f in food], dtype=float)


def frame_of_world(world: World) -> Frame:
    """The current state of ``world`` as a Frame (copies)."""
    if not isinstance(world, World):
        raise TypeError(f"world must be a millipede.World, got {type(world).__name__}")
    return Frame(time=world.time, creatures=[_creature_of(m) for m in world.millipedes], food=_food_of(world))


# ---------------------------------------------------------------------------------------
# playback of a saved recording


def _field(source: Any, name: str) -> Any:
    """``source[name]`` or ``source.name`` (called if it is a method), or None if absent."""
    try:
        if hasattr(source, "keys") and name in source.keys():
            return source[name]
    except TypeError:
        pass
    value = getattr(source, name, None)
    if callable(value) and not isinstance(value, np.ndarray):
        value = value()
    return value


def _load_source(path: str | os.PathLike) -> Any:
    p = os.fspath(path)
    if not os.path.exists(p):
        raise FileNotFoundError(f"recording: no such file {p!r}")
    import millipede  # noqa: PLC0415

    rec_type = getattr(millipede, "Recording", None)
    if rec_type is not None and hasattr(rec_type, "load"):
        try:
            return rec_type.load(p)
        except Exception:  # noqa: BLE001 - not one of its files: an .npz of plain arrays is read below
            if not p.endswith(".npz"):
                raise
    if p.endswith(".npz"):
        try:
            return dict(np.load(p, allow_pickle=False))
        except (OSError, ValueError) as e:
            raise ValueError(f"recording {p!r}: not a readable .npz ({e})") from e
    raise ValueError(f"recording {p!r}: expected an .npz file (arrays times, positions, ...)")


class Playback:
    """Frames of a saved recording, by sample.

    ``source``: a millipede.Recorder; an object or mapping (dict, np.load's NpzFile) with
    the same-named arrays; a path to an .npz of them; a list of those, one per millipede,
    sampled at the same times; or an object with such a list as ``tracks`` (a
    ``millipede.Recording``), whose ``events`` (Events or dicts) say when food was eaten.
    A source's ``millipede`` (an int) says which of the world's millipedes it recorded. Arrays read (T samples,
    N sections): ``times`` (T,) [s] and ``positions`` (T, N, 3) [m] (or (T, M, N, 3) for M
    millipedes) are required; ``headings`` (T, N) [rad], ``leg_angles`` (T, N, 2) [rad] and
    ``leg_stance`` (T, N, 2), or ``hips``/``feet`` (T, N, 2, 3) [m], give the legs;
    ``antenna_touch`` (T, 2); the brain mode from ``brain_modes`` (T,) int with
    ``brain_mode_names`` (-1 = none), or ``brain_mode`` (T,) str. ``world`` (optional)
    gives each millipede's parameters and the ground; ``params`` overrides them (one
    MillipedeParams for all, or a list)."""

    def __init__(
        self, source: Any, world: World | None = None, params: MillipedeParams | Sequence[MillipedeParams] | None = None
    ) -> None:
        if isinstance(source, (str, os.PathLike)):
            source = _load_source(source)
        tracks = None if isinstance(source, (list, tuple)) else _field(source, "tracks")
        if isinstance(source, (list, tuple)):
            sources = list(source)
        elif isinstance(tracks, (list, tuple)):  # a Recording: one track per recorded millipede
            sources = list(tracks)
        else:
            sources = [source]
        if not sources:
            raise ValueError("recording: an empty list")
        self.source = source
        self._world = world  # its ground carries the legs of the frames rebuilt from angles
        times = _field(sources[0], "times")
        if times is None:
            raise ValueError(f"recording: {type(sources[0]).__name__} has no 'times' array")
        self.times = np.asarray(times, dtype=float).reshape(-1)
        if self.times.size == 0:
            raise ValueError("recording: no samples (times is empty)")
        if np.any(np.diff(self.times) < 0):
            raise ValueError("recording: times must not decrease")
        self._tracks: list[dict[str, Any]] = []
        for src in sources:
            self._add_tracks(src)
        t = min(len(self.times), *(len(tr["positions"]) for tr in self._tracks))
        self.times = self.times[:t]
        world_params = [m.params for m in world.millipedes] if world is not None else []
        for i, tr in enumerate(self._tracks):
            k = tr["millipede"] if tr["millipede"] is not None else i
            if isinstance(params, MillipedeParams):
                tr["params"] = params
            elif params is not None:
                tr["params"] = list(params)[i]
            elif 0 <= k < len(world_params) and world_params[k].segments == tr["positions"].shape[1]:
                tr["params"] = world_params[k]
            else:
                tr["params"] = MillipedeParams(segments=tr["positions"].shape[1])
            n = tr["positions"].shape[1]
            if tr["params"].legs and tr["leg_angles"] is not None and tr["hips"] is None and tr["params"].segments != n:
                raise ValueError(
                    f"params: millipede {i}'s MillipedeParams has segments = {tr['params'].segments}, "
                    f"its recording {n} sections (leg_geometry needs them equal)"
                )

    def _add_tracks(self, src: Any) -> None:
        pos = _field(src, "positions")
        if pos is None:
            raise ValueError(f"recording: {type(src).__name__} has no 'positions' array")
        pos = np.asarray(pos, dtype=float)
        if pos.ndim == 3:
            per = [pos]
            split = lambda a: [a]  # noqa: E731
        elif pos.ndim == 4:
            per = [pos[:, i] for i in range(pos.shape[1])]
            split = lambda a: [a[:, i] for i in range(a.shape[1])]  # noqa: E731
        else:
            raise ValueError(f"recording: positions must be (T, N, 3) or (T, M, N, 3), got shape {pos.shape}")
        if pos.shape[-1] != 3:
            raise ValueError(f"recording: positions must end in 3 coordinates, got shape {pos.shape}")

        def opt(name: str, dtype: Any) -> list[Any]:
            a = _field(src, name)
            if a is None:
                return [None] * len(per)
            a = np.asarray(a, dtype=dtype)
            return split(a) if pos.ndim == 4 else [a]

        headings, angles, stance = opt("headings", float), opt("leg_angles", float), opt("leg_stance", bool)
        hips, feet, touch = opt("hips", float), opt("feet", float), opt("antenna_touch", bool)
        modes = [None] * len(per)
        codes, names = _field(src, "brain_modes"), _field(src, "brain_mode_names")
        if codes is not None and names is not None:
            names = [str(n) for n in np.asarray(names).reshape(-1)]
            codes = np.asarray(codes).astype(int)
            lookup = np.array(names + ["none"], dtype=object)  # -1 -> the last: 'none'
            modes = [lookup[c] for c in (split(codes) if pos.ndim == 4 else [codes])]
        else:
            m = _field(src, "brain_mode")
            if m is not None:
                m = np.asarray(m).astype(str)
                modes = split(m) if pos.ndim == 4 else [m]
        index = _field(src, "millipede") if pos.ndim == 3 else None
        index = int(index) if isinstance(index, (int, np.integer)) and not isinstance(index, bool) else None
        for i, p in enumerate(per):
            self._tracks.append(
                {
                    "millipede": index if pos.ndim == 3 else i,
                    "positions": p,
                    "headings": headings[i],
                    "leg_angles": angles[i],
                    "leg_stance": stance[i],
                    "hips": hips[i],
                    "feet": feet[i],
                    "antenna_touch": touch[i],
                    "modes": modes[i],
                }
            )

    def __len__(self) -> int:
        return len(self.times)

    @property
    def millipedes(self) -> int:
        """Number of millipedes in the recording."""
        return len(self._tracks)

    def index_at(self, t: float) -> int:
        """The last sample at or before time t [s] (the first if t is earlier)."""
        return max(0, int(np.searchsorted(self.times, t, side="right")) - 1)

    def frame(self, k: int, food: np.ndarray | None = None) -> Frame:
        """Frame of sample k (0 <= k < len(self))."""
        if not 0 <= k < len(self.times):
            raise IndexError(f"sample {k} out of range [0, {len(self.times)})")
        creatures = []
        for tr in self._tracks:
            pos = tr["positions"][k]
            heads = tr["headings"][k] if tr["headings"] is not None else headings_from_positions(pos)
            if tr["hips"] is not None and tr["feet"] is not None:
                hips, feet = tr["hips"][k], tr["feet"][k]
                stance = tr["leg_stance"][k] if tr["leg_stance"] is not None else None
            elif tr["leg_angles"] is not None and tr["params"].legs:
                stance = (
                    tr["leg_stance"][k]
                    if tr["leg_stance"] is not None
                    else np.ones(tr["leg_angles"][k].shape, dtype=bool)
                )
                hips, feet = leg_geometry(tr["params"], pos, heads, tr["leg_angles"][k], stance, world=self._world)
            else:
                hips = feet = stance = None
            mode = str(tr["modes"][k]) if tr["modes"] is not None else ""
            creatures.append(
                CreatureFrame(
                    positions=pos,
                    hips=hips,
                    feet=feet,
                    stance=stance,
                    antennas=_antennas(pos[0], float(heads[0]), tr["params"]) if mode != "none" else None,
                    touch=(tr["antenna_touch"][k] if tr["antenna_touch"] is not None else np.zeros(2, dtype=bool)),
                    mode=mode,
                )
            )
        return Frame(
            time=float(self.times[k]), creatures=creatures, food=food if food is not None else np.zeros((0, 3))
        )


# ---------------------------------------------------------------------------------------
# the camera


@dataclass
class Camera:
    """A perspective camera: position and look_at [m], up direction, vertical fov [rad]
    (three.js conventions, which the browser uses)."""

    position: np.ndarray
    look_at: np.ndarray
    up: np.ndarray
    fov: float

    def project(self, points: np.ndarray, width: int, height: int) -> np.ndarray:
        """Pixel coordinates (x right, y down) of world points (..., 3) in a width x height
        canvas; (..., 2). Points behind the camera come out as NaN."""
        p = np.asarray(points, dtype=float)
        f = self.look_at - self.position
        f = f / np.linalg.norm(f)
        r = np.cross(f, self.up)
        r = r / np.linalg.norm(r)
        u = np.cross(r, f)
        d = p - self.position
        depth = d @ f
        t = math.tan(0.5 * self.fov)
        with np.errstate(divide="ignore", invalid="ignore"):
            x = (d @ r) / (depth * t * (width / height))
            y = (d @ u) / (depth * t)
        out = np.stack([(x + 1.0) * 0.5 * width, (1.0 - y) * 0.5 * height], axis=-1)
        out[depth <= 0] = np.nan
        return out


def default_camera(world: World | None, positions: Sequence[np.ndarray] | None = None) -> Camera:
    """The camera the viewer starts with: from the first millipede's right flank, a little
    behind and above, 1.7 body lengths (at least 15 cm) from a point 0.3 body lengths ahead
    of the middle of the millipedes (so that they sit left of the panel), looking at it; with
    no millipede, at the middle of the obstacles. fov 50 degrees. ``positions``: the
    millipedes' node positions to frame ((N, 3) arrays; default: the world's now)."""
    if positions is None:
        positions = [np.asarray(m.positions) for m in world.millipedes] if world is not None else []
    pts = [np.asarray(p, dtype=float) for p in positions if len(p)]
    if pts:
        allp = np.concatenate(pts)
        c = 0.5 * (allp.min(axis=0) + allp.max(axis=0))
        length = float(np.linalg.norm(allp.max(axis=0) - allp.min(axis=0)))
        heading = float(headings_from_positions(pts[0])[0])
    else:
        c, length, heading = np.zeros(3), 0.2, 0.0
        centres = [np.asarray(getattr(o, "center", np.zeros(3))) for o in (world.obstacles if world else [])]
        if centres:
            c = np.mean(centres, axis=0)
    fwd = np.array([math.cos(heading), math.sin(heading), 0.0])
    right = np.array([math.sin(heading), -math.cos(heading), 0.0])
    off = -0.3 * fwd + 0.9 * right + np.array([0.0, 0.0, 0.8])
    dist = max(0.15, 1.7 * length)
    c = c + 0.3 * max(length, 0.1) * fwd  # the body a little left of centre: the panel is on the right
    return Camera(
        position=c + dist * off / np.linalg.norm(off), look_at=c, up=np.array([0.0, 0.0, 1.0]), fov=math.radians(50.0)
    )


# ---------------------------------------------------------------------------------------
# the scene in viser


def _sphere_mesh(n_lat: int = 8, n_lon: int = 14) -> tuple[np.ndarray, np.ndarray]:
    """A unit UV sphere: vertices (V, 3), triangles (F, 3)."""
    verts = [(0.0, 0.0, 1.0)]
    for i in range(1, n_lat):
        th = math.pi * i / n_lat
        for j in range(n_lon):
            ph = 2 * math.pi * j / n_lon
            verts.append((math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)))
    verts.append((0.0, 0.0, -1.0))
    faces = []
    ring = lambda i, j: 1 + (i - 1) * n_lon + (j % n_lon)  # noqa: E731
    for j in range(n_lon):
        faces.append((0, ring(1, j), ring(1, j + 1)))
    for i in range(1, n_lat - 1):
        for j in range(n_lon):
            a, b, c, d = ring(i, j), ring(i, j + 1), ring(i + 1, j), ring(i + 1, j + 1)
            faces += [(a, c, b), (b, c, d)]
    last = len(verts) - 1
    for j in range(n_lon):
        faces.append((last, ring(n_lat - 1, j + 1), ring(n_lat - 1, j)))
    return np.array(verts, dtype=np.float32), np.array(faces, dtype=np.uint32)


def _linear(rgb: Sequence[int]) -> np.ndarray:
    """An sRGB colour (0-255) as the linear values viser's batched meshes expect (it hands
    per-instance colours to three.js as linear), so that they show as given."""
    c = np.asarray(rgb, dtype=float) / 255.0
    lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return np.round(255.0 * lin).astype(np.uint8)


def _yaw_wxyz(yaw: float) -> tuple[float, float, float, float]:
    return (math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw))


def _scene_extent(world: World, frame: Frame) -> tuple[np.ndarray, np.ndarray]:
    pts = [c.positions[:, :2] for c in frame.creatures]
    for o in world.obstacles:
        if isinstance(o, Mesh):
            pts.append(np.asarray(o.vertices)[:, :2])
        else:
            pts.append(np.asarray(o.center)[None, :2])
    if len(frame.food):
        pts.append(frame.food[:, :2])
    if not pts:
        return np.array([-0.5, -0.5]), np.array([0.5, 0.5])
    allp = np.concatenate(pts)
    lo, hi = allp.min(axis=0) - 0.3, allp.max(axis=0) + 0.3
    return lo, hi


class _Scene:
    """The viser scene nodes of a world and the frames drawn into them."""

    def __init__(self, server: Any, world: World | None, first: Frame, params: list[MillipedeParams]) -> None:
        self.server = server
        scene = server.scene
        scene.set_up_direction("+z")
        # No environment map (its prefiltering tripled the first draw in software WebGL, 25 s
        # against 8 s on a loaded machine); a hemisphere light fills the shaded sides instead.
        scene.configure_environment_map(None)
        scene.add_light_hemisphere("/light/sky", sky_color=(255, 255, 255), ground_color=(120, 110, 100), intensity=2.0)
        self.params = params
        if world is not None:
            self._add_ground(world, first)
            self._add_obstacles(world)
        self._sphere = _sphere_mesh()
        self.nodes, self.links, self.legs, self.antennas, self.labels = [], [], [], [], []
        for i, c in enumerate(first.creatures):
            p = params[i]
            n = len(c.positions)
            colors = np.tile(_linear(BODY_COLOR), (n, 1))
            colors[0] = _linear(HEAD_COLOR)
            self.nodes.append(
                scene.add_batched_meshes_simple(
                    f"/millipede{i}/nodes",
                    self._sphere[0],
                    self._sphere[1],
                    batched_wxyzs=np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
                    batched_positions=c.positions.astype(np.float32),
                    batched_scales=np.full(n, 0.5 * p.body_width, dtype=np.float32),
                    batched_colors=colors,
                    lod="off",
                    cast_shadow=False,
                )
            )
            self.links.append(
                scene.add_line_segments(
                    f"/millipede{i}/links", self._link_points(c), BODY_COLOR, thickness=0.6 * p.body_width
                )
            )
            if c.hips is not None:
                pts, cols = self._leg_points(c)
                self.legs.append(
                    scene.add_line_segments(f"/millipede{i}/legs", pts, cols, thickness=max(4 * p.leg_radius, 0.0012))
                )
            else:
                self.legs.append(None)
            if c.antennas is not None:
                self.antennas.append(
                    scene.add_line_segments(
                        f"/millipede{i}/antennas",
                        c.antennas,
                        self._antenna_colors(c),
                        thickness=max(3 * p.antenna_radius, 0.0008),
                    )
                )
            else:
                self.antennas.append(None)
            self.labels.append(
                scene.add_label(
                    f"/millipede{i}/mode", self._label_text(i, c), position=tuple(c.positions[0] + [0, 0, 0.02])
                )
            )
        self.food = None
        self._food_key: bytes | None = None
        self._update_food(first.food, world.params.ground_height if world is not None else 0.0)

    # -- static parts
    def _add_ground(self, world: World, first: Frame) -> None:
        scene = self.server.scene
        g0 = world.params.ground_height
        lo, hi = _scene_extent(world, first)
        if not world.params.ground:
            return
        field = getattr(world, "height_field", None)  # where a World tells its terrain's extent
        if isinstance(field, dict):
            h = np.asarray(field["heights"])
            f0 = np.asarray(field["origin"], dtype=float)
            f1 = f0 + float(field["spacing"]) * (np.array(h.shape[::-1]) - 1)
            lo, hi = np.minimum(lo, f0), np.maximum(hi, f1)
        nx = int(np.clip((hi[0] - lo[0]) / 0.01, 2, 160)) + 1
        ny = int(np.clip((hi[1] - lo[1]) / 0.01, 2, 160)) + 1
        xs, ys = np.linspace(lo[0], hi[0], nx), np.linspace(lo[1], hi[1], ny)
        z = np.array([[world.ground_height_at(float(x), float(y)) for x in xs] for y in ys])
        if np.ptp(z) > 1e-9:
            X, Y = np.meshgrid(xs, ys)
            verts = np.stack([X.ravel(), Y.ravel(), z.ravel() - 1e-4], axis=1).astype(np.float32)
            idx = np.arange(nx * ny).reshape(ny, nx)
            a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
            faces = np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)]).astype(np.uint32)
            scene.add_mesh_simple(
                "/ground/terrain",
                verts,
                faces,
                color=TERRAIN_COLOR,
                side="double",
                flat_shading=True,
                cast_shadow=False,
            )
        size = float(max(hi - lo))
        centre = 0.5 * (lo + hi)
        # a plane without end (under the terrain, if any), its grid fading with the distance
        scene.add_grid(
            "/ground/grid",
            infinite_grid=True,
            cell_size=0.01,
            section_size=0.1,
            position=(
                float(centre[0]),
                float(centre[1]),
                float(min(g0, z.min()) - (2e-4 if np.ptp(z) > 1e-9 else 0.0)),
            ),
            plane_color=GROUND_COLOR,
            plane_opacity=1.0,
            fade_distance=max(3.0, 4.0 * size),
            shadow_opacity=0.0,
        )

    def _add_obstacles(self, world: World) -> None:
        scene = self.server.scene
        for k, o in enumerate(world.obstacles):
            name = f"/obstacles/{k}"
            if isinstance(o, Box):
                scene.add_box(
                    name,
                    color=OBSTACLE_COLOR,
                    dimensions=tuple(2.0 * np.asarray(o.half_extents)),
                    wxyz=_yaw_wxyz(o.yaw),
                    position=tuple(o.center),
                )
            elif isinstance(o, Sphere):
                scene.add_icosphere(name, radius=o.radius, color=OBSTACLE_COLOR, position=tuple(o.center))
            elif isinstance(o, Cylinder):
                scene.add_cylinder(
                    name, radius=o.radius, height=o.height, color=OBSTACLE_COLOR, position=tuple(o.center)
                )
            elif isinstance(o, Mesh):
                scene.add_mesh_simple(
                    name,
                    np.asarray(o.vertices, dtype=np.float32),
                    np.asarray(o.triangles, dtype=np.uint32),
                    color=OBSTACLE_COLOR,
                    side="double",
                    flat_shading=True,
                )

    # -- moving parts
    @staticmethod
    def _link_points(c: CreatureFrame) -> np.ndarray:
        p = c.positions
        if len(p) < 2:
            return np.zeros((1, 2, 3), dtype=np.float32)
        return np.stack([p[:-1], p[1:]], axis=1).astype(np.float32)

    @staticmethod
    def _leg_points(c: CreatureFrame) -> tuple[np.ndarray, np.ndarray]:
        pts = np.stack([c.hips.reshape(-1, 3), c.feet.reshape(-1, 3)], axis=1).astype(np.float32)
        st = c.stance.reshape(-1) if c.stance is not None else np.ones(len(pts), dtype=bool)
        cols = np.where(st[:, None], np.array(STANCE_COLOR), np.array(SWING_COLOR)).astype(np.uint8)
        return pts, np.repeat(cols[:, None, :], 2, axis=1)

    @staticmethod
    def _antenna_colors(c: CreatureFrame) -> np.ndarray:
        cols = np.where(
            np.asarray(c.touch, dtype=bool)[:, None], np.array(TOUCH_COLOR), np.array(ANTENNA_COLOR)
        ).astype(np.uint8)
        return np.repeat(cols[:, None, :], 2, axis=1)

    @staticmethod
    def _label_text(i: int, c: CreatureFrame) -> str:
        return f"#{i} {c.mode}" if c.mode else f"#{i}"

    def _update_food(self, food: np.ndarray, ground: float) -> None:
        key = food.tobytes()
        if key == self._food_key:
            return
        self._food_key = key
        if self.food is not None:
            self.food.remove()
            self.food = None
        if len(food):
            pts = np.column_stack([food[:, 0], food[:, 1], np.full(len(food), ground + 0.005)]).astype(np.float32)
            n = len(pts)
            self.food = self.server.scene.add_batched_meshes_simple(
                "/food",
                self._sphere[0],
                self._sphere[1],
                batched_wxyzs=np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
                batched_positions=pts,
                batched_scales=np.full(n, 0.005, dtype=np.float32),
                batched_colors=_linear(FOOD_COLOR),
                lod="off",
            )

    def draw(self, frame: Frame, ground: float) -> None:
        with self.server.atomic():
            for i, c in enumerate(frame.creatures[: len(self.nodes)]):
                self.nodes[i].batched_positions = c.positions.astype(np.float32)
                self.links[i].points = self._link_points(c)
                if self.legs[i] is not None and c.hips is not None:
                    pts, cols = self._leg_points(c)
                    self.legs[i].points = pts
                    self.legs[i].colors = cols
                if self.antennas[i] is not None and c.antennas is not None:
                    self.antennas[i].points = c.antennas.astype(np.float32)
                    self.antennas[i].colors = self._antenna_colors(c)
                self.labels[i].position = tuple(c.positions[0] + [0.0, 0.0, 0.02])
                text = self._label_text(i, c)
                if self.labels[i].text != text:
                    self.labels[i].text = text
            self._update_food(frame.food, ground)


# ---------------------------------------------------------------------------------------
# the viewer: a server, its panel and the thread that steps and draws


def _check_port(port: Any) -> int:
    if isinstance(port, bool) or not isinstance(port, (int, np.integer)):
        raise TypeError(f"port must be an int, got {type(port).__name__}")
    if not 0 <= int(port) <= 65535:
        raise ValueError(f"port must be in [0, 65535] (0: any free port), got {port}")
    return int(port)


def _check_speed(speed: Any) -> float:
    if isinstance(speed, bool) or not isinstance(speed, (int, float, np.floating, np.integer)):
        raise TypeError(f"speed must be a number (the real-time factor), got {type(speed).__name__}")
    if not (math.isfinite(speed) and speed > 0):
        raise ValueError(f"speed must be a finite real-time factor > 0, got {speed}")
    return float(speed)


def _world_of_recording(rec: Any) -> World | None:
    w = getattr(rec, "world", None)
    if isinstance(w, World):
        return w
    spec = _field(rec, "spec")
    import millipede  # noqa: PLC0415

    from_spec = getattr(millipede, "from_spec", None) or getattr(World, "from_spec", None)
    if spec is not None and from_spec is not None:
        try:
            if isinstance(spec, np.ndarray):
                spec = spec.item()
            if isinstance(spec, (bytes, str)):
                import json  # noqa: PLC0415

                spec = json.loads(spec)
            return from_spec(spec)
        except Exception:  # noqa: BLE001 - the scene is optional in playback
            return None
    return None


class Viewer:
    """A running viewer (see ``serve``). ``url`` is where a browser finds it; ``stop()``
    ends it. While it runs, step the world only through it (``step``), from one thread."""

    def __init__(
        self,
        world: World | None,
        recording: Any = None,
        *,
        port: int = 8080,
        host: str = "127.0.0.1",
        speed: float = 1.0,
        paused: bool = False,
        fps: float = 30.0,
        camera: Camera | None = None,
    ) -> None:
        if world is not None and not isinstance(world, World):
            raise TypeError(f"world must be a millipede.World, got {type(world).__name__}")
        port = _check_port(port)
        if not isinstance(host, str) or not host:
            raise TypeError(f"host must be a non-empty str, got {host!r}")
        speed = _check_speed(speed)
        if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
            raise ValueError(f"fps must be a finite number > 0, got {fps!r}")
        self.playback: Playback | None = None
        if recording is not None:
            if isinstance(recording, Playback):
                self.playback = recording
            else:
                src = _load_source(recording) if isinstance(recording, (str, os.PathLike)) else recording
                if world is None:
                    first = src[0] if isinstance(src, (list, tuple)) and src else src
                    world = _world_of_recording(first)
                self.playback = Playback(src, world=world)
        elif world is None:
            raise ValueError("serve: give a world, or a recording to play back")
        viser = _require_viser()

        self.world = world
        self._speed = speed
        self._paused = bool(paused)
        self._lock = threading.Lock()
        self._requests: list[tuple[int, threading.Event]] = []
        self._stop = threading.Event()
        self._error = ""
        self._frame_period = 1.0 / float(fps)
        self._ground = world.params.ground_height if world is not None else 0.0
        self._food_all = self._food_list() if self.playback is not None else None

        if camera is not None and not isinstance(camera, Camera):
            raise TypeError(f"camera must be a millipede.viewer.Camera, got {type(camera).__name__}")
        if camera is None:
            camera = (
                default_camera(world)
                if self.playback is None
                else default_camera(world, [c.positions for c in self.playback.frame(0).creatures])
            )
        self.camera = camera
        self.server = viser.ViserServer(host=host, port=port, label="millipede", verbose=False)
        try:
            self._start(world)
        except BaseException:
            self.server.stop()
            raise

    def _start(self, world: World | None) -> None:
        """The panel, the scene and the stepping thread (the server is up)."""
        self.server.gui.configure_theme(show_share_button=False, control_width="medium")
        cam = self.server.initial_camera
        cam.up = tuple(self.camera.up)
        cam.position = tuple(self.camera.position)
        cam.look_at = tuple(self.camera.look_at)
        cam.fov = self.camera.fov
        cam.near = 0.002
        cam.far = 50.0

        if self.playback is not None:
            self._play_t = float(self.playback.times[0])
            self._index = 0
            first = self.playback.frame(0, self._playback_food(self._play_t))
            params = [tr["params"] for tr in self.playback._tracks]
        else:
            first = frame_of_world(world)
            params = [m.params for m in world.millipedes]
        self.frame = first
        self._build_gui()  # before the scene: a browser shows the panel, not viser's settings, sooner
        self._scene = _Scene(self.server, world, first, params)
        self._centroid = self._centroid_of(first)
        self._look_offset = self.camera.look_at - (self._centroid if self._centroid is not None else 0.0)
        self._orbit0 = np.asarray(self.camera.position, dtype=float) - np.asarray(self.camera.look_at, dtype=float)
        self._initial_target = np.asarray(self.camera.look_at, dtype=float).copy()
        self._initial_sent_at = _time.perf_counter()
        self._recent_targets: list[tuple[float, np.ndarray]] = []
        self._client_follow: dict[int, dict[str, Any]] = {}
        self._rtf_window: list[tuple[float, float]] = []
        self._thread = threading.Thread(target=self._run, name="millipede-viewer", daemon=True)
        self._thread.start()

    # -- public
    @property
    def port(self) -> int:
        """The port served (the one asked for, or the next free one; any free one for 0)."""
        return int(self.server.get_port())

    @property
    def url(self) -> str:
        """The address to open in a browser."""
        host = self.server.get_host()
        if host in ("0.0.0.0", "::", ""):
            host = "127.0.0.1"
        return f"http://{host}:{self.port}/"

    @property
    def paused(self) -> bool:
        """Whether time stands still."""
        return self._paused

    @property
    def speed(self) -> float:
        """The real-time factor asked for (simulated seconds per wall-clock second), > 0."""
        return self._speed

    @speed.setter
    def speed(self, value: float) -> None:
        self._speed = _check_speed(value)
        if self._speed_slider.max < self._speed:
            self._speed_slider.max = self._speed
        self._speed_slider.value = self._speed

    @property
    def time(self) -> float:
        """Simulated time of the frame shown [s]."""
        return self.frame.time

    @property
    def error(self) -> str:
        """The error that paused the simulation ('' if none)."""
        return self._error

    def pause(self) -> None:
        """Stops time (the world is not stepped, the playback stands)."""
        self._set_paused(True)

    def resume(self) -> None:
        """Lets time run again at ``speed``."""
        self._set_paused(False)

    def step(self, n: int = 1, wait: bool = True, timeout: float = 60.0) -> None:
        """Advances n physics steps (a live world) or n samples (a playback), paused or not;
        with ``wait`` returns when they are done and drawn."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise TypeError(f"n must be an int, got {type(n).__name__}")
        if n < 1:
            raise ValueError(f"n must be >= 1, got {n}")
        if self._stop.is_set():
            raise RuntimeError("the viewer is stopped")
        done = threading.Event()
        with self._lock:
            self._requests.append((int(n), done))
        if wait and not done.wait(timeout):
            raise TimeoutError(f"the viewer did not do {n} steps within {timeout} s")

    def stop(self) -> None:
        """Stops the stepping thread and the web server."""
        if self._stop.is_set():
            return
        self._stop.set()
        self._thread.join(timeout=10.0)
        self.server.stop()

    def wait(self) -> None:
        """Blocks until stopped (Ctrl+C stops it)."""
        try:
            while self._thread.is_alive():
                self._thread.join(timeout=0.5)
        except KeyboardInterrupt:
            pass
        finally:
            self.stop()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.stop()

    # -- the panel
    def _build_gui(self) -> None:
        gui = self.server.gui
        # the simulated time, read-only (a playback has its Time slider instead)
        self._time_text = (
            gui.add_text("Time [s]", initial_value=self._time_value(), disabled=True) if self.playback is None else None
        )
        self._mode_text = gui.add_text(
            "Brain mode",
            initial_value=self._mode_value(),
            disabled=True,
            hint="the brain mode in control of each millipede (#0, #1, ...)",
        )
        self._status = gui.add_markdown(self._status_text(0.0))
        self._pause_button = gui.add_button("Resume" if self._paused else "Pause")
        self._pause_button.on_click(lambda _: self._set_paused(not self._paused))
        self._speed_slider = gui.add_slider(
            "Speed (x real time)", min=0.1, max=max(10.0, self._speed), step=0.1, initial_value=self._speed
        )

        @self._speed_slider.on_update
        def _(event: Any) -> None:
            if event.client is not None:
                self._speed = max(float(self._speed_slider.value), 1e-3)

        live = self.playback is None
        self._step_count = gui.add_number(
            "Steps per click" if live else "Samples per click", initial_value=1, min=1, max=100000, step=1
        )
        step_button = gui.add_button("Step")
        step_button.on_click(lambda _: self.step(int(self._step_count.value), wait=False))
        self._follow = gui.add_checkbox("Follow the millipede", initial_value=True)
        if not live:
            t = self.playback.times
            span = float(t[-1] - t[0])
            self._time_slider = gui.add_slider(
                "Time [s]",
                min=float(t[0]),
                max=float(t[0]) + max(span, 1e-6),
                step=max(span / 1000.0, 1e-6),
                initial_value=float(t[0]),
            )

            @self._time_slider.on_update
            def _(event: Any) -> None:
                if event.client is not None:
                    with self._lock:
                        self._play_t = float(self._time_slider.value)

            self._loop = gui.add_checkbox("Loop", initial_value=True)

    def _set_paused(self, paused: bool) -> None:
        self._paused = bool(paused)
        self._pause_button.label = "Resume" if self._paused else "Pause"

    def _time_value(self) -> str:
        return f"{self.frame.time:.3f}"

    def _mode_value(self) -> str:
        cs = self.frame.creatures
        if not cs:
            return "no millipede"
        return ", ".join((f"#{i} " if len(cs) > 1 else "") + (c.mode or "not recorded") for i, c in enumerate(cs))

    def _status_text(self, rtf: float) -> str:
        f = self.frame
        src = "recording" if self.playback is not None else "live"
        state = "paused" if self._paused else f"{rtf:.2f}x real time reached"
        lines = [f"**t = {f.time:.3f} s** ({src}; speed {self._speed:.2f}x asked, {state})", ""]
        for i, c in enumerate(f.creatures):
            touch = "/".join("touch" if t else "-" for t in np.asarray(c.touch, dtype=bool))
            lines.append(f"- millipede {i}: **{c.mode or 'mode not recorded'}**, antennas L/R {touch}")
        if not f.creatures:
            lines.append("- no millipede")
        lines.append(f"- food left: {len(f.food)}")
        if self._error:
            lines += ["", f"**stopped by an error:** {self._error}"]
        return "\n".join(lines)

    # -- frames
    @staticmethod
    def _centroid_of(frame: Frame) -> np.ndarray | None:
        if not frame.creatures:
            return None
        return frame.creatures[0].positions.mean(axis=0)

    def _food_list(self) -> list[Any]:
        if self.world is None:
            return []
        added = getattr(self.world, "food_added", None)
        return list(added) if added is not None else list(self.world.food)

    def _playback_food(self, t: float) -> np.ndarray:
        events = None
        if self.playback is not None:
            src = self.playback.source
            events = _field(src, "events") if not isinstance(src, (list, tuple)) else None
        if events is None or isinstance(events, np.ndarray):
            events = self.world.events if self.world is not None else []

        def get(e: Any, key: str) -> Any:  # an Event, or a dict of one (a Recording's events)
            return e.get(key) if isinstance(e, dict) else getattr(e, key, None)

        eaten = {get(e, "food") for e in events if get(e, "kind") == "ate" and (get(e, "time") or 0.0) <= t}
        rows = [(f.position[0], f.position[1], f.amount) for f in (self._food_all or []) if f.id not in eaten]
        return np.array(rows, dtype=float).reshape(-1, 3)

    def _draw(self, frame: Frame) -> None:
        self.frame = frame
        self._scene.draw(frame, self._ground)
        self._centroid = self._centroid_of(frame)

    def follow_target(self) -> np.ndarray | None:
        """The point [m] a following camera looks at now: the first millipede's centroid plus
        the offset the initial camera had to it (None without a millipede)."""
        c = self._centroid
        return None if c is None else c + self._look_offset

    def _follow_cameras(self) -> None:
        """Keeps every browser's camera (and the initial one, which new browsers and "Reset
        View" take) looking at ``follow_target()``, from wherever the browser is orbited to.

        A browser's first camera reports can predate the camera it was sent (it reports its
        own default one first): its orbit is taken as the user's only once it reported a
        look-at the viewer sent (``confirmed``); until then it is sent the initial orbit."""
        target = self.follow_target()
        if target is None or not self._follow.value:
            return
        now = _time.perf_counter()
        self._recent_targets.append((now, target))
        while len(self._recent_targets) > 2 and now - self._recent_targets[0][0] > 5.0:
            self._recent_targets.pop(0)
        if (np.linalg.norm(target - self._initial_target) > 1e-3 and now - self._initial_sent_at > 0.2) or (
            np.any(target != self._initial_target) and now - self._initial_sent_at > 1.0
        ):
            ic = self.server.initial_camera
            ic.position = tuple(target + self._orbit0)
            ic.look_at = tuple(target)
            self._initial_target, self._initial_sent_at = target.copy(), now
        clients = self.server.get_clients()
        for cid in [k for k in self._client_follow if k not in clients]:
            del self._client_follow[cid]
        for cid, client in clients.items():
            st = self._client_follow.setdefault(cid, {"confirmed": False, "sent_at": -1e9})
            try:
                cam = client.camera
                look, pos = np.array(cam.look_at), np.array(cam.position)
                if not st["confirmed"]:
                    st["confirmed"] = (
                        any(np.linalg.norm(look - t) < 1e-4 for _, t in self._recent_targets)
                        and np.linalg.norm(pos - look - self._orbit0) < 1e-4
                    )
                if st["confirmed"]:
                    if np.linalg.norm(look - target) > 1e-5:
                        # set absolutely: a browser reports its camera late, so a shift added
                        # to what it reported would drift
                        with client.atomic():
                            cam.position = target + (pos - look)  # moves look_at by as much
                            cam.look_at = target
                elif now - st["sent_at"] > 0.5 or np.linalg.norm(look - target) > 1e-5:
                    if now - st["sent_at"] > 0.1:
                        with client.atomic():
                            cam.position = target + self._orbit0
                            cam.look_at = target
                        st["sent_at"] = now
            except (AssertionError, ValueError):  # no camera reported yet, or a degenerate one
                pass

    # -- the thread
    def _run(self) -> None:
        last = _time.perf_counter()
        last_status = 0.0
        budget = 0.0
        step_cost = 5e-5
        while not self._stop.is_set():
            t0 = _time.perf_counter()
            wall = t0 - last
            last = t0
            with self._lock:
                requests, self._requests = self._requests, []
            try:
                if self.playback is not None:
                    changed = self._advance_playback(wall, requests)
                else:
                    changed, budget, step_cost = self._advance_world(wall, requests, budget, step_cost)
                if changed:
                    self._draw(
                        self.playback.frame(self._index, self._playback_food(self.playback.times[self._index]))
                        if self.playback is not None
                        else frame_of_world(self.world)
                    )
            except Exception as e:  # noqa: BLE001 - shown in the panel; the server keeps serving
                self._error = f"{type(e).__name__}: {e}"
                self._set_paused(True)
            finally:
                for _, done in requests:
                    done.set()
            try:
                self._follow_cameras()
            except Exception:  # noqa: BLE001 - a client going away mid-update; the next frame retries
                pass
            now = _time.perf_counter()
            self._rtf_window.append((now, self.frame.time))
            while len(self._rtf_window) > 2 and now - self._rtf_window[0][0] > 1.0:
                self._rtf_window.pop(0)
            if now - last_status > 0.2:
                (w0, s0), (w1, s1) = self._rtf_window[0], self._rtf_window[-1]
                rtf = (s1 - s0) / (w1 - w0) if w1 > w0 else 0.0
                text = self._status_text(rtf)
                if text != self._status.content:
                    self._status.content = text
                for handle, value in ((self._time_text, self._time_value()), (self._mode_text, self._mode_value())):
                    if handle is not None and handle.value != value:
                        handle.value = value
                if self.playback is not None and self._time_slider.value != self.frame.time:
                    self._time_slider.value = float(self.frame.time)
                last_status = now
            self._stop.wait(max(0.0, self._frame_period - (_time.perf_counter() - t0)))

    def _advance_world(
        self, wall: float, requests: list[tuple[int, threading.Event]], budget: float, step_cost: float
    ) -> tuple[bool, float, float]:
        world = self.world
        before = world.step_count
        for n, _ in requests:
            world.step(n)
        if self._paused:
            return world.step_count != before, 0.0, step_cost
        dt = world.params.dt
        budget += wall * self._speed
        n = int(budget / dt)
        max_steps = max(1, int(0.7 * self._frame_period / step_cost))
        n = min(n, max_steps)
        if n > 0:
            t = _time.perf_counter()
            world.step(n)
            step_cost = 0.8 * step_cost + 0.2 * max((_time.perf_counter() - t) / n, 1e-7)
            budget -= n * dt
        budget = min(budget, max_steps * dt)  # a simulation that cannot keep up runs slower, shown
        return world.step_count != before, budget, step_cost

    def _advance_playback(self, wall: float, requests: list[tuple[int, threading.Event]]) -> bool:
        pb = self.playback
        before = self._index
        with self._lock:
            if requests:
                k = min(self._index + sum(n for n, _ in requests), len(pb) - 1)
                self._play_t = float(pb.times[k])
            elif not self._paused:
                self._play_t += wall * self._speed
                if self._play_t > pb.times[-1]:
                    if self._loop.value and len(pb) > 1:
                        self._play_t = float(pb.times[0])
                    else:
                        self._play_t = float(pb.times[-1])
                        self._set_paused(True)
            self._index = pb.index_at(self._play_t)
        return self._index != before


def serve(
    world: World | None,
    port: int = 8080,
    host: str = "127.0.0.1",
    recording: Any = None,
    block: bool = True,
    speed: float = 1.0,
    *,
    paused: bool = False,
    camera: Camera | None = None,
) -> Viewer:
    """Serves a live 3D view of ``world`` to a web browser (viser: ``pip install
    'millipede[viewer]'``) at http://host:port/ and steps the world in a background thread,
    paced to ``speed`` times real time (a real-time factor > 0; default 1.0).

    ``recording``: play back a saved history instead of simulating: a millipede.Recorder,
    a path to an .npz (or what ``millipede.Recording.load`` reads), or an object or
    mapping with the arrays ``times`` (T,) [s], ``positions`` (T, N, 3) [m] and optionally
    ``headings``, ``leg_angles``, ``leg_stance``, ``antenna_touch``, ``brain_modes`` with
    ``brain_mode_names`` (see Playback). The world (it may be None if the recording carries
    one) then only gives the ground, obstacles and food. ``port`` 0 takes any free port;
    if ``port`` is taken, the next free one is used (``Viewer.url`` says which). ``host``
    default 127.0.0.1 (this machine only; "0.0.0.0" serves the network). ``paused``
    (default False) starts with time stopped. ``camera``: the initial view (a Camera; default
    ``default_camera(world)``); a browser can orbit (drag), pan (right-drag) and zoom (wheel).

    ``block`` (default True): serve until Ctrl+C, then stop and return the stopped Viewer;
    False: return the running Viewer at once (``.url``, ``.stop()``, ``.pause()``,
    ``.resume()``, ``.step(n)``, ``.speed``). ImportError naming the extra if viser is
    missing; TypeError/ValueError naming the argument for bad ones."""
    viewer = Viewer(world, recording, port=port, host=host, speed=speed, paused=paused, camera=camera)
    if block:
        print(f"millipede viewer: {viewer.url} (Ctrl+C to stop)", flush=True)
        viewer.wait()
    return viewer


# ---------------------------------------------------------------------------------------
# a demo world and the command line


def demo_world(millipede: bool = True, seed: int = 0) -> World:
    """A small world to look at: a millipede with a brain at the origin heading +x (if
    ``millipede``), a wall-like box ahead of it, a box, a sphere, a cylinder and a rock mesh
    to its left, and three pieces of food; seed ``seed``."""
    from millipede import meshes  # noqa: PLC0415

    world = World(WorldParams(seed=seed))
    world.add_obstacle(Box(center=(0.24, 0.0, 0.015), half_extents=(0.015, 0.06, 0.015), yaw=0.3))
    world.add_obstacle(Box(center=(0.05, 0.13, 0.012), half_extents=(0.025, 0.015, 0.012), yaw=-0.5))
    world.add_obstacle(Sphere(center=(-0.06, 0.17, 0.01), radius=0.02))
    world.add_obstacle(Cylinder(center=(0.11, 0.23, 0.02), radius=0.015, height=0.04))
    world.add_obstacle(meshes.rock((-0.14, 0.24, 0.006), 0.025, np.random.default_rng(seed)))
    for xy in ((0.35, 0.15), (0.0, 0.32), (-0.25, 0.1)):
        world.add_food(xy)
    if millipede:
        world.add_millipede(MillipedeParams(), position=(0.0, 0.0), heading=0.0)
    return world


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m millipede.viewer",
        description="Serve a live 3D view of a world (or play back a recording) to a web browser. "
        "Needs the extra: pip install 'millipede[viewer]'.",
    )
    p.add_argument("scenario", nargs="?", help="a scenario file (TOML/JSON) to load (needs millipede.load_scenario)")
    p.add_argument("--demo", action="store_true", help="view a small demo world (a millipede, obstacles, food)")
    p.add_argument("--no-millipede", action="store_true", help="with --demo: leave the millipede out")
    p.add_argument("--recording", metavar="PATH", help="play back this recording (.npz) instead of simulating")
    p.add_argument("--port", type=int, default=8080, help="port to serve on (default 8080; 0: any free port)")
    p.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to serve on (default 127.0.0.1: this machine; 0.0.0.0: the network)",
    )
    p.add_argument("--speed", type=float, default=1.0, help="real-time factor to run at (default 1.0)")
    p.add_argument("--paused", action="store_true", help="start with time stopped")
    p.add_argument("--seed", type=int, default=0, help="seed of the demo world (default 0)")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Command line of the viewer: ``python -m millipede.viewer --demo --port 8080``."""
    p = _parser()
    args = p.parse_args(argv)
    world = None
    if args.scenario is not None:
        import millipede  # noqa: PLC0415

        load = getattr(millipede, "load_scenario", None)
        if load is None:
            p.error("scenario files need millipede.load_scenario, which this version does not have; use --demo")
        try:
            world = load(args.scenario)
        except (OSError, ValueError, TypeError) as e:
            p.error(f"scenario: {e}")
    elif args.demo:
        world = demo_world(millipede=not args.no_millipede, seed=args.seed)
    elif args.recording is None:
        p.error("give a scenario, --demo or --recording PATH")
    try:
        serve(
            world,
            port=args.port,
            host=args.host,
            recording=args.recording,
            speed=args.speed,
            paused=args.paused,
            block=True,
        )
    except ImportError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except (OSError, ValueError, TypeError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
