"""One recording: what the C++ :class:`millipede.Recorder` sampled, for one millipede or every
one, with the world's spec and its events, saved to and loaded from ``.npz`` (or ``.h5`` with
h5py installed).

    >>> rec = world.add_recorder(0, every=10, seconds=20.0)
    >>> world.run(20.0)
    >>> rec.save("run.npz")                      # the recorder, the world's spec, the events
    >>> r = mp.Recording.load("run.npz")
    >>> r.times, r.positions, r.brain_modes      # millipede 0's channels
    >>> r.tracks[1].leg_stance                   # another millipede's
    >>> mp.from_spec(r.spec)                     # the world as the recording began

:func:`record` steps a world with one recorder per millipede (and a progress bar if asked)
and returns the Recording.

The spec in a recording is the world when its recorder was made (:func:`millipede.spec.
to_spec`, with the state blob if the world had stepped), so ``from_spec(r.spec)`` stepped for
``r.duration`` gives the recorded run again, bitwise.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from millipede._checks import (
    MAX_DEPTH,
    MAX_RECORDING_BYTES,
    MAX_TEXT_BYTES,
    FileFormatError,
    clip,
    cut,
    described,
    int_argument,
    is_integer,
    is_real,
    nesting_depth_over,
    path_argument,
)

ENERGY_NAMES = ("kinetic", "spring", "gravity", "ground", "legs")

# per-millipede channels: name -> (dtype, trailing shape as a function of N)
_CHANNELS = {
    "times": (np.float64, lambda n: ()),
    "positions": (np.float64, lambda n: (n, 3)),
    "velocities": (np.float64, lambda n: (n, 3)),
    "headings": (np.float64, lambda n: (n,)),
    "leg_angles": (np.float64, lambda n: (n, 2)),
    "leg_stance": (np.bool_, lambda n: (n, 2)),
    "collisions": (np.int64, lambda n: (n, 2)),
    "brain_modes": (np.int32, lambda n: ()),
    "antenna_touch": (np.bool_, lambda n: (2,)),
    "energies": (np.float64, lambda n: (5,)),
}


ENERGY_FIELDS = ENERGY_NAMES  # the columns of an energies array [J]: millipede.Energy's fields but total


@dataclass(repr=False)
class Track:
    """One millipede's sampled history. T samples, N sections.

    times (T,) [s]; positions, velocities (T, N, 3) [m], [m/s]; headings (T, N) [rad];
    leg_angles (T, N, 2) [rad] (0 = left, 1 = right, + = forward); leg_stance (T, N, 2) bool;
    collisions (T, N, 2) cumulative leg-leg contact onsets; brain_modes (T,) int (-1 = none,
    else an index into brain_mode_names); antenna_touch (T, 2) bool [left, right]; energies
    (T, 5) [J] (kinetic, spring, gravity, ground, legs); segment_length [m]; millipede: its
    index in the world; every: the sampling interval [steps].
    """

    millipede: int
    every: int
    segment_length: float
    brain_mode_names: list
    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    headings: np.ndarray
    leg_angles: np.ndarray
    leg_stance: np.ndarray
    collisions: np.ndarray
    brain_modes: np.ndarray
    antenna_touch: np.ndarray
    energies: np.ndarray

    @property
    def samples(self) -> int:
        return int(self.times.size)

    @property
    def segments(self) -> int:
        return int(self.positions.shape[1])

    @property
    def modes(self) -> np.ndarray:
        """The brain mode at each sample as names, (T,) str ("none" before the first control tick)."""
        names = np.array(["none", *self.brain_mode_names], dtype=object)
        return names[self.brain_modes + 1]

    @property
    def energy(self) -> dict[str, np.ndarray]:
        """The energies by name [J], each (T,): kinetic, spring, gravity, ground, legs (the
        columns of ``energies``, the fields of :class:`millipede.Energy`) and their total."""
        d = {k: self.energies[:, i] for i, k in enumerate(ENERGY_FIELDS)}
        d["total"] = self.energies.sum(axis=1) if self.energies.size else np.zeros(0)
        return d

    def __repr__(self) -> str:
        t = self.times
        span = f", t {t[0]:g}..{t[-1]:g} s" if t.size else ""
        return f"<Track millipede {self.millipede}: {self.samples} samples x {self.segments} nodes{span}, every {self.every} steps>"

    def mode_fractions(self) -> dict[str, float]:
        """Fraction of the samples in each brain mode that occurs (after the first control tick)."""
        modes = self.modes[self.brain_modes >= 0]
        if modes.size == 0:
            return {}
        names, counts = np.unique(modes, return_counts=True)
        return {str(k): float(c) / modes.size for k, c in zip(names, counts)}


@dataclass(repr=False)
class Recording:
    """What a run recorded: one :class:`Track` per recorded millipede, the events (dicts with
    time [s], kind, millipede, food, position (x, y) [m]) in the recorded time, the world's
    spec when the recording began and ``meta`` (dt [s], version). Attribute access falls
    through to ``tracks[0]``: ``rec.positions`` is the first millipede's."""

    tracks: list
    events: list = field(default_factory=list)
    spec: dict | None = None
    meta: dict = field(default_factory=dict)

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") or name in ("tracks", "events", "spec", "meta"):
            raise AttributeError(name)
        tracks = self.__dict__.get("tracks") or []
        if tracks and hasattr(tracks[0], name):
            return getattr(tracks[0], name)
        raise AttributeError(f"Recording has no attribute {name!r}")

    def __repr__(self) -> str:
        t = self.tracks[0].times if self.tracks else np.zeros(0)
        span = f", t {t[0]:g}..{t[-1]:g} s" if t.size else ""
        n = self.tracks[0].segments if self.tracks else 0
        eaten = len(self.eaten())
        return (
            f"<Recording: {len(self.tracks)} millipede(s), {t.size} samples x {n} nodes{span}, "
            f"{len(self.events)} events ({eaten} ate){', spec' if self.spec else ''}>"
        )

    def _repr_html_(self) -> str:
        import html

        rows = "".join(
            f"<tr><td>{tr.millipede}</td><td>{tr.samples}</td><td>{tr.segments}</td>"
            f"<td>{tr.every}</td><td>{html.escape(', '.join(f'{k} {v:.0%}' for k, v in tr.mode_fractions().items()))}</td></tr>"
            for tr in self.tracks
        )
        return (
            f"<b>millipede.Recording</b>: {self.duration:g} s, {len(self.events)} events, "
            f"{len(self.eaten())} eaten<table><tr><th>millipede</th><th>samples</th><th>nodes</th>"
            f"<th>every [steps]</th><th>brain modes</th></tr>{rows}</table>"
        )

    # -- named data ---------------------------------------------------------------------

    def to_pandas(self) -> dict[str, Any]:
        """The recording as long (tidy) pandas DataFrames, one row an observation, in a dict:

        - ``"samples"``: time [s], millipede, brain_mode (str), touch_left, touch_right (bool),
          and the energies [J] kinetic, spring, gravity, ground, legs, total;
        - ``"nodes"``: time, millipede, node (0 = head), x, y, z [m], vx, vy, vz [m/s],
          heading [rad];
        - ``"legs"``: time, millipede, leg (the section, 0 = head's), side ("left"/"right"),
          angle [rad, + = forward], stance (bool), collisions (cumulative count);
        - ``"events"``: time, kind, millipede, food, x, y [m] (NaN without a position).

        Units are in ``df.attrs["units"]``."""
        import pandas as pd

        samples, nodes, legs = [], [], []
        for tr in self.tracks:
            T, N = tr.samples, tr.segments
            e = tr.energy
            samples.append(
                pd.DataFrame(
                    {
                        "time": tr.times,
                        "millipede": np.full(T, tr.millipede),
                        "brain_mode": tr.modes.astype(str),
                        "touch_left": tr.antenna_touch[:, 0].astype(bool),
                        "touch_right": tr.antenna_touch[:, 1].astype(bool),
                        **{k: e[k] for k in (*ENERGY_FIELDS, "total")},
                    }
                )
            )
            nodes.append(
                pd.DataFrame(
                    {
                        "time": np.repeat(tr.times, N),
                        "millipede": np.full(T * N, tr.millipede),
                        "node": np.tile(np.arange(N), T),
                        **{c: tr.positions[:, :, i].reshape(-1) for i, c in enumerate("xyz")},
                        **{f"v{c}": tr.velocities[:, :, i].reshape(-1) for i, c in enumerate("xyz")},
                        "heading": tr.headings.reshape(-1),
                    }
                )
            )
            legs.append(
                pd.DataFrame(
                    {
                        "time": np.repeat(tr.times, 2 * N),
                        "millipede": np.full(T * N * 2, tr.millipede),
                        "leg": np.tile(np.repeat(np.arange(N), 2), T),
                        "side": np.tile(["left", "right"], T * N),
                        "angle": tr.leg_angles.reshape(-1),
                        "stance": tr.leg_stance.reshape(-1).astype(bool),
                        "collisions": tr.collisions.reshape(-1),
                    }
                )
            )
        ev = pd.DataFrame(
            {
                "time": [float(e["time"]) for e in self.events],
                "kind": [e["kind"] for e in self.events],
                "millipede": [int(e["millipede"]) for e in self.events],
                "food": [int(e["food"]) for e in self.events],
                "x": [e["position"][0] if e.get("position") is not None else np.nan for e in self.events],
                "y": [e["position"][1] if e.get("position") is not None else np.nan for e in self.events],
            }
        )
        out = {
            "samples": pd.concat(samples, ignore_index=True),
            "nodes": pd.concat(nodes, ignore_index=True),
            "legs": pd.concat(legs, ignore_index=True),
            "events": ev,
        }
        units = {
            "time": "s",
            "x": "m",
            "y": "m",
            "z": "m",
            "vx": "m/s",
            "vy": "m/s",
            "vz": "m/s",
            "heading": "rad",
            "angle": "rad",
            **{k: "J" for k in (*ENERGY_FIELDS, "total")},
        }
        for df in out.values():
            df.attrs["units"] = {k: v for k, v in units.items() if k in df.columns}
        return out

    def to_xarray(self):
        """The recording as an xarray.Dataset with named dims ``time`` [s], ``millipede``,
        ``node`` (0 = head), ``leg`` (the section carrying the pair), ``side`` (left,
        right), ``xyz``: positions [m] and velocities [m/s] (time, millipede, node, xyz),
        headings [rad] (time, millipede, node), leg_angles [rad], leg_stance, collisions
        (time, millipede, leg, side), brain_mode (str) and antenna_touch (time, millipede,
        side), the energies [J] energy_kinetic, ..., energy_legs, energy_total (time,
        millipede); each variable's ``units`` attribute names its unit. Tracks sampled at
        other times than the first's are a ValueError; fewer nodes are padded with NaN."""
        import xarray as xr

        tr0 = self.tracks[0]
        for tr in self.tracks[1:]:
            if tr.times.shape != tr0.times.shape or not np.array_equal(tr.times, tr0.times):
                raise ValueError(
                    f"to_xarray: millipede {tr.millipede} is sampled at other times than millipede "
                    f"{tr0.millipede} (every {tr.every} vs {tr0.every} steps): one Dataset needs one time axis"
                )
        T, M = tr0.samples, len(self.tracks)
        N = max(tr.segments for tr in self.tracks)

        def stack(name, shape_tail, fill=np.nan, dtype=float):
            a = np.full((T, M, *shape_tail), fill, dtype=dtype)
            for j, tr in enumerate(self.tracks):
                v = getattr(tr, name)
                a[:, j, : v.shape[1]] = v
            return a

        dims_n3, dims_l2 = ("time", "millipede", "node", "xyz"), ("time", "millipede", "leg", "side")
        data = {
            "positions": (dims_n3, stack("positions", (N, 3)), {"units": "m"}),
            "velocities": (dims_n3, stack("velocities", (N, 3)), {"units": "m/s"}),
            "headings": (("time", "millipede", "node"), stack("headings", (N,)), {"units": "rad"}),
            "leg_angles": (dims_l2, stack("leg_angles", (N, 2)), {"units": "rad", "sign": "+ = forward"}),
            "leg_stance": (dims_l2, stack("leg_stance", (N, 2), False, bool), {"units": "1 = stance"}),
            "collisions": (dims_l2, stack("collisions", (N, 2), 0, np.int64), {"units": "count (cumulative)"}),
            "antenna_touch": (
                ("time", "millipede", "side"),
                np.stack([tr.antenna_touch.astype(bool) for tr in self.tracks], axis=1),
                {"units": "1"},
            ),
            "brain_mode": (("time", "millipede"), np.stack([tr.modes.astype(str) for tr in self.tracks], axis=1), {}),
        }
        for k in (*ENERGY_FIELDS, "total"):
            data[f"energy_{k}"] = (
                ("time", "millipede"),
                np.stack([tr.energy[k] for tr in self.tracks], axis=1),
                {"units": "J"},
            )
        coords = {
            "time": ("time", tr0.times, {"units": "s"}),
            "millipede": [tr.millipede for tr in self.tracks],
            "node": np.arange(N),
            "leg": np.arange(N),
            "side": ["left", "right"],
            "xyz": ["x", "y", "z"],
        }
        return xr.Dataset(
            data,
            coords=coords,
            attrs={"dt": self.meta.get("dt") or np.nan, "version": str(self.meta.get("version", ""))},
        )

    @property
    def duration(self) -> float:
        """Recorded time [s], first sample to last."""
        t = self.tracks[0].times
        return float(t[-1] - t[0]) if t.size else 0.0

    @property
    def food_total(self) -> int:
        """Food sources in the world when the recording began (0 without a spec)."""
        if not self.spec:
            return 0
        eaten_before = self.meta.get("food_eaten_before", 0)
        return len(self.spec.get("food", [])) - eaten_before

    def eaten(self, millipede: int | None = None) -> list:
        """The "ate" events (of one millipede, or all)."""
        return [e for e in self.events if e["kind"] == "ate" and (millipede is None or e["millipede"] == millipede)]

    # -- making -------------------------------------------------------------------------

    @classmethod
    def from_recorders(cls, recorders, world=None) -> Recording:
        """A Recording of live C++ Recorders of one world (copies of their samples now)."""
        import millipede as mp

        recorders = list(recorders)
        if not recorders:
            raise ValueError("from_recorders needs at least one Recorder")
        world = world if world is not None else getattr(recorders[0], "world", None)
        tracks = []
        for r in recorders:
            length = world.millipedes[r.millipede].params.segment_length if world is not None else float("nan")
            tracks.append(
                Track(
                    millipede=r.millipede,
                    every=r.every,
                    segment_length=float(length),
                    brain_mode_names=list(r.brain_mode_names),
                    **{name: np.asarray(getattr(r, name)) for name in _CHANNELS},
                )
            )
        spec = getattr(recorders[0], "spec", None)
        t0 = float(tracks[0].times[0]) if tracks[0].samples else 0.0
        events = []
        if world is not None:
            where = {f.id: [float(v) for v in f.position] for f in world.food_added}
            events = [
                {
                    "time": float(e.time),
                    "kind": e.kind,
                    "millipede": int(e.millipede),
                    "food": int(e.food),
                    "position": where.get(e.food),
                }
                for e in world.events
                if e.time >= t0
            ]
            before = sum(1 for e in world.events if e.time < t0 and e.kind == "ate")
        meta = {
            "version": mp.__version__,
            "dt": float(world.params.dt) if world is not None else None,
            "food_eaten_before": before if world is not None else 0,
        }
        return cls(tracks, events, spec, meta)

    # -- files --------------------------------------------------------------------------

    def save(self, path) -> Path:
        """Writes the recording to ``path``: ``.npz`` (numpy), or ``.h5`` / ``.hdf5`` (needs
        h5py). Returns the path."""
        path = Path(path)
        header = {
            "format": 1,
            "tracks": [
                {
                    "millipede": t.millipede,
                    "every": t.every,
                    "segment_length": t.segment_length,
                    "brain_mode_names": list(t.brain_mode_names),
                }
                for t in self.tracks
            ],
            "events": self.events,
            "meta": self.meta,
        }
        arrays = {f"m{k}/{name}": getattr(t, name) for k, t in enumerate(self.tracks) for name in _CHANNELS}
        spec_text = json.dumps(self.spec) if self.spec is not None else ""
        suffix = path.suffix.lower()
        try:
            if suffix in (".h5", ".hdf5"):
                try:
                    import h5py
                except ModuleNotFoundError:
                    raise ModuleNotFoundError(
                        f"{path}: writing HDF5 needs h5py (pip install h5py), or save to .npz"
                    ) from None
                with h5py.File(path, "w") as f:
                    f.attrs["header"] = json.dumps(header)
                    f.attrs["spec"] = spec_text
                    for k, a in arrays.items():
                        f.create_dataset(k, data=a, compression="gzip")
            elif suffix == ".npz":
                np.savez_compressed(path, header=np.array(json.dumps(header)), spec=np.array(spec_text), **arrays)
            else:
                raise ValueError(f"{path}: a recording is saved as .npz or .h5 (got the suffix {suffix or 'none'!r})")
        except OSError as e:
            raise OSError(f"{path}: cannot write the recording ({e.strerror or e})") from None
        return path

    @classmethod
    def load(cls, path, max_bytes: int = MAX_RECORDING_BYTES) -> Recording:
        """Reads a recording written by :meth:`save` (.h5 / .hdf5 with h5py; any other name
        is read as .npz), checked against the format before it is believed: the header
        (format 1; tracks, events and meta with their types and ranges), every array (its
        dtype kind, its shape (T, N, ...) against the track's times and positions, finite
        values, brain modes among the names, counts >= 0, times non-decreasing) and the
        spec inside (:func:`millipede.from_spec`, which the tracks must fit). The arrays may
        hold at most ``max_bytes`` bytes uncompressed (default 16 GiB), checked before they
        are read. Raises FileNotFoundError for a missing file, else
        :class:`millipede.FileFormatError` (a ValueError) naming the file and the field."""
        path = path_argument(path, "Recording.load: path")
        max_bytes = int_argument(max_bytes, "Recording.load: max_bytes", minimum=0)
        if not path.exists():
            raise FileNotFoundError(f"{path}: no such recording")
        if not path.is_file():
            raise FileFormatError(f"{path}: not a regular file (a recording must be one)")
        reader = _H5Reader if path.suffix.lower() in (".h5", ".hdf5") else _NpzReader
        try:
            with reader(path, max_bytes) as f:
                header = _check_header(path, f.text("header"))
                spec_text = f.text("spec")
                tracks = [_read_track(path, f, i, t) for i, t in enumerate(header["tracks"])]
                f.no_others(len(tracks))
        except (FileFormatError, FileNotFoundError):
            raise
        except MemoryError:
            raise FileFormatError(f"{path}: too large to read into memory") from None
        except Exception as e:  # noqa: BLE001 - numpy, zipfile, zlib, h5py: one error type, the file named
            raise FileFormatError(
                f"{path}: not a readable millipede recording ({type(e).__name__}: {clip(str(e))})"
            ) from None
        spec = _check_spec(path, spec_text, tracks)
        return cls(tracks, header["events"], spec, header["meta"])


# -- the recording's format, checked -------------------------------------------------------

_HEADER_KEYS = {"format", "tracks", "events", "meta"}
_TRACK_KEYS = {"millipede", "every", "segment_length", "brain_mode_names"}
_EVENT_KEYS = {"time", "kind", "millipede", "food", "position"}
_MAX_TRACKS = 1 << 20


def _bad(path, key: str, message: str) -> FileFormatError:
    return FileFormatError(f"{path}: {key}: {message}")


def _check_header(path, text: str) -> dict:
    """The header's JSON, checked: format 1, tracks, events, meta."""
    try:
        header = json.loads(text)
    except RecursionError:
        raise _bad(path, "header", f"nested deeper than {MAX_DEPTH} levels") from None
    except ValueError as e:
        raise _bad(path, "header", f"not valid JSON ({clip(str(e))})") from None
    deep = nesting_depth_over(header, MAX_DEPTH)
    if deep is not None:
        raise _bad(path, f"header.{deep}", f"nested deeper than {MAX_DEPTH} levels")
    if not isinstance(header, dict):
        raise _bad(path, "header", f"expected a JSON object, got {described(header)}")
    for k in header:
        if k not in _HEADER_KEYS:
            name = k if isinstance(k, str) and len(k) <= 60 else cut(k, 60)
            raise _bad(path, f"header.{name}", f"unknown key (expected {', '.join(sorted(_HEADER_KEYS))})")
    for k in _HEADER_KEYS:
        if k not in header:
            raise _bad(path, f"header.{k}", "missing")
    if not is_integer(header["format"]) or header["format"] != 1:
        raise _bad(path, "header.format", f"expected 1 (the format this version reads), got {cut(header['format'])}")
    tracks = header["tracks"]
    if not isinstance(tracks, list) or not 1 <= len(tracks) <= _MAX_TRACKS:
        raise _bad(path, "header.tracks", f"expected a list of 1 to {_MAX_TRACKS} tracks, got {described(tracks)}")
    for i, t in enumerate(tracks):
        key = f"header.tracks[{i}]"
        if not isinstance(t, dict) or set(t) != _TRACK_KEYS:
            raise _bad(
                path, key, f"expected an object with exactly {', '.join(sorted(_TRACK_KEYS))}, got {described(t)}"
            )
        _int(path, f"{key}.millipede", t["millipede"], 0)
        _int(path, f"{key}.every", t["every"], 1)
        length = t["segment_length"]
        if not is_real(length) or not (math.isnan(length) or 0 < length < 1e6):
            raise _bad(path, f"{key}.segment_length", f"expected a length > 0 [m] (or NaN: unknown), got {cut(length)}")
        t["segment_length"] = float(length)
        names = t["brain_mode_names"]
        if not isinstance(names, list) or not all(isinstance(n, str) for n in names) or len(names) > 1 << 16:
            raise _bad(path, f"{key}.brain_mode_names", f"expected a list of names (strings), got {described(names)}")
    events = header["events"]
    if not isinstance(events, list):
        raise _bad(path, "header.events", f"expected a list of events, got {described(events)}")
    for i, e in enumerate(events):
        key = f"header.events[{i}]"
        if not isinstance(e, dict) or set(e) != _EVENT_KEYS:
            raise _bad(
                path, key, f"expected an object with exactly {', '.join(sorted(_EVENT_KEYS))}, got {described(e)}"
            )
        _real(path, f"{key}.time", e["time"], 0.0)
        if not isinstance(e["kind"], str) or e["kind"] != "ate":
            raise _bad(path, f"{key}.kind", f"expected 'ate', got {cut(e['kind'])}")
        _int(path, f"{key}.millipede", e["millipede"], 0)
        _int(path, f"{key}.food", e["food"], 0)
        p = e["position"]
        if p is not None:
            if not isinstance(p, list) or len(p) != 2:
                raise _bad(path, f"{key}.position", f"expected [x, y] [m] or null, got {described(p)}")
            for j, v in enumerate(p):
                _real(path, f"{key}.position[{j}]", v)
    meta = header["meta"]
    if not isinstance(meta, dict):
        raise _bad(path, "header.meta", f"expected an object, got {described(meta)}")
    if "version" in meta and meta["version"] is not None and not isinstance(meta["version"], str):
        raise _bad(path, "header.meta.version", f"expected a string, got {described(meta['version'])}")
    if "dt" in meta and meta["dt"] is not None:
        _real(path, "header.meta.dt", meta["dt"], 0.0)
    if "food_eaten_before" in meta:
        _int(path, "header.meta.food_eaten_before", meta["food_eaten_before"], 0)
    return header


def _int(path, key: str, value, minimum: int) -> int:
    if not is_integer(value) or value < minimum or value >= 2**63:
        raise _bad(path, key, f"expected an integer >= {minimum}, got {described(value)}")
    return int(value)


def _real(path, key: str, value, minimum: float | None = None) -> float:
    if (
        not is_real(value)
        or not math.isfinite(float(value) if abs(value) < 1e308 else math.inf)
        or (minimum is not None and value < minimum)
    ):
        more = f" >= {minimum:g}" if minimum is not None else ""
        raise _bad(path, key, f"expected a finite number{more}, got {described(value)}")
    return float(value)


_KINDS = {np.float64: "f", np.bool_: "b", np.int64: "iu", np.int32: "iu"}


def _read_track(path, f, i: int, t: dict) -> Track:
    """Track ``i`` of the file: each channel's dtype and shape checked (from the array's own
    header, before its data is read), then its values."""
    arrays = {}
    infos = {name: f.info(f"m{i}/{name}") for name in _CHANNELS}
    T = infos["times"][0][:1]
    if len(infos["times"][0]) != 1:
        raise _bad(path, f"m{i}/times", f"expected shape (T,), got {infos['times'][0]}")
    pos = infos["positions"][0]
    if len(pos) != 3 or pos[1] < 1 or pos[2] != 3:
        raise _bad(path, f"m{i}/positions", f"expected shape (T, N, 3) with N >= 1, got {pos}")
    n = pos[1]
    for name, (dtype, trailing) in _CHANNELS.items():
        key = f"m{i}/{name}"
        shape, dt = infos[name]
        want = (*T, *trailing(n))
        if tuple(shape) != want:
            raise _bad(path, key, f"expected shape {want} (T = {T[0]} samples, N = {n} sections), got {tuple(shape)}")
        if dt.kind not in _KINDS[dtype] or dt.hasobject:
            raise _bad(path, key, f"expected dtype {np.dtype(dtype).name}, got {dt}")
    for name, (dtype, _) in _CHANNELS.items():
        key = f"m{i}/{name}"
        a = f.array(key)
        if a.dtype.kind in "iu" and a.size and (a.min() < np.iinfo(dtype).min or a.max() > np.iinfo(dtype).max):
            raise _bad(path, key, f"values out of the range of {np.dtype(dtype).name}")
        a = np.asarray(a, dtype=dtype)
        if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
            where = tuple(int(x) for x in np.argwhere(~np.isfinite(a))[0])
            raise _bad(path, f"{key}{list(where)}", f"expected a finite number, got {a[where]!r}")
        arrays[name] = a
    times = arrays["times"]
    if times.size and (times[0] < 0 or np.any(np.diff(times) < 0)):
        raise _bad(path, f"m{i}/times", "expected times >= 0 that never decrease")
    modes = arrays["brain_modes"]
    if modes.size and (modes.min() < -1 or modes.max() >= len(t["brain_mode_names"])):
        bad = int(modes[(modes < -1) | (modes >= len(t["brain_mode_names"]))][0])
        raise _bad(
            path,
            f"m{i}/brain_modes",
            f"expected -1 (none) .. {len(t['brain_mode_names']) - 1} (an index into brain_mode_names), got {bad}",
        )
    if arrays["collisions"].size and arrays["collisions"].min() < 0:
        raise _bad(path, f"m{i}/collisions", "expected counts >= 0")
    return Track(**t, **arrays)


def _check_spec(path, text: str, tracks: list) -> dict | None:
    """The spec inside (JSON text, or "" for none), built by from_spec; the tracks must be of
    its millipedes."""
    if text == "":
        return None
    from millipede.spec import ScenarioError, from_spec

    try:
        spec = json.loads(text)
    except RecursionError:
        raise _bad(path, "spec", f"nested deeper than {MAX_DEPTH} levels") from None
    except ValueError as e:
        raise _bad(path, "spec", f"not valid JSON ({clip(str(e))})") from None
    try:
        world = from_spec(spec)
    except (ScenarioError, ValueError, TypeError) as e:
        raise _bad(path, "spec", clip(str(e))) from None
    except MemoryError:
        raise _bad(path, "spec", "its world is too large to build") from None
    for i, t in enumerate(tracks):
        if t.millipede >= len(world.millipedes):
            raise _bad(
                path,
                f"header.tracks[{i}].millipede",
                f"{t.millipede}: the spec has {len(world.millipedes)} millipede(s)",
            )
        if t.segments != world.millipedes[t.millipede].segments:
            raise _bad(
                path,
                f"m{i}/positions",
                f"{t.segments} sections, but millipede {t.millipede} of the "
                f"spec has {world.millipedes[t.millipede].segments}",
            )
    return spec


class _NpzReader:
    """A .npz file read member by member: each array's header (dtype, shape) is read before
    its data, its size bounded; the zip's own checks (CRC) apply."""

    def __init__(self, path, max_bytes: int):
        self.path, self.max_bytes, self.total = path, max_bytes, 0

    def __enter__(self):
        import zipfile

        self.zip = zipfile.ZipFile(self.path)
        self.members = {n[:-4] if n.endswith(".npy") else n: self.zip.getinfo(n) for n in self.zip.namelist()}
        return self

    def __exit__(self, *exc):
        self.zip.close()

    def _open(self, key: str):
        if key not in self.members:
            raise _bad(self.path, key, "missing")
        return self.zip.open(self.members[key])

    def info(self, key: str):
        from numpy.lib import format as npf

        with self._open(key) as fp:
            version = npf.read_magic(fp)
            shape, fortran, dtype = (
                npf.read_array_header_1_0(fp) if version == (1, 0) else npf.read_array_header_2_0(fp)
            )
        size = int(np.prod(shape, dtype=object)) * dtype.itemsize
        self.total += size
        if self.total > self.max_bytes:
            raise _bad(self.path, key, f"the arrays hold more than max_bytes = {self.max_bytes} bytes")
        if self.members[key].file_size > size + 65536:
            raise _bad(self.path, key, f"{self.members[key].file_size} bytes for an array of {size}")
        return tuple(shape), dtype

    def array(self, key: str) -> np.ndarray:
        from numpy.lib import format as npf

        with self._open(key) as fp:
            return npf.read_array(fp, allow_pickle=False)

    def text(self, key: str) -> str:
        shape, dtype = self.info(key)
        if shape != () or dtype.kind != "U" or dtype.itemsize > 4 * MAX_TEXT_BYTES:
            raise _bad(self.path, key, f"expected text (a 0-d unicode array), got shape {shape} dtype {dtype}")
        return str(self.array(key))

    def no_others(self, tracks: int) -> None:
        known = {"header", "spec"} | {f"m{i}/{name}" for i in range(tracks) for name in _CHANNELS}
        for k in self.members:
            if k not in known:
                raise _bad(self.path, cut(k, 80), f"an array this format does not have (tracks: {tracks})")


class _H5Reader(_NpzReader):
    """A .h5 file read the same way (h5py): shapes and dtypes of the datasets first."""

    def __enter__(self):
        try:
            import h5py
        except ModuleNotFoundError:
            raise FileFormatError(f"{self.path}: reading HDF5 needs h5py (pip install h5py)") from None
        self.h5 = h5py.File(self.path, "r")
        self.h5py = h5py
        return self

    def __exit__(self, *exc):
        self.h5.close()

    def _dataset(self, key: str):
        d = self.h5.get(key)
        if not isinstance(d, self.h5py.Dataset):
            raise _bad(self.path, key, "missing (no such dataset)")
        return d

    def info(self, key: str):
        d = self._dataset(key)
        size = int(np.prod(d.shape, dtype=object)) * d.dtype.itemsize
        self.total += size
        if self.total > self.max_bytes:
            raise _bad(self.path, key, f"the arrays hold more than max_bytes = {self.max_bytes} bytes")
        return tuple(d.shape), d.dtype

    def array(self, key: str) -> np.ndarray:
        return np.asarray(self._dataset(key)[()])

    def text(self, key: str) -> str:
        if key not in self.h5.attrs:
            raise _bad(self.path, key, "missing (no such attribute)")
        v = self.h5.attrs[key]
        if isinstance(v, bytes):
            v = v.decode("utf-8")
        if not isinstance(v, str) or len(v) > MAX_TEXT_BYTES:
            raise _bad(self.path, key, f"expected text, got {type(v).__name__}")
        return v

    def no_others(self, tracks: int) -> None:
        groups = {f"m{i}" for i in range(tracks)}
        for k in self.h5.keys():
            if k not in groups:
                raise _bad(self.path, cut(k, 80), f"a group this format does not have (tracks: {tracks})")
            for name in self.h5[k].keys():
                if name not in _CHANNELS:
                    raise _bad(self.path, f"{k}/{cut(name, 60)}", "a dataset this format does not have")


def _save_recorder(self, path) -> Path:
    """Writes this recorder (with its world's spec and events) to .npz or .h5; see
    millipede.Recording.save."""
    return Recording.from_recorders([self]).save(path)


def progress_bar(total: float, enabled: bool = True, desc: str = "simulating", unit: str = "s", delay: float = 1.0):
    """A tqdm bar over ``total`` (simulated seconds) that appears once the work has taken
    ``delay`` seconds of wall time, or a no-op without tqdm or if disabled."""
    if enabled:
        try:
            from tqdm.auto import tqdm

            return tqdm(
                total=total,
                desc=desc,
                unit=unit,
                leave=False,
                delay=delay,
                bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s [{elapsed}<{remaining}]",
            )
        except ModuleNotFoundError:
            pass
    return _NoBar()


class _NoBar:
    def update(self, n: float) -> None:
        pass

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        pass


def run_world(world, seconds: float, progress: bool = False, chunk: float = 0.5) -> None:
    """Steps ``world`` for ``seconds`` [s] (round(seconds / dt) steps), in chunks of ``chunk``
    simulated seconds so a progress bar can follow (``progress=True``: a tqdm bar, if tqdm is
    installed). Chunking changes nothing in the result."""
    if isinstance(seconds, bool) or not isinstance(seconds, (int, float)) or not np.isfinite(seconds) or seconds < 0:
        raise ValueError(f"seconds must be a finite number >= 0 (got {seconds!r})")
    steps = int(round(seconds / world.params.dt))
    per = max(1, int(round(chunk / world.params.dt)))
    bar = progress_bar(steps * world.params.dt, enabled=progress)
    try:
        done = 0
        while done < steps:
            k = min(per, steps - done)
            world.step(k)
            done += k
            bar.update(k * world.params.dt)
    finally:
        bar.close()


def record(world, seconds: float, every: int = 10, millipedes=None, progress: bool = False) -> Recording:
    """Records ``millipedes`` (indices; None = every one) every ``every`` steps while stepping
    ``world`` for ``seconds`` [s]; returns the Recording."""
    indices = range(len(world.millipedes)) if millipedes is None else list(millipedes)
    recorders = [world.add_recorder(i, every=every, seconds=seconds) for i in indices]
    run_world(world, seconds, progress=progress)
    return Recording.from_recorders(recorders, world)
