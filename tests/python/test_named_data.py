"""Named data (issue 31): Recording.to_pandas / to_xarray against the arrays, named energies,
short reprs."""

import numpy as np
import pytest

import millipede as mp
from millipede import scenes


@pytest.fixture(scope="module")
def rec():
    w = scenes.forage(obstacles=4, food=30, half_size=0.3, seed=2)
    w.add_millipede(mp.MillipedeParams(segments=8), position=(0.2, 0.2), brain=False)
    r0, r1 = w.add_recorder(0, every=10, seconds=3), w.add_recorder(1, every=10, seconds=3)
    w.run(3.0)
    return mp.Recording.from_recorders([r0, r1], w)


def test_to_pandas_round_trips_the_arrays(rec):
    d = rec.to_pandas()
    assert set(d) == {"samples", "nodes", "legs", "events"}
    tr = rec.tracks[1]
    nodes = d["nodes"][d["nodes"].millipede == 1]
    T, N = tr.samples, tr.segments
    assert np.array_equal(nodes[["x", "y", "z"]].to_numpy().reshape(T, N, 3), tr.positions)
    assert np.array_equal(nodes["heading"].to_numpy().reshape(T, N), tr.headings)
    legs = d["legs"][d["legs"].millipede == 1]
    assert np.array_equal(legs["angle"].to_numpy().reshape(T, N, 2), tr.leg_angles)
    assert np.array_equal(legs["stance"].to_numpy().reshape(T, N, 2), tr.leg_stance)
    assert list(legs["side"][:2]) == ["left", "right"]
    s = d["samples"][d["samples"].millipede == 0]
    assert np.array_equal(s["kinetic"].to_numpy(), rec.tracks[0].energies[:, 0])
    assert np.array_equal(s["legs"].to_numpy(), rec.tracks[0].energies[:, 4])
    assert list(s["brain_mode"]) == list(rec.tracks[0].modes)
    assert d["nodes"].attrs["units"]["x"] == "m" and d["samples"].attrs["units"]["kinetic"] == "J"
    ev = d["events"]
    assert len(ev) == len(rec.events) and (ev.kind == "ate").sum() == len(rec.eaten())


def test_to_xarray_has_named_dims_units_and_the_arrays(rec):
    xr = pytest.importorskip("xarray")
    ds = rec.to_xarray()
    assert isinstance(ds, xr.Dataset)
    assert {"time", "millipede", "node", "leg", "side", "xyz"} <= set(ds.sizes)
    assert ds.positions.dims == ("time", "millipede", "node", "xyz") and ds.positions.attrs["units"] == "m"
    assert ds.leg_angles.dims == ("time", "millipede", "leg", "side") and ds.time.attrs["units"] == "s"
    a = ds.positions.sel(millipede=0).to_numpy()
    assert np.array_equal(a, rec.tracks[0].positions)
    b = ds.positions.sel(millipede=1).to_numpy()  # 8 nodes, padded to 20 with NaN
    assert np.array_equal(b[:, :8], rec.tracks[1].positions) and np.isnan(b[:, 8:]).all()
    assert np.array_equal(ds.energy_kinetic.sel(millipede=0), rec.tracks[0].energies[:, 0])
    assert ds.energy_total.attrs["units"] == "J"
    assert float(ds.positions.sel(xyz="z", node=0, millipede=0).isel(time=-1)) == rec.tracks[0].positions[-1, 0, 2]


def test_energies_are_named_as_millipede_energy(rec):
    w = mp.World()
    m = w.add_millipede()
    r = w.add_recorder(0, every=1)
    w.step(3)
    e = m.energy()
    named = mp.Recording.from_recorders([r]).energy
    assert set(named) == set(e.as_dict())  # kinetic, spring, gravity, ground, legs, total
    for k, v in e.as_dict().items():
        assert named[k][-1] == pytest.approx(v, rel=1e-12, abs=1e-15), k
    assert rec.tracks[0].energy["spring"] is not None


def test_reprs_are_short(rec):
    w = scenes.forage()
    r = w.add_recorder(0)
    w.run(0.2)
    for obj in (rec, rec.tracks[0], w, w.millipedes[0], r, w.millipedes[0].energy(), mp.rollout([w], steps=20)):
        text = repr(obj)
        assert len(text) < 300 and "0x" not in text and "array(" not in text, text
    assert "30 obstacles" in repr(w) and "samples" in repr(r)
    assert "<table>" in rec._repr_html_() and "<table>" in w._repr_html_()
