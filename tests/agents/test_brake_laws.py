"""The brake's laws (issue 21): the clipped-optimal on-off clamp against a hand-worked case,
and which laws the tuning grid holds in each actuation."""

from __future__ import annotations

import math
from types import SimpleNamespace

import gymnasium as gym
import numpy as np

import damper_env  # noqa: F401
from agents.controllers import ClippedOptimalBrake
from agents.tuning import reduced_space, search_space


def _fake_sim(vr):
    model = SimpleNamespace(n_dof=3, radial_dof=1)
    states = np.zeros((len(vr), 10))
    states[:, 4] = vr  # n_dof + radial_dof: the wedge's radial velocity
    return SimpleNamespace(model=model, states=states, max_load=1000.0)


def test_clipped_optimal_clamps_only_where_the_desired_force_opposes_the_motion():
    law = ClippedOptimalBrake(on=800.0, off=100.0, phase=math.pi / 2)
    # desired = cos(theta + pi/2) = -sin(theta): obs 5 is sin(theta), obs 6 cos(theta)
    theta = np.array([0.5, 0.5, -0.5, -0.5])
    vr = np.array([1e-3, -1e-3, 1e-3, -1e-3])
    law.bind(_fake_sim(vr))
    obs = np.zeros((4, 8))
    obs[:, 5], obs[:, 6] = np.sin(theta), np.cos(theta)
    desired = -np.sin(theta)
    want = np.where(desired * vr < 0, 2 * 800.0 / 1000.0 - 1, 2 * 100.0 / 1000.0 - 1)
    np.testing.assert_allclose(law(obs), want, rtol=0, atol=1e-12)
    assert set(np.round(want, 6)) == {0.6, -0.8}  # both branches taken


def test_in_the_brake_env_the_law_never_puts_work_in():
    env = gym.make("damper_env/SemiActiveDamper-v0", actuation="brake", excitation_frequency=23.5)
    obs, info = env.reset(seed=0)
    law = ClippedOptimalBrake(on=0.5 * env.unwrapped.sim.max_load, off=0.0, phase=0.0)
    law.bind(env.unwrapped.sim)
    work = [info["actuator_work"]]
    clamps = set()
    for _ in range(300):
        a = law(obs[None])
        clamps.add(float(a[0]))
        obs, _, _, _, info = env.step(a.astype(np.float32))
        work.append(info["actuator_work"])
    assert np.all(np.diff(work) <= 0.0) and work[-1] < 0.0
    assert len(clamps) == 2  # it switched


def test_tuning_grids_per_actuation():
    brake, force = search_space({"actuation": "brake"}), search_space({})
    assert {"constant_load", "clipped_optimal_brake"} <= set(brake)
    assert not {"constant_load", "clipped_optimal_brake"} & set(force)  # the force actuator's tuning is unchanged
    assert set(reduced_space({"actuation": "brake"})) == set(brake)
    assert set(brake) - {"constant_load", "clipped_optimal_brake"} == set(force)
