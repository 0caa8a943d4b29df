"""Issue 30, the Python side: recordings, scenario files, save_scenario, to_spec, the env,
sweeps and the CLI refuse bad input with one error naming the file, the field and what was
expected. Each test here failed before the fix it pins."""

from __future__ import annotations

import json
import math
import sys

import numpy as np
import pytest

import millipede as mp
from millipede import scenes
from millipede.cli import main


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    d = tmp_path_factory.mktemp("rec")
    w = scenes.wall()
    rec = mp.record(w, 0.1, every=10)
    rec.save(d / "r.npz")
    rec.save(d / "r.h5")
    return d, w


def rewrite(src, dst, header=None, **arrays):
    z = dict(np.load(src))
    if header is not None:
        z["header"] = np.array(json.dumps(header(json.loads(str(z["header"])))))
    for k, f in arrays.items():
        z[k.replace("__", "/")] = f(z[k.replace("__", "/")])
    np.savez(dst, **z)
    return dst


def track0(h, **kw):
    return {**h, "tracks": [{**h["tracks"][0], **kw}]}


@pytest.mark.parametrize(
    "label, header, arrays, field",
    [
        ("no tracks", lambda h: {**h, "tracks": []}, {}, "header.tracks"),
        ("every a string", lambda h: track0(h, every="10"), {}, "header.tracks[0].every"),
        ("names not a list", lambda h: track0(h, brain_mode_names="abc"), {}, "brain_mode_names"),
        ("events not a list", lambda h: {**h, "events": {"a": 1}}, {}, "header.events"),
        ("format 2", lambda h: {**h, "format": 2}, {}, "header.format"),
        ("format true", lambda h: {**h, "format": True}, {}, "header.format"),
        ("unknown key", lambda h: {**h, "extra": 1}, {}, "header.extra"),
        ("positions short", None, {"m0__positions": lambda a: a[:-1]}, "m0/positions"),
        ("positions 2-D", None, {"m0__positions": lambda a: a[..., 0]}, "m0/positions"),
        ("stance as floats", None, {"m0__leg_stance": lambda a: a.astype(float)}, "m0/leg_stance"),
        ("modes out of range", None, {"m0__brain_modes": lambda a: a + 7}, "m0/brain_modes"),
        ("a NaN position", None, {"m0__positions": lambda a: a * np.nan}, "m0/positions"),
        ("times decrease", None, {"m0__times": lambda a: a[::-1].copy()}, "m0/times"),
        ("a bad spec", None, {"spec": lambda a: np.array('{"world": {"dt": -1}}')}, "spec: world"),
        ("a deep spec", None, {"spec": lambda a: np.array("[" * 3000 + "]" * 3000)}, "spec"),
    ],
)
def test_a_malformed_recording_is_refused_naming_the_field(saved, tmp_path, label, header, arrays, field):
    d, _ = saved
    bad = rewrite(d / "r.npz", tmp_path / "bad.npz", header, **arrays)
    with pytest.raises(mp.FileFormatError, match=r"bad\.npz: ") as e:
        mp.Recording.load(bad)
    assert field in str(e.value)


@pytest.mark.parametrize("suffix", ["npz", "h5"])
def test_a_truncated_or_damaged_recording_is_one_error_naming_the_file(saved, tmp_path, suffix):
    d, _ = saved
    data = (d / f"r.{suffix}").read_bytes()
    assert mp.Recording.load(d / f"r.{suffix}").tracks[0].samples > 1
    cases = {"cut": data[: len(data) // 2], "empty": b"", "flipped": bytearray(data)}
    cases["flipped"][len(data) // 3] ^= 0xFF
    for name, content in cases.items():
        p = tmp_path / f"{name}.{suffix}"
        p.write_bytes(bytes(content))
        try:
            mp.Recording.load(p)
        except mp.FileFormatError as e:
            assert f"{name}.{suffix}" in str(e)
        else:  # a flipped byte in padding may be harmless; what loads must be a valid recording
            assert name == "flipped"


def test_recording_path_arguments_are_named(tmp_path):
    with pytest.raises(TypeError, match="Recording.load: path"):
        mp.Recording.load(None)
    with pytest.raises(ValueError, match="NUL"):
        mp.Recording.load("a\0b.npz")
    with pytest.raises(mp.FileFormatError, match="not a regular file"):
        mp.Recording.load(tmp_path)


@pytest.mark.parametrize(
    "text, key",
    [
        ("[world]\ndt = true\n", "world.dt: expected a number, got bool"),
        ("[world]\ndt = '0.001'\n", "world.dt: expected a number, got str"),
        ("[height_field]\nheights = [[true, 0.0]]\nspacing = 0.1\n", "height_field.heights[0][0]: expected a number"),
        ("[height_field]\nheights = [['0', 0.0]]\nspacing = 0.1\n", "height_field.heights[0][0]: expected a number"),
        (
            "[[obstacles]]\nkind = 'mesh'\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, true]]\ntriangles = [[0, 1, 2]]\n",
            "obstacles[0].vertices[2][2]",
        ),
        (
            "[[obstacles]]\nkind = 'mesh'\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\ntriangles = [[0, 1, 1.5]]\n",
            "obstacles[0].triangles[0][2]: expected an integer",
        ),
        (
            "[[obstacles]]\nkind = 'mesh'\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\ntriangles = [[0, 1, 2.0]]\n",
            "obstacles[0].triangles[0][2]: expected an integer",
        ),
        ("[[millipedes]]\nposition = [0, '1']\n", "millipedes[0].position[1]"),
        ("[[millipedes]]\npositions = [[0, 0, false]]\n", "millipedes[0].positions[0][2]"),
        ("[world]\ngravity = 1" + "0" * 400 + "\n", "world.gravity: expected a finite number, got int 1000...000"),
        ("[[food]]\nposition = [1" + "0" * 400 + ", 0]\n", "food[0].position[0]"),
        ("[height_field]\nheights = [[1" + "0" * 400 + "]]\nspacing = 0.1\n", "height_field.heights[0][0]"),
        ("x = " + "[" * 2000 + "]" * 2000 + "\n", "nested deeper"),
        ("[world]\n" + "a = " + "[" * 40 + "]" * 40 + "\n", "nested deeper than 32"),
        ("[[obstacles]]\nkind = 'obj'\npath = '/dev/zero'\n", "obstacles[0].path: /dev/zero: not a regular file"),
        (
            "[[obstacles]]\nkind = 'rock'\ncenter = [0, 0, 0]\nsize = 1e300\n",
            "obstacles[0].size: expected a number <= 100",
        ),
        ("[run]\nseconds = nan\n", "run.seconds: expected a finite number"),
    ],
)
def test_scenario_values_of_the_wrong_type_or_size_are_refused_by_key(tmp_path, text, key):
    p = tmp_path / "s.toml"
    p.write_text(text)
    with pytest.raises(mp.ScenarioError) as e:
        mp.load_scenario(p)
    assert key in str(e.value) and "s.toml" in str(e.value) and len(str(e.value)) < 600


def test_a_deep_json_and_a_long_value_give_short_messages(tmp_path):
    p = tmp_path / "s.json"
    p.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(mp.ScenarioError, match="nested deeper"):
        mp.load_scenario(p)
    p.write_text(json.dumps({"world": {"integrator": "x" * 100_000}}))
    with pytest.raises(mp.ScenarioError) as e:
        mp.load_scenario(p)
    assert "world" in str(e.value) and len(str(e.value)) < 700


def test_an_obj_too_large_or_not_a_file_is_refused_before_reading(tmp_path, monkeypatch):
    from millipede import _checks, meshes

    obj = tmp_path / "big.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert meshes.load_obj(obj).triangles.shape == (1, 3)
    monkeypatch.setattr(meshes, "MAX_TEXT_BYTES", 10)
    with pytest.raises(mp.FileFormatError, match="more than the 10 bytes"):
        meshes.load_obj(obj)
    with pytest.raises(mp.FileFormatError, match="not a regular file"):
        meshes.load_obj(tmp_path)
    with pytest.raises(TypeError, match="load_obj: path"):
        meshes.load_obj(None)
    monkeypatch.setattr(meshes, "MAX_TEXT_BYTES", _checks.MAX_TEXT_BYTES)
    obj.write_text("v 0 0 zero\n")
    with pytest.raises(mp.FileFormatError, match="line 1: a vertex must have 3 finite numbers"):
        meshes.load_obj(obj)


@pytest.mark.parametrize(
    "run", [{"seconds": math.nan}, {"seconds": -1.0}, {"seconds": "10"}, {"speed": 2.0}, {"description": 3}]
)
def test_save_scenario_refuses_a_run_table_load_scenario_would_refuse(tmp_path, run):
    w = scenes.wall()
    with pytest.raises(mp.ScenarioError, match="run"):
        mp.save_scenario(w, tmp_path / "s.toml", run=run)
    assert not (tmp_path / "s.toml").exists()
    with pytest.raises(TypeError, match="save_scenario: run"):
        mp.save_scenario(w, tmp_path / "s.toml", run=[("seconds", 1.0)])


def test_save_scenario_refuses_a_state_that_is_not_a_bool_and_what_it_writes_loads(tmp_path):
    w = scenes.wall()
    w.step(3)
    with pytest.raises(TypeError, match="state"):
        mp.save_scenario(w, tmp_path / "s.toml", state=b"\x00")
    spec = mp.to_spec(w, state=True)
    spec["state"] = "not base64!"
    with pytest.raises(mp.ScenarioError, match="state"):
        mp.spec.write_spec(spec, tmp_path / "s.json")
    assert not (tmp_path / "s.json").exists()
    mp.save_scenario(w, tmp_path / "s.toml", run={"seconds": 1.5, "description": 'a "quoted"\nline'})
    again = mp.load_scenario(tmp_path / "s.toml")
    assert again.get_state() == w.get_state()


@pytest.mark.parametrize("state", [0, 1, "no", "", [], math.nan, None.__class__])
def test_to_spec_state_takes_only_none_or_a_bool(state):
    w = scenes.wall()
    with pytest.raises(TypeError, match="state must be None, True or False"):
        w.to_spec(state=state)
    assert "state" not in w.to_spec(state=np.bool_(False))


def test_scenario_path_arguments_are_named():
    for f, name in ((mp.load_scenario, "load_scenario: path"), (mp.spec.read_spec, "read_spec: path")):
        with pytest.raises(TypeError, match=name):
            f(None)
        with pytest.raises(ValueError, match="NUL"):
            f("a\0.toml")


def test_forage_arguments_and_actions_are_checked_naming_them():
    pytest.importorskip("gymnasium")
    from millipede.envs import Forage

    with pytest.raises(ValueError, match="step_seconds must be >= dt"):
        Forage(step_seconds=1e-4)
    with pytest.raises(TypeError, match="half_size"):
        Forage(half_size=True)
    with pytest.raises(ValueError, match="half_size must be >= 0.3"):
        Forage(half_size=0.1)
    with pytest.raises(TypeError, match="params"):
        Forage(params={"segments": 10})
    env = Forage(obstacles=2, food=2)
    env.reset(seed=0)
    for action, error in [
        ("ab", TypeError),
        ([True, 0.0], TypeError),
        ([1, "0"], TypeError),
        (np.array(["1", "2"]), TypeError),
        (np.zeros((1, 3)), ValueError),
        ([0.0], ValueError),
        ([math.nan, 0.0, 0.0], ValueError),
        (None, TypeError),
        (np.array([1 + 1j, 0, 0]), TypeError),
    ]:
        with pytest.raises(error, match="action"):
            env.step(action)
    assert env.observation_space.contains(env.step([0.5, 1.0, 0.0])[0])
    with pytest.raises(TypeError, match="seed"):
        env.reset(seed=1.5)


def test_sweep_arguments_are_named(tmp_path):
    def run(p, s):
        return {"x": 1.0}

    with pytest.raises(ValueError, match="sweep: out must be a path without NUL"):
        mp.sweep(run, {"a": [1]}, 1, progress=False, out=str(tmp_path / "a\0b.csv"))
    with pytest.raises(ValueError, match="more than the 10000000"):
        mp.sweep(run, {f"p{i}": list(range(16)) for i in range(10)}, 1, progress=False)
    with pytest.raises(ValueError, match="seeds"):
        mp.sweep(run, {"a": [1]}, 10**20, progress=False)
    with pytest.raises(TypeError, match="executor"):
        mp.sweep(run, {"a": [1]}, 1, executor=4, progress=False)


def test_a_run_raising_systemexit_is_a_failed_row():
    def run(p, s):
        sys.exit(3)

    table = mp.sweep(run, {"a": [1]}, 2, progress=False)
    rows = table if isinstance(table, list) else table.to_dict("records")
    assert [r["error"] for r in rows] == ["SystemExit: 3"] * 2


# --- the CLI: one line, exit status 2, never a traceback ----------------------------------


def one_line(capsys, argv, *expected):
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, (argv, code, err)
    assert "Traceback" not in err and err.count("\n") == 1, err
    for x in expected:
        assert x in err, (x, err)
    return err


def test_the_cli_reports_bad_files_by_file_and_key(tmp_path, capsys, saved):
    d, _ = saved
    out = str(tmp_path / "o")
    cases = {
        "deep.toml": ("x = " + "[" * 3000 + "]" * 3000 + "\n", "nested deeper"),
        "huge.toml": ("[world]\ngravity = 1" + "0" * 400 + "\n[[millipedes]]\n", "world.gravity"),
        "obj.toml": ("[[obstacles]]\nkind = 'obj'\npath = '/dev/zero'\n[[millipedes]]\n", "obstacles[0].path"),
        "nan.toml": ("[run]\nseconds = nan\n[[millipedes]]\n", "nan.toml: run.seconds"),
        "world.toml": ("world = 3\n[[millipedes]]\n", "world"),
    }
    for name, (text, key) in cases.items():
        (tmp_path / name).write_text(text)
        err = one_line(capsys, ["run", str(tmp_path / name), "--out", out, "--quiet", "--no-plots"], key)
        assert "--seconds" not in err
    (tmp_path / "world.toml").write_text("world = 3\n[[millipedes]]\n")
    one_line(
        capsys,
        ["run", str(tmp_path / "world.toml"), "--set", "dt=0.001", "--out", out, "--quiet"],
        "world: expected a table",
    )
    data = (d / "r.npz").read_bytes()
    (tmp_path / "cut.npz").write_bytes(data[: len(data) // 2])
    one_line(capsys, ["view", "--recording", str(tmp_path / "cut.npz")], "cut.npz")
    one_line(capsys, ["view", "--recording", str(tmp_path / "missing.npz")], "missing.npz")
    one_line(capsys, ["run", "--seconds", "abc"], "--seconds")
    one_line(capsys, ["run", "--out", "a\0b", "--quiet"], "--out")
    one_line(capsys, ["run", "walk", "--set", "segments=1000000", "--out", out, "--quiet", "--no-plots"])


def write_module(tmp_path, monkeypatch, name, text):
    (tmp_path / f"{name}.py").write_text(text)
    monkeypatch.syspath_prepend(str(tmp_path))
    sys.modules.pop(name, None)


def test_the_sweep_command_names_the_argument_or_the_file(tmp_path, capsys, monkeypatch):
    write_module(tmp_path, monkeypatch, "surface_ok", "def run(p, s):\n    return {'y': 1.0}\n")
    write_module(tmp_path, monkeypatch, "surface_bad", "raise RuntimeError('boom at import')\n")
    spec = tmp_path / "spec.toml"
    out = str(tmp_path / "out")

    def sweep_spec(text):
        spec.write_text(text)
        return str(spec)

    one_line(
        capsys,
        ["sweep", sweep_spec("run = 'surface_bad:run'\nseeds = 1\n[grid]\nx = [1]\n"), "--out", out, "--no-progress"],
        "cannot be imported",
        "boom at import",
    )
    grid = "\n".join(f"p{i} = [{', '.join(map(str, range(16)))}]" for i in range(10))
    one_line(
        capsys,
        ["sweep", sweep_spec(f"run = 'surface_ok:run'\nseeds = 1\n[grid]\n{grid}\n"), "--out", out, "--no-progress"],
        "more than the 10000000",
    )
    one_line(
        capsys,
        ["sweep", sweep_spec("run = 'surface_ok:run'\nseeds = 1e20\n[grid]\nx = [1]\n"), "--out", out, "--no-progress"],
        "seeds",
    )
    one_line(
        capsys,
        [
            "sweep",
            sweep_spec("run = 'surface_ok:run'\nseeds = 100000000000000000000\n[grid]\nx = [1]\n"),
            "--out",
            out,
            "--no-progress",
        ],
        "seeds",
    )
    ok = sweep_spec("run = 'surface_ok:run'\nseeds = 1\n[grid]\nx = [1]\n")
    one_line(capsys, ["sweep", ok, "--jobs", "-1", "--out", out, "--no-progress"], "--jobs -1")
    one_line(capsys, ["sweep", ok, "--jobs", "x", "--out", out, "--no-progress"], "--jobs")
    (tmp_path / "out").mkdir(exist_ok=True)
    (tmp_path / "out" / "results.csv").write_bytes(b"x,seed,y,wall_s,error\n\xff\xfe\n")
    err = one_line(capsys, ["sweep", ok, "--out", out, "--no-progress"], "results.csv")
    assert "spec.toml" not in err
    spec.write_text("run = 'surface_ok:run'\nseeds = 1\n[grid]\nx = " + "[" * 3000 + "]" * 3000 + "\n")
    one_line(capsys, ["sweep", str(spec), "--out", out, "--no-progress"], "spec.toml", "nested")
