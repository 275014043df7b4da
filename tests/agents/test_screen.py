"""The HBM pre-screen of the per-frequency oracles (``agents.evaluation.screen``), the per-env
parameters of the verification runs and the optimal_periodic_schedule table row."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.controllers import SynchronousModulation
from agents.evaluation import EvalSettings, evaluate_controller
from agents.evaluation.screen import _walk, grid_of, synchronous_schedule

QUICK = EvalSettings.quick_settings()


def test_grid_walk_finds_the_minimum_of_a_convex_grid_function_from_any_start():
    """Oracle: brute force. A convex function of (i, j) plus a cyclic phase term has one
    minimum on the grid; the descent from a corner reaches it."""
    shape = (6, 6, 12)
    target = (4, 1, 9)

    class Sol:
        converged = True

        def __init__(self, v):
            self.max_tip_amplitude = v

    def f(ix):
        i, j, k = ix
        return Sol((i - target[0]) ** 2 + 2 * (j - target[1]) ** 2 + 1 - math.cos(2 * math.pi * (k - target[2]) / 12))

    brute = min(np.ndindex(*shape), key=lambda ix: f(ix).max_tip_amplitude)
    memo = _walk(f, [(0, 5, 2)], shape, (False, False, True))
    assert min(memo, key=memo.get) == brute == target
    assert len(memo) < np.prod(shape) / 4  # it walked, it did not enumerate


def test_grid_of_reads_the_product_grid_and_refuses_a_partial_one():
    cands = [{"a": a, "b": b} for a in (1.0, 2.0) for b in (5.0, 6.0, 7.0)]
    axes, index = grid_of(cands, ("a", "b"))
    assert axes == [[1.0, 2.0], [5.0, 6.0, 7.0]]
    assert index[4] == (1, 1)
    with pytest.raises(ValueError, match="not the full grid"):
        grid_of(cands[:-1], ("a", "b"))


def test_schedule_evaluator_solves_as_steady_state_does():
    """The screen's per-frequency solver (passive anchor built once) gives ``steady_state``'s
    solution, bit for bit."""
    from damper_env.hbm import steady_state
    from damper_env.hbm.oracle import schedule_evaluator

    sched = synchronous_schedule({"mean": 15000.0, "amplitude": 6000.0, "phase": 0.6})
    a = schedule_evaluator(23.6)(sched)
    b = steady_state(23.6, schedule=sched)
    np.testing.assert_array_equal(a.tip_amplitude, b.tip_amplitude)


def test_per_env_law_parameters_equal_one_run_per_parameter():
    """The verification runs play a different candidate in each env (arrays of parameters):
    each env's response equals that env's response in a run of that candidate alone (the same
    frequencies, so the same phase draw per env), up to numpy's cos of the phase against
    math's (an ulp, which the stick-slip switching carries to about 1e-8)."""
    freqs, in_band = np.array([23.2, 23.8]), np.array([True, True])
    params = [{"mean": 12000.0, "amplitude": 5000.0, "phase": 0.5}, {"mean": 16000.0, "amplitude": 8000.0,
                                                                       "phase": 2.0}]
    batched = evaluate_controller(SynchronousModulation(**{k: np.array([p[k] for p in params]) for k in params[0]}),
                                  freqs, in_band, QUICK)
    for i, p in enumerate(params):
        single = evaluate_controller(SynchronousModulation(**p), freqs, in_band, QUICK)
        np.testing.assert_allclose(batched.tip_amplitude[i], single.tip_amplitude[i], rtol=1e-6)
        np.testing.assert_allclose(batched.root_stress[i], single.root_stress[i], rtol=1e-6)
    assert batched.tip_amplitude[0] != batched.tip_amplitude[1]


def test_schedule_table_row_plays_each_frequency_its_own_schedule():
    """``evaluate_schedule_table`` at two frequencies with two schedules equals the per-cycle
    env playing each schedule's constant action at its own frequency."""
    from agents.cycle_eval import evaluate_cycle_policy
    from agents.evaluation.models import evaluate_schedule_table
    from damper_env.envs.per_cycle import SemiActiveDamperCycleEnv

    freqs, in_band = np.array([23.3, 24.0]), np.array([True, True])
    table = {23.3: synchronous_schedule({"mean": 15000.0, "amplitude": 7000.0, "phase": 0.5}),
             24.0: {"mean": 9000.0, "cos": [0.0, 1500.0], "sin": [0.0, -800.0]}}
    row = evaluate_schedule_table(table, freqs, in_band, QUICK)
    env = SemiActiveDamperCycleEnv()
    for i, f in enumerate(freqs):
        s = table[float(f)]
        a = env.action_for_schedule(s["mean"], s["cos"], s["sin"])
        one = evaluate_cycle_policy(lambda obs, a=a: np.tile(a, (obs.shape[0], 1)), freqs[i : i + 1],
                                    in_band[i : i + 1], QUICK)
        assert row.tip_amplitude[i] == one.tip_amplitude[0]
    assert row.params["oracle"] is True


def test_screened_oracle_takes_at_each_frequency_the_best_marched_candidate():
    """``collect``'s combination of the verification runs: at each frequency the run with the
    smallest tip amplitude, and the candidate that run played there (synthetic responses)."""
    from agents.evaluation.plan import Plan, _combine_screened, screen_picks
    from agents.evaluation.protocol import FrequencyResponse
    from agents.evaluation.screen import MARCH

    freqs = np.array([23.0, 23.5, 24.0])
    sched = [{"mean": float(m), "amplitude": 1.0, "phase": 0.0} for m in range(10)]
    plan = Plan(QUICK, freqs, np.ones(3, bool), (), np.zeros(0), {}, True, sched, screened=True,
                screen_chunks={"synchronous": [[0, 1], [2]]})
    results = {"screen:synchronous:0": ([[4, 5, 6, 7, 8], [1, 2, 3, 4, 5]], None, 0),
               "screen:synchronous:1": ([[9, 8]], None, 0)}
    picks = screen_picks(plan, results)["synchronous"]
    assert picks.shape == (3, MARCH["synchronous"])
    np.testing.assert_array_equal(picks[2], [9, 8, 9, 9, 9])  # fewer found: the best repeated
    amps = np.array([[3.0, 2.0, 1.0], [1.0, 3.0, 2.0], [2.0, 1.0, 3.0], [4.0, 4.0, 4.0], [5.0, 5.0, 0.5]])

    def fr(a):
        z = np.zeros((3, 2))
        return FrequencyResponse("r", freqs, np.ones(3, bool), a, z, a, z, z, np.zeros(3), np.zeros(3))

    for r, a in enumerate(amps):
        results[f"verify:synchronous:{r}"] = fr(a)
    row = _combine_screened(plan, results, "synchronous", picks, "scheduled_synchronous")
    np.testing.assert_array_equal(row.tip_amplitude, [1.0, 1.0, 0.5])
    chosen = [p["mean"] for p in row.params["best_params_per_frequency"]]
    assert chosen == [picks[0, 1], picks[1, 2], picks[2, 4]]
