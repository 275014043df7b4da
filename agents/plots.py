"""PNG plots of ``evaluate.py`` (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .controllers import CLASSICAL_LAWS  # noqa: E402
from .evaluation.protocol import EvalSettings  # noqa: E402
from .evaluation.rollouts import evaluate_controller, evaluate_passive  # noqa: E402

__all__ = ["make_all", "pareto_plot"]


def _save(fig, path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _grid(axes, legend_fontsize=7) -> None:
    """A legend and a light grid on every axis of ``axes``."""
    for a in axes:
        a.legend(fontsize=legend_fontsize)
        a.grid(alpha=0.3)


def _agent_group(name: str) -> str:
    """'sac_seed3_best' -> 'sac_best'; names without a seed are their own group."""
    parts = name.split("_")
    return "_".join(p for p in parts if not (p.startswith("seed") and p[4:].isdigit()))


def _fr_plot(path, best, sweep, oracle, laws, agents):
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 5), sharey=True)
    for fr in sweep:
        if fr.name != best.name:
            ax.plot(fr.frequencies[fr.in_band], fr.tip_amplitude[fr.in_band] * 1e3, color="0.75", lw=0.8)
    ax.plot([], [], color="0.75", lw=0.8, label="passive 0.1-0.5 kg")
    for a in (ax, ax2):
        a.plot(best.frequencies[best.in_band], best.tip_amplitude[best.in_band] * 1e3, "k", lw=2,
               label=f"passive optimum ({best.params['damper_mass_kg']:.2f} kg)")
    ax.plot(oracle.frequencies[oracle.in_band], oracle.tip_amplitude[oracle.in_band] * 1e3, "k--", label="scheduled oracle")
    for fr in laws.values():
        ax.plot(fr.frequencies[fr.in_band], fr.tip_amplitude[fr.in_band] * 1e3, lw=1.2, label=fr.name)
    # agents: one colour per group (algorithm, final or best), thin lines per seed, bold mean
    groups = {}
    for fr in agents:
        groups.setdefault(_agent_group(fr.name), []).append(fr)
    for k, (g, frs) in enumerate(groups.items()):
        color = f"C{k % 10}"
        for fr in frs:
            ax2.plot(fr.frequencies[fr.in_band], fr.tip_amplitude[fr.in_band] * 1e3, color=color, lw=0.6, alpha=0.5)
        f0 = frs[0].frequencies[frs[0].in_band]
        mean = np.mean([fr.tip_amplitude[fr.in_band] for fr in frs], axis=0) * 1e3
        ax2.plot(f0, mean, color=color, lw=2, label=f"{g} (mean of {len(frs)})")
    ax.set_title("Baselines")
    ax2.set_title("RL agents: seeds (thin) and their mean (bold)")
    for a in (ax, ax2):
        a.set_xlabel("excitation frequency (Hz)")
    _grid((ax, ax2))
    ax.set_ylabel("steady tip amplitude, larger blade (mm)")
    _save(fig, path)


def _bar_plot(path, rows):
    rows = [r for r in rows if r["name"] != "passive_optimum"]
    names = [r["name"] for r in rows]
    vals = [r["band_peak_tip_amplitude_m"] * 1e3 for r in rows]
    err = [r.get("band_peak_std_m", 0.0) * 1e3 for r in rows]
    fig, ax = plt.subplots(figsize=(9, 4.5))
    colors = ["0.6" if n.startswith("passive") else "tab:blue" for n in names]
    ax.bar(range(len(vals)), vals, yerr=err, color=colors, capsize=3)
    ref = min(r["band_peak_tip_amplitude_m"] for r in rows if r["name"].startswith("passive_")) * 1e3
    ax.axhline(ref, color="k", ls="--", lw=1, label="passive optimum")
    ax.set_xticks(range(len(vals)))
    ax.set_xticklabels(names, rotation=60, ha="right", fontsize=7)
    ax.set_ylabel("band-peak tip amplitude (mm)")
    ax.legend()
    _save(fig, path)


def _record(designs, f, settings):
    """Time histories over the window at frequency ``f`` for (label, kind, obj, env_kwargs)."""
    out = []
    for label, kind, obj, kw in designs:
        if kind == "passive":
            _, hist = evaluate_passive(obj, [f], [True], settings, kw, record=0)
        else:
            _, hist = evaluate_controller(obj, [f], [True], settings, kw, record=0)
        out.append((label, hist))
    return out


def _time_plot(path, recs, f):
    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for label, hist in recs:
        t = np.array([h["time"] for h in hist])
        t = t - t[0]
        sel = t <= 0.2
        tip = np.array([h["tip"] for h in hist])  # absolute
        tip = tip - tip.mean(axis=0)
        ax[0].plot(t[sel], tip[sel, 1] * 1e3, label=f"{label} (right)")
        ax[1].plot(t[sel], np.array([h["command"] for h in hist])[sel] / 1e3, label=label)
        fr = np.array([h["friction"] for h in hist])
        ax[2].plot(t[sel], fr[sel, 0] / 1e3, label=f"{label} left")
        ax[2].plot(t[sel], fr[sel, 1] / 1e3, ls="--", label=f"{label} right")
    ax[0].set_ylabel("absolute tip displacement\nabout its window mean (mm)")
    ax[1].set_ylabel("commanded radial load (kN)")
    ax[2].set_ylabel("friction force (kN)")
    ax[2].set_xlabel("time in the steady window (s)")
    ax[0].set_title(f"Steady response at {f:.2f} Hz (passive optimum's resonance)")
    _grid(ax)
    _save(fig, path)


def _hysteresis_plot(path, recs):
    fig, ax = plt.subplots(1, 2, figsize=(10, 4.5))
    for label, hist in recs:
        slip = np.array([h["slip"] for h in hist])
        fr = np.array([h["friction"] for h in hist])
        for j, side in enumerate(("left", "right")):
            ax[j].plot((slip[:, j] - slip[:, j].mean()) * 1e6, fr[:, j] / 1e3, lw=1, label=label)
            ax[j].set_title(f"{side} face")
    for a in ax:
        a.set_xlabel("tangential relative displacement about its mean (um)")
        a.set_ylabel("friction force (kN)")
    _grid(ax)
    _save(fig, path)


def _seed_time_figs(path, f, settings):
    """Seed Figs. 16-19: friction force and energy dissipated on the left and right blade at 0.1 kg."""
    from damper_env.envs.vector import DamperVectorEnv

    venv = DamperVectorEnv(1, max_episode_steps=None, actuation="passive", damper_mass=0.1, start="rest")
    venv.reset(seed=0, options={"excitation_frequency": float(f)})
    n = int(round((0.5 if settings.quick else 1.0) / venv.cfg.control_period))
    t, fr, en = [], [], []
    for _ in range(n):
        _, _, _, _, info = venv.step(np.zeros((1, 1)))
        t.append(info["time"][0])
        fr.append(info["friction_force"][0])
        en.append(info["energy"]["friction"][0])
    t, fr, en = np.array(t), np.array(fr), np.array(en)
    fig, ax = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    for j, side in enumerate(("left", "right")):
        ax[0, j].plot(t, fr[:, j] / 1e3)
        ax[0, j].set_title(f"Fig. {16 + j}: friction force, {side} blade, 0.1 kg")
        ax[0, j].set_ylabel("friction force (kN)")
        ax[1, j].plot(t, en[:, j])
        ax[1, j].set_title(f"Fig. {18 + j}: energy dissipated, {side} blade, 0.1 kg")
        ax[1, j].set_ylabel("cumulative energy (J)")
        ax[1, j].set_xlabel("time from rest (s)")
    for a in ax.ravel():
        a.grid(alpha=0.3)
    fig.suptitle(f"Seed paper's Figs. 16-19 reproduced at {f:.2f} Hz, 120 N/m, start from rest")
    _save(fig, path)


def _seed_mass_figs(path, sweep):
    """Seed Figs. 20-21: energy dissipated and friction force against damper mass."""
    masses = np.array([fr.params["damper_mass_kg"] for fr in sweep])
    idx = [int(np.argmax(np.where(fr.in_band, fr.tip_amplitude, -np.inf))) for fr in sweep]
    energy = np.array([fr.friction_energy_per_cycle[i] for fr, i in zip(sweep, idx)])
    force = np.array([fr.friction_force_amplitude[i] for fr, i in zip(sweep, idx)])
    fig, ax = plt.subplots(1, 2, figsize=(10, 4.2))
    ax[0].plot(masses, energy[:, 0] * 1e3, "o-", label="left")
    ax[0].plot(masses, energy[:, 1] * 1e3, "s-", label="right")
    ax[0].set_ylabel("energy dissipated per cycle (mJ)")
    ax[0].set_title("Fig. 20: energy dissipated vs damper mass")
    ax[1].plot(masses, force[:, 0] / 1e3, "o-", label="left")
    ax[1].plot(masses, force[:, 1] / 1e3, "s-", label="right")
    ax[1].set_ylabel("friction force amplitude (kN)")
    ax[1].set_title("Fig. 21: friction force vs damper mass")
    for a in ax:
        a.set_xlabel("damper mass (kg)")
    _grid(ax, legend_fontsize=None)
    fig.suptitle("At each mass's band-peak frequency, steady state")
    _save(fig, path)


def pareto_plot(path, runs):
    """Band-peak change against the actuator's mean power at the peak, every design of every
    run: ``runs`` is a list of (label, summary rows), e.g. one evaluation per actuation mode.

    A point left of 0 W absorbs energy (dissipative or net-dissipating), right of it the
    actuator drives the blades; lower is better. Agent groups are drawn at their seed mean;
    single seeds are left out, the group row stands for them.
    """
    fig, ax = plt.subplots(figsize=(8, 5.5))
    markers = "osD^v"
    for k, (label, rows) in enumerate(runs):
        mk = markers[k % len(markers)]
        groups = {r["name"] for r in rows if "n_models" in r}
        for r in rows:
            is_seed = "n_models" not in r and _agent_group(r["name"]) in groups
            other_mass = r["name"].startswith("passive_") and r["name"] != "passive_optimum"
            if "actuator_power_at_peak_w" not in r or is_seed or other_mass:
                continue
            y = r.get("vs_passive_optimum_pct_iqm", r["vs_passive_optimum_pct"])
            x = r["actuator_power_at_peak_w"]
            face = "none" if not r.get("dissipative") else None
            ax.scatter([x], [y], marker=mk, s=40, facecolors=face, edgecolors=f"C{k}", color=f"C{k}")
            ax.annotate(r["name"], (x, y), fontsize=6, xytext=(3, 2), textcoords="offset points")
        ax.scatter([], [], marker=mk, color=f"C{k}", label=label)
    ax.axvline(0.0, color="0.5", lw=0.8)
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel("actuator mean power on the blades at the band peak's frequency (W; < 0 absorbs)")
    ax.set_ylabel("band-peak tip amplitude vs passive optimum (%; IQM for agents)")
    ax.set_title("Vibration reduction against actuator power (filled: strictly dissipative)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    _save(fig, path)


def make_all(out: Path, settings: EvalSettings, best, sweep, oracle, laws, agents, rows, best_law, tuned,
             agent_ctrl=None, env_kwargs=None):
    """All plots; ``env_kwargs``: the physics of the baselines (that of the agents)."""
    kw = dict(env_kwargs or {})
    out = Path(out)
    _fr_plot(out / "frequency_response.png", best, sweep, oracle, laws, agents)
    _bar_plot(out / "band_peaks.png", rows)
    f = best.peak_frequency
    designs = [("passive optimum", "passive", best.params["damper_mass_kg"], kw)]
    if best_law is not None:
        designs.append((best_law.name, "ctrl", CLASSICAL_LAWS[best_law.name](**tuned[best_law.name]), kw))
    if agent_ctrl is not None:
        designs.append((agent_ctrl[0].name, "ctrl", agent_ctrl[0], agent_ctrl[1]))
    recs = _record(designs, f, settings)
    _time_plot(out / "time_histories.png", recs, f)
    _hysteresis_plot(out / "hysteresis.png", recs)
    _seed_time_figs(out / "seed_figs16-19.png", f, settings)
    _seed_mass_figs(out / "seed_figs20-21.png", sweep)
