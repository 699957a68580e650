"""prv for Python: nonlinear dynamics and safety of direct spring operated pressure relief valves
(Kadar & Stepan), with the engine of the ``prv`` command and the same numbers.

Every quantity is dimensionless as in the paper (Eqs 9–10) unless its name carries an SI unit;
``PhysicalValve`` converts a valve in SI units. Each result's ``to_dict()`` is the JSON that the
matching ``prv`` command prints with ``--format json``. Long computations (``cycles``,
``impact_cycles``, ``safety_map``, ``simulate``, ``bistability``, ``pipe_hopf``, ``pipe_cycles``,
``bautin_points``, ``verdict``) release the GIL; Ctrl-C stops ``cycles``, ``impact_cycles`` and
``safety_map`` at their next step or point (``KeyboardInterrupt``; the others
raise it when their run ends); ``progress=True`` shows a tqdm bar when tqdm is installed. Bad input
raises ``ValueError`` naming the argument.

>>> import prv
>>> round(prv.equilibrium(q=5.0).y1, 6) > 0
True
"""

from __future__ import annotations

from .bistable import Bistability, bistability
from .branches import CycleBranch, HopfPoint, cycles, hopf_points
from .families import BautinPoint, ImpactCycles, ImpactFamily, bautin_points, impact_cycles
from .closed_forms import Equilibrium, Stability, ValvePoint, equilibrium, stability
from .frequencies import Frequencies, frequencies
from .pipe import PipeCycleBranch, PipeHopfPoint, pipe_cycles, pipe_hopf
from .maps import CLASS_NAMES, SafetyMap, safety_map
from .simulation import Simulation, simulate
from .sweep import Sweep, sweep
from .valves import PhysicalValve
from .verdict import Verdict, verdict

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
