"""Step scheme: energy balance, linear steady state, step convergence, batching, inputs."""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest

from damper_env.physics import (
    DamperParams,
    ExcitationParams,
    ScenarioParams,
    advance,
    build_model,
    cantilever_frequencies,
    energy_ledger,
    excitation_array,
    initial_state,
    pair_frequencies,
)

AMP = 120.0
#: the substep the env uses (build_model's default)
H = inspect.signature(build_model).parameters["substep"].default


def _scenario(mass: float, frequency: float = 23.5) -> ScenarioParams:
    return ScenarioParams(damper=DamperParams(mass=mass), excitation=ExcitationParams(frequency=frequency, amplitude=AMP))


def _exc(sc: ScenarioParams, n_env: int = 1):
    ex = sc.excitation
    return excitation_array(ex.frequency, ex.amplitude, 0.0, ex.interblade_phase, n_env)


@pytest.mark.parametrize("mass", [0.05, 0.2, 3.0])
def test_energy_ledger_closes(mass):
    """input - material - friction - stored over 1 s of forced response from rest.

    Measured residual / input: about 1e-6 or below in all three regimes.
    """
    sc = _scenario(mass)
    model = build_model(sc)
    st = initial_state(model)
    advance(model, st, 0.0, _exc(sc), int(round(1.0 / model.substep)))
    e = energy_ledger(model, st)
    res = e["input"] - e["material"] - e["friction"].sum(1) - e["stored"]
    assert e["input"][0] > 0
    assert abs(res[0]) <= 1e-3 * e["input"][0], (res, e)


def test_stuck_steady_state_matches_frequency_domain():
    """Mass 3 kg stays stuck: the model is linear (M, K + G'kG, C + G'cG).

    For f(t) = Re(F e^{i w t}), x = Re(X e^{i w t}), (K_s - w^2 M + i w C_s) X = F;
    the input work per cycle is (2 pi / w) * 1/2 Re(F . conj(i w X)) = pi Im(F . conj X)
    and the viscous dissipation per cycle is pi w X^H C_s X. Constant loads do no net
    work over a cycle of the periodic steady state.
    """
    f = 25.0  # an integer number of substeps per cycle
    sc = _scenario(3.0, f)
    model = build_model(sc)
    h = model.substep
    n_cyc = int(round(1.0 / (f * h)))
    assert n_cyc * f * h == pytest.approx(1.0, abs=1e-12)
    st = initial_state(model)
    exc = _exc(sc)
    advance(model, st, 0.0, exc, int(round(8.0 / h)))
    e0 = energy_ledger(model, st)
    advance(model, st, 0.0, exc, 4 * n_cyc)
    e1 = energy_ledger(model, st)
    lay = model.layout
    assert np.all(st[0, lay.status : lay.status + 2] == 1.0)
    assert np.all(np.abs(e1["friction"] - e0["friction"]) < 1e-9)
    w_in = (e1["input"] - e0["input"])[0] / 4
    w_mat = (e1["material"] - e0["material"])[0] / 4

    G, kc, cc = model.gap_matrix, model.contact_stiffness, model.contact_damping
    Ks = model.stiffness + G.T @ (kc[:, None] * G)
    Cs = model.damping + G.T @ (cc[:, None] * G)
    w = 2 * math.pi * f
    ph_r = -sc.excitation.interblade_phase
    F = AMP * (model.load_vectors[:, 0] + model.load_vectors[:, 1] * np.exp(1j * ph_r))
    X = np.linalg.solve(Ks - w * w * model.mass + 1j * w * Cs, F)
    w_in_exact = math.pi * np.imag(F @ np.conj(X))
    w_diss_exact = math.pi * w * np.real(np.conj(X) @ Cs @ X)
    assert w_in_exact == pytest.approx(w_diss_exact, rel=1e-10)  # oracle self-consistency
    assert w_in == pytest.approx(w_in_exact, rel=1e-2)
    assert w_mat == pytest.approx(w_diss_exact, rel=1e-2)


def _steady(mass: float, substep: float):
    sc = _scenario(mass)
    model = build_model(sc, substep)
    h = model.substep
    st = initial_state(model)
    exc = _exc(sc)
    advance(model, st, 0.0, exc, int(round(2.5 / h)))
    e0 = energy_ledger(model, st)
    n = int(round(10 / (sc.excitation.frequency * h)))
    _, hist = advance(model, st, 0.0, exc, n, history=True)
    e1 = energy_ledger(model, st)
    tip = hist[0, :, 0]
    amp = 0.5 * (tip.max() - tip.min())
    diss = (e1["material"] - e0["material"])[0] + (e1["friction"] - e0["friction"]).sum()
    return amp, diss / (n * h)


@pytest.mark.slow
@pytest.mark.parametrize("mass", [3.0, 0.2, 0.02])
def test_time_step_convergence(mass):
    a1, d1 = _steady(mass, H)
    a8, d8 = _steady(mass, H / 8)
    assert a1 == pytest.approx(a8, rel=1e-2)
    assert d1 == pytest.approx(d8, rel=1e-2)


def test_batched_equals_loop():
    sc = _scenario(0.2)
    model = build_model(sc)
    freqs = np.array([22.0, 23.5, 27.0])
    init = initial_state(model, n_env=3)
    batch = init.copy()
    exc = excitation_array(freqs, AMP, 0.0, sc.excitation.interblade_phase, 3)
    cmd = np.array([0.0, 100.0, 300.0])
    m_b, h_b = advance(model, batch, cmd, exc, 2000, history=True)
    for i in range(3):
        one = init[i : i + 1].copy()  # same start (a batched solve rounds differently)
        m_1, h_1 = advance(model, one, cmd[i], exc[i : i + 1], 2000, history=True)
        np.testing.assert_allclose(batch[i], one[0], rtol=1e-12, atol=0)
        np.testing.assert_allclose(m_b[i], m_1[0], rtol=1e-12, atol=0)
        np.testing.assert_allclose(h_b[i], h_1[0], rtol=1e-12, atol=0)


@pytest.mark.parametrize("substep", [-1.0, 0.0, float("nan"), 0.1])
def test_bad_substep(substep):
    with pytest.raises(ValueError, match="substep"):
        build_model(ScenarioParams(), substep)


def test_bad_state_arrays():
    model = build_model()
    exc = excitation_array(23.5, AMP, 0.0, math.pi / 2, 1)
    st = initial_state(model)
    with pytest.raises(TypeError, match="float64"):
        advance(model, st.astype(np.float32), 0.0, exc, 1)
    wide = np.zeros((1, 2 * st.shape[1]))
    wide[:, ::2] = st
    with pytest.raises(TypeError, match="C-contiguous"):
        advance(model, wide[:, ::2], 0.0, exc, 1)
    with pytest.raises(TypeError):
        build_model("default")


def test_pair_frequencies():
    sc = ScenarioParams()
    pf = pair_frequencies(sc, 4)
    blade = cantilever_frequencies(sc.beam, sc.n_elements, 2)
    np.testing.assert_allclose(pf.free, np.repeat(blade, 2), rtol=1e-10)  # eigensolver round-off 6e-12
    assert np.all(pf.stuck > pf.free)
    with pytest.raises(ValueError, match="n_modes"):
        pair_frequencies(sc, 0)


def test_tip_ref_keyword_is_a_fixed_reference_only():
    """The earlier ``tip_ref`` keyword: a fixed reference gives the same tips as ``tip_mean``
    (checked against the absolute tips minus the reference); a load-following one is refused."""
    sc = _scenario(0.2)
    model = build_model(sc)
    ref = (1e-3, -2e-3, 0.0, 0.0)
    a = initial_state(model)
    b = a.copy()
    c = a.copy()
    _, ha = advance(model, a, 0.0, _exc(sc), 40, history=True, tip_ref=ref)
    _, hb = advance(model, b, 0.0, _exc(sc), 40, history=True)
    _, hc = advance(model, c, 0.0, _exc(sc), 40, history=True, tip_mean=np.array([[1e-3, -2e-3]]))
    np.testing.assert_allclose(ha[0, :, 0], hb[0, :, 0] - 1e-3, atol=1e-15)
    np.testing.assert_allclose(ha[0, :, 1], hb[0, :, 1] + 2e-3, atol=1e-15)
    np.testing.assert_array_equal(ha, hc)
    with pytest.raises(ValueError, match="moves with the load"):
        advance(model, a, 0.0, _exc(sc), 1, tip_ref=(0.0, 0.0, 1e-7, 1e-7))
