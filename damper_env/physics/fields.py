"""Names of the core's outputs: the per-substep history fields and the measurement columns.

Read a measurement as ``meas[:, MEAS.time]`` or ``meas[:, MEAS.tips]``, never by number.
"""

from __future__ import annotations

__all__ = ["HIST_FIELDS", "MEAS_FIELDS", "MeasColumns", "MEAS"]


#: fields of the per-substep history returned by ``advance(..., history=True)``
HIST_FIELDS = (
    "tip_left",  # m
    "tip_right",  # m
    "normal_left",  # N
    "friction_left",  # N
    "normal_right",  # N
    "friction_right",  # N
    "elastic_left",  # s - z, m (tangential spring stretch)
    "elastic_right",  # m
    "actuator_load",  # N
    "tangential_gap_left",  # s, m (relative tangential displacement of the face)
    "tangential_gap_right",  # m
    "actuator_work",  # J, the actuator's work since reset (the state's ledger entry)
    "radial_velocity",  # m/s, the wedge's radial velocity v_r (outward positive)
)


#: fields of ``measure``'s output rows
MEAS_FIELDS = (
    "relative_displacement",  # w_L - w_R at the platforms about the static value, m
    "relative_velocity",  # m/s
    "tip_dynamic_left",  # m, about the static position under the current achieved load (not a
    # vibration amplitude: it removes the quasi-static response to the load itself)
    "tip_dynamic_right",  # m
    "radial_load",  # total radial load on the damper, N
    "phase_sin",
    "phase_cos",
    "normal_left",  # N
    "normal_right",  # N
    "friction_left",  # N
    "friction_right",  # N
    "status_left",  # 0 open, 1 stick, 2 slip+, 3 slip-
    "status_right",
    "energy_input",  # J since reset
    "energy_friction_left",  # J
    "energy_friction_right",  # J
    "energy_material",  # J
    "energy_stored",  # J, change since reset
    "time",  # s
    "tip_left",  # m, absolute
    "tip_right",  # m
    "excitation_frequency",  # Hz
    "energy_actuator",  # J since reset: work of the actuator's load (part of energy_input); with
    # the brake, the brake's work on the wedge (never positive)
    "brake_force",  # N, the wedge's force on the brake, outward positive (0 without the brake)
    "brake_status",  # 1 stick, 2 slip+ (outward), 3 slip- (0 without the brake)
    "clamp_force",  # N, the brake's achieved clamp force F_b (0 without the brake)
)


class MeasColumns:
    """Named columns of ``measure``'s rows, resolved once: read ``meas[:, MEAS.time]`` or
    ``meas[:, MEAS.tips]``, never a column number. Every name of ``MEAS_FIELDS`` is an int
    attribute; the pairs (left, right) are slices."""

    __slots__ = (*MEAS_FIELDS, "tip_dynamic", "normal", "friction", "status", "energy_friction", "tips")

    def __init__(self):
        for i, name in enumerate(MEAS_FIELDS):
            object.__setattr__(self, name, i)
        for pair, left in (("tip_dynamic", "tip_dynamic_left"), ("normal", "normal_left"),
                           ("friction", "friction_left"), ("status", "status_left"),
                           ("energy_friction", "energy_friction_left"), ("tips", "tip_left")):
            i = MEAS_FIELDS.index(left)
            assert MEAS_FIELDS[i + 1] == left.replace("left", "right")
            object.__setattr__(self, pair, slice(i, i + 2))

    def __setattr__(self, name, value):
        raise AttributeError("MEAS is read-only")

    def __len__(self) -> int:
        return len(MEAS_FIELDS)


#: the named columns of ``measure``'s output (``MEAS.tips``, ``MEAS.time``, ...)
MEAS = MeasColumns()
