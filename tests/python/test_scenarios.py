"""A world in a file: to_spec / from_spec, TOML and JSON scenarios, pickle and deepcopy,
and the errors of bad scenario files."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import millipede as mp
from millipede import meshes, scenes
from millipede.cli import shipped_scenarios


def busy_world() -> mp.World:
    """Everything a spec holds: terrain, the four obstacle kinds, food, two millipedes (one
    placed high, one with random legs and no brain), a pinned node."""
    w = mp.World(mp.WorldParams(seed=7, dt=0.002))
    xs = np.linspace(-0.5, 0.5, 11)
    w.set_height_field(0.003 * np.sin(xs)[None, :] * np.cos(xs)[:, None], 0.1, (-0.5, -0.5))
    w.add_obstacle(mp.Box(center=(0.15, 0.0, 0.02), half_extents=(0.01, 0.05, 0.02), yaw=0.3))
    w.add_obstacle(mp.Sphere(center=(-0.1, 0.1, 0.01), radius=0.02))
    w.add_obstacle(mp.Cylinder(center=(0.0, -0.15, 0.02), radius=0.01, height=0.04))
    w.add_obstacle(meshes.rock((0.1, 0.2, 0.005), 0.02, np.random.default_rng(1)))
    w.add_food((0.2, 0.1), amount=2.0)
    w.add_food((0.05, 0.0))
    w.add_millipede(mp.MillipedeParams(segments=12), position=(0.0, 0.0, 0.02), heading=0.4)
    m = w.add_millipede(
        mp.MillipedeParams(segments=8, push_speed=1.2), position=(-0.2, -0.1), random_legs=True, brain=False
    )
    m.set_pinned(7)
    return w


def test_spec_round_trip_builds_the_same_world_and_steps_bitwise(tmp_path):
    w = busy_world()
    spec = w.to_spec()
    assert "state" not in spec  # nothing happened yet: the world as built says it all
    for path in (tmp_path / "w.toml", tmp_path / "w.json"):
        mp.save_scenario(w, path)
        loaded = mp.load_scenario(path)
        assert loaded.get_state() == w.get_state()
        assert loaded.millipedes[1].placement == w.millipedes[1].placement
        assert loaded.millipedes[1].is_pinned(7)
    a, b = busy_world(), mp.load_scenario(tmp_path / "w.toml")
    a.step(400)
    b.step(400)
    assert a.get_state() == b.get_state()


def test_a_stepped_world_carries_its_state_and_continues_bitwise(tmp_path):
    w = busy_world()
    w.step(300)
    spec = w.to_spec()
    assert "state" in spec and w.to_spec(state=False).keys() == spec.keys() - {"state"}
    mp.save_scenario(w, tmp_path / "later.toml")
    later = mp.load_scenario(tmp_path / "later.toml")
    assert later.time == w.time
    w.step(300)
    later.step(300)
    assert later.get_state() == w.get_state()


def test_moved_nodes_are_written_as_positions_not_as_a_blob():
    w = scenes.drop_on_ground()  # set_positions after placing
    spec = w.to_spec()
    assert "state" not in spec and len(spec["millipedes"][0]["positions"]) == 20
    assert mp.from_spec(spec).get_state() == w.get_state()


def test_pickle_and_deepcopy_of_a_stepping_world_continue_bitwise():
    w = scenes.forage(seed=2)
    w.step(250)
    copies = [pickle.loads(pickle.dumps(w)), copy.deepcopy(w)]
    m = copy.deepcopy(w.millipedes[0])  # a handle travels with its world
    assert m.world is not w and m.world.time == w.time
    copies.append(m.world)
    w.step(500)
    for c in copies:
        c.step(500)
        assert c.get_state() == w.get_state()
    assert len(w.events) == len(copies[0].events)


def test_shipped_scenarios_load():
    shipped = shipped_scenarios()
    assert {"walk", "drop", "forage", "rocks", "wall"} <= set(shipped)
    for name, path in shipped.items():
        w = mp.load_scenario(path)
        assert w.millipedes, name
    walk = mp.load_scenario(shipped["walk"])
    from millipede import gait  # the walk scenario is run_gait's world, to the bit

    ref = mp.World(mp.WorldParams(seed=0))
    ref.add_millipede(random_legs=True, brain=False)
    walk.step(100)
    ref.step(100)
    assert walk.get_state() == ref.get_state() and gait


def test_python_brain_modes_have_no_spec():
    w = mp.World()
    m = w.add_millipede()
    m.add_brain_mode(mp.BrainMode())
    with pytest.raises(ValueError, match="brain modes"):
        w.to_spec()


@pytest.mark.parametrize(
    "text, match",
    [
        ("[world]\ndtt = 0.001\n", r"bad\.toml: world\.dtt: unknown key"),
        ('[world]\ndt = "fast"\n', r"bad\.toml: world\.dt: expected a number, got str 'fast'"),
        ("[world]\ndt = -0.001\n", r"bad\.toml: world: WorldParams\.dt must be"),
        ("[[millipedes]]\nparams = {segments = 2.5}\n", r"millipedes\[0\]\.params\.segments: expected an integer"),
        ("[[millipedes]]\nheight = -0.01\n", r"millipedes\[0\]\.height: expected a number >= 0"),
        ("[[millipedes]]\nbrain = 1\n", r"millipedes\[0\]\.brain: expected true or false"),
        ("[[food]]\nposition = [0.1]\n", r"food\[0\]\.position: expected a list of 2 numbers"),
        ("[[food]]\nposition = [0.1, 0.0]\namount = -1.0\n", r"food\[0\]\.amount: expected a number > 0"),
        ('[[obstacles]]\nkind = "box"\ncenter = [0, 0, 0]\n', r"obstacles\[0\]\.half_extents: missing"),
        ('[[obstacles]]\nkind = "sphere"\ncenter = [0, 0, 0]\nradius = -1.0\n', r"obstacles\[0\]: .*radius"),
        ('[[obstacles]]\nkind = "blob"\n', r"obstacles\[0\]\.kind: expected one of box"),
        ('[[obstacles]]\nkind = "obj"\npath = "log.obj"\n', r"obstacles\[0\]\.path: no such file"),
        ('colour = "red"\n', r"bad\.toml: colour: unknown key"),
        ("[world\ndt = 1\n", r"bad\.toml: not valid TOML"),
        ("[run]\nseconds = -5.0\n", r"run\.seconds: expected a number >= 0"),
    ],
)
def test_bad_scenario_files_name_the_file_and_the_key(tmp_path, text, match):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(mp.ScenarioError, match=match):
        mp.load_scenario(path)


def test_missing_and_misnamed_scenario_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothing.toml"):
        mp.load_scenario(tmp_path / "nothing.toml")
    (tmp_path / "x.yaml").write_text("")
    with pytest.raises(mp.ScenarioError, match=r"x\.yaml: expected a \.toml or \.json"):
        mp.load_scenario(tmp_path / "x.yaml")
    (tmp_path / "broken.json").write_text("{")
    with pytest.raises(mp.ScenarioError, match="broken.json: not valid JSON"):
        mp.load_scenario(tmp_path / "broken.json")


def test_recording_saves_and_loads_npz_and_h5_with_every_channel(tmp_path):
    w = scenes.wall(seed=1)
    rec = w.add_recorder(0, every=10, seconds=3.0)
    w.run(3.0)
    formats = ["r.npz"]
    try:
        import h5py  # noqa: F401

        formats.append("r.h5")
    except ModuleNotFoundError:
        pass
    for name in formats:
        path = rec.save(tmp_path / name)
        back = mp.Recording.load(path)
        assert back.spec == rec.spec and back.food_total == 1
        for channel in (
            "times",
            "positions",
            "velocities",
            "headings",
            "leg_angles",
            "leg_stance",
            "collisions",
            "brain_modes",
            "antenna_touch",
            "energies",
        ):
            assert np.array_equal(getattr(back, channel), getattr(rec, channel)), channel
        assert back.tracks[0].brain_mode_names == rec.brain_mode_names
        assert set(back.tracks[0].modes) <= {"none", "random_walk", "track_food", "avoid_obstacle"}
    with pytest.raises(ValueError, match="r.csv: a recording is saved as .npz or .h5"):
        rec.save(tmp_path / "r.csv")
    with pytest.raises(FileNotFoundError, match="nothing.npz"):
        mp.Recording.load(tmp_path / "nothing.npz")


def test_record_every_millipede_and_rerun_from_the_recordings_spec():
    w = busy_world()
    w.step(50)  # the recording starts later: its spec carries the state
    rec = mp.record(w, 1.0, every=5)
    assert [t.millipede for t in rec.tracks] == [0, 1] and rec.tracks[1].segments == 8
    again = mp.from_spec(rec.spec)
    assert again.time == pytest.approx(rec.times[0])
    again.run(1.0)
    assert np.array_equal(again.millipedes[1].positions, rec.tracks[1].positions[-1])
