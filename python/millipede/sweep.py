"""Sweeps: one run function mapped over a grid of parameters and seeds, on any executor.

    >>> import millipede as mp
    >>> from millipede import gait
    >>> table = mp.sweep(gait.sweep_run, {"push_speed": [1.0, 1.5], "seconds": [2.0]},
    ...                  seeds=3, out="walk.csv")

``run(params: dict, seed: int) -> dict`` is called once per combination of the grid (a
dict of lists; the combinations in the grid's order, the last key fastest) and seed. The
table has one row per run, in that order: the parameters, ``seed``, the run's figures
(the keys of the dict it returned), ``wall_s`` (the run's wall time [s]) and ``error``
(None, or "ExceptionType: message" when the run raised or returned a figure that is not
a scalar, which is then missing, the row's other figures kept: the row is kept, the sweep goes
on). It is a pandas DataFrame if pandas is installed, else a list of dicts.

Executors: any ``concurrent.futures.Executor``. None (the default) runs the runs on
threads of this process (one per core): World.step and mp.step_all release the GIL, so
runs that spend their time stepping worlds run in parallel; runs that loop in Python do
not (use processes). ``concurrent.futures.ProcessPoolExecutor(n)``: the run function must
be importable by the workers (a module's top-level function; a script's functions work
with the default "fork" start method on Linux). A Dask cluster:
``dask.distributed.Client("tcp://host:8786").get_executor()``. Ray (not a dependency, not
tested here): an Executor whose ``submit(fn, *args)`` calls ``ray.remote(fn).remote(*args)``
and returns the ObjectRef's ``.future()`` (a concurrent.futures.Future) serves, as does the
``concurrent.futures`` adapter of Ray versions that ship one. Runs travel as (run, params,
seed): worlds are built inside the run, so nothing of a World is pickled.

Streaming and resume: with ``out`` (a .csv path) every finished row is appended to the
file at once (floats written exactly: ``repr``, which reads back to the same bits). A
sweep started again with the same ``out`` reads the rows there and runs only what is
missing: a run counts as done when its row has no error (failed runs are run again).
Rows of the file that are not in this sweep's grid are kept in the file and left out of
the table. When pyarrow is installed and ``out`` ends with ``.parquet``, the rows stream
to ``<out without .parquet>.csv`` and the whole table is written to ``out`` as Parquet at
the end.

Command line (``millipede sweep``, or ``python -c "from millipede.sweep import main; main()"``):

    millipede sweep SPEC.toml [--executor local|processes|dask://HOST:PORT] [--jobs N]
                              [--out DIR] [--no-progress]

SPEC.toml::

    run = "millipede.gait:sweep_run"     # module:function, importable by the workers
    seeds = 4                            # an int n (seeds 0 .. n-1) or a list of ints
    [grid]                               # every combination of these lists
    push_speed = [1.0, 1.5]
    seconds = [2.0]

It writes DIR/results.csv (streamed; DIR/results.parquet too with pyarrow) and prints the
table's figures (means over the seeds) when done. ``--executor local``: threads of this
process; ``processes``: a ProcessPoolExecutor of ``--jobs`` processes (default: one per
core); ``dask://HOST:PORT``: the Dask scheduler there (dask.distributed must be installed).
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import csv
import importlib
import itertools
import math
import numbers
import os
import sys
import time
from collections.abc import Iterable, Mapping
from typing import Any, Callable

from millipede._checks import (
    MAX_DEPTH,
    MAX_TEXT_BYTES,
    FileFormatError,
    clip,
    cut,
    decode_text,
    described,
    nesting_depth_over,
    path_argument,
    read_limited,
)

__all__ = ["sweep", "load_spec", "add_sweep_command", "main", "MAX_RUNS"]

_RESERVED = ("seed", "wall_s", "error")
MAX_RUNS = 10_000_000  # runs in one sweep (grid combinations x seeds)


def _call(run: Callable[[dict, int], dict], params: dict, seed: int) -> dict:
    """One run, in the worker: its figures, wall time and error (never raises an Exception)."""
    start = time.perf_counter()
    try:
        figures = run(dict(params), seed)
        error = None
        if not isinstance(figures, Mapping):
            figures, error = {}, f"TypeError: run must return a dict (got {type(figures).__name__})"
        else:
            figures = dict(figures)
            errors = []
            for name, value in list(figures.items()):
                if not isinstance(name, str):
                    errors.append(f"TypeError: figure names must be str (got {name!r})")
                    del figures[name]
                elif name in params or name in _RESERVED:
                    errors.append(
                        f"ValueError: figure {name!r} has the name of a parameter or of a column of the table"
                    )
                    del figures[name]
                else:
                    try:
                        figures[name] = _scalar(value)
                    except TypeError:
                        # the row stays, with its other figures: this one is missing (None)
                        figures[name] = None
                        errors.append(
                            f"TypeError: figure {name!r} must be a number, bool, str or None "
                            f"(got {type(value).__name__})"
                        )
            error = "; ".join(errors) or None
    except KeyboardInterrupt:
        raise
    except BaseException as e:  # a failing run is a row, not the end of the sweep (SystemExit too)
        figures, error = {}, f"{type(e).__name__}: {clip(str(e), 1000)}"
    return {"figures": figures, "wall_s": time.perf_counter() - start, "error": error}


def _scalar(value: Any) -> Any:
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        return float(value)
    if hasattr(value, "item") and getattr(value, "ndim", None) == 0:  # a numpy scalar or 0-d array
        return _scalar(value.item())
    raise TypeError(type(value).__name__)


def _cell(value: Any) -> str:
    """How a value is written in the CSV; floats exactly (repr reads back to the same bits)."""
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _parse(text: str) -> Any:
    """A CSV cell read back: None, bool, int, float (bitwise what was written) or str."""
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


class _Journal:
    """The CSV file rows stream to: append-only, one row per finished run; a later row of
    the same run replaces an earlier one when read. A new column rewrites the file."""

    def __init__(self, path: str, names: list[str]):
        self.path, self.names = path, names
        self.columns: list[str] = []
        self.rows: list[dict[str, str]] = []  # as text, as in the file
        if os.path.exists(path):
            try:
                self._read(path, names)
            except (FileFormatError, OSError):
                raise
            except (csv.Error, ValueError) as e:  # UnicodeDecodeError is a ValueError
                raise FileFormatError(
                    f"{path}: a damaged results file ({type(e).__name__}: {clip(str(e))}); "
                    "move it away to start the sweep again"
                ) from None

    def _read(self, path: str, names: list[str]) -> None:
        if not os.path.isfile(path):
            raise FileFormatError(f"{path}: not a regular file (the sweep's out must be a .csv file)")
        with open(path, "rb+") as f:  # drop a line cut short by a stopped sweep
            data = f.read()
            if data and not data.endswith(b"\n"):
                f.truncate(data.rfind(b"\n") + 1)
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.DictReader(f)
            self.columns = list(reader.fieldnames or [])
            missing = [c for c in [*names, *_RESERVED] if c not in self.columns]
            if self.columns and missing:
                raise FileFormatError(
                    f"sweep out={path!r} holds another sweep: it has no column "
                    f"{cut(missing[0])} (its columns: {clip(', '.join(self.columns))})"
                )
            for row in reader:
                if None in row or any(v is None for v in row.values()):
                    continue  # a damaged row
                self.rows.append(row)

    def done(self) -> dict[tuple, dict[str, str]]:
        """The rows without error, by run key (the last one of a run wins)."""
        out = {}
        for row in self.rows:
            key = tuple(row[n] for n in self.names) + (row["seed"],)
            if row["error"] == "":
                out[key] = row
            else:
                out.pop(key, None)
        return out

    def append(self, row: dict[str, Any]) -> None:
        text = {k: _cell(v) for k, v in row.items()}
        new = [k for k in text if k not in self.columns]
        if new:
            fixed = [*self.names, "seed"]
            figures = [c for c in self.columns if c not in fixed and c not in ("wall_s", "error")]
            self.columns = [
                *fixed,
                *figures,
                *[k for k in new if k not in fixed + ["wall_s", "error"]],
                "wall_s",
                "error",
            ]
            self.rows.append(text)
            tmp = self.path + ".tmp"
            with open(tmp, "w", newline="") as f:
                w = csv.DictWriter(f, self.columns, restval="")
                w.writeheader()
                w.writerows(self.rows)
            os.replace(tmp, self.path)
            return
        self.rows.append(text)
        with open(self.path, "a", newline="") as f:
            csv.DictWriter(f, self.columns, restval="").writerow(text)


class _Progress:
    """tqdm's bar when tqdm is installed, else a plain line every 2 s (and at the end)."""

    def __init__(self, enabled: bool | str, total: int, done: int):
        self.total, self.count, self.failed = total, done, 0
        self.bar = None
        self.enabled = bool(enabled)
        self.label = enabled if isinstance(enabled, str) else "sweep"
        self.start = self.last = time.perf_counter()
        if not enabled:
            return
        try:
            from tqdm import tqdm
        except ImportError:
            print(f"{self.label}: {total} runs, {done} done before", file=sys.stderr, flush=True)
        else:
            self.bar = tqdm(total=total, initial=done, desc=self.label, unit="run", file=sys.stderr, dynamic_ncols=True)

    def update(self, failed: bool) -> None:
        self.count += 1
        self.failed += failed
        if self.bar is not None:
            self.bar.update(1)
            if failed:
                self.bar.set_postfix(failed=self.failed)
        elif self.enabled:
            now = time.perf_counter()
            if now - self.last >= 2.0 or self.count == self.total:
                self.last = now
                print(
                    f"{self.label}: {self.count}/{self.total} runs ({self.failed} failed), {now - self.start:.0f} s",
                    file=sys.stderr,
                    flush=True,
                )

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _check_value(where: str, value: Any) -> Any:
    try:
        return _scalar(value)
    except TypeError:
        raise TypeError(f"{where} must be a number, bool, str or None (got {type(value).__name__})") from None


def _tasks(grid: Mapping[str, Iterable], seeds) -> tuple[list[str], list[tuple[dict, int]]]:
    if not isinstance(grid, Mapping):
        raise TypeError(f"grid must be a dict of lists (got {type(grid).__name__})")
    names, values = [], []
    for name, vals in grid.items():
        if not isinstance(name, str):
            raise TypeError(f"grid keys must be str (got {name!r})")
        if name in _RESERVED:
            raise ValueError(f"grid[{name!r}]: {name!r} is a column of the table; name the parameter otherwise")
        if isinstance(vals, (str, bytes)) or not isinstance(vals, Iterable):
            raise TypeError(f"grid[{name!r}] must be a list of values (got {type(vals).__name__})")
        vals = [_check_value(f"grid[{name!r}][{i}]", v) for i, v in enumerate(itertools.islice(vals, MAX_RUNS + 1))]
        if len(vals) > MAX_RUNS:
            raise ValueError(f"grid[{name!r}] holds more than the {MAX_RUNS} runs a sweep may have")
        if not vals:
            raise ValueError(f"grid[{name!r}] must hold at least one value (got [])")
        names.append(name)
        values.append(vals)
    if isinstance(seeds, bool) or not isinstance(seeds, (numbers.Integral, Iterable)):
        raise TypeError(f"seeds must be an int n (seeds 0 .. n-1) or a list of ints (got {type(seeds).__name__})")
    combos = math.prod(len(v) for v in values)
    if isinstance(seeds, numbers.Integral):
        if seeds < 1:
            raise ValueError(f"seeds must be >= 1 (got {cut(seeds)})")
        if combos * seeds > MAX_RUNS:
            raise ValueError(
                f"seeds = {cut(seeds)} with {combos} grid combination(s) makes {cut(combos * seeds)} runs: "
                f"more than the {MAX_RUNS} a sweep may have"
            )
        seeds = range(int(seeds))
    elif isinstance(seeds, (str, bytes, Mapping)):
        raise TypeError(f"seeds must be an int n (seeds 0 .. n-1) or a list of ints (got {type(seeds).__name__})")
    seeds = list(itertools.islice(seeds, MAX_RUNS + 1))
    for i, s in enumerate(seeds):
        if isinstance(s, bool) or not isinstance(s, numbers.Integral):
            raise TypeError(f"seeds[{i}] must be an int (got {type(s).__name__})")
    if not seeds:
        raise ValueError("seeds must hold at least one seed (got [])")
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds must not repeat (got {cut(seeds)})")
    if combos * len(seeds) > MAX_RUNS:
        raise ValueError(
            f"the grid's {cut(combos)} combination(s) x {len(seeds)} seed(s) make "
            f"{cut(combos * len(seeds))} runs: more than the {MAX_RUNS} a sweep may have"
        )
    tasks = [(dict(zip(names, combo)), int(s)) for combo in itertools.product(*values) for s in seeds]
    return names, tasks


def _table(rows: list[dict], names: list[str]):
    columns = [*names, "seed"]
    for r in rows:
        columns += [k for k in r if k not in columns and k not in ("wall_s", "error")]
    columns += ["wall_s", "error"]
    try:
        import pandas as pd
    except ImportError:
        return [{c: r.get(c) for c in columns} for r in rows]
    frame = pd.DataFrame([{c: r.get(c) for c in columns} for r in rows], columns=columns)
    # one way for "no error": None (an object column; pandas would make it NaN beside strings)
    frame["error"] = pd.Series([r.get("error") for r in rows], index=frame.index, dtype=object)
    return frame


def sweep(
    run: Callable[[dict, int], dict],
    grid: Mapping[str, Iterable],
    seeds,
    executor: cf.Executor | None = None,
    progress: bool | str = True,
    out: str | os.PathLike | None = None,
):
    """Runs ``run(params, seed)`` for every combination of ``grid`` (a dict of lists of
    numbers, bools or str) and every seed of ``seeds`` (an int n: 0 .. n-1, or a list of
    ints) on ``executor`` (any concurrent.futures.Executor; None: threads of this process,
    one per core), and returns the table: a pandas DataFrame if pandas is installed, else a
    list of dicts, one row per run in grid order (the last key fastest, then the seeds):
    the parameters, ``seed``, the run's figures (numbers, bools, str or None), ``wall_s``
    [s] and ``error`` (None, or "Type: message" when the run raised: it stays a row).

    ``progress``: a progress bar (tqdm if installed, else a plain line every 2 s) on stderr;
    a str is the bar's label (default "sweep").
    ``out``: a .csv path the rows stream to as they finish; a sweep run again with the same
    ``out`` skips the runs whose rows are there without error (resume). A ``.parquet`` path
    (pyarrow needed) streams to the .csv beside it and writes the Parquet file at the end.
    The module's docstring says more (executors, the command line). Raises TypeError or
    ValueError naming the argument on a bad grid or seeds (at most ``MAX_RUNS`` = 10^7 runs),
    run, executor, progress or out (a path without NUL bytes); FileFormatError naming the
    file for an ``out`` that is not a results file this sweep can resume.
    """
    if not callable(run):
        raise TypeError(f"run must be callable (got {type(run).__name__})")
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise TypeError(
            f"executor must be a concurrent.futures.Executor (with submit) or None, got {described(executor)}"
        )
    if not isinstance(progress, (bool, str)):
        raise TypeError(f"progress must be True, False or a label (str), got {described(progress)}")
    names, tasks = _tasks(grid, seeds)
    parquet = None
    journal = None
    if out is not None:
        path = os.fspath(path_argument(out, "sweep: out"))
        if path.endswith(".parquet"):
            import pyarrow  # noqa: F401  (ImportError now, not after the sweep)

            parquet, path = path, path[: -len(".parquet")] + ".csv"
        try:
            os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        except OSError as e:
            raise OSError(f"sweep: out {cut(path)}: cannot make its folder ({e.strerror or e})") from None
        try:
            journal = _Journal(path, names)
        except OSError as e:
            raise OSError(f"sweep: out {cut(path)}: cannot read or write it ({e.strerror or e})") from None
    results: list[dict | None] = [None] * len(tasks)
    if journal is not None:
        done = journal.done()
        for i, (params, seed) in enumerate(tasks):
            row = done.get(tuple(_cell(params[n]) for n in names) + (_cell(seed),))
            if row is not None:
                figures = {k: _parse(v) for k, v in row.items() if k not in names and k != "seed"}
                results[i] = {**params, "seed": seed, **figures}
    todo = [i for i, r in enumerate(results) if r is None]
    bar = _Progress(progress, len(tasks), len(tasks) - len(todo))
    own = executor is None
    if own:
        executor = cf.ThreadPoolExecutor(max_workers=os.cpu_count() or 1)
    futures: dict[cf.Future, int] = {}
    try:
        for i in todo:
            params, seed = tasks[i]
            futures[executor.submit(_call, run, params, seed)] = i
        for fut in cf.as_completed(futures):
            i = futures[fut]
            params, seed = tasks[i]
            try:
                r = fut.result()
            except KeyboardInterrupt:
                raise
            except BaseException as e:  # the executor lost the run (a worker died, SystemExit, ...)
                r = {"figures": {}, "wall_s": math.nan, "error": f"{type(e).__name__}: {clip(str(e), 1000)}"}
            row = {**params, "seed": seed, **r["figures"], "wall_s": r["wall_s"], "error": r["error"]}
            results[i] = row
            if journal is not None:
                journal.append(row)
            bar.update(r["error"] is not None)
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
    finally:
        bar.close()
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    table = _table(results, names)
    if parquet is not None:
        import pandas as pd

        frame = table if isinstance(table, pd.DataFrame) else pd.DataFrame(table)
        frame.to_parquet(parquet)
    return table


# --- the command line -------------------------------------------------------------------


def load_spec(path: str | os.PathLike) -> dict:
    """Reads a sweep SPEC (TOML): ``run = "module:function"``, ``seeds`` (an int n or a
    list of ints) and a ``[grid]`` table of lists. Returns {"run": the function, "run_name",
    "grid", "seeds"}; FileNotFoundError, or ValueError (FileFormatError) naming the file and
    the field on a bad spec: not a regular file of at most 256 MiB, not TOML, nested deeper
    than 32 levels, a run that cannot be imported (whatever its module raises)."""
    try:
        import tomllib
    except ImportError:  # Python < 3.11
        import tomli as tomllib
    path = path_argument(path, "load_spec: path")
    text = decode_text(read_limited(path, MAX_TEXT_BYTES, "sweep SPEC"), path, "sweep SPEC")
    try:
        spec = tomllib.loads(text)
    except RecursionError:
        raise FileFormatError(f"{path}: nested deeper than Python can parse") from None
    except ValueError as e:
        raise FileFormatError(f"{path}: not valid TOML: {clip(str(e))}") from None
    deep = nesting_depth_over(spec, MAX_DEPTH)
    if deep is not None:
        raise FileFormatError(f"{path}: {deep}: nested deeper than {MAX_DEPTH} levels")
    unknown = sorted(set(spec) - {"run", "grid", "seeds"})
    if unknown:
        raise FileFormatError(f"{path}: unknown field {cut(unknown[0])} (a spec has run, seeds and [grid])")
    name = spec.get("run")
    if not isinstance(name, str) or name.count(":") != 1:
        raise FileFormatError(f"{path}: run must be 'module:function' (got {cut(name)})")
    module, function = name.split(":")
    try:
        fn = getattr(importlib.import_module(module), function)
    except KeyboardInterrupt:
        raise
    except BaseException as e:  # ImportError, AttributeError, and whatever the module raises on import
        raise FileFormatError(
            f"{path}: run = {cut(name)} cannot be imported ({type(e).__name__}: {clip(str(e))})"
        ) from None
    if not callable(fn):
        raise FileFormatError(f"{path}: run = {cut(name)} is not a function (a {type(fn).__name__})")
    grid = spec.get("grid", {})
    if not isinstance(grid, dict):
        raise FileFormatError(f"{path}: grid must be a table of lists (got {type(grid).__name__})")
    grid = {k: v if isinstance(v, list) else [v] for k, v in grid.items()}
    if "seeds" not in spec:
        raise FileFormatError(f"{path}: seeds is missing (an int n, seeds 0 .. n-1, or a list of ints)")
    return {"run": fn, "run_name": name, "grid": grid, "seeds": spec["seeds"]}


def _executor(spec: str, jobs: int | None):
    """The executor of ``--executor`` with ``--jobs`` workers; ValueError naming the option."""
    if jobs is not None and jobs < 1:
        raise ValueError(f"--jobs {jobs}: expected an integer >= 1 (workers; default: one per core)")
    if spec == "local":
        return cf.ThreadPoolExecutor(max_workers=jobs or os.cpu_count() or 1), None
    if spec == "processes":
        return cf.ProcessPoolExecutor(max_workers=jobs or os.cpu_count() or 1), None
    if spec.startswith("dask://"):
        try:
            from dask.distributed import Client
        except ImportError:
            raise ValueError("--executor dask://... needs dask.distributed (pip install 'millipede[dask]')") from None
        try:
            client = Client("tcp://" + spec[len("dask://") :], timeout=10)
        except (OSError, ValueError, TypeError) as e:
            raise ValueError(f"--executor {cut(spec)}: cannot connect ({type(e).__name__}: {clip(str(e))})") from None
        return client.get_executor(), client
    raise ValueError(f"--executor must be local, processes or dask://HOST:PORT (got {cut(spec)})")


def _summary(table, names: list[str]) -> str:
    rows = table if isinstance(table, list) else table.to_dict("records")
    figures = []
    for r in rows:
        figures += [
            k
            for k, v in r.items()
            if k not in figures
            and k not in names
            and k not in _RESERVED
            and isinstance(v, (int, float))
            and not isinstance(v, bool)
        ]
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault(tuple(r[n] for n in names), []).append(r)
    header = [*names, "runs", "failed", *[f"{f} (mean)" for f in figures]]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for key, rs in groups.items():
        ok = [r for r in rs if r["error"] is None]
        means = []
        for f in figures:
            v = [r[f] for r in ok if isinstance(r.get(f), (int, float)) and math.isfinite(r[f])]
            means.append(f"{sum(v) / len(v):.6g}" if v else "-")
        lines.append("| " + " | ".join([*map(str, key), str(len(rs)), str(len(rs) - len(ok)), *means]) + " |")
    return "\n".join(lines)


def run_sweep_command(args: argparse.Namespace) -> int:
    """``millipede sweep``: runs a SPEC's sweep, streams DIR/results.csv, prints a summary."""

    def fail(message: str) -> int:
        print(f"millipede sweep: {clip(message, 600)}", file=sys.stderr)
        return 2

    try:
        spec = load_spec(args.spec)
    except (OSError, ValueError, TypeError) as e:
        return fail(str(e) if str(args.spec) in str(e) else f"{args.spec}: {e}")
    try:
        path_argument(args.out, "--out")
        os.makedirs(args.out, exist_ok=True)
    except (TypeError, ValueError) as e:
        return fail(str(e))
    except OSError as e:
        return fail(f"--out {cut(args.out)}: cannot write there ({e.strerror or e})")
    try:
        executor, client = _executor(args.executor, args.jobs)
    except ValueError as e:
        return fail(str(e))
    out = os.path.join(args.out, "results.csv")
    try:
        import pyarrow  # noqa: F401

        out = os.path.join(args.out, "results.parquet")
    except ImportError:
        pass
    try:
        with executor:
            table = sweep(
                spec["run"], spec["grid"], spec["seeds"], executor=executor, progress=not args.no_progress, out=out
            )
    except FileFormatError as e:  # results.csv: it names itself, not the SPEC
        return fail(str(e))
    except OSError as e:
        return fail(f"--out {cut(args.out)}: {e}")
    except (TypeError, ValueError) as e:
        return fail(f"{args.spec}: {e}")
    finally:
        if client is not None:
            client.close()
    rows = table if isinstance(table, list) else table.to_dict("records")
    failed = [r for r in rows if r["error"] is not None]
    print(f"{spec['run_name']}: {len(rows)} runs, {len(failed)} failed; rows in {out}")
    print(_summary(table, list(spec["grid"])))
    for r in failed[:10]:
        print(f"failed: seed {r['seed']} {', '.join(f'{n}={r[n]}' for n in spec['grid'])}: {r['error']}")
    return 1 if failed else 0


def add_sweep_command(subparsers) -> argparse.ArgumentParser:
    """Adds ``sweep`` to an argparse subparsers object (``millipede sweep``); its handler is
    ``args.func(args)`` -> exit status (0: every run ok, 1: some failed, 2: a bad spec)."""
    p = subparsers.add_parser(
        "sweep",
        help="run a sweep SPEC.toml (a run function over a grid and seeds)",
        description="Runs run(params, seed) of a SPEC.toml over its grid and seeds; the rows "
        "stream to DIR/results.csv, and a sweep run again resumes.",
    )
    p.add_argument("spec", metavar="SPEC.toml", help="run = 'module:function', seeds = n or [..], [grid] of lists")
    p.add_argument("--executor", default="local", help="local (threads, the default), processes, or dask://HOST:PORT")
    p.add_argument("--jobs", type=int, default=None, help="workers of local or processes, >= 1 (default: one per core)")
    p.add_argument("--out", default="sweep-out", help="output folder (default sweep-out)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run_sweep_command)
    return p


def main(argv: list[str] | None = None) -> int:
    """``millipede sweep ...`` on its own: ``main(["SPEC.toml", "--out", "DIR"])``."""
    from millipede.cli import UserError, _Parser

    ap = _Parser(prog="millipede")
    sub = ap.add_subparsers(dest="command", required=True)
    add_sweep_command(sub)
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] != "sweep":
        argv = ["sweep", *argv]
    try:
        args = ap.parse_args(argv)
    except UserError as e:
        print(f"millipede: error: {e}", file=sys.stderr)
        return 2
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
