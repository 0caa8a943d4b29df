"""Writes the Python-visible API of millipede._core as text, to diff two builds.

    python scripts/dump_api.py > api.txt

Walks the module in definition order (its __dict__, which follows the order in which the
bindings registered things): every class with its bases and docstring, every attribute of
each class (functions, properties, static values) with its kind, __text_signature__,
docstring (pybind11 writes the signatures and defaults there) and, for properties, the
getter's and setter's docstrings. Values (module constants, enum members) by repr. Object
addresses are masked, so two processes of one build give the same text.
"""

from __future__ import annotations

import inspect
import re
import sys
from typing import Any

ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")


def clean(text: Any) -> str:
    return ADDRESS.sub(" at 0x…", str(text))


def describe(name: str, value: Any, indent: str, out: list[str]) -> None:
    kind = type(value).__name__
    out.append(f"{indent}{name}: {kind}")
    sub = indent + "    "
    if isinstance(value, property):
        for part in ("fget", "fset", "fdel"):
            f = getattr(value, part)
            if f is not None:
                out.append(f"{sub}{part}: {type(f).__name__}")
                out.append(f"{sub}{part}.__doc__: {clean(f.__doc__)!r}")
        out.append(f"{sub}__doc__: {clean(value.__doc__)!r}")
        return
    if isinstance(value, (staticmethod, classmethod)):
        value = value.__func__
    if callable(value) and not inspect.isclass(value):
        out.append(f"{sub}__text_signature__: {getattr(value, '__text_signature__', None)!r}")
        try:
            sig = str(inspect.signature(value))
        except (TypeError, ValueError):
            sig = "<none>"
        out.append(f"{sub}signature: {sig}")
        out.append(f"{sub}__doc__: {clean(getattr(value, '__doc__', None))!r}")
        return
    out.append(f"{sub}repr: {clean(repr(value))}")


def dump_class(name: str, cls: type, out: list[str]) -> None:
    out.append(f"class {name}({', '.join(b.__module__ + '.' + b.__qualname__ for b in cls.__bases__)})")
    out.append(f"    __module__: {cls.__module__!r}")
    out.append(f"    __doc__: {clean(cls.__doc__)!r}")
    for attr, value in cls.__dict__.items():
        if attr in ("__dict__", "__weakref__", "__module__", "__doc__"):
            continue
        if inspect.isclass(value):
            dump_class(f"{name}.{attr}", value, out)
        else:
            describe(attr, value, "    ", out)


def dump(module: Any) -> str:
    out = [f"module {module.__name__}", f"__doc__: {module.__doc__!r}"]
    for name, value in module.__dict__.items():
        if name in ("__loader__", "__spec__", "__file__", "__builtins__", "__cached__", "__path__"):
            continue
        if inspect.isclass(value):
            dump_class(name, value, out)
        else:
            describe(name, value, "", out)
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    import importlib

    sys.stdout.write(dump(importlib.import_module(sys.argv[1] if len(sys.argv) > 1 else "millipede._core")))
