"""The learning curve of a training run (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_learning_curve"]


def plot_learning_curve(run_dir: Path, passive_return: float | None) -> Path | None:
    """``learning_curve.png`` in the run folder: EvalCallback's mean return against steps, with
    the passive damper's return on the same episodes."""
    path = Path(run_dir) / "evaluations.npz"
    if not path.exists():
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = np.load(path)
    fig, ax = plt.subplots(figsize=(6, 4))
    r = d["results"]
    ax.plot(d["timesteps"], r.mean(1), "o-", label="agent (mean of the evaluation episodes)")
    ax.fill_between(d["timesteps"], r.min(1), r.max(1), alpha=0.2)
    if passive_return is not None:
        ax.axhline(passive_return, color="k", ls="--", label="passive damper, same episodes")
    ax.set_xlabel("training steps")
    ax.set_ylabel("evaluation return")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    out = Path(run_dir) / "learning_curve.png"
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
