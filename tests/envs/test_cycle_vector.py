"""The per-cycle native vector env ``DamperCycleVectorEnv`` and its SB3 adapter ``SB3CycleVecEnv``.

Oracles: single ``SemiActiveDamperCycleEnv``s stepped one by one (what ``SyncVectorEnv``
does, with the same next-step autoreset), Gymnasium's ``SyncVectorEnv`` itself where its
info batching can hold the histories (sub-envs at one frequency: cycles of equal length),
and SB3's ``DummyVecEnv`` of single envs. Sub-envs at different frequencies run cycles of
different numbers of 1 ms steps in the same vector step.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import SyncVectorEnv

import damper_env  # noqa: F401  (registers the envs)
from damper_env import CYCLE_ENV_ID
from damper_env.envs import DamperCycleVectorEnv, SB3CycleVecEnv
from damper_env.envs.cycle_batch import BRAKE_HISTORY_KEYS, HISTORY_KEYS

WARM = 0.1
T_MAX = 6


def _flat(info: dict, prefix="") -> dict:
    out = {}
    for k, v in info.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        elif not k.startswith("_"):
            out[prefix + k] = v
    return out


def test_make_vec_gives_the_native_per_cycle_vector_env():
    venv = gym.make_vec(CYCLE_ENV_ID, num_envs=3, vectorization_mode="vector_entry_point", warmup=WARM)
    assert isinstance(venv.unwrapped, DamperCycleVectorEnv)
    assert venv.single_action_space.shape == (5,) and venv.observation_space.shape == (3, 17)
    assert venv.unwrapped.max_episode_steps == damper_env.CYCLE_MAX_EPISODE_STEPS


@pytest.mark.parametrize("kwargs", [
    {},
    {"contexts": "envelope", "observe_context": True, "reward_normalization": "excitation", "stress_weight": 1.0},
    {"level_normalized": True, "effort_weight": 0.2},
    {"actuation": "dissipative", "harmonics": 1},
    {"actuation": "passive"},
    {"actuation": "brake", "contexts": "envelope"},
    {"feedforward": "lookup", "contexts": "envelope"},
])
def test_vector_env_equals_single_envs_bit_for_bit(kwargs):
    """Mixed frequencies (drawn per sub-env: cycles of 40-45 steps side by side), random
    schedules, two episode ends with next-step autoreset: every observation, reward, flag and
    info value of sub-env i equals that of a single env seeded seed + i, bit for bit; the
    histories past a sub-env's own cycle are NaN."""
    n = 4
    venv = DamperCycleVectorEnv(num_envs=n, max_episode_steps=T_MAX, warmup=WARM, **kwargs)
    singles = [gym.make(CYCLE_ENV_ID, max_episode_steps=T_MAX, warmup=WARM, **kwargs) for _ in range(n)]
    obs, info = venv.reset(seed=3)
    for i, env in enumerate(singles):
        o, inf = env.reset(seed=3 + i)
        np.testing.assert_array_equal(obs[i], o)
        assert info["cycle_steps"][i] == inf["cycle_steps"]
    rng = np.random.default_rng(0)
    pending = [False] * n
    lengths = set()
    for t in range(2 * T_MAX + 2):
        a = rng.uniform(-1, 1, venv.action_space.shape).astype(np.float32)
        obs, r, term, trunc, info = venv.step(a)
        lengths.add(tuple(info["cycle_steps"]))
        for i, env in enumerate(singles):
            if pending[i]:
                o, inf = env.reset()
                ri, tri = 0.0, False
            else:
                o, ri, _, tri, inf = env.step(a[i])
            pending[i] = tri
            np.testing.assert_array_equal(obs[i], o, err_msg=f"obs, step {t}, env {i}")
            assert r[i] == ri and trunc[i] == tri and not term[i]
            m = inf["cycle_steps"]
            flat, ref = _flat(info), _flat(inf)
            assert set(flat) == set(ref)
            for k, v in ref.items():
                got = np.asarray(flat[k])[i]
                if k in HISTORY_KEYS + BRAKE_HISTORY_KEYS:
                    np.testing.assert_array_equal(got[:m], v, err_msg=k)
                    assert np.isnan(got[m:]).all(), k
                else:
                    np.testing.assert_array_equal(got, np.asarray(v), err_msg=k)
    assert sum(pending) == 0 and any(len(set(s)) > 1 for s in lengths)  # the cycles differed in length


def test_vector_env_equals_gymnasium_sync_vector_env_at_one_frequency():
    """At one frequency the cycles have equal lengths, so SyncVectorEnv can batch every info
    key: the two agree on all of them."""
    n, kw = 3, {"excitation_frequency": 23.5, "warmup": WARM}
    venv = DamperCycleVectorEnv(num_envs=n, max_episode_steps=T_MAX, **kw)
    ref = SyncVectorEnv([lambda: gym.make(CYCLE_ENV_ID, max_episode_steps=T_MAX, **kw)] * n)
    o1, i1 = venv.reset(seed=5)
    o2, i2 = ref.reset(seed=5)
    np.testing.assert_array_equal(o1, o2)
    rng = np.random.default_rng(1)
    for t in range(T_MAX + 2):
        a = rng.uniform(-1, 1, venv.action_space.shape).astype(np.float32)
        s1, s2 = venv.step(a), ref.step(a)
        for x, y in zip(s1[:4], s2[:4]):
            np.testing.assert_array_equal(x, y, err_msg=f"step {t}")
        f1, f2 = _flat(s1[4]), _flat(s2[4])
        for k in f2:
            np.testing.assert_array_equal(np.asarray(f1[k], float), np.asarray(f2[k], float), err_msg=k)


def test_sb3_cycle_adapter_equals_dummy_vec_env():
    from stable_baselines3.common.vec_env import DummyVecEnv

    n = 3
    ours = SB3CycleVecEnv(num_envs=n, seed=7, warmup=WARM, max_episode_steps=T_MAX)
    ref = DummyVecEnv([lambda: gym.make(CYCLE_ENV_ID, max_episode_steps=T_MAX, warmup=WARM)] * n)
    ref.seed(7)
    assert ours.observation_space == ref.observation_space and ours.action_space == ref.action_space
    np.testing.assert_array_equal(ours.reset(), ref.reset())
    for i in range(n):
        assert ours.reset_infos[i]["cycle_steps"] == ref.reset_infos[i]["cycle_steps"]
    rng = np.random.default_rng(2)
    for t in range(2 * T_MAX + 1):
        a = rng.uniform(-1, 1, (n, 5)).astype(np.float32)
        o1, r1, d1, inf1 = ours.step(a)
        o2, r2, d2, inf2 = ref.step(a)
        np.testing.assert_array_equal(o1, o2, err_msg=f"obs at step {t}")
        np.testing.assert_array_equal(r1, r2)
        np.testing.assert_array_equal(d1, d2)
        for i in range(n):
            assert set(inf1[i]) == set(inf2[i])
            for k in ("tip_history", "mean_square_tip", "reward_stress", "cycle_steps", "cycle"):
                np.testing.assert_array_equal(inf1[i][k], inf2[i][k], err_msg=k)
            assert inf1[i]["TimeLimit.truncated"] == inf2[i]["TimeLimit.truncated"]
            if d1[i]:
                np.testing.assert_array_equal(inf1[i]["terminal_observation"], inf2[i]["terminal_observation"])
    assert ours.get_attr("max_episode_steps") == [T_MAX] * n


def test_bad_arguments_and_actions_raise_naming_them():
    with pytest.raises(ValueError, match="num_envs=0"):
        DamperCycleVectorEnv(num_envs=0)
    with pytest.raises(ValueError, match="harmonics=4"):
        DamperCycleVectorEnv(num_envs=2, harmonics=4)
    with pytest.raises(TypeError, match="level_normalized='False' must be a bool"):
        DamperCycleVectorEnv(num_envs=2, level_normalized="False")
    with pytest.raises(TypeError, match="control_period"):
        DamperCycleVectorEnv(num_envs=2, control_period=0.002)
    with pytest.raises(ValueError, match="excitation_frequency"):
        DamperCycleVectorEnv(num_envs=2, excitation_frequency=0.5)
    venv = DamperCycleVectorEnv(num_envs=2, warmup=0.0)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(2, 5\)"):
        venv.step(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="not finite"):
        venv.step(np.full((2, 5), np.nan))
