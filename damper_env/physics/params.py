"""Frozen parameter dataclasses of the default scenario, in SI units.

Every value either comes from Table I of the seed paper (Rastogi, Kumar & Bhagi,
"Dynamic Modeling of Underplatform Damper used in Turbomachinery") with its units
made consistent, or is a documented choice for something the seed leaves out.
The table in ``docs``-style comments next to each field gives the reason and the
source. Construction validates every field and raises ``ValueError`` naming the
parameter, the value and the allowed range; nothing is clipped.

Unit fixes of the seed
----------------------
* Table I writes the Young's modulus as ``2.11e11 N/mm^2`` (and the damper's as
  ``1.93e11 N/mm^2``). These are steel moduli *in Pa* (N/m^2); in N/mm^2 they would be
  a million times stiffer than steel. We use 2.11e11 Pa.
* The "internal damping coefficient 2.5e-4 Ns/m" cannot be a viscous coefficient of a
  beam material; read as the retardation time of a Kelvin-Voigt material
  (sigma = E (eps + eta * d eps/dt)) it is 2.5e-4 s. The blades' damping matrix is then
  C = eta * K, so every mode at omega has the damping ratio eta * omega / 2: 1.8 % at the
  first bending mode of a blade (23.2 Hz with the damper removed), a typical value for
  a bladed disc, so we take it that way.
* "Amplitude of excitation 0.2 m" would be a base motion of 1/6 of the blade length;
  it is not physical for blade vibration and is not used. The excitation is a
  distributed aerodynamic load whose level is calibrated (see ``ExcitationParams``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

__all__ = [
    "BeamParams",
    "DamperParams",
    "ExcitationParams",
    "ActuatorParams",
    "BrakeParams",
    "ScenarioParams",
    "check_real",
    "default_scenario",
]

GRAVITY = 9.80665  # m/s^2, standard gravity


def check_real(name: str, value, low=None, high=None, *, low_open=True, high_open=False):
    """Validate a real scalar; return it as float.

    Raises ``ValueError`` naming the parameter, the value and the allowed range when the
    value is not a finite real number inside (low, high) (open or closed ends as given).
    Strings (even numeric ones such as ``"5"``), bytes and booleans (Python or numpy) are
    refused, so that a mistyped argument is never silently converted.
    """
    lo = "(" if low_open else "["
    hi = ")" if high_open else "]"
    rng = f"{lo}{'-inf' if low is None else low}, {'inf' if high is None else high}{hi}"
    if isinstance(value, (str, bytes, bool, np.bool_, complex, np.complexfloating)):
        raise ValueError(
            f"{name}={value!r} is a {type(value).__name__}, not a real number; allowed range {rng}"
        )
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r} is not a real number; allowed range {rng}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name}={value!r} must be a finite real number in {rng}")
    if low is not None and (x < low or (low_open and x == low)):
        raise ValueError(f"{name}={value!r} is outside the allowed range {rng}")
    if high is not None and (x > high or (high_open and x == high)):
        raise ValueError(f"{name}={value!r} is outside the allowed range {rng}")
    return x


def _validate(obj, spec):
    for f in fields(obj):
        if f.name in spec:
            low, high, low_open, high_open = spec[f.name]
            x = check_real(
                f"{type(obj).__name__}.{f.name}",
                getattr(obj, f.name),
                low,
                high,
                low_open=low_open,
                high_open=high_open,
            )
            object.__setattr__(obj, f.name, x)


POS = (0.0, None, True, False)  # strictly positive
NONNEG = (0.0, None, False, False)


@dataclass(frozen=True)
class BeamParams:
    """One blade as a uniform cantilever Timoshenko beam (SI units).

    Attributes:
        length: blade length, m. Seed: 6 reticules of 0.2 m = 1.2 m.
        youngs_modulus: E, Pa. Seed Table I: 2.11e11 (printed as N/mm^2, a value in Pa).
        shear_modulus: G, Pa. Seed Table I: 8.1e10 (= E/(2(1+nu)) with nu = 0.3).
        density: rho, kg/m^3. Seed Table I: 7850 (steel).
        area: cross-section area A, m^2. Not in the seed: a solid rectangle 40 mm thick
            in the bending direction whose chord (125.4 mm) gives the seed's I.
        second_moment: I, m^4. Seed Table I: 6.69e-7.
        shear_factor: Timoshenko shear coefficient kappa, -. Seed Table I "shape
            factor" 0.95 (higher than the 5/6 of a rectangle; kept as the seed gives it).
    """

    length: float = 1.2
    youngs_modulus: float = 2.11e11
    shear_modulus: float = 8.1e10
    density: float = 7850.0
    area: float = 12.0 * 6.69e-7 / 0.04**2
    second_moment: float = 6.69e-7
    shear_factor: float = 0.95

    def __post_init__(self):
        _validate(self, {f.name: POS for f in fields(self)})
        if self.shear_factor > 1.5:
            raise ValueError(
                f"BeamParams.shear_factor={self.shear_factor!r} is outside the allowed range (0, 1.5]"
            )


@dataclass(frozen=True)
class DamperParams:
    """Cottage-roof (wedge) underplatform damper and its two contacts (SI units).

    Attributes:
        mass: damper mass, kg. Seed: swept over 0.1-0.5 kg (Table I, I62).
        platform_angle_left: angle of the left contact face from the tangential
            direction, rad. Not in the seed: 45 deg, the usual symmetric wedge
            (Sanliturk, Ewins & Stanbridge 2001 use angles of this order).
        platform_angle_right: same for the right face, rad. Default 45 deg.
        friction_coefficient: mu, -. Not in the seed: 0.3, typical of nickel alloys at
            turbine temperature (Sanliturk et al. 2001; Firrone et al. 2011).
        normal_stiffness: contact stiffness normal to each face, N/m (seed C57/C60,
            no value given). Chosen 1e8 N/m, the order measured for line contacts
            about 10 mm long (Firrone et al. 2011 report about 10-40 N/um/mm).
        tangential_stiffness: tangential contact stiffness of each face, N/m. 1e8 N/m
            (same order as normal; Firrone et al. 2011).
        radius: radius of the damper's centre of mass from the rotor axis, m. Seed
            Table I "radius of the turbine blade 0.4 m", read as the disc (platform)
            radius where the damper sits; it enters only through m*Omega^2*R.
        platform_position: distance of the platforms from the blade root, m. Seed: the
            damper sits after the first of six 0.2 m reticules, i.e. at 0.2 m. It must
            fall on a node of the mesh.
        platform_offset: tangential distance from a blade's neutral axis to its contact
            point on the platform, m. Not in the seed: 25 mm, a round value near half
            the pitch of a 48-blade disc at 0.4 m (pi * 0.4 / 48 = 26.2 mm). Through it the platform's rotation moves the contact
            radially, so in-phase blade motion also makes the damper slip.
        contact_damping_ratio: damping ratio zeta_c of dashpots in parallel with the
            contact springs, c = 2 zeta_c sqrt(k m), -. Not in the seed: 0.5. A point
            mass on two stiff frictional contacts has a friction-induced flutter mode
            (sprag-slip) at the contact frequency (about 5-7 kHz here) when both faces
            slide the same way; it grows for zeta_c below about 0.15 (eigenvalues
            checked for 0.05-0.5 kg), so 0.5 keeps a margin. The dashpots act only in
            the closed normal and stuck tangential directions.
    """

    mass: float = 0.2
    platform_angle_left: float = math.radians(45.0)
    platform_angle_right: float = math.radians(45.0)
    friction_coefficient: float = 0.3
    normal_stiffness: float = 1.0e8
    tangential_stiffness: float = 1.0e8
    radius: float = 0.4
    platform_position: float = 0.2
    platform_offset: float = 0.025
    contact_damping_ratio: float = 0.5

    def __post_init__(self):
        spec = {
            "platform_offset": NONNEG,
            "contact_damping_ratio": (0.0, 5.0, False, False),
            "mass": POS,
            "platform_angle_left": (0.0, math.pi / 2, True, True),
            "platform_angle_right": (0.0, math.pi / 2, True, True),
            "friction_coefficient": POS,
            "normal_stiffness": POS,
            "tangential_stiffness": POS,
            "radius": POS,
            "platform_position": POS,
        }
        _validate(self, spec)


@dataclass(frozen=True)
class ExcitationParams:
    """Engine-order aerodynamic excitation of the two blades (SI units).

    Each blade carries a uniform distributed load ``amplitude * cos(omega t + phase_b)``
    along its length; the right blade lags the left one by ``interblade_phase``.

    Attributes:
        amplitude: load per unit length, N/m. Not usable from the seed (see module
            docstring); calibrated to 120 N/m so that the passive optimum of a
            0.1-0.5 kg sweep lies strictly inside the range (it falls at 0.2 kg, the
            seed's choice); optimum mass scales with this level over Omega^2.
        frequency: excitation frequency, Hz. Default 23.5 Hz, the band peak of the
            passive optimum.
        interblade_phase: phase lag of the right blade, rad. 2*pi*EO/N; default pi/2
            (e.g. EO 12 on the 48-blade disc). With 0 the platforms move together and
            the damper does nothing; with pi the motion is purely antisymmetric.
        rotor_speed: rotor speed Omega, rad/s. Seed's "frequency 50" read as the
            3000 rpm grid-synchronous speed, 2*pi*50.
        gravity_angle: angular position of the blade pair on the disc measured from top
            dead centre, rad. Gravity then acts on the damper with its radial and
            tangential components (seed SE49/SE50); held fixed since m*g is 1/4026
            of the centrifugal load m Omega^2 R at 3000 rpm and R = 0.4 m (g / (Omega^2 R)).
    """

    amplitude: float = 120.0
    frequency: float = 23.5
    interblade_phase: float = math.pi / 2
    rotor_speed: float = 2.0 * math.pi * 50.0
    gravity_angle: float = 0.0

    def __post_init__(self):
        spec = {
            "amplitude": NONNEG,
            "frequency": POS,
            "interblade_phase": (-2 * math.pi, 2 * math.pi, False, False),
            "rotor_speed": NONNEG,
            "gravity_angle": (-2 * math.pi, 2 * math.pi, False, False),
        }
        _validate(self, spec)


@dataclass(frozen=True)
class ActuatorParams:
    """Radial-load actuator of the semi-active damper (piezoelectric stack).

    Attributes:
        time_constant: first-order lag of the achieved load, s. 0.3 ms, i.e. a
            -3 dB bandwidth of about 530 Hz: a realistic figure for a preloaded
            piezo stack with its power amplifier under kN loads.
        max_load: largest total radial load the actuator can command, N. 1.2 x the
            centrifugal load of a 0.5 kg damper at the default speed, so that a constant
            command reproduces every passive design of 0.1-0.5 kg.
    """

    time_constant: float = 3.0e-4
    max_load: float = 1.2 * 0.5 * (2 * math.pi * 50.0) ** 2 * 0.4

    def __post_init__(self):
        _validate(self, {"time_constant": POS, "max_load": POS})


@dataclass(frozen=True)
class BrakeParams:
    """Controllable friction brake between the disc and the wedge (``ScenarioParams.brake``).

    A third Jenkins element, on the wedge's radial translation v_d: a stiff spring k_b to a
    slider z_b that is held while the spring force stays within mu_b F_b, and slides with
    the force +-mu_b F_b (opposing the slip) beyond it. F_b is the clamp force, which
    follows its command through a first-order lag like the force actuator's load. The clamp
    acts normal to the slip, so the device itself puts no work into the structure: all it
    can do is dissipate (a strictly semi-active device). The damper keeps its own
    centrifugal load; with F_b = 0 the model is the passive one.

    Attributes:
        friction_coefficient: mu_b of the pad on the wedge, -. 0.35, the middle of the
            0.3-0.45 of sintered metallic brake pads on steel.
        stiffness: k_b, N/m, the pad's tangential contact stiffness in stick. 1e8 N/m, the
            same order as the damper's own contacts (``DamperParams.tangential_stiffness``).
        damping_ratio: zeta_b of a dashpot c_b = 2 zeta_b sqrt(k_b m) in parallel with the
            stuck spring (m the damper mass), -. 0.5, as ``DamperParams.contact_damping_ratio``
            and for the same reason: it damps the stiff stuck mode (about 3.6 kHz at 0.2 kg).
        max_clamp: largest clamp force F_b,max, N. The force actuator's ``max_load``: the same
            piezo stack, now pressing the pad. mu_b F_b,max = 8.3 kN, about the centrifugal
            load of the 0.2 kg damper (7.9 kN), so the brake can hold the wedge against the
            radial part of the contact forces.
        time_constant: first-order lag of the achieved clamp force, s: the stack's 0.3 ms
            (``ActuatorParams.time_constant``).
    """

    friction_coefficient: float = 0.35
    stiffness: float = 1.0e8
    damping_ratio: float = 0.5
    max_clamp: float = ActuatorParams.max_load
    time_constant: float = ActuatorParams.time_constant

    def __post_init__(self):
        _validate(self, {"friction_coefficient": POS, "stiffness": POS, "damping_ratio": NONNEG,
                         "max_clamp": POS, "time_constant": POS})


#: largest Kelvin-Voigt retardation time accepted, s (damping ratio 0.73 at 23.2 Hz)
MAX_MATERIAL_LOSS = 1.0e-2
#: largest element count tried when looking for meshes with a node at the platform
MAX_ELEMENT_SEARCH = 1000


@dataclass(frozen=True)
class ScenarioParams:
    """The whole default scenario: two identical blades, damper, excitation, actuator.

    Attributes:
        beam: blade properties.
        damper: damper and contact properties.
        excitation: excitation, rotor speed and gravity.
        actuator: semi-active actuator.
        brake: the controllable brake on the wedge (``BrakeParams``), or None (default): no
            brake, the model of every other actuation.
        n_elements: Timoshenko elements per blade (seed: 3 and 6; default 6).
        material_loss: Kelvin-Voigt retardation time eta, s (seed Table I's 2.5e-4);
            material damping matrix C = eta * K of the blades, so a mode at omega has the
            damping ratio eta * omega / 2 (1.8 % at the 23.2 Hz first bending mode).
            Allowed [0, MAX_MATERIAL_LOSS] = [0, 0.01] s (0.01 s gives 73 % at 23.2 Hz,
            far beyond any metal).
        band: pair (low, high) with 0 < low < high, Hz, that covers the first bending resonance
            of the pair from free (no damper, 23.2 Hz) to stuck (damper stuck, 23.8 Hz
            in phase and 27.3 Hz out of phase): 22-29 Hz.
    """

    beam: BeamParams = field(default_factory=BeamParams)
    damper: DamperParams = field(default_factory=DamperParams)
    excitation: ExcitationParams = field(default_factory=ExcitationParams)
    actuator: ActuatorParams = field(default_factory=ActuatorParams)
    brake: BrakeParams | None = None
    n_elements: int = 6
    material_loss: float = 2.5e-4
    band: tuple = (22.0, 29.0)

    def __post_init__(self):
        if isinstance(self.n_elements, bool) or not isinstance(self.n_elements, int) or self.n_elements < 1:
            raise ValueError(
                f"ScenarioParams.n_elements={self.n_elements!r} must be an integer >= 1"
            )
        _validate(self, {"material_loss": (0.0, MAX_MATERIAL_LOSS, False, False)})
        if self.brake is not None and not isinstance(self.brake, BrakeParams):
            raise ValueError(f"ScenarioParams.brake={self.brake!r} must be a BrakeParams or None")
        band = self.band
        if isinstance(band, (str, bytes, dict)) or not hasattr(band, "__len__") or len(band) != 2:
            raise ValueError(
                f"ScenarioParams.band={band!r} must be a pair (lo, hi) of frequencies in Hz "
                "with 0 < lo < hi"
            )
        lo = check_real("ScenarioParams.band[0]", band[0], 0.0, None)
        hi = check_real("ScenarioParams.band[1]", band[1], lo, None)
        object.__setattr__(self, "band", (lo, hi))
        pos = self.damper.platform_position
        if pos >= self.beam.length:
            raise ValueError(
                f"DamperParams.platform_position={pos!r} must lie inside the blade, (0, {self.beam.length})"
            )
        el = self.beam.length / self.n_elements
        k = pos / el
        if abs(k - round(k)) > 1e-9:
            step = self.element_step()
            hint = (f"n_elements must be a multiple of {step}" if step
                    else f"no n_elements up to {MAX_ELEMENT_SEARCH} puts a node there")
            raise ValueError(
                f"n_elements={self.n_elements!r} does not put a mesh node at the platform "
                f"(DamperParams.platform_position={pos!r} m on a {self.beam.length!r} m blade; "
                f"nodes every {el:g} m): {hint}"
            )

    def element_step(self) -> int | None:
        """Smallest element count whose mesh has a node at the platform (its multiples do too).

        The platform sits at ``platform_position`` from the root; an n-element mesh has a
        node there iff n * platform_position / length is an integer. None if no count up to
        ``MAX_ELEMENT_SEARCH`` does.
        """
        frac = self.damper.platform_position / self.beam.length
        for n in range(1, MAX_ELEMENT_SEARCH + 1):
            if abs(n * frac - round(n * frac)) <= 1e-9 * max(1.0, n * frac):
                return n
        return None

    @property
    def platform_node(self) -> int:
        """1-based node index of the platforms (node 0 is the clamped root)."""
        return int(round(self.damper.platform_position * self.n_elements / self.beam.length))

    @property
    def centrifugal_load(self) -> float:
        """Centrifugal load m * Omega^2 * R on the damper, N."""
        return self.damper.mass * self.excitation.rotor_speed**2 * self.damper.radius


def default_scenario(**overrides) -> ScenarioParams:
    """Return the default scenario, with top-level fields replaced by ``overrides``."""
    return ScenarioParams(**overrides)
