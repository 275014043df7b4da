"""The training objective against the metric at the nominal point (issue 23, acceptance 4):
where the plain SAC default beats the lookup table on the return it is trained on, and
where the table beats it on the band peak.

    python benchmarks/objective_mismatch.py [--out benchmarks/results_objective_mismatch.json]   # about 1 min

At each frequency of a grid through the resonance, one training episode of the default's
per-cycle env (48 decisions from the settled passive start, ``stress_weight=1``, the reset
seed fixed) is played by the lookup table (``feedforward``'s table, ``ScheduleTablePolicy``)
and by each of the ten committed nominal-only SAC models (``docs/results/models/sac_seed*``).
The return is split into its tip and root-stress terms (``info["reward_vibration"]``,
``info["reward_stress"]``), and into the first 24 decisions (the transient from the passive
start) and the last 24. Beside it, the steady tip amplitude of each controller at that
frequency from ``docs/results/screened/frequency_response.csv`` (the 3 s protocol, the last
1 s): the band peak is the maximum of that over the band, the return a mean over episodes.
"""

from __future__ import annotations

import argparse
import csv
import json
import time
from pathlib import Path

import numpy as np

from damper_env.envs.config import TIP_REF

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "docs" / "results" / "models"
SCREENED = ROOT / "docs" / "results" / "screened" / "frequency_response.csv"
FREQS = (22.6, 23.0, 23.3, 23.5, 23.7, 23.9, 24.2, 24.6, 25.4, 27.0)
SEED = 3


def episode_terms(policy, freqs, env_kwargs) -> dict:
    """Per frequency: the episode's tip and stress terms, first and second half, summed."""
    from damper_env.envs import DamperCycleVectorEnv

    n = len(freqs)
    venv = DamperCycleVectorEnv(num_envs=n, max_episode_steps=None, **env_kwargs)
    venv.reset_many([SEED] * n, [{"excitation_frequency": float(f)} for f in freqs])
    obs = venv.observe()
    vib = np.zeros((2, n))
    strs = np.zeros((2, n))
    blades = np.zeros((n, 2))  # each blade's tip term over the second half, -ms / TIP_REF^2 summed
    pol = policy(venv)
    for k in range(48):
        obs, _, _, _, info = venv.step(pol(obs))
        vib[k // 24] += info["reward_vibration"]
        strs[k // 24] += info["reward_stress"]
        if k >= 24:
            blades -= np.asarray(info["mean_square_tip"]) / TIP_REF**2
    return {"tip_first_half": vib[0], "tip_second_half": vib[1], "stress_first_half": strs[0],
            "stress_second_half": strs[1], "return": vib.sum(0) + strs.sum(0),
            "tip_second_half_left": blades[:, 0], "tip_second_half_right": blades[:, 1]}


def steady_tips(column: str = "tip_amplitude_m") -> dict:
    """{design name: {frequency: steady tip amplitude m}} of the screened evaluation (the larger
    blade's, or ``tip_left_m`` / ``tip_right_m``)."""
    out: dict = {}
    with SCREENED.open() as fh:
        for r in csv.DictReader(fh):
            out.setdefault(r["name"], {})[round(float(r["frequency_hz"]), 3)] = float(r[column])
    return out


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results_objective_mismatch.json"))
    args = ap.parse_args(argv)
    import torch
    import yaml
    from stable_baselines3 import SAC

    from agents.policies import ScheduleTablePolicy, sb3_policy
    from agents.schedule_oracle import LOOKUP_PATH, load_table

    torch.set_num_threads(1)
    t0 = time.time()
    kw = yaml.safe_load((MODELS / "sac_seed0" / "config.yml").read_text())["env_kwargs"]
    kw = {k: v for k, v in kw.items() if k != "resonance_fraction"}  # the frequency is set per episode
    table = load_table(LOOKUP_PATH)
    res = {"table": episode_terms(lambda v: ScheduleTablePolicy(table, v), FREQS, kw)}
    seeds = sorted(MODELS.glob("sac_seed*/model.zip"))
    per_seed = [episode_terms(lambda v, p=p: sb3_policy(SAC.load(str(p), device="cpu")), FREQS, kw) for p in seeds]
    res["sac_median"] = {k: np.median([s[k] for s in per_seed], axis=0) for k in per_seed[0]}
    out = {"frequencies_hz": list(FREQS), "reset_seed": SEED, "env_kwargs": kw, "sac_models": len(seeds),
           "designs": {}}
    for name, r in res.items():
        out["designs"][name] = {k: [float(x) for x in v] for k, v in r.items()}
    for column, key in (("tip_amplitude_m", "steady_tip_m"), ("tip_left_m", "steady_tip_left_m"),
                        ("tip_right_m", "steady_tip_right_m")):
        tips = steady_tips(column)
        out["designs"]["table"][key] = [tips["optimal_schedule_table"].get(round(f, 3)) for f in FREQS]
        rows = [tips[f"sac_seed{i}"] for i in range(len(seeds)) if f"sac_seed{i}" in tips]  # the seeds' median
        out["designs"]["sac_median"][key] = [float(np.median([r[round(f, 3)] for r in rows]))
                                             if all(round(f, 3) in r for r in rows) else None for f in FREQS]
    t, s = out["designs"]["table"], out["designs"]["sac_median"]
    print(" f (Hz) | return: table, SAC median | tip terms 2nd half | stress 2nd half | steady tip mm: table, SAC"
          " | steady L/R mm: table; SAC")
    for i, f in enumerate(FREQS):
        tip = lambda d, i=i: "–" if d["steady_tip_m"][i] is None else f"{d['steady_tip_m'][i] * 1e3:.3f}"  # noqa: E731
        print(f"{f:6.2f} | {t['return'][i]:7.2f} {s['return'][i]:7.2f} | {t['tip_second_half'][i]:7.2f} "
              f"{s['tip_second_half'][i]:7.2f} | {t['stress_second_half'][i]:7.2f} {s['stress_second_half'][i]:7.2f} | "
              f"{tip(t)} {tip(s)} | {t['steady_tip_left_m'][i] * 1e3:.2f}/{t['steady_tip_right_m'][i] * 1e3:.2f}; "
              f"{s['steady_tip_left_m'][i] * 1e3:.2f}/{s['steady_tip_right_m'][i] * 1e3:.2f}")
    out["wall_time_s"] = round(time.time() - t0, 1)
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {args.out} in {out['wall_time_s']} s")
    return out


if __name__ == "__main__":
    main()
