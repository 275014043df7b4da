"""Gymnasium env: semi-active (or passive) underplatform damper on a blade pair, one decision per 1 ms."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..physics.model import DamperModel
from .actions import scalar_action
from .config import (  # noqa: F401  (moved to config; re-exported for existing imports)
    DISSIPATIVE_SUBSTEP,
    FREQ_BOUND,
    MAX_ELEMENTS,
    MAX_STATIC_DEFLECTION,
    MAX_WARMUP_SUBSTEPS,
    MIN_CONTROL_PERIOD,
    OBS_BOUND,
    OMEGA_REF,
    PLATFORM_REF,
    RESONANCE_MARGIN,
    SUBSTEP,
    TIP_MEAN_TIME,
    TIP_REF,
    EnvConfig,
    _reset_options,
    check_bool,
    draw_context,
    draw_frequency,
    frequency_range,
    load_range,
    make_config,
    max_excitation_amplitude,
    resonance_window,
)
from .render import RenderMixin
from .sim import DamperSim, obs_space, split_infos  # noqa: F401  (DamperSim moved to sim; re-exported)

__all__ = ["SemiActiveDamperEnv", "EnvConfig", "make_config", "TIP_REF", "PLATFORM_REF"]


class SemiActiveDamperEnv(RenderMixin, gym.Env):
    """Two turbine blades with a cottage-roof underplatform friction damper whose radial
    (normal) load is set by a fast actuator.

    ## Description
    Two identical cantilever Timoshenko blades (1.2 m, six elements each) are excited by
    an engine-order aerodynamic load near their first bending resonance, the right blade
    lagging the left by the inter-blade phase angle. A wedge ("cottage-roof") damper of
    mass ``damper_mass`` sits under their platforms at 0.2 m from the root, pressed
    outward by centrifugal force; each face is a unilateral contact with a Jenkins
    (spring + Coulomb slider) friction law. In ``"semi-active"`` mode a piezoelectric
    actuator sets the total radial load on the damper each control period; in
    ``"passive"`` mode the damper is loaded by its own centrifugal force only. The goal
    is to keep the blades' vibration (which drives high-cycle fatigue) low across the
    excitation band. Physics and units: ``damper_env.physics``.

    ## Action Space
    ``Box(-1, 1, (1,), float32)``: the commanded total radial load on the damper,
    ``P_cmd = (a + 1) / 2 * max_load`` N, with ``max_load`` = 23.7 kN (1.2 x the
    centrifugal load of a 0.5 kg damper at 3000 rpm), so ``a = -1`` releases the damper
    and a constant action reproduces any passive design of 0.1-0.5 kg
    (``a = 2 (m Omega^2 R - m g cos(gravity_angle)) / max_load - 1``, i.e.
    ``env.unwrapped.sim.action_for_total_load(load)``). The achieved load follows the command through
    a first-order lag of 0.3 ms (about 530 Hz bandwidth). In ``"passive"`` mode the action
    is accepted and ignored. An action is a real number (Python or numpy int/float) or a
    real int/float array with one element of any shape ((1,), (1, 1), 0-d); finite actions
    outside [-1, 1] are clipped, as the actuator saturates. A wrong size, NaN or inf raises
    ``ValueError``; strings (even ``"5"``), bools, complex numbers, dicts and other objects
    raise ``TypeError`` (a bool is not a load command).

    ``actuation="dissipative"`` takes the same action, but the achieved actuator load P
    (the load beyond the damper's own centrifugal load, outward positive) never does
    positive work on the system: P v_r <= 0 with v_r the wedge's radial velocity. The core
    enforces it within every piece of a substep (``damper_env.physics.core.advance``,
    ``dissipative``): a piece is taken with the largest admissible fraction of the command,
    and a load of the wrong sign for v_r is released to 0, so ``info["actuator_work"]``
    never increases (it is the energy the device absorbs). Hardware: a controllable brake
    in the load path between disc and wedge (a friction or magnetorheological brake on a
    radial rod) whose clamping sets the largest load it can hold and which can only resist
    the wedge's radial motion, never drive it (a piezo stack behind a one-way clutch
    qualifies only as a clamp that never extends while the clutch holds). Limits: the
    device cannot raise the load faster than the wedge's own inward motion allows (the
    contacts are stiff, so any load rise pushes the wedge outward and is clipped), it has
    to drop the load at every reversal of v_r, and here its holding force is emulated by
    the lagged load, piece by piece, which converges only for pieces well below the lag, so this mode
    runs the core at ``DISSIPATIVE_SUBSTEP`` = 0.125 ms (4x finer, about 15x slower; see ``advance``);
    ``feedforward`` needs ``"semi-active"``.

    With ``feedforward={"mean": N0, "amplitude": A, "phase": phi}`` (N, N, rad) the action
    is a correction to a load schedule locked to the engine-order phase theta (obs 5-6):
    ``P_cmd = N0 + A cos(theta + phi) + a max_load / 2``, saturated to [0, max_load]. With
    ``a = 0`` this is the synchronous-modulation law of ``agents.controllers``; a learner
    then starts from that law and learns a residual (feedforward plus feedback).

    ## Observation Space
    ``Box(low, high, (8,), float32)`` (14 with ``privileged=True``), bounds +-1e4 on the
    vibration signals, +-1 on the load and phase, +-50 on the frequency; signals a rig can
    measure:

    | idx | signal | units / scaling |
    |-----|--------|-----------------|
    | 0 | platform relative displacement w_L - w_R (about its static value) | m / 1e-4 |
    | 1 | platform relative velocity | (m/s) / (1e-4 * 2 pi 25) |
    | 2 | left blade tip displacement about its static position under the current load (tip timing) | m / 2e-3 |
    | 3 | right blade tip displacement about its static position | m / 2e-3 |
    | 4 | achieved total radial load on the damper | 2 P / P_max - 1 (see below) |
    | 5 | sin of the excitation phase (once-per-rev signal times engine order) | - |
    | 6 | cos of the excitation phase | - |
    | 7 | excitation frequency (engine order times the tacho's rotor speed) | band mapped to [-1, 1] |

    ``P_max = max(max_load, passive load m Omega^2 R - m g cos(gravity_angle))``, the
    largest load the config can produce (``load_range``): ``max_load`` for the default
    scenario and any damper up to 0.6 kg, the passive load of a heavier one (so obs 4 stays
    in [-1, 1] for every accepted ``damper_mass``).

    Privileged extras (simulator internals): normal forces L/R / P_max, friction
    forces L/R / (mu P_max), face statuses L/R / 3 (0 open, 1 stick, 2-3 slip).

    ## Rewards
    ``reward = vibration + effort`` with ``vibration = -(A_L^2 + A_R^2) / 2 / (2 mm)^2``,
    where ``A^2 = x^2 + (xdot / omega)^2`` is the squared instantaneous amplitude of a
    blade tip's vibration at the excitation frequency omega, averaged over the substeps
    of the control period. ``x`` is the *absolute* tip displacement about its running
    mean, an exponential moving average with time constant ``TIP_MEAN_TIME`` = 0.2 s
    (about 5 cycles; it starts at the static tip position and runs through the warm-up),
    so the reward sees the whole alternating motion, including the blades' response to
    a modulated load, and only the static offset of a steady load is removed.
    Estimator error on steady harmonic motion at omega: the running mean's phase lag
    makes the per-step value ripple twice per cycle by about +-1/(omega tau) (+-3.6 % at
    22 Hz), and its cycle mean has a bias of -1/(2 (omega tau)^2) in A^2 (below 0.1 %
    in the band); against the frequency-domain solution of the stuck, load-modulated
    system (``tests/envs/test_load_modulation_oracle.py``) the implied rms amplitude is
    within 0.3 % (documented tolerance 1 %). For motion at k times omega the velocity
    term weights it (1 + k^2)/2 times its mean square, so higher harmonics are penalised
    more, not less. After a step of the mean load, the static offset of the new load
    decays with 0.2 s. The passive optimum at resonance scores about -2 per step and off
    resonance well under -1. ``effort = -effort_weight * (a - a_prev)^2`` (default
    weight 0). Both terms are in ``info`` (``reward_vibration``, ``reward_effort``) and
    sum exactly to the reward.

    ## Info
    ``time`` (s), ``tip_displacement`` (absolute tips L/R, m: the measure of vibration;
    the evaluation's amplitude is half its peak-to-peak), ``tip_dynamic`` (tips about
    their static position under the *current achieved* load, m: the elastic response
    not explained by the load quasi-statically; it leaves out the load-driven motion,
    so it is an observation feature, never a vibration measure), ``normal_force`` and
    ``friction_force`` (faces L/R, N), ``radial_load`` (total, N), ``actuator_command``
    (total commanded, N), ``excitation_frequency`` (Hz), ``actuator_work`` (J since
    reset), ``mean_square_tip`` and ``tip_amplitude_sq`` (the reward's x^2 and A^2 over
    the step, m^2), ``energy`` {``input``, ``friction`` (L/R), ``material``,
    ``stored``} (J since reset), ``reward_vibration``, ``reward_effort``, ``context`` (the
    episode's context: every name of ``damper_env.envs.contexts.CONTEXT_NAMES`` as a float;
    the nominal values with ``contexts=None``).

    ## Starting State
    ``start="settled"`` (default): the damper rests in its static seat and the pair is run
    for ``warmup`` s (2 s) under the passive load of its own centrifugal force, so the
    episode starts in the passive steady response; ``start="rest"`` starts from the
    static rest state. The excitation frequency is drawn uniformly from
    ``frequency_band`` (22-29 Hz) at each reset unless fixed by ``excitation_frequency``
    or by ``reset(options={"excitation_frequency": f})``. With ``resonance_fraction`` p > 0
    a share p of the draws instead comes uniformly from ``resonance_window`` (the first
    pair resonance between its damper-removed and damper-stuck frequencies, +-0.5 Hz:
    22.75-24.25 Hz by default), where the band peak of every damper lies; the initial excitation phase is
    drawn uniformly in [0, 2 pi). ``options={"start": "rest"}`` overrides the start.

    ## Episode End
    No termination: the system has no failure state. Truncation after
    ``max_episode_steps`` = 2000 control periods (2 s, 47 cycles at 23.5 Hz). Measured with
    ``benchmarks/steady_state.py`` at resonance: from the settled start under a constant
    load every cycle is within 1 % of the steady amplitude from the first cycle on; after
    a step of the load to a 0.1 or 0.35 kg equivalent the response is within 1 % of its
    new steady amplitude after 1.2 s and 0.8 s (from rest: 1.1 s), so the last 0.8 s of an
    episode are steady. A diverging simulation raises ``damper_env.physics.DivergenceError``.

    ## Arguments
    ``gymnasium.make("damper_env/SemiActiveDamper-v0", **kwargs)`` with
    ``damper_mass`` (kg, default 0.2, in (0, 10]), ``excitation_frequency`` (Hz or None =
    drawn from the band; accepted (0, 200.5] Hz for the default band, ``frequency_range``:
    the band's centre +- 50 half-widths, so that obs 7 stays within +-50),
    ``excitation_amplitude`` (N/m, default 120, at most ``max_excitation_amplitude``: the
    load whose static tip deflection is 1/250 of the blade length, 2.6 kN/m by default;
    with the damper released at resonance the tip then reaches about 11 % of the blade
    length, and beyond it the linear beam model means nothing), ``actuation``
    (``"semi-active"``, ``"dissipative"`` (see Action Space) or ``"passive"``), ``n_elements`` (per blade, default 6; a multiple
    of 6 up to 60 so that the platform at 0.2 m sits on a node), ``control_period`` (s,
    default 1e-3, in [5e-5, 0.02], a multiple of the 0.5 ms substep or shorter than it),
    ``start`` (``"settled"``/``"rest"``), ``warmup`` (s, in [0, 60]), ``privileged`` (a
    Python or numpy bool; ``"False"`` and other non-bools raise ``TypeError``),
    ``effort_weight`` (>= 0), ``resonance_fraction`` (in [0, 1], default 0),
    ``feedforward`` (None or a dict, see Action Space), ``physics`` (dict of overrides, e.g.
    ``{"damper": {"friction_coefficient": 0.5}}``, ``"band": (lo, hi)`` with 0 < lo < hi,
    ``"material_loss"`` in [0, 0.01] s; the damper mass is set by ``damper_mass`` only),
    ``contexts`` (None, ``"envelope"`` or a dict ``{name: (low, high) or value}`` of
    ``excitation_amplitude`` N/m, ``friction_coefficient``, ``contact_stiffness`` N/m (both
    faces, normal and tangential) and ``rotor_speed`` rad/s (the centrifugal load only):
    drawn at every reset, log-uniform for the amplitude and the stiffness, uniform else;
    ``reset(options={"context": {...}})`` pins values for one episode, ``info["context"]``
    reports the episode's full context; see ``damper_env.envs.contexts`` for the envelope
    and the physical limits), ``observe_context`` (a bool: append the context, scaled, to the
    observation), ``reward_normalization`` (None or ``"excitation"``: the vibration term
    divided by (amplitude / nominal amplitude)^2, so that a response proportional to the
    excitation scores alike at every level),
    ``render_mode`` (``"rgb_array"`` or ``"human"``). Bad values raise ``ValueError``
    naming the argument, the value and what is allowed (``TypeError`` for a non-bool
    ``privileged``); unknown arguments raise ``TypeError``. Numbers given as strings are
    refused.

    With contexts, each new friction coefficient, contact stiffness or rotor speed builds
    its own step matrices at reset (cached by value, 64 per process; about 50 ms at 6
    elements, ``benchmarks/contexts_throughput.py``); the excitation amplitude is an input
    and builds nothing. The vector env then steps its sub-envs one context at a time.

    Construction builds the model's step matrices once per (scenario, substep) and
    process (16 contact combinations x 4 step levels, 144 matrix exponentials of
    8 n_elements + 11 rows), on one BLAS thread. Measured on the project's 2-core machine
    (shared, load 2-14): 0.1-0.2 s at 6 elements, 0.4-1.3 s at 12, 1-2.7 s at 18, 5 s at
    30, 17 s at 60. A ``control_period`` below the 0.5 ms substep builds for that period.

    ## Version History
    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 30}

    def __init__(self, render_mode: str | None = None, **kwargs: Any):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r} must be one of {self.metadata['render_modes']} or None")
        self.cfg = make_config(**kwargs)
        self.render_mode = render_mode
        self.sim = DamperSim(self.cfg, 1)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self.observation_space = obs_space(self.cfg.privileged, self.cfg.contexts if self.cfg.observe_context else None)
        self.frequency_band = self.cfg.frequency_band
        self._renderer = None

    @property
    def model(self) -> DamperModel:
        return self.sim.model

    def passive_action(self) -> np.ndarray:
        """The constant action that holds the damper's own (centrifugal minus gravity) load."""
        return np.array([self.sim.passive_action()], dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        freq, start = _reset_options(self.cfg, options, self.np_random)
        phase0 = float(self.np_random.uniform(0.0, 2 * np.pi))
        ctx = draw_context(self.cfg, options, self.np_random)
        if ctx is not None:
            self.sim.set_context(0, ctx)
        self.sim.reset_index(0, freq, phase0, start)
        return self._observe(self.sim.reset_infos(row=0))

    def step(self, action):
        a = min(1.0, max(-1.0, scalar_action(action)))
        sim = self.sim
        msq = sim.step(a)
        reward, vib, eff = sim.rewards(msq, a, row=0)
        sim.last_action[0] = a
        obs, info = self._observe(sim.infos(msq, 0, reward_vibration=vib, reward_effort=eff))
        return obs, reward, False, False, info

    def _observe(self, info: dict):
        """(observation, info) of the env now; draws a human frame."""
        obs = self.sim.observation(row=0)
        if self.render_mode == "human":
            self.render()
        return obs, info
