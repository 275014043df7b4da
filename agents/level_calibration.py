"""The level calibration of the nominal lookup table (``feedforward="adaptive_lookup"``).

    python -m agents.level_calibration        # writes damper_env/envs/data/lookup_level_calibration.json (about 2 min)

At the nominal point, the table (``damper_env/envs/data/lookup_schedules.json``) is played
with every load times r and the actuator's ceiling times r, at each ratio of ``RATIOS`` and
each frequency of ``FREQUENCIES``, through the evaluation protocol's 3 s from the settled
start; the calibration is the larger blade's 1x tip amplitude (from the per-cycle features),
averaged over the cycles of the last 1 s. By homogeneity this is the response family that the
level-adaptive table inverts (``damper_env.envs.feedforward.LevelAdaptiveTable``). A ceiling
below the actuator's range is the env's ``clip_load``; above it (r > 1) the actuator's
``max_load`` is scaled in the physics instead, so that the same loads are played unclipped.

The frequencies are 0.02 Hz apart on half-hundredths of a Hz (22.405, 22.425, ...), so none of
them is on the evaluation grid, on the envelope grid or on the lookup table's second grid.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from damper_env.envs.cycle_batch import CONTROL_PERIOD
from damper_env.envs.cycle_vector import DamperCycleVectorEnv
from damper_env.envs.feedforward import (
    LEVEL_CALIBRATION_PATH,
    LOOKUP_TABLE_PATH,
    feedforward_table,
    scaled_actions,
)

from .evaluation import EvalSettings

__all__ = ["RATIOS", "FREQUENCIES", "calibrate", "main"]

#: load ratios r of the calibration (the inversion clamps outside them)
RATIOS = (0.3, 0.4, 0.55, 0.7, 0.85, 1.0, 1.2, 1.45, 1.75, 2.1, 2.6, 3.5, 5.0)
#: calibration frequencies, Hz (disjoint from every evaluation grid: see the module docstring)
FREQUENCIES = tuple(round(22.405 + 0.02 * k, 3) for k in range(140))


def _amplitudes(ratio: float, freqs: np.ndarray, settings: EvalSettings) -> np.ndarray:
    """The larger blade's mean 1x tip amplitude (m) over the last ``settings.window`` s at each of ``freqs``."""
    n = freqs.size
    probe = DamperCycleVectorEnv(num_envs=1, max_episode_steps=None)
    max_load = probe.batch.sim.max_load
    kw = {} if ratio <= 1.0 else {"physics": {"actuator": {"max_load": max_load * ratio}}}
    venv = DamperCycleVectorEnv(num_envs=n, max_episode_steps=None, **kw)
    venv.reset_many([settings.seed] * n, [{"excitation_frequency": float(f)} for f in freqs])
    b = venv.batch
    table = feedforward_table("lookup", b.harmonics, b.action_for_schedule)
    acts = table(freqs)
    if ratio <= 1.0:
        acts = scaled_actions(acts, np.full(n, ratio))
    n_steps = int(round(settings.duration / CONTROL_PERIOD))
    k_lo = n_steps - int(round(settings.window / CONTROL_PERIOD))
    total, count = np.zeros(n), np.zeros(n)
    rows = np.arange(n)
    while rows.size:
        if ratio <= 1.0:
            b.clip_load[rows] = ratio * max_load
        b.play(acts[rows], rows)
        amp = b.tip_amplitude_1x(rows)
        late = (b.k[rows] - b.steps[rows]) >= k_lo  # the cycle started inside the window
        total[rows[late]] += amp[late]
        count[rows[late]] += 1
        rows = rows[b.k[rows] < n_steps]
    return total / count


def calibrate(ratios=RATIOS, frequencies=FREQUENCIES, settings: EvalSettings | None = None) -> dict:
    """The calibration's arrays (``ratios``, ``frequencies_hz``, ``amplitude_m``: ratios x frequencies)."""
    settings = settings or EvalSettings()
    freqs = np.asarray(frequencies, float)
    amp = [_amplitudes(float(r), freqs, settings).tolist() for r in ratios]
    return {"ratios": [float(r) for r in ratios], "frequencies_hz": freqs.tolist(), "amplitude_m": amp}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    ap.add_argument("--out", default=str(LEVEL_CALIBRATION_PATH))
    args = ap.parse_args(argv)
    t0 = time.time()
    out = calibrate()
    out = {"table": LOOKUP_TABLE_PATH.name, "protocol": {"duration_s": EvalSettings().duration,
                                                        "window_s": EvalSettings().window,
                                                        "start_phase_seed": EvalSettings().seed},
           "command": "python -m agents.level_calibration", **out, "wall_time_s": round(time.time() - t0, 1)}
    if not all(math.isfinite(a) and a > 0 for row in out["amplitude_m"] for a in row):
        raise RuntimeError("a calibration amplitude is not a positive finite number")
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {args.out} in {out['wall_time_s']} s")
    return out


if __name__ == "__main__":
    main()
