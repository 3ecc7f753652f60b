"""bds_model: the Xing & Dong nonlinear longitudinal vibration model of a V-belt drive."""

from .integrate import SimulationResult, simulate
from .scenario import Scenario

__all__ = ["Scenario", "SimulationResult", "simulate"]
