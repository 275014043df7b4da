"""The public API of damper_env.hbm: signatures, result fields, continuation, bad input."""

from __future__ import annotations

import inspect
import time

import numpy as np
import pytest

from damper_env.hbm import PeriodicSolution, frequency_response, steady_state
from damper_env.hbm._adapter import scenario_for


def test_signatures_are_the_issues():
    kw = ["damper_mass", "excitation_amplitude", "physics", "schedule", "harmonics", "samples"]
    for fn, first in ((steady_state, "frequency"), (frequency_response, "frequencies")):
        p = inspect.signature(fn).parameters
        assert list(p) == [first, *kw]
        assert all(p[k].kind is inspect.Parameter.KEYWORD_ONLY for k in kw)
        assert p["damper_mass"].default == 0.2
        assert all(p[k].default is None for k in kw[1:])


def test_solution_fields():
    sol = steady_state(23.6)
    assert isinstance(sol, PeriodicSolution)
    for name in ("tip_amplitude", "root_stress_amplitude", "friction_energy_per_cycle"):
        assert getattr(sol, name).shape == (2,)
    assert isinstance(sol.actuator_work_per_cycle, float) and sol.actuator_work_per_cycle == 0.0
    assert sol.converged and sol.residual < 1e-9
    assert sol.harmonics == 7 and sol.samples == 256
    c = sol.contact
    for key in ("normal", "friction", "status", "penetration", "tangential_gap", "slider"):
        assert c[key].shape == (2, 256)
    assert c["theta"].shape == (256,)
    # the friction force never exceeds mu N; the energy is the slider's T dz
    mu = 0.3
    assert np.all(np.abs(c["friction"]) <= mu * c["normal"] + 1e-9)
    # tips rebuilt in time: half the peak-to-peak of sol.tips on a fine grid
    tips = sol.tips(np.linspace(0, 2 * np.pi, 4096, endpoint=False))
    np.testing.assert_allclose(0.5 * (tips.max(1) - tips.min(1)), sol.tip_amplitude, rtol=1e-5)


def test_response_keeps_the_order_and_matches_single_solves():
    freqs = [24.0, 22.5, 23.6]
    sols = frequency_response(freqs, damper_mass=0.3)
    assert [s.frequency for s in sols] == freqs
    for f, s in zip(freqs, sols):
        np.testing.assert_allclose(s.tip_amplitude, steady_state(f, damper_mass=0.3).tip_amplitude, rtol=1e-6)


def test_schedule_equal_to_the_passive_load_is_the_passive_damper():
    """A constant schedule at the passive load changes nothing (the actuator command is 0)."""
    from damper_env.physics.params import GRAVITY

    sc = scenario_for(0.2)
    p0 = sc.centrifugal_load - 0.2 * GRAVITY
    for f in (23.0, 23.6):
        a = steady_state(f, schedule={"mean": p0})
        b = steady_state(f)
        np.testing.assert_allclose(a.tip_amplitude, b.tip_amplitude, rtol=1e-7)
        assert abs(a.actuator_work_per_cycle) < 1e-9


@pytest.mark.parametrize("physics", [None, {"damper": {"friction_coefficient": 0.5}}, {"material_loss": 1e-4},
                                     {"excitation": {"interblade_phase": 1.0, "amplitude": 80.0}},
                                     {"actuator": {"time_constant": 1e-4}, "band": (21.0, 30.0)}])
def test_scenario_is_the_envs(physics):
    from damper_env.envs.semi_active import make_config

    for mass, amp in ((0.2, None), (0.35, 150.0)):
        if amp is not None and physics and "amplitude" in physics.get("excitation", {}):
            continue
        env = make_config(damper_mass=mass, excitation_amplitude=amp, physics=physics).scenario
        assert scenario_for(mass, amp, physics) == env


def test_44_frequency_response_in_under_10_s():
    from agents.evaluation import frequency_grid

    f, _ = frequency_grid()
    assert f.size == 48  # 44 in band and 4 out of it; the issue's "44-frequency" response
    frequency_response(f[:44])  # warm the caches
    times = []
    for _ in range(3):
        t = time.process_time()
        frequency_response(f[:44], damper_mass=0.25)
        times.append(time.process_time() - t)
    assert np.median(times) < 10.0


BAD = [
    (dict(frequency=-1.0), "frequency=-1.0 is outside"),
    (dict(frequency="23"), "frequency='23' is a str"),
    (dict(frequency=float("nan")), "frequency=nan must be a finite"),
    (dict(frequency=500.0), r"frequency=500.0 is outside the allowed range \(0.0, 200.5\]"),
    (dict(damper_mass=0.0), r"damper_mass=0.0 is outside the allowed range \(0.0, 10.0\]"),
    (dict(damper_mass=True), "damper_mass=True is a bool"),
    (dict(excitation_amplitude=-5.0), "excitation_amplitude=-5.0 is outside"),
    (dict(harmonics=0), r"harmonics=0 is outside the allowed range \[1, 64\]"),
    (dict(harmonics=7.0), r"harmonics=7.0 must be an int in \[1, 64\]"),
    (dict(harmonics=True), "harmonics=True must be an int"),
    (dict(samples=16), r"samples=16 is outside the allowed range \[28, 65536\] \(at least 4 x harmonics"),
    (dict(samples="256"), "samples='256' must be an int"),
    (dict(schedule=5000.0), "schedule=5000.0 must be None .* or a dict"),
    (dict(schedule={"cos": [1.0]}), "schedule=.* must be None"),
    (dict(schedule={"mean": 1e4, "phase": 1.0}), "schedule=.* must be None"),
    (dict(schedule={"mean": 3e4}), r"schedule\['mean'\]=30000.0 is outside the allowed range \[0.0, 23687"),
    (dict(schedule={"mean": 1e4, "cos": [1e3] * 8}), "schedule has 8 harmonics but harmonics=7"),
    (dict(schedule={"mean": 1e4, "cos": "12"}), r"schedule\['cos'\]='12' must be a sequence"),
    (dict(schedule={"mean": 1e4, "sin": [1.0, "x"]}), r"schedule\['sin'\]\[1\]='x' is a str"),
    (dict(schedule={"mean": 1e4, "hold": 0.5}), r"schedule\['hold'\]=0.5 is outside"),
    (dict(physics={"damper": {"mu": 0.3}}), r"unknown physics parameter damper.mu; known: \["),
    (dict(physics={"damper": {"mass": 0.3}}), "is not an override: set the mass with damper_mass"),
    (dict(physics={"stiffness": 1.0}), "unknown physics override 'stiffness'"),
    (dict(physics={"damper": {"friction_coefficient": -0.1}}), "DamperParams.friction_coefficient=-0.1 is outside"),
    (dict(physics=[1]), r"physics=\[1\] must be a dict"),
]


@pytest.mark.parametrize("kwargs, match", BAD)
def test_bad_input_raises_value_error(kwargs, match):
    kw = dict(kwargs)
    f = kw.pop("frequency", 23.5)
    with pytest.raises(ValueError, match=match):
        steady_state(f, **kw)


def test_bad_frequencies():
    with pytest.raises(ValueError, match="frequencies=.* must be a non-empty 1-d sequence"):
        frequency_response([])
    with pytest.raises(ValueError, match="frequencies=.* must be a non-empty 1-d sequence"):
        frequency_response([[23.0, 24.0]])
    with pytest.raises(ValueError, match=r"frequencies\[1\]=-3.0 is outside"):
        frequency_response([23.0, -3.0])
    with pytest.raises(ValueError, match="frequency=.* must be one real number in Hz; use frequency_response"):
        steady_state([23.0, 24.0])


def test_physics_error_is_also_a_type_error():
    """The envs raise TypeError for an unknown override; ours is both (ValueError first)."""
    with pytest.raises(TypeError):
        steady_state(23.5, physics={"foo": 1})
