"""Provenance of a training run: library versions and the git state of the checkout."""

from __future__ import annotations

import subprocess
import sys
from importlib import metadata
from pathlib import Path

__all__ = ["versions", "git_state"]


def _dist_version(name: str):
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def versions() -> dict:
    import stable_baselines3
    import torch

    import damper_env

    out = {"damper_env": damper_env.__version__, "stable_baselines3": stable_baselines3.__version__,
           "torch": str(torch.__version__), "python": sys.version.split()[0]}
    for name in ("gymnasium", "numpy", "scipy", "numba", "ray"):
        out[name] = _dist_version(name)
    contrib = _dist_version("sb3-contrib")  # the optional extra (train.py --algo crossq or tqc)
    if contrib is not None:
        out["sb3_contrib"] = contrib
    return out


def git_state(path: Path | None = None) -> dict | None:
    """``{"commit": sha, "dirty": bool}`` of the checkout holding this package, or None if not a git checkout."""
    root = Path(path) if path is not None else Path(__file__).resolve().parents[2]
    try:
        sha = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                             timeout=10)
        if sha.returncode != 0:
            return None
        status = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                                capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    return {"commit": sha.stdout.strip(), "dirty": bool(status.stdout.strip()) if status.returncode == 0 else None}
