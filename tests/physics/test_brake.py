"""The controllable brake on the wedge (``ScenarioParams(brake=BrakeParams())``, issue 21).

Oracles:
* Den Hartog (1931): the wedge as a radial oscillator on stuck faces, forced by the blades'
  platforms, with the brake as its Coulomb element, against the exact non-stop amplitude;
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
    BeamParams,
    BrakeParams,
    DamperParams,
    ExcitationParams,
    ScenarioParams,
    advance,
    build_model,
    cantilever_matrices,
    energy_ledger,
    excitation_array,
    initial_state,
)
from damper_env.physics.core import HIST_FIELDS, SLIP_NEG, SLIP_POS, STICK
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
    the left tip's amplitude and the input work per cycle (pi Im(F . conj X)), each within 0.5 %.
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
    # measured: -0.065 %, -0.11 %, -0.10 %
    assert amp_vr == pytest.approx(w * abs(X[iv - model.n_dof]), rel=5e-3)
    assert amp == pytest.approx(abs(X[it]), rel=5e-3)
    assert w_in == pytest.approx(math.pi * np.imag(F @ np.conj(X)), rel=5e-3)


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


def _radial_coulomb_oscillator(r: float, friction_ratio: float = 0.2):
    """The wedge as a force-excited Coulomb oscillator in its radial translation v.

    Both faces stuck (mu = 2) with k_n = k_t = k, so each face is an isotropic spring k; no
    dashpots. The blades are 1e4 times stiffer and move out of phase (interblade phase pi),
    so their contact points move radially together by Y = -a psi_L (a the platform offset)
    and tangentially apart, which leaves the wedge's tangential motion at rest. Then
        m v'' + 2 k v + mu_b F_b sgn(v') = 2 k Y(t),
    Den Hartog's oscillator with k_osc = 2 k, F0 = 2 k Y0 and F = mu_b F_b (the brake
    anchored to the disc; its pre-slip mu_b F_b / k_b is 4e-9 m). 22.6 Hz natural frequency,
    a low rotor speed so that the faces stay closed; the excitation level is set for F/F0
    near ``friction_ratio`` (the oracle uses the measured Y0).
    """
    k, m, a, fb = 2016.0, 0.2, 0.025, 1.0
    w = r * math.sqrt(2 * k / m)
    beam = BeamParams(youngs_modulus=2.11e15, shear_modulus=8.1e14)
    damper = DamperParams(mass=m, friction_coefficient=2.0, normal_stiffness=k, tangential_stiffness=k,
                          platform_offset=a, contact_damping_ratio=0.0)
    brake = BrakeParams(damping_ratio=0.0)
    mb, kb, fvec = cantilever_matrices(beam, 6)
    psi_unit = abs(np.linalg.solve(kb - w * w * mb, fvec)[1])  # the platform node's rotation per N/m
    y0 = brake.friction_coefficient * fb / friction_ratio / (2 * k)
    sc = ScenarioParams(beam=beam, damper=damper, brake=brake, excitation=ExcitationParams(
        amplitude=y0 / (a * psi_unit), frequency=w / (2 * math.pi), interblade_phase=math.pi,
        rotor_speed=2 * math.pi * 5.0))
    return sc, k, a, fb


@pytest.mark.parametrize("r, substep", [(0.7, 5e-4), (0.8, 5e-4), (1.5, 5e-4 / 8)])
def test_brake_on_a_radial_oscillator_matches_den_hartog(r, substep):
    """Measured: +0.30 %, +0.04 % at 0.5 ms (r = 0.7, 0.8); +0.16 % at r = 1.5 and 1/16 ms
    (+0.88 % at 0.5 ms: first-order slip reversal timing, as for the faces)."""
    from test_contact import den_hartog_amplitude

    sc, k, a, fb = _radial_coulomb_oscillator(r)
    model = build_model(sc, substep)
    h = model.substep
    f = sc.excitation.frequency
    exc = excitation_array(f, sc.excitation.amplitude, 0.0, math.pi, 1)
    st = initial_state(model, fb)
    advance(model, st, fb, exc, int(300 / (f * h)))  # 300 cycles to the steady state
    n = int(10 / (f * h))
    y, v, brake_states = np.empty(n), np.empty(n), set()
    lay = model.layout
    for i in range(n):
        advance(model, st, fb, exc, 1)
        y[i] = -a * st[0, model.platform_dofs[1]]
        v[i] = st[0, model.radial_dof]
        brake_states.add(int(st[0, lay.brake_status]))
    assert np.all(st[0, lay.status : lay.status + 2] == STICK)  # the faces held: a pure radial oscillator
    assert brake_states <= {SLIP_POS, SLIP_NEG}  # non-stop
    f0 = 2 * k * 0.5 * np.ptp(y)
    friction = sc.brake.friction_coefficient * fb
    x = 0.5 * np.ptp(v)
    assert x == pytest.approx(f0 / (2 * k) * den_hartog_amplitude(r, friction / f0), rel=5e-3)
