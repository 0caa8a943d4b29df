"""The command line: every shipped scenario runs and writes what it says; errors are one
line naming the bad argument."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

import millipede as mp
from millipede import plots
from millipede.cli import build_parser, main, shipped_scenarios

PNG = b"\x89PNG\r\n\x1a\n"


def run_ok(*argv: str) -> None:
    assert main(["run", *argv, "--quiet"]) == 0


def test_walk_writes_a_summary_a_recording_and_figures(tmp_path):
    run_ok("--out", str(tmp_path), "--seconds", "12")
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["simulated_s"] == 12 and summary["scenario"] == "walk"
    assert summary["coherent"] and summary["direction_left"] == "direct"
    assert summary["segments"] == 20 and "sections" not in summary
    for png in ("top_view.png", "gait.png"):
        assert (tmp_path / png).read_bytes()[:8] == PNG


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(shipped_scenarios()))
def test_each_shipped_scenario_writes_everything_and_the_recording_agrees(tmp_path, name):
    run_ok(name, "--out", str(tmp_path), "--seconds", "1.5", "--video", "run.gif")
    summary = json.loads((tmp_path / "summary.json").read_text())
    rec = mp.Recording.load(tmp_path / "recording.npz")
    track = rec.tracks[0]
    assert summary["scenario"] == name
    assert track.times[-1] == pytest.approx(summary["simulated_s"]) and track.samples == summary["samples"]
    assert summary["steps"] == round(1.5 / summary["dt_s"])
    assert track.segments == summary["segments"]
    assert len(rec.eaten()) == summary["food_eaten"] and rec.food_total == summary["food_total"]
    path = float(np.linalg.norm(np.diff(track.positions[:, 0, :2], axis=0), axis=1).sum())
    assert path == pytest.approx(summary["head_path_m"], rel=1e-3)
    assert track.energies[-1].sum() == pytest.approx(summary["energy_end_J"], rel=1e-3)
    if summary["brain"]:
        assert summary["time_fraction_per_mode"] == pytest.approx(track.mode_fractions(), abs=1e-4)
    # the recording says what was run: its spec rebuilds the world, and rerunning it gives
    # the recorded final positions bitwise
    again = mp.from_spec(rec.spec)
    again.step(summary["steps"])
    assert np.array_equal(again.millipedes[0].positions, track.positions[-1])
    assert (tmp_path / "top_view.png").read_bytes()[:8] == PNG
    figure = "gait.png" if summary["legs"] else "drop.png"
    assert (tmp_path / figure).read_bytes()[:8] == PNG
    from PIL import Image

    with Image.open(tmp_path / "run.gif") as im:
        assert im.n_frames >= 20


@pytest.mark.skipif(not plots.has_ffmpeg(), reason="no ffmpeg on this machine: MP4 falls back to GIF (next test)")
def test_video_mp4_with_ffmpeg(tmp_path):
    run_ok("walk", "--out", str(tmp_path), "--seconds", "1", "--video", "walk.mp4", "--no-plots")
    assert (tmp_path / "walk.mp4").stat().st_size > 1000


def test_video_mp4_without_ffmpeg_falls_back_to_gif(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(plots.video, "has_ffmpeg", lambda: False)
    run_ok("walk", "--out", str(tmp_path), "--seconds", "0.5", "--video", "walk.mp4", "--no-plots")
    assert (tmp_path / "walk.gif").read_bytes()[:3] == b"GIF"
    assert "ffmpeg not found" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["walk", "forage"])
def test_zero_seconds_runs_and_records_one_sample(tmp_path, name):
    run_ok(name, "--out", str(tmp_path), "--seconds", "0")
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["simulated_s"] == 0 and summary["samples"] == 1
    assert (tmp_path / "top_view.png").read_bytes()[:8] == PNG


def test_set_changes_any_parameter(tmp_path):
    run_ok(
        "walk",
        "--out",
        str(tmp_path),
        "--seconds",
        "0.2",
        "--set",
        "segments=12",
        "--set",
        "world.gravity=5.0",
        "--integrator",
        "implicit_scalar",
        "--no-plots",
    )
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["segments"] == 12 and summary["integrator"] == "implicit_scalar"
    assert mp.Recording.load(tmp_path / "recording.npz").spec["world"]["gravity"] == 5.0


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--set", "segmnts=3"], "--set segmnts: not a WorldParams or MillipedeParams field (did you mean segments"),
        (["--set", "segments=many"], "--set segments=many: expected an integer"),
        (["--set", "legs=maybe"], "--set legs=maybe: expected true or false"),
        (["--set", "segments"], "--set 'segments': expected NAME=VALUE"),
        (["--set", "segments=1"], "millipedes[0].params: MillipedeParams.segments must be"),
        (["--dt", "-1"], "WorldParams.dt"),
        (["--seconds", "-1"], "--seconds -1: expected a finite number"),
        (["--seconds", "nan"], "--seconds nan"),
        (["nothing-here"], "SCENARIO 'nothing-here': not a file and not a shipped scenario"),
        (["missing.toml"], "SCENARIO 'missing.toml': no such file"),
        (["--video", "x.avi", "--seconds", "0"], "video must end in .mp4 or .gif"),
    ],
)
def test_bad_arguments_give_one_line_naming_them(tmp_path, capsys, argv, message):
    assert main(["run", *argv, "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and err.count("\n") == 1


def test_unwritable_out_is_named_before_the_run(tmp_path, capsys):
    (tmp_path / "file").write_text("")
    assert main(["run", "--out", str(tmp_path / "file" / "sub"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"--out '{tmp_path / 'file' / 'sub'}': cannot write there" in err


def test_missing_matplotlib_names_the_plot_extra(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    assert main(["run", "--out", str(tmp_path), "--seconds", "0", "--quiet"]) == 2
    assert "pip install 'millipede[plot]'" in capsys.readouterr().err
    assert main(["run", "--out", str(tmp_path), "--seconds", "0", "--quiet", "--no-plots"]) == 0


def test_missing_viewer_dependency_names_the_viewer_extra(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "viser", None)
    monkeypatch.delitem(sys.modules, "millipede.viewer", raising=False)
    # millipede.viewer may not exist in this checkout: either way, the error is one line
    import importlib.util

    if importlib.util.find_spec("millipede.viewer") is None:
        assert main(["view", "walk"]) == 2
        assert "no module millipede.viewer" in capsys.readouterr().err
    else:
        assert main(["view", "walk"]) == 2
        assert "pip install 'millipede[viewer]'" in capsys.readouterr().err


def test_help_is_plain_text_and_says_what_each_command_does(capsys):
    parser = build_parser()
    for argv in ([], ["run"], ["view"], ["info"]):
        with pytest.raises(SystemExit):
            parser.parse_args([*argv, "--help"])
        text = capsys.readouterr().out
        assert "``" not in text and ":func:" not in text and ":class:" not in text
    top = parser.format_help()
    for command in ("run", "view", "info"):
        assert command in top
    run_help = parser._subparsers._group_actions[0].choices["run"].format_help()
    assert "symplectic Euler" in run_help and "MillipedeParams field" in run_help


def test_info_lists_the_scenarios_and_describes_one(capsys):
    assert main(["info"]) == 0
    out = capsys.readouterr().out
    assert mp.__version__ in out and "walk" in out and "forage" in out
    assert main(["info", "wall"]) == 0
    out = capsys.readouterr().out
    assert "obstacles     1" in out and "food          1" in out


def test_forage_summary_is_the_runs_own_account(tmp_path):
    # the same scenario stepped through the API eats the same food at the same times
    run_ok("forage", "--out", str(tmp_path), "--seconds", "60", "--no-plots")
    summary = json.loads((tmp_path / "summary.json").read_text())
    world = mp.load_scenario(shipped_scenarios()["forage"])
    world.run(60.0)
    assert summary["food_eaten"] == len(world.events)
    assert summary["eaten_at_s"] == pytest.approx([e.time for e in world.events], abs=1e-3)
    # it forages: measured, field 1 eats its first food at 14.2 s and its second at 26.0 s
    assert summary["food_eaten"] >= 1 and 0.0 < summary["eaten_at_s"][0] < 50.0
    fractions = summary["time_fraction_per_mode"]
    assert set(fractions) <= {"random_walk", "track_food", "avoid_obstacle"}
    assert sum(fractions.values()) == pytest.approx(1.0, abs=1e-3)


def test_drop_comes_to_rest_without_sinking(tmp_path):
    run_ok("drop", "--out", str(tmp_path), "--seconds", "0.5")
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["simulated_s"] == 0.5 and summary["max_penetration_m"] < 2e-3
    assert (tmp_path / "drop.png").read_bytes()[:8] == PNG


def test_a_long_run_shows_a_progress_bar(tmp_path, capsys, monkeypatch):
    from millipede import recording

    made = []
    original = recording.progress_bar

    def spy(total, enabled=True, **kw):
        made.append((total, enabled))
        return original(total, enabled, **{**kw, "delay": 0.0})

    monkeypatch.setattr(recording, "progress_bar", spy)
    assert main(["run", "walk", "--out", str(tmp_path), "--seconds", "3", "--no-plots"]) == 0
    assert made == [(3.0, True)]
    assert "simulating" in capsys.readouterr().err


def test_a_saved_stepped_world_runs_on_from_where_it_was(tmp_path):
    w = mp.load_scenario(shipped_scenarios()["wall"])
    w.run(2.0)
    mp.save_scenario(w, tmp_path / "later.json")
    run_ok(str(tmp_path / "later.json"), "--out", str(tmp_path / "o"), "--seconds", "1", "--no-plots")
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["start_s"] == 2.0 and summary["simulated_s"] == 1.0 and summary["steps"] == 500
    w.run(1.0)
    rec = mp.Recording.load(tmp_path / "o" / "recording.npz")
    assert np.array_equal(rec.positions[-1], w.millipedes[0].positions)


def test_a_scenario_without_millipedes_is_refused_by_name(tmp_path, capsys):
    (tmp_path / "empty.toml").write_text("[world]\nseed = 1\n")
    assert main(["run", str(tmp_path / "empty.toml"), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert "empty.toml': no millipedes to run" in capsys.readouterr().err
