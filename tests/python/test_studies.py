"""The studies and the batch benchmark run on the sweep API and the batch, at their smallest
size (they are not tests; this keeps them running)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def run(script, *args):
    r = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / script), *args], capture_output=True, text=True, timeout=600
    )
    assert r.returncode == 0, r.stderr[-3000:]
    return r


def test_the_gait_study_runs_on_sweeps_and_resumes_from_its_rows(tmp_path):
    args = [
        "--starts",
        "3",
        "--ablation-starts",
        "2",
        "--seconds",
        "3",
        "--only",
        "starts,gears,timestep",
        "--jobs",
        "2",
        "--out",
        str(tmp_path),
    ]
    first = run("gait_study.py", *args)
    assert "### 3 random starts, default parameters" in first.stdout and "### gears" in first.stdout
    assert "starts" in first.stderr  # a progress bar per table
    assert (tmp_path / "starts.csv").exists() and (tmp_path / "timestep-0.25ms.csv").exists()
    again = run("gait_study.py", *args)  # every row read back: the same tables
    assert [line for line in again.stdout.splitlines() if line.startswith("|")] == [
        line for line in first.stdout.splitlines() if line.startswith("|")
    ]


def test_the_gait_studys_gear_and_centipede_tables_run(tmp_path):
    plot = tmp_path / "gears.png"
    r = run(
        "gait_study.py",
        "--ablation-starts",
        "1",
        "--seconds",
        "3",
        "--only",
        "gears,centipede,gearchange,newablation",
        "--jobs",
        "2",
        "--no-progress",
        "--plot",
        str(plot),
    )
    for title in (
        "### gears (set_gear's mapping)",
        "### centipede",
        "### gear change while walking",
        "### ablation of the new pieces",
    ):
        assert title in r.stdout
    assert r.stdout.count("| gear legs |") == 6 and r.stdout.count("| default creature |") == 6
    assert r.stdout.count("| default legs, own rules in every gear |") == 6
    assert "| centipede, set_gear(0.275) |" in r.stdout
    assert plot.exists() and plot.stat().st_size > 0


def test_the_foraging_study_runs_on_sweeps():
    r = run("forage_study.py", "--fields", "2", "--seconds", "4", "--antenna-fields", "1", "--no-progress")
    assert "### 2 random cluttered fields" in r.stdout and "### antenna length vs obstacle hits" in r.stdout
    assert r.stdout.count("| the default brain") == 4


def test_the_batch_benchmark_runs_quick():
    r = run("batch_throughput.py", "--quick")
    assert "| 2 |" in r.stdout and "every world's state bitwise the same on 1, 2 thread(s)" in r.stdout


def test_the_studies_take_params_and_world_for_every_run(tmp_path):
    # --params / --world: MillipedeParams and WorldParams fields of every run, echoed in the header
    args = ["--starts", "2", "--seconds", "3", "--only", "starts", "--jobs", "1", "--no-progress"]
    lever = run(
        "gait_study.py",
        *args,
        "--params",
        '{"foot_slip": "coulomb"}',
        "--world",
        '{"dt": 0.004, "implicit_bending": true}',
    )
    assert "MillipedeParams {'foot_slip': 'coulomb'}" in lever.stdout
    assert "WorldParams {'dt': 0.004, 'implicit_bending': True}" in lever.stdout
    plain = run("gait_study.py", *args)
    rows = lambda r: [line for line in r.stdout.splitlines() if line.startswith("| ")]  # noqa: E731
    assert rows(lever) != rows(plain)  # the runs changed with them
    r = run(
        "forage_study.py",
        "--fields",
        "1",
        "--seconds",
        "2",
        "--no-antenna",
        "--no-progress",
        "--dt",
        "0.004",
        "--params",
        '{"foot_slip": "coulomb"}',
        "--world",
        '{"implicit_bending": true}',
    )
    assert "### 1 random cluttered fields" in r.stdout and "dt 4 ms" in r.stdout
    bad = subprocess.run(
        [
            sys.executable,
            str(ROOT / "benchmarks" / "forage_study.py"),
            "--fields",
            "1",
            "--params",
            '{"foot_slipp": "coulomb"}',
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert bad.returncode != 0 and "foot_slipp" in bad.stderr
