"""The Gymnasium environment millipede/Forage-v0 and its vectorised form on the C++ batch."""

import math

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
envs = pytest.importorskip("millipede.envs")
from gymnasium.utils.env_checker import check_env  # noqa: E402


def test_forage_passes_gymnasiums_env_checker():
    env = gym.make("millipede/Forage-v0", render_mode="rgb_array")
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
    assert np.array_equal(oa, ob)
    for k in range(20):
        action = np.array([math.sin(k), 1.0], dtype=np.float32)
        assert np.array_equal(a.step(action)[0], b.step(action)[0])
    assert a.world.get_state() == b.world.get_state()
    oc, _ = envs.Forage().reset(seed=6)
    assert not np.array_equal(oa, oc)


def test_bad_actions_and_settings_are_refused():
    env = envs.Forage()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([np.nan, 1.0]))
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([0.1, 0.2, 0.3]))
    with pytest.raises(ValueError, match="Forage.step_seconds"):
        envs.Forage(step_seconds=0.0)
    with pytest.raises(ValueError, match="Forage.render_mode"):
        envs.Forage(render_mode="human")


def toward_smell(obs, rng):
    """Turn toward the food smelled (its bearing, observation 5), else straight on."""
    turn = obs[5] * math.pi / (math.pi / 2) if obs[4] > 0 else 0.0
    return np.array([np.clip(turn, -1.0, 1.0), 1.0], dtype=np.float32)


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
    vec = gym.make_vec("millipede/Forage-v0", num_envs=n, vectorization_mode="vector_entry_point",
                       episode_seconds=2.0, step_seconds=0.5)
    assert isinstance(vec.unwrapped, envs.ForageVector)
    singles = [envs.Forage(episode_seconds=2.0, step_seconds=0.5) for _ in range(n)]
    obs, _ = vec.reset(seed=10)
    for i, env in enumerate(singles):
        assert np.array_equal(obs[i], env.reset(seed=10 + i)[0])
    rng = np.random.default_rng(0)
    for step in range(4):  # the 4th ends every episode (truncated at 2 s)
        actions = rng.uniform(-1, 1, (n, 2)).astype(np.float32)
        obs, rewards, terminated, truncated, _ = vec.step(actions)
        for i, env in enumerate(singles):
            o, r, te, tr, _ = env.step(actions[i])
            assert np.array_equal(obs[i], o) and rewards[i] == r and terminated[i] == te and truncated[i] == tr
    assert truncated.all()
    assert [e.world.get_state() for e in vec.unwrapped.envs] == [e.world.get_state() for e in singles]
    # next-step auto-reset: the step after the end starts new episodes
    obs, rewards, terminated, truncated, info = vec.step(np.zeros((n, 2), dtype=np.float32))
    assert not truncated.any() and (rewards == 0).all()
    assert all(e.world.step_count == 1 for e in vec.unwrapped.envs)
    vec.close()
