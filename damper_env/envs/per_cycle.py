"""Gymnasium env: one decision per excitation cycle, the load schedule's harmonics as the action."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..physics.params import check_real
from ..physics.stress import (  # root_stress*, STRESS_REF: moved to physics.stress; re-exported for existing imports
    STRESS_REF,
    root_stress,
    root_stress_coefficients,
)
from .actions import action_array
from .config import EnvConfig, _reset_options, check_bool, draw_context, make_config
from .cycle import cycle_weights  # moved to cycle; re-exported for existing imports
from .cycle_batch import CONTROL_PERIOD, LEVEL_CEILING, LEVEL_FLOOR, LEVEL_TIP_BOUND, CycleBatch  # noqa: F401
from .render import RenderMixin

__all__ = [
    "SemiActiveDamperCycleEnv",
    "root_stress_coefficients",
    "root_stress",
    "STRESS_REF",
    "cycle_weights",
    "CONTROL_PERIOD",
    "HARMONICS_ALLOWED",
    "REWARD_BLADES",
]

#: accepted values of ``harmonics`` (number of load harmonics the action sets)
HARMONICS_ALLOWED = (1, 2, 3)
#: accepted values of ``reward_blades``: how the two blades' mean squares enter the reward
REWARD_BLADES = ("sum", "max")
#: lowest accepted excitation frequency, Hz: a decision spans at most 1000 control periods (1 s)
MIN_FREQUENCY = 1.0

def check_reward_blades(value) -> str:
    """``reward_blades`` checked: one of ``REWARD_BLADES``."""
    if not isinstance(value, str) or value not in REWARD_BLADES:
        raise ValueError(f"reward_blades={value!r} must be one of {list(REWARD_BLADES)}")
    return value


def _allowed_values(name: str, value, allowed) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value not in allowed:
        raise ValueError(f"{name}={value!r} must be an int, one of {list(allowed)}")
    return int(value)


class SemiActiveDamperCycleEnv(RenderMixin, gym.Env):
    """The blade pair of ``SemiActiveDamper-v0`` with one decision per excitation cycle:
    each action sets the mean and the first harmonics of the damper's radial load over the
    next cycle, locked to the engine-order phase.

    ## Description
    The physics is that of ``damper_env/SemiActiveDamper-v0`` (two Timoshenko blades
    coupled by an underplatform wedge damper; see ``SemiActiveDamperEnv``), run by the same
    ``DamperSim`` with a 1 ms control period. This env puts a higher-harmonic-control
    loop around it, as in helicopter HHC: once per excitation cycle the agent chooses a
    load schedule in the engine-order phase theta (obs 5-6 of the 1 ms sim),

        P(theta) = P0 + sum_{k=1..H} (c_k cos k theta + s_k sin k theta),  clipped to [0, max_load],

    which the inner loop commands every 1 ms (sampled at the start of each 1 ms period,
    as the 1 ms env's controllers are) for one cycle. The agent then sees per-cycle
    harmonic features of the response in the same frame. An episode is about 48
    decisions instead of 2000, and a discount of 0.9-0.95 per decision spans the 1 s
    (about 23 cycles) the response takes to settle after a change of the load law.

    **Cycle boundaries.** The reset sets the excitation phase so that theta = 0 at the
    episode's t = 0. Decision j then covers theta in [2 pi j, 2 pi (j + 1)): it runs the
    1 ms steps from the first sample at or past theta = 2 pi j to the first sample at or
    past 2 pi (j + 1), i.e. ``ceil((j + 1) / (f * 1 ms)) - ceil(j / (f * 1 ms))`` steps
    (43 or 44 at 23 Hz), so every decision ends within one 1 ms step of phase after the
    wrap (at most 2 pi f * 1 ms, 0.14 rad at 23 Hz) and the boundaries never drift.

    ## Action Space
    ``Box(-1, 1, (1 + 2 H,), float32)``, H = ``harmonics`` (default 2, so 5):
    ``(a0, a_c1, a_s1, ..., a_cH, a_sH)`` with ``P0 = (a0 + 1) / 2 * max_load`` and
    ``c_k = a_ck * max_load / 2``, ``s_k = a_sk * max_load / 2`` (``max_load`` is the
    scenario's actuator range, ``sim.max_load``: 23.7 kN by default). Each 1 ms the inner
    loop sends the 1 ms sim the action ``2 P(theta) / max_load - 1`` (its
    ``command_from_action`` convention). With zero harmonics, ``a0 =
    sim.action_for_total_load(L)`` holds the constant load L; the synchronous law
    N0 + A cos(theta + phi) of ``agents.controllers.SynchronousModulation`` is
    ``c1 = A cos(phi), s1 = -A sin(phi)``. Finite actions outside [-1, 1] are clipped; NaN
    or inf raise ``ValueError``. With ``actuation="passive"`` the action is accepted and
    ignored (the damper carries its own centrifugal load).

    With ``feedforward`` (a table of load schedules by frequency, or ``"lookup"``: the
    nominal point's ``optimal_periodic_schedule`` table at 30 frequencies, which the
    ``optimal_schedule_table`` row plays) the action is a residual: each decision plays
    ``clip(table action at the nearest table frequency + action, -1, 1)``, so the zero
    action plays the table (``damper_env.envs.feedforward``). ``residual_scale`` s in (0, 1]
    bounds the residual: each decision plays ``clip(table action + s clip(action, -1, 1), -1, 1)``
    (s = 1, the default, is the plain sum). With ``residual_gain=True`` and a table that scales its
    loads by a gain g (``"identify_lookup"``, ``"identify_lookup_mu_k"``, ``"adaptive_lookup"``) the residual is g s action, so
    its loads scale with the level as the table's do (default False). The observation's previous
    action is the one played.

    ## Observation Space
    ``Box(low, high, (17,), float32)`` for H = 2 (``13 + 2 H`` in general). All harmonic
    features are over the last cycle [t_j, t_j+1] (theta from 2 pi j to 2 pi (j + 1)),
    from the 1 ms samples with the trapezoidal rule cut at the exact wrap times
    (``cycle_weights``): for a signal x with cycle mean m,
    ``a_h = 2/T int (x - m) cos(h theta) dt`` and ``b_h = 2/T int (x - m) sin(h theta) dt``,
    so x = m + a_1 cos theta + b_1 sin theta + ... . The first observation (after reset)
    is that of one cycle run under the passive load.

    | idx | feature | units / scaling | bounds |
    |-----|---------|-----------------|--------|
    | 0-1 | left tip (absolute), 1x cos, sin | m / TIP_REF (2 mm) | +-4e4 |
    | 2-3 | right tip (absolute), 1x cos, sin | m / TIP_REF | +-4e4 |
    | 4-5 | left tip, 2x cos, sin | m / TIP_REF | +-4e4 |
    | 6-7 | right tip, 2x cos, sin | m / TIP_REF | +-4e4 |
    | 8-9 | platform relative displacement w_L - w_R (obs 0 of the 1 ms env), 1x cos, sin | m / PLATFORM_REF (1e-4 m) | +-4e4 |
    | 10 | cycle mean of the achieved total radial load (obs 4 of the 1 ms env) | 2 P / P_max - 1 | [-1, 1] |
    | 11 to 11 + 2H (11-15) | previous action (the reset's: the passive load's ``a0``, zero harmonics) | as the action | [-1, 1] |
    | 12 + 2H (16) | excitation frequency (obs 7 of the 1 ms env) | band mapped to [-1, 1] | as obs 7 |
    | next, with ``level_normalized`` | log(level / TIP_REF), the level below | - | [log 5e-4, log 1e4] |
    | last 4, with ``observe_context`` | the context (``info["context"]``), each mapped from its range to [-1, 1] | - | its physical limits, mapped alike |

    With ``level_normalized=True`` the features 0-9 are divided by the response level g =
    L / TIP_REF, L = sqrt(2 max(ms_L, ms_R)) the larger tip's amplitude over the cycle (so
    the tip features are within +-2, by Cauchy-Schwarz; bound +-4), and the next decision's
    loads (its P0 and every harmonic) are multiplied by g before clipping to [0, max_load]
    (the reset's cycle plays the passive load as it is, g = 1). By the degree-1 homogeneity of
    zero-gap contacts on a linear structure, scaling the excitation and every load by lam
    scales the response by lam, so a policy on these units sees the same episode at every
    excitation level (tested to 1e-5, ``tests/envs/test_contexts.py``): it need not find the
    level to scale its loads. That holds while no load reaches max_load, which does not scale:
    a schedule clipped at one level and not at the other plays another waveform
    (``benchmarks/lookup_contexts.py``). A constant action is then a homogeneous feedback law (load in
    proportion to the last cycle's amplitude), not a constant load.

    The bounds hold provably: the weights are non-negative and sum to T, so
    ``|a_h| <= 2 max |x - m| <= 4 max |x|``, and a cycle in which a scaled tip or platform
    sample exceeds ``OBS_BOUND`` (1e4) raises ``damper_env.physics.DivergenceError``; the
    load and frequency are cycle means and copies of 1 ms observations within their declared
    bounds (clipped against float32 rounding).

    ## Rewards
    ``reward = vibration + effort``, ``vibration = -(ms_L + ms_R) / TIP_REF^2`` with
    ``ms = 1/T int (x - m)^2 dt`` over the cycle, x the *absolute* tip displacement of each
    blade sampled every 1 ms (trapezoidal rule as above) and m its cycle mean. In steady
    harmonic motion of amplitudes X_L, X_R this is ``-(X_L^2 + X_R^2) / (2 TIP_REF^2)``,
    the scale of the 1 ms env's per-step reward (-2 or so for the passive optimum at
    resonance); higher harmonics count with their mean square. Against the frequency-domain solution
    of the stuck, load-modulated pair (``tests/envs/test_per_cycle.py``) the steady reward
    is within 1e-5 and the 1x features within 3e-5 of the amplitude.
    ``effort = -effort_weight * sum_i (a_i - a_prev_i)^2`` (default weight 0). With
    ``stress_weight`` w_s > 0 a third term counts the root bending stress the same way,
    ``stress = -w_s (mss_L + mss_R) / STRESS_REF^2``, mss the mean square of each blade's
    root stress (``root_stress``) about its cycle mean and ``STRESS_REF`` = 20 MPa (about
    the root stress of a 2 mm tip amplitude in the first bending pair), so w_s = 1 weighs
    the root as much as the tips. The terms are in ``info`` (``reward_vibration``,
    ``reward_effort``, ``reward_stress``). With ``reward_blades="max"`` the tip and stress
    terms count the larger blade twice, ``-2 max(ms_L, ms_R) / TIP_REF^2`` (the same for the
    stress): the same reward for a symmetric response, but no credit for quieting one blade
    while the other stays large. The evaluation's band peak takes the larger blade; the
    default ``"sum"`` does not.

    ## Starting State
    As the 1 ms env: the damper seated and the pair run for ``warmup`` s (2 s) under the
    passive load (``start="settled"``), or the static rest state (``start="rest"``);
    then one cycle under the passive load fills the first observation, so the first
    decision starts at t = T. The excitation frequency is drawn as in the 1 ms env (same
    RNG stream: ``reset(seed=s)`` draws the same frequency there and here), or set by
    ``excitation_frequency`` or ``reset(options={"excitation_frequency": f})``. The
    excitation phase is not drawn but set so that theta = 0 at t = 0 (the 1 ms env's phase
    draw is still made and discarded, to keep the RNG streams alike).

    ## Episode End
    No termination. Truncation after ``max_episode_steps`` = 48 decisions (about 2 s:
    2.0 s at 23.5 Hz, 1.7 s at 29 Hz), as the 1 ms env's 2000 steps. Measured at 23.5 and
    24 Hz from the settled passive start, after a step of the load law (constant loads of
    the 0.1 and 0.35 kg dampers, the damper released, a 1x modulation of 30 % / 20 % of the
    passive load): the per-cycle reward is within 1 % of its new steady value after 14-35
    cycles (44 for the released damper, lightly damped at resonance). So an episode shows
    the settled effect of a law change in most cases, and a discount of 0.9-0.95 per
    decision (horizon 10-20 cycles) covers most of the transient. A diverging simulation
    raises ``damper_env.physics.DivergenceError``.

    ## Info
    End of step, as the 1 ms env: ``time`` (s), ``tip_displacement`` (absolute L/R, m),
    ``tip_dynamic``, ``normal_force``, ``friction_force`` (N, faces L/R), ``radial_load``
    (total, N), ``actuator_command`` (N), ``excitation_frequency`` (Hz), ``actuator_work``
    (J since reset), ``energy`` {``input``, ``friction`` (L/R), ``material``, ``stored``}
    (J since reset), ``reward_vibration``, ``reward_effort``, ``reward_stress``. Over the step, one row per
    1 ms sample (the ends of the n control periods of the step): ``tip_history`` (n, 2) m
    (absolute; its last row is ``tip_displacement``), ``time_history`` (n,) s,
    ``root_stress_history`` (n, 2) Pa (``root_stress``), ``radial_load_history`` (n,) N
    (achieved total), ``load_command_history`` (n,) N (commanded total),
    ``friction_force_history`` (n, 2) N. Also ``cycle_steps`` (n), ``cycle`` (index of
    the decision since reset, the reset's cycle being 0), ``mean_square_tip`` (ms_L,
    ms_R, m^2) and ``mean_square_root_stress`` (mss_L, mss_R, Pa^2).

    ## Arguments
    ``gymnasium.make("damper_env/SemiActiveDamperCycle-v0", **kwargs)`` with the 1 ms
    env's ``damper_mass`` (kg, default 0.2), ``excitation_frequency`` (Hz or None; at least
    1 Hz here: a decision spans at most 1000 control periods), ``excitation_amplitude``
    (N/m), ``actuation`` (``"semi-active"``, ``"dissipative"``: the load schedule is played
    through the strictly dissipative actuator, at the 1 ms env's 0.125 ms substep, or
    ``"passive"``), ``n_elements``, ``start``,
    ``warmup`` (s), ``resonance_fraction``, ``physics`` (dict of overrides), and its own
    ``harmonics`` (1, 2 or 3; default 2), ``effort_weight`` (>= 0, default 0),
    ``stress_weight`` (>= 0, default 0), ``level_normalized`` (a bool, default False; see
    Observation Space), ``feedforward`` (None, ``"lookup"`` or a dict {frequency Hz:
    {"mean": N, "cos": [N, ...], "sin": [N, ...]}}; see Action Space), ``residual_scale`` (in
    (0, 1], default 1; only with a ``feedforward`` table), ``residual_gain`` (a bool, default
    False; only with a table that scales its loads), the 1 ms env's
    ``contexts``, ``observe_context``, ``reward_blades`` (``"sum"`` or ``"max"``, see
    Rewards) and
    ``reward_normalization`` (with ``"excitation"`` the vibration and stress terms are
    divided by (amplitude / nominal amplitude)^2),
    ``render_mode`` (``"rgb_array"``, ``"human"`` or None: one frame per decision, the
    state at its end). The control period is fixed at 1 ms. Bad values raise
    ``ValueError`` naming the argument, the value and what is allowed; unknown arguments
    raise ``TypeError``.

    ## Version History
    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 24}

    def __init__(
        self,
        damper_mass: float = 0.2,
        excitation_frequency: float | None = None,
        excitation_amplitude: float | None = None,
        actuation: str = "semi-active",
        n_elements: int = 6,
        start: str = "settled",
        warmup: float = 2.0,
        resonance_fraction: float = 0.0,
        physics: dict | None = None,
        contexts=None,
        observe_context: bool = False,
        reward_normalization: str | None = None,
        harmonics: int = 2,
        effort_weight: float = 0.0,
        stress_weight: float = 0.0,
        level_normalized: bool = False,
        feedforward=None,
        reward_blades: str = "sum",
        residual_scale: float = 1.0,
        residual_gain: bool = False,
        render_mode: str | None = None,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r} must be one of {self.metadata['render_modes']} or None")
        self.harmonics = _allowed_values("harmonics", harmonics, HARMONICS_ALLOWED)
        self.effort_weight = check_real("effort_weight", effort_weight, 0.0, None, low_open=False)
        self.stress_weight = check_real("stress_weight", stress_weight, 0.0, None, low_open=False)
        self.level_normalized = check_bool("level_normalized", level_normalized)
        self.reward_blades = check_reward_blades(reward_blades)
        self.cfg: EnvConfig = make_config(
            damper_mass=damper_mass, excitation_frequency=excitation_frequency,
            excitation_amplitude=excitation_amplitude, actuation=actuation, n_elements=n_elements,
            control_period=CONTROL_PERIOD, start=start, warmup=warmup, resonance_fraction=resonance_fraction,
            physics=physics, contexts=contexts, observe_context=observe_context,
            reward_normalization=reward_normalization,
        )
        if excitation_frequency is not None:
            check_real("excitation_frequency", excitation_frequency, MIN_FREQUENCY, None, low_open=False)
        self.render_mode = render_mode
        self.batch = CycleBatch(self.cfg, 1, self.harmonics, self.effort_weight, self.stress_weight,
                                self.level_normalized, feedforward, self.reward_blades, residual_scale, residual_gain)
        self.sim = self.batch.sim
        self.frequency_band = self.cfg.frequency_band
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.batch.n_agent,), dtype=np.float32)
        self.observation_space = self.batch.space
        self._i_load, self._i_freq = self.batch.i_load, self.batch.i_freq
        self._renderer = None

    @property
    def model(self):
        return self.sim.model

    @property
    def max_load(self) -> float:
        return float(self.sim.max_load)

    def passive_action(self) -> np.ndarray:
        """The action that holds the passive (centrifugal minus gravity) load, zero harmonics."""
        return self.batch.passive_action(0)

    def action_for_schedule(self, mean: float, cos=(), sin=()) -> np.ndarray:
        """The action whose schedule is ``mean + sum_k cos[k-1] cos k theta + sin[k-1] sin k theta`` (N)."""
        return self.batch.action_for_schedule(mean, cos, sin)

    # ------------------------------------------------------------------------ reset
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        cfg = self.cfg
        freq, start = _reset_options(cfg, options, self.np_random)
        freq = check_real("excitation_frequency", freq, MIN_FREQUENCY, None, low_open=False)
        self.np_random.uniform(0.0, 2 * np.pi)  # the 1 ms env's phase draw, unused here
        ctx = draw_context(cfg, options, self.np_random)
        b = self.batch
        b.begin(0, freq, start, ctx)
        # one cycle under the passive load: the first observation's features
        b.play(b.prev[:1], _ROW0)
        b.vibration[0] = b.effort[0] = b.stress[0] = 0.0
        return self._observe()

    # ------------------------------------------------------------------------- step
    def step(self, action):
        n = self.action_space.shape[0]
        a = action_array(action, n, ((n,), (1, n)),
                         f"a finite real int/float array of {n} elements, shape ({n},) or (1, {n}); clipped to [-1, 1]")
        b = self.batch
        b.play(b.agent_actions(a[None], _ROW0), _ROW0)
        obs, info = self._observe()
        return obs, float(b.vibration[0] + b.effort[0] + b.stress[0]), False, False, info

    def _observe(self):
        """(observation, info) at the end of the cycle just run; draws a human frame."""
        info = self.batch.info(0)
        if self.render_mode == "human":
            self.render()
        return self.batch.obs[0].copy(), info


#: the batch row of the single env
_ROW0 = np.zeros(1, dtype=np.int64)
