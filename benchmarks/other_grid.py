"""The default run's ten final models on a frequency grid of their own (0.15 Hz steps offset
by 0.05 Hz from the evaluation grid, another start-phase seed), against the passive optimum
of 0.15-0.25 kg on the same grid.

    python benchmarks/other_grid.py
"""
import glob, numpy as np, torch; torch.set_num_threads(1)
from scipy import stats
from agents.model_eval import evaluate_model
from agents.evaluation import EvalSettings, evaluate_passive
f = np.round(np.arange(22.05, 29.0, 0.15), 3); b = np.ones(f.size, bool); st = EvalSettings(seed=777)
ref = min(evaluate_passive(m, f, b, st).band_peak for m in (0.15, 0.2, 0.25))
out = []
for d in sorted(glob.glob("docs/results/models/sac_seed*")):
    fr = evaluate_model(d + "/model.zip", f, b, st, "x"); out.append(100 * (fr.band_peak / ref - 1))
print("grid", f[0], f[-1], len(f), "passive ref mm", round(ref * 1e3, 3))
print("per seed", [round(x, 1) for x in out], "IQM", round(stats.trim_mean(out, 0.25), 1), "worst", round(max(out), 1))
