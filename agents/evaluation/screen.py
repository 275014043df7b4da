"""The per-frequency oracles pre-screened by harmonic balance (``damper_env.hbm``).

The scheduled synchronous oracle picks, at each frequency, the best of the synchronous
law's 432 tuning candidates (6 means x 6 amplitudes x 12 phases); the scheduled passive
oracle the best of 23 constant loads. Marching every candidate in time at every frequency
was most of ``evaluate.py``'s time. Here the HBM ranks them instead, and only the best
``MARCH`` of each frequency are marched (``plan``): the reported row is still the time
march, the best of those, so the HBM only decides which candidates are worth marching.

Each candidate's HBM value is the larger tip amplitude of the member of a stuck family
nearest the passive orbit's sliders (``schedule_evaluator(family=False)``: 2-4x faster
than ``steady_state``'s choice, and a ranking, not a result). The 23 constant loads are
all solved at every frequency (their landscape has several minima off resonance). The
synchronous grid is walked, frequency after frequency in increasing order: from the
previous frequency's ``KEEP`` best (a continuation), from the tuned law's candidate, and
every ``plan.RESEED``-th frequency from 8 coarse grid points, each walk moves to the best
of its grid neighbours (one step along each axis; the phase axis is cyclic) until none is
better. Against the exhaustive time march of the evaluation before issue 19 the kept
candidates held its choice at 46 of 48 frequencies (ranks 0-4); the marched best then
decides. ``benchmarks/evaluate_screen.py`` compares the whole evaluation with that one.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["KEEP", "MARCH", "grid_of", "screen", "synchronous_schedule", "constant_schedule", "run_screen"]

#: candidates the screen keeps per frequency (and the next frequency's walk starts from)
KEEP = 12
#: of those, the best marched in time per frequency, by oracle
MARCH = {"synchronous": 5, "constant": 3}


def grid_of(candidates, keys):
    """(axes, index): the sorted values of each key of the candidate dicts, and each candidate's
    grid index tuple; the candidates must be the full product of the axes."""
    axes = [sorted({float(c[k]) for c in candidates}) for k in keys]
    index = [tuple(ax.index(float(c[k])) for ax, k in zip(axes, keys)) for c in candidates]
    if len(set(index)) != len(candidates) or len(candidates) != math.prod(len(a) for a in axes):
        raise ValueError(f"the candidates are not the full grid of {keys}")
    return axes, index


def synchronous_schedule(p: dict) -> dict:
    """The HBM schedule of the synchronous law N0 + A cos(theta + phi)."""
    a, ph = p["amplitude"], p["phase"]
    return {"mean": p["mean"], "cos": [a * math.cos(ph)], "sin": [-a * math.sin(ph)]}


def constant_schedule(p: dict, max_load: float = math.inf) -> dict:
    """The HBM schedule of a constant load, clipped to the actuator's range as the env clips
    its action (the largest oracle load, 0.6 kg's centrifugal load, is 1 ulp above it)."""
    return {"mean": min(p["load"], max_load), "cos": [], "sin": []}


def _neighbours(ix, shape, cyclic):
    for d in range(len(shape)):
        for step in (-1, 1):
            j = ix[d] + step
            if cyclic[d]:
                j %= shape[d]
            elif not 0 <= j < shape[d]:
                continue
            yield ix[:d] + (j,) + ix[d + 1 :]


def screen(candidates, keys, cyclic, to_schedule, freqs, hbm_kwargs, starts=(), keep=KEEP, exhaustive=False,
           every=1, fixed=()):
    """At each frequency of ``freqs`` (walked in increasing order), the ``keep`` candidates with
    the smallest HBM tip amplitude (larger blade) that the grid walk found.

    Returns ``(best, values, solves)``: ``best[i]`` the candidate indices at ``freqs[i]``, best
    first; ``values[i]`` their HBM amplitudes (m); ``solves`` the HBM solves made.
    The walk starts from the previous frequency's kept candidates, from ``fixed`` at every
    frequency and from ``starts`` at every ``every``-th one (the first included);
    ``exhaustive``: solve every candidate instead. Each is
    the HBM member nearest the passive orbit's sliders (``schedule_evaluator(family=False)``)."""
    from damper_env.hbm.oracle import schedule_evaluator

    axes, index = grid_of(candidates, keys)
    shape = tuple(len(a) for a in axes)
    at = {ix: i for i, ix in enumerate(index)}
    freqs = np.asarray(freqs, float)
    best = [None] * freqs.size
    values = [None] * freqs.size
    solves = 0
    prev = []
    for n, i in enumerate(np.argsort(freqs, kind="stable")):
        solve = schedule_evaluator(float(freqs[i]), family=False, **hbm_kwargs)
        seeds = [index[s] for s in fixed] + [index[p] for p in prev]
        if n % every == 0:
            seeds += [index[s] for s in starts]
        if exhaustive:
            seeds = list(index)
        memo = _walk(lambda ix, solve=solve: solve(to_schedule(candidates[at[ix]])), seeds, shape, cyclic)
        solves += len(memo)
        ranked = sorted(memo, key=memo.get)[:keep]
        best[i] = [at[ix] for ix in ranked]
        values[i] = [memo[ix] for ix in ranked]
        prev = best[i]
    return best, values, solves


def _walk(solve, seeds, shape, cyclic) -> dict:
    """{grid index: HBM amplitude} of every point the descent from each seed solved."""
    memo = {}

    def value(ix):
        if ix not in memo:
            sol = solve(ix)
            memo[ix] = sol.max_tip_amplitude if sol.converged else math.inf
        return memo[ix]

    for ix in dict.fromkeys(seeds):
        v = value(ix)
        while True:
            nb = min(_neighbours(ix, shape, cyclic), key=value)
            if value(nb) >= v:
                break
            ix, v = nb, value(nb)
    return memo


def run_screen(kind: str, candidates, freqs, env_kwargs, starts=(), keep=KEEP, every=1, fixed=()):
    """``screen`` for the synchronous law's candidates (``kind="synchronous"``) or the
    constant loads (``kind="constant"``, candidates ``{"load": N}``) in the physics of
    ``env_kwargs``; the unit of work of ``evaluate.py``'s screen tasks."""
    from ..schedule_oracle import hbm_arguments
    from .models import physics_kwargs

    hk = hbm_arguments(physics_kwargs(env_kwargs or {}))
    if kind == "synchronous":
        return screen(candidates, ("mean", "amplitude", "phase"), (False, False, True), synchronous_schedule, freqs,
                      hk, starts, keep, every=every, fixed=fixed)
    if kind == "constant":
        from .protocol import scenario_for

        p_max = scenario_for(physics_kwargs(env_kwargs or {})).actuator.max_load
        return screen(candidates, ("load",), (False,), lambda p: constant_schedule(p, p_max), freqs, hk, starts, keep,
                      exhaustive=True)
    raise ValueError(f"kind={kind!r} must be 'synchronous' or 'constant'")
