"""The designs of one evaluation as independent tasks: plan them, run them (in process or on
Ray), and collect their responses into an :class:`~agents.evaluation.report.Evaluated`.

Each task is ``(label, kwargs of agents.evaluation.models.run_design)``: the passive masses
(``passive:<mass>``), the constant loads of the scheduled oracle (``oracle:<i>``), the tuned
classical laws (``law:<name>``), the models and their untrained starts (``model:<name>``),
and the synchronous law's tuning candidates of the per-frequency oracle (``sched:<i>``).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from damper_env import CYCLE_ENV_ID, ENV_ID

from ..training.envs import DEFAULT_ENV_ID, short_env_name
from .baselines import combine_oracle, combine_per_frequency, oracle_loads
from .models import EvalError, physics_identity, run_design
from .protocol import PASSIVE_MASSES, EvalSettings, centrifugal_load_per_kg, frequency_grid, scenario_for
from .report import Evaluated

__all__ = ["Plan", "plan_designs", "agent_names", "run_designs", "collect", "QUICK_MASSES"]

#: the passive masses and (times the centrifugal load per kg) the oracle's loads of ``--quick``
QUICK_MASSES = (0.1, 0.2, 0.3, 0.5)
#: group-name suffixes of the envs that are not train.py's default
_ENV_SUFFIX = {ENV_ID: "1ms", CYCLE_ENV_ID: "cycle"}


@dataclasses.dataclass
class Plan:
    """What one evaluation runs: the grid, the baselines' parameters and the tasks."""

    settings: EvalSettings
    freqs: np.ndarray
    in_band: np.ndarray
    masses: tuple
    loads: np.ndarray
    tuned: dict  # {law: params}
    tuned_here: bool  # the laws were tuned in this physics
    sched: list  # the synchronous law's candidates of the per-frequency oracle
    tasks: list = dataclasses.field(default_factory=list)  # (label, run_design kwargs)
    agent_groups: list = dataclasses.field(default_factory=list)  # the group of each model task, in order


def env_suffix(env_id) -> str:
    """Group-name suffix of an env that is not train.py's default: '1ms' or 'cycle'."""
    env_id = env_id or ENV_ID
    return _ENV_SUFFIX.get(env_id, short_env_name(env_id))


def agent_names(path, algo: str, cfg: dict) -> tuple[str, str]:
    """(row name, group name) of a model: ``{algo}[_{env}]_seed{seed}`` with ``_best`` or the
    file's stem for checkpoints other than the final ``model.zip``; the env's suffix only for
    envs other than train.py's default."""
    env_id = cfg.get("env_id") or ENV_ID
    group = algo if env_id == DEFAULT_ENV_ID else f"{algo}_{env_suffix(env_id)}"
    seed = cfg.get("seed")
    name = f"{group}_seed{seed}" if seed is not None else f"{group}_{path.parent.name}"
    if path.name == "best_model.zip":
        return name + "_best", f"{group}_best"
    if path.name != "model.zip":
        return f"{name}_{path.stem}", f"{group}_{path.stem}"
    return name, group


def _untrained_name(cfg: dict) -> str:
    env_id = cfg.get("env_id") or ENV_ID
    return "untrained_sac" if env_id == DEFAULT_ENV_ID else f"untrained_sac_{env_suffix(env_id)}"


def _scheduled_candidates(physics, quick: bool) -> list:
    """The synchronous law's documented tuning candidates (``agents.tuning.search_space``);
    with ``quick``, every 9th of them."""
    from ..tuning import search_space

    cands = search_space(physics)["synchronous_modulation"]
    return cands[::9] if quick else cands


def _tuned_laws(physics, report=print) -> tuple[dict, bool]:
    """The classical laws tuned in ``physics`` if any (else the default's, with a warning)."""
    from ..tuning import load_tuned, tuned_env_kwargs, tuned_path_for

    path = tuned_path_for(physics)
    tuned_here = physics_identity(tuned_env_kwargs(path)) == physics_identity(physics)
    if not tuned_here:
        report(f"warning: the classical laws in {path.name} were tuned in other physics "
               f"({tuned_env_kwargs(path) or 'default'}); their rows are marked tuned_in_this_physics=false "
               "(re-tune with python -m agents.tuning)")
    else:
        report(f"classical laws tuned in this physics: {path.name}")
    return load_tuned(path), tuned_here


def plan_designs(physics: dict, settings: EvalSettings, models, untrained: bool = True,
                 scheduled_synchronous: bool = True, report=print) -> Plan:
    """Every design of the evaluation in ``physics``: ``models`` are (path, algo, config) of
    the trained models; ``untrained`` adds the initial policy of each final SAC model."""
    from ..controllers import CLASSICAL_LAWS, ConstantLoad

    quick = settings.quick
    freqs, in_band = frequency_grid(scenario_for(physics).band, quick=quick)
    masses = QUICK_MASSES if quick else PASSIVE_MASSES
    loads = np.array(QUICK_MASSES) * centrifugal_load_per_kg(physics) if quick else oracle_loads(physics)
    tuned, tuned_here = _tuned_laws(physics, report)
    sched = _scheduled_candidates(physics, quick) if scheduled_synchronous else []
    plan = Plan(settings, freqs, in_band, masses, loads, tuned, tuned_here, sched)
    common = {"freqs": freqs, "in_band": in_band, "settings": settings}
    baseline = {"env_kwargs": physics, **common}
    for m in masses:
        plan.tasks.append((f"passive:{m}", {"kind": "passive", "mass": float(m), **baseline}))
    for i, L in enumerate(loads):
        plan.tasks.append((f"oracle:{i}", {"kind": "controller", "ctrl": ConstantLoad(float(L)), **baseline}))
    for name, p in tuned.items():
        plan.tasks.append((f"law:{name}", {"kind": "controller", "ctrl": CLASSICAL_LAWS[name](**p), **baseline}))
    for path, algo, cfg in models:
        name, group = agent_names(path, algo, cfg)
        plan.agent_groups.append(group)
        plan.tasks.append((f"model:{name}", {"kind": "model", "path": str(path), "name": name, **common}))
    starts = [(p, cfg) for p, algo, cfg in models if algo == "sac" and p.name == "model.zip"] if untrained else []
    for path, cfg in starts:
        base = _untrained_name(cfg)
        name = f"{base}_seed{cfg.get('seed')}"
        plan.agent_groups.append(base)
        plan.tasks.append((f"model:{name}", {"kind": "model", "path": str(path), "name": name, "untrained": True,
                                             **common}))
    for i, p in enumerate(sched):
        plan.tasks.append((f"sched:{i}", {"kind": "controller", "ctrl": CLASSICAL_LAWS["synchronous_modulation"](**p),
                                          **baseline}))
    return plan


def run_designs(tasks, workers: int = 1, ray_address: str | None = None) -> dict:
    """Run the design tasks; {label: FrequencyResponse}. In process with ``workers=1`` and no
    address, else as Ray tasks; any failure raises :class:`EvalError` with every failed label."""
    if workers == 1 and ray_address is None:
        from tqdm import tqdm

        return {label: run_design(**kw) for label, kw in tqdm(tasks, desc="evaluating", unit="design")}
    from ..parallel import init_local, run_tasks

    if ray_address is None:
        init_local(workers, log_to_driver=False)
    try:
        res = run_tasks(run_design, [kw for _, kw in tasks], address=ray_address, labels=[lb for lb, _ in tasks],
                        verbose=False)
    finally:
        if ray_address is None:
            import ray

            ray.shutdown()
    bad = [r for r in res if r.status != "ok"]
    if bad:
        raise EvalError("; ".join(f"{r.label} {r.status}: {(r.error or '').strip().splitlines()[-1:]}" for r in bad))
    return {r.label: r.value for r in res}


def collect(plan: Plan, results: dict) -> Evaluated:
    """The responses of ``results`` (by task label) as the report's designs."""
    sweep = [results[f"passive:{m}"] for m in plan.masses]
    best = min(sweep, key=lambda r: r.band_peak)
    oracle = combine_oracle([results[f"oracle:{i}"] for i in range(len(plan.loads))], plan.loads, plan.freqs,
                            plan.in_band)
    laws = {}
    for name in plan.tuned:
        laws[name] = results[f"law:{name}"]
        laws[name].params = dict(laws[name].params, tuned_in_this_physics=bool(plan.tuned_here))
    if plan.sched:
        laws["scheduled_synchronous"], _ = combine_per_frequency(
            [results[f"sched:{i}"] for i in range(len(plan.sched))], plan.freqs, plan.in_band,
            "scheduled_synchronous", plan.sched)
    agent_frs = [results[label] for label, kw in plan.tasks if kw["kind"] == "model"]
    return Evaluated(best, sweep, oracle, laws, list(zip(plan.agent_groups, agent_frs)))
