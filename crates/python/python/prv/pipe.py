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


_CYCLE_DEFAULTS = loads(_prv.defaults_json())["pipe_cycles"]


@dataclass(frozen=True, eq=False)
class PipeCycleBranch(Result):
    """The limit-cycle branch in β of the vessel–valve–pipe system from its first Hopf point
    (Fig 10), one entry per cycle: beta [-], period [-] (dimensionless; divide by ω_n for
    seconds), y1_min / y1_max the least and largest lift over the cycle [-], stable, multipliers
    a (cycles × m) complex array of the largest Floquet multipliers by modulus (the trivial one
    included), trivial_multiplier_error |μ_trivial − 1| (the accuracy check); hopf the Hopf point
    of origin, folds and grazing as dictionaries, diagnostics of the continuation.
    ``to_dict()`` is ``prv pipe-cycles --format json``."""

    beta: npt.NDArray[np.float64]
    period: npt.NDArray[np.float64]
    y1_min: npt.NDArray[np.float64]
    y1_max: npt.NDArray[np.float64]
    stable: npt.NDArray[np.bool_]
    multipliers: npt.NDArray[np.complex128]
    trivial_multiplier_error: npt.NDArray[np.float64]
    hopf: Dict[str, Any]
    folds: List[Dict[str, Any]]
    grazing: List[Dict[str, Any]]
    diagnostics: Dict[str, Any]
    _raw: Dict[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "PipeCycleBranch":
        points = data["points"]
        width = max((len(p["multipliers"]) for p in points), default=0)
        multipliers = np.full((len(points), width), np.nan + 0j, dtype=np.complex128)
        for i, p in enumerate(points):
            for j, m in enumerate(p["multipliers"]):
                multipliers[i, j] = complex(m["re"], m["im"])

        def floats(key: str) -> npt.NDArray[np.float64]:
            return np.array([p[key] for p in points], dtype=np.float64)

        return cls(
            beta=floats("beta"),
            period=floats("period"),
            y1_min=floats("y1_min"),
            y1_max=floats("y1_max"),
            stable=np.array([p["stable"] for p in points], dtype=np.bool_),
            multipliers=multipliers,
            trivial_multiplier_error=floats("trivial_multiplier_error"),
            hopf=dict(data["hopf"]),
            folds=list(data["folds"]),
            grazing=list(data["grazing"]),
            diagnostics=dict(data["diagnostics"]),
            _raw=data,
        )

    def __repr__(self) -> str:
        return (
            f"PipeCycleBranch({len(self.beta)} cycles from the Hopf point β = "
            f"{self.hopf['beta']:.6g}, {len(self.folds)} folds, {len(self.grazing)} grazing)"
        )


def pipe_cycles(
    q: float,
    tau: float,
    zeta: float,
    phi: float,
    delta: float = 3.0,
    stiffness: Optional[float] = None,
    beta_min: float = float(_CYCLE_DEFAULTS["beta_min"]),
    beta_max: float = float(_CYCLE_DEFAULTS["beta_max"]),
    ntst: int = int(_CYCLE_DEFAULTS["ntst"]),
    ncol: int = int(_CYCLE_DEFAULTS["ncol"]),
    max_steps: int = int(_CYCLE_DEFAULTS["max_steps"]),
) -> PipeCycleBranch:
    """The limit-cycle branch in β [-] of the vessel–valve–pipe DDAE (Eqs 34–37; with
    ``stiffness`` S the artificial-stiffness DDE of Eqs 40–43) at flow rate ``q`` [-], delay
    ``tau`` [-], damping ratio ``zeta`` [-], pipe parameter ``phi`` [-] (Eq 38) and set pressure
    ``delta`` [-], born at the first Hopf point in [beta_min, beta_max] [-], by collocation with
    ``ntst`` intervals of ``ncol`` points and at most ``max_steps`` steps: ``prv pipe-cycles``.
    Runs without the GIL (Ctrl-C raises ``KeyboardInterrupt`` when the branch ends)."""
    for name, value in (("ntst", ntst), ("ncol", ncol), ("max_steps", max_steps)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"{name} must be a positive integer, got {value!r}")
    text = _prv.pipe_cycles_json(
        (q, zeta, phi, delta), tau, stiffness, (beta_min, beta_max, ntst, ncol, max_steps)
    )
    return PipeCycleBranch.from_dict(loads(text))
