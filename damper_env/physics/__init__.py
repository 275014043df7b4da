"""Physics core: two Timoshenko-beam blades coupled by a cottage-roof friction damper.

Pure functions over frozen parameter dataclasses and float64 state arrays; see
``model`` for the equations and the step scheme and ``params`` for every value.
"""

from .beam import cantilever_frequencies, cantilever_matrices, element_matrices
from .core import DivergenceError, advance
from .fields import HIST_FIELDS
from .model import DamperModel, PairFrequencies, build_model, pair_frequencies
from .params import (
    ActuatorParams,
    BeamParams,
    BrakeParams,
    DamperParams,
    ExcitationParams,
    ScenarioParams,
    default_scenario,
)
from .state import contact_forces, energy_ledger, excitation_array, initial_state, tip_displacement

__all__ = [
    "ActuatorParams",
    "BeamParams",
    "BrakeParams",
    "DamperModel",
    "DamperParams",
    "DivergenceError",
    "ExcitationParams",
    "HIST_FIELDS",
    "PairFrequencies",
    "ScenarioParams",
    "advance",
    "build_model",
    "cantilever_frequencies",
    "cantilever_matrices",
    "contact_forces",
    "default_scenario",
    "element_matrices",
    "energy_ledger",
    "excitation_array",
    "initial_state",
    "pair_frequencies",
    "tip_displacement",
]
