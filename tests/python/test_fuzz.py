"""Property-based fuzzing of the public Python API (issue 11).

Every public constructor, setter and method is called with values of many kinds: floats
(nan, inf, huge, subnormal, negative), ints (huge, beyond 64 bits), NumPy scalars and arrays
of every dtype (bool, uint64, long double, complex, object, text, datetime), strings, None,
lists of wrong lengths, nested lists, odd objects, and state blobs (truncated, bit-flipped,
random, a valid blob with values changed). The properties, for every case:

- nothing crashes or hangs the process;
- a refusal is a ValueError or TypeError (SimulationError from step()) whose message
  names the field (an argument or parameter name), never pybind11's generic
  "incompatible function arguments" or "Unable to cast";
- anything accepted is valid: stored as given, and a world made from it steps a few steps
  with finite positions or raises SimulationError cleanly; a call that "succeeds" with only a
  warning (a complex array losing its imaginary part) counts as accepted invalid.

How it runs. The properties are the `fuzz_*` functions below (hypothesis, not collected by
pytest by name). `test_fuzz_properties` runs them all in a child pytest process, so that a
crash (a segfault kills the process) is reported as a failure of that one test rather than
killing the whole suite; the cases known to crash the process are marked `crash_prone(D...)`
and each runs in a child of its own (`test_crash_prone`), so that the others still run. A
property that meets only known failures (`KNOWN`, by issue number) ends as
XFAIL naming them; any other failure fails. The default profile is short (CI); `pytest
--long` (or MILLIPEDE_FUZZ_LONG=1) runs >= 600 cases per property.

The counting harness, `python tests/python/test_fuzz.py [--long] [--cases N]`, runs every
property (the crash-prone ones too) in child processes that report each case, restarts a
child that crashed, and prints: cases run, crashes, hangs, invalid inputs accepted,
refusals without the field named.
"""

from __future__ import annotations

import collections
import decimal
import fractions
import json
import math
import operator
import os
import re
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import seed as hypothesis_seed
from hypothesis import strategies as st

import millipede as mp

HERE = Path(__file__).resolve()
UNDER_ASAN = "asan" in os.environ.get("LD_PRELOAD", "")
LONG = os.environ.get("MILLIPEDE_FUZZ_LONG") == "1"
CHILD = os.environ.get("MILLIPEDE_FUZZ_CHILD") == "1"
COUNTING = os.environ.get("MILLIPEDE_FUZZ_COUNT") == "1"
EXAMPLES = int(os.environ.get("MILLIPEDE_FUZZ_EXAMPLES", "600" if LONG else "30"))
# CI: the same cases every run (derandomized, no example database); --long: new cases each run,
# failures kept in .hypothesis/ and replayed first
DERANDOMIZE = not LONG and not COUNTING
SETTINGS = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=DERANDOMIZE,
    suppress_health_check=list(HealthCheck),
    database=None if DERANDOMIZE or COUNTING else settings.default.database,
)

if (CHILD or COUNTING) and not UNDER_ASAN:
    # an unchecked size is a MemoryError here, not the machine's memory exhausted (D14, D15)
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))

# --- known failures, by property: (category, pattern, label) ---------------------------
# category: "unnamed" (a refusal without the field named, or pybind11's generic message),
# "wrong_error" (not ValueError/TypeError), "invalid" (accepted invalid input). A failure
# is known when the pattern is found in "<case> -> <detail>"; any other fails the property.
KNOWN: dict[str, list[tuple[str, str, str]]] = {
    # none today: D1-D20 of issue 11 and N4-N6 found after them are fixed (fuzz-findings.md:
    # 15,094 cases before, 16,901 after with 0 crashes). Add an entry here, with the issue's
    # number, for a failure found and not fixed yet.
}

# the properties that crash the process today: each runs in a child of its own
CRASH_PRONE: dict[str, str] = {}


def crash_prone(reason):
    def mark(f):
        CRASH_PRONE[f.__name__] = reason
        return f

    return mark


# --- outcomes ------------------------------------------------------------------------

GENERIC = ("incompatible function arguments", "incompatible constructor arguments", "Unable to cast")
CATEGORIES = ("accepted", "refused", "unnamed", "wrong_error", "invalid")


class Invalid(Exception):
    """An accepted input that left something invalid."""


class Tally:
    def __init__(self):
        self.counts = collections.Counter()
        self.known = collections.defaultdict(list)  # D-number -> examples
        self.target = ""

    def reset(self, target):
        self.target = target
        self.known.clear()


TALLY = Tally()


def emit(record):
    if COUNTING:
        sys.stdout.write(json.dumps(record) + "\n")
        sys.stdout.flush()


def short(value, n=160):
    try:
        text = repr(value)
    except Exception as e:  # noqa: BLE001 - a repr that raises is itself a case
        text = f"<repr raised {type(e).__name__}>"
    return text if len(text) <= n else text[: n - 20] + "..." + text[-17:]


def record(category, label, detail=""):
    TALLY.counts[category] += 1
    emit({"case": category, "label": label, "detail": detail[:300]})
    if category in ("accepted", "refused"):
        return category
    known = next(
        (
            lab
            for cat, pattern, lab in KNOWN.get(TALLY.target, [])
            if cat == category and re.search(pattern, f"{label} -> {detail}")
        ),
        None,
    )
    if known:
        TALLY.known[known].append(f"{label}: {detail}")
        return category
    if not COUNTING:
        raise AssertionError(f"{category}: {label}: {detail}")
    return category


def outcome(call, label, fields, valid=None, simulation_ok=False, misuse_ok=False):
    """Runs call() and classifies it (see the module docstring). `fields`: names of which a
    refusal must contain one. `valid(result)` raises Invalid if an accepted result is not.
    misuse_ok: a RuntimeError naming a field is a right refusal too (a call made at the
    wrong time, not a bad value: a BrainControl kept past its control() call)."""
    emit({"begin": label})
    refusals = (ValueError, TypeError, RuntimeError) if misuse_ok else (ValueError, TypeError)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = call()
        except mp.SimulationError as e:
            if simulation_ok:
                return record("refused", label)
            return record("wrong_error", label, f"SimulationError: {e}")
        except refusals as e:
            if isinstance(e, RecursionError):
                return record("wrong_error", label, f"RecursionError: {str(e)[:200]}")
            msg = str(e)
            if any(g in msg for g in GENERIC):
                return record("unnamed", label, f"{type(e).__name__}: {msg[:200]}")
            if not any(f in msg for f in fields):
                return record("unnamed", label, f"{type(e).__name__}: {msg[:200]} (fields {fields})")
            return record("refused", label)
        except Exception as e:  # noqa: BLE001 - any other type is the finding
            return record("wrong_error", label, f"{type(e).__name__}: {str(e)[:200]}")
        accepted_warnings = [w for w in caught if not issubclass(w.category, DeprecationWarning)]
    if accepted_warnings:
        return record("invalid", label, f"accepted with only a warning: {accepted_warnings[0].message}")
    if valid is not None:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                valid(result)
        except Invalid as e:
            return record("invalid", label, str(e))
        except mp.SimulationError:
            pass
        except Exception as e:  # noqa: BLE001 - what was taken cannot even be checked
            return record("invalid", label, f"the check of the accepted result raised {type(e).__name__}: {e}")
    return record("accepted", label)


def steps_cleanly(world, n=3):
    """A world that took an input steps with finite positions or raises SimulationError."""
    try:
        world.step(n)
    except mp.SimulationError:
        pass
    for m in world.millipedes:
        if not (np.isfinite(m.positions).all() and np.isfinite(m.velocities).all()):
            raise Invalid(f"non-finite state after stepping (positions {m.positions[0]}, t={world.time})")


def same_number(stored, given):
    """Whether a stored field is the value given, converted without loss of meaning."""
    try:
        want = float(given) if not isinstance(given, (bool, np.bool_)) else bool(given)
    except (TypeError, ValueError, OverflowError):
        return False
    if isinstance(stored, bool) or isinstance(given, (bool, np.bool_)):
        return type(stored) is bool and isinstance(given, (bool, np.bool_)) and stored == bool(given)
    if type(stored) is int:
        try:
            return operator.index(given) == stored
        except TypeError:
            return False
    return stored == want or (math.isnan(stored) and math.isnan(want))


# --- values of many kinds --------------------------------------------------------------

NAN, INF = math.nan, math.inf
SPECIAL_FLOATS = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    NAN,
    -NAN,
    INF,
    -INF,
    1e308,
    -1e308,
    1.7976931348623157e308,
    5e-324,
    -5e-324,
    2.2250738585072014e-308,
    1e-300,
    1e300,
    1e30,
    1e-30,
    1e9,
    1e-9,
]
SPECIAL_INTS = [
    0,
    1,
    -1,
    2,
    3,
    2**31 - 1,
    2**31,
    -(2**31),
    -(2**31) - 1,
    2**32,
    2**53 + 1,
    2**63 - 1,
    2**63,
    -(2**63),
    -(2**63) - 1,
    2**64 - 1,
    2**64,
    10**400,
    -(10**400),
]
NUMPY_NUMBER_TYPES = [
    np.bool_,
    np.int8,
    np.int16,
    np.int32,
    np.int64,
    np.uint8,
    np.uint16,
    np.uint32,
    np.uint64,
    np.float16,
    np.float32,
    np.float64,
    np.longdouble,
    np.complex64,
    np.complex128,
    np.clongdouble,
]
ARRAY_DTYPES = [
    np.bool_,
    np.int8,
    np.int32,
    np.int64,
    np.uint8,
    np.uint64,
    np.float16,
    np.float32,
    np.float64,
    np.longdouble,
    np.complex64,
    np.complex128,
    object,
    "U3",
    "S3",
    "datetime64[s]",
    "timedelta64[s]",
]

floats = st.one_of(st.floats(), st.sampled_from(SPECIAL_FLOATS), st.floats(-1e3, 1e3))
ints = st.one_of(st.integers(-10, 100), st.sampled_from(SPECIAL_INTS), st.integers())


def to_numpy(args):
    kind, v = args
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return kind(v)
        except (OverflowError, ValueError, TypeError):
            return kind(0)


numpy_scalars = st.one_of(
    st.tuples(st.sampled_from(NUMPY_NUMBER_TYPES), st.one_of(floats, ints)).map(to_numpy),
    st.sampled_from(
        [
            np.str_("1.0"),
            np.bytes_(b"1"),
            np.datetime64("2020-01-01"),
            np.timedelta64(5, "s"),
            np.void(b"ab"),
            np.longdouble("1e4000"),
            np.longdouble("-1e-4000"),
            np.float64("nan"),
        ]
    ),
)


class WeirdFloat:
    def __float__(self):
        raise RuntimeError("__float__ raised")


class WeirdIndex:
    def __index__(self):
        return 10**30


class LyingSequence:
    """Says it has 3 items and fails on the second."""

    def __len__(self):
        return 3

    def __getitem__(self, i):
        if i >= 1:
            raise IndexError(i)
        return 0.0


class FloatSub(float):
    pass


class IntSub(int):
    pass


weird = st.sampled_from(
    [
        object(),
        fractions.Fraction(1, 3),
        decimal.Decimal("1.5"),
        decimal.Decimal("nan"),
        WeirdFloat(),
        WeirdIndex(),
        LyingSequence(),
        FloatSub(0.5),
        IntSub(3),
        FloatSub("nan"),
        Ellipsis,
        NotImplemented,
        int,
        print,
        range(3),
        iter([1.0, 2.0, 3.0]),
        memoryview(b"abc"),
        bytearray(b"abc"),
        type("X", (), {})(),
    ]
)
text = st.one_of(
    st.text(max_size=6),
    st.sampled_from(["", "nan", "1", "1e3", "implicit", "explicit", "native", "bullet", "abc", "\ud800", "0" * 50]),
)


def arrays(shapes=None):
    shapes = (
        shapes
        if shapes is not None
        else st.one_of(
            st.just(()),
            st.tuples(st.integers(0, 4)),
            st.tuples(st.integers(0, 4), st.integers(0, 4)),
            st.tuples(st.integers(0, 2), st.integers(0, 2), st.integers(0, 3)),
        )
    )
    return st.tuples(st.sampled_from(ARRAY_DTYPES), shapes, st.one_of(floats, st.just(1.0))).map(make_array)


def make_array(args):
    dtype, shape, fill = args
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        base = np.arange(int(np.prod(shape, dtype=np.int64)), dtype=float).reshape(shape) * 0.01
        if math.isfinite(fill) and fill != 1.0:
            base = base + fill
        elif not math.isfinite(fill) and base.size:
            base.flat[0] = fill
        try:
            return base.astype(dtype)
        except (ValueError, TypeError, OverflowError):
            return np.zeros(shape, dtype=dtype)


scalars = st.one_of(
    floats, ints, numpy_scalars, st.booleans(), st.none(), st.complex_numbers(), text, st.binary(max_size=4), weird
)
anything = st.recursive(
    st.one_of(scalars, arrays()),
    lambda inner: st.one_of(
        st.lists(inner, max_size=5),
        st.tuples(inner, inner, inner),
        st.dictionaries(st.text(max_size=3), inner, max_size=3),
        st.frozensets(st.integers(), max_size=3),
    ),
    max_leaves=8,
)


def vec(n, near=0.0, scale=1.0):
    """n real numbers (often plausible), or anything."""
    good = st.lists(st.floats(-scale, scale).map(lambda x: near + x), min_size=n, max_size=n)
    return st.one_of(
        good,
        good.map(tuple),
        good.map(np.array),
        st.lists(st.one_of(floats, numpy_scalars, ints), min_size=n, max_size=n),
        st.lists(floats, min_size=0, max_size=n + 2),
        anything,
    )


def near(default, kind):
    """Values of a field near its default, of the field's kind, in every spelling."""
    if kind is bool:
        return st.one_of(st.booleans(), st.booleans().map(np.bool_))
    if kind is str:
        return st.sampled_from(["implicit", "implicit_scalar", "explicit", "bdf2", "native", "bullet", "Implicit", ""])
    if kind is int:
        base = st.integers(max(-2, default - 25), default + 40)
        return st.one_of(base, base.map(np.int64), base.map(np.int32), base.filter(lambda v: v >= 0).map(np.uint16))
    scaled = st.tuples(st.integers(-3, 3), st.sampled_from([1.0, -1.0, 0.5, 2.0, 0.0])).map(
        lambda t: default * t[1] * 10.0 ** t[0] if default else t[1] * 10.0 ** t[0]
    )
    return st.one_of(scaled, scaled.map(np.float32), scaled.map(np.float64), st.sampled_from([0.0, -0.0]))


def field_values(default):
    kind = type(default)
    return st.one_of(near(default, kind), near(default, kind), anything)


MP_DEFAULTS = mp.MillipedeParams().to_dict()
WP_DEFAULTS = mp.WorldParams().to_dict()


def draw_kwargs(data, defaults, physics=False, max_fields=4):
    names = data.draw(st.lists(st.sampled_from(sorted(defaults)), min_size=1, max_size=max_fields, unique=True))
    kw = {}
    for name in names:
        if physics:
            kw[name] = data.draw(
                near(defaults[name], type(defaults[name])) if name != "segments" else st.integers(2, 60), label=name
            )
        else:
            kw[name] = data.draw(field_values(defaults[name]), label=name)
    return kw


def stored_as_given(obj, kw):
    for name, value in kw.items():
        stored = getattr(obj, name)
        if isinstance(stored, str):
            if stored != value:
                raise Invalid(f"{name}: stored {stored!r}, given {short(value)}")
        elif not same_number(stored, value):
            raise Invalid(f"{name}: stored {stored!r}, given {short(value)} ({type(value).__name__})")
        if isinstance(stored, float) and not math.isfinite(stored) and name != "ground_height":
            raise Invalid(f"{name}: non-finite {stored} accepted")


SMALL = dict(segments=6)


def small_world(params=None, **millipede):
    w = mp.World(params or mp.WorldParams())
    w.add_millipede(mp.MillipedeParams(**(millipede or SMALL)), position=(0.0, 0.0))
    return w


# --- parameters --------------------------------------------------------------------------


@SETTINGS
@given(st.data())
def fuzz_millipede_params(data):
    kw = draw_kwargs(data, MP_DEFAULTS)
    outcome(
        lambda: mp.MillipedeParams(**kw),
        f"MillipedeParams(**{short(kw)})",
        list(kw),
        valid=lambda p: stored_as_given(p, kw),
    )


@SETTINGS
@given(st.data())
def fuzz_millipede_params_physics(data):
    """Accepted parameters near their defaults make a body that steps cleanly."""
    kw = draw_kwargs(data, MP_DEFAULTS, physics=True)
    kw.setdefault("segments", 6)

    def valid(p):
        w = mp.World()
        w.add_millipede(p)
        steps_cleanly(w, 5)

    outcome(lambda: mp.MillipedeParams(**kw), f"MillipedeParams(**{short(kw)}) + step", list(kw), valid=valid)


@SETTINGS
@given(st.data())
def fuzz_params_setattr_replace_pickle(data):
    cls, defaults = data.draw(st.sampled_from([(mp.MillipedeParams, MP_DEFAULTS), (mp.WorldParams, WP_DEFAULTS)]))
    kw = draw_kwargs(data, defaults)
    name, value = next(iter(kw.items()))
    p = cls()

    def setattr_call():
        setattr(p, name, value)
        return p

    def valid_set(q):
        stored_as_given(q, {name: value})

    got = outcome(setattr_call, f"{cls.__name__}.{name} = {short(value)}", [name], valid=valid_set)
    if got != "accepted" and got != "invalid" and p != cls():
        record("invalid", f"{cls.__name__}.{name} = {short(value)}", "a refused value changed the field")
    outcome(
        lambda: cls().replace(**kw),
        f"{cls.__name__}.replace(**{short(kw)})",
        list(kw),
        valid=lambda q: stored_as_given(q, kw),
    )
    state = dict(defaults) | kw
    if data.draw(st.booleans()):
        state[data.draw(st.text(max_size=4))] = data.draw(anything)

    def setstate():
        q = cls.__new__(cls)
        q.__setstate__(state)
        return q

    outcome(
        setstate,
        f"{cls.__name__}.__setstate__({short(kw)})",
        list(state) + [repr(k) for k in state] + ["__setstate__"],
        valid=lambda q: stored_as_given(q, kw),
    )


@SETTINGS
@given(st.data())
def fuzz_world_params(data):
    kw = draw_kwargs(data, WP_DEFAULTS)
    outcome(
        lambda: mp.WorldParams(**kw), f"WorldParams(**{short(kw)})", list(kw), valid=lambda p: stored_as_given(p, kw)
    )


@SETTINGS
@given(st.data())
def fuzz_world_params_physics(data):
    kw = draw_kwargs(data, WP_DEFAULTS, physics=True, max_fields=3)
    kw.pop("backend", None)

    def valid(p):
        w = small_world(p)
        steps_cleanly(w, 5)

    outcome(lambda: mp.WorldParams(**kw), f"WorldParams(**{short(kw)}) + step", list(kw), valid=valid)


# --- shapes ------------------------------------------------------------------------------


def shape_strategy():
    size = st.one_of(st.floats(0.001, 0.2), floats, numpy_scalars, anything)
    return st.one_of(
        st.tuples(
            st.just(mp.Box),
            st.fixed_dictionaries(
                {"center": vec(3, 0.1, 0.2), "half_extents": vec(3, 0.03, 0.02)},
                optional={"yaw": st.one_of(floats, anything)},
            ),
        ),
        st.tuples(st.just(mp.Sphere), st.fixed_dictionaries({"center": vec(3, 0.1, 0.2), "radius": size})),
        st.tuples(
            st.just(mp.Cylinder), st.fixed_dictionaries({"center": vec(3, 0.1, 0.2), "radius": size, "height": size})
        ),
    )


def valid_shape(shape):
    import pickle

    back = pickle.loads(pickle.dumps(shape))
    if repr(back) != repr(shape):
        raise Invalid(f"pickle round trip {back!r} != {shape!r}")
    values = [getattr(shape, a) for a in ("center", "half_extents", "yaw", "radius", "height") if hasattr(shape, a)]
    if not all(np.isfinite(v).all() for v in values):
        raise Invalid(f"non-finite shape accepted: {shape!r}")
    d, n = mp.signed_distance(shape, (0.3, 0.2, 0.1))
    # a distance beyond ~1e154 m may overflow to inf as it is computed (N3); nan never
    far = max([float(np.max(np.abs(v))) for v in values] + [0.0]) > 1e150
    if math.isnan(d) or np.isnan(n).any() or (not far and not (math.isfinite(d) and np.isfinite(n).all())):
        raise Invalid(f"signed_distance {d}, {n}")
    w = small_world()
    w.add_obstacle(shape)
    steps_cleanly(w, 3)


@SETTINGS
@given(shape_strategy())
def fuzz_shapes(case):
    cls, kw = case
    outcome(lambda: cls(**kw), f"{cls.__name__}(**{short(kw)})", list(kw), valid=valid_shape)


V3 = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]]


def mesh_arrays():
    good_v = st.sampled_from(ARRAY_DTYPES).map(
        lambda d: make_array((d, (4, 3), 1.0)) if d is not object else np.array(V3, dtype=object)
    )
    tri = st.lists(st.lists(st.integers(-1, 4), min_size=3, max_size=3), min_size=0, max_size=3)
    good_t = st.tuples(tri, st.sampled_from(ARRAY_DTYPES)).map(lambda t: safe_astype(t[0], t[1]))
    return (
        st.one_of(good_v, st.just(V3), arrays(), anything),
        st.one_of(good_t, st.just([[0, 1, 2], [0, 1, 3]]), tri, arrays(), anything),
    )


def safe_astype(values, dtype):
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return np.array(values, dtype=np.int64).reshape(-1, 3).astype(dtype)
        except (ValueError, TypeError, OverflowError):
            return values


@SETTINGS
@given(*mesh_arrays())
def fuzz_mesh(vertices, triangles):
    def valid(m):
        if not np.isfinite(m.vertices).all() or m.triangles.min() < 0 or m.triangles.max() >= len(m.vertices):
            raise Invalid(f"bad mesh accepted {m.vertices}, {m.triangles}")
        valid_shape(m)

    outcome(
        lambda: mp.Mesh(vertices=vertices, triangles=triangles),
        f"Mesh(vertices={short(vertices)}, triangles={short(triangles)})",
        ["vertices", "triangles"],
        valid=valid,
    )


@SETTINGS
@given(st.one_of(st.just(mp.Sphere(center=(0, 0, 0), radius=0.1)), anything), vec(3, 0.0, 1.0))
def fuzz_signed_distance(shape, point):
    def valid(r):
        d, n = r
        far = float(np.max(np.abs(np.asarray(point, dtype=float)))) > 1e150
        if math.isnan(d) or np.isnan(n).any() or (not far and not (math.isfinite(d) and np.isfinite(n).all())):
            raise Invalid(f"non-finite distance {d} {n}")

    outcome(
        lambda: mp.signed_distance(shape, point),
        f"signed_distance({short(shape)}, {short(point)})",
        ["shape", "point"],
        valid=valid,
    )


# --- the world ---------------------------------------------------------------------------


@SETTINGS
@given(st.one_of(st.none(), st.just(mp.WorldParams(dt=1e-3)), anything))
def fuzz_world(params):
    outcome(lambda: mp.World(params), f"World({short(params)})", ["params"])


@SETTINGS
@given(
    st.one_of(st.none(), st.just(mp.MillipedeParams(segments=5)), anything),
    vec(2, 0.0, 1.0) | vec(3, 0.02, 0.01),
    st.one_of(st.floats(-7, 7), floats, anything),
    st.one_of(st.booleans(), anything),
    st.one_of(st.booleans(), anything),
)
def fuzz_add_millipede(params, position, heading, random_legs, brain):
    w = mp.World()

    def valid(m):
        if m.segments > 200:
            return
        if not isinstance(random_legs, (bool, np.bool_)) or not isinstance(brain, (bool, np.bool_)):
            raise Invalid(f"a bool argument took {short(random_legs)}, {short(brain)}")
        steps_cleanly(w, 3)

    outcome(
        lambda: w.add_millipede(params, position=position, heading=heading, random_legs=random_legs, brain=brain),
        f"add_millipede({short(params)}, position={short(position)}, heading={short(heading)}, "
        f"random_legs={short(random_legs)}, brain={short(brain)})",
        ["params", "position", "heading", "random_legs", "brain"],
        valid=valid,
    )


@SETTINGS
@given(vec(2, 0.0, 1.0), st.one_of(st.floats(0.01, 10), floats, numpy_scalars, anything))
def fuzz_add_food(position, amount):
    w = small_world()

    def valid(food_id):
        f = next(f for f in w.food if f.id == food_id)
        if not (np.isfinite(f.position).all() and f.amount > 0 and math.isfinite(f.amount)):
            raise Invalid(f"bad food {f!r}")
        steps_cleanly(w, 3)

    outcome(
        lambda: w.add_food(position, amount),
        f"add_food({short(position)}, {short(amount)})",
        ["position", "amount"],
        valid=valid,
    )


@SETTINGS
@given(st.one_of(shape_strategy().map(lambda c: safe_shape(*c)), anything))
def fuzz_add_obstacle(shape):
    w = small_world()
    outcome(
        lambda: w.add_obstacle(shape), f"add_obstacle({short(shape)})", ["shape"], valid=lambda _: steps_cleanly(w, 3)
    )


def safe_shape(cls, kw):
    try:
        return cls(**kw)
    except (TypeError, ValueError):
        return cls.__name__


def heights_strategy():
    plausible = st.tuples(st.integers(2, 5), st.integers(2, 5), st.floats(-0.02, 0.02)).map(
        lambda t: np.full((t[0], t[1]), t[2]) + np.linspace(0, 0.01, t[1])
    )
    return st.one_of(
        plausible,
        plausible.map(lambda a: a.astype(np.float32)),
        plausible.map(lambda a: a.tolist()),
        arrays(),
        anything,
    )


@SETTINGS
@given(
    heights_strategy(),
    st.one_of(st.floats(0.01, 0.5), floats, numpy_scalars, anything),
    st.one_of(st.just((0.0, 0.0)), vec(2, 0.0, 1.0)),
)
def fuzz_height_field(heights, spacing, origin):
    w = mp.World()

    def valid(_):
        for x, y in [(0.0, 0.0), (0.05, 0.07), (-3.0, 2.0), (100.0, -100.0)]:
            z = w.ground_height_at(x, y)
            if not math.isfinite(z):
                raise Invalid(f"ground_height_at({x}, {y}) = {z}")
        w.add_millipede(mp.MillipedeParams(**SMALL))
        steps_cleanly(w, 3)

    outcome(
        lambda: w.set_height_field(heights, spacing, origin),
        f"set_height_field({short(heights)}, {short(spacing)}, {short(origin)})",
        ["heights", "spacing", "origin", "height_field"],
        valid=valid,
    )


@SETTINGS
@given(
    st.one_of(st.floats(-10, 10), floats, numpy_scalars, anything),
    st.one_of(st.floats(-10, 10), floats, anything),
    st.booleans(),
)
def fuzz_ground_height_at(x, y, terrain):
    """Finite points on a terrain, anything on the plane (non-finite points on a terrain: D1)."""
    w = mp.World()
    if terrain:
        w.set_height_field(np.zeros((3, 3)), 0.1)
        if not (isinstance(x, float) and isinstance(y, float) and abs(x) < 1e6 and abs(y) < 1e6):
            x, y = 0.05, 0.05

    def valid(z):
        if not math.isfinite(z):
            raise Invalid(f"ground height {z}")

    outcome(
        lambda: w.ground_height_at(x, y),
        f"ground_height_at({short(x)}, {short(y)}), terrain={terrain}",
        ["x", "y"],
        valid=valid,
    )


@SETTINGS
@given(
    st.one_of(st.sampled_from([NAN, INF, -INF, 1e300, -1e300, 1e19, -1e19]), floats),
    st.one_of(st.sampled_from([NAN, 0.0, 1e300]), floats),
)
def fuzz_ground_height_at_terrain_any_point(x, y):
    w = mp.World()
    w.set_height_field(np.zeros((3, 3)), 0.1)

    def valid(z):
        if not math.isnan(x) and not math.isnan(y) and not math.isfinite(z):
            raise Invalid(f"ground height {z}")

    outcome(lambda: w.ground_height_at(x, y), f"terrain ground_height_at({x!r}, {y!r})", ["x", "y"], valid=valid)


@SETTINGS
@given(
    st.one_of(st.integers(-2, 2), ints, anything),
    st.one_of(st.integers(-2, 50), ints, anything),
    st.one_of(st.floats(-1, 100), st.sampled_from([NAN, INF, -1.0, 0.0]), numpy_scalars, anything),
)
def fuzz_add_recorder(millipede, every, seconds):
    w = small_world()

    def valid(r):
        steps_cleanly(w, 25)
        if r.samples < 1 or r.positions.shape != (r.samples, 6, 3) or not np.isfinite(r.positions).all():
            raise Invalid(f"recorder {r.samples} samples, {r.positions.shape}")

    outcome(
        lambda: w.add_recorder(millipede, every, seconds),
        f"add_recorder({short(millipede)}, {short(every)}, {short(seconds)})",
        ["millipede", "every", "seconds"],
        valid=valid,
    )


def long_run(n):
    """Whether step(n) would be taken and run long (the fuzz keeps to short runs)."""
    try:
        return 1000 < operator.index(n) < 2**63
    except TypeError:
        return False


@SETTINGS
@given(
    st.one_of(st.integers(-5, 30), st.integers(-5, 30).map(np.int64), ints, floats, anything).filter(
        lambda n: not long_run(n)
    )
)
def fuzz_step(n):
    w = small_world()
    before = w.step_count

    def valid(_):
        if w.step_count != before + int(n):
            raise Invalid(f"step({n!r}) took {w.step_count - before} steps")
        steps_cleanly(w, 1)

    outcome(lambda: w.step(n), f"step({short(n)})", ["n", "step"], valid=valid, simulation_ok=True)


@SETTINGS
@given(st.data())
def fuzz_millipede_methods(data):
    w = small_world()
    m = w.millipedes[0]
    arr = st.one_of(
        st.just(np.zeros((6, 3))),
        arrays(st.just((6, 3))),
        arrays(),
        anything,
        st.floats(-1, 1).map(lambda x: (m.positions + x).tolist()),
    )
    which = data.draw(
        st.sampled_from(
            ["set_positions", "set_velocities", "set_pinned", "is_pinned", "set_objective_turn", "walking_backward"]
        )
    )
    if which in ("set_positions", "set_velocities"):
        value = data.draw(arr, label="array")

        def valid(_):
            got = m.positions if which == "set_positions" else m.velocities
            want = np.asarray(value, dtype=float)
            if not (got == want).all():
                raise Invalid(f"{which} stored {got[0]} for {short(value)}")
            steps_cleanly(w, 2)

        outcome(lambda: getattr(m, which)(value), f"{which}({short(value)})", ["positions", "velocities"], valid=valid)
    elif which in ("set_pinned", "is_pinned"):
        node = data.draw(st.one_of(st.integers(-2, 8), ints, anything), label="node")
        pinned = data.draw(st.one_of(st.booleans(), anything), label="pinned")

        def valid(r):
            if which == "set_pinned":
                if not isinstance(pinned, (bool, np.bool_)):
                    raise Invalid(f"pinned took {short(pinned)}")
                if m.is_pinned(node) != bool(pinned):
                    raise Invalid("is_pinned does not say what set_pinned set")
                steps_cleanly(w, 2)

        call = (lambda: m.set_pinned(node, pinned)) if which == "set_pinned" else (lambda: m.is_pinned(node))
        outcome(call, f"{which}({short(node)}, {short(pinned)})", ["node", "pinned"], valid=valid)
    elif which == "set_objective_turn":
        angle = data.draw(st.one_of(st.floats(-4, 4), floats, numpy_scalars, anything), label="angle")

        def valid(_):
            if not math.isfinite(m.objective_turn):
                raise Invalid(f"objective_turn {m.objective_turn}")
            steps_cleanly(w, 2)

        outcome(lambda: m.set_objective_turn(angle), f"set_objective_turn({short(angle)})", ["angle"], valid=valid)
    else:
        value = data.draw(st.one_of(st.booleans(), anything), label="backward")

        def valid(_):
            if not isinstance(value, (bool, np.bool_)):
                raise Invalid(f"walking_backward took {short(value)}")

        outcome(
            lambda: setattr(m, "walking_backward", value),
            f"walking_backward = {short(value)}",
            ["walking_backward", "backward"],
            valid=valid,
        )
    # everything read-only still answers
    m.energy(), m.leg_geometry(), m.perception, m.antenna_touch, m.leg_stance, m.headings, w.food, w.events
    repr(m), repr(w)


class ScriptedMode(mp.BrainMode):
    """Steers with the values it is given; records the errors its calls raise."""

    name, priority = "fuzz_mode", 50

    def __init__(self, turn, backward):
        self.turn, self.backward, self.errors = turn, backward, []

    def wants_control(self, p):
        return True

    def control(self, p, brain):
        brain.uniform()
        for call in (lambda: brain.set_objective_turn(self.turn), lambda: brain.set_backward(self.backward)):
            try:
                call()
            except Exception as e:  # noqa: BLE001 - classified by the property
                self.errors.append(e)


@SETTINGS
@given(st.one_of(st.floats(-4, 4), floats, numpy_scalars, anything), st.one_of(st.booleans(), anything))
def fuzz_brain_control(turn, backward):
    """BrainControl inside a mode: its refusals name the argument; what it takes is valid."""
    w = mp.World()
    m = w.add_millipede(mp.MillipedeParams(**SMALL))
    mode = ScriptedMode(turn, backward)
    m.add_brain_mode(mode)
    w.step(12)  # one control tick (control_period 0.02 s = 10 steps)

    def rethrow():
        if mode.errors:
            raise mode.errors[0]

    def valid(_):
        if not math.isfinite(m.objective_turn):
            raise Invalid(f"brain.set_objective_turn({short(turn)}) left objective_turn {m.objective_turn}")
        if not isinstance(backward, (bool, np.bool_)):
            raise Invalid(f"brain.set_backward took {short(backward)}")
        steps_cleanly(w, 3)

    outcome(
        rethrow,
        f"brain.set_objective_turn({short(turn)}), brain.set_backward({short(backward)})",
        ["angle", "backward"],
        valid=valid,
    )


@SETTINGS
@given(
    st.fixed_dictionaries(
        {},
        optional={
            "name": st.one_of(text, anything),
            "priority": st.one_of(ints, anything),
            "wants_control": st.sampled_from([lambda p: True, lambda p: False, 3, None]),
            "control": st.sampled_from([lambda p, b: None, 3, None]),
        },
    )
)
def fuzz_brain_mode_objects(attrs):
    """add_brain_mode takes a mode with name, priority, wants_control and control, and refuses others."""
    w = mp.World()
    m = w.add_millipede(mp.MillipedeParams(**SMALL))
    mode = type("M", (), {k: (staticmethod(v) if callable(v) else v) for k, v in attrs.items()})()
    complete = (
        isinstance(attrs.get("name"), str)
        and type(attrs.get("priority")) is int
        and abs(attrs.get("priority", 0)) < 2**31
        and callable(attrs.get("wants_control"))
        and callable(attrs.get("control"))
    )

    def valid(_):
        if not complete:
            raise Invalid(f"add_brain_mode took {short(attrs)}")
        steps_cleanly(w, 25)

    outcome(
        lambda: m.add_brain_mode(mode),
        f"add_brain_mode({short(attrs)})",
        ["mode", "name", "priority", "wants_control", "control"],
        valid=valid,
    )
    if not complete:
        outcome(lambda: w.step(25), f"step() with mode {short(attrs)}", ["mode", "name", "priority", "control"])


@SETTINGS
@given(st.floats(-1, 1))
def fuzz_brain_control_kept(turn):
    w = mp.World()
    m = w.add_millipede(mp.MillipedeParams(**SMALL))
    kept = []

    class Keeper(mp.BrainMode):
        name, priority = "keeper", 50

        def wants_control(self, p):
            return True

        def control(self, p, brain):
            kept.append(brain)

    m.add_brain_mode(Keeper())
    w.step(12)
    outcome(
        lambda: kept[0].set_objective_turn(turn),
        "brain used after step()",
        ["BrainControl", "control()"],
        misuse_ok=True,
    )
    outcome(lambda: kept[0].uniform(), "brain.uniform() after step()", ["BrainControl", "control()"], misuse_ok=True)


@SETTINGS
@given(st.integers(1, 5))
def fuzz_reentrant_step(n):
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(20000)  # deep enough that unchecked re-entry overflowed the C stack (SIGSEGV)
    try:
        reenter(n)
    finally:
        sys.setrecursionlimit(limit)


def reenter(n):
    w = mp.World()
    m = w.add_millipede(mp.MillipedeParams(**SMALL))

    class Reenter(mp.BrainMode):
        name, priority = "reenter", 50

        def wants_control(self, p):
            return True

        def control(self, p, brain):
            w.step(n)

    m.add_brain_mode(Reenter())
    emit({"begin": "re-entrant step"})
    try:
        w.step(12)
    except (RuntimeError, ValueError, TypeError) as e:
        if isinstance(e, RecursionError) or "step" not in str(e):
            record("wrong_error", "re-entrant step", f"{type(e).__name__}: {str(e)[:200]}")
        else:
            record("refused", "re-entrant step")
    else:
        record("invalid", "re-entrant step", "taken")


@SETTINGS
@given(st.integers(50, 400))
def fuzz_two_threads_step_one_world(n):
    w = small_world()
    w.add_recorder(0, 1, 1.0)
    errors = []

    def run():
        try:
            w.step(n)
        except Exception as e:  # noqa: BLE001 - classified below
            errors.append(e)

    emit({"begin": f"two threads step({n})"})
    threads = [threading.Thread(target=run) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if w.step_count == 2 * n and not errors:
        record("accepted", "two threads")  # they took turns: fine
    elif errors and all(
        isinstance(e, (RuntimeError, ValueError)) and not isinstance(e, mp.SimulationError) and "thread" in str(e)
        for e in errors
    ):
        record("refused", "two threads")
    else:
        record("invalid", "two threads", f"{w.step_count} steps of {2 * n}, errors {[short(e) for e in errors]}")


# --- state blobs -------------------------------------------------------------------------


def reference_world(food=True):
    w = mp.World(mp.WorldParams(seed=3))
    w.add_millipede(mp.MillipedeParams(**SMALL), position=(0.0, 0.0), random_legs=True)
    if food:
        w.add_food((0.1, 0.0))
    w.step(7)
    return w


REFERENCE_BLOB = reference_world().get_state()


def mutate(data, blob):
    how = data.draw(st.sampled_from(["truncate", "flip", "random", "double", "append", "byte", "empty", "same"]))
    b = bytearray(blob)
    if how == "truncate":
        return how, bytes(b[: data.draw(st.integers(0, len(b) - 1))])
    if how == "flip":
        i = data.draw(st.integers(0, 8 * len(b) - 1))
        b[i // 8] ^= 1 << (i % 8)
        return how, bytes(b)
    if how == "random":
        return how, data.draw(st.binary(max_size=400))
    if how == "double":  # a float64 of the blob, at any 8-byte offset, changed to a special value
        i = data.draw(st.integers(0, len(b) - 8))
        b[i : i + 8] = np.float64(data.draw(st.sampled_from([NAN, INF, -INF, 1e308, -1e308, 5e-324]))).tobytes()
        return how, bytes(b)
    if how == "append":
        return how, bytes(b) + data.draw(st.binary(min_size=1, max_size=16))
    if how == "byte":
        i = data.draw(st.integers(0, len(b) - 1))
        b[i] = data.draw(st.integers(0, 255))
        return how, bytes(b)
    if how == "empty":
        return how, b""
    return how, bytes(b)


@SETTINGS
@given(st.data())
def fuzz_state_blob(data):
    """A damaged or foreign blob is refused (ValueError naming the state); nothing changes."""
    w = reference_world()
    w.step(3)
    before = w.get_state()
    how, blob = mutate(data, REFERENCE_BLOB)
    if data.draw(st.integers(0, 9)) == 0:
        how = "not bytes"
        blob = data.draw(st.one_of(text, st.none(), anything, st.just(bytearray(blob)), st.just(memoryview(blob))))

    def valid(_):
        if blob != REFERENCE_BLOB:
            raise Invalid(f"a {how} blob was taken")
        if w.get_state() != REFERENCE_BLOB:
            raise Invalid("get_state() after set_state(b) is not b")
        steps_cleanly(w, 3)

    got = outcome(lambda: w.set_state(blob), f"set_state({how}: {short(blob, 80)})", ["state", "blob"], valid=valid)
    if got not in ("accepted", "invalid") and w.get_state() != before:
        record("invalid", f"set_state({how})", "a refused blob changed the world")


@SETTINGS
@given(st.integers(0, 5), st.sampled_from([NAN, INF, 1e300]))
def fuzz_state_blob_nan_on_terrain(node, value):
    w = mp.World(mp.WorldParams(seed=3))
    w.set_height_field(np.zeros((4, 4)), 0.1)
    m = w.add_millipede(mp.MillipedeParams(**SMALL))
    w.step(2)
    blob = bytearray(w.get_state())
    target = m.positions[node, 0].tobytes()
    i = bytes(blob).find(target)
    if i >= 0:
        blob[i : i + 8] = np.float64(value).tobytes()

    def valid(_):
        steps_cleanly(w, 3)
        raise Invalid("a blob with a non-finite position was taken")

    outcome(lambda: w.set_state(bytes(blob)), f"set_state(position[{node}] = {value})", ["state"], valid=valid)


@SETTINGS
@given(st.sampled_from([2**31 - 1, 10**9] + ([10**7, 10**8] if LONG or COUNTING else [])))
def fuzz_huge_sizes(segments):
    if UNDER_ASAN:
        pytest.skip("without an address-space limit under ASan, an unchecked size exhausts the machine")
    outcome(
        lambda: mp.World().add_millipede(mp.MillipedeParams(segments=segments)),
        f"add_millipede(segments={segments})",
        ["segments"],
    )
    w = reference_world()
    blob = bytearray(w.get_state())
    for i in range(0, len(blob) - 8, 8):  # every 8-byte word set to a huge count, one at a time
        b = bytearray(blob)
        b[i : i + 8] = (2**40).to_bytes(8, "little")
        outcome(lambda b=b: w.set_state(bytes(b)), f"set_state(word {i} = 2**40)", ["state", "blob"])


# --- issue 30: the files, the CLI, the env and sweeps ----------------------------------
# Each property mutates one valid input (a recording, a scenario, a save, a command line)
# and classifies the outcome as above: a refusal must be a ValueError or TypeError naming
# the file or the argument (mp.FileFormatError is a ValueError); what is accepted must be
# valid (a recording of consistent finite arrays, a world that steps, a saved file that
# loads back to the same state); the CLI must answer 0 or 2 with one line, no traceback.

_SURFACE: dict = {}


def surface_files():
    """A small recording (.npz, .h5) and a scenario spec, made once per process."""
    if not _SURFACE:
        import tempfile

        from millipede import scenes

        d = Path(tempfile.mkdtemp(prefix="fuzz-surface-"))
        w = scenes.wall()
        rec = mp.record(w, 0.05, every=10)
        rec.save(d / "r.npz")
        rec.save(d / "r.h5")
        spec = mp.to_spec(scenes.wall(), state=False)
        spec["run"] = {"seconds": 1.0, "description": "fuzz"}
        spec["height_field"] = {"heights": [[0.0, 0.001], [0.002, 0.0]], "spacing": 0.5, "origin": [-0.5, -0.5]}
        spec["obstacles"].append(
            {
                "kind": "mesh",
                "vertices": [[1, 1, 0], [1.1, 1, 0], [1, 1.1, 0], [1, 1, 0.1]],
                "triangles": [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]],
            }
        )
        _SURFACE.update(dir=d, spec=spec, npz=(d / "r.npz").read_bytes(), h5=(d / "r.h5").read_bytes())
    return _SURFACE


WEIRD_VALUES = st.sampled_from(
    [
        None,
        True,
        False,
        0,
        -1,
        1,
        2,
        2**31,
        2**63,
        -(2**63) - 1,
        10**400,
        0.5,
        -0.0,
        1e308,
        -1e308,
        5e-324,
        math.nan,
        math.inf,
        -math.inf,
        "",
        "1",
        "0.001",
        "nan",
        "x" * 300,
        "\u0000",
        [],
        [1],
        [[1, 2, 3]],
        [True, 1.0],
        ["1", "2"],
        {},
        {"a": 1},
        [[[[[[[[[[]]]]]]]]]],
        1.5,
        3,
        0.002,
        20,
        "ate",
        "random_walk",
    ]
)


def key_paths(value, prefix=()):
    """Every path (tuple of keys and indices) into a JSON-like value."""
    yield prefix
    if isinstance(value, dict):
        for k, v in value.items():
            yield from key_paths(v, prefix + (k,))
    elif isinstance(value, list):
        for i, v in enumerate(value[:6]):
            yield from key_paths(v, prefix + (i,))


def mutated(value, data, extra_key=True):
    """A deep copy of ``value`` with one place replaced by a weird value (or a key added or
    removed, or a nesting 40 levels deep); returns (copy, description)."""
    import copy

    v = copy.deepcopy(value)
    paths = [p for p in key_paths(v) if p]
    path = data.draw(st.sampled_from(paths), label="path")
    how = data.draw(st.sampled_from(["replace", "replace", "replace", "delete", "add", "deep"]), label="how")
    parent = v
    for k in path[:-1]:
        parent = parent[k]
    last = path[-1]
    if how == "delete":
        del parent[last]
    elif how == "add" and extra_key and isinstance(parent, dict):
        parent["unknown_key"] = data.draw(WEIRD_VALUES)
    elif how == "deep":
        deep = 0.0
        for _ in range(data.draw(st.sampled_from([40, 900]))):
            deep = [deep]
        parent[last] = deep
    else:
        parent[last] = data.draw(WEIRD_VALUES, label="value")
    return v, f"{how} {'.'.join(map(str, path))}"


def valid_recording(rec):
    for t in rec.tracks:
        T, N = t.times.shape[0], t.positions.shape[1]
        if t.positions.shape != (T, N, 3) or t.leg_stance.dtype != np.bool_ or t.brain_modes.shape != (T,):
            raise Invalid("inconsistent shapes accepted")
        if not (np.isfinite(t.positions).all() and np.isfinite(t.times).all()):
            raise Invalid("non-finite samples accepted")
        if t.brain_modes.size and not (-1 <= t.brain_modes.min() and t.brain_modes.max() < len(t.brain_mode_names)):
            raise Invalid("brain modes out of range accepted")
        if t.every < 1 or not isinstance(t.every, int):
            raise Invalid(f"every = {t.every!r} accepted")
    if rec.spec is not None:
        mp.from_spec(rec.spec)


@SETTINGS
@given(st.data())
def fuzz_recording_load(data):
    import io

    f = surface_files()
    d = f["dir"]
    kind = data.draw(st.sampled_from(["header", "array", "spec", "bytes", "bytes", "h5"]), label="kind")
    target = d / ("m.h5" if kind == "h5" else "m.npz")
    if kind in ("bytes", "h5"):
        blob = bytearray(f["h5" if kind == "h5" else "npz"])
        op = data.draw(st.sampled_from(["truncate", "flip", "zero"]))
        at = data.draw(st.integers(0, len(blob) - 1))
        if op == "truncate":
            blob = blob[:at]
        elif op == "flip":
            blob[at] ^= 1 << data.draw(st.integers(0, 7))
        else:
            blob[at : at + 64] = bytes(len(blob[at : at + 64]))
        target.write_bytes(bytes(blob))
        label = f"{kind} {op} at {at}"
    else:
        with np.load(io.BytesIO(f["npz"])) as z:
            arrays = {k: z[k] for k in z.files}
        header = json.loads(str(arrays["header"]))
        if kind == "header":
            header, label = mutated(header, data)
        elif kind == "spec":
            spec, label = mutated(json.loads(str(arrays["spec"])), data)
            arrays["spec"] = np.array(json.dumps(spec))
        else:
            name = data.draw(st.sampled_from([k for k in arrays if "/" in k]), label="array")
            a = arrays[name]
            op = data.draw(
                st.sampled_from(
                    [
                        "float",
                        "bool",
                        "int8",
                        "object-less str",
                        "cut",
                        "extra axis",
                        "nan",
                        "huge",
                        "negative",
                        "drop",
                        "empty",
                    ]
                )
            )
            if op == "float":
                a = a.astype(np.float32)
            elif op == "bool":
                a = a.astype(bool)
            elif op == "int8":
                a = a.astype(np.int8)
            elif op == "object-less str":
                a = a.astype(str)
            elif op == "cut":
                a = a[:-1]
            elif op == "extra axis":
                a = a[..., None]
            elif op == "nan":
                a = a.astype(float) * np.nan
            elif op == "huge":
                a = np.full(a.shape, np.iinfo(np.int64).max) if a.dtype.kind in "iub" else np.full_like(a, 1e308)
            elif op == "negative":
                a = -np.abs(a.astype(np.int64)) - 2 if a.dtype.kind in "iub" else -np.abs(a) - 1
            elif op == "empty":
                a = a[:0]
            arrays[name] = a
            if op == "drop":
                del arrays[name]
            label = f"array {name} {op}"
        arrays["header"] = np.array(json.dumps(header))
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        target.write_bytes(buf.getvalue())
    outcome(lambda: mp.Recording.load(target), f"Recording.load({label})", [target.name], valid=valid_recording)


@SETTINGS
@given(st.data())
def fuzz_scenario_load(data):
    f = surface_files()
    spec, label = mutated(f["spec"], data)
    suffix = data.draw(st.sampled_from([".toml", ".json"]))
    path = f["dir"] / f"s{suffix}"
    try:
        text = mp.spec.dumps_toml(spec) if suffix == ".toml" else json.dumps(spec)
    except (TypeError, ValueError, RecursionError):
        return  # the fuzzer's own value cannot be written as this format
    path.write_text(text, encoding="utf-8", errors="surrogatepass")

    def valid(world):
        steps_cleanly(world, 2)

    outcome(lambda: mp.load_scenario(path), f"load_scenario({suffix}: {label})", [path.name], valid=valid)


@SETTINGS
@given(st.data())
def fuzz_save_load_round_trip(data):
    from millipede import scenes

    f = surface_files()
    w = scenes.wall(seed=data.draw(st.integers(0, 3)))
    w.step(data.draw(st.sampled_from([0, 1, 5])))
    state = data.draw(st.sampled_from([None, True, False, 0, 1, "yes", b"x", np.bool_(True)]), label="state")
    run = data.draw(
        st.one_of(
            st.none(),
            st.fixed_dictionaries(
                {},
                optional={
                    "seconds": WEIRD_VALUES,
                    "description": st.one_of(st.text(max_size=20), WEIRD_VALUES),
                    "name": st.text(max_size=5),
                    "extra": WEIRD_VALUES,
                },
            ),
        ),
        label="run",
    )
    path = f["dir"] / data.draw(st.sampled_from(["rt.toml", "rt.json"]))
    path.unlink(missing_ok=True)

    def valid(written):
        back = mp.load_scenario(path)  # what save writes, load reads
        if state is True and back.get_state() != w.get_state():
            raise Invalid("the saved state does not load back bitwise")

    def call():
        return mp.save_scenario(w, path, state=state, run=run)

    def checked(_):
        try:
            valid(_)
        except mp.ScenarioError as e:
            raise Invalid(f"save_scenario wrote a file load_scenario refuses: {e}") from None

    outcome(call, f"save_scenario(state={state!r}, run={short(run)})", ["state", "run", path.name], valid=checked)


CLI_CASES = [
    ["run", "{f}", "--out", "{o}", "--quiet", "--no-plots", "--seconds", "0"],
    ["info", "{f}"],
    ["view", "--recording", "{r}"],
]


@SETTINGS
@given(st.data())
def fuzz_cli_bad_args(data):
    import contextlib
    import io

    from millipede.cli import main as cli_main

    f = surface_files()
    d = f["dir"]
    kind = data.draw(st.sampled_from(["file", "recording", "argument", "sweep"]), label="kind")
    if kind == "file":
        spec, label = mutated(f["spec"], data)
        try:
            (d / "c.toml").write_text(mp.spec.dumps_toml(spec), encoding="utf-8", errors="surrogatepass")
        except (TypeError, ValueError, RecursionError):
            return
        argv = [a.format(f=d / "c.toml", o=d / "o", r="") for a in data.draw(st.sampled_from(CLI_CASES[:2]))]
    elif kind == "recording":
        blob = bytearray(f["npz"])
        at = data.draw(st.integers(0, len(blob) - 1))
        (d / "c.npz").write_bytes(bytes(blob[:at]))
        argv, label = ["view", "--recording", str(d / "c.npz"), "--port", "-1"], f"recording cut at {at}"
    elif kind == "argument":
        flag = data.draw(
            st.sampled_from(["--seconds", "--dt", "--seed", "--every", "--set", "--integrator", "--out", "--video"])
        )
        value = data.draw(
            st.sampled_from(
                [
                    "nan",
                    "-1",
                    "1e400",
                    "abc",
                    "",
                    "0x10",
                    "10" * 300,
                    "a\0b",
                    "segments=1e20",
                    "dt=true",
                    "nothing=1",
                    "segments=" + "9" * 5000,
                    "millipede[9].segments=3",
                    "x.avi",
                ]
            )
        )
        argv, label = (
            ["run", "walk", "--quiet", "--no-plots", "--out", str(d / "o"), "--seconds", "0", flag, value],
            f"{flag} {value[:20]!r}",
        )
    else:
        field = data.draw(st.sampled_from(["seeds", "run", "grid"]))
        value = data.draw(
            st.sampled_from(
                [
                    "1e20",
                    "100000000000000000000",
                    "-1",
                    "[1, 1]",
                    "'x'",
                    "true",
                    "'nomodule:run'",
                    "'json:nothing'",
                    "'os:sep'",
                    "[[1]]",
                    "{a = [1]}",
                ]
            )
        )
        base = {"run": "'millipede.scenes:wall'", "seeds": "1", "grid": "{}"}
        base[field] = value
        (d / "sweep.toml").write_text(f"run = {base['run']}\nseeds = {base['seeds']}\ngrid = {base['grid']}\n")
        jobs = data.draw(st.sampled_from(["-1", "0", "x", "1"]))
        argv, label = (
            ["sweep", str(d / "sweep.toml"), "--out", str(d / "so"), "--no-progress", "--jobs", jobs],
            f"sweep {field} = {value} --jobs {jobs}",
        )
    out, err = io.StringIO(), io.StringIO()
    emit({"begin": f"cli {label}"})
    here = os.getcwd()
    os.chdir(d)  # a relative --out or --video lands in the fuzzer's folder
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli_main([str(a) for a in argv])
        except SystemExit as e:
            code = f"SystemExit({e.code})"
        except BaseException as e:  # noqa: BLE001 - a traceback is the finding
            code = f"raised {type(e).__name__}: {str(e)[:200]}"
        finally:
            os.chdir(here)
    text = err.getvalue()
    if code == 0 or (code == 1 and kind == "sweep" and "Traceback" not in text):
        record("accepted", f"cli {label}")
    elif code == 2 and "Traceback" not in text and text.count("\n") == 1:
        record("refused", f"cli {label}")
    else:
        record("wrong_error", f"cli {label}", f"exit {code}: {text[-300:]}")


@SETTINGS
@given(st.data())
def fuzz_env_and_sweep_arguments(data):
    gym = pytest.importorskip("gymnasium")  # noqa: F841
    from millipede.envs import Forage

    which = data.draw(st.sampled_from(["Forage", "action", "sweep"]))
    if which == "Forage":
        name = data.draw(
            st.sampled_from(
                [
                    "obstacles",
                    "food",
                    "half_size",
                    "episode_seconds",
                    "step_seconds",
                    "max_turn",
                    "dt",
                    "rocks",
                    "render_size",
                    "params",
                    "render_mode",
                ]
            )
        )
        value = data.draw(WEIRD_VALUES, label="value")

        def valid(env):
            env.reset(seed=0)
            t = env.world.time
            env.step([0.0, 1.0, 0.0])
            if not env.world.time > t:
                raise Invalid("an env step did not advance time")

        outcome(
            lambda: Forage(**{"obstacles": 1, "food": 1, name: value}),
            f"Forage({name}={short(value)})",
            [name],
            valid=valid,
        )
    elif which == "action":
        env = Forage(obstacles=0, food=1)
        env.reset(seed=0)
        action = data.draw(
            st.one_of(
                WEIRD_VALUES,
                st.lists(WEIRD_VALUES, min_size=3, max_size=3),
                st.sampled_from(
                    [
                        np.zeros(3, np.float32),
                        np.zeros((1, 3)),
                        np.array([1, 2j, 0]),
                        np.array(["1", "2"]),
                        np.array([True, False]),
                    ]
                ),
            )
        )
        outcome(lambda: env.step(action), f"Forage.step({short(action)})", ["action"])
    else:
        name = data.draw(st.sampled_from(["grid", "seeds", "out", "executor", "progress"]))
        value = data.draw(
            st.one_of(
                WEIRD_VALUES,
                st.sampled_from(
                    ["a\0b.csv", "/dev/null/x.csv", 10**20, {"a": list(range(10**4)), "b": list(range(10**4))}]
                ),
            )
        )
        kw = {"grid": {"a": [1]}, "seeds": 1, "progress": False, name: value}
        outcome(lambda: mp.sweep(lambda p, s: {"y": 1.0}, **kw), f"sweep({name}={short(value)})", [name])


PROPERTIES = {name: f for name, f in sorted(globals().items()) if name.startswith("fuzz_") and callable(f)}


# --- pytest: run the properties in child processes --------------------------------------


def run_property(name):
    """Runs one property in this process; known failures end as XFAIL naming the D-number."""
    TALLY.reset(name)
    PROPERTIES[name]()
    if TALLY.known:
        pytest.xfail("; ".join(f"{d}: {len(ex)} cases, e.g. {ex[0][:200]}" for d, ex in TALLY.known.items()))


if CHILD:  # collected only in the child processes that the tests below start

    @pytest.mark.parametrize("name", sorted(set(PROPERTIES) - set(CRASH_PRONE)))
    def test_property(name):
        run_property(name)

    @pytest.mark.parametrize("name", sorted(CRASH_PRONE))
    def test_crash_prone_property(name):
        run_property(name)


def child_env():
    env = dict(os.environ, MILLIPEDE_FUZZ_CHILD="1", MILLIPEDE_FUZZ_LONG="1" if LONG else "0")
    env["PYTHONPATH"] = os.pathsep.join(
        [str(Path(mp.__file__).parents[1])] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
    )
    return env


def run_child_pytest(selector, timeout):
    cmd = [
        sys.executable,
        "-m",
        "pytest",
        f"{HERE}::{selector}",
        "-q",
        "-rxXf",
        "-p",
        "no:cacheprovider",
        "--no-header",
        "-W",
        "error",
    ]
    try:
        r = subprocess.run(cmd, env=child_env(), capture_output=True, text=True, timeout=timeout, cwd=HERE.parents[2])
    except subprocess.TimeoutExpired as e:
        pytest.fail(f"fuzz child hung for {timeout} s:\n{(e.stdout or '')[-3000:]}")
    out = r.stdout + r.stderr
    if r.returncode < 0 or "Fatal Python error" in out:
        pytest.fail(f"fuzz child crashed (return code {r.returncode}):\n{out[-4000:]}")
    if r.returncode != 0:
        pytest.fail(f"fuzz properties failed:\n{out[-6000:]}")
    return out


def test_the_classifier_fails_each_kind_of_bad_outcome():
    """The properties can fail: generic messages, unnamed fields, other exception types,
    acceptance with only a warning, and an invalid accepted result are each a failure."""
    TALLY.reset("none")

    def raise_(e):
        def f():
            raise e

        return f

    def warn():
        warnings.warn("lost the imaginary part", RuntimeWarning, stacklevel=2)

    def invalid(_):
        raise Invalid("nan stored")

    for call, valid in [
        (raise_(TypeError("f(): incompatible function arguments")), None),
        (raise_(ValueError("must be > 0 (got -1)")), None),
        (raise_(RuntimeError("Unable to cast")), None),
        (raise_(MemoryError()), None),
        (raise_(mp.SimulationError("diverged")), None),
        (warn, None),
        (lambda: 1, invalid),
    ]:
        with pytest.raises(AssertionError):
            outcome(call, "case", ["x"], valid=valid)
    assert outcome(raise_(ValueError("P.x must be > 0 (got -1)")), "case", ["x"]) == "refused"
    assert outcome(raise_(mp.SimulationError("diverged")), "case", ["x"], simulation_ok=True) == "refused"
    assert outcome(lambda: 1, "case", ["x"], valid=lambda r: None) == "accepted"


@pytest.mark.slow
def test_fuzz_properties():
    """Every property that does not crash the process today, in one child process."""
    out = run_child_pytest("test_property", timeout=3600 if LONG else 600)
    xfails = re.findall(r"XFAIL \S+::test_property\[(\w+)\] - (.*)", out)
    if xfails:
        pytest.xfail("known failures: " + " | ".join(f"{n}: {r[:300]}" for n, r in xfails))


@pytest.mark.slow
@pytest.mark.parametrize(
    "name",
    sorted(CRASH_PRONE)
    or [pytest.param("none", marks=pytest.mark.skip(reason="no property is known to crash the process today"))],
)
def test_crash_prone(name):
    """Each property that crashed the process, in a child of its own: xfail until fixed."""
    try:
        run_child_pytest(f"test_crash_prone_property[{name}]", timeout=300)
    except pytest.fail.Exception as e:
        pytest.xfail(f"{CRASH_PRONE[name]} -- {str(e)[:600]}")


# --- the counting harness ---------------------------------------------------------------


def child_count(name, examples, seed):
    """In a child: runs property `name` for `examples` cases, one JSON line per case."""
    TALLY.reset(name)
    assert COUNTING and EXAMPLES == examples  # SETTINGS were made for this run (environment)
    try:
        hypothesis_seed(seed)(PROPERTIES[name])()
    except BaseException as e:  # noqa: BLE001 - a fault of the fuzzer itself (or a skip)
        if type(e).__name__ == "Skipped":
            return 0
        import traceback

        traceback.print_exc()
        return 3
    return 0


def harness(cases_per_property, properties, hang_seconds=60):
    import selectors

    totals = collections.Counter()
    findings = collections.defaultdict(list)
    t0 = time.time()
    for name in properties:
        done, seed, restarts = 0, 1, 0
        while done < cases_per_property and restarts < 5:
            env = child_env() | {"MILLIPEDE_FUZZ_COUNT": "1", "MILLIPEDE_FUZZ_EXAMPLES": str(cases_per_property - done)}
            env.pop("MILLIPEDE_FUZZ_CHILD", None)
            cmd = [sys.executable, str(HERE), "--child", name, str(cases_per_property - done), str(seed)]
            p = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            sel = selectors.DefaultSelector()
            sel.register(p.stdout, selectors.EVENT_READ)
            last, n_here, hung = None, 0, False
            while True:
                if not sel.select(timeout=hang_seconds):
                    p.kill()
                    hung = True
                    break
                line = p.stdout.readline()
                if not line:
                    break
                try:
                    rec = json.loads(line)
                except json.JSONDecodeError:
                    continue
                if "begin" in rec:
                    last = rec["begin"]
                    continue
                totals[rec["case"]] += 1
                n_here += 1
                if rec["case"] not in ("accepted", "refused"):
                    findings[(name, rec["case"])].append(
                        " ".join(f"{rec['label'][:200]} -> {rec['detail'][:200]}".split())
                    )
            p.wait()
            err = p.stderr.read()
            done += max(n_here, 1)
            if hung:
                totals["hang"] += 1
                findings[(name, "hang")].append(f"{last}")
                restarts += 1
            elif p.returncode > 0:  # a Python error of the fuzzer itself, not a crash
                totals["fuzzer_error"] += 1
                findings[(name, "fuzzer_error")].append(err.strip()[-600:])
                break
            elif p.returncode < 0:  # killed by a signal: SIGSEGV, SIGABRT (std::terminate, ASan)
                totals["crash"] += 1
                tail = err.strip().splitlines()[-1:] if err.strip() else [""]
                findings[(name, "crash")].append(f"{last} -> return code {p.returncode} {tail[0][:200]}")
                restarts += 1
                if n_here == 0 and restarts >= 2:
                    break
            else:
                break
            seed += 1
        print(f"  {name}: {done} cases ({time.time() - t0:.0f} s so far)", flush=True)
    refusals = totals["refused"] + totals["unnamed"] + totals["wrong_error"]
    cases = sum(totals[c] for c in CATEGORIES) + totals["crash"] + totals["hang"]
    print("\nfuzz findings by property and kind (first 3 examples of each):")
    for (name, kind), examples in sorted(findings.items()):
        print(f"  {name} [{kind}] x{len(examples)}")
        for ex in examples[:3]:
            print(f"      {ex}")
    unnamed = totals["unnamed"] + totals["wrong_error"]
    print(f"\ncases run: {cases} over {len(properties)} properties in {time.time() - t0:.0f} s")
    print(f"crashes: {totals['crash']}")
    if totals["fuzzer_error"]:
        print(f"errors of the fuzzer itself: {totals['fuzzer_error']}")
    print(f"hangs: {totals['hang']}")
    print(f"invalid inputs accepted: {totals['invalid']}")
    print(f"accepted valid: {totals['accepted']}")
    print(
        f"refusals: {refusals}; without the field named (or not ValueError/TypeError): {unnamed} "
        f"({100.0 * unnamed / max(refusals, 1):.2f}%)"
    )
    return totals


def main(argv):
    if argv[:1] == ["--child"]:
        return child_count(argv[1], int(argv[2]), int(argv[3]))
    import argparse

    ap = argparse.ArgumentParser(description="Counting fuzz harness of the Python API (issue 11).")
    ap.add_argument("--long", action="store_true", help="600 cases per property (>= 10^4 in all)")
    ap.add_argument("--cases", type=int, help="cases per property")
    ap.add_argument("--only", nargs="*", help="properties to run (default: all)")
    args = ap.parse_args(argv)
    n = args.cases or (600 if args.long else 40)
    props = args.only or sorted(PROPERTIES)
    print(f"fuzzing {len(props)} properties, {n} cases each, crash-prone ones included")
    harness(n, props)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
