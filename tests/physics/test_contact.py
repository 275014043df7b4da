"""Contacts of the wedge damper against closed-form statics and friction oscillators.

Oracles:
* wedge statics (force balance of the damper on two inclined faces);
* the Jenkins (spring + Coulomb slider) hysteresis loop: per cycle of a slider with
  slip levels +F1 and -F2 driven over a relative displacement range 2X, the dissipated
  energy is (F1 + F2) (2X - (F1 + F2)/kt), i.e. 4 F (X - F/kt) with F = (F1 + F2)/2;
* Den Hartog (1931) exact non-stop steady amplitude of a harmonically forced Coulomb
  oscillator, X = (F0/k) sqrt(1/(1 - r^2)^2 - (F/F0 * U)^2), U = sin(pi/r) / (r (1 +
  cos(pi/r))), itself checked here against an event-driven solve_ivp integration.
"""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from damper_env.physics import (
    BeamParams,
    DamperParams,
    ExcitationParams,
    ScenarioParams,
    advance,
    build_model,
    cantilever_matrices,
    contact_forces,
    energy_ledger,
    excitation_array,
    initial_state,
)
from damper_env.physics.params import GRAVITY

#: the substep the env uses (build_model's default)
H = inspect.signature(build_model).parameters["substep"].default


# ---------------------------------------------------------------------------- statics
def _radial_load(sc: ScenarioParams) -> tuple[float, float]:
    """(outward radial, tangential) external load on the damper, N."""
    m = sc.damper.mass
    ex = sc.excitation
    f_rad = m * ex.rotor_speed**2 * sc.damper.radius - m * GRAVITY * math.cos(ex.gravity_angle)
    f_tan = -m * GRAVITY * math.sin(ex.gravity_angle)
    return f_rad, f_tan


@pytest.mark.parametrize(
    "angles_deg, gravity_angle, mass",
    [((45, 45), math.pi / 2, 0.2), ((45, 45), 0.0, 0.05), ((30, 60), 0.0, 0.2), ((60, 30), 0.0, 0.5), ((20, 40), 1.0, 0.3)],
)
def test_wedge_statics_at_rest(angles_deg, gravity_angle, mass):
    bl, br = (math.radians(a) for a in angles_deg)
    sc = ScenarioParams(
        damper=DamperParams(mass=mass, platform_angle_left=bl, platform_angle_right=br),
        excitation=ExcitationParams(gravity_angle=gravity_angle),
    )
    model = build_model(sc)
    st = initial_state(model, n_env=1)
    normal, friction, _ = contact_forces(model, st)
    f_rad, f_tan = _radial_load(sc)
    # force on the damper from face L: N (sin bl, -cos bl); from face R: N (-sin br, -cos br)
    #   N_L cos bl + N_R cos br = F_rad,  N_L sin bl - N_R sin br = -F_tan
    if f_tan == 0.0:
        expect = np.array([f_rad * math.sin(br) / math.sin(bl + br), f_rad * math.sin(bl) / math.sin(bl + br)])
        if bl == br:
            assert expect[0] == pytest.approx(f_rad / (2 * math.cos(bl)), rel=1e-14)
    else:
        a = np.array([[math.cos(bl), math.cos(br)], [math.sin(bl), -math.sin(br)]])
        expect = np.linalg.solve(a, [f_rad, -f_tan])
    np.testing.assert_allclose(normal[0], expect, rtol=1e-9)
    assert np.all(np.abs(friction[0]) <= 1e-9 * normal[0].max())


# ---------------------------------------------------------------- Jenkins hysteresis
def test_jenkins_loop_energy_per_cycle():
    """Antisymmetric (interblade phase pi) gross slip of the symmetric wedge.

    The motion is mirror-symmetric, so the damper moves only radially and T_R = -T_L.
    Its radial balance 2 (N cos b + T sin b) = F_rad (damper inertia ~1e-5 of F_rad,
    no dashpots) makes N depend on T: the slip levels are T+ = mu F_rad / (2 (cos b +
    mu sin b)) and T- = -mu F_rad / (2 (cos b - mu sin b)) (N varies by +-31 % over a
    cycle, so the constant-N formula with a time-mean N is not the right oracle); the
    loop is a Jenkins loop with these two levels. Three independent numbers are
    compared: the core's friction ledger, the quadrature sum T ds of the recorded
    loop, and the closed form with X the measured half range of s.
    Measured at the default substep: see the report (ledger vs closed form and vs the
    loop area well inside 0.5 %; the quadrature of the sampled loop is the less
    accurate one).
    """
    b = math.radians(45.0)
    mu, kt = 0.3, 1.0e8
    f = 25.0  # an integer number of substeps per cycle
    amp = 400.0
    sc = ScenarioParams(
        damper=DamperParams(contact_damping_ratio=0.0, friction_coefficient=mu, tangential_stiffness=kt),
        excitation=ExcitationParams(amplitude=amp, frequency=f, interblade_phase=math.pi, gravity_angle=0.0),
    )
    model = build_model(sc)
    h = model.substep
    st = initial_state(model)
    exc = excitation_array(f, amp, 0.0, math.pi, 1)
    advance(model, st, 0.0, exc, int(round(3.0 / h)))
    n_cyc = 4
    n = int(round(n_cyc / (f * h)))
    s0 = (st[0, : model.n_dof] @ model.gap_matrix.T)[1]
    t0 = contact_forces(model, st)[1][0, 0]
    e0 = energy_ledger(model, st)
    _, hist = advance(model, st, 0.0, exc, n, history=True)
    e1 = energy_ledger(model, st)
    w_ledger = (e1["friction"] - e0["friction"])[0, 0] / n_cyc
    T = np.concatenate([[t0], hist[0, :, 3]])
    s = np.concatenate([[s0], hist[0, :, 9]])
    w_loop = np.sum(0.5 * (T[1:] + T[:-1]) * np.diff(s)) / n_cyc
    x = 0.5 * (s.max() - s.min())
    f_rad = sc.centrifugal_load - sc.damper.mass * GRAVITY
    t_pos = mu * f_rad / (2 * (math.cos(b) + mu * math.sin(b)))
    t_neg = mu * f_rad / (2 * (math.cos(b) - mu * math.sin(b)))
    fs = 0.5 * (t_pos + t_neg)
    assert x > 10 * fs / kt  # gross slip
    w_closed = 4 * fs * (x - fs / kt)
    assert w_ledger == pytest.approx(w_closed, rel=5e-3)
    assert w_ledger == pytest.approx(w_loop, rel=5e-3)
    # the recorded slip plateaus are the wedge-statics levels
    assert T.max() == pytest.approx(t_pos, rel=2e-2)
    assert -T.min() == pytest.approx(t_neg, rel=2e-2)


# ---------------------------------------------------------------------- Den Hartog
def den_hartog_amplitude(r: float, friction_ratio: float) -> float:
    """X / (F0 / k) of the non-stop steady motion (Den Hartog 1931, no viscous damping)."""
    u = math.sin(math.pi / r) / (r * (1.0 + math.cos(math.pi / r)))
    return math.sqrt(1.0 / (1.0 - r**2) ** 2 - (friction_ratio * u) ** 2)


def _brute_coulomb(r: float, fr: float, n_cyc: int = 150) -> float:
    """x'' + x + fr sgn(x') = cos(r t) from rest, event-driven; steady half range."""
    period = 2 * math.pi / r
    t_end = n_cyc * period
    y = np.zeros(2)
    t = 0.0
    sgn = 1.0
    xs = []
    while t < t_end:

        def rhs(t, y, sgn=sgn):
            return [y[1], math.cos(r * t) - y[0] - fr * sgn]

        def ev(t, y):
            return y[1]

        ev.terminal = True
        ev.direction = -sgn
        sol = solve_ivp(rhs, (t, t_end), y, events=ev, rtol=1e-11, atol=1e-13, dense_output=True, max_step=period / 50)
        if sol.t[-1] > t_end - 10 * period:
            tt = np.linspace(max(t, t_end - 10 * period), sol.t[-1], 400)
            xs.append(sol.sol(tt)[0])
        t = sol.t[-1]
        y = sol.y[:, -1].copy()
        if sol.status == 1:
            y[1] = 0.0
            force = math.cos(r * t) - y[0]
            assert abs(force) > fr, "the motion stops: not the non-stop regime"
            sgn = math.copysign(1.0, force)
    x = np.concatenate(xs)
    return 0.5 * (x.max() - x.min())


@pytest.mark.parametrize("r", [0.7, 0.8, 1.5])
def test_den_hartog_formula_against_brute_force(r):
    assert den_hartog_amplitude(r, 0.2) == pytest.approx(_brute_coulomb(r, 0.2), rel=1e-6)


def _coulomb_oscillator_scenario(r: float, friction_ratio: float):
    """The damper itself as a base-excited 1-DOF Coulomb oscillator.

    Both blades are made 1e4 times stiffer (first mode ~2.3 kHz) and move in phase
    (interblade phase 0, platform offset 0): their platforms are a harmonic base w(t)
    for the damper. For the damper's tangential motion relative to the base,
    y = u - w, the faces give p_L = -y sin b + v cos b, p_R = y sin b + v cos b, so
        m y'' + 2 kn sin^2 b  y + mu (N_L + N_R) cos b sgn(y') = -m w''
    and N_L + N_R = F_rad / cos b stays constant: a Coulomb oscillator with
    k = 2 kn sin^2 b, F = mu F_rad, F0 = m omega^2 W. The remaining couplings are
    O(mu^2) (radial motion from the friction moment; mu = 0.01 -> 1e-4), the Jenkins
    pre-slip 2 F / (2 kt cos^2 b) ~ 1e-6 X, and the blade's compliance (~1e-5).
    The radial mode (2 kn cos^2 b) is 3.7 times the oscillator frequency (b = 15 deg).
    No dashpots (contact_damping_ratio = 0). Natural frequency 22.6 Hz, like the blades.
    """
    b = math.radians(15.0)
    kn, kt, m, mu = 3.0e4, 1.0e8, 0.2, 0.01
    omega_rot = 2 * math.pi * 5.0
    k = 2 * kn * math.sin(b) ** 2
    wn = math.sqrt(k / m)
    w = r * wn
    beam = BeamParams(youngs_modulus=2.11e15, shear_modulus=8.1e14)
    damper = DamperParams(
        mass=m,
        platform_angle_left=b,
        platform_angle_right=b,
        friction_coefficient=mu,
        normal_stiffness=kn,
        tangential_stiffness=kt,
        platform_offset=0.0,
        contact_damping_ratio=0.0,
    )
    f_rad = m * omega_rot**2 * damper.radius - m * GRAVITY
    fric = mu * f_rad
    w_base = fric / (friction_ratio * m * w * w)
    # load level for this base amplitude (only sets the input; the oracle uses the measured one)
    mb, kb, fb = cantilever_matrices(beam, 6)
    w_unit = abs(np.linalg.solve(kb - w * w * mb, fb)[0])
    amp = w_base / w_unit
    sc = ScenarioParams(
        beam=beam,
        damper=damper,
        excitation=ExcitationParams(amplitude=amp, frequency=w / (2 * math.pi), interblade_phase=0.0, rotor_speed=omega_rot),
    )
    return sc, dict(b=b, k=k, m=m, w=w, fric=fric, amp=amp)


def _run_coulomb_oscillator(r: float, substep: float):
    sc, p = _coulomb_oscillator_scenario(r, 0.2)
    model = build_model(sc, substep)
    h = model.substep
    st = initial_state(model)
    f = p["w"] / (2 * math.pi)
    exc = excitation_array(f, p["amp"], 0.0, 0.0, 1)
    advance(model, st, 0.0, exc, int(300 / (f * h)))  # 300 cycles to the steady state
    n = int(10 / (f * h))
    wl = model.platform_dofs[0]
    G = model.gap_matrix
    base = np.empty(n)
    rel = np.empty(n)
    for i in range(n):
        advance(model, st, 0.0, exc, 1)
        base[i] = st[0, wl]
        g = G @ st[0, : model.n_dof]
        rel[i] = (g[1] + g[3]) / (2 * math.cos(p["b"]))  # (s_L + s_R) / (2 cos b) = u - w
    f0 = p["m"] * p["w"] ** 2 * 0.5 * (base.max() - base.min())
    fr = p["fric"] / f0
    x = 0.5 * (rel.max() - rel.min())
    return x, f0 / p["k"] * den_hartog_amplitude(r, fr)


@pytest.mark.parametrize(
    "r, substep",
    [
        (0.7, H),
        (0.8, H),
        (1.5, H / 8),
        pytest.param(
            1.5,
            H,
            marks=pytest.mark.xfail(
                reason="first-order stick-slip timing at r = 1.5 (34 Hz): measured +1.0 % at "
                "2.5e-4 s and +1.9 % at 5e-4 s; +0.15 % / +0.25 % at 1/8 of them. Reported.",
                strict=False,
            ),
        ),
    ],
)
def test_coulomb_oscillator_den_hartog(r, substep):
    x, expect = _run_coulomb_oscillator(r, substep)
    assert x == pytest.approx(expect, rel=1e-2)


# ------------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(mass=-0.1), "mass"),
        (dict(mass=0.0), "mass"),
        (dict(friction_coefficient=float("nan")), "friction_coefficient"),
        (dict(friction_coefficient=-0.3), "friction_coefficient"),
        (dict(platform_angle_left=math.pi / 2), "platform_angle_left"),
        (dict(platform_angle_right=2.0), "platform_angle_right"),
        (dict(platform_angle_left=0.0), "platform_angle_left"),
        (dict(normal_stiffness=0.0), "normal_stiffness"),
        (dict(tangential_stiffness=float("inf")), "tangential_stiffness"),
        (dict(contact_damping_ratio=-0.1), "contact_damping_ratio"),
        (dict(platform_offset=-0.01), "platform_offset"),
    ],
)
def test_bad_damper_params(kwargs, name):
    with pytest.raises(ValueError, match=f"DamperParams.{name}"):
        DamperParams(**kwargs)


def test_platform_off_mesh_node():
    with pytest.raises(ValueError, match="platform_position"):
        ScenarioParams(damper=DamperParams(platform_position=0.25))
