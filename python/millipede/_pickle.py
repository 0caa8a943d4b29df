"""Pickling of the compiled classes at every protocol.

Python's default reduction for protocols 0 and 1 (``copyreg._reduce_ex``) calls the base
class of a pybind11 class on the instance, which aborts the process ("instance allocation
failed"): ``pickle.dumps(mp.MillipedeParams(), 0)`` or ``p.__reduce__()`` killed Python.
:func:`install` gives every compiled class a ``__reduce_ex__`` and ``__reduce__`` that
work at every protocol: a class with pickle support (``__getstate__``/``__setstate__``,
validated on the way back) is rebuilt through ``copyreg.__newobj__``, as protocol 2 does;
the others (Recorder, ...) raise TypeError, as Python does for unpicklable objects. World and
Millipede then get their own (millipede.spec.install): their spec and state.
"""

from __future__ import annotations

import copyreg


def _picklable(cls: type) -> bool:
    return any(
        "__setstate__" in vars(base) and "__getstate__" in vars(base)
        for base in cls.__mro__
        if type(base).__name__ == "pybind11_type"
    )


def _reduce_ex(self, protocol: int = 2):
    cls = type(self)
    if not _picklable(cls):
        raise TypeError(f"cannot pickle '{cls.__module__}.{cls.__qualname__}' object")
    return (copyreg.__newobj__, (cls,), self.__getstate__())


def _reduce(self):
    return _reduce_ex(self, 2)


def install(module) -> None:
    """Sets the safe reductions on every pybind11 class of ``module``."""
    for value in vars(module).values():
        if isinstance(value, type) and type(value).__name__ == "pybind11_type":
            value.__reduce_ex__ = _reduce_ex
            value.__reduce__ = _reduce
