"""The passive sweep by HBM: the evaluation's grid, the CLI, and the optimum against time marching."""

from __future__ import annotations

import json

import numpy as np

from damper_env.hbm.__main__ import main
from damper_env.hbm.design import PASSIVE_MASSES, evaluation_grid, passive_sweep
from damper_env.hbm.verify import time_response


def test_grid_and_masses_are_the_evaluations():
    from agents.evaluation import PASSIVE_MASSES as masses
    from agents.evaluation import frequency_grid

    f, b = frequency_grid()
    g, c = evaluation_grid()
    np.testing.assert_array_equal(f, g)
    np.testing.assert_array_equal(b, c)
    assert PASSIVE_MASSES == masses


def test_optimum_against_time_marching():
    """0.2 kg has the lowest band peak of 0.15 / 0.2 / 0.25 kg in both methods."""
    freqs = np.round(np.arange(23.3, 23.95, 0.1), 2)
    res = passive_sweep((0.15, 0.2, 0.25), frequencies=freqs)
    assert res.optimum.damper_mass == 0.2
    td = {}
    for d in res.designs:
        f = d.peak_frequency
        td[d.damper_mass] = max(time_response(x, damper_mass=d.damper_mass)["tip_amplitude"].max()
                                for x in (f - 0.1, f, f + 0.1))
        assert abs(d.band_peak / td[d.damper_mass] - 1) < 0.01
    assert min(td, key=td.get) == 0.2


def test_cli_sweep(tmp_path, capsys):
    out = tmp_path / "sweep.json"
    assert main(["--sweep", "--masses", "0.2", "0.3", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "passive optimum: 0.200 kg" in text
    data = json.loads(out.read_text())
    assert [d["damper_mass_kg"] for d in data["designs"]] == [0.2, 0.3]
    assert main(["--sweep", "--masses", "-1"]) == 2
    assert "damper_mass=-1.0 is outside" in capsys.readouterr().err
