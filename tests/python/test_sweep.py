"""millipede.sweep: a run function over a grid and seeds, on threads, processes and a real
Dask cluster; failures kept as rows; a stopped sweep resumes where it stopped."""

import concurrent.futures as cf
import hashlib
import math
import multiprocessing
import sys
import threading

import pytest

import millipede as mp
from millipede import gait

pd = pytest.importorskip("pandas")

GRID = {"push_speed": [1.0, 1.5], "swing_speed": [2.5, 3.0, 3.5], "seconds": [2.0]}


def walk(params, seed):
    """A short walk: the head's displacement and a hash of the final state (the bits)."""
    w = mp.World(mp.WorldParams(seed=seed))
    m = w.add_millipede(mp.MillipedeParams(segments=10, push_speed=params["push_speed"]), random_legs=True, brain=False)
    w.step(round(params["seconds"] / w.params.dt))
    if params.get("fail") and seed == 1:
        raise ArithmeticError(f"seed {seed} fails on purpose")
    return {
        "x": float(m.positions[0, 0]),
        "y": m.positions[0, 1],
        "state": hashlib.sha1(w.get_state()).hexdigest(),
        "stance": int(m.leg_stance.sum()),
    }


def figures(table):
    return table.drop(columns=["wall_s"])


def test_the_table_has_a_row_per_run_in_grid_order():
    table = mp.sweep(walk, {"push_speed": [1.0, 1.5], "seconds": [0.5]}, seeds=[3, 4], progress=False)
    assert list(table.columns) == ["push_speed", "seconds", "seed", "x", "y", "state", "stance", "wall_s", "error"]
    assert table[["push_speed", "seed"]].values.tolist() == [[1.0, 3], [1.0, 4], [1.5, 3], [1.5, 4]]
    assert table["error"].isna().all()
    assert (table["wall_s"] > 0).all()
    # each row is the run done alone
    alone = walk({"push_speed": 1.5, "seconds": 0.5}, 4)
    assert table.iloc[3]["x"] == alone["x"] and table.iloc[3]["state"] == alone["state"]
    assert table["state"].nunique() == 4


def test_threads_and_processes_give_the_same_table_bit_for_bit():
    grid = {"push_speed": [1.0, 1.5], "seconds": [2.0]}
    threads = mp.sweep(gait.sweep_run, grid, seeds=2, progress=False)
    # forkserver: no fork of this (threaded) process; the run is importable by the workers
    with cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("forkserver")) as pool:
        processes = mp.sweep(gait.sweep_run, grid, seeds=2, executor=pool, progress=False)
    pd.testing.assert_frame_equal(figures(threads), figures(processes), check_exact=True)
    assert threads["speed_bl_s"].nunique() == 4


@pytest.mark.slow
def test_a_sweep_on_a_dask_cluster_gives_the_in_process_table_bit_for_bit(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    local = mp.sweep(gait.sweep_run, GRID, seeds=2, progress=False)
    # loopback only; the scheduler's HTTP server on a free loopback port (dashboard_address=None
    # would still take 8787, which another cluster on the machine may hold)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address="127.0.0.1:0"
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        assert len(client.scheduler_info()["workers"]) == 2
        remote = mp.sweep(gait.sweep_run, GRID, seeds=2, executor=client.get_executor(), progress=False)
        # the runs ran in the two worker processes, not here
        pids = set(client.run(lambda: __import__("os").getpid()).values())
        # the command line on the same cluster: --executor dask://HOST:PORT
        from millipede.sweep import main

        spec = tmp_path / "spec.toml"
        spec.write_text(
            'run = "millipede.gait:sweep_run"\nseeds = 2\n[grid]\npush_speed = [1.0, 1.5]\n'
            "swing_speed = [2.5, 3.0, 3.5]\nseconds = [2.0]\n"
        )
        address = cluster.scheduler_address.removeprefix("tcp://")
        assert main([str(spec), "--executor", f"dask://{address}", "--out", str(tmp_path / "o"), "--no-progress"]) == 0
    assert len(pids) == 2
    assert len(remote) == 2 * 3 * 2
    from_cli = pd.read_csv(tmp_path / "o" / "results.csv")
    assert len(from_cli) == 12 and from_cli["error"].isna().all()
    assert remote["error"].isna().all()
    pd.testing.assert_frame_equal(figures(local), figures(remote), check_exact=True)
    # 12 different runs: the comparison is of 12 different trajectories
    assert local["speed_bl_s"].nunique() == 12


def test_a_failing_run_is_a_row_with_its_error_and_the_rest_runs():
    table = mp.sweep(walk, {"push_speed": [1.0, 1.5], "seconds": [0.3], "fail": [True]}, seeds=3, progress=False)
    assert len(table) == 6
    failed = table[table["error"].notna()]
    assert failed["seed"].tolist() == [1, 1]
    assert (failed["error"] == "ArithmeticError: seed 1 fails on purpose").all()
    assert failed["x"].isna().all()
    ok = table[table["error"].isna()]
    assert len(ok) == 4 and ok["x"].notna().all()


def test_a_run_returning_something_else_than_a_dict_is_a_failed_row():
    table = mp.sweep(lambda p, s: [1, 2], {"a": [1]}, seeds=1, progress=False)
    assert table["error"].tolist() == ["TypeError: run must return a dict (got list)"]
    table = mp.sweep(lambda p, s: {"a": 2}, {"a": [1]}, seeds=1, progress=False)
    assert "figure 'a' has the name of a parameter" in table["error"][0]


def test_a_stopped_sweep_resumes_and_runs_only_what_is_missing(tmp_path):
    out = tmp_path / "walk.csv"
    grid = {"push_speed": [1.0, 1.5, 2.0], "seconds": [0.3]}
    calls, lock = [], threading.Lock()

    def stopped_at_the_fourth(params, seed):
        with lock:
            calls.append((params["push_speed"], seed))
            if len(calls) == 4:
                raise KeyboardInterrupt  # as Ctrl-C would stop it
        return walk(params, seed)

    with pytest.raises(KeyboardInterrupt):
        with cf.ThreadPoolExecutor(1) as one:
            mp.sweep(stopped_at_the_fourth, grid, seeds=3, executor=one, progress=False, out=out)
    done = pd.read_csv(out)
    assert len(done) == 3 and done["error"].isna().all()
    # a line cut short by the stop is dropped on resume
    with open(out, "a") as f:
        f.write("2.0,0.3,2,0.01")
    calls.clear()

    def counted(params, seed):
        with lock:
            calls.append((params["push_speed"], seed))
        return walk(params, seed)

    resumed = mp.sweep(counted, grid, seeds=3, progress=False, out=out)
    everything = {(p, s) for p in grid["push_speed"] for s in range(3)}
    first = set(zip(done["push_speed"], done["seed"]))
    assert sorted(calls) == sorted(everything - first)  # only the missing six
    fresh = mp.sweep(walk, grid, seeds=3, progress=False)
    pd.testing.assert_frame_equal(figures(resumed), figures(fresh), check_exact=True)
    # a third time: nothing left to run
    calls.clear()
    again = mp.sweep(counted, grid, seeds=3, progress=False, out=out)
    assert calls == []
    pd.testing.assert_frame_equal(figures(again), figures(fresh), check_exact=True)
    assert len(pd.read_csv(out)) == 9


def test_failed_rows_are_run_again_on_resume(tmp_path):
    out = tmp_path / "s.csv"
    flaky = {"fail": True}

    def run(params, seed):
        if flaky["fail"] and seed == 2:
            raise RuntimeError("not now")
        return {"v": seed * params["k"]}

    first = mp.sweep(run, {"k": [1, 2]}, seeds=3, progress=False, out=out)
    assert first["error"].notna().sum() == 2
    flaky["fail"] = False
    second = mp.sweep(run, {"k": [1, 2]}, seeds=3, progress=False, out=out)
    assert second["error"].isna().all()
    assert second["v"].tolist() == [0, 1, 2, 0, 2, 4]


def test_resume_refuses_a_file_of_another_sweep(tmp_path):
    out = tmp_path / "s.csv"
    mp.sweep(lambda p, s: {"v": 1}, {"k": [1]}, seeds=1, progress=False, out=out)
    with pytest.raises(ValueError, match="no column 'j'"):
        mp.sweep(lambda p, s: {"v": 1}, {"j": [1]}, seeds=1, progress=False, out=out)


def test_figures_round_trip_the_file_exactly(tmp_path):
    """Floats written to the CSV read back to the same bits (resume returns the same table)."""
    values = [0.1, 1 / 3, math.pi * 1e-300, -2.5e17, float("inf"), 7]

    def run(params, seed):
        return {"f": values[seed], "b": seed % 2 == 0, "s": f"run {seed}", "n": None}

    out = tmp_path / "r.csv"
    a = mp.sweep(run, {}, seeds=len(values), progress=False, out=out)
    b = mp.sweep(run, {}, seeds=len(values), progress=False, out=out)  # every row read back
    pd.testing.assert_frame_equal(figures(a), figures(b), check_exact=True)


@pytest.mark.parametrize(
    "grid, seeds, error, match",
    [
        ({"a": 1}, 1, TypeError, r"grid\['a'\] must be a list"),
        ({"a": []}, 1, ValueError, r"grid\['a'\] must hold at least one value"),
        ({"seed": [1]}, 1, ValueError, r"grid\['seed'\]"),
        ({"a": [[1, 2]]}, 1, TypeError, r"grid\['a'\]\[0\] must be a number"),
        ({"a": [1]}, 0, ValueError, "seeds must be >= 1"),
        ({"a": [1]}, [0, 0], ValueError, "seeds must not repeat"),
        ({"a": [1]}, [0, 1.5], TypeError, r"seeds\[1\] must be an int"),
        ([1, 2], 1, TypeError, "grid must be a dict"),
    ],
)
def test_bad_grid_or_seeds_name_the_argument(grid, seeds, error, match):
    with pytest.raises(error, match=match):
        mp.sweep(walk, grid, seeds, progress=False)


def test_the_progress_bar_reaches_the_end(capsys):
    mp.sweep(lambda p, s: {"v": s}, {"k": [1, 2]}, seeds=2, progress=True)
    err = capsys.readouterr().err
    assert "4/4" in err


SPEC = """run = "millipede.gait:sweep_run"
seeds = 2
[grid]
push_speed = [1.0, 1.5]
seconds = [1.0]
"""


def test_the_sweep_command_runs_a_spec_and_resumes(tmp_path, capsys):
    from millipede.sweep import main

    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC)
    out = tmp_path / "out"
    assert main([str(spec), "--out", str(out), "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert "millipede.gait:sweep_run: 4 runs, 0 failed" in printed
    assert "| push_speed | seconds | runs | failed |" in printed
    first = pd.read_csv(out / "results.csv")
    assert len(first) == 4 and first["error"].isna().all()
    # a second time: every row is there, nothing runs, the same table
    assert main(["sweep", str(spec), "--out", str(out), "--executor", "processes", "--jobs", "2"]) == 0
    assert "4/4" in capsys.readouterr().err  # the bar starts full
    second = pd.read_csv(out / "results.csv")
    assert len(second) == 4  # no run appended a row
    pd.testing.assert_frame_equal(first, second, check_exact=True)
    # and as `millipede sweep` of the package's command line
    from millipede import cli

    assert cli.main(["sweep", str(spec), "--out", str(out), "--no-progress"]) == 0
    assert "4 runs, 0 failed" in capsys.readouterr().out


def test_the_sweep_command_names_what_is_wrong_in_a_spec(tmp_path, capsys):
    from millipede.sweep import main

    spec = tmp_path / "bad.toml"
    for text, message in [
        ('run = "millipede.gait"\nseeds = 1\n', "run must be 'module:function'"),
        ('run = "millipede.gait:nothing"\nseeds = 1\n', "cannot be imported"),
        ('run = "millipede.gait:sweep_run"\n', "seeds is missing"),
        ('run = "millipede.gait:sweep_run"\nseeds = 1\nextra = 2\n', "unknown field 'extra'"),
        ('run = "millipede.gait:sweep_run"\nseeds = 0\n', "seeds must be >= 1"),
    ]:
        spec.write_text(text)
        assert main([str(spec), "--out", str(tmp_path / "o"), "--no-progress"]) == 2
        assert message in capsys.readouterr().err


@pytest.mark.slow
def test_a_sweep_command_stopped_by_ctrl_c_resumes_with_only_what_is_missing(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC.replace("seeds = 2", "seeds = 10").replace("seconds = [1.0]", "seconds = [3.0]"))
    out = tmp_path / "out"
    cmd = [
        sys.executable,
        "-c",
        "import sys; from millipede.sweep import main; sys.exit(main(sys.argv[1:]))",
        str(spec),
        "--out",
        str(out),
        "--jobs",
        "1",
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    results = out / "results.csv"
    while proc.poll() is None and (not results.exists() or len(results.read_text().splitlines()) < 4):
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode != 0 and "KeyboardInterrupt" in err
    done = len(pd.read_csv(results))
    assert 3 <= done < 20
    resumed = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    assert f"sweep: 20 runs, {done} done before" in resumed.stderr or f"{done}/20" in resumed.stderr
    table = pd.read_csv(results)
    assert len(table) == 20 and table["error"].isna().all()
    # the stopped-and-resumed table is the table of a sweep never stopped, bit for bit
    fresh = mp.sweep(gait.sweep_run, {"push_speed": [1.0, 1.5], "seconds": [3.0]}, seeds=10, progress=False)
    resumed_table = mp.sweep(
        gait.sweep_run, {"push_speed": [1.0, 1.5], "seconds": [3.0]}, seeds=10, progress=False, out=results
    )  # every row read back from the file
    pd.testing.assert_frame_equal(figures(resumed_table), figures(fresh), check_exact=True)


def test_without_pandas_the_table_is_a_list_of_dicts_and_without_tqdm_progress_is_plain_lines(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas -> ImportError
    monkeypatch.setitem(sys.modules, "tqdm", None)
    rows = mp.sweep(lambda p, s: {"v": s * p["k"]}, {"k": [1, 2]}, seeds=2)
    assert rows == [
        {"k": k, "seed": s, "v": s * k, "wall_s": rows[i]["wall_s"], "error": None}
        for i, (k, s) in enumerate([(1, 0), (1, 1), (2, 0), (2, 1)])
    ]
    err = capsys.readouterr().err
    assert "sweep: 4 runs, 0 done before" in err and "sweep: 4/4 runs (0 failed)" in err


def test_a_parquet_out_streams_to_csv_and_ends_as_parquet(tmp_path):
    pytest.importorskip("pyarrow")
    out = tmp_path / "t.parquet"
    table = mp.sweep(lambda p, s: {"v": s / 3}, {"k": [1]}, seeds=3, progress=False, out=out)
    assert (tmp_path / "t.csv").exists()
    pd.testing.assert_frame_equal(pd.read_parquet(out), table, check_exact=True)
