import json
import os

from millipede.cli import main


def test_main_job_writes_a_summary_and_a_picture(tmp_path):
    assert main(["run", "--out", str(tmp_path), "--seconds", "12"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["simulated_s"] == 12
    assert summary["coherent"] and summary["direction_left"] == "direct"
    png = tmp_path / "scene.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and os.path.getsize(png) > 10_000


def test_drop_scene_writes_a_summary_and_a_picture(tmp_path):
    assert main(["run", "--scene", "drop", "--out", str(tmp_path), "--seconds", "0.5"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["simulated_s"] == 0.5
    assert summary["max_penetration_m"] < 2e-3
    png = tmp_path / "scene.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and os.path.getsize(png) > 10_000


def test_bad_arguments_give_an_error_not_a_traceback(tmp_path, capsys):
    assert main(["run", "--out", str(tmp_path), "--dt", "-1"]) == 2
    assert "WorldParams.dt" in capsys.readouterr().err


def test_forage_scene_writes_a_top_view(tmp_path):
    assert main(["run", "--scene", "forage", "--out", str(tmp_path), "--seconds", "20", "--seed", "1"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    # what the run did is the foraging study's business (benchmarks/forage_study.py); here:
    # the summary is the run's own account, consistent with itself
    fractions = summary["time_fraction_per_mode"]
    assert fractions and set(fractions) <= {"random_walk", "track_food", "avoid_obstacle"}
    assert abs(sum(fractions.values()) - 1.0) < 1e-9
    assert isinstance(summary["food_eaten"], int) and summary["food_eaten"] >= 0
    png = tmp_path / "scene.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and os.path.getsize(png) > 10_000


def test_rocks_scene_forages_among_meshes_with_the_given_step(tmp_path):
    out = tmp_path / "rocks"
    assert main(["run", "--scene", "rocks", "--out", str(out), "--seconds", "6", "--dt", "0.001",
                 "--integrator", "implicit_scalar"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert "rock meshes" in summary["scene"]
    assert summary["dt_s"] == 0.001 and summary["integrator"] == "implicit_scalar"
    assert abs(summary["simulated_s"] - 6.0) < 0.05  # 6 s in steps of 1 ms, traced every 20 steps
    assert (out / "scene.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
