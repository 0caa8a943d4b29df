"""Checks shared by the file readers and the Python entry points: the error type of files
that cannot be read, path arguments, limits on sizes and nesting, and values cut short in
messages.

Limits (module constants, in bytes or levels):

- ``MAX_TEXT_BYTES`` (256 MiB): a scenario file, a sweep SPEC, a recording's header or spec
  text, an OBJ file;
- ``MAX_RECORDING_BYTES`` (16 GiB): the arrays of a recording, uncompressed, in all (the
  ``max_bytes`` argument of :meth:`millipede.Recording.load`);
- ``MAX_DEPTH`` (32): nesting of lists and tables in a scenario, a spec or a recording's
  header (a scenario needs 4: ``millipedes[0].positions[i][j]``).
"""

from __future__ import annotations

import math
import numbers
import os
from pathlib import Path

import numpy as np

MAX_TEXT_BYTES = 256 << 20
MAX_RECORDING_BYTES = 16 << 30
MAX_DEPTH = 32
CUT = 200


class FileFormatError(ValueError):
    """A file (scenario, recording, sweep table, OBJ) or a spec that cannot be read: the
    message names the file (if any), the field and what was expected."""


def cut(value, n: int = CUT) -> str:
    """``repr(value)``, cut to about ``n`` characters (default 200): a long value shows its
    start, its end and its length ("'aaaa...aaa' (30001 chars)"); a huge int "int 1000...000,
    401 digits"."""
    if isinstance(value, int) and not isinstance(value, bool):
        try:
            text = repr(value)
        except ValueError:  # more digits than sys.get_int_max_str_digits()
            return f"int of {value.bit_length()} bits"
        if len(text) > n:
            return f"int {text[:4]}...{text[-3:]}, {len(text.lstrip('-'))} digits"
        return text
    try:
        text = repr(value)
    except Exception as e:  # noqa: BLE001 - a repr that raises still gets a message
        return f"<{type(value).__name__}, repr raised {type(e).__name__}>"
    if len(text) <= n:
        return text
    return f"{text[: n - 30]}...{text[-12:]} ({len(text)} chars)"


def clip(text: str, n: int = 2 * CUT) -> str:
    """A message (plain text) cut to about ``n`` characters (default 400), on one line."""
    text = " ".join(str(text).split())
    return text if len(text) <= n else f"{text[: n - 30]}...{text[-12:]} ({len(text)} chars)"


def described(value, n: int = CUT) -> str:
    """ "type value", cut (see :func:`cut`): ``str 'abc'``, ``NoneType None``."""
    return f"{type(value).__name__} {cut(value, n)}"


def path_argument(value, name: str) -> Path:
    """``value`` as a Path if it is a str or an os.PathLike naming a str path, not empty and
    without NUL bytes; else TypeError or ValueError naming the argument ``name``."""
    if isinstance(value, bool) or not isinstance(value, (str, os.PathLike)):
        raise TypeError(f"{name} must be a path (str or os.PathLike), got {described(value)}")
    try:
        text = os.fspath(value)
    except Exception as e:  # noqa: BLE001 - a __fspath__ that raises
        raise TypeError(
            f"{name} must be a path (str or os.PathLike): its __fspath__ raised {type(e).__name__}: {cut(str(e))}"
        ) from None
    if not isinstance(text, str):
        raise TypeError(f"{name} must be a path naming a str (got {described(text)})")
    if not text:
        raise ValueError(f"{name} must be a path, got an empty string")
    if "\0" in text:
        raise ValueError(f"{name} must be a path without NUL bytes, got {cut(text)}")
    try:
        text.encode(errors="surrogateescape")
        os.fsencode(text)
    except UnicodeError:
        raise ValueError(f"{name} must be a path this system can encode, got {cut(text)}") from None
    return Path(text)


def read_limited(path: Path, limit: int, what: str, error=FileFormatError) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit``: a path that is not a regular
    file (a folder, /dev/zero, a pipe) or a larger file is refused with ``error`` naming it
    before anything is read. FileNotFoundError when it does not exist."""
    try:
        st = path.stat()
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such {what}") from None
    except OSError as e:
        raise error(f"{path}: cannot read the {what} ({e.strerror or e})") from None
    import stat

    if not stat.S_ISREG(st.st_mode):
        raise error(f"{path}: not a regular file (the {what} must be one)")
    if st.st_size > limit:
        raise error(f"{path}: {st.st_size} bytes, more than the {limit} bytes the {what} may have")
    try:
        with open(path, "rb") as f:
            data = f.read(limit + 1)
    except OSError as e:
        raise error(f"{path}: cannot read the {what} ({e.strerror or e})") from None
    if len(data) > limit:
        raise error(f"{path}: more than the {limit} bytes the {what} may have")
    return data


def decode_text(data: bytes, path, what: str, error=FileFormatError) -> str:
    """UTF-8 text of ``data``, or ``error`` naming the file and the byte."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise error(f"{path}: not UTF-8 text (byte {e.start} of the {what})") from None


def nesting_depth_over(value, limit: int = MAX_DEPTH) -> str | None:
    """Where ``value`` (dicts and lists, as parsed from JSON or TOML) nests deeper than
    ``limit`` levels: the key path of the first too-deep place, or None. Iterative: a deep or
    self-referencing value cannot exhaust the stack."""
    stack = [(value, "", 0)]
    while stack:
        v, key, depth = stack.pop()
        if isinstance(v, dict):
            items = ((f"{key}.{k}" if key else str(k), x) for k, x in v.items())
        elif isinstance(v, (list, tuple)):
            items = ((f"{key}[{i}]", x) for i, x in enumerate(v))
        else:
            continue
        if depth >= limit:
            return key or "(top)"
        for k, x in items:
            if isinstance(x, (dict, list, tuple)):
                stack.append((x, k, depth + 1))
    return None


def is_real(x) -> bool:
    """A real number that is not a bool: int, float, NumPy integer or floating scalar."""
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, (bool, np.bool_))


def is_integer(x) -> bool:
    """An integer that is not a bool: int or NumPy integer scalar."""
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


def real_argument(
    value, name: str, minimum: float | None = None, maximum: float | None = None, positive: bool = False
) -> float:
    """``value`` as a finite float within the bounds, else TypeError (not a real number, or a
    bool) or ValueError naming ``name`` and the expected range."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {described(value)}")
    try:
        v = float(value)
    except (OverflowError, ValueError, TypeError):
        raise ValueError(f"{name} must be a finite number, got {cut(value)}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be a finite number, got {cut(value)}")
    if positive and v <= 0:
        raise ValueError(f"{name} must be > 0, got {cut(value)}")
    if minimum is not None and v < minimum:
        raise ValueError(f"{name} must be >= {minimum:g}, got {cut(value)}")
    if maximum is not None and v > maximum:
        raise ValueError(f"{name} must be <= {maximum:g}, got {cut(value)}")
    return v


def int_argument(value, name: str, minimum: int | None = None, maximum: int | None = None) -> int:
    """``value`` as an int within the bounds, else TypeError (not an integer: a bool, a float
    even if whole) or ValueError naming ``name`` and the expected range."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {described(value)}")
    v = int(value)
    if minimum is not None and v < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {cut(v)}")
    if maximum is not None and v > maximum:
        raise ValueError(f"{name} must be an integer <= {maximum}, got {cut(v)}")
    return v


def bool_argument(value, name: str) -> bool:
    """``value`` if it is a bool (or numpy.bool_), else TypeError naming ``name``."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {described(value)}")
    return bool(value)
