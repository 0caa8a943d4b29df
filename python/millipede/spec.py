"""A world as plain data: :func:`to_spec` / :func:`from_spec`, scenario files (TOML or JSON)
and pickling of World and Millipede.

A spec is a dict of plain Python values (str, bool, int, float, lists, dicts)::

    {
      "format": 1,
      "world": {...WorldParams fields...},           # missing fields: the defaults
      "height_field": {"heights": [[...], ...],      # optional, (ny, nx) [m]
                       "spacing": 0.01, "origin": [x0, y0]},
      "obstacles": [{"kind": "box", "center": [x, y, z], "half_extents": [hx, hy, hz], "yaw": 0.0},
                    {"kind": "sphere", "center": [...], "radius": r},
                    {"kind": "cylinder", "center": [...], "radius": r, "height": h},
                    {"kind": "mesh", "vertices": [[x, y, z], ...], "triangles": [[i, j, k], ...]},
                    {"kind": "rock", "center": [...], "size": s, "seed": 0},   # meshes.rock, read only
                    {"kind": "obj", "path": "log.obj", "scale": 1.0, "offset": [0, 0, 0]}],  # read only
      "food": [{"position": [x, y], "amount": 1.0}, ...],  # every food ever added, eaten or not
      "millipedes": [{"params": {...MillipedeParams fields...},
                      "position": [x, y], "height": h (optional), "heading": 0.0,
                      "random_legs": false, "brain": true, "pinned": [node, ...],
                      "positions": [[x, y, z], ...] (optional: node positions set after placing),
                      "velocities": [[...], ...] (optional)}],
      "state": "<base64 of World.get_state()>",       # optional: where the world is now
      "run": {"seconds": 20.0, "description": "..."}, # optional: how `millipede run` runs it
    }

What a spec holds: the world as it was built (parameters, terrain, obstacles, all food,
every millipede with its placement) and, only when the world is not what building it gives
(it has stepped, or its nodes were moved), its state blob, so that ``from_spec(to_spec(w))``
steps on bitwise as ``w`` does. ``to_spec(w, state=False)`` leaves the state out: the spec of
the initial world. A world with Python brain modes (Millipede.add_brain_mode) has no spec
(the modes are code): to_spec raises ValueError.

Errors (:class:`ScenarioError`, a :class:`millipede.FileFormatError`, itself a ValueError)
name the file, the key (``millipedes[0].params.segments``), the value (cut to ~200
characters) and what was expected. Types are exact: a number is an int or a float (not a
bool, not a numeric string), an index an int (not 1.0). Limits: a scenario file is a regular
file of at most 256 MiB, nested at most 32 levels (``millipede._checks``); an OBJ file the
same size.
"""

from __future__ import annotations

import base64
import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from millipede._checks import (
    MAX_DEPTH,
    MAX_TEXT_BYTES,
    FileFormatError,
    clip,
    cut,
    decode_text,
    described,
    is_integer,
    is_real,
    nesting_depth_over,
    path_argument,
    read_limited,
)
from millipede._core import Box, Cylinder, Mesh, MillipedeParams, Sphere, World, WorldParams

FORMAT = 1

__all__ = ["ScenarioError", "to_spec", "from_spec", "load_scenario", "save_scenario", "read_spec", "write_spec"]


class ScenarioError(FileFormatError):
    """A scenario or spec that cannot be read (or written so that it reads back): names the
    file (if any), the key and what was expected. A :class:`millipede.FileFormatError`."""


# ---------------------------------------------------------------------------------------
# world -> spec


def _floats(a) -> list:
    return np.asarray(a, dtype=float).tolist()


def _shape_spec(shape) -> dict:
    if isinstance(shape, Box):
        return {
            "kind": "box",
            "center": _floats(shape.center),
            "half_extents": _floats(shape.half_extents),
            "yaw": float(shape.yaw),
        }
    if isinstance(shape, Sphere):
        return {"kind": "sphere", "center": _floats(shape.center), "radius": float(shape.radius)}
    if isinstance(shape, Cylinder):
        return {
            "kind": "cylinder",
            "center": _floats(shape.center),
            "radius": float(shape.radius),
            "height": float(shape.height),
        }
    if isinstance(shape, Mesh):
        return {
            "kind": "mesh",
            "vertices": _floats(shape.vertices),
            "triangles": np.asarray(shape.triangles, dtype=np.int64).tolist(),
        }
    raise ValueError(f"obstacle of unknown type {type(shape).__name__}")


def _config(world: World) -> dict:
    spec: dict[str, Any] = {"format": FORMAT, "world": world.params.to_dict()}
    hf = world.height_field
    if hf is not None:
        spec["height_field"] = {
            "heights": _floats(hf["heights"]),
            "spacing": float(hf["spacing"]),
            "origin": [float(v) for v in hf["origin"]],
        }
    spec["obstacles"] = [_shape_spec(s) for s in world.obstacles]
    spec["food"] = [{"position": [float(v) for v in f.position], "amount": float(f.amount)} for f in world.food_added]
    creatures = []
    for m in world.millipedes:
        if m.user_mode_count:
            raise ValueError(
                f"millipede {m.index} has Python brain modes (add_brain_mode): a spec cannot hold "
                "them; save the world without them and add them after loading"
            )
        pl = m.placement
        c: dict[str, Any] = {"params": m.params.to_dict(), "position": [float(v) for v in pl["position"]]}
        if pl["height"] is not None:
            c["height"] = float(pl["height"])
        c.update(heading=float(pl["heading"]), random_legs=bool(pl["random_legs"]), brain=bool(pl["brain"]))
        pins = [i for i in range(m.segments) if m.is_pinned(i)]
        if pins:
            c["pinned"] = pins
        creatures.append(c)
    spec["millipedes"] = creatures
    return spec


def to_spec(world: World, state: bool | None = None) -> dict:
    """The world as a plain dict (see the module docstring). ``state``: None (default) adds
    the node positions, or the state blob, only if the world differs from what building the
    spec gives (so the spec continues bitwise); True always adds the state blob; False never
    (the spec of the world as built). TypeError for a ``state`` that is not None or a bool."""
    if not isinstance(world, World):
        raise TypeError(f"to_spec: world must be a millipede.World, got {described(world)}")
    if state is not None and not isinstance(state, (bool, np.bool_)):
        raise TypeError(f"to_spec: state must be None, True or False, got {described(state)}")
    state = None if state is None else bool(state)
    spec = _config(world)
    if state is False:
        return spec
    now = world.get_state()
    if state is None:
        if from_spec(spec).get_state() == now:
            return spec
        if world.step_count == 0:
            moved = {
                **spec,
                "millipedes": [
                    dict(c, positions=_floats(m.positions), velocities=_floats(m.velocities))
                    for c, m in zip(spec["millipedes"], world.millipedes)
                ],
            }
            if from_spec(moved).get_state() == now:
                return moved
    spec["state"] = base64.b64encode(now).decode("ascii")
    return spec


# ---------------------------------------------------------------------------------------
# spec -> world, checked


class _Reader:
    """Checks values of a spec, naming the file and the key in errors."""

    def __init__(self, source: str | None):
        self.source = source

    def fail(self, key: str, message: str) -> ScenarioError:
        where = f"{self.source}: " if self.source else ""
        return ScenarioError(f"{where}{key}: {message}")

    def table(self, value, key: str, allowed: set[str], required: tuple[str, ...] = ()) -> dict:
        if not isinstance(value, dict):
            raise self.fail(key or "(top)", f"expected a table (dict), got {described(value)}")
        for k in value:
            if k not in allowed:
                name = cut(k, 60) if not isinstance(k, str) or len(k) > 60 else k
                raise self.fail(
                    f"{key}.{name}" if key else name, f"unknown key (expected one of: {', '.join(sorted(allowed))})"
                )
        for k in required:
            if k not in value:
                raise self.fail(f"{key}.{k}" if key else k, "missing (required)")
        return value

    def number(
        self, value, key: str, minimum: float | None = None, positive: bool = False, maximum: float | None = None
    ) -> float:
        if not is_real(value):
            raise self.fail(key, f"expected a number, got {described(value)}")
        try:
            v = float(value)
        except OverflowError:
            raise self.fail(key, f"expected a finite number, got {cut(value)}") from None
        if not math.isfinite(v):
            raise self.fail(key, f"expected a finite number, got {cut(value)}")
        if positive and v <= 0:
            raise self.fail(key, f"expected a number > 0, got {cut(value)}")
        if minimum is not None and v < minimum:
            raise self.fail(key, f"expected a number >= {minimum:g}, got {cut(value)}")
        if maximum is not None and v > maximum:
            raise self.fail(key, f"expected a number <= {maximum:g}, got {cut(value)}")
        return v

    def integer(self, value, key: str, minimum: int | None = None, maximum: int | None = None) -> int:
        if not is_integer(value):
            raise self.fail(key, f"expected an integer, got {described(value)}")
        if minimum is not None and value < minimum:
            raise self.fail(key, f"expected an integer >= {minimum}, got {cut(value)}")
        if maximum is not None and value > maximum:
            raise self.fail(key, f"expected an integer <= {maximum}, got {cut(value)}")
        return int(value)

    def boolean(self, value, key: str) -> bool:
        if not isinstance(value, (bool, np.bool_)):
            raise self.fail(key, f"expected true or false, got {described(value)}")
        return bool(value)

    def string(self, value, key: str) -> str:
        if not isinstance(value, str):
            raise self.fail(key, f"expected a string, got {described(value)}")
        return value

    def vector(self, value, key: str, length: int) -> list[float]:
        if not isinstance(value, (list, tuple, np.ndarray)) or len(value) != length:
            raise self.fail(key, f"expected a list of {length} numbers, got {described(value)}")
        return [self.number(v, f"{key}[{i}]") for i, v in enumerate(value)]

    def array(self, value, key: str, columns: int, dtype=float) -> np.ndarray:
        """A list of rows of ``columns`` (0: any, the same in every row) numbers, or of
        integers (dtype int64), as a 2-D array; each element of exactly that type (no bool,
        no string, no 1.0 for an integer) and finite."""
        integer = dtype is not float
        what, one = ("integers", "an integer") if integer else ("numbers", "a number")
        ok, fast = (is_integer, {int}) if integer else (is_real, {int, float})
        if isinstance(value, np.ndarray):
            if value.dtype.kind not in ("iu" if integer else "iuf"):
                raise self.fail(key, f"expected {what}, got an array of dtype {value.dtype}")
        else:
            if not isinstance(value, (list, tuple)):
                raise self.fail(key, f"expected a list of rows of {columns or 'n'} {what}, got {described(value)}")
            width = columns or None
            for i, row in enumerate(value):
                if not isinstance(row, (list, tuple)):
                    raise self.fail(f"{key}[{i}]", f"expected a list of {width or 'n'} {what}, got {described(row)}")
                if width is None:
                    width = len(row)
                if len(row) != width:
                    raise self.fail(
                        f"{key}[{i}]",
                        f"expected {width} {what}{'' if columns else ' (as in the first row)'}, got {len(row)}",
                    )
                if not set(map(type, row)) <= fast:
                    for j, x in enumerate(row):
                        if not ok(x):
                            raise self.fail(f"{key}[{i}][{j}]", f"expected {one}, got {described(x)}")
        try:
            a = np.array(value, dtype=np.int64 if integer else float)
        except OverflowError:
            limit = 2**63 if integer else 1.7976931348623157e308
            for i, row in enumerate(value):
                for j, x in enumerate(row):
                    if abs(int(x) if is_integer(x) else 0) >= limit:
                        raise self.fail(
                            f"{key}[{i}][{j}]",
                            f"expected {one} of at most 64 bits"
                            if integer
                            else f"expected a finite number, got {cut(x)}",
                        ) from None
            raise self.fail(key, f"expected {what} within range") from None
        if a.ndim != 2 or (columns and a.shape[1] != columns):
            raise self.fail(key, f"expected a list of rows of {columns or 'n'} {what}, got shape {a.shape}")
        if not integer and not np.all(np.isfinite(a)):
            i, j = np.argwhere(~np.isfinite(a))[0]
            raise self.fail(f"{key}[{i}][{j}]", f"expected a finite number, got {a[i, j]!r}")
        return a

    def params(self, value, key: str, cls):
        defaults = cls().to_dict()
        self.table(value, key, set(defaults))
        kwargs = {}
        for name, v in value.items():
            d = defaults[name]
            k = f"{key}.{name}"
            if isinstance(d, bool):
                kwargs[name] = self.boolean(v, k)
            elif isinstance(d, int):
                kwargs[name] = self.integer(v, k)
            elif isinstance(d, float):
                kwargs[name] = self.number(v, k) if not (isinstance(v, float) and math.isinf(v)) else v
            else:
                kwargs[name] = self.string(v, k)
        try:
            return cls(**kwargs)
        except (ValueError, TypeError) as e:
            raise self.fail(key, clip(str(e))) from None

    def run(self, value) -> dict:
        """The ``run`` table: seconds (a finite number >= 0), description, name (strings)."""
        run = self.table(value, "run", _RUN)
        if "seconds" in run:
            self.number(run["seconds"], "run.seconds", minimum=0.0)
        for k in ("description", "name"):
            if k in run:
                self.string(run[k], f"run.{k}")
        return run


_TOP = {"format", "version", "world", "height_field", "obstacles", "food", "millipedes", "state", "run"}
_SHAPES = {
    "box": ({"kind", "center", "half_extents", "yaw"}, ("center", "half_extents")),
    "sphere": ({"kind", "center", "radius"}, ("center", "radius")),
    "cylinder": ({"kind", "center", "radius", "height"}, ("center", "radius", "height")),
    "mesh": ({"kind", "vertices", "triangles"}, ("vertices", "triangles")),
    "rock": ({"kind", "center", "size", "seed", "roughness", "flatness"}, ("center", "size")),
    "obj": ({"kind", "path", "scale", "offset"}, ("path",)),
}
_CREATURE = {"params", "position", "height", "heading", "random_legs", "brain", "pinned", "positions", "velocities"}
_HEIGHT_FIELD = ({"heights", "spacing", "origin"}, ("heights", "spacing"))
_FOOD = ({"position", "amount"}, ("position",))
_RUN = {"seconds", "description", "name"}

# What every key above means, for the scenario format reference (docs/reference/scenario_format,
# generated from these tables and the params' fields(): a key without an entry here fails the
# docs build and tests/python/test_docs.py). "where.key" -> (type, unit, default, range, meaning);
# a default of "" means required, "-" means absent unless given.
KEY_DOCS: dict[str, tuple[str, str, str, str, str]] = {
    "format": ("int", "", "1", "1", "the format version; a file of another version is refused"),
    "version": ("str", "", "-", "", "the millipede version that wrote the file (informational, not read)"),
    "world": ("table", "", "{}", "", "WorldParams fields (the table below); missing fields take their defaults"),
    "height_field": ("table", "", "-", "", "a height-field ground instead of the plane"),
    "obstacles": ("list of tables", "", "[]", "", "obstacles, each with a kind (the tables below)"),
    "food": ("list of tables", "", "[]", "", "food sources, eaten or not"),
    "millipedes": ("list of tables", "", "[]", "", "the creatures, in order (index 0 first)"),
    "state": (
        "str",
        "",
        "-",
        "base64",
        "World.get_state() of a world that has stepped: the loaded world continues bitwise",
    ),
    "run": ("table", "", "-", "", "how `millipede run` runs the scenario"),
    "height_field.heights": (
        "list of rows of numbers",
        "m",
        "",
        "(ny, nx), finite",
        "heights[j][i] above ground_height at origin + (i, j) spacing; bilinear between, flat beyond the edges",
    ),
    "height_field.spacing": ("number", "m", "", "> 0", "grid spacing in x and y"),
    "height_field.origin": ("[x, y]", "m", "[0, 0]", "", "position of heights[0][0]"),
    "box.kind": ("str", "", "", '"box"', "a box, yawed about z"),
    "box.center": ("[x, y, z]", "m", "", "", "centre of the box"),
    "box.half_extents": ("[hx, hy, hz]", "m", "", "> 0 each", "half its size along its own axes"),
    "box.yaw": ("number", "rad", "0", "", "rotation about z (+ = counterclockwise)"),
    "sphere.kind": ("str", "", "", '"sphere"', "a sphere"),
    "sphere.center": ("[x, y, z]", "m", "", "", "centre"),
    "sphere.radius": ("number", "m", "", "> 0", "radius"),
    "cylinder.kind": ("str", "", "", '"cylinder"', "an upright cylinder (axis along z)"),
    "cylinder.center": ("[x, y, z]", "m", "", "", "centre (half way up)"),
    "cylinder.radius": ("number", "m", "", "> 0", "radius"),
    "cylinder.height": ("number", "m", "", "> 0", "height along z"),
    "mesh.kind": ("str", "", "", '"mesh"', "a closed triangle mesh"),
    "mesh.vertices": ("list of [x, y, z]", "m", "", "finite", "vertex positions"),
    "mesh.triangles": ("list of [i, j, k]", "", "", "vertex indices", "triangles, counterclockwise seen from outside"),
    "rock.kind": ("str", "", "", '"rock"', "a random rock mesh (meshes.rock; read only: saved as a mesh)"),
    "rock.center": ("[x, y, z]", "m", "", "", "centre"),
    "rock.size": ("number", "m", "", "> 0", "radius of the icosphere it is made from"),
    "rock.seed": ("int", "", "0", ">= 0", "seed of its random shape"),
    "rock.roughness": ("number", "", "0.3", "[0, 1)", "how far vertices move in or out, a fraction of size"),
    "rock.flatness": ("number", "", "0.6", "> 0", "squash in z"),
    "obj.kind": ("str", "", "", '"obj"', "a Wavefront .obj file (meshes.load_obj; read only: saved as a mesh)"),
    "obj.path": ("str", "", "", "an existing file", "the file, relative to the scenario's folder"),
    "obj.scale": ("number", "", "1", "> 0", "scale applied to its vertices"),
    "obj.offset": ("[x, y, z]", "m", "[0, 0, 0]", "", "added to its vertices after scaling"),
    "food.position": ("[x, y]", "m", "", "", "where the food lies on the ground"),
    "food.amount": ("number", "", "1", "> 0", "how much there is to eat"),
    "millipedes.params": ("table", "", "{}", "", "MillipedeParams fields (the table below); the rest are defaults"),
    "millipedes.position": ("[x, y]", "m", "[0, 0]", "", "where its head is placed"),
    "millipedes.height": (
        "number",
        "m",
        "-",
        ">= 0",
        "height of its nodes (default: standing on its legs, or resting on the ground without legs)",
    ),
    "millipedes.heading": ("number", "rad", "0", "", "direction it faces (0: +x, + = counterclockwise)"),
    "millipedes.random_legs": ("bool", "", "false", "", "draw every leg's angle and state from the world's seed"),
    "millipedes.brain": ("bool", "", "true", "", "whether its brain senses and steers"),
    "millipedes.pinned": ("list of int", "", "[]", "node indices < segments", "nodes held fixed in space"),
    "millipedes.positions": ("list of [x, y, z]", "m", "-", "segments rows", "node positions set after placing"),
    "millipedes.velocities": ("list of [x, y, z]", "m/s", "-", "segments rows", "node velocities set after placing"),
    "run.seconds": ("number", "s", "20", ">= 0", "simulated seconds `millipede run` runs (--seconds overrides)"),
    "run.description": ("str", "", "-", "", "a line shown by `millipede info` and in the summary"),
    "run.name": ("str", "", "-", "", "a name for the summary (default: the file's stem)"),
}


def _shape(r: _Reader, o, key: str, base: Path | None):
    if not isinstance(o, dict) or "kind" not in o:
        raise r.fail(key, f"expected a table with a kind ({', '.join(_SHAPES)}), got {described(o)}")
    kind = r.string(o["kind"], f"{key}.kind")
    if kind not in _SHAPES:
        raise r.fail(f"{key}.kind", f"expected one of {', '.join(_SHAPES)}, got {cut(kind)}")
    allowed, required = _SHAPES[kind]
    r.table(o, key, allowed, required)
    try:
        if kind == "box":
            return Box(
                center=r.vector(o["center"], f"{key}.center", 3),
                half_extents=r.vector(o["half_extents"], f"{key}.half_extents", 3),
                yaw=r.number(o.get("yaw", 0.0), f"{key}.yaw"),
            )
        if kind == "sphere":
            return Sphere(
                center=r.vector(o["center"], f"{key}.center", 3), radius=r.number(o["radius"], f"{key}.radius")
            )
        if kind == "cylinder":
            return Cylinder(
                center=r.vector(o["center"], f"{key}.center", 3),
                radius=r.number(o["radius"], f"{key}.radius"),
                height=r.number(o["height"], f"{key}.height"),
            )
        if kind == "mesh":
            return Mesh(
                vertices=r.array(o["vertices"], f"{key}.vertices", 3),
                triangles=r.array(o["triangles"], f"{key}.triangles", 3, dtype=np.int64),
            )
        from millipede import meshes

        if kind == "rock":
            rng = np.random.default_rng(r.integer(o.get("seed", 0), f"{key}.seed", 0))
            extra = {}
            if "roughness" in o:
                extra["roughness"] = r.number(o["roughness"], f"{key}.roughness", minimum=0.0, maximum=0.95)
            if "flatness" in o:
                extra["flatness"] = r.number(
                    o["flatness"], f"{key}.flatness", minimum=meshes.ROCK_FLATNESS[0], maximum=meshes.ROCK_FLATNESS[1]
                )
            size = r.number(o["size"], f"{key}.size", minimum=meshes.ROCK_SIZE[0], maximum=meshes.ROCK_SIZE[1])
            return meshes.rock(r.vector(o["center"], f"{key}.center", 3), size, rng, **extra)
        text = r.string(o["path"], f"{key}.path")
        try:
            path = path_argument(text, f"{key}.path")
        except (TypeError, ValueError) as e:
            raise r.fail(f"{key}.path", str(e)) from None
        if base is not None and not path.is_absolute():
            path = base / path
        scale = r.number(o.get("scale", 1.0), f"{key}.scale", positive=True, maximum=1e6)
        offset = r.vector(o.get("offset", [0.0, 0.0, 0.0]), f"{key}.offset", 3)
        try:
            return meshes.load_obj(path, scale=scale, offset=offset)
        except FileNotFoundError:
            raise r.fail(f"{key}.path", f"no such file {cut(str(path))}") from None
        except (FileFormatError, OSError) as e:
            raise r.fail(f"{key}.path", str(e)) from None
    except ScenarioError:
        raise
    except (ValueError, TypeError) as e:
        raise r.fail(key, clip(str(e))) from None


def from_spec(spec: dict, source: str | None = None) -> World:
    """Builds the world a spec describes (:func:`to_spec`); with a ``state`` the world is
    restored to it. ``source`` (a file name) goes into error messages. Raises
    :class:`ScenarioError` naming the key of a bad value (nesting deeper than 32 levels
    too)."""
    r = _Reader(source)
    base = Path(source).parent if source else None
    r.table(spec, "", _TOP)
    deep = nesting_depth_over(spec, MAX_DEPTH)
    if deep is not None:
        raise r.fail(deep, f"nested deeper than {MAX_DEPTH} levels (a spec needs 4)")
    if "format" in spec and r.integer(spec["format"], "format") != FORMAT:
        raise r.fail("format", f"expected {FORMAT}, got {cut(spec['format'])}")
    if "run" in spec:  # first: a bad run table is named even if the world cannot be built
        r.run(spec["run"])
    wp = r.params(spec.get("world", {}), "world", WorldParams)
    world = World(wp)
    if "height_field" in spec:
        hf = r.table(spec["height_field"], "height_field", *_HEIGHT_FIELD)
        heights = r.array(hf["heights"], "height_field.heights", 0)
        try:
            world.set_height_field(
                heights,
                r.number(hf["spacing"], "height_field.spacing", positive=True),
                r.vector(hf.get("origin", [0.0, 0.0]), "height_field.origin", 2),
            )
        except (ValueError, TypeError) as e:
            raise r.fail("height_field", clip(str(e))) from None
    obstacles = spec.get("obstacles", [])
    if not isinstance(obstacles, list):
        raise r.fail("obstacles", f"expected a list of tables, got {described(obstacles)}")
    for i, o in enumerate(obstacles):
        shape = _shape(r, o, f"obstacles[{i}]", base)
        try:
            world.add_obstacle(shape)
        except (ValueError, TypeError) as e:
            raise r.fail(f"obstacles[{i}]", clip(str(e))) from None
    food = spec.get("food", [])
    if not isinstance(food, list):
        raise r.fail("food", f"expected a list of tables, got {described(food)}")
    for i, f in enumerate(food):
        key = f"food[{i}]"
        r.table(f, key, *_FOOD)
        try:
            world.add_food(
                r.vector(f["position"], f"{key}.position", 2),
                r.number(f.get("amount", 1.0), f"{key}.amount", positive=True),
            )
        except ScenarioError:
            raise
        except (ValueError, TypeError) as e:
            raise r.fail(key, clip(str(e))) from None
    creatures = spec.get("millipedes", [])
    if not isinstance(creatures, list):
        raise r.fail("millipedes", f"expected a list of tables, got {described(creatures)}")
    for i, c in enumerate(creatures):
        key = f"millipedes[{i}]"
        r.table(c, key, _CREATURE)
        params = r.params(c.get("params", {}), f"{key}.params", MillipedeParams)
        position = r.vector(c.get("position", [0.0, 0.0]), f"{key}.position", 2)
        if "height" in c:
            position.append(r.number(c["height"], f"{key}.height", minimum=0.0))
        try:
            m = world.add_millipede(
                params,
                position=tuple(position),
                heading=r.number(c.get("heading", 0.0), f"{key}.heading"),
                random_legs=r.boolean(c.get("random_legs", False), f"{key}.random_legs"),
                brain=r.boolean(c.get("brain", True), f"{key}.brain"),
            )
            pins = c.get("pinned", [])
            if not isinstance(pins, list):
                raise r.fail(f"{key}.pinned", f"expected a list of node indices, got {described(pins)}")
            for j, node in enumerate(pins):
                node = r.integer(node, f"{key}.pinned[{j}]", 0)
                if node >= m.segments:
                    raise r.fail(f"{key}.pinned[{j}]", f"expected a node index < {m.segments}, got {node}")
                m.set_pinned(node)
            if "positions" in c:
                m.set_positions(r.array(c["positions"], f"{key}.positions", 3))
            if "velocities" in c:
                m.set_velocities(r.array(c["velocities"], f"{key}.velocities", 3))
        except ScenarioError:
            raise
        except (ValueError, TypeError) as e:
            raise r.fail(key, clip(str(e))) from None
    if "state" in spec:
        try:
            blob = base64.b64decode(r.string(spec["state"], "state"), validate=True)
        except (ValueError, TypeError):
            raise r.fail("state", "expected the base64 text of World.get_state()") from None
        try:
            world.set_state(blob)
        except (ValueError, TypeError) as e:
            raise r.fail("state", clip(str(e))) from None
    return world


# ---------------------------------------------------------------------------------------
# files


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _toml_key(k: str) -> str:
    if not isinstance(k, str):
        raise TypeError(f"cannot write the key {cut(k)} to TOML: keys are strings")
    return k if k.replace("_", "").replace("-", "").isalnum() else json.dumps(k)


def _is_table(v) -> bool:
    return isinstance(v, dict)


def _is_table_array(v) -> bool:
    return isinstance(v, list) and len(v) > 0 and all(isinstance(x, dict) for x in v)


def _toml_table(d: dict, prefix: str, lines: list[str]) -> None:
    for k, v in d.items():
        if v is None or _is_table(v) or _is_table_array(v):
            continue
        lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
    for k, v in d.items():
        name = f"{prefix}.{_toml_key(k)}" if prefix else _toml_key(k)
        if _is_table(v):
            lines += ["", f"[{name}]"]
            _toml_table(v, name, lines)
        elif _is_table_array(v):
            for item in v:
                lines += ["", f"[[{name}]]"]
                _toml_table(item, name, lines)


def dumps_toml(spec: dict) -> str:
    """The spec as TOML text (floats written exactly, as Python's repr)."""
    lines: list[str] = []
    _toml_table(spec, "", lines)
    return "\n".join(lines).lstrip("\n") + "\n"


def _loads_toml(text: str) -> dict:
    try:
        import tomllib  # Python >= 3.11
    except ModuleNotFoundError:  # pragma: no cover
        try:
            import tomli as tomllib
        except ModuleNotFoundError:
            raise ModuleNotFoundError("reading TOML on Python < 3.11 needs tomli: pip install tomli") from None
    return tomllib.loads(text)


def _kind(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix == ".toml":
        return "toml"
    if suffix == ".json":
        return "json"
    raise ScenarioError(f"{path}: expected a .toml or .json file (got the suffix {suffix or 'none'!r})")


def _parse(text: str, kind: str, path) -> Any:
    """The value of a scenario's text, or ScenarioError naming the file (deep nesting too)."""
    try:
        value = json.loads(text) if kind == "json" else _loads_toml(text)
    except RecursionError:
        raise ScenarioError(
            f"{path}: nested deeper than Python can parse (a spec is nested at most {MAX_DEPTH} levels)"
        ) from None
    except ValueError as e:  # JSONDecodeError and tomllib.TOMLDecodeError are ValueErrors; so are 5000-digit ints
        raise ScenarioError(f"{path}: not valid {kind.upper()}: {clip(str(e))}") from None
    deep = nesting_depth_over(value, MAX_DEPTH)
    if deep is not None:
        raise ScenarioError(f"{path}: {deep}: nested deeper than {MAX_DEPTH} levels (a spec needs 4)")
    return value


def read_spec(path) -> dict:
    """Reads a spec from a .toml or .json file, checked only as text (from_spec checks the
    values): a regular file of at most 256 MiB, UTF-8, nested at most 32 levels. Raises
    FileNotFoundError, or ScenarioError naming the file; TypeError or ValueError naming
    ``path`` for a path that is not one."""
    path = path_argument(path, "read_spec: path")
    kind = _kind(path)
    data = read_limited(path, MAX_TEXT_BYTES, "scenario file", error=ScenarioError)
    return _parse(decode_text(data, path, "scenario file", error=ScenarioError), kind, path)


def _dumps(spec: dict, kind: str, path) -> str:
    deep = nesting_depth_over(spec, MAX_DEPTH)
    if deep is not None:
        raise ScenarioError(f"{path}: {deep}: nested deeper than {MAX_DEPTH} levels: not written")
    try:
        return dumps_toml(spec) if kind == "toml" else json.dumps(spec, indent=1) + "\n"
    except (TypeError, ValueError, AttributeError) as e:
        raise ScenarioError(f"{path}: cannot write this spec as {kind.upper()}: {clip(str(e))}") from None


def write_spec(spec: dict, path, check: bool = True) -> Path:
    """Writes a spec to a .toml or .json file (by its suffix); returns the path. With
    ``check`` (default True) the text is first read back and built (:func:`from_spec`) by the
    rules of :func:`load_scenario`: a spec that would not load is refused (ScenarioError
    naming the key) and nothing is written."""
    path = path_argument(path, "write_spec: path")
    kind = _kind(path)
    if not isinstance(spec, dict):
        raise ScenarioError(f"{path}: a spec is a dict, got {described(spec)}: not written")
    text = _dumps(spec, kind, path)
    if check:
        try:
            from_spec(_parse(text, kind, path), source=str(path))
        except ScenarioError as e:
            raise ScenarioError(f"{e} (not written: load_scenario would refuse it)") from None
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as e:
        raise OSError(f"{path}: cannot write the scenario ({e.strerror or e})") from None
    except UnicodeEncodeError as e:  # a lone surrogate in a JSON string
        raise ScenarioError(f"{path}: cannot write this spec as UTF-8 ({clip(str(e))}): not written") from None
    return path


def load_scenario(path) -> World:
    """The world of a scenario file (.toml or .json; see :mod:`millipede.spec`) or of a
    shipped scenario by name (``"forage"``, ``"walk"``, ...: the names ``millipede run``
    takes, :func:`millipede.cli.shipped_scenarios`). Errors name the file, the key and what
    was expected (ScenarioError); FileNotFoundError for a missing file (naming the shipped
    scenarios when ``path`` looks like a name); TypeError or ValueError naming ``path`` for
    a path that is not one."""
    path = path_argument(path, "load_scenario: path")
    if not path.suffix and len(path.parts) == 1 and not path.exists():
        from millipede.cli import shipped_scenarios

        shipped = shipped_scenarios()
        if str(path) not in shipped:
            raise FileNotFoundError(
                f"load_scenario: {str(path)!r} is neither a file nor a shipped scenario "
                f"(shipped: {', '.join(shipped) or 'none'})"
            )
        path = shipped[str(path)]
    return from_spec(read_spec(path), source=str(path))


def scenario_run(path_or_spec) -> dict:
    """The ``run`` table of a scenario (a file or a spec dict): seconds, description; or {}.
    ScenarioError naming the key of a bad one."""
    if isinstance(path_or_spec, (str, os.PathLike)):
        source, spec = str(path_or_spec), read_spec(path_or_spec)
    else:
        source, spec = None, path_or_spec
    r = _Reader(source)
    r.table(spec, "", _TOP)
    return dict(r.run(spec["run"])) if "run" in spec else {}


def save_scenario(world: World, path, state: bool | None = None, run: dict | None = None) -> Path:
    """Writes ``world`` to a scenario file (.toml or .json): ``to_spec(world, state)`` (state:
    None, True or False, as to_spec), with an optional ``run`` table (a dict: ``seconds``, a
    finite number >= 0 [s]; ``description``, ``name``: strings). What it writes is checked as
    :func:`load_scenario` reads it: a run table or a value that would not load is refused
    (ScenarioError naming the key; TypeError for a run that is not a dict) and nothing is
    written. Returns the path."""
    path = path_argument(path, "save_scenario: path")
    if run is not None and not isinstance(run, dict):
        raise TypeError(f"save_scenario: run must be a dict (seconds, description, name) or None, got {described(run)}")
    spec = to_spec(world, state=state)
    if run:
        _Reader(str(path)).run(run)
        spec["run"] = dict(run)
    return write_spec(spec, path)


# ---------------------------------------------------------------------------------------
# pickle and deepcopy: spec + state


def _world_from_spec(spec: dict) -> World:
    return from_spec(spec)


def _world_reduce(self: World):
    return (_world_from_spec, (to_spec(self, state=True),))


def _millipede_of(world: World, index: int):
    return world.millipedes[index]


def _millipede_reduce(self):
    return (_millipede_of, (self.world, self.index))


def install() -> None:
    """Adds to_spec / from_spec and pickling to World and Millipede, and the spec of the world
    to every Recorder made (called once on import of millipede)."""
    if getattr(World, "_spec_installed", False):
        return

    def world_to_spec(self, state=None):
        return to_spec(self, state)

    world_to_spec.__doc__ = to_spec.__doc__
    World.to_spec = world_to_spec
    World.from_spec = staticmethod(from_spec)
    World.__reduce__ = _world_reduce
    World.__reduce_ex__ = lambda self, protocol=2: _world_reduce(self)
    from millipede._core import Millipede, Recorder
    from millipede.recording import _save_recorder

    Millipede.__reduce__ = _millipede_reduce
    Millipede.__reduce_ex__ = lambda self, protocol=2: _millipede_reduce(self)
    Recorder.save = _save_recorder
    add_recorder = World.add_recorder

    def add_recorder_with_spec(self, millipede=0, every=10, seconds=60.0):
        rec = add_recorder(self, millipede, every, seconds)
        try:
            rec.spec = to_spec(self)
        except ValueError:  # Python brain modes: no spec
            rec.spec = None
        return rec

    add_recorder_with_spec.__doc__ = add_recorder.__doc__
    World.add_recorder = add_recorder_with_spec
    World._spec_installed = True
