"""The per-cycle env's ``feedforward``: a load-schedule table indexed by the excitation
frequency, on which the agent's action is a residual.

A table maps frequencies (Hz) to load schedules ``{"mean": N, "cos": [N, ...], "sin": [N, ...]}``
(``SemiActiveDamperCycleEnv``, Action Space). At each decision the env plays

    clip(table action at the nearest table frequency + clip(agent action, -1, 1), -1, 1)

so the zero action plays the table, and an agent learns a feedback correction around a
model-based feedforward. ``feedforward="lookup"`` is the committed table ``data/lookup_schedules.json``:
the ``optimal_periodic_schedule`` oracle of the nominal point at 30 frequencies off the
evaluation grid (``python -m agents.schedule_oracle --lookup``), the table that the
``optimal_schedule_table`` row of ``evaluate.py`` plays open loop.

``feedforward="adaptive_lookup"`` plays the same table scaled to the response level
(``LevelAdaptiveTable``): every ``LEVEL_EVERY`` cycles the env estimates the excitation level
from the blades' 1x response and scales the table's loads, and the actuator's ceiling, by it.
``feedforward="gain_lookup"`` lets the agent set that gain instead: its action is the one
number ``gain_for_action`` maps to g, and each decision plays the table times g.
``feedforward="identify_lookup"`` (``ContextIdentifyingTable``) plays the nominal table for
``ID_CYCLES`` decisions, estimates the context (excitation level, mu, contact stiffness) from
the observations of those cycles with ``ContextEstimator``, and then plays the table of its
library nearest to the estimate, scaled to the estimated level. Its library holds the nominal table
and tables across mu at k = 1e8 N/m; ``feedforward="identify_lookup_mu_k"`` is the same controller
with tables at a lower contact stiffness too, and ``feedforward="identify_lookup_dense"`` with
tables at the envelope's stiffest contact and between the soft ones in mu too (``LIBRARIES``).
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..physics.params import ScenarioParams
from .contexts import nominal_context

__all__ = ["LOOKUP_TABLE_PATH", "LEVEL_CALIBRATION_PATH", "CONTEXT_ESTIMATOR_PATH", "LIBRARY_DIR", "FEEDFORWARD_NAMES",
           "FeedforwardTable", "LevelAdaptiveTable", "ContextEstimator", "ContextIdentifyingTable", "ID_CYCLES",
           "load_context_estimator", "load_library", "LIBRARIES",
           "load_schedule_table", "schedule_table", "feedforward_table", "fixed_gain_table", "gain_for_action",
           "scaled_actions", "load_level_calibration", "schedule_waveform", "clipped_schedule", "feasible_schedule",
           "RESIDUAL_KWARGS"]

#: the per-cycle env's arguments that make its action a residual on a table: without them it plays
#: the bare action (training's passive reference drops them)
RESIDUAL_KWARGS = ("feedforward", "residual_scale", "residual_gain")

#: the nominal lookup table (its rows: frequency_hz, schedule_N), written by agents.schedule_oracle --lookup
LOOKUP_TABLE_PATH = Path(__file__).with_name("data") / "lookup_schedules.json"
#: the level calibration of the nominal table, written by ``python -m agents.level_calibration``
LEVEL_CALIBRATION_PATH = Path(__file__).with_name("data") / "lookup_level_calibration.json"
#: the context estimator of ``identify_lookup``, written by ``python -m agents.context_estimator``
CONTEXT_ESTIMATOR_PATH = Path(__file__).with_name("data") / "context_estimator.json"
#: the library of ``identify_lookup``: optimal-schedule tables at contexts off the evaluation grid,
#: written by ``python -m agents.schedule_oracle --library``
LIBRARY_DIR = Path(__file__).with_name("data") / "library"
#: the named tables that ``feedforward`` accepts (``adaptive_lookup``: the same table, level-adaptive)
FEEDFORWARD_NAMES = {"lookup": LOOKUP_TABLE_PATH, "adaptive_lookup": LOOKUP_TABLE_PATH, "gain_lookup": LOOKUP_TABLE_PATH,
                     "identify_lookup": LOOKUP_TABLE_PATH, "identify_lookup_mu_k": LOOKUP_TABLE_PATH,
                     "identify_lookup_dense": LOOKUP_TABLE_PATH, "identify_lookup_low_mu": LOOKUP_TABLE_PATH}
#: the identifying tables' libraries besides the nominal table: the file names (in LIBRARY_DIR,
#: without ``.json``) of each name's tables. A name's library never changes once models are trained
#: on it; a larger library is a new name. ``identify_lookup``: mu 0.3-0.6 at k = 1e8 N/m.
#: ``identify_lookup_mu_k`` adds mu 0.3, 0.45 and 0.6 at k = 0.5e8 N/m, the envelope's softest
#: contact (its edge; no context of the evaluation grid has it), where the tables at 1e8 N/m fell
#: furthest short of the context's optimum, and it chooses with LIBRARY_DOWN_FACTOR and
#: LIBRARY_STIFFER_FACTOR. ``identify_lookup_dense`` adds mu 0.38 at 0.5e8 N/m (between the soft
#: tables, where a soft contact of mu 0.36 fell back on the nominal table) and mu 0.3, 0.45 and
#: 0.6 at 2e8 N/m, the envelope's stiffest contact (none before: contacts at 1.5-2e8 N/m played
#: the 1e8 N/m tables). ``identify_lookup_low_mu`` adds mu 0.25, the envelope's lowest, at each of
#: the three stiffnesses (the lowest table before was mu 0.3: held-out contexts of mu 0.26 came
#: closest to issue 18's bar, and mu 0.2 outside the envelope played a table above the optimum)
_MU_K1 = ("a200_mu030_k1.0e8", "a200_mu040_k1.0e8", "a200_mu050_k1.0e8", "a200_mu060_k1.0e8")
_MU_K = _MU_K1 + ("a200_mu030_k5.0e7", "a200_mu045_k5.0e7", "a200_mu060_k5.0e7")
_DENSE = _MU_K + ("a200_mu038_k5.0e7", "a200_mu030_k2.0e8", "a200_mu045_k2.0e8", "a200_mu060_k2.0e8")
LIBRARIES = {"identify_lookup": _MU_K1, "identify_lookup_mu_k": _MU_K,
             "identify_lookup_dense": _DENSE,
             "identify_lookup_low_mu": _DENSE + ("a200_mu025_k1.0e8", "a200_mu025_k5.0e7", "a200_mu025_k2.0e8")}
#: ``feedforward="gain_lookup"``: the agent's action is one number a in [-1, 1], the table's gain
#: g = GAIN_ACTION_MIN ** ((1 - a) / 2), log-uniform over [GAIN_ACTION_MIN, 1]
GAIN_ACTION_MIN = 0.1
#: the level-adaptive table: its gain is re-estimated every LEVEL_EVERY cycles from the mean
#: 1x amplitude of the last LEVEL_AVERAGE cycles, and kept in [LEVEL_GAIN_MIN, LEVEL_GAIN_MAX]
LEVEL_EVERY = 8
LEVEL_AVERAGE = 3
LEVEL_GAIN_MIN = 0.05
LEVEL_GAIN_MAX = 1.0


def load_schedule_table(path) -> dict:
    """{frequency Hz: schedule dict} of a table file (its ``rows``' ``frequency_hz`` and ``schedule_N``)."""
    return _schedule_rows(json.loads(Path(path).read_text()))


def _schedule_rows(data: dict) -> dict:
    return {float(r["frequency_hz"]): r["schedule_N"] for r in data["rows"]}


@dataclass(frozen=True, eq=False)
class FeedforwardTable:
    """A table's frequencies (Hz, ascending) and their actions (n, n_act), float64."""

    frequencies: np.ndarray
    actions: np.ndarray

    def __call__(self, frequency) -> np.ndarray:
        """The actions at the nearest table frequency of each of ``frequency`` (Hz; the lower one at an
        exact tie; a frequency on a midpoint such as 23.1 Hz between 23.05 and 23.15 is no exact tie
        in float64, and takes the upper entry there)."""
        return self.actions[self.entry(frequency)]

    def entry(self, frequency) -> np.ndarray:
        """The index of the nearest table frequency of each of ``frequency`` (Hz), as ``__call__`` picks it."""
        f = np.atleast_1d(np.asarray(frequency, float))
        return np.abs(f[:, None] - self.frequencies[None, :]).argmin(axis=1)


def _check_schedule(name: str, f, sched, harmonics: int) -> None:
    if not isinstance(sched, dict) or "mean" not in sched or set(sched) - {"mean", "cos", "sin"}:
        raise ValueError(f"{name}[{f}] = {sched!r:.80} must be a dict with 'mean' and optional 'cos', 'sin' (N)")
    cos, sin = sched.get("cos", []), sched.get("sin", [])
    if max(len(cos), len(sin)) > harmonics:
        raise ValueError(f"{name}[{f}] has harmonics beyond the env's: {max(len(cos), len(sin))} terms, at most "
                         f"harmonics={harmonics}")
    if len(cos) != len(sin):
        raise ValueError(f"{name}[{f}]: 'cos' and 'sin' must have the same length; got {len(cos)} and {len(sin)}")
    for v in (sched["mean"], *cos, *sin):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"{name}[{f}] = {sched!r:.80}: every load must be a finite number of N")


def schedule_table(value, harmonics: int, action_for_schedule, name: str = "table") -> FeedforwardTable:
    """A table {frequency Hz: {"mean", "cos", "sin"}} (N) checked, as its ascending frequencies
    and their actions ``action_for_schedule(mean, cos, sin)``, unclipped. String keys (as YAML
    or JSON give them) are frequencies too. Errors name the table as ``name``."""
    if not isinstance(value, dict) or not value:
        raise ValueError(f"{name} must be a non-empty dict {{frequency Hz: schedule}}, got {value!r:.80}")
    rows = []
    for f, sched in value.items():
        try:
            hz = float(f)
        except (TypeError, ValueError):
            hz = math.nan
        if isinstance(f, bool) or not (math.isfinite(hz) and hz > 0):
            raise ValueError(f"{name} frequency {f!r} must be a positive finite number of Hz")
        _check_schedule(name, f, sched, harmonics)
        rows.append((hz, action_for_schedule(sched["mean"], sched.get("cos", ()), sched.get("sin", ()))))
    rows.sort(key=lambda r: r[0])
    freqs = np.array([r[0] for r in rows])
    if np.any(np.diff(freqs) == 0):
        raise ValueError(f"{name} has a repeated frequency: {freqs.tolist()}")
    return FeedforwardTable(freqs, np.array([r[1] for r in rows], float))


@dataclass(frozen=True, eq=False)
class LevelAdaptiveTable(FeedforwardTable):
    """The nominal table scaled to the response level, blind to the context.

    Zero-gap contacts on a linear structure are homogeneous in (excitation, load): at an
    excitation level lambda (relative to the nominal one), the table's loads times g with the
    actuator's ceiling times g give the nominal response to the table scaled by r = g / lambda
    (ceiling r max_load), times lambda. The calibration holds that nominal response,
    ``amplitude[j, i]`` (m: the larger blade's 1x tip amplitude in steady state) at ``ratios[j]``
    and ``cal_frequencies[i]``. Under gain g the env measures A; A / g = R(r) / r, decreasing in
    r, gives r and so lambda = g / r (``level``), and the next gain is lambda, clipped to
    [LEVEL_GAIN_MIN, LEVEL_GAIN_MAX]. The ceiling LEVEL_GAIN_MAX = 1: above the nominal level the
    actuator's own limit binds, the calibrated family no longer holds, and a gain above 1 runs
    away at 23.2 Hz (the scaled load saturates and the response stays high); the nominal table
    does well there anyway (``benchmarks/lookup_contexts.py``).

    The calibration is interpolated in frequency only between calibration frequencies that share
    the query's nearest table entry: the response jumps where the table switches entries (at
    the midpoints between them, which the 0.1 Hz grids hit), and a blend across the jump is
    neither entry's. Other contexts (mu, contact stiffness) are not on the family: the
    estimate is then the level of the nominal-mu response that matches, not a measurement of mu.
    """

    cal_frequencies: np.ndarray = None
    ratios: np.ndarray = None
    amplitude: np.ndarray = None
    #: a gain held from the reset's first decision instead of the estimate (``fixed_gain_table``:
    #: the best such gain per context is the oracle of what level adaptation can buy)
    fixed_gain: float | None = None
    #: the agent sets the gain (``feedforward="gain_lookup"``): no estimate
    learned: bool = False

    @property
    def initial_gain(self) -> float:
        """The gain of the first decisions after a reset (1: the nominal table)."""
        return 1.0 if self.fixed_gain is None else self.fixed_gain

    def level(self, frequency, amplitude, gain, previous=1.0) -> np.ndarray:
        """The excitation level lambda (relative to the nominal) that explains the 1x amplitude
        ``amplitude`` (m) measured under ``gain`` at ``frequency`` (Hz); arrays of one length.

        R(r) / r is decreasing in r at most frequencies, but not everywhere: at the table's
        saturated entries (22.95-23.15 Hz) it rises again between r = 1 and 1.45, where the
        heavier load sticks the damper. Of the ratios that explain the measurement (the crossings
        of the piecewise-linear log R(r)/r with log(A/g)), the one nearest (in log r) to
        gain / ``previous`` (the last estimate, the ratio the gain was set for) is taken; a
        measurement outside the calibrated range takes the nearest end."""
        f = np.atleast_1d(np.asarray(frequency, float))
        g = np.broadcast_to(np.asarray(gain, float), f.shape)
        prev = np.broadcast_to(np.asarray(previous, float), f.shape)
        y = np.log(np.maximum(np.atleast_1d(np.asarray(amplitude, float)), 1e-300) / g)
        entry = self.entry(f)
        cal_entry = self.entry(self.cal_frequencies)
        log_r = np.log(self.ratios)
        out = np.empty(f.size)
        for i in range(f.size):
            sel = np.flatnonzero(cal_entry == entry[i])
            if sel.size == 0:
                sel = np.arange(self.cal_frequencies.size)
            ly = _interp_linear(f[i], self.cal_frequencies[sel], np.log(self.amplitude[:, sel])) - log_r
            out[i] = g[i] / math.exp(_nearest_crossing(log_r, ly, y[i], math.log(g[i] / prev[i])))
        return out

    def next_gain(self, frequency, amplitude, gain, previous=1.0) -> tuple[np.ndarray, np.ndarray]:
        """(the level estimate, the gain for the next cycles: the level clipped to
        [LEVEL_GAIN_MIN, LEVEL_GAIN_MAX])."""
        if self.fixed_gain is not None:
            g = np.full(np.size(frequency), self.fixed_gain)
            return g, g
        lam = self.level(frequency, amplitude, gain, previous)
        return lam, np.clip(lam, LEVEL_GAIN_MIN, LEVEL_GAIN_MAX)


def _interp_linear(x: float, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Each row of ``ys`` (rows x len(xs)) at ``x``: linear between the two nearest ``xs`` (which
    may both lie on one side: then extrapolated linearly), or the one value if there is one."""
    if xs.size == 1:
        return ys[:, 0].copy()
    k = np.argsort(np.abs(xs - x), kind="stable")[:2]
    (x0, x1), (y0, y1) = xs[k], (ys[:, k[0]], ys[:, k[1]])
    return y0 + (y1 - y0) * (x - x0) / (x1 - x0)


def _nearest_crossing(x: np.ndarray, y: np.ndarray, target: float, ref: float) -> float:
    """The x where the piecewise-linear y(x) equals ``target`` nearest to ``ref``; with no
    crossing, the end of x whose y is nearest to ``target`` (y decreasing overall: a target above
    every y gives the smallest x)."""
    d = y - target
    best, best_dist = None, math.inf
    for k in range(x.size - 1):
        if d[k] == 0.0 or d[k] * d[k + 1] < 0.0:
            xc = x[k] + (x[k + 1] - x[k]) * d[k] / (d[k] - d[k + 1]) if d[k] != d[k + 1] else x[k]
            if abs(xc - ref) < best_dist:
                best, best_dist = xc, abs(xc - ref)
    if d[-1] == 0.0 and abs(x[-1] - ref) < best_dist:
        best = x[-1]
    if best is None:
        best = x[0] if target > y.max() else x[-1] if target < y.min() else x[int(np.argmin(np.abs(d)))]
    return float(best)


#: ``identify_lookup``: the nominal table is played for ID_CYCLES decisions after a reset; the
#: observations of the reset's cycle and of those decisions are the estimator's input
ID_CYCLES = 8
#: the observation entries the estimator reads at each of those cycles: the tips' and the
#: platform's harmonic features and the cycle-mean load (``SemiActiveDamperCycleEnv``, Observation Space)
ID_OBS_FEATURES = 11
#: the context features the estimator gives, in this order (the names of ``info["context"]``)
ESTIMATED_CONTEXT = ("excitation_amplitude", "friction_coefficient", "contact_stiffness")
#: the library's choice: the distance from the estimate to a table's context weighs a difference
#: of mu by LIBRARY_MU_SCALE, of the stiffness by a factor LIBRARY_STIFFNESS_FACTOR, and a table
#: built below the estimated level (it would have to be scaled up, past the actuator's limit) by
#: a factor LIBRARY_LEVEL_FACTOR of the shortfall; scaling down is exact (homogeneity) and free
LIBRARY_MU_SCALE = 0.1
LIBRARY_STIFFNESS_FACTOR = 2.0
LIBRARY_LEVEL_FACTOR = 1.5
#: ``identify_lookup_mu_k`` weighs scaling a table down too, by a factor LIBRARY_DOWN_FACTOR of the
#: excess: the response is exact under scaling, but the table is not optimal at the lower level. A
#: table built at A_t is the optimum under the actuator's ceiling at A_t, and scaled by g it keeps
#: the ceiling g x 23.7 kN, a tighter constraint than the actuator's at the lower level. So of two
#: tables equally near in (mu, k), the lowest one at or above the level is the least constrained
#: (``identify_lookup`` scales down for free: it then picks the 200 N/m table over the nominal one
#: at the nominal point whenever the estimate is a hair above 120 N/m)
LIBRARY_DOWN_FACTOR = 4.0
#: ``identify_lookup_mu_k`` weighs a table built at a softer contact than the estimate's by this
#: factor instead of LIBRARY_STIFFNESS_FACTOR: a soft table on a stiffer contact costs more than
#: a stiff one on a softer contact. Chosen on validation contexts (``benchmarks/library_rule.py``:
#: 14 soft contacts of Sobol seed 13, none of the grid's, the held-out ones' or the estimator's)
LIBRARY_STIFFER_FACTOR = 1.5
#: ``identify_lookup_dense`` weighs a difference of mu by this scale instead of LIBRARY_MU_SCALE. Its
#: library is denser in mu at each stiffness, so a contact lies between tables of other mu and
#: stiffness more often; with LIBRARY_MU_SCALE the estimate then fell on a tie between the mu 0.4
#: table and the nominal one (mu 0.3) at a contact of mu 0.37, and the choice flipped between them
#: from one frequency to the next. Chosen on 32 validation contexts (``benchmarks/library_choice.py``,
#: Sobol seed 15), with LIBRARY_DOWN_FACTOR and LIBRARY_STIFFER_FACTOR kept
LIBRARY_DENSE_MU_SCALE = 0.07
#: each library's choice rule: (down_factor, stiffer_factor, mu_scale) of ``ContextIdentifyingTable``
#: (``identify_lookup_low_mu`` keeps the denser library's)
_DENSE_RULE = (LIBRARY_DOWN_FACTOR, LIBRARY_STIFFER_FACTOR, LIBRARY_DENSE_MU_SCALE)
LIBRARY_RULES = {"identify_lookup": (None, None, None),
                 "identify_lookup_mu_k": (LIBRARY_DOWN_FACTOR, LIBRARY_STIFFER_FACTOR, None),
                 "identify_lookup_dense": _DENSE_RULE, "identify_lookup_low_mu": _DENSE_RULE}


@dataclass(frozen=True, eq=False)
class ContextEstimator:
    """A small network (``layers``: (W, b) pairs, SiLU between them) from the first cycles'
    observations under the nominal table to the context: (log(A / A_ref), mu, log(k / k_ref)), in
    the units of ``y_mean``/``y_std``, where ``reference`` = (A_ref, k_ref) is the nominal context. Trained on simulated contexts of the envelope (supervised,
    the contexts known in simulation) by ``python -m agents.context_estimator``; valid over the
    frequencies ``band`` (Hz) and the envelope it was trained on, with the default physics otherwise
    and the settled start."""

    layers: tuple
    x_mean: np.ndarray
    x_std: np.ndarray
    y_mean: np.ndarray
    y_std: np.ndarray
    band: tuple
    reference: tuple

    @staticmethod
    def inputs(history: np.ndarray, frequency) -> np.ndarray:
        """The network's input rows: ``history`` (n, ID_CYCLES + 1, >= 16), each env's observations
        of the reset's cycle and of its first ID_CYCLES decisions, and ``frequency`` (n,) Hz: every
        cycle's first ID_OBS_FEATURES entries, the action of the first decision (the table's, which
        tells the entry played) and the frequency, scaled."""
        h = np.asarray(history, float)
        n = h.shape[0]
        f = np.asarray(frequency, float).reshape(n, 1)
        return np.concatenate([h[:, : ID_CYCLES + 1, :ID_OBS_FEATURES].reshape(n, -1),
                               h[:, 1, ID_OBS_FEATURES : ID_OBS_FEATURES + 5], (f - 23.75) / 1.35], axis=1)

    def __call__(self, history: np.ndarray, frequency) -> np.ndarray:
        """The estimated contexts (n, 3): excitation amplitude (N/m), mu, contact stiffness (N/m)."""
        y = self.outputs(self.inputs(history, frequency))
        a_ref, k_ref = self.reference
        return np.stack([a_ref * np.exp(y[:, 0]), y[:, 1], k_ref * np.exp(y[:, 2])], axis=1)

    def outputs(self, x: np.ndarray) -> np.ndarray:
        """The network's outputs (n, 3) for input rows ``x`` (``inputs``): log(A / A_ref), mu, log(k / k_ref)."""
        y = np.array([self._forward(r) for r in (np.asarray(x, float) - self.x_mean) / self.x_std])
        return y.reshape(-1, len(self.y_mean)) * self.y_std + self.y_mean

    def _forward(self, x: np.ndarray) -> np.ndarray:
        """The network on one standardised input row. Row by row, so that an env's estimate does
        not depend on the other envs of its batch (a matrix product's rounding does)."""
        for k, (w, b) in enumerate(self.layers):
            x = x @ w + b
            if k < len(self.layers) - 1:
                x = x / (1.0 + np.exp(-x))  # SiLU
        return x


def load_context_estimator(path=CONTEXT_ESTIMATOR_PATH) -> ContextEstimator:
    """The estimator of a file written by ``agents.context_estimator``."""
    d = json.loads(Path(path).read_text())
    layers = tuple((np.array(w, float), np.array(b, float)) for w, b in d["layers"])
    return ContextEstimator(layers, *(np.array(d[k], float) for k in ("x_mean", "x_std", "y_mean", "y_std")),
                            tuple(d["band_hz"]), (float(d["reference"]["excitation_amplitude"]),
                                                  float(d["reference"]["contact_stiffness"])))


def load_library(name: str = "identify_lookup", directory=LIBRARY_DIR) -> list[tuple[dict, dict]]:
    """[(context, table {frequency Hz: schedule})] of the library ``name`` (``LIBRARIES``), in its order."""
    out = []
    for stem in LIBRARIES[name]:
        data = json.loads((Path(directory) / f"{stem}.json").read_text())
        out.append(({k: float(data["context"][k]) for k in ESTIMATED_CONTEXT}, _schedule_rows(data)))
    return out


@dataclass(frozen=True, eq=False)
class ContextIdentifyingTable(FeedforwardTable):
    """The nominal table (its ``frequencies`` and ``actions``) until the context is identified,
    then the library's table nearest to the estimate, scaled to the estimated level.

    For the first ID_CYCLES decisions after a reset the env plays the nominal table, as
    ``"lookup"`` does, bit for bit. The ``estimator`` then reads the observations of those cycles
    (the response to the switch from the passive load to the table tells mu apart from the level,
    which a steady amplitude does not) and gives (A, mu, k). Of the ``library`` (contexts
    ``library_contexts``, tables ``library_tables``, each optimal at its context) the nearest one
    (``choose``) is played from then on, every load and the command's ceiling times
    g = min(1, A / A_table): by homogeneity in (excitation, load) that is the table's own response
    times g at its mu and stiffness. Outside the estimator's ``band`` the nominal table plays on.
    """

    estimator: ContextEstimator = None
    library_contexts: tuple = ()
    library_tables: tuple = ()
    #: None: scaling a table down is free; a factor: it costs as LIBRARY_DOWN_FACTOR says
    down_factor: float | None = None
    #: the stiffness factor for a contact stiffer than the table's (None: LIBRARY_STIFFNESS_FACTOR)
    stiffer_factor: float | None = None
    #: the scale of a difference of mu (None: LIBRARY_MU_SCALE)
    mu_scale: float | None = None

    def choose(self, estimate) -> tuple[int, float]:
        """(index into the library, gain) for an estimated context (A N/m, mu, k N/m)."""
        a, mu, k = (float(x) for x in estimate)
        best, best_d = 0, math.inf
        mu_scale = LIBRARY_MU_SCALE if self.mu_scale is None else self.mu_scale
        for j, c in enumerate(self.library_contexts):
            up = math.log(a / c["excitation_amplitude"])
            dk = math.log(k / c["contact_stiffness"])
            fk = self.stiffer_factor if dk > 0.0 and self.stiffer_factor is not None else LIBRARY_STIFFNESS_FACTOR
            d = (((mu - c["friction_coefficient"]) / mu_scale) ** 2
                 + (dk / math.log(fk)) ** 2
                 + (max(0.0, up) / math.log(LIBRARY_LEVEL_FACTOR)) ** 2)
            if self.down_factor is not None:
                d += (max(0.0, -up) / math.log(self.down_factor)) ** 2
            if d < best_d:
                best, best_d = j, d
        return best, min(1.0, a / self.library_contexts[best]["excitation_amplitude"])

    def in_band(self, frequency) -> np.ndarray:
        f = np.asarray(frequency, float)
        return (f >= self.estimator.band[0]) & (f <= self.estimator.band[1])


def gain_for_action(a) -> np.ndarray:
    """The table's gain for the ``gain_lookup`` action ``a`` in [-1, 1]: GAIN_ACTION_MIN ** ((1 - a) / 2)."""
    return GAIN_ACTION_MIN ** ((1.0 - np.asarray(a, float)) / 2.0)


def scaled_actions(actions: np.ndarray, gain: np.ndarray) -> np.ndarray:
    """The actions whose schedules are those of ``actions`` with every load times ``gain`` (the
    action maps the mean load affinely, a = 2 P / max_load - 1, and the harmonics linearly). A gain
    of exactly 1 returns the actions bit for bit (g (a + 1) - 1 may round a's last bit, and at
    some frequencies the friction contacts' steady state is that sensitive to the load)."""
    out = np.array(actions, float)
    g = np.asarray(gain, float)
    out[:, 0] = np.where(g == 1.0, out[:, 0], g * (out[:, 0] + 1.0) - 1.0)
    out[:, 1:] *= g[:, None]
    return out


def load_level_calibration(path=LEVEL_CALIBRATION_PATH) -> dict:
    """The calibration file's arrays: ``frequencies_hz``, ``ratios``, ``amplitude_m`` (ratios x frequencies)."""
    data = json.loads(Path(path).read_text())
    return {"frequencies_hz": np.array(data["frequencies_hz"], float), "ratios": np.array(data["ratios"], float),
            "amplitude_m": np.array(data["amplitude_m"], float)}


def fixed_gain_table(gain: float, harmonics: int, action_for_schedule) -> LevelAdaptiveTable:
    """The nominal table with every load and the command's ceiling times ``gain`` from the first
    decision on, never re-estimated (a ``feedforward`` value for the per-cycle env)."""
    if isinstance(gain, bool) or not isinstance(gain, (int, float)) or not (LEVEL_GAIN_MIN <= gain <= LEVEL_GAIN_MAX):
        raise ValueError(f"gain={gain!r} must be a number in [{LEVEL_GAIN_MIN}, {LEVEL_GAIN_MAX}]")
    return dataclasses.replace(feedforward_table("adaptive_lookup", harmonics, action_for_schedule),
                               fixed_gain=float(gain))


def feedforward_table(value, harmonics: int, action_for_schedule) -> FeedforwardTable | None:
    """``feedforward`` checked: None, a name of ``FEEDFORWARD_NAMES``, a dict {frequency Hz:
    schedule} or a ``FeedforwardTable`` already built for the env's harmonics (returned as it
    is); the table's actions through ``action_for_schedule(mean, cos, sin)``, clipped to [-1, 1].
    ``"adaptive_lookup"`` gives a ``LevelAdaptiveTable`` with its calibration."""
    if value is None:
        return None
    if isinstance(value, FeedforwardTable):
        if value.actions.ndim != 2 or value.actions.shape[1] != 1 + 2 * harmonics:
            raise ValueError(f"feedforward table has actions of shape {value.actions.shape}; the env's harmonics="
                             f"{harmonics} need {1 + 2 * harmonics} per frequency")
        return value
    if isinstance(value, str):
        if value not in FEEDFORWARD_NAMES:
            raise ValueError(f"feedforward={value!r} must be None, one of {list(FEEDFORWARD_NAMES)} or a dict "
                             "{frequency Hz: {'mean': N, 'cos': [...], 'sin': [...]}}")
        if value in LIBRARIES:
            base = feedforward_table("lookup", harmonics, action_for_schedule)
            nominal = nominal_context(ScenarioParams())
            lib = [({k: nominal[k] for k in ESTIMATED_CONTEXT}, base)]
            lib += [(c, feedforward_table(t, harmonics, action_for_schedule)) for c, t in load_library(value)]
            return ContextIdentifyingTable(base.frequencies, base.actions, load_context_estimator(),
                                           tuple(c for c, _ in lib), tuple(t for _, t in lib), *LIBRARY_RULES[value])
        if value in ("adaptive_lookup", "gain_lookup"):
            base = feedforward_table("lookup", harmonics, action_for_schedule)
            cal = load_level_calibration()
            return LevelAdaptiveTable(base.frequencies, base.actions, cal["frequencies_hz"], cal["ratios"],
                                      cal["amplitude_m"], learned=value == "gain_lookup")
        value = load_schedule_table(FEEDFORWARD_NAMES[value])
    if not isinstance(value, dict) or not value:
        raise ValueError(f"feedforward={value!r:.80} must be None, one of {list(FEEDFORWARD_NAMES)} or a non-empty "
                         "dict {frequency Hz: {'mean': N, 'cos': [...], 'sin': [...]}}")
    table = schedule_table(value, harmonics, action_for_schedule, name="feedforward table")
    return FeedforwardTable(table.frequencies, np.clip(table.actions, -1.0, 1.0))


#: samples per cycle of ``schedule_waveform`` (a clipped waveform's Fourier coefficients by the
#: rectangle rule: its kinks make the error about 1e-8 of the amplitude at this count)
WAVEFORM_SAMPLES = 8192


def schedule_waveform(schedule: dict, samples: int = WAVEFORM_SAMPLES) -> tuple[np.ndarray, np.ndarray]:
    """(theta, load N) of ``schedule`` {"mean", "cos", "sin"} over one cycle, unclipped:
    ``mean + sum_k cos[k-1] cos k theta + sin[k-1] sin k theta`` at ``samples`` phases."""
    th = np.arange(samples) * (2.0 * np.pi / samples)
    p = np.full(samples, float(schedule["mean"]))
    for k, (c, s) in enumerate(zip(schedule.get("cos", ()), schedule.get("sin", ())), start=1):
        p += c * np.cos(k * th) + s * np.sin(k * th)
    return th, p


def clipped_schedule(schedule: dict, max_load: float, samples: int = WAVEFORM_SAMPLES) -> dict:
    """The harmonics of the load that the actuator is commanded for ``schedule``: the per-cycle
    env clips the schedule's waveform to [0, max_load], and this is the clipped waveform
    projected back on the schedule's own harmonics (its mean and its cos/sin k theta terms).

    A schedule whose waveform stays in [0, max_load] is returned unchanged. One that leaves
    the range is not: the clipped waveform's higher harmonics are lost, and the projection
    itself may leave the range again (by up to 3.3 kN for the nominal table's entries at
    22.85-23.15 Hz, whose unclipped peak is 37.6 kN); ``feasible_schedule`` iterates it."""
    max_load = float(max_load)
    if not (math.isfinite(max_load) and max_load > 0):
        raise ValueError(f"max_load={max_load!r} must be a positive finite number of N")
    th, p = schedule_waveform(schedule, samples)
    if p.min() >= 0.0 and p.max() <= max_load:
        return {"mean": float(schedule["mean"]), "cos": [float(c) for c in schedule.get("cos", ())],
                "sin": [float(s) for s in schedule.get("sin", ())]}
    p = np.clip(p, 0.0, max_load)
    n = len(schedule.get("cos", ()))
    return {"mean": float(p.mean()), "cos": [float(2.0 * np.mean(p * np.cos(k * th))) for k in range(1, n + 1)],
            "sin": [float(2.0 * np.mean(p * np.sin(k * th))) for k in range(1, n + 1)]}


def feasible_schedule(schedule: dict, max_load: float, iterations: int = 200,
                      samples: int = WAVEFORM_SAMPLES) -> dict:
    """A schedule near ``schedule`` whose waveform the actuator plays unclipped: ``clipped_schedule``
    repeated ``iterations`` times (alternating projections between the waveforms inside
    [0, max_load] and those of the schedule's harmonics, which converge to a waveform in
    both), then the harmonics shrunk about the mean by the little that puts the waveform inside
    [0, max_load] at every sample. A schedule already inside is returned unchanged.

    Why it matters: by homogeneity the response to (excitation, load) scales with both, so a
    schedule scaled by g <= 1 for a lower excitation reproduces g times the nominal response
    only if the actuator did not clip it at the nominal level (``benchmarks/lookup_contexts.py``)."""
    if isinstance(iterations, bool) or not isinstance(iterations, int) or iterations < 1:
        raise ValueError(f"iterations={iterations!r} must be an int >= 1")
    s = clipped_schedule(schedule, max_load, samples)
    for _ in range(iterations - 1):
        s = clipped_schedule(s, max_load, samples)
    p = schedule_waveform(s, samples)[1]
    m = s["mean"]
    hi, lo = p.max() - m, m - p.min()
    shrink = min(1.0, (max_load - m) / hi if hi > 0 else 1.0, m / lo if lo > 0 else 1.0)
    if shrink < 1.0:
        shrink *= 1.0 - 1e-9  # a margin for the rounding of m + shrink * hi
        s = {"mean": m, "cos": [c * shrink for c in s["cos"]], "sin": [x * shrink for x in s["sin"]]}
    return s
