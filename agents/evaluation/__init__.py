"""Steady-state frequency-response evaluation of dampers, controllers and trained agents.

* ``protocol``: the settings, the frequency grid, the passive masses, ``FrequencyResponse``;
* ``window``: the steady window's bookkeeping, shared by the runners;
* ``rollouts``: one runner per env id (``RUNNERS``): the 1 ms env's vector env, the per-cycle env;
* ``baselines``: the passive sweep and the per-frequency oracles;
* ``models``: trained models (discovery, checks, loading, one model's evaluation);
* ``plan``: one evaluation's designs as independent tasks, in process or on Ray;
* ``report``: rows against the passive optimum, the IQM of seed groups, summary files.

The names below were those of the module ``agents.evaluation`` before it became this
package; they stay importable from here. They are loaded on first use, so that importing
``agents.evaluation.models`` (what ``evaluate.py`` checks its flags with) stays light:
the rollouts import the env, and with it SB3 and torch.
"""

import importlib

#: where each name of this package lives
_EXPORTS = {
    "EvalSettings": "protocol",
    "FrequencyResponse": "protocol",
    "frequency_grid": "protocol",
    "PASSIVE_MASSES": "protocol",
    "scenario_for": "protocol",
    "centrifugal_load_per_kg": "protocol",
    "evaluate_controller": "rollouts",
    "evaluate_passive": "rollouts",
    "run_frequency_response": "rollouts",
    "evaluate_cycle_policy": "rollouts",
    "evaluate_policy": "rollouts",
    "RUNNERS": "rollouts",
    "passive_sweep": "baselines",
    "scheduled_oracle": "baselines",
    "oracle_loads": "baselines",
    "combine_oracle": "baselines",
    "combine_per_frequency": "baselines",
}

__all__ = list(_EXPORTS)


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))
