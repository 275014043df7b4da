"""The rollouts of the evaluation: one runner per env id, in ``RUNNERS``.

* ``damper_env/SemiActiveDamper-v0`` (1 ms): the env's native vector env, one sub-env per
  excitation frequency, each reset with ``seed=settings.seed`` and
  ``options={"excitation_frequency": f}``; the policy ``policy(obs (n, 8)) -> actions`` (a
  ``Controller``, or None for the passive zero action) runs for ``settings.duration`` s and
  the window holds the 1 ms steps of the last ``settings.window`` s. Passive designs are this
  env with ``actuation="passive", damper_mass=m``; controllers run in the default semi-active env.
* ``damper_env/SemiActiveDamperCycle-v0`` (per cycle): its native vector env, one sub-env per
  frequency, reset alike; the
  policy ``policy(obs (n, obs_dim)) -> actions (n, act_dim)`` runs until the episode clock
  reaches ``settings.duration`` s (the decision in progress is completed: decisions end on
  the phase wrap). The window holds the 1 ms samples of ``info["*_history"]`` at t in
  (duration - window, duration], the same instants as the 1 ms protocol's; the friction
  energy and actuator work per cycle are their growth between the decision boundary at or
  just before duration - window and the last boundary, divided by the elapsed time times f
  (the boundaries are phase wraps, so this is very nearly a whole number of cycles).

Both measure the absolute tip ``info["tip_displacement"]`` (or its history), the root
bending stress from the absolute state, the largest |friction force| and the mean radial
load through :class:`~agents.evaluation.window.SteadyWindow`. Nothing is measured about a
reference that moves with the load: the blades' quasi-static response to a modulated load
is real alternating motion and counts.
"""

from __future__ import annotations

import numpy as np

from damper_env import CYCLE_ENV_ID, ENV_ID
from damper_env.envs.cycle_vector import DamperCycleVectorEnv
from damper_env.envs.per_cycle import (
    CONTROL_PERIOD,
    root_stress,
    root_stress_coefficients,
)
from damper_env.envs.vector import DamperVectorEnv
from damper_env.physics.core import MEAS

from ..controllers import Controller
from ..policies import ConstantPolicy
from .protocol import EvalSettings, FrequencyResponse
from .window import SteadyWindow

__all__ = ["RUNNERS", "evaluate_policy", "run_frequency_response", "evaluate_controller", "evaluate_passive",
           "evaluate_cycle_policy"]


# ------------------------------------------------------------------ the 1 ms env


def run_frequency_response(venv: DamperVectorEnv, freqs, policy, settings: EvalSettings, name: str,
                           in_band=None, params=None, record: int | None = None):
    """Run ``policy(obs) -> actions`` (or None for passive) at each frequency of ``freqs``.

    ``venv`` must have ``num_envs == len(freqs)`` and ``max_episode_steps=None``.
    With ``record`` = index, also returns the time history of that sub-env over the window.
    """
    n = len(freqs)
    # the protocol: every sub-env reset with seed + i, then again at its frequency from the stream
    # that first reset advanced; only the second reset's physics is run
    venv.draw_resets(settings.seed)
    for i, f in enumerate(freqs):
        venv.reset_index(i, options={"excitation_frequency": float(f)})
    obs = venv.sim.observation()
    if policy is not None and hasattr(policy, "bind"):
        policy.bind(venv.sim)
    if policy is not None and hasattr(policy, "reset"):
        policy.reset(n)
    dt = venv.cfg.control_period
    n_steps = int(round(settings.duration / dt))
    n_win = int(round(settings.window / dt))
    scenario = venv.model.scenario
    coef = root_stress_coefficients(scenario)
    win = SteadyWindow(n)
    every = slice(None)
    hist = []
    zeros = np.zeros((n, 1))
    for k in range(n_steps):
        act = zeros if policy is None else np.asarray(policy(obs), float).reshape(n, 1)
        obs, _, _, _, info = venv.step(act)
        if k == n_steps - n_win:
            win.mark_start(every, info["energy"]["friction"], info["actuator_work"])
        if k >= n_steps - n_win:
            win.add(every, info["tip_displacement"][None], root_stress(venv.sim.states, scenario, coef)[None],
                    info["radial_load"][None], info["friction_force"][None])
            if record is not None:
                hist.append(_record_row(venv, info, record))
    win.mark_end(every, info["energy"]["friction"], info["actuator_work"])
    fr = win.response(name, freqs, in_band, settings.window * np.asarray(freqs), params)
    return (fr, hist) if record is not None else fr


def _record_row(venv, info, i: int) -> dict:
    return {
        "time": float(info["time"][i]),
        "tip": info["tip_displacement"][i].copy(),
        "command": float(info["actuator_command"][i]),
        "radial_load": float(info["radial_load"][i]),
        "normal": info["normal_force"][i].copy(),
        "friction": info["friction_force"][i].copy(),
        "slip": _tangential_gaps(venv, i),
    }


def _tangential_gaps(venv, i):
    st = venv.sim.states[i]
    n = venv.model.n_dof
    g = venv.model.gap_matrix @ st[:n]
    return np.array([g[1], g[3]])


def _run_1ms(policy, freqs, in_band, settings: EvalSettings, env_kwargs=None, name: str = "policy", params=None,
             record=None):
    venv = DamperVectorEnv(len(freqs), max_episode_steps=None, **(env_kwargs or {}))
    return run_frequency_response(venv, freqs, policy, settings, name, in_band, params, record)


def evaluate_controller(ctrl: Controller, freqs, in_band, settings: EvalSettings, env_kwargs=None,
                        record=None):
    """Steady frequency response of a controller in the default semi-active env."""
    return _run_1ms(ctrl, freqs, in_band, settings, env_kwargs, ctrl.name, ctrl.params(), record)


def evaluate_passive(mass: float, freqs, in_band, settings: EvalSettings, env_kwargs=None, record=None):
    """Steady frequency response of the passive damper of ``mass`` kg (no actuator)."""
    kw = dict(env_kwargs or {})
    kw.update(actuation="passive", damper_mass=float(mass))
    return _run_1ms(None, freqs, in_band, settings, kw, f"passive_{mass:.2f}kg", {"damper_mass_kg": float(mass)},
                    record)


# ------------------------------------------------------------------ the per-cycle env


def evaluate_cycle_policy(policy, freqs, in_band, settings: EvalSettings, env_kwargs=None,
                          name: str = "cycle_policy", params=None) -> FrequencyResponse:
    """Run ``policy(obs (n, obs_dim)) -> actions (n, act_dim)`` at each frequency of ``freqs``.

    ``policy=None`` holds each env's passive load (``env.passive_action()``; with
    ``actuation="passive"`` the action is ignored anyway). One sub-env per frequency of the
    per-cycle native vector env (each one the single env, bit for bit), every decision of
    all of them in one batched pass; a sub-env whose clock has reached ``settings.duration``
    is no longer played (its rows of the batch are still passed to the policy and their
    actions discarded).
    """
    freqs = np.asarray(freqs, float)
    n = freqs.size
    venv = DamperCycleVectorEnv(num_envs=n, max_episode_steps=None, **(env_kwargs or {}))
    venv.reset_many([settings.seed] * n, [{"excitation_frequency": float(f)} for f in freqs])
    batch = venv.batch
    obs = venv.observe()
    if policy is None:
        policy = ConstantPolicy(batch.passive_action(0))
    dt = CONTROL_PERIOD
    n_steps = int(round(settings.duration / dt))
    k_lo = n_steps - int(round(settings.window / dt))  # window samples: k_lo < k <= n_steps (k = t / 1 ms)
    win = SteadyWindow(n)
    meas = batch.sim.meas
    k_now = np.rint(meas[:, MEAS.time] / dt).astype(np.int64)
    for i in np.flatnonzero(k_now <= k_lo):  # the reset's cycle may already pass the window's start
        win.mark_start(i, meas[i, MEAS.energy_friction], meas[i, MEAS.energy_actuator], meas[i, MEAS.time])
    active = k_now < n_steps
    while active.any():
        act = np.asarray(policy(obs), dtype=np.float64).reshape(n, -1)
        if not np.all(np.isfinite(act)):
            raise ValueError(f"{name}: the policy returned a non-finite action {act[~np.isfinite(act).all(1)][0]}")
        rows = np.flatnonzero(active)
        batch.play(batch.agent_actions(np.clip(act[rows], -1.0, 1.0), rows), rows)
        obs[rows] = batch.obs[rows]
        for i in rows:
            h = batch.histories(i)
            k = np.rint(h["time_history"] / dt).astype(np.int64)
            sel = (k > k_lo) & (k <= n_steps)
            if sel.any():
                win.add(i, h["tip_history"][sel], h["root_stress_history"][sel], h["radial_load_history"][sel],
                        h["friction_force_history"][sel])
            ledger = (i, meas[i, MEAS.energy_friction].copy(), float(meas[i, MEAS.energy_actuator]),
                      float(meas[i, MEAS.time]))
            if k[-1] <= k_lo:
                win.mark_start(*ledger)
            if k[-1] >= n_steps:
                active[i] = False
                win.mark_end(*ledger)
    return win.response(name, freqs, in_band, win.elapsed() * freqs, params)


# ------------------------------------------------------------------ by env id

#: the runner of each env id: ``runner(policy, freqs, in_band, settings, env_kwargs, name, params)``
RUNNERS = {
    ENV_ID: _run_1ms,
    CYCLE_ENV_ID: evaluate_cycle_policy,
}


def evaluate_policy(env_id: str | None, policy, freqs, in_band, settings: EvalSettings, env_kwargs=None,
                    name: str = "policy", params=None) -> FrequencyResponse:
    """Steady frequency response of ``policy`` in the env ``env_id`` (None: the 1 ms env)."""
    try:
        runner = RUNNERS[env_id or ENV_ID]
    except KeyError:
        raise ValueError(f"env_id {env_id!r} has no evaluation runner; known: {list(RUNNERS)}") from None
    return runner(policy, freqs, in_band, settings, env_kwargs, name, params)
