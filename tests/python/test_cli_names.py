"""Issue 31's CLI and naming frictions: each test failed before the change."""

from __future__ import annotations

import pytest

import millipede as mp
from millipede.cli import main


def test_quiet_prints_nothing(tmp_path, capsys):
    assert main(["run", "walk", "--seconds", "0.05", "--out", str(tmp_path), "--no-plots", "--quiet"]) == 0
    out, err = capsys.readouterr()
    assert out == "" and err == ""


def test_a_bad_video_name_is_refused_before_the_run(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", "walk", "--seconds", "0.05", "--out", str(out), "--no-plots", "--video", "x.avi"]) == 2
    err = capsys.readouterr().err
    assert "--video 'x.avi'" in err and ".mp4" in err
    assert not out.exists()  # nothing ran, nothing written


def test_a_bad_set_value_names_the_set_not_the_shipped_file(tmp_path, capsys):
    assert (
        main(
            [
                "run",
                "walk",
                "--seconds",
                "0.05",
                "--out",
                str(tmp_path),
                "--no-plots",
                "--quiet",
                "--set",
                "segments=-3",
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert "--set segments=-3" in err and "walk.toml" not in err and "segments" in err


def test_set_takes_placement_keys_and_names_them_when_wrong(tmp_path, capsys):
    assert (
        main(
            [
                "run",
                "forage",
                "--seconds",
                "0.05",
                "--out",
                str(tmp_path),
                "--no-plots",
                "--quiet",
                "--set",
                "brain=false",
                "--set",
                "heading=1.0",
            ]
        )
        == 0
    )
    rec = mp.Recording.load(tmp_path / "recording.npz")
    c = rec.spec["millipedes"][0]
    assert c["brain"] is False and c["heading"] == 1.0
    assert (
        main(["run", "walk", "--seconds", "0.05", "--out", str(tmp_path), "--no-plots", "--quiet", "--set", "bran=yes"])
        == 2
    )
    err = capsys.readouterr().err
    assert "placement key" in err and "brain" in err


def test_load_scenario_takes_the_shipped_names():
    w = mp.load_scenario("forage")
    assert len(w.millipedes) == 1 and len(w.obstacles) > 0
    with pytest.raises(FileNotFoundError, match="shipped: .*forage"):
        mp.load_scenario("forag")


def test_gait_sweep_run_uses_the_analysis_names():
    from millipede import analysis, gait

    row = gait.sweep_run({"seconds": 2.0, "segments": 8}, seed=0)
    r = gait.run_gait(mp.MillipedeParams(segments=8), seed=0, seconds=2.0)
    names = set(analysis.summary(r.history).keys()) if hasattr(r, "history") else set(r.summary)
    for name in ("R_left", "R_right", "speed_body_lengths_per_s", "duty_factor", "frequency_hz"):
        assert name in row and name in names, name
    assert row["speed_bl_s"] == row["speed_body_lengths_per_s"]  # the deprecated alias


def test_sweep_error_rows_are_one_way_and_a_bad_figure_keeps_the_row():
    import numpy as np

    def run(p, s):
        if p["a"] == 2:
            raise ValueError("boom")
        return {"x": float(p["a"]), "v": np.zeros(3) if p["a"] == 3 else 1.0}

    t = mp.sweep(run, {"a": [1, 2, 3]}, seeds=1, progress=False)
    assert list(t.error[:1]) == [None] and all(isinstance(e, str) for e in t.error[1:])
    assert t.x[2] == 3.0 and "figure 'v'" in t.error[2]  # the other figure is kept
    ok = mp.sweep(lambda p, s: {"x": 1.0}, {"a": [1]}, seeds=1, progress=False)
    assert list(ok.error) == [None]
