"""Steady-state frequency-response evaluation of dampers, controllers and trained agents.

* ``protocol``: the settings, the frequency grid, the passive masses, ``FrequencyResponse``;
* ``window``: the steady window's bookkeeping, shared by the runners;
* ``rollouts``: one runner per env id (``RUNNERS``): the 1 ms env's vector env, the per-cycle env;
* ``baselines``: the passive sweep and the per-frequency oracles;
* ``models``: trained models (discovery, checks, loading, one model's evaluation);
* ``plan``: one evaluation's designs as independent tasks, in process or on Ray;
* ``report``: rows against the passive optimum, the IQM of seed groups, summary files.

The names below were those of the module ``agents.evaluation`` before it became this
package; they stay importable from here.
"""

from .baselines import combine_oracle, combine_per_frequency, oracle_loads, passive_sweep, scheduled_oracle
from .protocol import (
    PASSIVE_MASSES,
    EvalSettings,
    FrequencyResponse,
    centrifugal_load_per_kg,
    frequency_grid,
    scenario_for,
)
from .rollouts import (
    RUNNERS,
    evaluate_controller,
    evaluate_cycle_policy,
    evaluate_passive,
    evaluate_policy,
    run_frequency_response,
)

__all__ = [
    "EvalSettings",
    "FrequencyResponse",
    "frequency_grid",
    "evaluate_controller",
    "evaluate_passive",
    "passive_sweep",
    "scheduled_oracle",
    "PASSIVE_MASSES",
    "scenario_for",
    "centrifugal_load_per_kg",
    "oracle_loads",
    "combine_oracle",
    "combine_per_frequency",
    "run_frequency_response",
    "evaluate_cycle_policy",
    "evaluate_policy",
    "RUNNERS",
]
