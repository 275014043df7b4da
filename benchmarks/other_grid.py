"""The default run's ten final models on a frequency grid of their own (0.15 Hz steps offset
by 0.05 Hz from the evaluation grid, another start-phase seed), against the passive optimum
of 0.15-0.25 kg on the same grid.

    python benchmarks/other_grid.py
"""

from __future__ import annotations

import glob
from pathlib import Path

import numpy as np
import torch
from scipy import stats

from agents.evaluation import EvalSettings, evaluate_passive
from agents.model_eval import evaluate_model

ROOT = Path(__file__).resolve().parents[1]


def main():
    torch.set_num_threads(1)
    f = np.round(np.arange(22.05, 29.0, 0.15), 3)
    b = np.ones(f.size, bool)
    st = EvalSettings(seed=777)
    ref = min(evaluate_passive(m, f, b, st).band_peak for m in (0.15, 0.2, 0.25))
    out = []
    for d in sorted(glob.glob(str(ROOT / "docs/results/models/sac_seed*"))):
        fr = evaluate_model(d + "/model.zip", f, b, st, "x")
        out.append(100 * (fr.band_peak / ref - 1))
    print("grid", f[0], f[-1], len(f), "passive ref mm", round(ref * 1e3, 3))
    print("per seed", [round(x, 1) for x in out], "IQM", round(stats.trim_mean(out, 0.25), 1),
          "worst", round(max(out), 1))


if __name__ == "__main__":
    main()
