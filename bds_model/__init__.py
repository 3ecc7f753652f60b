"""bds_model: the Xing & Dong nonlinear longitudinal vibration model of a V-belt drive."""

from .energy import EnergyResult, energy_consumption
from .integrate import SimulationResult, simulate
from .scenario import Scenario

__all__ = ["EnergyResult", "Scenario", "SimulationResult", "energy_consumption", "simulate"]
