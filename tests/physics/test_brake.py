"""The controllable brake on the wedge (``ScenarioParams(brake=BrakeParams())``, issue 21).

Oracles:
* released (zero clamp): the passive model, bit for bit, since the sliding brake's steps
  are discretised at the passive model's size and carry no force;
* clamped hard on a damper that sticks on its faces (3 kg): the whole model is linear, with
  the brake's spring k_b and dashpot c_b between the wedge's radial translation and the
  ground; the periodic steady state must match the frequency-domain solution of those
  matrices, which differs from the brake-free one by far more than the tolerance;
* energy: the brake's work on the wedge never increases, substep by substep, under random
  and under periodic clamp commands, and the ledger (with the brake spring's energy among
  the stored and its work in the input) closes to 1e-3;
* the Coulomb law: whenever a substep ends stuck, the spring and dashpot force is within
  mu_b F_b (except in a piece that cycled between stick and slip and was taken as stuck,
  which the core counts in ``unsettled``, as for the faces).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from damper_env.physics import (
    BrakeParams,
    DamperParams,
    ExcitationParams,
    ScenarioParams,
    advance,
    build_model,
    energy_ledger,
    excitation_array,
    initial_state,
)
from damper_env.physics.core import HIST_FIELDS, STICK
from damper_env.physics.state import brake_force

F_RES = 23.5  # Hz
TOL = 1e-3


def _exc(sc: ScenarioParams):
    ex = sc.excitation
    return excitation_array(ex.frequency, ex.amplitude, 0.0, ex.interblade_phase, 1)


def test_released_brake_is_the_passive_model_bit_for_bit():
    sc = ScenarioParams()
    m0, mb = build_model(sc), build_model(ScenarioParams(brake=BrakeParams()))
    s0, sb = initial_state(m0), initial_state(mb)
    h0 = advance(m0, s0, 0.0, _exc(sc), 2000, history=True)[1]
    hb = advance(mb, sb, 0.0, _exc(sc), 2000, history=True)[1]
    common = m0.layout.size  # the brake's entries come after every entry of the passive state
    assert np.array_equal(s0[0], sb[0, :common])
    assert np.array_equal(h0, hb)
    assert sb[0, mb.layout.brake_status] != STICK  # released: it slides, with no force
    assert energy_ledger(mb, sb)["brake"][0] == 0.0
    assert np.all(s0[0, m0.layout.status : m0.layout.status + 2] >= 1)  # the faces did work (not a trivial run)
    assert energy_ledger(m0, s0)["friction"].sum() > 1e-3


def test_stuck_brake_matches_the_frequency_domain_solution():
    """A 3 kg damper sticks on its faces and the brake, clamped at F_b,max, holds it radially.

    Linear: (K_s + k_b e e' - w^2 M + i w (C_s + c_b e e')) X = F, with e the wedge's radial
    dof. Compared over 4 cycles of the steady state: the wedge's radial velocity amplitude,
    the left tip's amplitude and the input work per cycle (pi Im(F . conj X)), each within 1 %.
    """
    f = 25.0  # an integer number of substeps per cycle
    brake = BrakeParams()
    sc = ScenarioParams(damper=DamperParams(mass=3.0), excitation=ExcitationParams(frequency=f), brake=brake)
    model = build_model(sc)
    h = model.substep
    n_cyc = int(round(1.0 / (f * h)))
    st = initial_state(model, brake.max_clamp)
    exc = _exc(sc)
    advance(model, st, brake.max_clamp, exc, int(round(8.0 / h)))
    e0 = energy_ledger(model, st)
    _, hist = advance(model, st, brake.max_clamp, exc, 4 * n_cyc, history=True)
    e1 = energy_ledger(model, st)
    lay = model.layout
    assert st[0, lay.brake_status] == STICK
    assert np.all(st[0, lay.status : lay.status + 2] == STICK)
    assert e1["brake"][0] == e0["brake"][0]  # stuck throughout: no slip, no brake dissipation
    tip = hist[0, :, HIST_FIELDS.index("tip_left")]
    amp = 0.5 * (tip.max() - tip.min())
    w_in = (e1["input"] - e0["input"])[0] / 4

    G, kc, cc = model.gap_matrix, model.contact_stiffness, model.contact_damping
    kb, cb, _ = model.brake_constants
    e = np.eye(model.n_dof)[model.radial_dof]
    Ks = model.stiffness + G.T @ (kc[:, None] * G)
    Cs = model.damping + G.T @ (cc[:, None] * G)
    w = 2 * math.pi * f
    F = sc.excitation.amplitude * (model.load_vectors[:, 0]
                                   + model.load_vectors[:, 1] * np.exp(-1j * sc.excitation.interblade_phase))
    X = np.linalg.solve(Ks + kb * np.outer(e, e) - w * w * model.mass + 1j * w * (Cs + cb * np.outer(e, e)), F)
    X_free = np.linalg.solve(Ks - w * w * model.mass + 1j * w * Cs, F)
    it, iv = model.tip_dofs[0], model.n_dof + model.radial_dof
    vr = hist[0, :, HIST_FIELDS.index("radial_velocity")]
    amp_vr = 0.5 * (vr.max() - vr.min())
    # the oracle can tell the brake apart: without it the wedge's radial velocity amplitude
    # differs by far more than the tolerance (the tips, held by the stiff faces, by 0.4 %)
    assert abs(abs(X_free[iv - model.n_dof]) / abs(X[iv - model.n_dof]) - 1.0) > 0.2
    assert amp_vr == pytest.approx(w * abs(X[iv - model.n_dof]), rel=1e-2)
    assert amp == pytest.approx(abs(X[it]), rel=1e-2)
    assert w_in == pytest.approx(math.pi * np.imag(F @ np.conj(X)), rel=1e-2)


def _commands(kind: str, n_steps: int, fmax: float) -> np.ndarray:
    """Clamp commands, one per 1 ms: uniform random, or on-off at the excitation frequency
    (twice per cycle, at four phases: the schedules that pump energy with a force actuator)."""
    if kind == "random":
        return np.random.default_rng(11).uniform(0.0, fmax, n_steps)
    t = 1e-3 * np.arange(n_steps)
    ph = float(kind.split("_")[1])
    return np.where(np.sin(2 * math.pi * 2 * F_RES * t + ph) > 0.0, fmax, 0.0)


@pytest.mark.parametrize("kind", ["random", "onoff_0.0", "onoff_1.6", "onoff_3.1", "onoff_4.7"])
def test_brake_work_never_positive_and_ledger_closes(kind):
    sc = ScenarioParams(excitation=ExcitationParams(frequency=F_RES), brake=BrakeParams())
    model = build_model(sc)
    exc = _exc(sc)
    st = initial_state(model)
    advance(model, st, 0.0, exc, 2000)  # to the passive steady state, released
    lay = model.layout
    st[0, lay.w_ext : lay.d_fric + 2] = 0.0
    st[0, lay.w_act] = 0.0
    from damper_env.physics.state import stored_energy

    st[0, lay.stored_ref] = stored_energy(model, st)[0]
    cmds = _commands(kind, 1000, sc.brake.max_clamp)
    iw = HIST_FIELDS.index("actuator_work")
    work = [0.0]
    stuck_excess = 0.0
    forced = 0
    for c in cmds:
        before = st[0, lay.unsettled]
        _, hist = advance(model, st, c, exc, 2, history=True)
        work.extend(hist[0, :, iw])
        force, status = brake_force(model, st)
        if status[0] == STICK:
            excess = abs(force[0]) - model.brake_constants[2] * st[0, lay.load]
            if st[0, lay.unsettled] == before:
                stuck_excess = max(stuck_excess, excess)
            else:  # a piece that cycled between stick and slip, taken as stuck (as a face's)
                forced += 1
    inc = np.diff(work)
    e = energy_ledger(model, st)
    assert inc.max() <= 0.0  # never positive, substep by substep
    assert e["brake"][0] > 1e-3  # the brake dissipated: the check above is not vacuous
    res = e["input"] - e["material"] - e["friction"].sum(1) - e["stored"]
    dissipated = e["material"] + e["friction"].sum(1) + e["brake"]
    assert abs(res[0]) <= TOL * dissipated[0], (res, e)
    assert stuck_excess <= 1e-9 * sc.brake.max_clamp  # Coulomb's law when stuck
    assert forced <= 0.1 * len(cmds)  # measured: 57 of 1000 steps under random commands


def test_clamping_changes_the_response():
    """The brake is not a no-op: a constant clamp from the settled start changes the tips."""
    sc = ScenarioParams(excitation=ExcitationParams(frequency=F_RES), brake=BrakeParams())
    model = build_model(sc)
    exc = _exc(sc)
    a = initial_state(model)
    advance(model, a, 0.0, exc, 2000)
    b = a.copy()
    ha = advance(model, a, 0.0, exc, 1000, history=True)[1]
    hb = advance(model, b, 0.3 * sc.brake.max_clamp, exc, 1000, history=True)[1]
    amp = [0.5 * np.ptp(x[0, 500:, 0]) for x in (ha, hb)]
    assert abs(amp[1] / amp[0] - 1.0) > 0.01


def test_bad_brake_input():
    with pytest.raises(ValueError, match=r"BrakeParams.friction_coefficient=-0.1 .*allowed range"):
        BrakeParams(friction_coefficient=-0.1)
    with pytest.raises(ValueError, match=r"BrakeParams.max_clamp='5'"):
        BrakeParams(max_clamp="5")
    with pytest.raises(ValueError, match=r"ScenarioParams.brake=True must be a BrakeParams or None"):
        ScenarioParams(brake=True)
    model = build_model(ScenarioParams(brake=BrakeParams()))
    with pytest.raises(ValueError, match=r"actuator_load=\[-1.0\]: the brake's clamp force must be >= 0 N"):
        initial_state(model, -1.0)
    with pytest.raises(ValueError, match=r"brake_force: this model has no brake"):
        brake_force(build_model(ScenarioParams()), initial_state(build_model(ScenarioParams())))
