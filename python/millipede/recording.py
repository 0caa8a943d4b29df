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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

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


@dataclass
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

    def mode_fractions(self) -> dict[str, float]:
        """Fraction of the samples in each brain mode that occurs (after the first control tick)."""
        modes = self.modes[self.brain_modes >= 0]
        if modes.size == 0:
            return {}
        names, counts = np.unique(modes, return_counts=True)
        return {str(k): float(c) / modes.size for k, c in zip(names, counts)}


@dataclass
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
            tracks.append(Track(millipede=r.millipede, every=r.every, segment_length=float(length),
                                brain_mode_names=list(r.brain_mode_names),
                                **{name: np.asarray(getattr(r, name)) for name in _CHANNELS}))
        spec = getattr(recorders[0], "spec", None)
        t0 = float(tracks[0].times[0]) if tracks[0].samples else 0.0
        events = []
        if world is not None:
            where = {f.id: [float(v) for v in f.position] for f in world.food_added}
            events = [{"time": float(e.time), "kind": e.kind, "millipede": int(e.millipede), "food": int(e.food),
                       "position": where.get(e.food)} for e in world.events if e.time >= t0]
            before = sum(1 for e in world.events if e.time < t0 and e.kind == "ate")
        meta = {"version": mp.__version__, "dt": float(world.params.dt) if world is not None else None,
                "food_eaten_before": before if world is not None else 0}
        return cls(tracks, events, spec, meta)

    # -- files --------------------------------------------------------------------------

    def save(self, path) -> Path:
        """Writes the recording to ``path``: ``.npz`` (numpy), or ``.h5`` / ``.hdf5`` (needs
        h5py). Returns the path."""
        path = Path(path)
        header = {"format": 1, "tracks": [{"millipede": t.millipede, "every": t.every, "segment_length": t.segment_length,
                                           "brain_mode_names": list(t.brain_mode_names)} for t in self.tracks],
                  "events": self.events, "meta": self.meta}
        arrays = {f"m{k}/{name}": getattr(t, name) for k, t in enumerate(self.tracks) for name in _CHANNELS}
        spec_text = json.dumps(self.spec) if self.spec is not None else ""
        suffix = path.suffix.lower()
        try:
            if suffix in (".h5", ".hdf5"):
                try:
                    import h5py
                except ModuleNotFoundError:
                    raise ModuleNotFoundError(f"{path}: writing HDF5 needs h5py (pip install h5py), or save to .npz") from None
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
    def load(cls, path) -> Recording:
        """Reads a recording written by :meth:`save` (.npz or .h5)."""
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"{path}: no such recording")
        suffix = path.suffix.lower()
        if suffix in (".h5", ".hdf5"):
            import h5py

            with h5py.File(path, "r") as f:
                header = json.loads(f.attrs["header"])
                spec_text = f.attrs["spec"]
                data = {k: f[f"m{i}/{name}"][()] for i in range(len(header["tracks"])) for name in _CHANNELS
                        for k in [f"m{i}/{name}"]}
        else:
            try:
                with np.load(path, allow_pickle=False) as z:
                    header = json.loads(str(z["header"]))
                    spec_text = str(z["spec"])
                    data = {k: z[k] for k in z.files if "/" in k}
            except (ValueError, KeyError, OSError) as e:
                raise ValueError(f"{path}: not a millipede recording ({e})") from None
        tracks = []
        for i, t in enumerate(header["tracks"]):
            tracks.append(Track(**t, **{name: np.asarray(data[f"m{i}/{name}"], dtype=dtype)
                                        for name, (dtype, _) in _CHANNELS.items()}))
        return cls(tracks, header["events"], json.loads(spec_text) if spec_text else None, header["meta"])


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

            return tqdm(total=total, desc=desc, unit=unit, leave=False, delay=delay,
                        bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s [{elapsed}<{remaining}]")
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
