"""Gait analysis of a recorded millipede: metachronal-wave coherence and direction,
left-right phase, duty factor, stepping frequency, speed and leg-leg collisions.

Everything here works on a :class:`GaitHistory` (sampled leg states and node positions)
and depends only on numpy, so it runs on simulator recordings and on synthetic data alike.

Conventions used throughout
---------------------------
* Units are SI: times in s, lengths in m, angles in rad. Phases are in cycles (1 = one
  full stepping cycle of the reference leg), not radians.
* Legs are indexed ``[side][k]`` in results: side 0 = left, side 1 = right, section
  ``k = 0`` is the head; ``k + 1`` is the posterior neighbour of ``k``.
* A touch-down (swing -> stance transition) and a lift-off (stance -> swing) are placed at
  the midpoint between the two samples that bracket the change of state.
* The *stepping period* that converts seconds into cycles is ``1 / f`` with ``f`` the
  median over legs of each leg's stepping frequency (see :func:`stepping_frequency`).
* Degenerate input (no touch-downs, a single sample, one section) never raises: figures
  that cannot be computed come out as ``nan`` (or ``None`` where documented).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

__all__ = [
    "Convergence",
    "DutyFactor",
    "GaitHistory",
    "LeftRightPhase",
    "Speed",
    "SteppingFrequency",
    "WaveStats",
    "coherence",
    "coherence_over_time",
    "collision_rate_over_time",
    "collisions_per_leg_per_cycle",
    "convergence_time",
    "duty_factor",
    "left_right_phase",
    "relative_phase",
    "speed",
    "stance_intervals",
    "stepping_frequency",
    "stepping_period",
    "summary",
    "touchdowns",
]

SIDES = ("left", "right")

# |mean lag| at or below this many cycles counts as zero lag (no travelling direction);
# it only absorbs floating-point round-off of touch-down times.
_ZERO_LAG = 1e-9

_FIELDS = ("times", "leg_stance", "leg_angles", "positions", "collisions", "segment_length")


def _shape_error(name: str, expected: str, arr: np.ndarray) -> ValueError:
    return ValueError(f"{name} must have shape {expected}, got {arr.shape}")


@dataclass(frozen=True, eq=False)
class GaitHistory:
    """A sampled history of one millipede's legs and body.

    ``T`` samples, ``N`` sections (one leg pair each). The arrays are validated and
    converted on construction (a ``ValueError`` names the offending field).

    Attributes:
        times: (T,) float64 [s], sample times, strictly increasing, T >= 1.
        leg_stance: (T, N, 2) bool, True = foot on the ground; ``[:, :, 0]`` left legs,
            ``[:, :, 1]`` right legs; section index 0 = head. Integer 0/1 arrays are accepted.
        leg_angles: (T, N, 2) float64 [rad], leg angle in the section's frame,
            positive = forward (protraction).
        positions: (T, N, 3) float64 [m], node positions, index 0 = head, z up.
        collisions: (T, N, 2) int64, cumulative count of leg-leg collision events of each
            leg up to and including that sample (non-decreasing in time).
        segment_length: rest length L of a link [m], > 0.
    """

    times: np.ndarray
    leg_stance: np.ndarray
    leg_angles: np.ndarray
    positions: np.ndarray
    collisions: np.ndarray
    segment_length: float

    def __post_init__(self) -> None:
        times = np.asarray(self.times, dtype=np.float64)
        if times.ndim != 1 or times.size < 1:
            raise _shape_error("times", "(T,) with T >= 1", times)
        if not np.all(np.isfinite(times)):
            raise ValueError("times must be finite")
        if np.any(np.diff(times) <= 0):
            i = int(np.flatnonzero(np.diff(times) <= 0)[0])
            raise ValueError(
                f"times must be strictly increasing (times[{i}] = {times[i]!r}, times[{i + 1}] = {times[i + 1]!r})"
            )
        t = times.size

        stance = np.asarray(self.leg_stance)
        if stance.ndim != 3 or stance.shape[0] != t or stance.shape[2] != 2 or stance.shape[1] < 1:
            raise _shape_error("leg_stance", f"(T, N, 2) = ({t}, N >= 1, 2)", stance)
        n = stance.shape[1]
        if stance.dtype != np.bool_:
            if stance.dtype.kind not in "iu" or np.any((stance != 0) & (stance != 1)):
                raise ValueError(f"leg_stance must be bool (or integer 0/1), got dtype {stance.dtype}")
            stance = stance.astype(np.bool_)

        angles = np.asarray(self.leg_angles, dtype=np.float64)
        if angles.shape != (t, n, 2):
            raise _shape_error("leg_angles", f"(T, N, 2) = ({t}, {n}, 2)", angles)
        if not np.all(np.isfinite(angles)):
            raise ValueError("leg_angles must be finite")

        positions = np.asarray(self.positions, dtype=np.float64)
        if positions.shape != (t, n, 3):
            raise _shape_error("positions", f"(T, N, 3) = ({t}, {n}, 3)", positions)
        if not np.all(np.isfinite(positions)):
            raise ValueError("positions must be finite")

        collisions = np.asarray(self.collisions)
        if collisions.shape != (t, n, 2):
            raise _shape_error("collisions", f"(T, N, 2) = ({t}, {n}, 2)", collisions)
        if collisions.dtype.kind not in "iu":
            raise ValueError(f"collisions must be an integer array, got dtype {collisions.dtype}")
        collisions = collisions.astype(np.int64)
        if np.any(collisions < 0) or np.any(np.diff(collisions, axis=0) < 0):
            raise ValueError("collisions must be cumulative counts: >= 0 and non-decreasing in time")

        length = float(self.segment_length)
        if not (np.isfinite(length) and length > 0):
            raise ValueError(f"segment_length must be finite and > 0, got {self.segment_length!r}")

        for name, value in zip(_FIELDS, (times, stance, angles, positions, collisions, length)):
            object.__setattr__(self, name, value)

    @classmethod
    def from_recording(cls, rec: Any) -> GaitHistory:
        """Builds a history from any object with the attributes ``times``, ``leg_stance``,
        ``leg_angles``, ``positions``, ``collisions`` and ``segment_length`` (duck typing;
        e.g. a simulator recording). Raises ``ValueError`` naming a missing attribute."""
        missing = [name for name in _FIELDS if not hasattr(rec, name)]
        if missing:
            raise ValueError(f"{type(rec).__name__} lacks the attribute(s) {', '.join(missing)}")
        return cls(**{name: getattr(rec, name) for name in _FIELDS})

    @property
    def sections(self) -> int:
        """Number of sections N (leg pairs)."""
        return self.leg_stance.shape[1]

    @property
    def duration(self) -> float:
        """Time spanned by the samples [s] (0 for a single sample)."""
        return float(self.times[-1] - self.times[0])

    @property
    def body_length(self) -> float:
        """Rest length of the body, (N - 1) * segment_length [m]."""
        return (self.sections - 1) * self.segment_length


def _check_side(side: int) -> None:
    if side not in (0, 1):
        raise ValueError(f"side must be 0 (left) or 1 (right), got {side!r}")


def _transitions(h: GaitHistory, onto: bool) -> list[list[np.ndarray]]:
    """Midpoint times [s] of the changes of ``leg_stance`` to ``onto``, indexed [side][k]."""
    s = h.leg_stance
    change = (s[1:] == onto) & (s[:-1] != onto)  # (T-1, N, 2)
    mid = 0.5 * (h.times[1:] + h.times[:-1])
    return [[mid[change[:, k, side]] for k in range(h.sections)] for side in (0, 1)]


def touchdowns(h: GaitHistory) -> list[list[np.ndarray]]:
    """Touch-down times of every leg.

    Returns:
        ``result[side][k]``: 1-D float64 array [s], strictly increasing, the times of the
        swing -> stance transitions of the leg of section ``k`` (0 = head) on ``side``
        (0 = left, 1 = right), each at the midpoint of the two samples bracketing it.
        A leg already in stance at the first sample has no touch-down there.
    """
    return _transitions(h, onto=True)


def stance_intervals(h: GaitHistory) -> list[list[tuple[np.ndarray, np.ndarray]]]:
    """Stance intervals of every leg.

    Returns:
        ``result[side][k] = (starts, ends)``, two equal-length float64 arrays [s]: the leg
        is in stance on ``[starts[j], ends[j]]``. Interior transitions sit at sample
        midpoints (as in :func:`touchdowns`); a stance under way at the first (last)
        sample starts (ends) at ``times[0]`` (``times[-1]``).
    """
    downs, ups = _transitions(h, onto=True), _transitions(h, onto=False)
    out: list[list[tuple[np.ndarray, np.ndarray]]] = []
    for side in (0, 1):
        row = []
        for k in range(h.sections):
            starts, ends = downs[side][k], ups[side][k]
            if h.leg_stance[0, k, side]:
                starts = np.concatenate([h.times[:1], starts])
            if h.leg_stance[-1, k, side]:
                ends = np.concatenate([ends, h.times[-1:]])
            row.append((starts, ends))
        out.append(row)
    return out


def relative_phase(reference: np.ndarray, events: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Phase of a reference leg at the touch-downs of another leg.

    For each event time ``t`` that falls between two consecutive reference touch-downs
    ``t0 <= t < t1``, the phase is ``dphi = (t - t0) / (t1 - t0)`` in [0, 1) cycles: how
    far the reference leg is through its own stepping cycle when the other leg touches
    down. Events before the first or at/after the last reference touch-down are dropped.

    Args:
        reference: (M,) strictly increasing touch-down times of the reference leg [s].
        events: (E,) increasing touch-down times of the other leg [s].

    Returns:
        ``(t, dphi)``: the kept event times [s] and their phases [cycles], both (E',).
    """
    reference = np.asarray(reference, dtype=np.float64)
    events = np.asarray(events, dtype=np.float64)
    i = np.searchsorted(reference, events, side="right") - 1
    keep = (i >= 0) & (i < reference.size - 1)
    t, i = events[keep], i[keep]
    t0, t1 = reference[i], reference[i + 1]
    return t, (t - t0) / (t1 - t0)


def _wave_samples(h: GaitHistory, side: int) -> tuple[np.ndarray, np.ndarray]:
    """All (t, dphi) of one side: the phase of leg k at each touch-down of leg k + 1,
    pooled over k and sorted by t."""
    down = touchdowns(h)[side]
    pairs = [relative_phase(down[k], down[k + 1]) for k in range(h.sections - 1)]
    if not pairs:
        return np.empty(0), np.empty(0)
    t = np.concatenate([p[0] for p in pairs])
    dphi = np.concatenate([p[1] for p in pairs])
    order = np.argsort(t, kind="stable")
    return t[order], dphi[order]


@dataclass(frozen=True)
class WaveStats:
    """Coherence and direction of the metachronal wave of one side.

    Attributes:
        R: |mean of exp(2 pi i dphi)| in [0, 1]; 1 = a perfect travelling wave, ~0 =
            incoherent legs; nan without samples.
        mean_lag: arg(mean of exp(2 pi i dphi)) / (2 pi) in (-0.5, 0.5] cycles; nan
            without samples. Negative = direct wave, positive = retrograde (see
            :func:`coherence`).
        direction: "direct" (mean_lag < 0), "retrograde" (mean_lag > 0) or "none" (no
            samples, or |mean_lag| <= 1e-9 cycles: all legs in phase).
        legs_per_wave: 1 / |mean_lag| (sections per wavelength); inf for zero lag, nan
            without samples.
        samples: number of dphi values pooled.
    """

    R: float
    mean_lag: float
    direction: str
    legs_per_wave: float
    samples: int


def _wave_stats(z_sum: complex, count: int) -> WaveStats:
    if count == 0:
        return WaveStats(float("nan"), float("nan"), "none", float("nan"), 0)
    mean = z_sum / count
    lag = float(np.angle(mean)) / (2 * np.pi)
    if lag <= -0.5:  # angle() returns -pi for -1 - 0j: fold into (-0.5, 0.5]
        lag += 1.0
    if abs(lag) <= _ZERO_LAG:
        direction, legs = "none", float("inf")
    else:
        direction, legs = ("direct" if lag < 0 else "retrograde"), 1.0 / abs(lag)
    return WaveStats(float(abs(mean)), lag, direction, legs, int(count))


def coherence(h: GaitHistory, side: int, t_start: float | None = None, t_end: float | None = None) -> WaveStats:
    """Coherence, lag and direction of the metachronal wave on one side.

    For each pair of neighbouring legs k (anterior) and k + 1 (posterior), and each
    touch-down of leg k + 1 at a time ``t`` in ``[t_start, t_end]``, the phase of leg k is
    ``dphi = (t - t0) / (t1 - t0)`` in [0, 1) with ``t0 <= t < t1`` consecutive
    touch-downs of leg k (:func:`relative_phase`). All dphi (over k and over cycles) are
    pooled: ``R = |mean exp(2 pi i dphi)|``, ``mean_lag = arg(mean) / (2 pi)``.

    Sign convention (direction of travel):
        A **direct** wave travels from tail to head (the millipede's): the posterior leg
        k + 1 touches down a little *before* the anterior leg k, so leg k is then just
        short of its next touch-down, dphi is close to 1 and ``mean_lag`` is slightly
        **negative**. A **retrograde** wave (head to tail, the centipede's) has leg k + 1
        touching down shortly *after* leg k: dphi close to 0, ``mean_lag`` **positive**.
        E.g. touch-downs of leg k at ``n T + (N - 1 - k) delta`` (later toward the head)
        give ``mean_lag = -delta / T`` and ``legs_per_wave = T / delta``.

    Args:
        h: the history.
        side: 0 = left, 1 = right.
        t_start, t_end: window on the touch-down times of the posterior legs [s];
            ``None`` = unbounded.

    Returns:
        :class:`WaveStats`; R and mean_lag are nan (direction "none") when no touch-down
        of a posterior leg falls between two touch-downs of its anterior neighbour.
    """
    _check_side(side)
    t, dphi = _wave_samples(h, side)
    keep = np.ones(t.shape, dtype=bool)
    if t_start is not None:
        keep &= t >= t_start
    if t_end is not None:
        keep &= t <= t_end
    z = np.exp(2j * np.pi * dphi[keep])
    return _wave_stats(complex(z.sum()), int(z.size))


@dataclass(frozen=True)
class SteppingFrequency:
    """Stepping frequency.

    Attributes:
        per_leg: (2, N) float64 [Hz], indexed [side, k]: (touch-downs - 1) / (time from
            the first to the last touch-down), i.e. 1 / mean step period; nan for a leg
            with fewer than two touch-downs.
        frequency: median of the finite ``per_leg`` values [Hz]; nan if there are none.
        period: 1 / frequency [s], the stepping period; nan if unknown.
    """

    per_leg: np.ndarray
    frequency: float
    period: float


def stepping_frequency(h: GaitHistory) -> SteppingFrequency:
    """Stepping frequency of every leg and the median over legs (see
    :class:`SteppingFrequency`)."""
    per_leg = np.full((2, h.sections), np.nan)
    for side, row in enumerate(touchdowns(h)):
        for k, t in enumerate(row):
            if t.size >= 2:
                per_leg[side, k] = (t.size - 1) / (t[-1] - t[0])
    finite = per_leg[np.isfinite(per_leg)]
    f = float(np.median(finite)) if finite.size else float("nan")
    return SteppingFrequency(per_leg, f, 1.0 / f if f > 0 else float("nan"))


def stepping_period(h: GaitHistory) -> float:
    """The stepping period [s]: 1 / median stepping frequency; nan if unknown."""
    return stepping_frequency(h).period


def _window_grid(h: GaitHistory, window_cycles: float, step_cycles: float) -> tuple[np.ndarray, float]:
    """Regularly spaced window centres [s] and the window width [s]. The centres run from
    ``times[0] + w/2`` to ``times[-1] - w/2`` every ``step_cycles`` periods, so each window
    lies inside the history; empty if the period is unknown or the history is shorter
    than one window."""
    if not (window_cycles > 0 and step_cycles > 0):
        raise ValueError(f"window_cycles and step_cycles must be > 0, got {window_cycles!r}, {step_cycles!r}")
    period = stepping_frequency(h).period
    if not np.isfinite(period):
        return np.empty(0), float("nan")
    width, step = window_cycles * period, step_cycles * period
    first, last = h.times[0] + width / 2, h.times[-1] - width / 2
    if last < first:
        return np.empty(0), width
    count = int(np.floor((last - first) / step + 1e-9)) + 1
    return first + step * np.arange(count), width


def coherence_over_time(
    h: GaitHistory, side: int, window_cycles: float = 2.0, step_cycles: float = 0.25
) -> tuple[np.ndarray, np.ndarray]:
    """Wave coherence R of one side in a sliding window.

    The window is ``window_cycles`` stepping periods wide and centred on each of a regular
    grid of times, ``step_cycles`` periods apart, that keeps the window inside the
    history. R at a centre ``c`` pools the dphi (as in :func:`coherence`) of the
    posterior touch-downs in ``[c - w/2, c + w/2)``.

    Returns:
        ``(t, R)``: window centres [s] and R there, both (W,) float64; R is nan for an
        empty window. Both arrays are empty if the stepping period is unknown or the
        history is shorter than one window.
    """
    _check_side(side)
    centres, width = _window_grid(h, window_cycles, step_cycles)
    t, dphi = _wave_samples(h, side)
    csum = np.concatenate([[0.0], np.cumsum(np.exp(2j * np.pi * dphi))])
    lo = np.searchsorted(t, centres - width / 2, side="left")
    hi = np.searchsorted(t, centres + width / 2, side="left")
    count = hi - lo
    r = np.full(centres.shape, np.nan)
    full = count > 0
    r[full] = np.abs(csum[hi[full]] - csum[lo[full]]) / count[full]
    return centres, r


class Convergence(NamedTuple):
    """When the wave has formed: ``time`` [s] (a window centre, as in
    :func:`coherence_over_time`) and ``cycles`` = (time - times[0]) / stepping period;
    both ``None`` if the windowed R never stays above the threshold to the end."""

    time: float | None
    cycles: float | None


def convergence_time(h: GaitHistory, threshold: float = 0.9, window_cycles: float = 2.0) -> Convergence:
    """First time after which the windowed coherence of both sides stays >= ``threshold``.

    Uses :func:`coherence_over_time` (``window_cycles`` wide, a quarter period apart) on
    both sides: the result is the first window centre from which every later window, on
    the left and on the right, has R >= threshold (an empty window counts as below).

    Returns:
        :class:`Convergence` ``(time [s], cycles)``; ``(None, None)`` if the last window
        is below the threshold, or there is no window at all.
    """
    t, r_left = coherence_over_time(h, 0, window_cycles)
    _, r_right = coherence_over_time(h, 1, window_cycles)
    good = (np.nan_to_num(r_left, nan=-1.0) >= threshold) & (np.nan_to_num(r_right, nan=-1.0) >= threshold)
    if good.size == 0 or not good[-1]:
        return Convergence(None, None)
    bad = np.flatnonzero(~good)
    first = int(bad[-1]) + 1 if bad.size else 0
    time = float(t[first])
    return Convergence(time, (time - float(h.times[0])) / stepping_period(h))


@dataclass(frozen=True)
class LeftRightPhase:
    """Phase between the two legs of each pair.

    Attributes:
        phases: N arrays (one per section k) of the phase of the right leg at the left
            leg's touch-downs [cycles, in [0, 1)]; 0 = in phase, 0.5 = anti-phase.
        mean: (N,) float64, circular mean of each section's phases, in [0, 1); nan for a
            section without samples.
        median_abs: median over all sections and cycles of |dphi| after wrapping dphi to
            [-0.5, 0.5) [cycles]: ~0 for pairs in phase, ~0.5 in anti-phase; nan without
            samples.
    """

    phases: list[np.ndarray]
    mean: np.ndarray
    median_abs: float


def left_right_phase(h: GaitHistory) -> LeftRightPhase:
    """Phase of the right leg at the touch-downs of the left leg of the same section
    (:func:`relative_phase` with the right leg as reference); see :class:`LeftRightPhase`."""
    down = touchdowns(h)
    phases = [relative_phase(down[1][k], down[0][k])[1] for k in range(h.sections)]
    mean = np.full(h.sections, np.nan)
    for k, p in enumerate(phases):
        if p.size:
            mean[k] = (np.angle(np.exp(2j * np.pi * p).mean()) / (2 * np.pi)) % 1.0
    pooled = np.concatenate(phases)
    wrapped = (pooled + 0.5) % 1.0 - 0.5
    median_abs = float(np.median(np.abs(wrapped))) if pooled.size else float("nan")
    return LeftRightPhase(phases, mean, median_abs)


@dataclass(frozen=True)
class DutyFactor:
    """Fraction of time in stance.

    Attributes:
        per_leg: (2, N) float64 in [0, 1], indexed [side, k]: total stance time (from
            :func:`stance_intervals`) / duration of the history.
        mean: mean of ``per_leg`` over all legs.
    Both are nan for a single-sample history.
    """

    per_leg: np.ndarray
    mean: float


def duty_factor(h: GaitHistory) -> DutyFactor:
    """Duty factor of every leg and the mean over legs (see :class:`DutyFactor`)."""
    if h.duration <= 0:
        return DutyFactor(np.full((2, h.sections), np.nan), float("nan"))
    per_leg = (
        np.array([[float(np.sum(ends - starts)) for starts, ends in row] for row in stance_intervals(h)]) / h.duration
    )
    return DutyFactor(per_leg, float(per_leg.mean()))


@dataclass(frozen=True)
class Speed:
    """Mean forward speed of the body centre.

    Attributes:
        m_per_s: [m/s].
        body_lengths_per_s: m_per_s / body length, body length = (N - 1) * L [1/s].
        body_lengths_per_cycle: body lengths per stepping period.
    A figure that cannot be computed (single sample, N = 1, unknown period) is nan.
    """

    m_per_s: float
    body_lengths_per_s: float
    body_lengths_per_cycle: float


def speed(h: GaitHistory) -> Speed:
    """Mean forward speed of the body centre (mean of the node positions).

    Between consecutive samples, the centre's displacement is projected on the forward
    direction, the horizontal unit vector from tail node to head node (averaged over the
    two samples); the sum over the history divided by its duration is the speed. It
    follows the body through turns, and is negative when the body backs up.
    """
    nan = float("nan")
    if h.duration <= 0 or h.sections < 2:
        return Speed(nan, nan, nan)
    centre = h.positions.mean(axis=1)[:, :2]  # (T, 2)
    chord = h.positions[:, 0, :2] - h.positions[:, -1, :2]
    chord = 0.5 * (chord[1:] + chord[:-1])  # (T-1, 2)
    norm = np.linalg.norm(chord, axis=1)
    forward = np.divide(chord, norm[:, None], out=np.zeros_like(chord), where=norm[:, None] > 0)
    v = float(np.sum(np.diff(centre, axis=0) * forward)) / h.duration
    per_s = v / h.body_length
    return Speed(v, per_s, per_s * stepping_period(h))


def _collisions_at(h: GaitHistory, t: np.ndarray) -> np.ndarray:
    """Total collision count (all legs) at the last sample at or before each time in ``t``
    (the first sample for earlier times)."""
    total = h.collisions.sum(axis=(1, 2))
    i = np.clip(np.searchsorted(h.times, t, side="right") - 1, 0, h.times.size - 1)
    return total[i]


def collisions_per_leg_per_cycle(h: GaitHistory, t_start: float | None = None, t_end: float | None = None) -> float:
    """Leg-leg collision events per leg per stepping cycle in ``[t_start, t_end]`` [s]
    (``None`` = start / end of the history; clipped to it).

    The increase of the cumulative counters summed over all 2N legs (each leg of a
    colliding pair counts its own event), divided by 2N and by the window's length in
    stepping periods. nan for an empty window or an unknown period.
    """
    lo = h.times[0] if t_start is None else max(float(t_start), float(h.times[0]))
    hi = h.times[-1] if t_end is None else min(float(t_end), float(h.times[-1]))
    period = stepping_period(h)
    if not (hi > lo and np.isfinite(period)):
        return float("nan")
    events = _collisions_at(h, np.array([hi]))[0] - _collisions_at(h, np.array([lo]))[0]
    return float(events) / (2 * h.sections * (hi - lo) / period)


def collision_rate_over_time(
    h: GaitHistory, window_cycles: float = 2.0, step_cycles: float = 0.25
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`collisions_per_leg_per_cycle` in a sliding window on the grid of
    :func:`coherence_over_time`.

    Returns:
        ``(t, rate)``: window centres [s] and collisions per leg per cycle, both (W,).
    """
    centres, width = _window_grid(h, window_cycles, step_cycles)
    events = _collisions_at(h, centres + width / 2) - _collisions_at(h, centres - width / 2)
    return centres, events / (2 * h.sections * window_cycles)


def _plain(x: float | None) -> float | None:
    """A JSON-safe float: None for None, nan and inf."""
    return float(x) if x is not None and np.isfinite(x) else None


def summary(h: GaitHistory, last_cycles: float = 8, threshold: float = 0.9) -> dict[str, Any]:
    """All the gait figures in one JSON-serialisable dict of floats, ints, strings, bools
    and ``None`` (which stands for any figure that is nan, inf or undefined).

    The wave figures (``R_*``, ``lag_*``, ``direction_*``, ``legs_per_wave_*``) and
    ``collisions_per_leg_per_cycle_last`` use the last ``last_cycles`` stepping periods of
    the history; ``coherent`` is True when R >= ``threshold`` on both sides there.
    Units: seconds, Hz, m/s, cycles; lags and phases in cycles.
    """
    freq = stepping_frequency(h)
    t_start = h.times[-1] - last_cycles * freq.period if np.isfinite(freq.period) else None
    waves = [coherence(h, side, t_start=t_start) for side in (0, 1)]
    conv = convergence_time(h, threshold=threshold)
    duty = duty_factor(h)
    v = speed(h)
    out: dict[str, Any] = {
        "segments": h.sections,
        "duration_s": h.duration,
        "frequency_hz": _plain(freq.frequency),
        "period_s": _plain(freq.period),
        "duty_factor": _plain(duty.mean),
        "speed_m_per_s": _plain(v.m_per_s),
        "speed_body_lengths_per_s": _plain(v.body_lengths_per_s),
        "speed_body_lengths_per_cycle": _plain(v.body_lengths_per_cycle),
        "left_right_median_abs_phase": _plain(left_right_phase(h).median_abs),
        "last_cycles": float(last_cycles),
    }
    for name, w in zip(SIDES, waves):
        out[f"R_{name}"] = _plain(w.R)
        out[f"lag_{name}"] = _plain(w.mean_lag)
        out[f"direction_{name}"] = w.direction
        out[f"legs_per_wave_{name}"] = _plain(w.legs_per_wave)
        out[f"wave_samples_{name}"] = w.samples
    out["coherent"] = bool(all(np.isfinite(w.R) and w.R >= threshold for w in waves))
    out["convergence_time_s"] = _plain(conv.time)
    out["convergence_cycles"] = _plain(conv.cycles)
    out["collisions_per_leg_per_cycle"] = _plain(collisions_per_leg_per_cycle(h))
    out["collisions_per_leg_per_cycle_last"] = _plain(collisions_per_leg_per_cycle(h, t_start=t_start))
    return out
