"""evaluate.py --contexts (issue 18): the grid file's checks, the fixed design as the minimax
of a table worked by hand, the models' env at the context, and a quick smoke run."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import evaluate  # noqa: E402
import train  # noqa: E402
from agents.evaluation import contexts as cx  # noqa: E402
from agents.evaluation import models  # noqa: E402
from agents.evaluation.models import EvalError  # noqa: E402

OMEGA = 2.0 * math.pi * 50.0
TWO = [{"excitation_amplitude": 120.0, "friction_coefficient": 0.3, "contact_stiffness": 1e8, "split": "nominal"},
       {"excitation_amplitude": 240.0, "friction_coefficient": 0.3, "contact_stiffness": 1e8}]


def _write(tmp_path, entries, name="grid.json"):
    p = tmp_path / name
    p.write_text(json.dumps(entries))
    return p


def test_json_grid_is_parsed_with_splits_inferred(tmp_path):
    entries = TWO + [{"friction_coefficient": 0.45}]
    pts = cx.load_contexts(str(_write(tmp_path, entries)))
    assert [p.split for p in pts] == ["nominal", "extrapolation", "interpolation"]
    assert pts[1].full == {"excitation_amplitude": 240.0, "friction_coefficient": 0.3, "contact_stiffness": 1e8,
                           "rotor_speed": OMEGA}
    assert pts[2].given == {"friction_coefficient": 0.45}  # the names left out stay nominal
    assert pts[2].full["excitation_amplitude"] == 120.0


def test_default_grid_covers_the_envelope():
    pts = cx.load_contexts("envelope")
    splits = [p.split for p in pts]
    assert splits.count("nominal") == 1 and splits.count("interpolation") >= 7 and splits.count("extrapolation") >= 2
    for p in pts:
        if p.split == "interpolation":  # strictly inside
            assert all(lo < p.full[n] < hi for n, (lo, hi) in cx.ENVELOPE.items()), p.label
    # the frequency grid: 0.1 Hz over 23-24.5 Hz, 0.25 Hz outside, 22.5-25 Hz
    f, b = cx.context_frequency_grid()
    assert f[0] == 22.5 and f[-1] == 25.0 and b.all()
    assert np.allclose(np.diff(f), [0.25, 0.25] + [0.1] * 15 + [0.25, 0.25])
    assert cx.MASS_GRID[0] == 0.025 and cx.MASS_GRID[-1] == pytest.approx(0.8)


@pytest.mark.parametrize("entry, match", [
    ({"excitation_amplitude": 60.0, "friction": 0.3}, r"entry 1 .*unknown name\(s\) \['friction'\]"),
    ({"friction_coefficient": 1.5}, r"entry 1 .*friction_coefficient"),
    ({"contact_stiffness": 1e9}, r"entry 1 .*contact_stiffness"),
    ({"excitation_amplitude": 60.0, "split": "train"}, r"entry 1 .*split='train' must be one of"),
    ({"excitation_amplitude": 240.0, "split": "interpolation"}, r"entry 1 .*split='interpolation' but the context "
                                                                r"is extrapolation"),
    ({"excitation_amplitude": [30.0, 60.0]}, r"entry 1 .*must be a single number"),
    ({"excitation_amplitude": 120.0}, r"entry 1 .*the same context as entry 0"),
    ("A120", r"entry 1 .*must be a dict"),
])
def test_bad_entries_raise_naming_the_entry(tmp_path, entry, match):
    with pytest.raises(EvalError, match=match):
        cx.load_contexts(str(_write(tmp_path, [TWO[0], entry])))


@pytest.mark.parametrize("text, match", [("[]", "non-empty"), ("{", "not readable JSON")])
def test_bad_files_are_refused(tmp_path, text, match):
    p = tmp_path / "g.json"
    p.write_text(text)
    with pytest.raises(EvalError, match=match):
        cx.load_contexts(str(p))
    with pytest.raises(EvalError, match="neither 'envelope' nor a JSON file"):
        cx.load_contexts(str(tmp_path / "missing.json"))


def test_fixed_design_is_the_minimax_of_a_hand_table():
    # band peaks (mm) of 4 masses at 3 contexts; the third context is left out of the choice
    peaks = np.array([[2.0, 1.0, 1.5, 3.0],
                      [4.0, 3.0, 2.0, 2.2],
                      [1.0, 9.0, 9.0, 9.0]])
    # by hand, ratios to each row's best: row 0 [2, 1, 1.5, 3]; row 1 [2, 1.5, 1, 1.1]
    # worst over rows 0-1: [2, 1.5, 1.5, 3]: a tie of masses 1 and 2, the first (1) wins
    j, ratios = cx.minimax_design(peaks, use=[True, True, False])
    assert j == 1
    assert np.allclose(ratios[1], [2.0, 1.5, 1.0, 1.1])
    # with a slightly worse mass 1 at context 1, mass 2 wins
    peaks[1, 1] = 3.1
    assert cx.minimax_design(peaks, use=[True, True, False])[0] == 2
    # with every context, row 2 (best 1.0) makes mass 0 the minimax: worst [2, 9, 9, 9]
    assert cx.minimax_design(peaks)[0] == 0
    # an unconverged (NaN) mass never wins
    peaks[:, 0] = np.nan
    assert cx.minimax_design(peaks, use=[True, True, False])[0] == 2


def test_verified_masses_are_the_best_and_its_neighbours():
    assert cx.verify_masses([3.0, 2.0, 1.0, 2.0]) == [1, 2, 3]
    assert cx.verify_masses([1.0, 2.0, 3.0]) == [0, 1]
    assert cx.verify_masses([3.0, np.nan, 1.0]) == [1, 2]


def test_oracle_loads_are_capped_at_the_actuator():
    loads = cx.context_loads(cx.MASS_GRID)
    max_load = cx.scenario_for({}).actuator.max_load
    assert loads.max() == pytest.approx(max_load) and np.all(np.diff(loads) > 0)
    assert loads[0] == pytest.approx(0.025 * OMEGA**2 * cx.scenario_for({}).damper.radius)


@pytest.fixture(scope="module")
def cycle_run(tmp_path_factory):
    """A tiny per-cycle SAC run trained on the envelope (contexts drawn), context observed."""
    logs = tmp_path_factory.mktemp("logs")
    return Path(train.main(["--algo", "sac", "--seed", "0", "--log-dir", str(logs), "--total-timesteps", "200",
                            "--no-progress", "--eval-freq", "100000", "--eval-episodes", "1", "--checkpoint-freq",
                            "100000", "--hyperparams", "learning_starts=100", "batch_size=32", "--n-envs", "1",
                            "--env", "damper_env/SemiActiveDamperCycle-v0", "--env-kwargs", "contexts=envelope",
                            "observe_context=True"]))


def test_model_env_has_the_grid_context(tmp_path, cycle_run, monkeypatch):
    """The model's env is its run's env_kwargs with ``contexts`` replaced by the context's
    single values: every reset reports the grid context (not an envelope draw)."""
    from agents.evaluation import rollouts

    pt = cx.load_contexts(str(_write(tmp_path, TWO)))[1]
    seen = {}

    def fake(env_id, policy, freqs, in_band, settings, env_kwargs=None, name="policy", params=None):
        seen.update(env_id=env_id, env_kwargs=env_kwargs)
        return rollouts.evaluate_cycle_policy(policy, freqs[:1], in_band[:1], settings, env_kwargs, name, params)

    monkeypatch.setattr(rollouts, "evaluate_policy", fake)
    f, b = cx.context_frequency_grid(quick=True)
    fr = models.evaluate_model(str(cycle_run / "model.zip"), f, b, cx.EvalSettings(duration=0.2, window=0.1), "m",
                               context=pt.given)
    assert seen["env_kwargs"]["contexts"] == pt.given and seen["env_kwargs"]["observe_context"] is True
    assert fr.params["context"] == pt.given
    env = gym.make(seen["env_id"], **seen["env_kwargs"])
    for s in range(3):
        assert env.reset(seed=s)[1]["context"] == pt.full
    # the run itself draws: without the replacement the context would differ
    env0 = gym.make(seen["env_id"], **models.agent_kwargs({"contexts": "envelope", "observe_context": True}))
    assert env0.reset(seed=0)[1]["context"] != pt.full


def test_plan_gives_every_design_its_context(tmp_path, cycle_run):
    """Each task of the plan runs at its context: baselines through env_kwargs['contexts'],
    models through the replacing ``context``; the fixed design is run at every context."""
    pts = cx.load_contexts(str(_write(tmp_path, TWO)))
    cfg = models.check_model_file(cycle_run / "model.zip")
    plan = cx.plan_context_designs(pts, {}, cx.EvalSettings.quick_settings(),
                                   [(cycle_run / "model.zip", "sac", cfg)], report=lambda *_: None)
    for c, p in enumerate(pts):
        tasks = [kw for label, kw in plan.tasks if label.startswith(f"ctx{c}:")]
        for kw in tasks:
            got = kw["context"] if kw["kind"] == "model" else kw["env_kwargs"]["contexts"]
            assert got == p.given
        assert plan.fixed_index in plan.verified[c]
        assert sum(kw["kind"] == "model" for kw in tasks) == 2  # the model and its untrained start
    assert plan.agent_groups == ["sac", "untrained_sac"]  # the per-cycle env is train.py's default


@pytest.mark.smoke
def test_evaluate_contexts_quick_smoke(tmp_path):
    """Smoke: ``evaluate.py --contexts FILE --quick`` with no models writes its files and fields."""
    out = tmp_path / "out"
    s = evaluate.main(["--contexts", str(_write(tmp_path, TWO)), "--quick", "--log-dir", str(tmp_path / "none"),
                       "--out", str(out)])
    for f in ("summary.json", "contexts.csv", "contexts_frequency_response.csv", "contexts.png"):
        assert (out / f).exists(), f
    data = json.loads((out / "summary.json").read_text())
    assert [e["split"] for e in data["contexts"]] == ["nominal", "extrapolation"]
    for e in data["contexts"]:
        assert {"context", "split", "passive_optimum_kg", "passive_optimum_band_peak_m", "rows"} <= set(e)
        names = [r["name"] for r in e["rows"]]
        assert {"passive_optimum", "fixed_design", "scheduled_oracle", "synchronous_modulation"} <= set(names)
        for r in e["rows"]:
            assert {"name", "group", "band_peak_m", "vs_passive_optimum_pct", "vs_fixed_design_pct",
                    "band_peak_stress_pa"} <= set(r)
            assert r["vs_passive_optimum_pct"] >= -1e-9 or r["group"] not in ("passive", "fixed_design")
        opt = e["rows"][0]
        assert opt["band_peak_m"] == e["passive_optimum_band_peak_m"] == min(
            r["band_peak_m"] for r in e["rows"] if r["group"] == "passive")
    env = data["envelope"]
    assert env["fixed_design_kg"] in cx.QUICK_MASS_GRID
    assert env["interpolation"] is None and env["extrapolation"]["n_contexts"] == 1
    assert s["envelope"]["fixed_design_kg"] == env["fixed_design_kg"]
