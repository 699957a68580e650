"""Hopf points along q (Section 4.2) and the limit-cycle branch born at the Hopf point, by
orthogonal collocation (smooth cycles, the seat ignored; Figs 5–6)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

import numpy as np
import numpy.typing as npt

from . import _prv
from ._progress import Bar
from ._result import Result, loads


@dataclass(frozen=True, eq=False)
class HopfPoint(Result):
    """A Hopf point of the equilibrium along q: q the critical flow rate q_cr [-], omega the
    critical frequency ω [-] (times ω_n for rad/s), l1 the first Lyapunov coefficient
    (Kuznetsov's normalisation; > 0 subcritical), kind ``"subcritical"``, ``"supercritical"`` or
    ``"degenerate"``, amplitude_coefficient κ in r ≈ κ √|q − q_cr| (Eq 21)."""

    q: float
    omega: float
    l1: float
    kind: str
    amplitude_coefficient: float
    _raw: Dict[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "HopfPoint":
        return cls(
            q=data["q"],
            omega=data["omega"],
            l1=data["l1"],
            kind=data["kind"],
            amplitude_coefficient=data["amplitude_coefficient"],
            _raw=data,
        )


def hopf_points(
    zeta: float, beta: float, delta: float = 3.0, q_min: float = 0.1, q_max: float = 20.0
) -> List[HopfPoint]:
    """The Hopf points in q ∈ [q_min, q_max] [-] at damping ratio ``zeta`` [-], stiffness
    ``beta`` [-] and set pressure ``delta`` [-], with their type (first Lyapunov coefficient):
    ``prv hopf``. ``[p.to_dict() for p in ...]`` is its JSON."""
    return [HopfPoint.from_dict(p) for p in loads(_prv.hopf_points_json(zeta, beta, delta, q_min, q_max))]


def _floats(rows: List[Dict[str, Any]], key: str) -> npt.NDArray[np.float64]:
    return np.array([r[key] for r in rows], dtype=np.float64)


@dataclass(frozen=True, eq=False)
class CycleBranch(Result):
    """The limit-cycle branch from the Hopf point (collocation), one entry per branch point:

    q [-], period [-] (dimensionless time; divide by ω_n for seconds), y1_min / y1_max the
    least and largest lift over the cycle [-], stable (orbital stability: every non-trivial
    Floquet multiplier inside the unit circle), multipliers a (points × 3) complex array of
    the Floquet multipliers by decreasing modulus (the trivial one included); folds (folds of
    cycles) and grazing (y1_min = 0) as lists of dictionaries; hopf the Hopf point of origin;
    termination ``None`` or ``"max_seconds"``. ``to_dict()`` is ``prv cycles --format json``."""

    q: npt.NDArray[np.float64]
    period: npt.NDArray[np.float64]
    y1_min: npt.NDArray[np.float64]
    y1_max: npt.NDArray[np.float64]
    stable: npt.NDArray[np.bool_]
    multipliers: npt.NDArray[np.complex128]
    folds: List[Dict[str, Any]]
    grazing: List[Dict[str, Any]]
    hopf: Dict[str, Any]
    termination: Optional[str]
    _raw: Dict[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "CycleBranch":
        points = data["points"]
        multipliers = np.array(
            [[complex(m["re"], m["im"]) for m in p["multipliers"]] for p in points],
            dtype=np.complex128,
        ).reshape(len(points), -1)
        return cls(
            q=_floats(points, "q"),
            period=_floats(points, "period"),
            y1_min=_floats(points, "y1_min"),
            y1_max=_floats(points, "y1_max"),
            stable=np.array([p["stable"] for p in points], dtype=np.bool_),
            multipliers=multipliers,
            folds=list(data["folds"]),
            grazing=list(data["grazing"]),
            hopf=dict(data["hopf"]),
            termination=data.get("termination"),
            _raw=data,
        )

    def __repr__(self) -> str:
        return (
            f"CycleBranch({len(self.q)} points from the Hopf point q = {self.hopf['q']:.6g}, "
            f"{len(self.folds)} folds, {len(self.grazing)} grazing)"
        )


def cycles(
    zeta: float,
    beta: float,
    delta: float = 3.0,
    q_min: float = 0.5,
    q_max: float = 12.0,
    ntst: int = 50,
    ncol: int = 4,
    max_seconds: Optional[float] = None,
    progress: bool = False,
) -> CycleBranch:
    """The limit-cycle branch born at the Hopf point at damping ratio ``zeta`` [-], stiffness
    ``beta`` [-], set pressure ``delta`` [-], continued in q ∈ [q_min, q_max] [-] by
    collocation with ``ntst`` intervals of ``ncol`` points, with Floquet multipliers, folds and
    grazing: ``prv cycles``. ``max_seconds`` [s] stops the branch early (the branch so far is
    returned); ``progress=True`` shows a tqdm bar of the continuation steps. Runs without the
    GIL; Ctrl-C raises ``KeyboardInterrupt``."""
    with Bar(progress, "cycles") as bar:
        text = _prv.cycles_json(
            zeta, beta, delta, (q_min, q_max, ntst, ncol), max_seconds, bar.callback()
        )
    return CycleBranch.from_dict(loads(text))
