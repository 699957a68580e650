"""The valve with its downstream pipe (Section 5): Hopf points in β of the vessel–valve–pipe
DDAE (Eqs 34–37) or of the artificial-stiffness DDE (Eqs 40–43)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

import numpy as np
import numpy.typing as npt

from . import _prv
from ._result import Result, loads

_DEFAULTS = loads(_prv.pipe_hopf_defaults_json())


@dataclass(frozen=True, eq=False)
class PipeHopfPoint(Result):
    """A Hopf point in β of the pipe model: beta the critical stiffness [-], omega the critical
    frequency [-] (times ω_n for rad/s), l1 the first Lyapunov coefficient for a unit lift
    component (< 0 supercritical), kind, crossing_speed Re λ'(β), l1_unit_norm (l1 for a unit
    eigenvector), residual_re (Re λ at the located point)."""

    beta: float
    omega: float
    l1: Optional[float]
    kind: str
    crossing_speed: Optional[float]
    _raw: Dict[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "PipeHopfPoint":
        return cls(
            beta=data["beta"],
            omega=data["omega"],
            l1=data["l1"],
            kind=data["kind"],
            crossing_speed=data["crossing_speed"],
            _raw=data,
        )


def pipe_hopf(
    q: float,
    tau: float,
    zeta: float,
    phi: float,
    delta: float = 3.0,
    beta: Optional[npt.ArrayLike] = None,
    stiffness: Optional[float] = None,
    nodes: int = int(_DEFAULTS["nodes"]),
    spectrum_every: int = int(_DEFAULTS["spectrum_every"]),
) -> List[PipeHopfPoint]:
    """The Hopf points in β of the vessel–valve–pipe DDAE at flow rate ``q`` [-], delay ``tau``
    = 2 l ω_n / a [-], damping ratio ``zeta`` [-], pipe parameter ``phi`` [-] (Eq 38) and set
    pressure ``delta`` [-], tracked over the increasing stiffnesses ``beta`` [-] (default: 60
    geometric points in [0.2, 300], as ``prv pipe-hopf``); with ``stiffness`` S the
    artificial-stiffness DDE (Eqs 40–43). ``nodes`` is the pseudospectral resolution of the
    spectra, taken every ``spectrum_every`` grid points. Runs without the GIL."""
    grid = None
    if beta is not None:
        values = np.asarray(beta, dtype=np.float64)
        if values.ndim != 1:
            raise ValueError(f"beta must be a 1-D array, got shape {values.shape}")
        grid = values.tolist()
    text = _prv.pipe_hopf_json((q, zeta, phi, delta), tau, grid, stiffness, (nodes, spectrum_every))
    return [PipeHopfPoint.from_dict(p) for p in loads(text)]
