"""Simulation loop, scenarios, recording and run results."""

from autoland.sim.loop import run
from autoland.sim.result import RunResult
from autoland.sim.scenario import Scenario, TurbulenceSpec

__all__ = ["RunResult", "Scenario", "TurbulenceSpec", "run"]
