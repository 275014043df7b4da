"""The evaluation across contexts (issue 18): every design at each context of a grid.

``python evaluate.py --contexts envelope`` (the default grid ``CONTEXT_GRID``) or
``--contexts FILE.json`` (a JSON list of context dicts, each optionally with ``"split"``).
At each context every design runs in the env with ``contexts=`` the context's single values
(so the context is fixed for every episode):

* the passive sweep: an HBM screen of the masses of ``MASS_GRID`` (0.025-0.8 kg, ratio
  2^(1/4); the optimal mass grows as excitation / mu), then a time-domain check (the 1 ms
  env, ``actuation="passive"``) of the HBM-best mass and its two grid neighbours; the
  per-context passive optimum is the best checked one (a time-domain number; an oracle,
  since no damper is re-sized in service);
* the fixed design: the one mass of the grid whose worst ratio band peak / per-context HBM
  optimum over the contexts inside the envelope (split "interpolation" or "nominal") is
  smallest, by the HBM screen, then run in time at every context;
* the tuned laws at their nominal tuning (``agents/tuned_laws.json``), in the 1 ms env;
* the scheduled oracle: the best constant load per frequency among the loads of the
  masses of ``MASS_GRID`` (capped at the actuator's range);
* every model (and the untrained_sac rows) with its run's env_kwargs, ``contexts`` replaced
  by the context's single values.

The frequency grid (``context_frequency_grid``) runs through the resonance, where every band
peak lies: 22.5-25 Hz, 0.1 Hz steps over 23.0-24.5 Hz and 0.25 Hz outside; all in band.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from damper_env.envs.contexts import CONTEXT_NAMES, ENVELOPE, make_contexts, nominal_context

from .models import EvalError
from .protocol import EvalSettings, centrifugal_load_per_kg, scenario_for

__all__ = ["CONTEXT_GRID", "SPLITS", "MASS_GRID", "QUICK_MASS_GRID", "DESIGN_SPLITS", "ContextPoint",
           "context_frequency_grid", "load_contexts", "parse_contexts", "context_label", "hbm_screen",
           "minimax_design", "verify_masses", "context_loads", "plan_context_designs", "ContextPlan"]

#: the splits a context may belong to
SPLITS = ("nominal", "interpolation", "extrapolation")
#: the splits the fixed design is chosen over (the contexts inside the envelope)
DESIGN_SPLITS = ("interpolation", "nominal")


def _ctx(a, mu, k):
    return {"excitation_amplitude": float(a), "friction_coefficient": float(mu), "contact_stiffness": float(k)}


#: the default grid of ``--contexts envelope``: (excitation N/m, mu, contact stiffness N/m, split).
#: The nominal point; eight contexts strictly inside ``ENVELOPE`` (each axis both ways and
#: three corners); three outside it (excitation above and below, mu below).
CONTEXT_GRID = (
    (_ctx(120.0, 0.3, 1.0e8), "nominal"),
    (_ctx(60.0, 0.3, 1.0e8), "interpolation"),
    (_ctx(180.0, 0.3, 1.0e8), "interpolation"),
    (_ctx(120.0, 0.45, 1.0e8), "interpolation"),
    (_ctx(120.0, 0.3, 0.6e8), "interpolation"),
    (_ctx(120.0, 0.3, 1.7e8), "interpolation"),
    (_ctx(45.0, 0.5, 1.4e8), "interpolation"),
    (_ctx(170.0, 0.27, 0.7e8), "interpolation"),
    (_ctx(90.0, 0.55, 1.2e8), "interpolation"),
    (_ctx(240.0, 0.3, 1.0e8), "extrapolation"),
    (_ctx(120.0, 0.2, 1.0e8), "extrapolation"),
    (_ctx(20.0, 0.3, 1.0e8), "extrapolation"),
)

#: passive masses of the HBM screen, kg: 0.025 * 2^(k/4), k = 0..20 (0.025-0.8 kg)
MASS_GRID = tuple(float(np.round(0.025 * 2.0 ** (k / 4.0), 5)) for k in range(21))
#: ``--quick``: every other mass (ratio 2^(1/2))
QUICK_MASS_GRID = MASS_GRID[::2]


def context_frequency_grid(quick: bool = False):
    """(frequencies Hz, in_band mask): 22.5-25 Hz, 0.1 Hz steps over 23.0-24.5 Hz and 0.25 Hz
    outside (20 points, all in band); ``quick``: 4 points through the resonance."""
    if quick:
        f = np.array([22.75, 23.5, 24.0, 25.0])
    else:
        f = np.unique(np.round(np.concatenate([np.arange(22.5, 23.0 - 1e-9, 0.25), np.arange(23.0, 24.5 + 1e-9, 0.1),
                                               np.arange(24.75, 25.0 + 1e-9, 0.25)]), 3))
    return f, np.ones(f.size, bool)


@dataclasses.dataclass(frozen=True)
class ContextPoint:
    """One context of the grid: the values given (what the envs get as ``contexts=``), the
    full context (every feature; what ``info["context"]`` reports) and its split."""

    given: dict
    full: dict
    split: str

    @property
    def label(self) -> str:
        return context_label(self.full)


def context_label(ctx: dict) -> str:
    """A short label: 'A120 mu0.30 k1.0e8' (and the rotor speed when not nominal)."""
    s = (f"A{ctx['excitation_amplitude']:g} mu{ctx['friction_coefficient']:.2f} "
         f"k{ctx['contact_stiffness'] / 1e8:.2g}e8")
    nominal = nominal_context(scenario_for({}))["rotor_speed"]
    if not math.isclose(ctx.get("rotor_speed", nominal), nominal):
        s += f" w{ctx['rotor_speed']:.0f}"
    return s


def _inside_envelope(full: dict, nominal: dict) -> bool:
    for name in CONTEXT_NAMES:
        if name in ENVELOPE:
            lo, hi = ENVELOPE[name]
            if not lo <= full[name] <= hi:
                return False
        elif not math.isclose(full[name], nominal[name]):
            return False
    return True


def parse_contexts(entries, physics: dict | None = None, where: str = "--contexts") -> list[ContextPoint]:
    """Check a list of context dicts (``{name: value, ..., "split": ...}``); each bad entry
    raises EvalError naming it. A missing split is inferred: "nominal" at the nominal
    context, "interpolation" inside ``ENVELOPE``, else "extrapolation"; a given split must
    agree with that (the nominal point may also be called "interpolation")."""
    sc = scenario_for(physics or {})
    nominal = nominal_context(sc)
    if not isinstance(entries, list) or not entries:
        raise EvalError(f"{where}: must be a non-empty JSON list of context dicts, got {entries!r:.80}")
    out, seen = [], {}
    for i, entry in enumerate(entries):
        tag = f"{where} entry {i} ({entry!r:.120})"
        if not isinstance(entry, dict):
            raise EvalError(f"{tag}: must be a dict {{name: value, 'split': ...}}")
        given = {k: v for k, v in entry.items() if k != "split"}
        unknown = [k for k in given if k not in CONTEXT_NAMES]
        if unknown:
            raise EvalError(f"{tag}: unknown name(s) {unknown}; known: {list(CONTEXT_NAMES)} and 'split'")
        if not given:
            raise EvalError(f"{tag}: gives no context value; names: {list(CONTEXT_NAMES)}")
        for k, v in given.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise EvalError(f"{tag}: {k}={v!r} must be a single number")
        try:
            spec = make_contexts({k: float(v) for k, v in given.items()}, sc)
        except ValueError as err:
            raise EvalError(f"{tag}: {err}") from None
        full = spec.base()
        inferred = ("nominal" if all(math.isclose(full[n], nominal[n]) for n in CONTEXT_NAMES)
                    else "interpolation" if _inside_envelope(full, nominal) else "extrapolation")
        split = entry.get("split", inferred)
        if split not in SPLITS:
            raise EvalError(f"{tag}: split={split!r} must be one of {list(SPLITS)}")
        if split != inferred and not (inferred == "nominal" and split == "interpolation"):
            raise EvalError(f"{tag}: split={split!r} but the context is {inferred} (envelope {ENVELOPE})")
        key = tuple(full[n] for n in CONTEXT_NAMES)
        if key in seen:
            raise EvalError(f"{tag}: the same context as entry {seen[key]}")
        seen[key] = i
        out.append(ContextPoint(dict(spec.fixed), full, split))
    return out


def load_contexts(arg: str, physics: dict | None = None) -> list[ContextPoint]:
    """The grid of ``--contexts``: "envelope" (``CONTEXT_GRID``) or a JSON file's list."""
    if arg == "envelope":
        entries = [dict(c, split=s) for c, s in CONTEXT_GRID]
        return parse_contexts(entries, physics, "--contexts envelope")
    p = Path(arg)
    if not p.is_file():
        raise EvalError(f"--contexts {arg}: neither 'envelope' nor a JSON file")
    try:
        entries = json.loads(p.read_text())
    except (OSError, ValueError) as err:
        raise EvalError(f"--contexts {arg}: not readable JSON ({err})") from None
    return parse_contexts(entries, physics, f"--contexts {arg}")


# ------------------------------------------------------------------ HBM screen, minimax


def _hbm_physics(physics: dict, ctx: dict) -> dict:
    phys = copy.deepcopy(physics.get("physics") or {})
    k = ctx["contact_stiffness"]
    phys.setdefault("damper", {}).update(friction_coefficient=ctx["friction_coefficient"], normal_stiffness=k,
                                         tangential_stiffness=k)
    if not math.isclose(ctx["rotor_speed"], nominal_context(scenario_for({}))["rotor_speed"]):
        phys.setdefault("excitation", {})["rotor_speed"] = ctx["rotor_speed"]
    return phys


def hbm_screen(points, masses, freqs, in_band, physics: dict | None = None) -> np.ndarray:
    """HBM band peaks (m), shape (contexts, masses): ``damper_env.hbm.design.passive_sweep`` at
    each context (no refinement). A mass with an unconverged frequency gets NaN."""
    from damper_env.hbm import design

    physics = physics or {}
    table = np.full((len(points), len(masses)), np.nan)
    for i, p in enumerate(points):
        res = design.passive_sweep(list(masses), frequencies=freqs, in_band=in_band,
                                   excitation_amplitude=p.full["excitation_amplitude"],
                                   physics=_hbm_physics(physics, p.full))
        for j, d in enumerate(res.designs):
            if all(s.converged for s in d.solutions):
                table[i, j] = d.band_peak
    return table


def minimax_design(peaks, use=None) -> tuple[int, np.ndarray]:
    """(index of the minimax mass, ratios (contexts, masses)): ratio = band peak / the
    context's best band peak over the masses; the minimax mass has the smallest worst ratio
    over the contexts ``use`` (a bool mask; default all). NaN entries never win."""
    peaks = np.asarray(peaks, float)
    ratios = peaks / np.nanmin(peaks, axis=1, keepdims=True)
    use = np.ones(peaks.shape[0], bool) if use is None else np.asarray(use, bool)
    worst = np.max(np.where(np.isnan(ratios[use]), np.inf, ratios[use]), axis=0)
    return int(np.argmin(worst)), ratios


def verify_masses(row) -> list[int]:
    """The indices of the HBM-best mass of one context's screen and its two grid neighbours."""
    row = np.asarray(row, float)
    if np.all(np.isnan(row)):
        return list(range(row.size))
    j = int(np.nanargmin(row))
    return [k for k in (j - 1, j, j + 1) if 0 <= k < row.size]


def context_loads(masses, physics: dict | None = None) -> np.ndarray:
    """The scheduled oracle's candidate constant loads, N: the centrifugal loads of ``masses``
    at the scenario's rotor speed, capped at the actuator's range (duplicates dropped)."""
    sc = scenario_for(physics or {})
    loads = np.minimum(np.asarray(masses, float) * centrifugal_load_per_kg(physics), sc.actuator.max_load)
    return np.unique(loads)


# ------------------------------------------------------------------ the plan


@dataclasses.dataclass
class ContextPlan:
    """Every time-domain task of the evaluation across contexts and what the report needs."""

    settings: EvalSettings
    freqs: np.ndarray
    in_band: np.ndarray
    points: list
    masses: tuple
    screen: np.ndarray  # HBM band peaks (contexts, masses)
    verified: list  # per context: the mass indices run in time
    fixed_index: int
    fixed_ratios: np.ndarray  # HBM ratios (contexts, masses)
    loads: list  # per context: the oracle's loads
    tuned: dict
    tuned_here: bool
    agent_groups: list  # group of each model task (one context's worth, in order)
    tasks: list = dataclasses.field(default_factory=list)

    @property
    def fixed_mass(self) -> float:
        return float(self.masses[self.fixed_index])


def plan_context_designs(points, physics: dict, settings: EvalSettings, models, untrained: bool = True,
                         report=print) -> ContextPlan:
    """The HBM screen, the fixed design, then every time-domain task at every context."""
    from ..controllers import CLASSICAL_LAWS, ConstantLoad
    from .plan import _tuned_laws, _untrained_name, agent_names

    freqs, in_band = context_frequency_grid(settings.quick)
    masses = QUICK_MASS_GRID if settings.quick else MASS_GRID
    report(f"HBM screen: {len(masses)} masses x {len(points)} contexts x {freqs.size} frequencies")
    screen = hbm_screen(points, masses, freqs, in_band, physics)
    if np.isnan(screen).all(axis=1).any():
        bad = [p.label for p, r in zip(points, screen) if np.isnan(r).all()]
        raise EvalError(f"the HBM screen converged for no mass at context(s) {bad}")
    use = np.array([p.split in DESIGN_SPLITS for p in points])
    if not use.any():
        use[:] = True
    fixed, ratios = minimax_design(screen, use)
    verified = [sorted(set(verify_masses(r)) | {fixed}) for r in screen]
    tuned, tuned_here = _tuned_laws(physics, report)
    loads = context_loads(masses, physics)
    groups = []
    for path, algo, cfg in models:
        groups.append(agent_names(path, algo, cfg)[1])
    starts = [(p, cfg) for p, algo, cfg in models if algo == "sac" and p.name == "model.zip"] if untrained else []
    groups += [_untrained_name(cfg) for _, cfg in starts]
    plan = ContextPlan(settings, freqs, in_band, list(points), tuple(masses), screen, verified, fixed, ratios,
                       [loads] * len(points), tuned, tuned_here, groups)
    common = {"freqs": freqs, "in_band": in_band, "settings": settings}
    for c, p in enumerate(points):
        base = {"env_kwargs": {**physics, "contexts": dict(p.given)}, **common}
        for j in verified[c]:
            plan.tasks.append((f"ctx{c}:passive:{j}", {"kind": "passive", "mass": float(masses[j]), **base}))
        for i, L in enumerate(loads):
            plan.tasks.append((f"ctx{c}:oracle:{i}", {"kind": "controller", "ctrl": ConstantLoad(float(L)), **base}))
        for name, prm in tuned.items():
            plan.tasks.append((f"ctx{c}:law:{name}", {"kind": "controller", "ctrl": CLASSICAL_LAWS[name](**prm),
                                                      **base}))
        for path, algo, cfg in models:
            name, _ = agent_names(path, algo, cfg)
            plan.tasks.append((f"ctx{c}:model:{name}", {"kind": "model", "path": str(path), "name": name,
                                                        "context": dict(p.given), **common}))
        for path, cfg in starts:
            name = f"{_untrained_name(cfg)}_seed{cfg.get('seed')}"
            plan.tasks.append((f"ctx{c}:model:{name}", {"kind": "model", "path": str(path), "name": name,
                                                        "untrained": True, "context": dict(p.given), **common}))
    return plan
