"""Steady frequency response of a per-cycle policy (``damper_env/SemiActiveDamperCycle-v0``).

The protocol of ``agents.evaluation.run_frequency_response``, on the per-cycle env: one env
per frequency, each reset with ``seed=settings.seed`` and
``options={"excitation_frequency": f}`` (settled start, unless ``env_kwargs`` say
otherwise), the policy run until the episode clock reaches ``settings.duration`` s (the
decision in progress is completed: decisions end on the phase wrap), and the steady
response measured over the window of the last ``settings.window`` s:

* tip amplitude: half the peak-to-peak of the absolute tip (``info["tip_history"]``, every
  1 ms) over the 1 ms samples at t in (duration - window, duration], the same instants as the
  1 ms protocol's window; the larger blade;
* root stress amplitude likewise, from ``info["root_stress_history"]``; the largest
  |friction force| and the mean radial load over the same samples;
* friction energy and actuator work per cycle: their growth between the decision
  boundary at or just before duration - window and the last boundary, divided by the
  elapsed time times f (the boundaries are phase wraps, so this is very nearly a whole
  number of cycles).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from damper_env.envs.per_cycle import CONTROL_PERIOD, SemiActiveDamperCycleEnv

from .evaluation import EvalSettings, FrequencyResponse

__all__ = ["evaluate_cycle_policy", "sb3_policy", "constant_policy"]


def sb3_policy(model, obs_normalizer=None) -> Callable[[np.ndarray], np.ndarray]:
    """``policy(obs_batch) -> actions`` of a trained SB3 model, deterministic."""

    def policy(obs):
        if obs_normalizer is not None:
            obs = obs_normalizer.normalize_obs(obs)
        return model.predict(obs, deterministic=True)[0]

    return policy


def constant_policy(action) -> Callable[[np.ndarray], np.ndarray]:
    """The same action at every decision and frequency."""
    a = np.asarray(action, dtype=np.float32).reshape(1, -1)
    return lambda obs: np.repeat(a, obs.shape[0], axis=0)


def evaluate_cycle_policy(policy, freqs, in_band, settings: EvalSettings, env_kwargs=None,
                          name: str = "cycle_policy", params=None) -> FrequencyResponse:
    """Run ``policy(obs (n, obs_dim)) -> actions (n, act_dim)`` at each frequency of ``freqs``.

    ``policy=None`` holds each env's passive load (``env.passive_action()``; with
    ``actuation="passive"`` the action is ignored anyway). The envs are stepped in lockstep;
    an env whose clock has reached ``settings.duration`` is no longer stepped (its rows of the
    batch are still passed to the policy and their actions discarded).
    """
    freqs = np.asarray(freqs, float)
    n = freqs.size
    envs = [SemiActiveDamperCycleEnv(**(env_kwargs or {})) for _ in range(n)]
    obs = np.stack([env.reset(seed=settings.seed, options={"excitation_frequency": float(f)})[0]
                    for env, f in zip(envs, freqs)])
    if policy is None:
        passive = np.stack([env.passive_action() for env in envs]).astype(np.float32)
        policy = lambda o: passive  # noqa: E731
    dt = CONTROL_PERIOD
    n_steps = int(round(settings.duration / dt))
    n_win = int(round(settings.window / dt))
    k_lo = n_steps - n_win  # window samples: k_lo < k <= n_steps (k = t / 1 ms)
    lo = np.full((n, 2), np.inf)
    hi = np.full((n, 2), -np.inf)
    slo = np.full((n, 2), np.inf)
    shi = np.full((n, 2), -np.inf)
    load_sum = np.zeros(n)
    load_cnt = np.zeros(n)
    tmax = np.zeros((n, 2))
    # energy ledger at the boundary opening the window and at the end
    e_start = np.zeros((n, 2))
    w_start = np.zeros(n)
    t_start = np.zeros(n)
    e_end = np.zeros((n, 2))
    w_end = np.zeros(n)
    t_end = np.zeros(n)
    k_now = np.array([int(round(env.sim.meas[0, 18] / dt)) for env in envs])
    for i, env in enumerate(envs):  # the reset's cycle may already pass the window's start
        if k_now[i] <= k_lo:
            e_start[i] = env.sim.meas[0, 14:16]
            w_start[i] = env.sim.meas[0, 22]
            t_start[i] = env.sim.meas[0, 18]
    active = k_now < n_steps
    while active.any():
        act = np.asarray(policy(obs), dtype=np.float64).reshape(n, -1)
        for i in np.nonzero(active)[0]:
            o, _, _, _, info = envs[i].step(act[i])
            obs[i] = o
            k = np.rint(info["time_history"] / dt).astype(np.int64)
            sel = (k > k_lo) & (k <= n_steps)
            if sel.any():
                tip = info["tip_history"][sel]
                lo[i] = np.minimum(lo[i], tip.min(0))
                hi[i] = np.maximum(hi[i], tip.max(0))
                sig = info["root_stress_history"][sel]
                slo[i] = np.minimum(slo[i], sig.min(0))
                shi[i] = np.maximum(shi[i], sig.max(0))
                load_sum[i] += info["radial_load_history"][sel].sum()
                load_cnt[i] += sel.sum()
                tmax[i] = np.maximum(tmax[i], np.abs(info["friction_force_history"][sel]).max(0))
            if k[-1] <= k_lo:
                e_start[i] = info["energy"]["friction"]
                w_start[i] = info["actuator_work"]
                t_start[i] = info["time"]
            if k[-1] >= n_steps:
                active[i] = False
                e_end[i] = info["energy"]["friction"]
                w_end[i] = info["actuator_work"]
                t_end[i] = info["time"]
    cycles = (t_end - t_start) * freqs
    amp_lr = 0.5 * (hi - lo)
    stress = 0.5 * (shi - slo)
    return FrequencyResponse(
        name=name,
        frequencies=freqs,
        in_band=np.ones(n, bool) if in_band is None else np.asarray(in_band),
        tip_amplitude=amp_lr.max(1),
        tip_amplitude_lr=amp_lr,
        root_stress=stress.max(1),
        friction_energy_per_cycle=(e_end - e_start) / cycles[:, None],
        friction_force_amplitude=tmax,
        actuator_work_per_cycle=(w_end - w_start) / cycles,
        mean_radial_load=load_sum / np.maximum(load_cnt, 1),
        params=params or {},
    )
