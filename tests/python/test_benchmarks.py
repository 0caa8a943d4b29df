"""The benchmarks are not tests, but CI runs each once at its smallest size (--quick) so that
they keep running: the suite writes its tables and plots, the C++ benchmarks exit 0."""

from __future__ import annotations

import csv
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def rows_of(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


BUILT = [ROOT / "build" / "cpp" / "benchmarks", ROOT / "build" / "bench" / "benchmarks"]


def test_the_suite_runs_quick_and_writes_its_tables(tmp_path):
    r = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "suite.py"), "--quick", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    for name in ("cost", "stability", "accuracy", "energy", "walk"):
        rows = rows_of(tmp_path / f"{name}.csv")
        engines = {row["engine"] for row in rows}
        assert {"implicit", "implicit_scalar", "explicit"} <= engines, (name, engines)
    cost = {row["engine"]: float(row["ns_per_node_step"]) for row in rows_of(tmp_path / "cost.csv")}
    assert all(math.isfinite(v) and v > 0 for k, v in cost.items() if not k.startswith("dense")), cost
    # the implicit integrator is unconditionally stable on the chain; the explicit one is not
    stab = {row["engine"]: float(row["ratio"]) for row in rows_of(tmp_path / "stability.csv")}
    assert stab["implicit"] > 100 and stab["explicit"] < 1.0, stab
    assert (tmp_path / "suite.md").read_text().count("|") > 20
    # part 7: the walking creature against dt, every engine, with its plot
    dts = rows_of(tmp_path / "dt_convergence.csv")
    assert {"implicit", "implicit_scalar", "explicit"} <= {row["engine"] for row in dts}
    assert all(float(row["speed_mm_s"]) > 0 for row in dts), dts
    for png in ("cost.png", "stability.png", "accuracy.png", "dt_convergence.png"):
        assert (tmp_path / png).stat().st_size > 5000


@pytest.mark.parametrize("name", ["bench_integrators", "bench_walk", "bench_perception"])
def test_a_cpp_benchmark_runs_quick(name):
    exe = next((d / name for d in BUILT if (d / name).exists()), None)
    if exe is None:
        pytest.skip(f"{name} is not built (bash scripts/test.sh builds it into build/cpp)")
    r = subprocess.run([str(exe), "--quick"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "ratio" in r.stdout or "x real time" in r.stdout or "us" in r.stdout


@pytest.mark.parametrize("script", ["backend_study.py", "backend_cost.py"])
def test_a_backend_benchmark_runs_quick(script):
    r = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / script), "--quick"], capture_output=True, text=True, timeout=600
    )
    assert r.returncode == 0, r.stderr[-3000:]
    assert "| native" in r.stdout or "| | native" in r.stdout


def test_the_scaling_benchmark_runs_at_small_sizes():
    # benchmarks/scaling.py, each size in a fresh process: its table, one row a size
    r = subprocess.run(
        [
            sys.executable,
            str(ROOT / "benchmarks" / "scaling.py"),
            "--segments",
            "30",
            "60",
            "--warm",
            "5",
            "--steps",
            "5",
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    lines = r.stdout.splitlines()
    rows = [line.split() for line in lines[2:4]]
    assert [row[0] for row in rows] == ["30", "60"]
    assert all(float(row[1]) > 0.0 for row in rows)  # (the RSS of so small a body may not move)
    # then World.memory per segment: the checkpoint a copy of the state, the total their sum at least
    assert lines[4].startswith("World.memory")
    header = lines[5].split()
    parts = [dict(zip(header, line.split())) for line in lines[6:8]]
    assert [p["segments"] for p in parts] == ["30", "60"]
    for p in parts:
        assert float(p["state"]) == float(p["backups"]) > 0.0
        assert float(p["total"]) >= float(p["state"]) + float(p["backups"])
