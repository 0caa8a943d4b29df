"""Physics from Python: the anchors cross-checked through the bindings."""

import math

import numpy as np
import pytest

import millipede as mp


@pytest.mark.parametrize("integrator", ["implicit", "bdf2", "implicit_scalar", "explicit"])
def test_two_node_spring_frequency(integrator):
    k, m, dt = 40.0, 0.002, 1e-5
    w = mp.World(mp.WorldParams(dt=dt, integrator=integrator, gravity=0.0, ground=False))
    body = w.add_millipede(
        mp.MillipedeParams(legs=False, segments=2, segment_mass=m, spring_stiffness=k, spring_damping=0.0),
        position=(0, 0, 1),
    )
    x = np.array(body.positions)
    x[1, 0] -= 1e-3
    body.set_positions(x)
    omega = math.sqrt(2 * k / m)
    steps = int(6 * 2 * math.pi / omega / dt)
    s = np.empty(steps)
    for i in range(steps):
        w.step()
        s[i] = body.positions[0, 0] - body.positions[1, 0] - 0.01
    up = np.nonzero((s[:-1] < 0) & (s[1:] >= 0))[0]
    period = (up[-1] - up[0]) * dt / (len(up) - 1)
    assert 2 * math.pi / period == pytest.approx(omega, rel=0.01)


def test_body_comes_to_rest_on_the_ground_without_passing_through():
    from millipede import scenes

    w = scenes.drop_on_ground()
    rec = mp.record(w, 1.5, every=5)
    r = mp.MillipedeParams(legs=False).body_width / 2
    # measured: at most 0.142 mm into the ground on impact; at rest after 1.5 s the fastest
    # node moves at 7.6 um/s and every node sits at the penalty's static depth m g / k_g
    # (9.81 um) to the last bit
    assert (rec.positions[..., 2] > r - 3e-4).all()  # never more than 0.3 mm into the ground
    assert np.abs(rec.velocities[-1]).max() < 2e-5
    p, wp = w.millipedes[0].params, w.params
    depth = p.segment_mass * wp.gravity / wp.ground_stiffness
    assert depth == pytest.approx(9.81e-6)
    assert rec.positions[-1, :, 2] == pytest.approx(r - depth, abs=1e-3 * depth)
    total = rec.energies.sum(axis=1)
    assert (np.diff(total) <= 1e-12 * abs(total[0])).all()  # implicit: energy never grows


def test_a_free_damped_link_decays_at_the_analytic_rate_on_the_default_integrator():
    # two nodes of mass m joined by the link (k, c), no gravity, no ground: their stretch u obeys
    # u'' = -(2k/m) u - (2c/m) u', whose envelope decays as exp(-(c/m) t) (damping ratio < 1).
    # Backward Euler adds a numerical decay of ~ omega^2 dt / 2 per second: at dt = 1e-5 s a
    # 0.4 % share of c/m here; the measured rate must be c/m within 1.5 %
    p = mp.MillipedeParams(segments=2, legs=False)
    w = mp.World(mp.WorldParams(dt=1e-5, gravity=0.0, ground=False))  # the default integrator: implicit
    assert w.params.integrator == "implicit"
    m = w.add_millipede(p, brain=False)
    x = np.array(m.positions)
    rest = np.linalg.norm(x[1] - x[0])
    x[1] = x[0] + (x[1] - x[0]) * (1.0 + 0.002 / rest)  # stretched by 2 mm
    m.set_positions(x)
    mass = p.segment_mass
    k, c = p.spring_stiffness, p.spring_damping
    omega = np.sqrt(2 * k / mass)
    assert c / mass < omega  # under-damped: peaks to measure
    r = w.add_recorder(0, every=1, seconds=0.2)
    w.step(20000)
    pos = np.asarray(r.positions).reshape(-1, 2, 3)
    u = np.linalg.norm(pos[:, 1] - pos[:, 0], axis=1) - rest
    t = np.asarray(r.times)
    peaks = [i for i in range(1, len(u) - 1) if u[i] > u[i - 1] and u[i] >= u[i + 1] and u[i] > 0]
    assert len(peaks) >= 4
    rate = -np.polyfit(t[peaks], np.log(u[peaks]), 1)[0]
    expected = c / mass + omega**2 * w.params.dt / 2
    assert rate == pytest.approx(c / mass, rel=0.015), (rate, c / mass, expected)
    assert rate == pytest.approx(expected, rel=0.005), (rate, expected)
