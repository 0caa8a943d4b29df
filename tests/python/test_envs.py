"""The Gymnasium environment millipede/Forage-v0 and its vectorised form on the C++ batch."""

import math

import numpy as np
import pytest

import millipede as mp

gym = pytest.importorskip("gymnasium")
envs = pytest.importorskip("millipede.envs")
from gymnasium.utils.env_checker import check_env  # noqa: E402


def test_forage_passes_gymnasiums_env_checker():
    env = gym.make("millipede/Forage-v0", render_mode="rgb_array", render_view="top")
    check_env(env.unwrapped)
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    img = env.render()
    assert img.shape == (256, 256, 3) and img.dtype == np.uint8
    # the picture shows the scene: soil, grey obstacles, green food, the red head
    colours = {tuple(c) for c in img.reshape(-1, 3)}
    assert {(236, 226, 200), (120, 120, 120), (40, 160, 40), (200, 40, 30)} <= colours
    env.close()


def test_reset_with_a_seed_gives_the_same_episode():
    a, b = envs.Forage(), envs.Forage()
    oa, _ = a.reset(seed=5)
    ob, _ = b.reset(seed=5)
    assert all(np.array_equal(oa[k], ob[k]) for k in oa)
    for k in range(20):
        action = np.array([math.sin(k), 1.0, 0.0], dtype=np.float32)
        oa2, ob2 = a.step(action)[0], b.step(action)[0]
        assert all(np.array_equal(oa2[k], ob2[k]) for k in oa2)
    assert a.world.get_state() == b.world.get_state()
    oc, _ = envs.Forage().reset(seed=6)
    assert not all(np.array_equal(oa[k], oc[k]) for k in oa)


def test_bad_actions_and_settings_are_refused():
    env = envs.Forage()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([np.nan, 1.0, 0.0]))
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([0.1, 0.2, 0.3, 0.4]))
    with pytest.raises(ValueError, match="Forage.step_seconds"):
        envs.Forage(step_seconds=0.0)
    with pytest.raises(ValueError, match="Forage.render_mode"):
        envs.Forage(render_mode="human")


def toward_smell(obs, rng):
    """Turn toward the food smelled (its bearing), else straight on."""
    turn = obs["food_bearing"][0] * math.pi / (math.pi / 2) if obs["smells_food"][0] > 0 else 0.0
    return np.array([np.clip(turn, -1.0, 1.0), 1.0, 0.0], dtype=np.float32)


def episode(policy, seed):
    env = envs.Forage()
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    eaten = 0.0
    while True:
        obs, reward, terminated, truncated, _ = env.step(policy(obs, rng) if policy else env.action_space.sample())
        eaten += reward
        if terminated or truncated:
            return eaten


@pytest.mark.slow
def test_turning_toward_smell_eats_more_than_a_random_policy():
    """Eight 60 s episodes each (the same fields): the random policy (action_space.sample(),
    a new turn and direction every 0.25 s) dithers near its start; the smell policy walks
    on and turns toward the food it smells."""
    seeds = range(8)
    random = [episode(None, s) for s in seeds]
    smell = [episode(toward_smell, s) for s in seeds]
    assert sum(smell) >= 3 * sum(random) + 6, (smell, random)
    assert sum(e > 0 for e in smell) >= 6, smell  # it finds food in most fields


def test_the_vector_env_steps_its_worlds_bitwise_as_single_envs():
    n = 4
    vec = gym.make_vec(
        "millipede/Forage-v0",
        num_envs=n,
        vectorization_mode="vector_entry_point",
        episode_seconds=2.0,
        step_seconds=0.5,
    )
    assert isinstance(vec.unwrapped, envs.ForageVector)
    singles = [envs.Forage(episode_seconds=2.0, step_seconds=0.5) for _ in range(n)]
    obs, _ = vec.reset(seed=10)
    for i, env in enumerate(singles):
        o = env.reset(seed=10 + i)[0]
        assert all(np.array_equal(obs[k][i], o[k]) for k in o)
    rng = np.random.default_rng(0)
    for _ in range(4):  # the 4th ends every episode (truncated at 2 s)
        actions = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
        obs, rewards, terminated, truncated, infos = vec.step(actions)
        built: dict = {}  # the infos as gymnasium's own VectorEnv._add_info builds them
        for i, env in enumerate(singles):
            o, r, te, tr, info = env.step(actions[i])
            built = vec.unwrapped._add_info(built, info, i)
            assert (
                all(np.array_equal(obs[k][i], o[k]) for k in o)
                and rewards[i] == r
                and terminated[i] == te
                and truncated[i] == tr
            )
        assert built.keys() == infos.keys()
        assert all(built[k].dtype == infos[k].dtype and np.array_equal(built[k], infos[k]) for k in built)
    assert truncated.all()
    assert [e.world.get_state() for e in vec.unwrapped.envs] == [e.world.get_state() for e in singles]
    # next-step auto-reset: the step after the end starts new episodes
    obs, rewards, terminated, truncated, info = vec.step(np.zeros((n, 3), dtype=np.float32))
    assert not truncated.any() and (rewards == 0).all()
    assert all(e.world.step_count == 1 for e in vec.unwrapped.envs)
    vec.close()


# issue 31: the Gymnasium frictions --------------------------------------------------------


def test_the_spec_carries_the_envs_own_truncation():
    env = gym.make("millipede/Forage-v0", obstacles=0, food=1, half_size=100.0)  # food out of reach
    assert env.spec.max_episode_steps == envs.MAX_EPISODE_STEPS == 240
    env.reset(seed=0)
    steps, truncated = 0, False
    while not truncated:
        _, _, terminated, truncated, _ = env.step(np.float32([0.0, 1.0, 0.0]))
        steps += 1
        assert not terminated
    assert steps == 240 and env.unwrapped.world.time == pytest.approx(60.0)  # the env's own end, not TimeLimit's


def test_the_observation_is_a_dict_of_named_parts():
    env = envs.Forage()
    obs, _ = env.reset(seed=1)
    assert isinstance(env.observation_space, gym.spaces.Dict)
    assert set(obs) == set(envs.OBSERVATION_PARTS) and {"touch", "food_bearing", "gear", "home_distance"} <= set(obs)
    assert env.observation_space.contains(obs)
    assert obs["gear"][0] == pytest.approx(env.world.millipedes[0].gear)
    flat = gym.wrappers.FlattenObservation(env)
    assert flat.observation_space.shape == (envs.OBSERVATION_SIZE,)


def test_each_part_of_the_observation_is_what_the_docstring_says():
    """The observation (read in C++ for Forage and ForageVector alike) against the same
    figures computed here from the public API, every step of a walk among obstacles and food,
    to the bit (the C++ reader must not drift from the documented meaning)."""
    import math

    env = envs.Forage(food=4, obstacles=12, half_size=0.35)
    obs, _ = env.reset(seed=5)
    rng = np.random.default_rng(5)
    seen_smell = False
    for _ in range(40):
        m, q = env.world.millipedes[0], env.params
        p = m.perception
        smelled = p.smells_food
        h = float(m.headings[0])
        v = m.velocities[0]
        want = {
            "touch": [float(p.touch[0]), float(p.touch[1])],
            "touch_distance": [p.touch_distance[0] / q.antenna_length, p.touch_distance[1] / q.antenna_length],
            "smells_food": [float(smelled)],
            "food_bearing": [p.food_bearing / math.pi if smelled else 0.0],
            "food_distance": [p.food_distance / q.smell_range if smelled else 1.0],
            "smell_difference": [math.tanh(p.left_minus_right)],
            "objective_turn": [p.objective_turn / math.pi],
            "speed": [(v[0] * math.cos(h) + v[1] * math.sin(h)) / (q.segments * q.segment_length)],
            "stance": [np.count_nonzero(m.leg_stance) / (2 * q.segments)],
            "backward": [float(m.walking_backward)],
            "gear": [m.gear],
            "home_bearing": [p.home_bearing / math.pi],
            "home_distance": [p.home_distance],
        }
        for k, (_n, lo, hi) in envs.OBSERVATION_PARTS.items():
            assert obs[k].tolist() == np.clip(want[k], lo, hi).tolist(), k
        seen_smell |= bool(obs["smells_food"][0])
        a = rng.uniform(-1, 1, 3)
        a[1] = abs(a[1])
        obs, *_ = env.step(a)
    assert seen_smell


@pytest.mark.parametrize(
    "action, index", [([5.0, 0.0, 0.0], 0), ([0.0, -1.5, 0.0], 1), ([0.0, 1.0, 1.1], 2), ([0.0, 1.0, -2.0], 2)]
)
def test_actions_outside_the_bounds_are_refused(action, index):
    env = envs.Forage()
    env.reset(seed=0)
    t = env.world.time
    with pytest.raises(ValueError, match=rf"action\[{index}\].*must be in .*action space's bounds"):
        env.step(action)
    assert env.world.time == t  # nothing stepped
    # the box's own float32 corners are inside
    env.step(env.action_space.high)
    env.step(env.action_space.low)


def test_the_gear_is_in_the_action():
    env = envs.Forage()
    env.reset(seed=0)
    m = env.world.millipedes[0]
    env.step([0.0, 1.0, -1.0])  # the fastest gear: shifted into at gear_shift_rate
    assert m.gear_set == pytest.approx(0.2) and 0.2 < m.gear < 0.75
    env.step(np.float32([0.0, 1.0, 1.0]))  # the slowest: at once
    assert m.gear_set == pytest.approx(0.85) and m.gear == pytest.approx(0.85)
    env.step([0.0, 1.0, 0.0])
    assert m.gear_set == pytest.approx(0.525)
    for _ in range(100):
        env.step([0.0, 1.0, 0.0])
    assert m.gear == pytest.approx(0.525)


def test_info_has_the_same_keys_at_reset_and_step():
    env = envs.Forage()
    _, info0 = env.reset(seed=0)
    info1 = env.step([0.0, 1.0, 0.0])[4]
    assert set(info0) == set(info1) == set(envs.INFO_KEYS)


def test_the_shaped_reward_is_the_sparse_one_plus_progress():
    sparse, shaped = envs.Forage(), envs.Forage(shaped=True)
    assert sparse.shaped is False  # the default
    sparse.reset(seed=2)
    shaped.reset(seed=2)
    total_shaping = 0.0
    for k in range(40):
        a = np.float32([0.3 * math.sin(k / 3), 1.0, 0.0])
        _, r0, *_, i0 = sparse.step(a)
        _, r1, *_, i1 = shaped.step(a)
        assert r0 == i0["reward_sparse"] and r1 == pytest.approx(i1["reward_sparse"] + i1["reward_shaping"])
        total_shaping += i1["reward_shaping"]
    assert total_shaping != 0.0  # it smelled food in these 10 s and moved relative to it


def test_seeding_follows_gymnasium():
    a, b = envs.Forage(), envs.Forage()
    a.reset(seed=7)
    b.reset(seed=7)
    # the next unseeded episode comes from the seeded np_random: the same for both
    _, ia = a.reset()
    _, ib = b.reset()
    assert ia["seed"] == ib["seed"] and a.world.get_state() == b.world.get_state()


def test_check_env_passes_with_the_3d_render():
    pytest.importorskip("vtk")
    env = gym.make("millipede/Forage-v0", render_mode="rgb_array", render_size=128)
    check_env(env.unwrapped)
    env.reset(seed=0)
    img = env.render()
    assert img.shape == (128, 128, 3) and img.dtype == np.uint8
    from millipede import render

    # the creature is drawn (its legs: stance dark blue), seen from close by, not ~2 px wide
    stance = (np.abs(img.astype(int) - render.COLOURS["stance"]).sum(axis=-1) < 60).sum()
    assert stance > 40, stance
    env.close()


def test_the_vector_env_checks_each_action_once(monkeypatch):
    """ForageVector.step checks its actions once, before any world steps: a numeric array
    within the box at once (no per-env call), anything else env by env; a bad one raises
    naming its row, and then no world has stepped."""
    import millipede.envs as me

    calls = []
    real = me._action

    def counting(a, name):
        calls.append(name)
        return real(a, name)

    vec = me.ForageVector(4, threads=2)
    vec.reset(seed=0)
    monkeypatch.setattr(me, "_action", counting)
    vec.step(np.zeros((4, 3), dtype=np.float32))
    assert calls == []
    vec.step([[0.0, 0.0, 0.0]] * 4)
    assert len(calls) == 4, calls
    counts = [e.world.step_count for e in vec.envs]
    with pytest.raises(ValueError, match=r"actions\[2\]"):
        vec.step(np.array([[0, 0, 0], [0, 0, 0], [2, 0, 0], [0, 0, 0]], dtype=np.float32))
    with pytest.raises(ValueError, match=r"actions\[1\]"):
        vec.step(np.array([[0, 0, 0], [0, np.nan, 0], [0, 0, 0], [0, 0, 0]]))
    assert [e.world.step_count for e in vec.envs] == counts


def test_the_agent_is_a_command_mode_so_the_vector_env_steps_without_python():
    """The agent's mode is C++ (mp.CommandMode): a world holding it has no Python mode, so
    ForageVector's worlds go to the C++ pool; its command is applied once, at the next
    control tick, and the mode reports the agent's name while in control."""
    env = envs.Forage(episode_seconds=2.0)
    env.reset(seed=3)
    m = env.world.millipedes[0]
    assert m.user_mode_count == 1 and m.python_mode_count == 0
    assert isinstance(env._agent, mp.CommandMode) and m.brain_mode == "agent"
    env._agent.command(0.7)
    assert env._agent.pending
    tick = int(round(env.world.params.control_period / env.world.params.dt))
    env.world.step(tick)
    assert not env._agent.pending
    assert 0.0 < m.objective_turn <= 0.7  # applied, then turning toward it
    with pytest.raises(ValueError, match="turn"):
        env._agent.command(float("nan"))
    with pytest.raises(TypeError, match="backward"):
        env._agent.command(0.1, "yes")


def test_a_python_mode_is_counted_apart_from_command_modes():
    w = mp.World(mp.WorldParams(seed=1))
    m = w.add_millipede(brain=True)
    m.add_brain_mode(mp.CommandMode("script", 5))

    class Mine(mp.BrainMode):
        name, priority = "mine", 3

    m.add_brain_mode(Mine())
    assert (m.user_mode_count, m.python_mode_count) == (2, 1)
    with pytest.raises(ValueError, match="name"):
        mp.CommandMode("")
