"""The mechanics backends from Python: which this build has, the Bullet backend under the
rules, brain, food, recorder and views, its state blobs, and its errors (issue 12)."""

import numpy as np
import pytest

import millipede as mp
from millipede import scenes

needs_bullet = pytest.mark.skipif("bullet" not in mp.backends(), reason="this build has no Bullet")


def test_backends_lists_native_first():
    names = mp.backends()
    assert names[0] == "native" and set(names) <= {"native", "bullet"}


@pytest.mark.skipif("bullet" in mp.backends(), reason="this build has Bullet")
def test_bullet_asked_for_without_it_says_how_to_get_it():
    with pytest.raises(ValueError, match="WorldParams.backend") as e:
        mp.WorldParams(backend="bullet")
    assert "libbullet-dev" in str(e.value)


def test_an_unknown_backend_is_refused_naming_it():
    with pytest.raises(ValueError, match="WorldParams.backend.*'ode'"):
        mp.WorldParams(backend="ode")
    wp = mp.WorldParams()
    with pytest.raises(ValueError, match="ode"):
        wp.backend = "ode"
    assert wp.backend == "native"


@needs_bullet
def test_bullet_walks_with_views_recorder_and_brain():
    w = mp.World(mp.WorldParams(backend="bullet", seed=3))
    m = w.add_millipede(random_legs=True)  # with a brain
    w.add_food((0.3, 0.0))
    pos, angles = m.positions, m.leg_angles
    rec = w.add_recorder(0, every=10, seconds=1.0)
    x0 = pos[0, 0]
    w.step(500)
    assert w.params.backend == "bullet"
    assert pos[0, 0] != x0  # the view follows the Bullet bodies
    assert np.all(np.abs(angles) <= m.params.leg_swing_limit + 0.05)
    assert rec.samples == 51 and m.brain_mode in ("random_walk", "track_food")
    assert np.isfinite(m.energy().total)


@needs_bullet
def test_bullet_runs_repeat_and_a_blob_continues_bitwise():
    def world():
        w = scenes.forage(obstacles=10, food=3, half_size=0.3, seed=4, backend="bullet")
        w.add_millipede(mp.MillipedeParams(segments=8), position=(0.0, 0.05), random_legs=True, brain=False)
        return w

    a, b, c = world(), world(), world()
    a.step(200)
    b.step(200)
    blob = a.get_state()
    assert blob == b.get_state()
    c.set_state(blob)
    for w in (a, c):
        w.step(300)
    assert a.get_state() == c.get_state()
    assert np.array_equal(a.millipedes[1].positions, c.millipedes[1].positions)


@needs_bullet
def test_a_blob_of_the_other_backend_is_refused_and_the_world_kept():
    native = mp.World(mp.WorldParams(backend="native"))
    bullet = mp.World(mp.WorldParams(backend="bullet"))
    for w in (native, bullet):
        w.add_millipede(brain=False)
        w.step(20)
    before = bullet.get_state()
    with pytest.raises(ValueError, match="backend"):
        bullet.set_state(native.get_state())
    with pytest.raises(ValueError, match="backend"):
        native.set_state(before)
    assert bullet.get_state() == before


@needs_bullet
def test_bullet_divergence_raises_simulation_error_and_keeps_the_state():
    p = mp.MillipedeParams(legs=False, spring_stiffness=4e4, bending_stiffness=0.0)
    w = mp.World(mp.WorldParams(backend="bullet", ground=False, gravity=0.0))
    m = w.add_millipede(p, position=(0.0, 0.0, 1.0))
    x = m.positions.copy()
    x[::2, 1] += 1e-3
    m.set_positions(x)
    with pytest.raises(mp.SimulationError, match="Bullet") as e:
        w.step(1000)
    assert e.value.millipede == 0 and np.all(np.isfinite(m.positions))


def _forage_under_bullet(seed, seconds, stop_at_food, **params):
    """Runs scenes.forage(seed) under Bullet (MillipedeParams fields ``params``); returns the
    world and the deepest any node's sphere [m] and any leg axis [m] went into an obstacle
    (sampled every 0.2 s)."""
    w = scenes.forage(seed=seed, backend="bullet", params=mp.MillipedeParams(**params))
    m = w.millipedes[0]
    r = m.params.body_width / 2
    s = np.linspace(0.0, 1.0, 7)
    node, leg = -np.inf, -np.inf
    for _ in range(int(round(seconds / 0.2))):
        w.step(100)
        hips, feet = m.leg_geometry()
        legs = (hips[..., None, :] + s[:, None] * (feet - hips)[..., None, :]).reshape(-1, 3)
        for o in w.obstacles:
            c = np.asarray(o.center)
            for pts, is_leg in ((m.positions, False), (legs, True)):
                near = pts[np.linalg.norm(pts[:, :2] - c[:2], axis=1) < 0.12]
                if not len(near):
                    continue
                d = np.array([mp.signed_distance(o, p)[0] for p in near])
                if is_leg:
                    leg = max(leg, float(np.max(-d)))
                else:
                    node = max(node, float(np.max(r - d)))
        if stop_at_food and w.events:
            break
    return w, node, leg


@needs_bullet
@pytest.mark.slow
def test_a_forager_under_bullet_finds_food():
    """scenes.forage(seed=13) under Bullet: it eats within 20 s (measured 8.7 s)."""
    w, node, leg = _forage_under_bullet(13, 20.0, stop_at_food=True)
    assert [e.kind for e in w.events] == ["ate"]
    assert node < 1.5e-3 and leg < 0.0


@needs_bullet
@pytest.mark.slow
def test_a_forager_under_bullet_meets_obstacles_and_keeps_its_body_out():
    """scenes.forage(seed=11) under Bullet, 20 s among the obstacles (29 contact onsets in
    20 s): no node's sphere deeper in one than 1.5 mm (a soft contact of ground_stiffness)."""
    w, node, _ = _forage_under_bullet(11, 20.0, stop_at_food=False)
    assert w.millipedes[0].obstacle_hits > 5
    assert node < 1.5e-3


@needs_bullet
@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="known: under Bullet a leg axis goes up to 4-5 mm into an obstacle")
def test_a_forager_under_bullet_keeps_its_legs_out():
    """A forager among obstacles: its legs' axes stay out of them. Under Bullet a swinging leg
    held at its rear limit goes 4-5 mm into an obstacle (20 s of scenes.forage, seeds 4-15:
    4.2 and 4.3 mm in seeds 13 and 11, the rest out). A known gap of the Bullet backend
    (docs/MODEL.md 9): this test says so until it is closed."""
    _, _, leg = _forage_under_bullet(11, 20.0, stop_at_food=False)
    assert leg < 0.0


def _planted_push_rate(backend, duty=None, seed=5, dt=0.002, window=0.6):
    """The median rate at which planted legs turn back [rad/s] (legs planted at both ends of a
    step and off their rear limit), over `window` [s], 1 s after set_gear(duty) if given has
    been shifted into."""
    w = mp.World(mp.WorldParams(seed=seed, backend=backend, dt=dt))
    m = w.add_millipede(mp.MillipedeParams(), random_legs=True, brain=False)
    w.run(2.0)
    if duty is not None:
        m.set_gear(duty)
        while m.gear > m.gear_set:  # a faster gear is shifted into at gear_shift_rate
            w.step(10)
        w.run(1.0)
    limit = m.params.leg_swing_limit
    rates = []
    for _ in range(int(round(window / dt))):
        a0, s0 = np.array(m.leg_angles), np.array(m.leg_stance)
        w.step(1)
        a1, s1 = np.array(m.leg_angles), np.array(m.leg_stance)
        keep = s0 & s1 & (a0 > -limit + 0.05) & (a1 > -limit + 0.05)
        rates.extend(((a0 - a1) / w.params.dt)[keep])
    return float(np.median(rates))


@needs_bullet
def test_set_gear_changes_the_planted_push_rate_alike_on_both_backends():
    # set_gear reaches the backend through the seam (BodyIn: the leg model now): a slower gear
    # (a longer stance) turns the planted legs back more slowly, by the same factor on both
    # (Bullet used the push rate of the body as it was added: ratio 1.0)
    ratios = {}
    for backend in ("native", "bullet"):
        ratios[backend] = _planted_push_rate(backend, 0.8) / _planted_push_rate(backend)
    assert ratios["native"] < 0.9
    assert ratios["bullet"] == pytest.approx(ratios["native"], rel=0.05), ratios


@needs_bullet
@pytest.mark.parametrize("duty", [0.3, 0.8])
def test_bullet_planted_legs_push_at_the_gear_s_rate(duty):
    # set_gear(duty): push = (push_speed + swing_speed) (1 - duty); the planted legs of the
    # walking creature turn back at it at 1 ms, as the native ones do under the same motor
    # law of finite gain (a motor short of its target by load / (motor_gain r^2), a larger
    # share of a slow gear's push). Measured, seed 5, over 2.4 s: in 0.6 s windows duty 0.3
    # Bullet 2.50-2.53, native 2.62-2.80 (commanded 2.80: the fast gear's loaded push ~6% short
    # natively, ~10% under Bullet, whose loaded hinge gives a little more); duty 0.8 Bullet
    # 0.75, native 0.77 (commanded 0.80)
    p = mp.MillipedeParams()
    commanded = (p.push_speed + p.swing_speed) * (1.0 - duty)
    rate = _planted_push_rate("bullet", duty, dt=0.001, window=2.4)
    native = _planted_push_rate("native", duty, dt=0.001, window=2.4)
    assert rate == pytest.approx(native, rel=0.08), (rate, native)
    assert rate == pytest.approx(commanded, rel=0.12), (rate, commanded)
    assert rate < commanded and native <= commanded + 1e-9  # a motor of finite gain lags, never leads


def _capped_share(backend, seconds=2.0, **params):
    """The share of leg-steps whose motor was at its torque limit (Profile.motor_capped) in a
    walk of the default creature with `params`."""
    w = mp.World(mp.WorldParams(backend=backend, seed=2, dt=0.001))
    m = w.add_millipede(mp.MillipedeParams(**params), random_legs=True, brain=False)
    w.run(1.0)
    w.profiling = True
    w.run(seconds)
    return w.profile.motor_capped / (w.profile.steps * 2 * m.params.segments)


@needs_bullet
def test_bullet_counts_the_legs_whose_motor_is_at_its_cap():
    # the default motor is rarely at its cap (< 1% of leg-steps, measured ...); one of a tenth
    # of its torque cannot bring a swing from the planted rate to the swing rate within a step
    # and is at its cap in many (measured ...); the native backend counts none
    assert _capped_share("bullet") < 0.01
    assert _capped_share("bullet", motor_torque_limit=1e-4) > 0.05
    assert _capped_share("native", motor_torque_limit=1e-4) == 0


def _walking_speed(backend, dt, seed, seconds=10.0, settle=4.0):
    """Speed of the body's centre [m/s] of the default creature from `settle` to `seconds`."""
    w = mp.World(mp.WorldParams(backend=backend, seed=seed, dt=dt))
    m = w.add_millipede(mp.MillipedeParams(), random_legs=True, brain=False)
    w.run(settle)
    x0 = m.positions.mean(axis=0)
    w.run(seconds - settle)
    return float(np.linalg.norm((m.positions.mean(axis=0) - x0)[:2])) / (seconds - settle)


@needs_bullet
def test_bullet_walking_speed_converges_in_dt_near_the_native_one():
    # issue 27, seed 1, speed from 4 s to 10 s (the per-second speed settles by ~4 s; at 2 ms it
    # still beats by +-2 mm/s from one second to the next, hence 6 s). Measured (mm/s) at
    # 0.5 / 1 / 2 ms with the planted legs' finite-gain motor: Bullet 25.03 / 25.11 / 23.78,
    # native 22.71 / 22.89 / 22.28 (seed 2: Bullet 24.17 / 25.13 / 24.14, native 23.80 / 23.61 /
    # 22.76): 0.5 ms against 2 ms +5.3% (seed 2 +0.1%; with the motor rigid up to its cap
    # +10.4% / +7.5%; before issue 27 8.7 against 19.5 mm/s, -55%); against native +6.7% at 2 ms
    # (seed 2 +6.1%), +10.2% at 0.5 ms (seed 2 +1.6%). Over 20 s and 4 seeds:
    # benchmarks/dt_convergence.py (docs/benchmarks.md)
    speeds = {(b, dt): _walking_speed(b, dt, 1) for b in ("native", "bullet") for dt in (5e-4, 2e-3)}
    assert speeds["bullet", 5e-4] == pytest.approx(speeds["bullet", 2e-3], rel=0.08), speeds
    assert speeds["bullet", 2e-3] == pytest.approx(speeds["native", 2e-3], rel=0.10), speeds
    assert speeds["bullet", 5e-4] == pytest.approx(speeds["native", 5e-4], rel=0.13), speeds
