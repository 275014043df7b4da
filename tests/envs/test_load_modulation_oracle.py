"""The tip amplitude that the evaluation and the reward see, against a closed form.

With a large mean radial load the damper stays stuck and the system is linear:
M x'' + C_s x' + K_s x = e_r P(t), with K_s = K + G' k G and C_s = C + G' c G (contact
springs and dashpots of both faces closed and stuck), e_r the wedge's radial degree of
freedom and P the achieved actuator load, which follows the command through a first-order
lag tau: P^ = P_cmd^ / (1 + i w tau). With no aerodynamic excitation, a command
N0 + A cos(theta + phi) at the excitation frequency w gives tips X = H(w) A / (1 + i w tau)
with H = (K_s - w^2 M + i w C_s)^-1 e_r. This motion is driven by the load alone, so an
amplitude measured about the static position under the current load would miss most
of it: the oracle tells whether the metric sees the blades' whole alternating motion.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.controllers import SynchronousModulation
from agents.evaluation import EvalSettings, run_frequency_response
from damper_env.envs.semi_active import TIP_MEAN_TIME, TIP_REF
from damper_env.envs.vector import DamperVectorEnv
from damper_env.physics.core import MEAS

MEAN, AMP = 20_000.0, 2_000.0  # N: keeps both faces stuck with a wide margin
FREQS = np.array([22.5, 23.8, 26.0, 28.0])  # Hz: below, at and between the stuck resonances


def _frequency_domain(model, freqs):
    """|X| (n_freq, 2) of the left and right tips per newton of command amplitude."""
    G, kc, cc = model.gap_matrix, model.contact_stiffness, model.contact_damping
    Ks = model.stiffness + G.T @ (kc[:, None] * G)
    Cs = model.damping + G.T @ (cc[:, None] * G)
    e = np.zeros(model.n_dof)
    e[model.radial_dof] = 1.0
    tau = model.scenario.actuator.time_constant
    out = []
    for f in freqs:
        w = 2 * math.pi * f
        X = np.linalg.solve(Ks - w * w * model.mass + 1j * w * Cs, e) / (1 + 1j * w * tau)
        out.append(np.abs(X[list(model.tip_dofs)]))
    return np.array(out)


@pytest.fixture(scope="module")
def modulated_run():
    venv = DamperVectorEnv(len(FREQS), max_episode_steps=None, excitation_amplitude=0.0)
    ctrl = SynchronousModulation(mean=MEAN, amplitude=AMP, phase=0.3)
    settings = EvalSettings(duration=5.0, window=1.0)  # 4 s for the start transient to decay
    # the reward terms over the same window, from a second identical run
    venv2 = DamperVectorEnv(len(FREQS), max_episode_steps=None, excitation_amplitude=0.0)
    venv2.reset(seed=settings.seed)
    for i, f in enumerate(FREQS):
        venv2.reset_index(i, options={"excitation_frequency": float(f)})
    ctrl2 = SynchronousModulation(mean=MEAN, amplitude=AMP, phase=0.3)
    ctrl2.bind(venv2.sim)
    obs = venv2.sim.observation()
    n_steps = int(round(settings.duration / venv2.cfg.control_period))
    n_win = int(round(settings.window / venv2.cfg.control_period))
    vib, stuck = [], True
    for k in range(n_steps):
        obs, _, _, _, info = venv2.step(ctrl2(obs).reshape(-1, 1))
        if k >= n_steps - n_win:
            vib.append(info["reward_vibration"])
            stuck &= bool(np.all(venv2.sim.meas[:, MEAS.status] == 1.0))
    fr = run_frequency_response(venv, FREQS, ctrl, settings, "modulation")
    return venv.model, fr, np.mean(vib, axis=0), stuck


def test_damper_stays_stuck(modulated_run):
    *_, stuck = modulated_run
    assert stuck, "the oracle needs both faces stuck throughout the window"


def test_evaluation_amplitude_matches_frequency_domain(modulated_run):
    model, fr, _, _ = modulated_run
    exact = AMP * _frequency_domain(model, FREQS)
    # each blade's half peak-to-peak, within 1 %
    np.testing.assert_allclose(fr.tip_amplitude_lr, exact, rtol=1e-2)
    np.testing.assert_allclose(fr.tip_amplitude, exact.max(1), rtol=1e-2)
    # the load-driven motion is large: a metric blind to it would fail by far more than 1 %
    assert exact.max() > 0.1e-3


#: documented estimator error of the reward's vibration term on harmonic motion (see
#: ``SemiActiveDamperEnv``, Rewards): relative error of the implied rms amplitude
REWARD_TOLERANCE = 0.01


def test_reward_sees_the_load_driven_motion(modulated_run):
    model, _, vib, _ = modulated_run
    exact = AMP * _frequency_domain(model, FREQS)
    # vibration = -(A_L^2 + A_R^2) / 2 / TIP_REF^2 with A the tip amplitude in steady harmonic motion
    implied = np.sqrt(-vib * 2.0 * TIP_REF**2 / 2.0)
    expected = np.sqrt((exact**2).sum(1) / 2.0)
    np.testing.assert_allclose(implied, expected, rtol=REWARD_TOLERANCE)


def test_reward_running_mean_error_closed_form():
    """The running mean's bias on a pure harmonic, from the discrete filter's transfer
    function, is below the documented tolerance over the whole band."""
    h = 5e-4
    a = -math.expm1(-h / TIP_MEAN_TIME)
    for f in (22.0, 25.0, 29.0):
        z = np.exp(1j * 2 * math.pi * f * h)
        hp = (1 - a) * (1 - 1 / z) / (1 - (1 - a) / z)  # x - mean, per x
        # mean over a cycle of (|hp| cos)^2 + sin^2 against 1: the amplitude bias
        bias = math.sqrt((abs(hp) ** 2 + 1) / 2) - 1
        assert abs(bias) < REWARD_TOLERANCE / 10
