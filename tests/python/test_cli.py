import json
import os

from millipede import scenes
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


def _same_run(summary, world, seconds):
    """The summary is the run's own account: the same world stepped through the API eats the
    same food at the same times."""
    world.step(round(seconds / world.params.dt))
    assert summary["food_eaten"] == len(world.events)
    assert summary["eaten_at_s"] == [round(e.time, 3) for e in world.events]


def test_forage_scene_writes_a_top_view(tmp_path):
    assert main(["run", "--scene", "forage", "--out", str(tmp_path), "--seconds", "20", "--seed", "2"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    fractions = summary["time_fraction_per_mode"]
    assert fractions and set(fractions) <= {"random_walk", "track_food", "avoid_obstacle"}
    assert abs(sum(fractions.values()) - 1.0) < 1e-9
    _same_run(summary, scenes.forage(seed=2), 20.0)
    # it forages: measured, 2 food eaten in the 20 s of seed 2, at 8.4 and 19.2 s (what a
    # field's foraging takes is the foraging study's business, benchmarks/forage_study.py)
    assert summary["food_eaten"] >= 1 and 0.0 < summary["eaten_at_s"][0] < 15.0
    png = tmp_path / "scene.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and os.path.getsize(png) > 10_000


def test_rocks_scene_forages_among_meshes_with_the_given_step(tmp_path):
    out = tmp_path / "rocks"
    assert main(["run", "--scene", "rocks", "--out", str(out), "--seconds", "11", "--dt", "0.001",
                 "--integrator", "implicit_scalar", "--seed", "1"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert "rock meshes" in summary["scene"]
    assert summary["dt_s"] == 0.001 and summary["integrator"] == "implicit_scalar"
    assert abs(summary["simulated_s"] - 11.0) < 0.05  # 11 s in steps of 1 ms, traced every 20 steps
    _same_run(summary, scenes.forage(seed=1, rocks=True, dt=0.001, integrator="implicit_scalar"), 11.0)
    # among the rocks it finds food too: measured, seed 1 eats its first at 9.1 s
    assert summary["food_eaten"] == 1
    assert (out / "scene.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
