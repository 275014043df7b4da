"""``actuation="dissipative"``: the achieved actuator load never does positive work.

The enforcement is in the core (``advance(..., dissipative=True)``): every piece of a
substep whose load would do net positive work on the wedge's radial motion, or push along
its radial velocity at the piece's end, is retaken with the largest admissible fraction
of the command, or released. So ``w_act`` (``info["actuator_work"]``) never increases, at
control-step and at substep resolution; the tests check that under random actions and
under the tuned synchronous law, which pumps energy into the blades with the force
actuator (checked first). Tolerance (the issue's acceptance): summed positive increments
and net work within 1e-3 of the run's friction dissipation; measured: exactly 0 positive
increments, net work negative.

Oracle where the constraint is inactive: a zero actuator command. The achieved load starts
at 0 and stays 0, so the clipping never acts and the two modes must give bitwise the same
trajectory (here 0.5 s forced at resonance, every state entry). Nonzero commands are not
inactive: a constant load held from the settled start makes the wedge oscillate radially
and does work both ways, and applying any load from rest pushes the stiff contacts, so the
wedge moves along the load (positive work) and the constraint acts at once.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import damper_env  # noqa: F401  (registers the envs)
from agents.controllers import SynchronousModulation
from agents.tuning import load_tuned
from damper_env.envs.semi_active import SemiActiveDamperEnv
from damper_env.physics import advance, energy_ledger
from damper_env.physics.core import HIST_FIELDS

F_RES = 23.5  # Hz, the passive optimum's band peak
T_RUN = 1.5  # s
TOL = 1e-3


def _run(actuation: str, law: str, substep_history: bool = False):
    """Run ``law`` ("sync" or "random") for T_RUN s from the settled start at resonance.

    Returns (positive increments of actuator work per control step, the same per substep
    (None unless ``substep_history``), net actuator work, friction dissipation, ledger
    residual, input work), J.
    """
    env = SemiActiveDamperEnv(actuation=actuation, excitation_frequency=F_RES)
    obs, info = env.reset(seed=3)
    sim = env.sim
    m = sim.model
    ctrl = SynchronousModulation(**load_tuned()["synchronous_modulation"])
    ctrl.bind(sim)
    ctrl.reset(1)
    rng = np.random.default_rng(7)
    w_prev = info["actuator_work"]
    pos_step = 0.0
    pos_sub = 0.0
    iw = HIST_FIELDS.index("actuator_work")
    for _ in range(int(round(T_RUN / env.cfg.control_period))):
        a = ctrl(obs[None])[0] if law == "sync" else rng.uniform(-1.0, 1.0)
        if substep_history:
            # the env's step, through advance with the per-substep history
            cmd = sim.command_from_action(np.array([a]))
            sim.command = cmd
            w0 = sim.states[0, m.layout.w_act]
            _, hist = advance(m, sim.states, cmd, sim.exc, sim.cfg.substeps, history=True,
                              tip_mean=sim.tip_mean, mean_rate=sim.mean_rate, dissipative=actuation == "dissipative")
            pos_sub += np.clip(np.diff(np.concatenate([[w0], hist[0, :, iw]])), 0.0, None).sum()
            _measure(sim)
            obs = sim.observation()[0]
            w = float(sim.states[0, m.layout.w_act])
        else:
            obs, _, _, _, info = env.step(np.array([a], np.float32))
            w = info["actuator_work"]
        pos_step += max(w - w_prev, 0.0)
        w_prev = w
    e = energy_ledger(m, sim.states)
    fric = float(e["friction"].sum())
    res = float((e["input"] - e["material"] - e["friction"].sum(1) - e["stored"])[0])
    return pos_step, (pos_sub if substep_history else None), w_prev, fric, res, float(e["input"][0])


def _measure(sim):
    from damper_env.physics import core

    core.measure(sim.model, sim.states, sim.statics, sim.exc, sim.meas, sim._obs_map, sim.obs)


def test_synchronous_law_pumps_energy_with_the_force_actuator():
    """Precondition of the pumping test: in "semi-active" the tuned synchronous law does
    net positive actuator work (measured: about +480 mJ per cycle over this run)."""
    _, _, w, fric, _, _ = _run("semi-active", "sync")
    per_cycle = w / (T_RUN * F_RES)
    assert per_cycle > 0.1, per_cycle
    assert w > 0.1 * fric


@pytest.mark.parametrize("law", ["sync", "random"])
def test_actuator_never_does_positive_work(law):
    """Positive increments of info["actuator_work"] per control step, and net work, within
    1e-3 of the friction dissipation (measured: 0 positive increments; net work negative,
    about -10 % (sync) and -8 % (random) of the friction dissipation)."""
    pos, _, w, fric, _, _ = _run("dissipative", law)
    assert fric > 0.5
    assert pos <= TOL * fric, (pos, fric)
    assert w <= TOL * fric, (w, fric)


@pytest.mark.parametrize("law", ["sync", "random"])
def test_no_positive_work_at_substep_resolution(law):
    """The same at substep resolution, from the core's history (``actuator_work`` field)."""
    pos, pos_sub, w, fric, _, _ = _run("dissipative", law, substep_history=True)
    assert pos_sub <= TOL * fric, (pos_sub, fric)
    assert pos <= TOL * fric
    assert w <= TOL * fric


@pytest.mark.parametrize("law", ["sync", "random"])
def test_ledger_closes(law):
    """input - material - friction - stored ~ 0, as in test_integrator (measured residual /
    input: about 1e-5 (sync) and 2e-4 (random actions, load switching every 1 ms))."""
    _, _, _, _, res, w_in = _run("dissipative", law)
    assert w_in > 0
    assert abs(res) <= 1e-3 * w_in, (res, w_in)


def test_zero_command_is_bitwise_the_force_actuator():
    """Oracle with the constraint inactive: zero actuator command (achieved load 0 throughout)."""
    env = SemiActiveDamperEnv(actuation="dissipative", excitation_frequency=F_RES)
    env.reset(seed=1)
    sim = env.sim
    a = sim.states.copy()
    b = sim.states.copy()
    n = int(round(0.5 / sim.model.substep))
    ha = advance(sim.model, a, 0.0, sim.exc, n, history=True, dissipative=True)[1]
    hb = advance(sim.model, b, 0.0, sim.exc, n, history=True, dissipative=False)[1]
    assert np.array_equal(a, b)
    assert np.array_equal(ha, hb)
    lay = sim.model.layout
    assert a[0, lay.d_fric] > 0.0 and a[0, lay.w_act] == 0.0


def test_env_dissipative_mode_and_checker():
    env = gym.make("damper_env/SemiActiveDamper-v0", actuation="dissipative")
    check_env(env.unwrapped, skip_render_check=True)
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([1.0], np.float32))
    assert info["actuator_work"] <= 0.0
    with pytest.raises(ValueError, match="dissipative"):
        SemiActiveDamperEnv(actuation="clipped")


def _sync_tip_and_friction(substep: float, seconds: float = 1.5, window: float = 0.5):
    """Tip amplitude (m) and friction per cycle (J) of the tuned synchronous law at F_RES in
    the dissipative mode, the core's substep forced to ``substep`` s (1 ms control)."""
    import damper_env.envs.config as config  # make_config reads the substeps there

    saved = config.DISSIPATIVE_SUBSTEP
    config.DISSIPATIVE_SUBSTEP = substep
    try:
        env = SemiActiveDamperEnv(actuation="dissipative", excitation_frequency=F_RES)
    finally:
        config.DISSIPATIVE_SUBSTEP = saved
    assert env.sim.model.substep == pytest.approx(substep, rel=1e-12)
    obs, _ = env.reset(seed=3)
    ctrl = SynchronousModulation(**load_tuned()["synchronous_modulation"])
    ctrl.bind(env.sim)
    ctrl.reset(1)
    n, n_win = int(round(seconds / 1e-3)), int(round(window / 1e-3))
    tips = []
    for k in range(n):
        if k == n - n_win:
            f0 = energy_ledger(env.sim.model, env.sim.states)["friction"].sum()
        obs, _, _, _, info = env.step(np.array([ctrl(obs[None])[0]], np.float32))
        if k >= n - n_win:
            tips.append(info["tip_displacement"])
    f1 = energy_ledger(env.sim.model, env.sim.states)["friction"].sum()
    return float((0.5 * np.ptp(np.array(tips), axis=0)).max()), float(f1 - f0) / (window * F_RES)


def test_env_runs_the_dissipative_mode_at_its_converged_substep():
    from damper_env.envs.semi_active import DISSIPATIVE_SUBSTEP, SUBSTEP

    assert SemiActiveDamperEnv(actuation="dissipative").sim.model.substep == pytest.approx(DISSIPATIVE_SUBSTEP)
    assert SemiActiveDamperEnv(actuation="semi-active").sim.model.substep == pytest.approx(SUBSTEP)
    assert DISSIPATIVE_SUBSTEP <= 0.5 * 3e-4  # well below the actuator's 0.3 ms lag


def test_dissipative_mode_converges_with_the_substep():
    """Self-convergence against a 2x finer substep: the env's 0.125 ms against 0.0625 ms,
    tip amplitude within 0.5 % and friction per cycle within 3 % (measured over 3 s by
    ``benchmarks/dissipative_convergence.py``: 0.1 % and 0.6 %). The 0.5 ms substep, a
    piece longer than the lag, is not converged: it must differ from the fine one by more
    than the tolerances (measured: tip +2 %, friction -39 %), or this test checks nothing."""
    from damper_env.envs.semi_active import DISSIPATIVE_SUBSTEP

    tip, fric = _sync_tip_and_friction(DISSIPATIVE_SUBSTEP)
    tip_f, fric_f = _sync_tip_and_friction(DISSIPATIVE_SUBSTEP / 2)
    tip_c, fric_c = _sync_tip_and_friction(5e-4)
    assert tip == pytest.approx(tip_f, rel=5e-3)
    assert fric == pytest.approx(fric_f, rel=3e-2)
    assert abs(fric_c / fric_f - 1.0) > 3e-2


def test_per_cycle_env_in_dissipative_mode_never_pumps():
    """The per-cycle env plays its load schedules through the same core: under random
    schedules and the tuned synchronous law's schedule (which pumps energy with the force
    actuator) the actuator's work never increases from one decision to the next, and the
    ledger closes."""
    from damper_env.envs.per_cycle import SemiActiveDamperCycleEnv

    p = load_tuned()["synchronous_modulation"]
    for law in ("random", "sync"):
        env = SemiActiveDamperCycleEnv(actuation="dissipative", excitation_frequency=F_RES)
        assert env.sim.model.substep == pytest.approx(1.25e-4)
        _, info = env.reset(seed=5)
        env.action_space.seed(5)
        sync = env.action_for_schedule(p["mean"], [p["amplitude"] * np.cos(p["phase"])],
                                       [-p["amplitude"] * np.sin(p["phase"])])
        w_prev, pos = info["actuator_work"], 0.0
        for _ in range(24):
            a = env.action_space.sample() if law == "random" else sync
            _, _, _, _, info = env.step(a)
            pos += max(info["actuator_work"] - w_prev, 0.0)
            w_prev = info["actuator_work"]
        e = energy_ledger(env.sim.model, env.sim.states)
        fric = float(e["friction"].sum())
        assert fric > 0.1
        assert pos <= TOL * fric and w_prev <= TOL * fric, (law, pos, w_prev, fric)
        res = float((e["input"] - e["material"] - e["friction"].sum(1) - e["stored"])[0])
        assert abs(res) <= 1e-3 * float(e["input"][0]), (law, res)
