"""Type stubs of the package ``prv``: the public names, re-exported from the typed modules (their
signatures and result classes are in branches.py, closed_forms.py, maps.py, pipe.py,
simulation.py, bistable.py, families.py, sweep.py, valves.py, verdict.py and frequencies.py;
the native module's in _prv.pyi)."""

from .bistable import Bistability as Bistability
from .bistable import bistability as bistability
from .branches import CycleBranch as CycleBranch
from .branches import HopfPoint as HopfPoint
from .branches import cycles as cycles
from .branches import hopf_points as hopf_points
from .closed_forms import Equilibrium as Equilibrium
from .closed_forms import Stability as Stability
from .closed_forms import ValvePoint as ValvePoint
from .closed_forms import equilibrium as equilibrium
from .closed_forms import stability as stability
from .families import BautinPoint as BautinPoint
from .frequencies import Frequencies as Frequencies
from .frequencies import frequencies as frequencies
from .families import ImpactCycles as ImpactCycles
from .families import ImpactFamily as ImpactFamily
from .families import bautin_points as bautin_points
from .families import impact_cycles as impact_cycles
from .maps import CLASS_NAMES as CLASS_NAMES
from .maps import SafetyMap as SafetyMap
from .maps import safety_map as safety_map
from .pipe import PipeHopfPoint as PipeHopfPoint
from .pipe import PipeCycleBranch as PipeCycleBranch
from .pipe import pipe_cycles as pipe_cycles
from .pipe import pipe_hopf as pipe_hopf
from .simulation import Simulation as Simulation
from .simulation import simulate as simulate
from .sweep import Sweep as Sweep
from .sweep import sweep as sweep
from .valves import PhysicalValve as PhysicalValve
from .verdict import Verdict as Verdict
from .verdict import verdict as verdict

__all__ = [
    "BautinPoint",
    "Bistability",
    "CLASS_NAMES",
    "CycleBranch",
    "Equilibrium",
    "Frequencies",
    "HopfPoint",
    "ImpactCycles",
    "ImpactFamily",
    "PhysicalValve",
    "PipeCycleBranch",
    "PipeHopfPoint",
    "SafetyMap",
    "Simulation",
    "Stability",
    "Sweep",
    "ValvePoint",
    "Verdict",
    "bautin_points",
    "bistability",
    "cycles",
    "equilibrium",
    "frequencies",
    "hopf_points",
    "impact_cycles",
    "pipe_cycles",
    "pipe_hopf",
    "safety_map",
    "simulate",
    "stability",
    "sweep",
    "verdict",
]
