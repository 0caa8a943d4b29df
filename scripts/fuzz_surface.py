"""Fuzzes what issue 30 hardened: recordings (mutated headers, arrays and spec, truncated
and bit-flipped .npz and .h5 files), scenario files (mutated TOML and JSON values),
save_scenario -> load_scenario round trips, the CLI's bad arguments and files, and the
env's and sweep's arguments. It runs the `fuzz_*` properties of tests/python/test_fuzz.py
for these entry points in child processes (a crash kills a child, not the run; a child
silent for 60 s is a hang) and prints the counts: cases, crashes, hangs, invalid inputs
accepted, weak refusals (not ValueError/TypeError, or without the file or argument named;
for the CLI: an exit status other than 0 or 2, a traceback, or more than one line).

    PYTHONPATH=python .venv/bin/python scripts/fuzz_surface.py            # 4,200 cases
    PYTHONPATH=python .venv/bin/python scripts/fuzz_surface.py --scale 0.1

Exit status 0 when there are no crashes, hangs or invalid inputs accepted and under 2%
weak refusals, else 1.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# cases per property (4,200 in all)
PLAN = {
    "fuzz_recording_load": 1200,
    "fuzz_scenario_load": 1100,
    "fuzz_save_load_round_trip": 600,
    "fuzz_cli_bad_args": 700,
    "fuzz_env_and_sweep_arguments": 600,
}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scale", type=float, default=1.0, help="times the planned cases per property (default 1)")
    args = ap.parse_args(argv)
    if not args.scale > 0:
        ap.error(f"--scale must be > 0 (got {args.scale})")
    # (the cases name files relative to the working folder: a sweep's `out`, the CLI's --out)
    os.chdir(tempfile.mkdtemp(prefix="millipede-fuzz-"))
    spec = importlib.util.spec_from_file_location("millipede_test_fuzz", ROOT / "tests" / "python" / "test_fuzz.py")
    fuzz = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(fuzz)
    totals = {}
    for name, cases in PLAN.items():
        n = max(1, int(round(cases * args.scale)))
        print(f"{name}: {n} cases", flush=True)
        for k, v in fuzz.harness(n, [name]).items():
            totals[k] = totals.get(k, 0) + v
    refusals = sum(totals.get(k, 0) for k in ("refused", "unnamed", "wrong_error"))
    weak = totals.get("unnamed", 0) + totals.get("wrong_error", 0)
    cases = sum(totals.get(k, 0) for k in (*fuzz.CATEGORIES, "crash", "hang"))
    print("\n== issue 30 surface fuzz, all properties ==")
    print(f"cases: {cases}")
    print(f"crashes: {totals.get('crash', 0)}")
    print(f"hangs: {totals.get('hang', 0)}")
    print(f"invalid accepted: {totals.get('invalid', 0)}")
    print(f"accepted valid: {totals.get('accepted', 0)}")
    print(f"weak refusals: {weak} of {refusals} refusals ({100.0 * weak / max(refusals, 1):.2f}%)")
    print(f"errors of the fuzzer itself: {totals.get('fuzzer_error', 0)}")
    bad = totals.get("crash", 0) + totals.get("hang", 0) + totals.get("invalid", 0) + totals.get("fuzzer_error", 0)
    return 0 if bad == 0 and weak <= 0.02 * max(refusals, 1) else 1


if __name__ == "__main__":
    sys.exit(main())
