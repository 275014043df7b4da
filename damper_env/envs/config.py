"""The env's configuration: constants, argument checks, ``EnvConfig`` and the reset options.

Shared by the 1 ms env (``semi_active``), its vector env (``vector``) and the per-cycle env
(``per_cycle``). No simulation here (that is ``sim``).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..physics.model import pair_frequencies
from ..physics.params import BrakeParams, ScenarioParams, check_real
from ..physics.scenario import (
    FREQ_BOUND,
    MAX_STATIC_DEFLECTION,  # noqa: F401  (re-exported: semi_active and tests import it from here)
    apply_overrides,
    frequency_range,
    max_excitation_amplitude,
    passive_load,
    replace_group,
)
from .contexts import ContextSpec, check_context, make_contexts

__all__ = [
    "EnvConfig",
    "make_config",
    "check_bool",
    "frequency_range",
    "load_range",
    "passive_load",
    "max_excitation_amplitude",
    "resonance_window",
    "draw_frequency",
    "RESET_OPTIONS",
    "TIP_REF",
    "PLATFORM_REF",
    "OMEGA_REF",
    "OBS_BOUND",
    "FREQ_BOUND",
    "SUBSTEP",
    "DISSIPATIVE_SUBSTEP",
    "TIP_MEAN_TIME",
]

# --------------------------------------------------------------------- scales and bounds
#: reference tip amplitude for the reward and observation scaling, m
TIP_REF = 2.0e-3
#: reference platform relative displacement for the observation scaling, m
PLATFORM_REF = 1.0e-4
#: reference angular frequency for velocity scaling, rad/s (25 Hz)
OMEGA_REF = 2.0 * math.pi * 25.0
#: bound of the scaled vibration signals; a state beyond it is reported as a divergence
OBS_BOUND = 1.0e4

# --------------------------------------------------------------------- the core's substeps
#: default substep of the physics core, s
SUBSTEP = 5.0e-4
#: substep of the core in ``actuation="dissipative"``, s. The clipped load runs through the
#: 0.3 ms actuator lag piece by piece, so its dynamics depend on the substep until a piece is
#: well below the lag, and converge there (``benchmarks/dissipative_convergence.py``, tuned
#: synchronous law at 23.5 Hz, 1 ms control: tip 3.591 mm at a 0.5 ms substep, 3.512 /
#: 3.520 / 3.516 / 3.515 mm at 0.25 / 0.125 / 0.0625 / 0.03125 ms; friction 175 mJ per cycle
#: at 0.5 ms, 285-289 mJ below). This mode runs at 0.125 ms, 4x the force actuator's substeps
#: (which are converged at 0.5 ms: 2.396-2.397 mm over the same substeps); with its clipping
#: search the mode is about 15x slower.
DISSIPATIVE_SUBSTEP = 1.25e-4
#: time constant of the running mean of each tip that the reward's vibration measure is
#: taken about, s (see ``SemiActiveDamperEnv``, Rewards)
TIP_MEAN_TIME = 0.2

# --------------------------------------------------------------------- argument ranges
#: largest element count per blade (build time: see SemiActiveDamperEnv, Arguments)
MAX_ELEMENTS = 60
#: shortest control period, s: 20 kHz, 10 x finer than the substep and 6 x finer than the
#: actuator's 0.3 ms lag, beyond which a shorter period changes nothing a controller can use
MIN_CONTROL_PERIOD = 5.0e-5
#: most substeps a reset's warm-up may take (60 s at the shortest control period)
MAX_WARMUP_SUBSTEPS = 1_200_000
#: half-width added on each side of the first-pair resonance interval, Hz
RESONANCE_MARGIN = 0.5
#: accepted values of ``actuation`` and ``start``
ACTUATIONS = ("semi-active", "dissipative", "passive", "brake")
STARTS = ("settled", "rest")
#: accepted values of ``reward_normalization``: None, or "excitation": the vibration (and
#: stress) terms divided by (excitation_amplitude / the scenario's amplitude)^2, so that a
#: response proportional to the excitation level scores alike at every level (contexts)
REWARD_NORMALIZATIONS = (None, "excitation")
#: the keys ``reset(options=...)`` accepts
RESET_OPTIONS = ("excitation_frequency", "start", "context")

# the physics overrides and the accepted amplitude and frequency ranges are shared with the
# harmonic-balance solver: damper_env.physics.scenario (re-exported here)
_apply_overrides = apply_overrides


@dataclasses.dataclass(frozen=True)
class EnvConfig:
    """Validated, immutable configuration shared by the single and the vector env."""

    scenario: ScenarioParams
    actuation: str
    excitation_frequency: float | None
    control_period: float
    substeps: int
    start: str
    warmup: float
    privileged: bool
    effort_weight: float
    resonance_fraction: float = 0.0
    resonance_window: tuple[float, float] | None = None
    feedforward: tuple[float, float, float] | None = None  # (mean N, amplitude N, phase rad)
    substep: float = SUBSTEP  # s, the core's step: control_period / substeps
    contexts: ContextSpec | None = None  # ``contexts``: what reset draws (damper_env.envs.contexts)
    observe_context: bool = False  # the observation appends the scaled context
    reward_normalization: str | None = None  # "excitation": tip terms in units of the nominal level

    @property
    def frequency_band(self) -> tuple[float, float]:
        return self.scenario.band


def check_bool(name: str, value) -> bool:
    """Return ``value`` as a bool if it is a Python or numpy bool; else raise ``TypeError``.

    Strings such as ``"False"`` are refused: ``bool("False")`` is True.
    """
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise TypeError(f"{name}={value!r} must be a bool (True or False), got {type(value).__name__}")



def load_range(sc: ScenarioParams) -> tuple[float, float]:
    """Range (N) of the total radial load on the damper that the config can produce.

    The actuator commands a total load in [0, max_load]; the achieved load follows through a
    first-order lag from the passive load m Omega^2 R - m g cos(gravity_angle) at reset, so it
    stays in [min(0, passive), max(max_load, passive)] (``make_config`` requires passive > 0,
    so the low end is 0). A damper heavier than max_load / (Omega^2 R) (0.6 kg by default)
    has a passive load above max_load. obs[4] maps this range to [-1, 1] (for the default
    scenario and any damper up to 0.6 kg: 2 P / max_load - 1).
    """
    passive = passive_load(sc)
    return min(0.0, passive), max(sc.actuator.max_load, passive)




def make_config(
    damper_mass: float = 0.2,
    excitation_frequency: float | None = None,
    excitation_amplitude: float | None = None,
    actuation: str = "semi-active",
    n_elements: int = 6,
    control_period: float = 1.0e-3,
    start: str = "settled",
    warmup: float = 2.0,
    privileged: bool = False,
    effort_weight: float = 0.0,
    resonance_fraction: float = 0.0,
    feedforward: dict | None = None,
    physics: dict | None = None,
    contexts=None,
    observe_context: bool = False,
    reward_normalization: str | None = None,
) -> EnvConfig:
    """Validate the env arguments (see ``SemiActiveDamperEnv``) and build the config."""
    if not isinstance(actuation, str) or actuation not in ACTUATIONS:
        raise ValueError(f"actuation={actuation!r} must be 'semi-active', 'dissipative', 'passive' or 'brake'")
    if not isinstance(start, str) or start not in STARTS:
        raise ValueError(f"start={start!r} must be 'settled' or 'rest'")
    privileged = check_bool("privileged", privileged)
    physics, brake = _brake_overrides(physics, actuation)
    sc = _apply_overrides(ScenarioParams(), physics)
    if brake is not None:
        sc = dataclasses.replace(sc, brake=brake)
    mass = check_real("damper_mass", damper_mass, 0.0, 10.0)
    step = sc.element_step() or MAX_ELEMENTS + 1
    allowed = list(range(step, MAX_ELEMENTS + 1, step))
    if (isinstance(n_elements, (bool, np.bool_)) or not isinstance(n_elements, (int, np.integer))
            or n_elements not in allowed):
        raise ValueError(
            f"n_elements={n_elements!r} must be a multiple of {step} up to {MAX_ELEMENTS}, one of {allowed}: "
            f"the platform at {sc.damper.platform_position:g} m of the {sc.beam.length:g} m blade must sit "
            "on a mesh node"
        )
    exc = sc.excitation
    if excitation_amplitude is not None:
        if "amplitude" in ((physics or {}).get("excitation") or {}):
            raise ValueError(
                f"excitation_amplitude={excitation_amplitude!r} and physics['excitation']['amplitude'] are "
                "both given; give one"
            )
        exc = dataclasses.replace(exc, amplitude=check_real(
            "excitation_amplitude", excitation_amplitude, 0.0, max_excitation_amplitude(sc), low_open=False))
    sc = dataclasses.replace(
        sc,
        damper=dataclasses.replace(sc.damper, mass=mass),
        excitation=exc,
        n_elements=int(n_elements),
    )
    p_rest = passive_load(sc)
    if not p_rest > 0.0:
        raise ValueError(
            f"the passive radial load m Omega^2 R - m g cos(gravity_angle) = {p_rest:.4g} N (rotor_speed="
            f"{sc.excitation.rotor_speed!r} rad/s, gravity_angle={sc.excitation.gravity_angle!r} rad) must be > 0: "
            "the damper must be pressed against the platforms at rest; raise physics['excitation']['rotor_speed']"
        )
    # also an amplitude given through physics={"excitation": {"amplitude": ...}}
    check_real("excitation_amplitude", sc.excitation.amplitude, 0.0, max_excitation_amplitude(sc), low_open=False)
    lo, hi = sc.band
    if excitation_frequency is not None:
        excitation_frequency = check_real("excitation_frequency", excitation_frequency, *frequency_range(sc.band))
    dt = check_real("control_period", control_period, MIN_CONTROL_PERIOD, 0.02, low_open=False)
    sub = dt / SUBSTEP
    n_sub = max(1, int(round(sub)))
    if abs(n_sub * SUBSTEP - dt) > 1e-12 * max(1.0, dt) and dt > SUBSTEP:
        raise ValueError(
            f"control_period={control_period!r} must be a multiple of the {SUBSTEP} s substep "
            f"(or shorter than it, down to {MIN_CONTROL_PERIOD} s)"
        )
    warm = check_real("warmup", warmup, 0.0, 60.0, low_open=False)
    sub_len = DISSIPATIVE_SUBSTEP if actuation == "dissipative" else SUBSTEP
    n_sub = max(1, int(round(dt / sub_len)))
    n_warm = warm / min(sub_len, dt)
    if n_warm > MAX_WARMUP_SUBSTEPS:  # cannot happen within the bounds above; a guard against a hang
        raise ValueError(
            f"warmup={warmup!r} s at control_period={control_period!r} s needs {n_warm:.3g} substeps; "
            f"allowed at most {MAX_WARMUP_SUBSTEPS}"
        )
    ew = check_real("effort_weight", effort_weight, 0.0, None, low_open=False)
    rf = check_real("resonance_fraction", resonance_fraction, 0.0, 1.0, low_open=False)
    window = resonance_window(sc) if rf > 0.0 else None
    ff = _check_feedforward(feedforward, sc.actuator.max_load, actuation)
    spec = make_contexts(contexts, sc)
    observe_context = check_bool("observe_context", observe_context)
    if observe_context and spec is None:
        raise ValueError("observe_context=True needs contexts (None gives no context to observe); e.g. "
                         "contexts='envelope'")
    if spec is not None:
        check_context(spec.base(), sc)
    if reward_normalization not in REWARD_NORMALIZATIONS:
        raise ValueError(f"reward_normalization={reward_normalization!r} must be one of {list(REWARD_NORMALIZATIONS)}")
    return EnvConfig(
        scenario=sc,
        actuation=actuation,
        excitation_frequency=excitation_frequency,
        control_period=dt,
        substeps=n_sub,
        start=start,
        warmup=warm,
        privileged=privileged,
        effort_weight=ew,
        resonance_fraction=rf,
        resonance_window=window,
        feedforward=ff,
        substep=dt / n_sub,
        contexts=spec,
        observe_context=observe_context,
        reward_normalization=reward_normalization,
    )


def _brake_overrides(physics, actuation: str):
    """(the other overrides, the brake's ``BrakeParams`` or None): ``actuation="brake"`` gives the
    scenario the brake, with ``physics={"brake": {...}}`` overriding its defaults; the brake's
    overrides need that actuation."""
    if not isinstance(physics, dict) or "brake" not in physics:
        return physics, (BrakeParams() if actuation == "brake" else None)
    rest = {k: v for k, v in physics.items() if k != "brake"}
    val = physics["brake"]
    if actuation != "brake":
        raise ValueError(f"physics['brake']={val!r} needs actuation='brake', got {actuation!r}")
    return rest, replace_group("brake", BrakeParams(), val)


def _check_feedforward(ff, max_load: float, actuation: str):
    """Validate ``feedforward={"mean": N, "amplitude": N, "phase": rad}``; return a tuple or None."""
    if ff is None:
        return None
    keys = ("mean", "amplitude", "phase")
    if not isinstance(ff, dict) or set(ff) != set(keys):
        raise ValueError(f"feedforward={ff!r} must be None or a dict with exactly the keys {list(keys)}")
    if actuation != "semi-active":
        raise ValueError(f"feedforward={ff!r} needs actuation='semi-active', got {actuation!r}")
    mean = check_real("feedforward.mean", ff["mean"], 0.0, max_load, low_open=False)
    amp = check_real("feedforward.amplitude", ff["amplitude"], 0.0, max_load, low_open=False)
    phase = check_real("feedforward.phase", ff["phase"], -100.0, 100.0)
    return (mean, amp, phase)


def resonance_window(scenario: ScenarioParams) -> tuple[float, float]:
    """Frequencies (Hz) where the first blade-pair resonance lies, for any damper load.

    A friction damper's first resonance moves between the pair's frequency with the
    damper removed (``free``, zero load) and with it stuck (``stuck``, large load), so
    its peak lies in [f_free, f_stuck], widened by ``RESONANCE_MARGIN`` on each side
    and clipped to the band. Default scenario: [22.75, 24.25] Hz.
    """
    pf = pair_frequencies(scenario, n_modes=1)
    lo, hi = scenario.band
    a = min(pf.free[0], pf.stuck[0]) - RESONANCE_MARGIN
    b = max(pf.free[0], pf.stuck[0]) + RESONANCE_MARGIN
    a, b = max(a, lo), min(b, hi)
    if not a < b:
        raise ValueError(
            f"resonance_fraction > 0 needs the first-pair resonance [{a:.3g}, {b:.3g}] Hz inside band={scenario.band}"
        )
    return float(a), float(b)


# --------------------------------------------------------------------- reset options
def draw_frequency(cfg: EnvConfig, u: float) -> float:
    """Excitation frequency (Hz) for a uniform variate ``u`` in [0, 1), by inverse CDF.

    The density is uniform over ``frequency_band``, mixed with probability
    ``resonance_fraction`` with a uniform density over ``resonance_window``.
    """
    lo, hi = cfg.frequency_band
    frac = cfg.resonance_fraction
    if u < frac:
        a, b = cfg.resonance_window
        return a + (u / frac) * (b - a)
    return lo + ((u - frac) / (1.0 - frac)) * (hi - lo)


def _reset_options(cfg: EnvConfig, options: dict | None, rng: np.random.Generator):
    """(excitation frequency Hz, start) of a reset: the options', else the config's, and the
    frequency drawn from ``rng`` (``draw_frequency``) when neither fixes it."""
    if options is not None and not isinstance(options, dict):
        raise TypeError(f"options={options!r} must be a dict or None; known keys: {list(RESET_OPTIONS)}")
    options = dict(options or {})
    unknown = set(options) - set(RESET_OPTIONS)
    if unknown:
        raise TypeError(f"unknown reset option(s) {sorted(unknown)}; known: {list(RESET_OPTIONS)}")
    freq = options.get("excitation_frequency", cfg.excitation_frequency)
    # draw even when fixed so that the RNG stream does not depend on the options
    drawn = draw_frequency(cfg, float(rng.random()))
    if freq is None:
        freq = drawn
    freq = check_real("excitation_frequency", freq, *frequency_range(cfg.frequency_band))
    start = options.get("start", cfg.start)
    if not isinstance(start, str) or start not in STARTS:
        raise ValueError(f"start={start!r} must be 'settled' or 'rest'")
    if "context" in options and cfg.contexts is None:
        raise ValueError(f"options['context']={options['context']!r} needs an env built with contexts (e.g. "
                         "contexts={'friction_coefficient': 0.3} or 'envelope'); this env has contexts=None")
    return freq, start


def draw_context(cfg: EnvConfig, options: dict | None, rng: np.random.Generator) -> dict | None:
    """The episode's full context (``contexts``), drawn from ``rng`` after the frequency and phase
    draws, with the values pinned by ``options["context"]``; None when the env has no contexts."""
    spec = cfg.contexts
    if spec is None:
        return None
    pinned = spec.check_pinned(options["context"]) if options and "context" in options else None
    ctx = spec.draw(rng, pinned)
    check_context(ctx, cfg.scenario)
    return ctx
