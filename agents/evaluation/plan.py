"""The designs of one evaluation as independent tasks: plan them, run them (in process or on
Ray), and collect their responses into an :class:`~agents.evaluation.report.Evaluated`.

Each task is ``(label, kwargs of agents.evaluation.models.run_design)``: the passive masses
(``passive:<mass>``), the constant loads of the scheduled oracle (``oracle:<i>``), the tuned
classical laws (``law:<name>``), the models and their untrained starts (``model:<name>``),
and the synchronous law's tuning candidates of the per-frequency oracle (``sched:<i>``).
"""

from __future__ import annotations

import dataclasses
import math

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
    screened: bool = False  # the per-frequency oracles are pre-screened by HBM (``screen``)
    screen_chunks: dict = dataclasses.field(default_factory=dict)  # {kind: [frequency indices of each chunk]}
    schedule_table: dict | None = None  # {frequency: schedule} of the optimal_periodic_schedule oracle
    agent_groups: list = dataclasses.field(default_factory=list)  # the group of each model task, in order
    physics: dict = dataclasses.field(default_factory=dict)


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
                 scheduled_synchronous: bool = True, report=print, screen: bool = True,
                 optimal_schedule: bool = True, workers: int = 1) -> Plan:
    """Every design of the evaluation in ``physics``: ``models`` are (path, algo, config) of
    the trained models; ``untrained`` adds the initial policy of each final SAC model.

    ``screen``: the per-frequency oracles' candidates ranked by HBM first, and only the best
    ``screen.MARCH`` per frequency marched in time (``verification_tasks``); False marches
    every candidate (the method before issue 19). ``optimal_schedule``: the
    ``optimal_periodic_schedule`` oracle row, played from its table (``agents.schedule_oracle``)."""
    from ..controllers import CLASSICAL_LAWS, ConstantLoad

    quick = settings.quick
    freqs, in_band = frequency_grid(scenario_for(physics).band, quick=quick)
    masses = QUICK_MASSES if quick else PASSIVE_MASSES
    loads = np.array(QUICK_MASSES) * centrifugal_load_per_kg(physics) if quick else oracle_loads(physics)
    tuned, tuned_here = _tuned_laws(physics, report)
    sched = _scheduled_candidates(physics, quick) if scheduled_synchronous else []
    plan = Plan(settings, freqs, in_band, masses, loads, tuned, tuned_here, sched)
    plan.physics = physics
    common = {"freqs": freqs, "in_band": in_band, "settings": settings}
    baseline = {"env_kwargs": physics, **common}
    plan.screened = screen and hbm_supported(physics)
    if screen and not plan.screened:
        report(f"the HBM cannot model this physics ({physics}); the per-frequency oracles march every candidate")
    if plan.screened:  # first: the longest tasks
        _plan_screens(plan, physics, workers)
        plan.schedule_table = _schedule_table(physics, freqs, report) if optimal_schedule else None
        if plan.schedule_table is not None:
            plan.tasks.append(("optimal:0", {"kind": "schedule_table", "table": plan.schedule_table, **baseline}))
    lookup = _lookup_table(physics, freqs, report) if optimal_schedule else None
    if lookup is not None:
        plan.tasks.append(("lookup:0", {"kind": "lookup_table", **lookup, **baseline}))
    for m in masses:
        plan.tasks.append((f"passive:{m}", {"kind": "passive", "mass": float(m), **baseline}))
    if not plan.screened:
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
    if not plan.screened:
        for i, p in enumerate(sched):
            plan.tasks.append((f"sched:{i}", {"kind": "controller",
                                              "ctrl": CLASSICAL_LAWS["synchronous_modulation"](**p), **baseline}))
    return plan


def hbm_supported(physics: dict) -> bool:
    """Whether ``damper_env.hbm`` models this physics (not the strictly dissipative actuator,
    nor another number of elements than the default)."""
    from ..schedule_oracle import hbm_arguments

    kw = dict(physics)
    if kw.pop("actuation", "semi-active") != "semi-active" or "n_elements" in kw:
        return False
    try:
        hbm_arguments(kw)
    except ValueError:
        return False
    return True


#: the synchronous screen restarts from its coarse grid points every RESEED-th frequency
RESEED = 4


def _chunks(freqs, parts: int) -> list:
    """Frequency indices in ``parts`` runs of contiguous frequencies (the screen's continuation)."""
    return [list(map(int, c)) for c in np.array_split(np.argsort(freqs, kind="stable"), parts) if c.size]


def _coarse_starts(cands) -> list:
    """The synchronous screen's fixed starts at every frequency: 8 points of the grid
    (means at its first and middle value, amplitudes at the sixth and two thirds of the
    way, phases 0 and pi)."""
    from .screen import grid_of

    axes, index = grid_of(cands, ("mean", "amplitude", "phase"))
    at = {ix: i for i, ix in enumerate(index)}
    nm, na, nph = (len(a) for a in axes)
    return [at[(i, j, k)] for i in (0, nm // 2) for j in (na // 6, na // 6 + na // 2) for k in (0, nph // 2)]


def _plan_screens(plan: Plan, physics: dict, workers: int) -> None:
    """The HBM screen tasks of both per-frequency oracles (``screen``), frequencies in chunks."""
    env_kwargs = {k: v for k, v in physics.items() if k != "actuation"}
    kinds = {"constant": ([{"load": float(L)} for L in plan.loads], [int(np.argmin(np.abs(plan.loads - _passive(
        physics))))], 1)}
    if plan.sched:
        kinds["synchronous"] = (plan.sched, _coarse_starts(plan.sched), max(1, workers))
    extra = {"constant": {}, "synchronous": {"every": RESEED, "fixed": [_tuned_index(plan)]}}
    for kind, (cands, starts, parts) in kinds.items():
        plan.screen_chunks[kind] = _chunks(plan.freqs, parts)
        for c, idx in enumerate(plan.screen_chunks[kind]):
            plan.tasks.append((f"screen:{kind}:{c}", {"kind": "screen", "screen": kind, "candidates": cands,
                                                       "freqs": plan.freqs[idx], "env_kwargs": env_kwargs,
                                                       "starts": starts, **extra[kind]}))


def _passive(physics: dict) -> float:
    from damper_env.physics.scenario import passive_load

    return passive_load(scenario_for(physics))


def _tuned_index(plan: Plan) -> int:
    """The synchronous candidate nearest the tuned law (the screen's fixed start)."""
    t = plan.tuned.get("synchronous_modulation")
    if t is None:
        return 0
    d = [abs(c["mean"] - t["mean"]) + abs(c["amplitude"] - t["amplitude"])
         + 1e4 * abs(math.remainder(c["phase"] - t["phase"], 2 * math.pi)) for c in plan.sched]
    return int(np.argmin(d))


def _schedule_table(physics: dict, freqs, report) -> dict | None:
    """{frequency: schedule} of the optimal_periodic_schedule table built in this physics
    (``agents.schedule_oracle``) if it covers ``freqs``, else None (with a warning)."""
    from ..schedule_oracle import load_table, table_path_for

    path = table_path_for(physics)
    if path is None:
        report("no optimal_periodic_schedule table in this physics (python -m agents.schedule_oracle builds one); "
               "its row is left out")
        return None
    table = load_table(path)
    missing = [float(f) for f in freqs if float(f) not in table]
    if missing:
        report(f"warning: {path.name} lacks {missing} Hz; the optimal_periodic_schedule row is left out")
        return None
    return {float(f): table[float(f)] for f in freqs}


def _lookup_table(physics: dict, freqs, report) -> dict | None:
    """{"table", "source"} of the lookup-table controller's table in this physics
    (``agents.schedule_oracle.LOOKUP_PATH``), or None (with a note) if there is none."""
    from ..schedule_oracle import LOOKUP_PATH, load_table, table_physics

    if not LOOKUP_PATH.exists() or physics_identity(table_physics(LOOKUP_PATH)) != physics_identity(physics):
        report(f"no lookup table in this physics ({LOOKUP_PATH.name}); the optimal_schedule_table row is left out")
        return None
    table = load_table(LOOKUP_PATH)
    if set(table) & {float(f) for f in freqs}:
        report(f"note: {LOOKUP_PATH.name} was fitted at frequencies of this grid; its row is not a held-out test")
    return {"table": table, "source": LOOKUP_PATH.name}


def split_stages(plan: Plan) -> tuple[list, list]:
    """(first, later): the tasks to run before the screened candidates' time runs, which need
    the screens' results, and those that can wait and run beside them. The first stage is
    the screens and the passive designs, about as long as the longest screen on 2 workers,
    so that the stages' barrier costs little."""
    if not plan.screened:
        return plan.tasks, []
    early = lambda label: label.startswith(("screen:", "passive:"))  # noqa: E731
    return [t for t in plan.tasks if early(t[0])], [t for t in plan.tasks if not early(t[0])]


def verification_tasks(plan: Plan, results: dict) -> list:
    """The time-domain runs of the screened candidates: for each rank r < MARCH[kind], one design
    whose env at each frequency plays that frequency's r-th candidate."""
    from ..controllers import CLASSICAL_LAWS, ConstantLoad

    if not plan.screened:
        return []
    baseline = {"env_kwargs": plan.physics, "freqs": plan.freqs, "in_band": plan.in_band, "settings": plan.settings}
    tasks = []
    for kind, picks in screen_picks(plan, results).items():
        for r in range(picks.shape[1]):
            col = picks[:, r]
            if kind == "constant":
                ctrl = ConstantLoad(plan.loads[col].copy())
            else:
                p = {k: np.array([plan.sched[j][k] for j in col]) for k in ("mean", "amplitude", "phase")}
                ctrl = CLASSICAL_LAWS["synchronous_modulation"](**p)
            tasks.append((f"verify:{kind}:{r}", {"kind": "controller", "ctrl": ctrl, **baseline}))
    return tasks


def screen_picks(plan: Plan, results: dict) -> dict:
    """{kind: (n_freq, MARCH[kind]) candidate indices} from the screen tasks' results (a frequency
    with fewer candidates found repeats its best)."""
    from .screen import MARCH

    out = {}
    for kind, chunks in plan.screen_chunks.items():
        m = MARCH[kind]
        picks = np.zeros((plan.freqs.size, m), int)
        for c, idx in enumerate(chunks):
            best, _, _ = results[f"screen:{kind}:{c}"]
            for i, b in zip(idx, best):
                picks[i] = (list(b) + [b[0]] * m)[:m]
        out[kind] = picks
    return out


def run_designs(tasks, workers: int = 1, ray_address: str | None = None, then=None, timings=None) -> dict:
    """Run the design tasks; {label: FrequencyResponse (or a screen's result)}. In process
    with ``workers=1`` and no address, else as Ray tasks; ``then(results) -> tasks`` adds a
    second stage that needs the first's results (the screened candidates' time runs), in the
    same Ray instance. ``timings``: a dict that gets each task's wall time, s. Any failure
    raises :class:`EvalError` with every failed label."""
    timings = {} if timings is None else timings
    if workers == 1 and ray_address is None:
        import time

        from tqdm import tqdm

        def run(ts):
            out = {}
            for label, kw in tqdm(ts, desc="evaluating", unit="design"):
                t0 = time.perf_counter()
                out[label] = run_design(**kw)
                timings[label] = round(time.perf_counter() - t0, 2)
            return out

        results = run(tasks)
        if then is not None:
            results.update(run(then(results)))
        return results
    from ..parallel import init_local, run_tasks

    def run(ts):
        res = run_tasks(run_design, [kw for _, kw in ts], address=ray_address, labels=[lb for lb, _ in ts],
                        verbose=False)
        bad = [r for r in res if r.status != "ok"]
        if bad:
            raise EvalError("; ".join(f"{r.label} {r.status}: {(r.error or '').strip().splitlines()[-1:]}"
                                      for r in bad))
        timings.update({r.label: round(r.wall_time_s, 2) for r in res})
        return {r.label: r.value for r in res}

    if ray_address is None:
        init_local(workers, log_to_driver=False)
    try:
        results = run(tasks)
        if then is not None:
            more = then(results)
            if more:
                results.update(run(more))
        return results
    finally:
        if ray_address is None:
            import ray

            ray.shutdown()


def collect(plan: Plan, results: dict) -> Evaluated:
    """The responses of ``results`` (by task label) as the report's designs."""
    sweep = [results[f"passive:{m}"] for m in plan.masses]
    best = min(sweep, key=lambda r: r.band_peak)
    picks = screen_picks(plan, results) if plan.screened else {}
    if plan.screened:
        oracle = _combine_screened(plan, results, "constant", picks["constant"], "scheduled_oracle")
        oracle.mean_radial_load = oracle.params.pop("_loads")
        oracle.params = {"best_load_N": oracle.mean_radial_load.tolist(), "screened_by": "hbm"}
    else:
        oracle = combine_oracle([results[f"oracle:{i}"] for i in range(len(plan.loads))], plan.loads, plan.freqs,
                                plan.in_band)
    laws = {}
    for name in plan.tuned:
        laws[name] = results[f"law:{name}"]
        laws[name].params = dict(laws[name].params, tuned_in_this_physics=bool(plan.tuned_here))
    if plan.sched and plan.screened:
        laws["scheduled_synchronous"] = _combine_screened(plan, results, "synchronous", picks["synchronous"],
                                                          "scheduled_synchronous")
    elif plan.sched:
        laws["scheduled_synchronous"], _ = combine_per_frequency(
            [results[f"sched:{i}"] for i in range(len(plan.sched))], plan.freqs, plan.in_band,
            "scheduled_synchronous", plan.sched)
    if "optimal:0" in results:
        laws["optimal_periodic_schedule"] = results["optimal:0"]
    if "lookup:0" in results:
        laws["optimal_schedule_table"] = results["lookup:0"]
    agent_frs = [results[label] for label, kw in plan.tasks if kw["kind"] == "model"]
    return Evaluated(best, sweep, oracle, laws, list(zip(plan.agent_groups, agent_frs)))


def _combine_screened(plan: Plan, results: dict, kind: str, picks, name: str):
    """The per-frequency oracle from the time runs of the screened candidates (``verify:``):
    at each frequency the best of its MARCH[kind] candidates in time."""
    runs = [results[f"verify:{kind}:{r}"] for r in range(picks.shape[1])]
    fr, best = combine_per_frequency(runs, plan.freqs, plan.in_band, name)
    chosen = picks[np.arange(plan.freqs.size), best]
    if kind == "constant":
        fr.params = {"_loads": plan.loads[chosen]}
    else:
        fr.params = {"oracle": True, "best_params_per_frequency": [plan.sched[j] for j in chosen],
                     "screened_by": "hbm", "marched_per_frequency": int(picks.shape[1])}
    return fr
